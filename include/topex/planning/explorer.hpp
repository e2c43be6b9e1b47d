#pragma once
// The topological exploration planner of the paper, as one orchestrator: each step integrates a
// scan and, at the planning rate, runs coverage → frontier → DERs (Alg. 1) → graph (Alg. 2) →
// local planner (Eq. 1) or, at a dead end, global planner (Eq. 2, Alg. 3).

#include "topex/frontier/der_set.hpp"
#include "topex/frontier/frontier_points.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/graph/topological_map_builder.hpp"
#include "topex/mapping/coverage_polyhedron.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex/planning/global_planner.hpp"
#include "topex/planning/local_planner.hpp"

#include <Eigen/Core>

#include <map>
#include <set>
#include <vector>

namespace topex {

struct ExplorerParams {
  MapParams map;
  CoverageParams coverage;
  FrontierParams frontier;
  DerParams der;
  GraphParams graph;
  LocalPlannerParams local;
  GlobalPlannerParams global;
  // A* from the robot to the chosen goal: extra clearance absorbs the controller's corner
  // cutting, and climbs or descents close ahead need known space round the body.
  CylinderAstarParams path{.robot_radius = 0.6, .body_radius = 0.45};
  double start_free_radius = 1.0;  // m, assumed free round the first pose (the vehicle is there)
  double planning_period = 0.5;      // s, Algorithms 1–3 run at this rate; scans between only map
  double coverage_spacing = 2.0;     // m, a new coverage polyhedron once the robot moved this far
  double goal_reached_distance = 1.5;  // m, a goal this close counts as reached
  double goal_continuation_radius = 6.0;  // m, a covered goal's successor within this is followed
  int max_goal_failures = 5;         // planning failures before a region is given up
  // m, clearance the remaining path must keep as the map grows. Smaller than the planning
  // clearance: the check is there to catch what was seen since (a wall across the path), and
  // the map's conservative sphere test would otherwise fail paths the planner just made.
  double path_check_radius = 0.4;
  double track_spacing = 0.5;  // m, spacing of the flown track kept for edges between nodes
};

class Explorer final : public ExplorationPlanner {
 public:
  explicit Explorer(const ExplorerParams& params = {});

  std::string name() const override { return "topo"; }
  PlanOutput step(const Scan& scan, const Pose& pose, double time) override;
  const OccupancyMap& map() const override { return map_; }
  const TopologicalGraph* graph() const override { return &graph_; }

  const PolyhedronSet& coverage() const { return coverage_; }
  const DerSet& ders() const { return ders_; }
  int currentCoverageNode() const { return current_node_; }
  const ExplorerParams& params() const { return params_; }

 private:
  void updateTopology(const Eigen::Vector3d& p);
  void relinkUnlinked(const Eigen::Vector3d& p);
  Eigen::Vector3d viewpointOf(int frontier_node) const;
  bool goalStillValid(const Eigen::Vector3d& p) const;
  bool pathBlocked(const Eigen::Vector3d& p) const;
  bool flyable(const Path& path, const Eigen::Vector3d& p) const;
  bool legClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p,
                bool unknown_is_free) const;
  bool polylineClear(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p) const;
  bool segmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& p) const;
  std::vector<Eigen::Vector3d> shortcut(std::vector<Eigen::Vector3d> path,
                                        const Eigen::Vector3d& p) const;
  bool chooseGoal(const Eigen::Vector3d& p);
  bool planLocal(const Eigen::Vector3d& p);
  bool planGlobal(const Eigen::Vector3d& p);
  void setAside(int frontier_node);
  bool linkAllRegions();
  bool continueToward(const Eigen::Vector3d& p, const Eigen::Vector3d& old_goal);
  bool routeTo(const Eigen::Vector3d& p, int frontier_node);
  bool replanToGoal(const Eigen::Vector3d& p);
  void updateHeading(const Eigen::Vector3d& p);

  ExplorerParams params_;
  OccupancyMap map_;
  CoveragePolyhedronBuilder coverage_builder_;
  PolyhedronSet coverage_;
  DerSet ders_;
  TopologicalGraph graph_;
  TopologicalMapBuilder graph_builder_;

  std::vector<Eigen::Vector3d> frontier_buffer_;  // frontier points gathered since the last plan
  double last_plan_time_ = -1e9;
  bool have_coverage_ = false;
  Eigen::Vector3d last_coverage_position_ = Eigen::Vector3d::Zero();
  int current_node_ = -1;
  // Where the robot flew since current_node_ became the current node, every track_spacing.
  std::vector<Eigen::Vector3d> track_;

  Eigen::Vector3d heading_ = Eigen::Vector3d::Zero();  // ψ, current exploration direction
  Eigen::Vector3d heading_anchor_ = Eigen::Vector3d::Zero();
  bool have_anchor_ = false;

  int goal_node_ = -1;        // frontier node being flown to, -1 = none
  int goal_der_ = -1;
  std::string mode_;
  std::vector<Eigen::Vector3d> path_;
  std::set<int> given_up_ders_;  // DERs reached or unreachable without being covered
  std::map<int, int> failures_;  // DER → times no path to it was found
  PlannerStatus status_ = PlannerStatus::Starting;
  bool started_ = false;
};

}  // namespace topex
