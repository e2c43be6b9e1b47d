#include "topex/planning/home_planner.hpp"

#include <algorithm>
#include <cmath>
#include <optional>
#include <utility>

namespace topex {

bool homeLegClear(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  double clearance, bool unknown_is_free, const Eigen::Vector3d& skip_near) {
  if (!map.isSegmentFree(a, b, unknown_is_free)) return false;
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / map.resolution())));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(i) / samples);
    if ((q - skip_near).norm() < clearance) continue;  // where the robot is already
    if (!map.isSphereClear(q, clearance, /*unknown_is_free=*/true)) return false;
  }
  return true;
}

namespace {

using Polyline = std::vector<Eigen::Vector3d>;

struct Context {
  const OccupancyMap& map;
  const HomePlannerParams& params;
  const Eigen::Vector3d& position;
  bool unknown_ok = false;  // legs off the graph may cross unknown space
};

bool polylineClear(const Context& c, const Polyline& path, bool unknown_is_free) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    if (!homeLegClear(c.map, path[i - 1], path[i], c.params.clearance, unknown_is_free,
                      c.position)) {
      return false;
    }
  }
  return true;
}

// A leg from `from` to a node: straight when clear, else cylinder A*; through known space unless
// c.unknown_ok. nullopt when neither.
std::optional<Polyline> joinLeg(const Context& c, const Eigen::Vector3d& from,
                                const Eigen::Vector3d& to) {
  if (homeLegClear(c.map, from, to, c.params.clearance, c.unknown_ok, c.position)) {
    return Polyline{from, to};
  }
  CylinderAstarParams astar = c.params.join;
  astar.allow_unknown = astar.allow_unknown || c.unknown_ok;
  Path path = cylinderAstar(c.map, from, to, astar);
  if (!path.found()) return std::nullopt;
  Polyline leg = std::move(path.waypoints);
  if ((leg.front() - from).norm() > 1e-9) leg.insert(leg.begin(), from);
  // A* stops within its goal tolerance: finish on the node itself when that last bit is clear.
  if ((leg.back() - to).norm() > 1e-9) leg.push_back(to);
  if (!polylineClear(c, leg, c.unknown_ok)) return std::nullopt;
  return leg;
}

struct Joined {
  int node = -1;
  Polyline leg;  // from the end point (vehicle or start) to the node
};

// The nearest coverage nodes to `at` that a leg from `at` reaches, nearest first.
std::vector<Joined> reachableNodes(const Context& c, const TopologicalGraph& graph,
                                   const Eigen::Vector3d& at) {
  std::vector<Joined> out;
  for (int id : graph.nodesWithin(at, c.params.join_radius, NodeKind::Coverage)) {
    if (static_cast<int>(out.size()) >= c.params.join_candidates) break;
    if (std::optional<Polyline> leg = joinLeg(c, at, graph.node(id)->position)) {
      out.push_back(Joined{id, std::move(*leg)});
    }
  }
  return out;
}

void append(Polyline& out, const Polyline& more) {
  for (const Eigen::Vector3d& x : more) {
    if (!out.empty() && (out.back() - x).norm() < 1e-6) continue;
    out.push_back(x);
  }
}

// Greedy line of sight through known space: the legs of a route joined end to end double back
// at the nodes (the robot is often past its nearest node already).
Polyline shortcut(const Context& c, const Polyline& path) {
  constexpr std::size_t kWindow = 64;  // bounds the work on long edge paths
  if (path.size() < 3) return path;
  Polyline out{path.front()};
  std::size_t i = 0;
  while (i + 1 < path.size()) {
    std::size_t j = std::min(path.size() - 1, i + kWindow);
    while (j > i + 1 && !homeLegClear(c.map, path[i], path[j], c.params.clearance,
                                      /*unknown_is_free=*/false, c.position)) {
      --j;
    }
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

double length(const Polyline& path) {
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  return total;
}

}  // namespace

HomePath planHome(const TopologicalGraph& graph, const OccupancyMap& map,
                  const Eigen::Vector3d& position, const Eigen::Vector3d& home,
                  const HomePlannerParams& params) {
  HomePath result;
  const Context c{map, params, position};
  const Context loose{map, params, position, /*unknown_ok=*/true};
  auto finish = [&](Polyline path, std::vector<int> nodes) {
    result.waypoints = shortcut(c, path);
    result.nodes = std::move(nodes);
    result.length = length(result.waypoints);
    result.failure.clear();
    return result;
  };

  if ((home - position).norm() <= params.join_radius &&
      homeLegClear(map, position, home, params.clearance, /*unknown_is_free=*/false, position)) {
    return finish({position, home}, {});
  }

  auto joined = [&](const Eigen::Vector3d& at) {
    std::vector<Joined> nodes = reachableNodes(c, graph, at);
    if (nodes.empty() && params.join_through_unknown && !graph.nodes().empty()) {
      nodes = reachableNodes(loose, graph, at);
      if (!nodes.empty()) result.joined_through_unknown = true;
    }
    return nodes;
  };
  const std::vector<Joined> entries = joined(position);
  if (entries.empty()) {
    result.failure = "no coverage node reachable from the vehicle";
    return result;
  }
  const std::vector<Joined> exits = joined(home);
  if (exits.empty()) {
    result.failure = "no coverage node the start can be reached from";
    return result;
  }

  // Alg. 3's search over the graph; σ = 0 leaves only the edges (and nodes at the same spot).
  GlobalPlannerParams search = params.global;
  if (!params.through_uncertainty) search.sigma = 0.0;
  TopologicalGraph pruned = graph;  // blocked edges leave this copy only
  for (const Joined& entry : entries) {
    for (const Joined& exit : exits) {
      for (int attempt = 0; attempt <= params.max_edge_rechecks; ++attempt) {
        const GraphPath route =
            planThroughUncertainty(pruned, map, entry.node, exit.node, search);
        if (!route.found()) break;
        // Edges were checked when they were made; what was seen since may close them.
        bool blocked = false;
        for (std::size_t k = 0; k + 1 < route.nodes.size(); ++k) {
          // A shortcut (no edge) was planned on this very map just now.
          const std::optional<GraphEdge> e = pruned.edge(route.nodes[k], route.nodes[k + 1]);
          if (!e) continue;
          const Polyline edge_path =
              !e->path.empty() ? e->path
                               : Polyline{pruned.node(route.nodes[k])->position,
                                          pruned.node(route.nodes[k + 1])->position};
          if (!polylineClear(c, edge_path, /*unknown_is_free=*/true)) {
            pruned.removeEdge(route.nodes[k], route.nodes[k + 1]);
            ++result.blocked_edges;
            blocked = true;
            break;
          }
        }
        if (blocked) continue;
        Polyline path = entry.leg;
        append(path, route.waypoints);
        append(path, Polyline(exit.leg.rbegin(), exit.leg.rend()));
        return finish(std::move(path), route.nodes);
      }
    }
  }
  result.failure = "no route over the graph between the vehicle's and the start's nodes";
  return result;
}

}  // namespace topex
