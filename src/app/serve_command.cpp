#include "serve_command.hpp"

#include "run_output.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/hil/autopilot_emulator.hpp"
#include "topex/hil/vlp16_emulator.hpp"
#include "topex/mission/lockstep_mission.hpp"
#include "topex/sim/ground_truth.hpp"
#include "topex/sim/vehicle.hpp"

#include <fmt/core.h>

#include <poll.h>
#include <pthread.h>
#include <signal.h>

#include <algorithm>
#include <array>
#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <thread>

namespace topex {

namespace {

using Clock = std::chrono::steady_clock;

// A new setpoint farther than this from the path's end re-plans the vehicle's path; nearer
// ones are the same target re-sent at the stream rate.
constexpr double kRetargetDistance = 0.02;  // m

// Sensor time minus simulation time, so that the packets carry the wall clock's µs past the
// hour as a GPS-disciplined VLP-16 does.
double wallClockOffset() {
  const auto since_epoch = std::chrono::system_clock::now().time_since_epoch();
  return std::fmod(std::chrono::duration<double>(since_epoch).count(), 3600.0);
}

MissionResult finish(std::vector<TimelineRow> timeline, std::vector<TrajectoryRow> trajectory,
                     std::vector<TrajectoryRow> collisions, const GroundTruth& truth,
                     const Vehicle& vehicle, double t, std::uint64_t rotations, std::string reason) {
  MissionResult r;
  r.sim_time_s = t;
  r.explored_volume_m3 = truth.exploredVolume();
  r.detected_volume_m3 = truth.detectedVolume();
  r.reachable_volume_m3 = truth.reachableVolume();
  r.coverage = truth.coverage();
  for (const TimelineRow& row : timeline) {
    if (!r.time_to_50_s && row.coverage >= 0.5) r.time_to_50_s = row.t;
    if (!r.time_to_90_s && row.coverage >= 0.9) r.time_to_90_s = row.t;
    r.max_speed_ms = std::max(r.max_speed_ms, row.speed);
  }
  r.efficiency_m3s = explorationEfficiency(timeline);
  r.efficiency_active_m3s = activeExplorationEfficiency(timeline);
  r.active_time_s = activeExplorationEnd(timeline);
  r.distance_m = vehicle.distanceFlown();
  r.avg_speed_ms = t > 0.0 ? r.distance_m / t : 0.0;
  r.collisions = static_cast<int>(collisions.size());
  r.stop_reason = std::move(reason);
  r.scans = static_cast<int>(rotations);
  r.timeline = std::move(timeline);
  r.trajectory = std::move(trajectory);
  r.collision_events = std::move(collisions);
  return r;
}

}  // namespace

int runServe(const SimOptions& o) {
  const char* who = "topex sim --serve";
  std::optional<SimSetup> setup = prepareSim(o, who);
  if (!setup) return 2;
  const TopexConfig& config = setup->config;
  const GeneratedWorld& world = setup->world;

  std::optional<fc::UdpSocket> mavlink;
  fc::Ipv4Address mavlink_to;
  fc::Ipv4Address lidar_to;
  try {
    mavlink.emplace(o.mavlink_bind);
    mavlink_to = fc::resolve(o.mavlink_send);
    lidar_to = fc::resolve(o.lidar_send);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", who, e.what());
    return 2;
  }

  // SIGINT and SIGTERM end the run like the time limit, with the run folder written.
  sigset_t signals;
  sigemptyset(&signals);
  sigaddset(&signals, SIGINT);
  sigaddset(&signals, SIGTERM);
  pthread_sigmask(SIG_BLOCK, &signals, nullptr);

  GroundTruth truth(world.world, world.start, config.truth);
  Vehicle vehicle(world.start, world.start_yaw, config.vehicle);
  hil::Vlp16Emulator lidar(config.lidar, wallClockOffset());
  hil::AutopilotEmulator autopilot;
  const double dt = config.mission.vehicle_dt;
  const double limit = config.mission.time_limit;
  const std::string out = o.out.empty() ? defaultRunFolder() : o.out;
  if (!o.quiet) {
    fmt::print("{}: world {}, reachable volume {:.0f} m³; VLP-16 packets to {}, MAVLink to {}, "
               "setpoints on {}; {:.0f} s\n",
               who, o.world, truth.reachableVolume(), lidar_to.toString(), mavlink_to.toString(),
               mavlink->localAddress().toString(), limit);
    std::fflush(stdout);
  }

  std::uint64_t send_errors = 0;
  const hil::PacketSink to_lidar = [&](std::span<const std::uint8_t> bytes) {
    if (mavlink->sendTo(bytes, lidar_to).status != fc::IoStatus::kOk) ++send_errors;
  };
  const hil::FrameSink to_daemon = [&](std::span<const std::uint8_t> bytes) {
    if (mavlink->sendTo(bytes, mavlink_to).status != fc::IoStatus::kOk) ++send_errors;
  };

  std::vector<TimelineRow> timeline;
  std::vector<TrajectoryRow> trajectory;
  std::vector<TrajectoryRow> collisions;
  std::array<std::uint8_t, 2048> buffer{};
  // A plain flag beside the point rather than an optional, which GCC 12 misreads as uninitialised.
  bool following = false;
  Eigen::Vector3d target = Eigen::Vector3d::Zero();
  bool in_collision = false;
  // What the daemon commanded, as the autopilot took it: the record a replay is compared with.
  std::vector<std::pair<double, hil::PositionTarget>> setpoints;
  std::uint64_t setpoints_seen = 0;
  std::string reason = "time limit";
  const Clock::time_point begin = Clock::now();
  long step = 0;
  double next_second = 0.0;
  double next_trajectory = 0.0;
  for (;;) {
    const double t = static_cast<double>(step) * dt;
    if (t >= limit) break;
    const timespec zero{0, 0};
    if (sigtimedwait(&signals, nullptr, &zero) > 0) {
      reason = "signal";
      break;
    }
    // Real time: wait for this step's moment, taking setpoints as they come.
    const Clock::time_point due =
        begin + std::chrono::duration_cast<Clock::duration>(std::chrono::duration<double>(t));
    for (;;) {
      const auto now = Clock::now();
      const double now_s = std::chrono::duration<double>(now - begin).count();
      for (int i = 0; i < 64; ++i) {
        const fc::RecvResult r = mavlink->tryRecv(buffer);
        if (r.status != fc::IoStatus::kOk) break;
        autopilot.onDatagram(std::span<const std::uint8_t>(buffer.data(), r.size), now_s);
      }
      if (now >= due) break;
      pollfd p{mavlink->fd(), POLLIN, 0};
      const auto wait = std::chrono::duration_cast<std::chrono::milliseconds>(due - now).count();
      ::poll(&p, 1, static_cast<int>(std::clamp<long>(wait, 0, 20)));
    }

    // Offboard position control: fly to the newest setpoint; hold when they stop coming.
    if (autopilot.counters().setpoints != setpoints_seen) {
      setpoints_seen = autopilot.counters().setpoints;
      if (const auto goal = autopilot.target(t)) setpoints.emplace_back(t, *goal);
    }
    if (const auto goal = autopilot.target(t)) {
      if (!following || (goal->position - target).norm() > kRetargetDistance) {
        following = true;
        target = goal->position;
        vehicle.setPath({goal->position});
      }
    } else if (following) {
      following = false;
      vehicle.clearPath();
    }
    lidar.advance(world.world, &truth, vehicle.position(), vehicle.yaw(), t, to_lidar);
    autopilot.poll(t, vehicle.position(), vehicle.velocity(), vehicle.yaw(), to_daemon);
    vehicle.step(dt);
    const bool colliding = world.world.sphereCollides(vehicle.position(), config.vehicle.collision_radius);
    if (colliding && !in_collision) {
      collisions.push_back({t, vehicle.position(), vehicle.yaw(), vehicle.velocity().norm()});
    }
    in_collision = colliding;
    if (t >= next_trajectory) {
      next_trajectory += 1.0 / config.lidar.rate_hz;
      trajectory.push_back({t, vehicle.position(), vehicle.yaw(), vehicle.velocity().norm()});
    }
    if (t >= next_second) {
      next_second += 1.0;
      TimelineRow row;
      row.t = t;
      row.explored_m3 = truth.exploredVolume();
      row.detected_m3 = truth.detectedVolume();
      row.position = vehicle.position();
      row.speed = vehicle.velocity().norm();
      row.coverage = truth.coverage();
      timeline.push_back(row);
      if (!o.quiet && std::lround(t) % 10 == 0) {
        fmt::print("[{:5.0f} s] explored {:7.0f} m³  coverage {:5.1f} %  at ({:.1f}, {:.1f}, {:.1f})  "
                   "setpoints {}  {}\n",
                   t, row.explored_m3, 100.0 * row.coverage, row.position.x(), row.position.y(),
                   row.position.z(), autopilot.counters().setpoints,
                   following ? "following" : "holding (no setpoint)");
        std::fflush(stdout);
      }
    }
    ++step;
  }
  pthread_sigmask(SIG_UNBLOCK, &signals, nullptr);

  const double t_end = static_cast<double>(step) * dt;
  const MissionResult result = finish(std::move(timeline), std::move(trajectory),
                                      std::move(collisions), truth, vehicle, t_end,
                                      lidar.rotations(), reason);
  const RunInfo info{o.world, "topexd (hardware in the loop)", setup->seed};
  try {
    writeRunRecord(out, info, result, truth);
    std::ofstream csv(std::filesystem::path(out) / "setpoints.csv");
    csv << "t,x,y,z,yaw\n";
    for (const auto& [t, sp] : setpoints) {
      csv << t << ',' << sp.position.x() << ',' << sp.position.y() << ',' << sp.position.z() << ','
          << (sp.yaw ? fmt::format("{}", *sp.yaw) : std::string()) << '\n';
    }
    if (!csv) throw std::runtime_error(out + "/setpoints.csv: cannot write");
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", who, e.what());
    return 2;
  }
  if (!o.no_plots) drawPlots("plot_run.py", out);
  const hil::AutopilotEmulatorCounters& c = autopilot.counters();
  fmt::print("\n{} on {}: {} after {:.0f} s\n"
             "  coverage {:.1f} % of {:.0f} m³ reachable; explored {:.0f} m³\n"
             "  time to 50 %: {}   time to 90 %: {}   efficiency {:.2f} m³/s ({:.2f} over the first {:.0f} s)\n"
             "  flew {:.0f} m, average speed {:.2f} m/s, collisions {}\n"
             "  sent {} VLP-16 packets ({} rotations), {} heartbeats, {} poses; received {} "
             "setpoints ({} ignored), {} heartbeats and {} status texts from the daemon; {} send "
             "errors\n"
             "  run folder: {}\n",
             info.planner, info.world, result.stop_reason, result.sim_time_s,
             100.0 * result.coverage, result.reachable_volume_m3, result.explored_volume_m3,
             result.time_to_50_s ? fmt::format("{:.0f} s", *result.time_to_50_s) : "not reached",
             result.time_to_90_s ? fmt::format("{:.0f} s", *result.time_to_90_s) : "not reached",
             result.efficiency_m3s, result.efficiency_active_m3s, result.active_time_s, result.distance_m, result.avg_speed_ms, result.collisions,
             lidar.packets(), lidar.rotations(), c.heartbeats_out, c.poses_out, c.setpoints,
             c.setpoints_ignored, c.companion_heartbeats, c.status_texts, send_errors,
             std::filesystem::absolute(out).string());
  return 0;
}

}  // namespace topex
