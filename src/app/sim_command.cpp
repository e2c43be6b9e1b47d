#include "sim_command.hpp"

#include "cli_parse.hpp"
#include "planner_factory.hpp"
#include "run_output.hpp"
#include "serve_command.hpp"
#include "topex/config/config.hpp"
#include "topex/mission/lockstep_mission.hpp"
#include "world_catalog.hpp"

#include <fmt/core.h>

#include <chrono>
#include <cmath>
#include <cstdlib>
#include <ctime>
#include <filesystem>

namespace topex {

namespace {

std::string formatVector(const Eigen::Vector3d& v) {
  return fmt::format("({:.1f}, {:.1f}, {:.1f})", v.x(), v.y(), v.z());
}

}  // namespace

std::string defaultRunFolder() {
  const std::time_t now = std::time(nullptr);
  std::tm tm{};
  localtime_r(&now, &tm);
  char buf[32];
  std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
  return std::string("runs/") + buf;
}

bool drawPlots(const std::string& script, const std::string& folder) {
  const std::string command = "/usr/bin/python3 '" + toolsDir() + "/" + script + "' '" + folder +
                              "' > /dev/null";
  if (std::system(command.c_str()) != 0) {
    fmt::print(stderr, "topex: plotting {} failed (needs /usr/bin/python3 with matplotlib)\n",
               folder);
    return false;
  }
  return true;
}

void addSimCommand(CLI::App& app, SimOptions& o) {
  CLI::App* sim = app.add_subcommand("sim", "Run one simulated exploration mission in lock-step");
  sim->add_option("--world", o.world, "World name (see `topex worlds`) or a world file")
      ->capture_default_str();
  sim->add_option("--seed", o.seed, "Seed of a procedural world (default: from the config, 11)");
  sim->add_option("--planner", o.planner, "Exploration planner")->capture_default_str();
  sim->add_option("--time-limit", o.time_limit, "Simulated seconds before the run stops (default 900)");
  sim->add_option("--out", o.out, "Run folder (default runs/<timestamp>)");
  sim->add_option("--config", o.config, "YAML config file (default: built-in defaults)");
  sim->add_option("--start", o.start, "Start position X,Y,Z in metres (default: the world's)");
  sim->add_option("--up-axis", o.up_axis, "World files: which file axis is up (x, y or z)");
  sim->add_option("--bounds", o.bounds, "World files: crop box XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX");
  sim->add_flag("--quiet", o.quiet, "Print only the summary");
  sim->add_flag("--no-plots", o.no_plots, "Do not draw the plots");
  sim->add_flag("--serve", o.serve,
                "Hardware in the loop: play the vehicle in real time for topexd over UDP (VLP-16 "
                "packets, MAVLink pose and heartbeat; flies the setpoints it receives)");
  sim->add_option("--mavlink-send", o.mavlink_send, "--serve: HOST:PORT of the daemon's MAVLink link")
      ->capture_default_str();
  sim->add_option("--mavlink-bind", o.mavlink_bind, "--serve: local HOST:PORT its setpoints arrive on")
      ->capture_default_str();
  sim->add_option("--lidar-send", o.lidar_send, "--serve: HOST:PORT of the daemon's VLP-16 input")
      ->capture_default_str();
}

std::optional<SimSetup> prepareSim(const SimOptions& o, const char* who) {
  SimSetup setup;
  TopexConfig& config = setup.config;
  try {
    config = o.config.empty() ? defaultConfig() : loadConfig(o.config);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "{}: {}\n", who, e.what());
    return std::nullopt;
  }
  if (o.time_limit) {
    if (!std::isfinite(*o.time_limit) || *o.time_limit <= 0.0) {
      fmt::print(stderr, "{}: --time-limit must be a positive number of seconds\n", who);
      return std::nullopt;
    }
    config.mission.time_limit = *o.time_limit;
  }
  WorldRequest request;
  request.name = o.world;
  request.seed = o.seed ? *o.seed : config.cave.seed;
  if (!o.start.empty()) {
    request.start = parseVector(o.start);
    if (!request.start) {
      fmt::print(stderr, "{}: --start '{}': expected X,Y,Z in metres\n", who, o.start);
      return std::nullopt;
    }
  }
  if (!o.up_axis.empty()) {
    if (o.up_axis != "x" && o.up_axis != "y" && o.up_axis != "z") {
      fmt::print(stderr, "{}: --up-axis '{}': expected x, y or z\n", who, o.up_axis);
      return std::nullopt;
    }
    request.up_axis = o.up_axis[0];
  }
  if (!o.bounds.empty()) {
    request.bounds = parseBox(o.bounds);
    if (!request.bounds) {
      fmt::print(stderr, "{}: --bounds '{}': expected XMIN,YMIN,ZMIN,XMAX,YMAX,ZMAX with min < max\n",
                 who, o.bounds);
      return std::nullopt;
    }
  }

  try {
    setup.world = makeWorld(request, config);
  } catch (const std::exception& e) {
    fmt::print(stderr, "{}: {}\n", who, e.what());
    return std::nullopt;
  }
  setup.seed = isProcedural(o.world) ? request.seed : 0;
  return setup;
}

int runSim(const SimOptions& o) {
  if (o.serve) return runServe(o);
  const std::vector<std::string> planners = plannerNames();
  if (std::find(planners.begin(), planners.end(), o.planner) == planners.end()) {
    std::string list;
    for (const std::string& p : planners) list += (list.empty() ? "" : ", ") + p;
    fmt::print(stderr, "topex sim: unknown planner '{}' (available: {})\n", o.planner, list);
    return 2;
  }
  std::optional<SimSetup> setup = prepareSim(o, "topex sim");
  if (!setup) return 2;
  const TopexConfig& config = setup->config;
  const GeneratedWorld& world = setup->world;
  const std::string out = o.out.empty() ? defaultRunFolder() : o.out;
  std::unique_ptr<ExplorationPlanner> planner = makePlanner(o.planner, config, world);
  LockstepMission mission(world.world, world.start, world.start_yaw, config.lidar, config.vehicle,
                          config.truth, config.mission);
  const uint64_t seed = setup->seed;
  if (!o.quiet) {
    fmt::print("topex sim: world {}{}, planner {}, reachable volume {:.0f} m³, start {}\n", o.world,
               isProcedural(o.world) ? fmt::format(" (seed {})", seed) : "", planner->name(),
               mission.truth().reachableVolume(), formatVector(world.start));
  }
  const auto wall_begin = std::chrono::steady_clock::now();
  const MissionResult result = mission.run(*planner, [&](const MissionProgress& p) {
    if (o.quiet || std::lround(p.t) % 10 != 0) return;
    fmt::print("[{:5.0f} s] explored {:7.0f} m³  coverage {:5.1f} %  at {}  goal {} {}\n", p.t,
               p.explored_m3, 100.0 * p.coverage, formatVector(p.position),
               p.goal ? formatVector(*p.goal) : std::string("none"), p.mode);
    std::fflush(stdout);
  });
  const double wall_s =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - wall_begin).count();

  const RunInfo info{o.world, planner->name(), seed};
  try {
    writeRunFolder(out, info, result, *planner, mission.truth());
  } catch (const std::exception& e) {
    fmt::print(stderr, "topex sim: {}\n", e.what());
    return 2;
  }
  if (!o.no_plots) drawPlots("plot_run.py", out);
  fmt::print(
      "\n{} on {} (seed {}): {} after {:.0f} s simulated ({:.1f} s wall, {:.0f}x real time)\n"
      "  coverage {:.1f} % of {:.0f} m³ reachable; explored {:.0f} m³, detected {:.0f} m³\n"
      "  time to 50 %: {}   time to 90 %: {}   efficiency {:.2f} m³/s ({:.2f} over the first {:.0f} s)\n"
      "  flew {:.0f} m, average speed {:.2f} m/s ({:.0f} % of max), collisions {}\n"
      "  planner step p50 {:.1f} ms, p99 {:.1f} ms, max {:.1f} ms\n"
      "  run folder: {}\n",
      info.planner, info.world, info.seed, result.stop_reason, result.sim_time_s, wall_s,
      result.sim_time_s / std::max(wall_s, 1e-9), 100.0 * result.coverage,
      result.reachable_volume_m3, result.explored_volume_m3, result.detected_volume_m3,
      result.time_to_50_s ? fmt::format("{:.0f} s", *result.time_to_50_s) : "not reached",
      result.time_to_90_s ? fmt::format("{:.0f} s", *result.time_to_90_s) : "not reached",
      result.efficiency_m3s, result.efficiency_active_m3s, result.active_time_s, result.distance_m, result.avg_speed_ms,
      100.0 * result.avg_speed_ms / config.vehicle.max_speed, result.collisions,
      result.planner_ms_p50, result.planner_ms_p99, result.planner_ms_max,
      std::filesystem::absolute(out).string());
  return 0;
}

}  // namespace topex
