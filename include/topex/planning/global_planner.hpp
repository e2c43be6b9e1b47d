#pragma once
// The global planner: Eq. (2) picks a frontier node anywhere in the graph; Algorithm 3 plans to
// it with A* over the graph that may also shortcut between unlinked nodes within σ ("planning
// through uncertainty") at γ × the cylinder A* cost.

#include "topex/graph/cylinder_astar.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/local_planner.hpp"

#include <Eigen/Core>

#include <limits>
#include <optional>
#include <vector>

namespace topex {

struct GlobalPlannerParams {
  double sigma = 12.0;       // σ, m: unlinked nodes within this distance are neighbours too
  double gamma = 1.5;        // γ, uncertainty penalty on the cylinder A* cost of such a link
  CylinderAstarParams astar;
};

// Eq. (2): argmax over frontier nodes of Volume / (Distance(N_f, p) + 1); Distance is the
// Euclidean distance. nullopt when the graph has no frontier node (exploration complete).
std::optional<FrontierChoice> selectGlobalFrontier(const TopologicalGraph& graph,
                                                   const Eigen::Vector3d& p);

// Eq. (2) with Distance measured along the graph: shortest edge-path cost from start_node (plus
// the robot's straight distance to it), frontier nodes as leaves; a frontier node the edges do
// not reach is scored at γ × its Euclidean distance, as Alg. 3 would shortcut to it. In a cave
// the Euclidean distance ranks a region behind a wall, 50 m round by the tunnels, next to one
// ahead in the same tunnel, and the robot swings between them.
std::optional<FrontierChoice> selectGlobalFrontierAlongGraph(const TopologicalGraph& graph,
                                                             const Eigen::Vector3d& p,
                                                             int start_node, double gamma);

struct GraphPath {
  std::vector<int> nodes;                  // start … goal
  std::vector<Eigen::Vector3d> waypoints;  // concatenated edge / shortcut paths
  double cost = std::numeric_limits<double>::infinity();
  int shortcuts = 0;                       // links taken through uncertainty (no graph edge)
  bool found() const { return !nodes.empty(); }
};

// Algorithm 3 from start_node to goal_node. Empty GraphPath when unreachable.
GraphPath planThroughUncertainty(const TopologicalGraph& graph, const OccupancyMap& map,
                                 int start_node, int goal_node,
                                 const GlobalPlannerParams& params);

}  // namespace topex
