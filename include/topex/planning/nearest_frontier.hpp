#pragma once
// Nearest-frontier exploration (B. Yamauchi, "A frontier-based approach for autonomous
// exploration", CIRA 1997) in 3D on an occupancy map its owner keeps: the frontier cells (known
// free cells with an unknown 6-neighbour), their clusters, the nearest reachable one as the goal
// and the path to it. The frontier peer planner is this on its own map; the topological
// explorer's closing sweep is this on the explorer's map, once its own method finds nothing.

#include "topex/graph/cylinder_astar.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/exploration_planner.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <map>
#include <optional>
#include <unordered_set>
#include <vector>

namespace topex {

struct NearestFrontierParams {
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
  // With stall_goals > 0, exploration is complete once that many goals in a row were reached,
  // seen or given up having added less than stall_min_gain each to the map's known free
  // volume: what is left is gaps between the LiDAR's rings on walls seen at a grazing angle,
  // a flight for a few cells each (the closing sweep on the tunnels flew from one to the next
  // until the time limit). A goal's gain counts from when it was chosen, over the re-plans of
  // blocked paths after it. 0: every cluster is flown to.
  int stall_goals = 0;
  double stall_min_gain = 10.0;     // m³
};

class NearestFrontier {
 public:
  explicit NearestFrontier(const NearestFrontierParams& params = {});

  // Every scan, after `map` took it, with the robot at p: checks the path against the map, and
  // at the planning rate (or when the path is blocked) detects the frontier round p and keeps or
  // changes the goal. Complete when no frontier cluster is left at all, or by the stall rule.
  PlannerStatus step(const OccupancyMap& map, const Eigen::Vector3d& p, double time);

  // Re-detects the frontier cells in the search region round `center` (step() does this at the
  // planning rate; public for tests that build the map by hand).
  void updateFrontier(const OccupancyMap& map, const Eigen::Vector3d& center);
  // The same over all of the map's extent, in search-region tiles: for a frontier that starts
  // on a map built without it.
  void updateWholeMap(const OccupancyMap& map);
  // Drops the goal and its path; the frontier cells and the targets given up are kept.
  void clearGoal();

  const std::vector<Eigen::Vector3d>& path() const { return path_; }
  std::optional<Eigen::Vector3d> goal() const;
  bool hasGoal() const { return have_goal_; }
  // True once since the path last changed (a new goal, a re-plan or a dropped goal).
  bool takePathChanged();
  // The frontier cells found so far (lattice points, world frame), and their clusters.
  std::vector<Eigen::Vector3d> frontierCells() const;
  std::vector<std::vector<Eigen::Vector3d>> clusters() const;
  const NearestFrontierParams& params() const { return params_; }

 private:
  using Key = std::uint64_t;
  void bind(const OccupancyMap& map);
  Key keyOf(const Eigen::Vector3i& cell) const;
  Eigen::Vector3i cellOf(Key key) const;
  Eigen::Vector3d pointOf(const Eigen::Vector3i& cell) const;
  bool blacklisted(Key key) const { return blocked_.count(key) > 0; }
  std::vector<std::vector<Key>> clusterKeys() const;
  bool nearUnobservable(const Eigen::Vector3d& x) const;
  bool frontierNear(const Eigen::Vector3d& x, double radius) const;
  // Re-detects the lattice cells from lo to hi (lattice coordinates, inclusive).
  void detectIn(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi);
  bool chooseGoal(const Eigen::Vector3d& p);
  void clearEnd(std::vector<Eigen::Vector3d>& path) const;
  void blacklistFrontier(const Eigen::Vector3d& x);

  NearestFrontierParams params_;
  const OccupancyMap* map_ = nullptr;  // the map of the last public call
  double half_cell_ = 0.1;             // m, half its resolution: lattice points are cell centres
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
  bool measuring_ = false;       // a goal's gain is being measured
  double goal_volume_ = 0.0;     // m³, the map's free volume when that goal was chosen
  int low_gain_goals_ = 0;       // goals in a row that added under stall_min_gain
  bool exhausted_ = false;      // the stall rule ended the exploration
};

}  // namespace topex
