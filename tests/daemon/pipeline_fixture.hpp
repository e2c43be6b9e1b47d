#pragma once
// The in-process pipeline tests' world (the procedural cave), LiDAR, clock and deadline monitor,
// and their wait helper.

#include <Eigen/Core>

#include <chrono>
#include <cmath>
#include <cstdint>
#include <functional>
#include <thread>
#include <utility>

#include "topex/config/config.hpp"
#include "topex/daemon/messages.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"

namespace topex::daemon::pipeline_test {

using namespace std::chrono_literals;

// Budgets for the staged pipeline's five stages.
inline rt::DeadlineMonitorConfig stagedMonitorConfig() {
  rt::DeadlineMonitorConfig m;
  m.stages = {{"ingest", 20ms}, {"polyhedron", 30ms}, {"der", 40ms},
              {"graph", 60ms},  {"planning", 80ms}};
  m.end_to_end_budget = 100ms;
  return m;
}

// Budgets for the serial pipeline's stages.
inline rt::DeadlineMonitorConfig serialMonitorConfig() {
  rt::DeadlineMonitorConfig m;
  m.stages = {{"sensor", 30ms}, {"planning", 80ms}, {"fc_link", 2ms}};
  m.end_to_end_budget = 100ms;
  return m;
}

struct CaveFixture {
  explicit CaveFixture(rt::DeadlineMonitorConfig budgets = stagedMonitorConfig())
      : monitor(clock, std::move(budgets)) {}

  // A scan from `ahead` metres along the start heading (into the cave's first tunnel).
  ScanMessage scanAt(rt::TimePoint stamp, std::uint64_t seq, double ahead = 0.0) const {
    const Eigen::Vector3d p =
        world.start +
        ahead * Eigen::Vector3d(std::cos(world.start_yaw), std::sin(world.start_yaw), 0.0);
    ScanMessage m;
    m.scan = lidar.scan(world.world, p, world.start_yaw, 0.1 * static_cast<double>(seq));
    m.pose = Pose{p, world.start_yaw};
    m.stamp = stamp;
    m.seq = seq;
    return m;
  }

  TopexConfig core = defaultConfig();
  GeneratedWorld world = generateCave(core.cave);
  LidarSimulator lidar{core.lidar};
  rt::SteadyClock clock;
  rt::DeadlineMonitor monitor;
};

// Polls `done` every 2 ms for up to `limit`; its last answer.
inline bool waitFor(const std::function<bool()>& done, std::chrono::milliseconds limit) {
  const auto end = std::chrono::steady_clock::now() + limit;
  while (std::chrono::steady_clock::now() < end) {
    if (done()) return true;
    std::this_thread::sleep_for(2ms);
  }
  return done();
}

}  // namespace topex::daemon::pipeline_test
