#pragma once
// Return home over the topological graph: from the vehicle to a coverage node it can reach, along
// graph edges (Algorithm 3's graph search, without its shortcuts through uncertainty unless
// asked) to a coverage node the start can be reached from, then to the start. The coverage nodes
// are positions the robot has been at, and the edges between them paths it flew or planned
// through seen space, so the way home is the way it came, cut short where the map allows.

#include "topex/graph/cylinder_astar.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/global_planner.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace topex {

struct HomePlannerParams {
  // The legs off the graph (vehicle → entry node, exit node → start) by cylinder A* through
  // known free space only, when the straight leg is not clear.
  CylinderAstarParams join{.robot_radius = 0.5, .allow_unknown = false};
  double clearance = 0.4;     // m, kept from occupied cells on every leg (path_check_radius)
  double join_radius = 15.0;  // m, coverage nodes this close to the vehicle or start are joined
  int join_candidates = 4;    // of those, the nearest this many are tried at each end
  // false: graph edges only. true: also Alg. 3's shortcuts between unlinked nodes within σ.
  bool through_uncertainty = false;
  GlobalPlannerParams global;  // σ, γ and the A* of those shortcuts
  int max_edge_rechecks = 8;   // edges found blocked and left out before a pair is given up
  // When no node joins through known space at one end, join there through unknown space as the
  // goal planner's own A* does (unknown cells passable at a cost), rather than not going home.
  bool join_through_unknown = true;
};

struct HomePath {
  std::vector<Eigen::Vector3d> waypoints;  // the vehicle's position … the start
  std::vector<int> nodes;                  // graph nodes passed, entry … exit (empty: direct)
  double length = 0.0;                     // m, along the waypoints
  int blocked_edges = 0;                   // graph edges found blocked in the map and avoided
  bool joined_through_unknown = false;     // a leg off the graph crosses unknown space
  std::string failure;                     // why there is no path, when there is none
  bool found() const { return !waypoints.empty(); }
};

// Plans from `position` to `home` (both where the robot can be). Pure: the graph is not edited;
// blocked edges are left out of a private copy.
HomePath planHome(const TopologicalGraph& graph, const OccupancyMap& map,
                  const Eigen::Vector3d& position, const Eigen::Vector3d& home,
                  const HomePlannerParams& params = {});

// True when the straight leg a → b keeps `clearance` from occupied cells (samples within
// `clearance` of `skip_near`, where the robot already is, excepted), and, unless
// unknown_is_free, runs through known free cells only.
bool homeLegClear(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                  double clearance, bool unknown_is_free, const Eigen::Vector3d& skip_near);

}  // namespace topex
