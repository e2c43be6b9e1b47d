#include "topex/planning/explorer.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace topex {

namespace {

// Drops the waypoints the robot has already passed: the path then starts at the waypoint
// segment closest to p.
void trimPassed(std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p) {
  if (path.size() < 2) return;
  size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d ab = path[i + 1] - path[i];
    const double t = std::clamp((p - path[i]).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    const double d = (path[i] + t * ab - p).norm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  path.erase(path.begin(), path.begin() + static_cast<long>(best));
}

}  // namespace

Explorer::Explorer(const ExplorerParams& params)
    : params_(params),
      map_(params.map),
      coverage_builder_(params.coverage),
      ders_(params.der),
      graph_builder_(params.graph) {}

PlanOutput Explorer::step(const Scan& scan, const Pose& pose, double time) {
  const Eigen::Vector3d& p = pose.position;
  assert(p.allFinite());
  if (!started_) {
    // The vehicle occupies its start: nothing solid is there, seen or not.
    map_.markFree(p, params_.start_free_radius);
    started_ = true;
  }
  map_.insertScan(scan.points, scan.origin);
  // §IV-A.2: frontier points come from the raw scans; they are clustered at the planning rate.
  const std::vector<Eigen::Vector3d> fresh =
      extractFrontierPoints(scan.points, scan.origin, coverage_, params_.frontier);
  frontier_buffer_.insert(frontier_buffer_.end(), fresh.begin(), fresh.end());
  updateHeading(p);
  if (track_.empty() || (p - track_.back()).norm() >= params_.track_spacing) track_.push_back(p);

  PlanOutput out;
  const std::vector<Eigen::Vector3d> previous_path = path_;
  if (time - last_plan_time_ >= params_.planning_period) {
    last_plan_time_ = time;
    updateTopology(p);
    const bool valid = goalStillValid(p), blocked = pathBlocked(p);
    if (!valid || blocked) {
      bool ok = valid && replanToGoal(p);
      if (!ok) ok = chooseGoal(p);
      if (!ok && graph_.numNodes(NodeKind::Frontier) == 0 && linkAllRegions()) ok = chooseGoal(p);
      if (!ok) {
        path_.clear();
        goal_node_ = -1;
        goal_der_ = -1;
        mode_.clear();
      }
    }
    if (have_coverage_ && graph_.numNodes(NodeKind::Frontier) == 0 && goal_node_ < 0) {
      status_ = PlannerStatus::Complete;
    } else if (goal_node_ >= 0) {
      status_ = PlannerStatus::Exploring;
    }
  }
  // Any re-plan counts, even one to the same goal with as many waypoints: the vehicle must drop
  // a path the planner found blocked. Trimming passed waypoints alone is no change.
  out.path_changed = path_ != previous_path;
  trimPassed(path_, p);
  out.status = status_;
  out.path = path_;
  if (!path_.empty()) out.goal = path_.back();
  out.mode = mode_;
  return out;
}

void Explorer::updateHeading(const Eigen::Vector3d& p) {
  // ψ is the direction travelled over the last couple of metres, so hovering noise does not
  // flip it.
  if (!have_anchor_) {
    heading_anchor_ = p;
    have_anchor_ = true;
    return;
  }
  const Eigen::Vector3d moved = p - heading_anchor_;
  if (moved.norm() >= 2.0) {
    heading_ = moved.normalized();
    heading_anchor_ = p;
  }
}

void Explorer::updateTopology(const Eigen::Vector3d& p) {
  std::vector<int> changed;
  int new_index = -1;
  if (!have_coverage_ || (p - last_coverage_position_).norm() >= params_.coverage_spacing) {
    if (std::optional<ConvexPolyhedron> poly = coverage_builder_.build(map_, p)) {
      const DerSet::Pruned pruned = ders_.pruneCovered(*poly);
      changed = pruned.changed;
      new_index = coverage_.add(std::move(*poly));
      have_coverage_ = true;
      last_coverage_position_ = p;
    }
  }
  // Points gathered before the new polyhedron existed may now be covered.
  std::vector<Eigen::Vector3d> frontier;
  frontier.reserve(frontier_buffer_.size());
  for (const Eigen::Vector3d& q : frontier_buffer_) {
    if (!coverage_.containsAny(q, params_.frontier.coverage_margin)) frontier.push_back(q);
  }
  frontier_buffer_.clear();
  if (have_coverage_) {
    const std::vector<int> updated = ders_.update(frontier, map_, coverage_);  // Alg. 1
    changed.insert(changed.end(), updated.begin(), updated.end());
  }
  std::sort(changed.begin(), changed.end());
  changed.erase(std::unique(changed.begin(), changed.end()), changed.end());
  std::erase_if(changed, [&](int id) { return given_up_ders_.count(id) > 0; });

  if (new_index >= 0) {  // Alg. 2
    TopologicalMapBuilder::Result result =
        graph_builder_.addCoverage(p, new_index, coverage_, ders_, changed, map_, graph_);
    const int previous = current_node_;
    current_node_ = result.coverage_node;
    if (previous >= 0 && previous != current_node_ && graph_.node(previous) != nullptr) {
      // The robot flew from one node's region into another's: that flight is an edge, whether
      // or not their polyhedra overlapped when the later node was made.
      if (track_.empty() || (p - track_.back()).norm() > 1e-9) track_.push_back(p);
      graph_builder_.linkAlongTrack(previous, current_node_, track_, map_, graph_);
    }
    if (previous != current_node_) track_.assign(1, p);
    // A new coverage node is a new place to link from: regions that no node could reach
    // before get another try.
    if (!result.merged) relinkUnlinked(p);
  } else if (current_node_ >= 0) {
    graph_builder_.updateFrontiers(p, ders_, changed, map_, graph_);
  }
  for (int der : given_up_ders_) {
    if (std::optional<int> node = graph_.frontierNodeOfDer(der)) graph_.removeNode(*node);
  }
}

Eigen::Vector3d Explorer::viewpointOf(int frontier_node) const {
  // The link's A* path ends where the robot can be to see the region (its centroid, or a point
  // pulled out of the obstacle the centroid lies in).
  for (int other : graph_.neighbours(frontier_node)) {
    if (std::optional<GraphEdge> e = graph_.edge(other, frontier_node); e && !e->path.empty()) {
      return e->path.back();
    }
  }
  return graph_.node(frontier_node)->position;
}

void Explorer::relinkUnlinked(const Eigen::Vector3d& p) {
  std::vector<int> unlinked;
  for (const auto& [id, der] : ders_.regions()) {
    if (given_up_ders_.count(id) || graph_.frontierNodeOfDer(id)) continue;
    if ((der.polyhedron.centroid() - p).norm() <= params_.graph.max_frontier_link) {
      unlinked.push_back(id);
    }
  }
  if (!unlinked.empty()) graph_builder_.updateFrontiers(p, ders_, unlinked, map_, graph_);
}

bool Explorer::goalStillValid(const Eigen::Vector3d& p) const {
  if (goal_node_ < 0 || path_.empty()) return false;
  const GraphNode* node = graph_.node(goal_node_);
  // The goal's frontier node is deleted once a coverage polyhedron contains its centroid.
  if (node == nullptr || node->kind != NodeKind::Frontier || node->der_id != goal_der_) return false;
  return (path_.back() - p).norm() > params_.goal_reached_distance;
}

bool Explorer::segmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& p) const {
  // Samples closer to the robot than this are where it already is: a robot that drifted near a
  // wall must still be able to fly away from it.
  constexpr double kSkipNearRobot = 0.8;
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / map_.resolution())));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(i) / samples);
    const double d = (q - p).norm();
    if (d < kSkipNearRobot) continue;
    if (!map_.isSphereClear(q, params_.path_check_radius, /*unknown_is_free=*/true)) return false;

  }
  return true;
}

bool Explorer::legClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& p, bool unknown_is_free) const {
  // A new straight leg gets the planner's clearance, not the looser re-check's: a position
  // controller cuts the corners between legs, and a leg that grazes a wall leaves no room.
  if (!map_.isSegmentFree(a, b, unknown_is_free)) return false;
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / map_.resolution())));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(i) / samples);
    if ((q - p).norm() < 0.5 * params_.path.robot_radius) continue;  // where the robot is now
    if (!map_.isSphereClear(q, params_.path.robot_radius, /*unknown_is_free=*/true)) return false;
  }
  return !steepThroughUnknown(map_, a, b, params_.path.unknown_max_slope_deg,
                              params_.path.body_radius, p, params_.path.body_range);
}

bool Explorer::polylineClear(const std::vector<Eigen::Vector3d>& path,
                             const Eigen::Vector3d& p) const {
  for (size_t i = 1; i < path.size(); ++i) {
    if (!segmentClear(path[i - 1], path[i], p)) return false;
    // Climbs and descents need known space round the body (see CylinderAstarParams).
    if (steepThroughUnknown(map_, path[i - 1], path[i], params_.path.unknown_max_slope_deg,
                            params_.path.body_radius, p, params_.path.body_range)) {
      return false;
    }
  }
  return true;
}

bool Explorer::flyable(const Path& path, const Eigen::Vector3d& p) const {
  // A path the re-check would call blocked at once would be re-planned every period, and the
  // robot would dither in place: such a path counts as no path.
  if (!path.found()) return false;
  std::vector<Eigen::Vector3d> ahead{p};
  ahead.insert(ahead.end(), path.waypoints.begin(), path.waypoints.end());
  return polylineClear(ahead, p);
}

bool Explorer::pathBlocked(const Eigen::Vector3d& p) const {
  if (path_.empty()) return false;
  std::vector<Eigen::Vector3d> ahead{p};
  ahead.insert(ahead.end(), path_.begin(), path_.end());
  return !polylineClear(ahead, p);
}

std::vector<Eigen::Vector3d> Explorer::shortcut(std::vector<Eigen::Vector3d> path,
                                                const Eigen::Vector3d& p) const {
  // Greedy line of sight: joining edge paths end to end leaves detours and reversals (back to a
  // node, then on) that a position controller would cut across.
  if (path.size() < 3) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = path.size() - 1;
    while (j > i + 1 && !legClear(path[i], path[j], p, /*unknown_is_free=*/true)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

bool Explorer::chooseGoal(const Eigen::Vector3d& p) {
  // A goal that was reached (or abandoned) without its region being covered would be chosen
  // again forever; give it up.
  if (goal_der_ >= 0 && !path_.empty() && (path_.back() - p).norm() <= params_.goal_reached_distance &&
      graph_.frontierNodeOfDer(goal_der_)) {
    given_up_ders_.insert(goal_der_);
    graph_.removeNode(*graph_.frontierNodeOfDer(goal_der_));
  }
  const bool had_goal = goal_node_ >= 0 && !path_.empty();
  const Eigen::Vector3d old_goal = had_goal ? path_.back() : p;
  goal_node_ = -1;
  goal_der_ = -1;
  if (current_node_ < 0) return false;
  // The goal's region was covered before the robot got there, and the frontier moved on: keep
  // the intent and follow it (a dead-end's end wall, the far part of a hall), instead of letting
  // Eq. (1) swing the robot back and forth between two far frontiers.
  if (had_goal && (old_goal - p).norm() > params_.goal_reached_distance && continueToward(p, old_goal)) {
    return true;
  }
  if (planLocal(p)) return true;
  return planGlobal(p);
}

bool Explorer::continueToward(const Eigen::Vector3d& p, const Eigen::Vector3d& old_goal) {
  int best = -1;
  double best_d = params_.goal_continuation_radius;
  for (int id : graph_.nodesOfKind(NodeKind::Frontier)) {
    const double d = (graph_.node(id)->position - old_goal).norm();
    if (d <= best_d) {
      best_d = d;
      best = id;
    }
  }
  if (best < 0) return false;
  Path path = cylinderAstar(map_, p, viewpointOf(best), params_.path);
  if (!flyable(path, p)) return false;
  goal_node_ = best;
  goal_der_ = graph_.node(best)->der_id;
  path_ = std::move(path.waypoints);
  mode_ = "local";
  return true;
}

bool Explorer::planLocal(const Eigen::Vector3d& p) {
  // Eq. (1) among the frontier nodes attached to the current coverage node; a candidate the
  // robot cannot reach from where it is now is set aside and the next best tried.
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::optional<FrontierChoice> choice =
        selectLocalFrontier(graph_, current_node_, p, heading_, params_.local);
    if (!choice) return false;
    const GraphNode* node = graph_.node(choice->node);
    Path path = cylinderAstar(map_, p, viewpointOf(choice->node), params_.path);
    if (flyable(path, p)) {
      goal_node_ = choice->node;
      goal_der_ = node->der_id;
      path_ = std::move(path.waypoints);
      mode_ = "local";
      return true;
    }
    setAside(choice->node);
  }
  return false;
}

void Explorer::setAside(int frontier_node) {
  // Unreachable from here and now: off the graph until its region changes or a new coverage
  // node links it again; given up for good after repeated failures.
  const int der = graph_.node(frontier_node)->der_id;
  if (++failures_[der] >= params_.max_goal_failures) given_up_ders_.insert(der);
  graph_.removeNode(frontier_node);
}

bool Explorer::linkAllRegions() {
  // Before declaring completion, every region not given up gets one more try from the coverage
  // nodes around it.
  for (const auto& [id, der] : ders_.regions()) {
    if (given_up_ders_.count(id) || graph_.frontierNodeOfDer(id)) continue;
    graph_builder_.updateFrontiers(der.polyhedron.centroid(), ders_, {id}, map_, graph_);
    if (!graph_.frontierNodeOfDer(id)) given_up_ders_.insert(id);
  }
  return graph_.numNodes(NodeKind::Frontier) > 0;
}

bool Explorer::planGlobal(const Eigen::Vector3d& p) {
  // Dead end: Eq. (2) picks the goal, Alg. 3 plans to it through uncertainty.
  for (int attempt = 0; attempt < 6; ++attempt) {
    const std::optional<FrontierChoice> choice = selectGlobalFrontierAlongGraph(graph_, p, current_node_, params_.global.gamma);
    if (!choice) return false;
    if (routeTo(p, choice->node)) return true;
    setAside(choice->node);
  }
  return false;
}

bool Explorer::routeTo(const Eigen::Vector3d& p, int frontier_node) {
  for (int attempt = 0; attempt < 4; ++attempt) {
    GraphPath route =
        planThroughUncertainty(graph_, map_, current_node_, frontier_node, params_.global);
    if (!route.found()) return false;
    // Join the robot to the route: straight onto the farthest of its first waypoints in plain
    // sight through known space, so a robot already past the first node does not fly back to
    // it; else by A* to the first node (within a coverage spacing or so of it).
    std::vector<Eigen::Vector3d> waypoints{p};
    std::size_t join = route.waypoints.size();
    for (std::size_t k = 0; k < route.waypoints.size(); ++k) {
      const Eigen::Vector3d& w = route.waypoints[k];
      if ((w - p).norm() > params_.goal_continuation_radius) break;
      if (legClear(p, w, p, /*unknown_is_free=*/false)) join = k;
    }
    if (join == route.waypoints.size()) {
      Path lead = cylinderAstar(map_, p, graph_.node(current_node_)->position, params_.path);
      if (lead.found()) waypoints = std::move(lead.waypoints);
      join = 0;
    }
    for (std::size_t k = join; k < route.waypoints.size(); ++k) {
      const Eigen::Vector3d& w = route.waypoints[k];
      if ((w - waypoints.back()).norm() > 1e-6) waypoints.push_back(w);
    }
    waypoints = shortcut(std::move(waypoints), p);
    if (!polylineClear(waypoints, p)) {
      // An edge checked when it was made may have been closed off by what was seen since: such
      // edges leave the graph and the route is planned again. A route blocked elsewhere (the
      // lead-in, a fresh shortcut) is not retried.
      bool removed_edge = false;
      for (size_t k = 0; k + 1 < route.nodes.size(); ++k) {
        const std::optional<GraphEdge> e = graph_.edge(route.nodes[k], route.nodes[k + 1]);
        if (e && !polylineClear(e->path, p)) {
          graph_.removeEdge(route.nodes[k], route.nodes[k + 1]);
          removed_edge = true;
        }
      }
      if (removed_edge) continue;
      return false;
    }
    goal_node_ = frontier_node;
    goal_der_ = graph_.node(frontier_node)->der_id;
    path_ = std::move(waypoints);
    mode_ = route.shortcuts > 0 ? "global-uncertain" : "global";
    return true;
  }
  return false;
}

bool Explorer::replanToGoal(const Eigen::Vector3d& p) {
  // The goal stands; only the way there is blocked. Keeping the goal is the point of the
  // method's high-level intents: no flip-flopping between goals as the robot moves.
  if (mode_ == "local") {
    Path path = cylinderAstar(map_, p, viewpointOf(goal_node_), params_.path);
    if (!flyable(path, p)) return false;
    path_ = std::move(path.waypoints);
    return true;
  }
  return current_node_ >= 0 && routeTo(p, goal_node_);
}

}  // namespace topex
