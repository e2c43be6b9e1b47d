#pragma once
// Peer planner for the exploration benchmark: classic nearest-frontier exploration (B. Yamauchi,
// "A frontier-based approach for autonomous exploration", CIRA 1997) in 3D on the occupancy map.
// Frontier cells are known free cells with an unknown 6-neighbour; they are clustered, and the
// robot flies to the nearest reachable cluster (path cost by A*), re-planning when it gets there,
// when the cluster has been seen, or when the path is blocked.

#include "topex/graph/cylinder_astar.hpp"
#include "topex/mapping/map_params.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/exploration_planner.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <string>
#include <unordered_set>
#include <vector>

namespace topex {

struct FrontierPlannerParams {
  MapParams map;
  // A* from the robot to a frontier, as Explorer's: extra clearance for the controller's corner
  // cutting; climbs and descents close ahead need known space round the body.
  CylinderAstarParams path{.robot_radius = 0.6, .body_radius = 0.45, .goal_tolerance = 1.0};
  // When that search fails (on a long way round through unknown space it runs out of
  // expansions), the same search through known free space only, where the frontier cell and
  // the way the robot came are.
  CylinderAstarParams known_path{.radius_factor = 1.0,
                                 .robot_radius = 0.6,
                                 .allow_unknown = false,
                                 .goal_tolerance = 1.0,
                                 .max_expansions = 100000};
  double start_free_radius = 1.0;   // m, assumed free round the first pose (the vehicle is there)
  double planning_period = 1.0;     // s, frontier detection and goal checks run at this rate
  // Frontiers are detected on a lattice of this spacing (a sub-sample of the map: every boundary
  // between free and unknown regions thicker than one spacing shows on it).
  double frontier_stride = 0.4;     // m
  // Region re-scanned round the robot each period: the map only changes within ζ_detect of the
  // sensor, so cells outside it keep their cached frontier state.
  double search_half_xy = 16.0;     // m, ζ_detect (15 m) + margin
  double search_half_z = 4.5;       // m, 15 m · tan 15° + margin
  // A frontier cell this close to an occupied cell is a gap between LiDAR rings on a wall that
  // was seen, not a way into unknown space.
  double wall_clearance = 0.4;      // m
  // The same for a cell whose unknown neighbours are only above or below it: the ±15° LiDAR's
  // rings meet a floor or ceiling at a grazing angle, metres apart, so the gaps between its hits
  // there are wider than on a wall.
  double floor_gap_clearance = 1.0; // m
  int min_cluster_cells = 10;       // clusters smaller than this are noise
  double goal_reached_distance = 1.0;  // m, a target this close (or the path's end) is reached
  double goal_seen_radius = 1.0;    // m, a target with no frontier cell this close has been seen
  // A frontier reached but not cleared is unobservable from there: its cells (those within
  // goal_seen_radius of the target and the frontier cells joined to them within
  // blacklist_radius) are ignored from then on, and so are floor and ceiling cells (see
  // floor_gap_clearance) that show within blacklist_radius of it later, as more of that floor is
  // seen. Other cells that show there later are taken: a way on found after the failure.
  // (Earlier every lattice cell within blacklist_radius was ignored for good, which shut real
  // openings next to an unobservable patch: cave seed 1 stopped at 26 %.)
  double blacklist_radius = 3.0;    // m
  int max_goal_failures = 3;        // A* failures (or blocked paths) before a target is ignored
  double failure_period = 5.0;      // s, failures of one target count at most this often
  // Yamauchi's rule: a destination the robot gets no progress_step nearer to in
  // progress_timeout is inaccessible (re-plans to within progress_radius of it keep the record).
  double progress_timeout = 30.0;   // s
  double progress_step = 0.5;       // m
  double progress_radius = 2.0;     // m, also the cell size blocked paths are counted on
  int max_astar_candidates = 8;     // clusters tried per goal choice, nearest (Euclidean) first
  double path_check_radius = 0.45;  // m, clearance the remaining path keeps as the map grows
  // A* treats unknown space as free and may end its path on the frontier cell, next to a floor
  // not seen yet (the T test's robot hit one): the path ends instead at its last point within
  // goal_backoff of the end that keeps goal_clearance (the vehicle's 0.4 m + half a cell's
  // diagonal) from everything not known free.
  double goal_clearance = 0.6;      // m
  double goal_backoff = 2.0;        // m
};

class FrontierPlanner final : public ExplorationPlanner {
 public:
  explicit FrontierPlanner(const FrontierPlannerParams& params = {});

  std::string name() const override { return "frontier"; }
  PlanOutput step(const Scan& scan, const Pose& pose, double time) override;
  const OccupancyMap& map() const override { return map_; }

  // The frontier cells found so far (lattice points, world frame), and their clusters.
  std::vector<Eigen::Vector3d> frontierCells() const;
  std::vector<std::vector<Eigen::Vector3d>> clusters() const;
  // Re-detects the frontier cells in the search region round `center` (done by step() at the
  // planning rate; public for tests that build the map by hand).
  void updateFrontier(const Eigen::Vector3d& center);
  OccupancyMap& mutableMap() { return map_; }
  const FrontierPlannerParams& params() const { return params_; }

 private:
  using Key = std::uint64_t;
  Key keyOf(const Eigen::Vector3i& cell) const;
  Eigen::Vector3i cellOf(Key key) const;
  Eigen::Vector3d pointOf(const Eigen::Vector3i& cell) const;
  bool blacklisted(Key key) const { return blocked_.count(key) > 0; }
  std::vector<std::vector<Key>> clusterKeys() const;
  bool nearUnobservable(const Eigen::Vector3d& x) const;
  bool frontierNear(const Eigen::Vector3d& x, double radius) const;
  bool chooseGoal(const Eigen::Vector3d& p);
  void clearEnd(std::vector<Eigen::Vector3d>& path) const;
  void blacklistFrontier(const Eigen::Vector3d& x);

  FrontierPlannerParams params_;
  OccupancyMap map_;
  std::unordered_set<Key> frontier_;
  std::vector<Eigen::Vector3d> unobservable_;  // targets reached but not cleared
  std::unordered_set<Key> blocked_;  // lattice cells never again taken as frontier
  struct Failures {
    int count;
    double last_time;  // s, when the last counted failure was
  };
  std::map<Key, Failures> failures_;  // target lattice cell → A* failures
  std::map<Key, Failures> blocked_failures_;  // progress_radius cell → blocked paths to it
  double now_ = 0.0;                  // s, time of the current step
  std::vector<Eigen::Vector3d> path_;
  Eigen::Vector3d target_ = Eigen::Vector3d::Zero();
  bool have_goal_ = false;
  bool path_changed_ = false;
  double last_plan_time_ = -1e9;
  Eigen::Vector3d progress_target_ = Eigen::Vector3d::Constant(1e9);
  double progress_best_ = 0.0;
  double progress_time_ = 0.0;
  PlannerStatus status_ = PlannerStatus::Starting;
  bool started_ = false;
};

}  // namespace topex
