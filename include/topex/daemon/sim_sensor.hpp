#pragma once
// The built-in simulator as a real-time sensor source: a thread that flies the simulated
// vehicle along the planner's latest path and takes LiDAR scans at the configured rate, on the
// pipeline's clock, wired as LockstepMission wires them but against the clock instead of in
// lock-step.

#include "topex/config/config.hpp"
#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex/sim/ground_truth.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "topex/sim/vehicle.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "topex_rt/stage_thread.hpp"

#include <array>
#include <atomic>
#include <cstdint>
#include <optional>
#include <stop_token>

namespace topex::daemon {

// Ground-truth figures of a simulated run.
struct SimStats {
  std::uint64_t scans = 0;
  std::uint64_t scans_refused = 0;  // the scan edge refused them (Reject policy)
  std::uint64_t paths_applied = 0;
  std::uint64_t lag_resyncs = 0;    // the loop fell more than 5 steps behind the clock
  double coverage = 0.0;            // explored ∩ reachable / reachable
  double explored_m3 = 0.0;
  double reachable_m3 = 0.0;
  double distance_m = 0.0;
  int collisions = 0;
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  Eigen::Vector3d start_position = Eigen::Vector3d::Zero();  // where the vehicle began this run
};

// The simulated world, vehicle and LiDAR, advanced in real time on their own thread.
class SimSensor {
 public:
  // `monitor` must have a stage named "sensor". Clock, monitor and pipeline outlive this.
  // `resume_at`: the vehicle starts there (a resumed mission's last pose) instead of at the
  // world's start, as a real vehicle would be where the planner last saw it; the reachable
  // volume is still the world's from its start.
  SimSensor(GeneratedWorld world, const TopexConfig& core, const StageSettings& thread,
            const rt::Clock& clock, rt::DeadlineMonitor& monitor, Pipeline& pipeline,
            rt::TimePoint t0, const std::optional<Pose>& resume_at = std::nullopt);
  ~SimSensor();
  SimSensor(const SimSensor&) = delete;
  SimSensor& operator=(const SimSensor&) = delete;

  void start();
  void stop();

  // Live counters from any thread; position and distance are exact after stop().
  SimStats stats() const;
  std::optional<rt::StageThreadApplied> applied() const;
  // Where the vehicle began this run: the world's start, or the resumed pose.
  const Eigen::Vector3d& startPosition() const { return start_; }
  // Any thread: hold position (the operator paused or stopped) instead of flying the plans, as
  // an autopilot does when the setpoints hold.
  void setHold(bool hold) { hold_.store(hold, std::memory_order_relaxed); }
  // Any thread: the vehicle's position as of the last step.
  Eigen::Vector3d position() const;

 private:
  void run(std::stop_token stop);
  void tick(rt::TimePoint now);

  GeneratedWorld world_;
  Eigen::Vector3d start_;
  TopexConfig core_;
  StageSettings thread_settings_;
  const rt::Clock& clock_;
  rt::DeadlineMonitor& monitor_;
  rt::StageId stage_;
  Pipeline& pipeline_;
  rt::TimePoint t0_;
  rt::Duration dt_;
  long steps_per_scan_;

  // Sensor thread only.
  GroundTruth truth_;
  LidarSimulator lidar_;
  Vehicle vehicle_;
  long step_ = 0;
  std::uint64_t applied_version_ = 0;
  bool in_collision_ = false;
  PlanMessage plan_;

  std::atomic<std::uint64_t> scans_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> paths_applied_{0};
  std::atomic<std::uint64_t> lag_resyncs_{0};
  std::atomic<double> coverage_{0.0};
  std::atomic<double> explored_{0.0};
  std::atomic<int> collisions_{0};
  std::atomic<bool> stopped_{false};
  std::atomic<bool> hold_{false};
  bool holding_ = false;  // sensor thread: the vehicle was told to hold
  std::array<std::atomic<double>, 3> position_{};

  std::optional<rt::StageThread> thread_;  // last: joined before the state above goes
};

}  // namespace topex::daemon
