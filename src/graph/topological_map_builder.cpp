#include "topex/graph/topological_map_builder.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <optional>
#include <utility>

namespace topex {

namespace {

double polylineLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

// The straight segment a–b is flyable: every cell on it is known free and no occupied cell comes
// within the robot radius of it (unknown space beside the segment is tolerated, as in A*).
bool straightLineFlyable(const OccupancyMap& map, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, double robot_radius) {
  if (!map.isSegmentFree(a, b, false)) return false;
  if (robot_radius <= 0.0) return true;
  const double length = (b - a).norm();
  const double step = std::max(0.5 * map.resolution(), 1e-3);
  const int samples = std::max(1, static_cast<int>(std::ceil(length / step)));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d x = a + (b - a) * (static_cast<double>(i) / samples);
    if (!map.isSphereClear(x, robot_radius, true)) return false;
  }
  return true;
}

// A collision-free path between two coverage nodes (both robot positions, hence traversable):
// the straight segment when it is flyable, else a cylinder A* path through known free space.
// Empty when neither exists: overlapping hulls can bleed through a thin wall.
std::vector<Eigen::Vector3d> coverageLinkPath(const OccupancyMap& map, const Eigen::Vector3d& a,
                                              const Eigen::Vector3d& b,
                                              const CylinderAstarParams& astar) {
  if (straightLineFlyable(map, a, b, astar.robot_radius)) return {a, b};
  CylinderAstarParams known_only = astar;
  known_only.allow_unknown = false;
  Path path = cylinderAstar(map, a, b, known_only);
  if (!path.found()) return {};
  // Both ends are robot positions: pin the path to them (A* may snap the start to its lattice and
  // stops within goal_tolerance of b).
  if ((path.waypoints.front() - a).norm() > 1e-9) path.waypoints.insert(path.waypoints.begin(), a);
  if ((path.waypoints.back() - b).norm() > 1e-9) path.waypoints.push_back(b);
  return std::move(path.waypoints);
}

// Where to plan to for a frontier region seen from `from`: its centroid, or — when the centroid
// lies in or against an obstacle, as for a patch of wall — the first point on the way back
// toward `from` with room for the robot. Planning into rock would only exhaust the search.
std::optional<Eigen::Vector3d> linkTarget(const OccupancyMap& map, const Eigen::Vector3d& centroid,
                                          const Eigen::Vector3d& from, double robot_radius,
                                          double max_pull) {
  if (map.isSphereClear(centroid, robot_radius, /*unknown_is_free=*/true)) return centroid;
  const Eigen::Vector3d back = from - centroid;
  const double length = std::min(back.norm(), max_pull);
  if (length <= 0.0) return std::nullopt;
  const Eigen::Vector3d dir = back.normalized();
  for (double s = map.resolution(); s <= length; s += map.resolution()) {
    const Eigen::Vector3d x = centroid + s * dir;
    if (map.isSphereClear(x, robot_radius, true)) return x;
  }
  return std::nullopt;
}

// True when some of the region's points (up to 16 of them, spread over the list) can be seen
// from x: the ray toward one gets within a down-sampling leaf of it.
bool seesRegion(const OccupancyMap& map, const Eigen::Vector3d& x,
                const std::vector<Eigen::Vector3d>& points) {
  constexpr std::size_t kProbes = 16;
  constexpr double kSlack = 0.5;  // m, a frontier point is a leaf's mean of the hits in it
  const std::size_t stride = std::max<std::size_t>(1, points.size() / kProbes);
  for (std::size_t i = 0; i < points.size(); i += stride) {
    const Eigen::Vector3d to = points[i] - x;
    const double d = to.norm();
    if (d < 1e-9) return true;
    if (map.castRay(x, to / d, d + kSlack).distance >= d - kSlack) return true;
  }
  return false;
}

// The point nearest `centroid` with known free space all round the robot that sees some of the
// region (a point with room only in unknown space may be over an unseen floor), within
// `max_distance`, on a lattice of two map cells: shells of growing size round
// it, stopping once no nearer point can come.
std::optional<Eigen::Vector3d> nearestKnownRoom(const OccupancyMap& map,
                                                const Eigen::Vector3d& centroid,
                                                const std::vector<Eigen::Vector3d>& points,
                                                double robot_radius, double max_distance) {
  const double step = 2.0 * map.resolution();
  const int shells = static_cast<int>(std::ceil(max_distance / step));
  std::optional<Eigen::Vector3d> best;
  double best_d = std::numeric_limits<double>::infinity();
  for (int k = 0; k <= shells && k * step < best_d; ++k) {
    for (int i = -k; i <= k; ++i) {
      for (int j = -k; j <= k; ++j) {
        for (int l = -k; l <= k; ++l) {
          if (std::max({std::abs(i), std::abs(j), std::abs(l)}) != k) continue;
          const Eigen::Vector3d offset = step * Eigen::Vector3d(i, j, l);
          const double d = offset.norm();
          if (d > max_distance || d >= best_d) continue;
          const Eigen::Vector3d x = centroid + offset;
          if (map.isFree(x) && map.isSphereClear(x, robot_radius, /*unknown_is_free=*/false) &&
              seesRegion(map, x, points)) {
            best = x;
            best_d = d;
          }
        }
      }
    }
  }
  return best;
}

bool polyhedraOverlap(const GraphNode& node, const ConvexPolyhedron& poly,
                      const PolyhedronSet& coverage) {
  for (int index : node.polyhedra) {
    if (index >= 0 && index < coverage.size() && coverage[index].overlaps(poly)) return true;
  }
  return false;
}

bool polyhedraContain(const GraphNode& node, const Eigen::Vector3d& x,
                      const PolyhedronSet& coverage) {
  for (int index : node.polyhedra) {
    if (index >= 0 && index < coverage.size() && coverage[index].contains(x)) return true;
  }
  return false;
}

void reset(TopologicalMapBuilder::Result& r) {
  r.coverage_node = -1;
  r.merged = false;
  r.added_frontier_nodes.clear();
  r.removed_frontier_nodes.clear();
}

// Alg. 2, lines 17–24 (FrontierNodeFromRegion, the cheapest cylinder A* link, addNode/addEdge),
// then the removal of frontier nodes whose DER vanished, appended to `result`. `explored`, when
// given, is the coverage polyhedron just added.
void linkFrontiers(const GraphParams& params, const Eigen::Vector3d& p, const DerSet& ders,
                   const std::vector<int>& changed_ders, const OccupancyMap& map,
                   TopologicalGraph& graph, const ConvexPolyhedron* explored,
                   GraphScratch& scratch, TopologicalMapBuilder::Result& result) {
  // Γ_c ← SurroundingCoverageNodes, taken after the new node (if any) has been added so that the
  // node at p itself competes for the links.
  graph.nodesWithin(p, params.surrounding_radius, NodeKind::Coverage, scratch.surrounding);

  // Each DER once, in ascending order.
  std::vector<int>& changed = scratch.ders;
  if (&changed != &changed_ders) changed.assign(changed_ders.begin(), changed_ders.end());
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  for (int der_id : changed) {
    const Der* der = ders.find(der_id);
    if (der == nullptr) continue;  // vanished: dropped below
    const Eigen::Vector3d centroid = der->polyhedron.centroid();
    const std::optional<int> existing = graph.frontierNodeOfDer(der_id);
    // A region whose centroid the new coverage polyhedron contains is explored (line 3 applies
    // to it too); it must not come back as a frontier node in the same update.
    if (explored != nullptr && explored->contains(centroid)) {
      if (existing) {
        graph.removeNode(*existing);
        result.removed_frontier_nodes.push_back(*existing);
      }
      continue;
    }

    // Line 19: N_c* ← argmin over Γ_c of Cost(CylinderAstarPath(N_c', N_f)). Candidates are tried
    // nearest first; the Euclidean distance (less the goal tolerance) bounds a path's cost from
    // below, so farther candidates that cannot win are not searched.
    std::vector<std::pair<double, int>>& candidates = scratch.candidates;
    candidates.clear();
    for (const auto& [d2, id] : scratch.surrounding) {
      (void)d2;
      const double d = (graph.node(id)->position - centroid).norm();
      if (d <= params.max_frontier_link) candidates.emplace_back(d, id);
    }
    std::sort(candidates.begin(), candidates.end());
    // A region's points lie on the surfaces the scans hit, so a centroid in unknown space is
    // often in the rock behind one of them (inside a bend the region follows): planning into it
    // fails once the rock is seen, and the region is given up (cave seed 12 ended at 37 % so).
    // The link goes to the known free place nearest it that sees the region, when there is one
    // and it can be linked; else to the centroid, as a centroid in a tunnel going on needs.
    // A big region's centroid is as likely open space not yet seen (the robot arrived at the
    // place beside it and gave the region up: tunnel seed 7 ended at 42 % so): there the place
    // is only the fallback.
    std::optional<Eigen::Vector3d> room;
    if (map.isUnknown(centroid)) {
      room = nearestKnownRoom(map, centroid, der->points, params.astar.robot_radius,
                              params.max_target_pull);
    }
    const bool room_first = der->polyhedron.volume() <= params.room_first_volume;
    Path& best = scratch.best;
    best.waypoints.clear();
    best.cost = std::numeric_limits<double>::infinity();
    int best_node = -1;
    for (int pass = 0; pass < 2 && best_node < 0; ++pass) {
      if (!room && pass == (room_first ? 0 : 1)) continue;
      const Eigen::Vector3d aim = (pass == 0) == room_first ? *room : centroid;
      const double shift = (aim - centroid).norm();  // candidates are sorted by centroid distance
      for (const auto& [distance, id] : candidates) {
        if (distance - shift - params.astar.goal_tolerance >= best.cost) break;
        const Eigen::Vector3d& from = graph.node(id)->position;
        const std::optional<Eigen::Vector3d> target =
            linkTarget(map, aim, from, params.astar.robot_radius, params.max_target_pull);
        if (!target) continue;
        if (cylinderAstar(map, from, *target, params.astar, scratch.astar, scratch.trial) &&
            scratch.trial.cost < best.cost) {
          std::swap(best, scratch.trial);  // both keep their waypoint storage
          best_node = id;
        }
      }
    }

    // Lines 21–24: keep the node only with a finite path.
    if (best_node < 0) {
      if (existing) {
        graph.removeNode(*existing);
        result.removed_frontier_nodes.push_back(*existing);
      }
      continue;
    }
    int frontier_node = -1;
    if (existing) {
      // FrontierNodeFromRegion reuses the region's node: it keeps its id, moves to the new
      // centroid and is re-linked (its other edges go).
      frontier_node = *existing;
      GraphNode* node = graph.mutableNode(frontier_node);
      node->position = centroid;
      node->volume = der->polyhedron.volume();
    } else {
      frontier_node = graph.addFrontierNode(der_id, centroid, der->polyhedron.volume());
      result.added_frontier_nodes.push_back(frontier_node);
    }
    graph.setOnlyEdge(best_node, frontier_node, polylineLength(best.waypoints), best.waypoints);
  }

  // Frontier nodes of DERs that no longer exist.
  graph.nodesOfKind(NodeKind::Frontier, scratch.frontier_nodes);
  for (int id : scratch.frontier_nodes) {
    if (ders.find(graph.node(id)->der_id) == nullptr) {
      graph.removeNode(id);
      result.removed_frontier_nodes.push_back(id);
    }
  }
}

}  // namespace

TopologicalMapBuilder::TopologicalMapBuilder(const GraphParams& params) : params_(params) {}

TopologicalMapBuilder::Result TopologicalMapBuilder::addCoverage(
    const Eigen::Vector3d& p, int coverage_index, const PolyhedronSet& coverage,
    const DerSet& ders, const std::vector<int>& changed_ders, const OccupancyMap& map,
    TopologicalGraph& graph) {
  GraphScratch scratch;
  Result result;
  addCoverage(p, coverage_index, coverage, ders, changed_ders, map, graph, scratch, result);
  return result;
}

void TopologicalMapBuilder::addCoverage(const Eigen::Vector3d& p, int coverage_index,
                                        const PolyhedronSet& coverage, const DerSet& ders,
                                        const std::vector<int>& changed_ders,
                                        const OccupancyMap& map, TopologicalGraph& graph,
                                        GraphScratch& scratch, Result& out) {
  if (coverage_index < 0 || coverage_index >= coverage.size()) {
    // No polyhedron to add: only the frontier half of Algorithm 2 applies.
    updateFrontiers(p, ders, changed_ders, map, graph, scratch, out);
    return;
  }
  reset(out);
  const ConvexPolyhedron& poly = coverage[coverage_index];

  // Alg. 2, line 3: DeleteOverlapFrontierNodes — a frontier node whose centroid the new coverage
  // region contains has been explored.
  graph.nodesOfKind(NodeKind::Frontier, scratch.frontier_nodes);
  for (int id : scratch.frontier_nodes) {
    if (poly.contains(graph.node(id)->position)) {
      graph.removeNode(id);
      out.removed_frontier_nodes.push_back(id);
    }
  }

  // Alg. 2, line 4: Γ_c ← SurroundingCoverageNodes.
  graph.nodesWithin(p, params_.surrounding_radius, NodeKind::Coverage, scratch.surrounding);

  // Alg. 2, lines 5–11: CentroidOverlap → MergeNode. The new polyhedron stays in the coverage
  // set (it still marks known space for the frontier and the DERs) but the node keeps its own
  // region: a node that absorbed every merged polyhedron would grow along the robot's track
  // without bound, every later centroid would fall inside it, and the graph would collapse
  // into one node.
  for (const auto& [d2, id] : scratch.surrounding) {
    (void)d2;
    const GraphNode* node = graph.node(id);
    if (polyhedraContain(*node, poly.centroid(), coverage)) {
      out.merged = true;
      out.coverage_node = id;
      break;
    }
  }

  // Alg. 2, lines 12–16: addNode, SpatialOverlapNodes, addEdgeToNodes. Each edge carries a
  // collision-free path; an overlap without one gets no edge. (A new node: its map entries and
  // paths are new storage anyway.)
  if (!out.merged) {
    const int added = graph.addCoverageNode(p, coverage_index);
    out.coverage_node = added;
    for (const auto& [d2, id] : scratch.surrounding) {
      (void)d2;
      const GraphNode& other = *graph.node(id);
      if (!polyhedraOverlap(other, poly, coverage)) continue;
      std::vector<Eigen::Vector3d> path = coverageLinkPath(map, p, other.position, params_.astar);
      if (path.empty()) continue;
      const double cost = polylineLength(path);
      graph.addEdge(added, id, cost, std::move(path));
    }
  }

  // Alg. 2, lines 17–24, and the removal of vanished DERs.
  linkFrontiers(params_, p, ders, changed_ders, map, graph, &poly, scratch, out);
}

bool TopologicalMapBuilder::linkAlongTrack(int a, int b, const std::vector<Eigen::Vector3d>& track,
                                           const OccupancyMap& map,
                                           TopologicalGraph& graph) const {
  const GraphNode* node_a = graph.node(a);
  const GraphNode* node_b = graph.node(b);
  assert(node_a != nullptr && node_b != nullptr && !track.empty());
  if (node_a->kind != NodeKind::Coverage || node_b->kind != NodeKind::Coverage) return false;
  const std::vector<Eigen::Vector3d> head =
      coverageLinkPath(map, node_a->position, track.front(), params_.astar);
  const std::vector<Eigen::Vector3d> tail =
      coverageLinkPath(map, track.back(), node_b->position, params_.astar);
  if (head.empty() || tail.empty()) return false;
  std::vector<Eigen::Vector3d> path = head;
  auto append = [&path](const Eigen::Vector3d& x) {
    if ((x - path.back()).norm() > 1e-6) path.push_back(x);
  };
  // Excursions (out into a dead end and back) are cut: from each kept point the track resumes
  // at the last point that came back within kLoopJoin of it.
  constexpr double kLoopJoin = 0.75;  // m
  for (std::size_t i = 0; i < track.size();) {
    append(track[i]);
    std::size_t next = i + 1;
    for (std::size_t k = track.size() - 1; k > i + 1; --k) {
      if ((track[k] - track[i]).norm() <= kLoopJoin) {
        next = k + 1;
        break;
      }
    }
    i = next;
  }
  append(track.back());
  for (const Eigen::Vector3d& x : tail) append(x);
  // The flight cleared the walls by the vehicle's radius only; an edge must keep the planner's
  // clearance, or a route along it leaves no room for tracking error. Greedy line of sight then
  // drops the track's wiggles.
  std::vector<Eigen::Vector3d> straight{path.front()};
  for (std::size_t i = 0; i + 1 < path.size();) {
    std::size_t j = path.size() - 1;
    while (j > i + 1 && !straightLineFlyable(map, path[i], path[j], params_.astar.robot_radius)) --j;
    if (!straightLineFlyable(map, path[i], path[j], params_.astar.robot_radius)) return false;
    straight.push_back(path[j]);
    i = j;
  }
  path = std::move(straight);
  const double cost = polylineLength(path);
  if (const std::optional<GraphEdge> existing = graph.edge(a, b); existing && existing->cost <= cost) {
    return true;
  }
  graph.addEdge(a, b, cost, std::move(path));
  return true;
}

TopologicalMapBuilder::Result TopologicalMapBuilder::updateFrontiers(
    const Eigen::Vector3d& p, const DerSet& ders, const std::vector<int>& changed_ders,
    const OccupancyMap& map, TopologicalGraph& graph) {
  GraphScratch scratch;
  Result result;
  updateFrontiers(p, ders, changed_ders, map, graph, scratch, result);
  return result;
}

void TopologicalMapBuilder::updateFrontiers(const Eigen::Vector3d& p, const DerSet& ders,
                                            const std::vector<int>& changed_ders,
                                            const OccupancyMap& map, TopologicalGraph& graph,
                                            GraphScratch& scratch, Result& out) {
  reset(out);
  linkFrontiers(params_, p, ders, changed_ders, map, graph, nullptr, scratch, out);
  graph.nodesWithin(p, params_.surrounding_radius, NodeKind::Coverage, scratch.surrounding);
  if (!scratch.surrounding.empty()) out.coverage_node = scratch.surrounding.front().second;
}

}  // namespace topex
