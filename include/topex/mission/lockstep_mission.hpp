#pragma once
// A deterministic simulated mission: the ground-truth world, the LiDAR and the vehicle advanced
// in lock-step with a planner, with the ground-truth metrics of DESIGN.md.

#include "topex/planning/exploration_planner.hpp"
#include "topex/sim/ground_truth.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "topex/sim/vehicle.hpp"
#include "topex/sim/voxel_world.hpp"

#include <Eigen/Core>

#include <functional>
#include <optional>
#include <string>
#include <vector>

namespace topex {

struct MissionParams {
  double time_limit = 900.0;       // s of simulated time (15 min)
  double vehicle_dt = 0.02;        // s, integration step of the vehicle
  double stall_timeout = 120.0;    // s without any new explored volume ends the run (at least
                                   // the plateau window, when that rule is on)
  double stop_at_coverage = 1.01;  // end the run at this coverage (> 1: never)
  // End the run once the explored volume grew by less than plateau_gain × the reachable volume
  // over the last plateau_window seconds (0: never). A rule the harness applies to every planner
  // alike, so that runs compared by their median exploration rate end the same way.
  double plateau_window = 0.0;     // s
  double plateau_gain = 0.01;      // fraction of the reachable volume
  // The window is at least the time to fly this many diagonals of the reachable space's bounding
  // box at the vehicle's maximum speed: a planner crossing a large world to a remembered
  // frontier gains nothing on the way, and a fixed window would end its run mid-transit.
  double plateau_crossings = 0.0;
};

// The plateau window a mission applies in a world whose reachable space spans `diagonal` metres.
double plateauWindow(const MissionParams& params, double diagonal, double max_speed);

struct TimelineRow {
  double t = 0.0;
  double explored_m3 = 0.0;
  double detected_m3 = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double speed = 0.0;
  double planner_ms = 0.0;  // the longest planner step during this second
  double coverage = 0.0;
};

struct TrajectoryRow {
  double t = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  double yaw = 0.0;
  double speed = 0.0;
};

struct MissionResult {
  double sim_time_s = 0.0;
  double explored_volume_m3 = 0.0;
  double detected_volume_m3 = 0.0;
  double reachable_volume_m3 = 0.0;
  double coverage = 0.0;
  double efficiency_m3s = 0.0;  // median of the per-second exploration rates (paper §V-A)
  // The same median over the exploration itself: up to the second the run first held 99 % of
  // its final explored volume (see activeExplorationEfficiency).
  double efficiency_active_m3s = 0.0;
  double active_time_s = 0.0;   // that second
  double plateau_window_s = 0.0;  // the plateau rule's window in this world (0: off)
  std::optional<double> time_to_50_s;
  std::optional<double> time_to_90_s;
  double distance_m = 0.0;
  double avg_speed_ms = 0.0;
  double max_speed_ms = 0.0;
  int collisions = 0;
  bool completed = false;
  std::string stop_reason;
  double planner_ms_p50 = 0.0;
  double planner_ms_p99 = 0.0;
  double planner_ms_max = 0.0;
  int scans = 0;
  std::vector<TimelineRow> timeline;  // one row per simulated second
  std::vector<TrajectoryRow> trajectory;
  std::vector<TrajectoryRow> collision_events;  // where and when each collision began
};

struct MissionProgress {
  double t = 0.0;
  double explored_m3 = 0.0;
  double coverage = 0.0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<Eigen::Vector3d> goal;
  std::string mode;
};

class LockstepMission {
 public:
  LockstepMission(const VoxelWorld& world, const Eigen::Vector3d& start, double start_yaw,
                  const LidarParams& lidar, const VehicleParams& vehicle,
                  const GroundTruthParams& truth, const MissionParams& params);

  // Runs to completion, the time limit, a stall, or the coverage target. `on_second` is called
  // once per simulated second.
  MissionResult run(ExplorationPlanner& planner,
                    const std::function<void(const MissionProgress&)>& on_second = {});

  const GroundTruth& truth() const { return truth_; }

 private:
  const VoxelWorld& world_;
  Eigen::Vector3d start_;
  double start_yaw_;
  LidarSimulator lidar_;
  VehicleParams vehicle_params_;
  GroundTruth truth_;
  MissionParams params_;
};

// Median of the per-second exploration rates of a timeline (m³/s); 0 for fewer than two rows.
double explorationEfficiency(const std::vector<TimelineRow>& timeline);

// The end of a run's exploration proper: the first timeline time at which the explored volume
// reached `fraction` of its final value (0 for an empty timeline).
double activeExplorationEnd(const std::vector<TimelineRow>& timeline, double fraction = 0.99);
// explorationEfficiency over the rows up to activeExplorationEnd. A run's tail after it has
// explored what it will is not exploration: the whole-run median counts it, so a planner that
// waits out a stopping rule, or keeps flying to a time limit, scores lower than one that
// declares completion at the same moment, and a run stopped early scores higher.
double activeExplorationEfficiency(const std::vector<TimelineRow>& timeline,
                                   double fraction = 0.99);

}  // namespace topex
