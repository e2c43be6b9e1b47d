#include "bench_command.hpp"

#include "bench_report.hpp"
#include "cli_parse.hpp"
#include "planner_factory.hpp"
#include "run_output.hpp"
#include "sim_command.hpp"
#include "topex/config/config.hpp"
#include "topex/mission/lockstep_mission.hpp"
#include "topex/sim/ground_truth.hpp"
#include "world_catalog.hpp"

#include <fmt/core.h>
#include <tbb/parallel_for.h>
#include <tbb/task_arena.h>

#include <chrono>
#include <ctime>
#include <filesystem>
#include <fstream>
#include <iterator>
#include <tuple>
#include <map>
#include <mutex>
#include <thread>

namespace topex {

namespace {

struct Job {
  std::string world;
  std::string planner;
  uint64_t seed = 0;
};

std::string joined(const std::vector<std::string>& items) {
  std::string s;
  for (const std::string& i : items) s += (s.empty() ? "" : ", ") + i;
  return s;
}

}  // namespace

void addBenchCommand(CLI::App& app, BenchOptions& o) {
  CLI::App* bench = app.add_subcommand("bench", "Benchmarks");
  bench->require_subcommand(1);
  CLI::App* explore =
      bench->add_subcommand("explore", "Exploration benchmark: worlds × planners × seeds");
  explore->add_option("--worlds", o.worlds, "Comma-separated worlds")->capture_default_str();
  explore->add_option("--planners", o.planners, "Comma-separated planners (default: all)");
  explore->add_option("--seeds", o.seeds, "Seed range A-B")->capture_default_str();
  explore->add_option("--time-limit", o.time_limit, "Simulated seconds per run (default 900)");
  explore->add_option("--jobs", o.jobs, "Runs in parallel (default: one per core)");
  explore->add_option("--out", o.out, "Output folder (default runs/bench-<timestamp>)");
  explore->add_option("--config", o.config, "YAML config file");
  explore->add_option("--plateau", o.plateau,
                      "End every run once 1 % of the reachable volume took longer than this (s, 0: off)")
      ->capture_default_str();
  explore->add_option("--plateau-crossings", o.plateau_crossings,
                      "... or than flying this many diagonals of the world's reachable box at "
                      "maximum speed, if longer (0: the fixed window alone)")
      ->capture_default_str();
  explore->add_flag("--quick", o.quick,
                    "Reduced matrix for a fast check: cave and tunnel, seeds 1-2, 300 s");
  explore->add_flag("--no-plots", o.no_plots, "Do not draw the plots");

  CLI::App* report = bench->add_subcommand(
      "report", "Merge results.csv files of earlier runs into one results.csv and report.md");
  report->add_option("csv", o.report_csvs, "results.csv files; a later file's row replaces an "
                                            "earlier one of the same world, planner and seed")
      ->required()
      ->check(CLI::ExistingFile);
  report->add_option("--out", o.out, "Output folder")->required();
  report->callback([&o] { o.report = true; });
}

namespace {

int runBenchReport(const BenchOptions& o) {
  std::map<std::tuple<std::string, std::string, uint64_t>, RunRow> merged;
  for (const std::string& path : o.report_csvs) {
    std::ifstream in(path);
    const std::string text((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
    try {
      for (RunRow& r : parseResultsCsv(text)) {
        merged[{r.world, r.planner, r.seed}] = std::move(r);
      }
    } catch (const std::exception& e) {
      fmt::print(stderr, "topex bench report: {}: {}\n", path, e.what());
      return 2;
    }
  }
  std::vector<RunRow> rows;
  for (auto& [key, row] : merged) rows.push_back(std::move(row));
  const double max_speed = defaultConfig().vehicle.max_speed;
  try {
    std::filesystem::create_directories(o.out);
    std::ofstream(o.out + "/results.csv") << resultsCsv(rows);
    std::ofstream(o.out + "/report.md") << benchReport(rows, max_speed);
  } catch (const std::exception& e) {
    fmt::print(stderr, "topex bench report: {}: {}\n", o.out, e.what());
    return 2;
  }
  fmt::print("{}\nresults: {}/results.csv, {}/report.md ({} runs)\n", benchReport(rows, max_speed),
             o.out, o.out, rows.size());
  return 0;
}

}  // namespace

int runBench(const BenchOptions& o) {
  if (o.report) return runBenchReport(o);
  TopexConfig config;
  try {
    config = o.config.empty() ? defaultConfig() : loadConfig(o.config);
  } catch (const ConfigError& e) {
    fmt::print(stderr, "topex bench: {}\n", e.what());
    return 2;
  }
  std::string worlds_text = o.worlds;
  std::string seeds_text = o.seeds;
  double time_limit = o.time_limit.value_or(config.mission.time_limit);
  if (o.quick) {
    std::vector<std::string> quick_worlds;
    for (const char* w : {"cave", "tunnel"}) {
      const auto names = worldNames();
      if (std::find(names.begin(), names.end(), w) != names.end()) quick_worlds.push_back(w);
    }
    worlds_text = joined(quick_worlds);
    worlds_text.erase(std::remove(worlds_text.begin(), worlds_text.end(), ' '), worlds_text.end());
    seeds_text = "1-2";
    time_limit = o.time_limit.value_or(300.0);
  }
  if (!std::isfinite(time_limit) || time_limit <= 0.0) {
    fmt::print(stderr, "topex bench: --time-limit must be a positive number of seconds\n");
    return 2;
  }
  config.mission.time_limit = time_limit;
  if (!std::isfinite(o.plateau) || o.plateau < 0.0) {
    fmt::print(stderr, "topex bench: --plateau must be a non-negative number of seconds\n");
    return 2;
  }
  config.mission.plateau_window = o.plateau;
  if (!std::isfinite(o.plateau_crossings) || o.plateau_crossings < 0.0) {
    fmt::print(stderr, "topex bench: --plateau-crossings must be a non-negative number\n");
    return 2;
  }
  config.mission.plateau_crossings = o.plateau_crossings;
  const auto worlds = parseList(worlds_text);
  if (!worlds) {
    fmt::print(stderr, "topex bench: --worlds '{}': expected a comma-separated list\n", worlds_text);
    return 2;
  }
  const std::vector<std::string> known_planners = plannerNames();
  const auto planners = o.planners.empty() ? std::optional(known_planners) : parseList(o.planners);
  if (!planners) {
    fmt::print(stderr, "topex bench: --planners '{}': expected a comma-separated list\n", o.planners);
    return 2;
  }
  for (const std::string& p : *planners) {
    if (std::find(known_planners.begin(), known_planners.end(), p) == known_planners.end()) {
      fmt::print(stderr, "topex bench: unknown planner '{}' (available: {})\n", p,
                 joined(known_planners));
      return 2;
    }
  }
  const auto seeds = parseSeedRange(seeds_text);
  if (!seeds) {
    fmt::print(stderr, "topex bench: --seeds '{}': expected A-B with A <= B\n", seeds_text);
    return 2;
  }
  const int jobs = o.jobs > 0 ? o.jobs : static_cast<int>(std::max(1u, std::thread::hardware_concurrency()));
  if (o.jobs < 0) {
    fmt::print(stderr, "topex bench: --jobs must be positive\n");
    return 2;
  }
  std::string out = o.out;
  if (out.empty()) {
    const std::time_t now = std::time(nullptr);
    std::tm tm{};
    localtime_r(&now, &tm);
    char buf[32];
    std::strftime(buf, sizeof buf, "%Y%m%d-%H%M%S", &tm);
    out = std::string("runs/bench-") + buf;
  }

  // Worlds first, once per (world, seed): generation and loading are checked before any run.
  std::map<std::pair<std::string, uint64_t>, GeneratedWorld> built;
  std::vector<Job> matrix;
  for (const std::string& w : *worlds) {
    const std::vector<uint64_t> world_seeds =
        isProcedural(w) ? *seeds : std::vector<uint64_t>{seeds->front()};
    for (uint64_t seed : world_seeds) {
      try {
        WorldRequest request;
        request.name = w;
        request.seed = seed;
        built.emplace(std::make_pair(w, seed), makeWorld(request, config));
      } catch (const std::exception& e) {
        fmt::print(stderr, "topex bench: {}\n", e.what());
        return 2;
      }
      for (const std::string& p : *planners) matrix.push_back({w, p, seed});
    }
  }
  fmt::print("topex bench explore: {} runs ({} × {} × seeds {}), {} s each, {} in parallel → {}\n",
             matrix.size(), joined(*worlds), joined(*planners), seeds_text, time_limit, jobs, out);
  std::fflush(stdout);

  std::vector<RunRow> rows(matrix.size());
  std::vector<std::string> errors(matrix.size());
  std::mutex print_mutex;
  int finished = 0;
  const auto bench_begin = std::chrono::steady_clock::now();
  tbb::task_arena arena(jobs);
  arena.execute([&] {
    tbb::parallel_for(size_t{0}, matrix.size(), size_t{1}, [&](size_t i) {
      const Job& job = matrix[i];
      const GeneratedWorld& world = built.at({job.world, job.seed});
      const auto begin = std::chrono::steady_clock::now();
      try {
        std::unique_ptr<ExplorationPlanner> planner = makePlanner(job.planner, config, world);
        LockstepMission mission(world.world, world.start, world.start_yaw, config.lidar,
                                config.vehicle, config.truth, config.mission);
        const MissionResult result = mission.run(*planner);
        const RunInfo info{job.world, job.planner, job.seed};
        const std::string dir =
            fmt::format("{}/runs/{}-{}-s{}", out, job.world, job.planner, job.seed);
        writeRunFolder(dir, info, result, *planner, mission.truth());
        rows[i] = makeRunRow(info, result);
      } catch (const std::exception& e) {
        errors[i] = e.what();
      }
      const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
      std::lock_guard<std::mutex> lock(print_mutex);
      ++finished;
      if (!errors[i].empty()) {
        fmt::print("[{}/{}] {} {} seed {}: FAILED: {}\n", finished, matrix.size(), job.world,
                   job.planner, job.seed, errors[i]);
      } else {
        const RunRow& r = rows[i];
        fmt::print("[{}/{}] {} {} seed {}: coverage {:.1f} %, 90 % at {}, {} collisions, {} ({:.0f} s wall)\n",
                   finished, matrix.size(), job.world, job.planner, job.seed, 100.0 * r.coverage,
                   r.time_to_90_s ? fmt::format("{:.0f} s", *r.time_to_90_s) : "—", r.collisions,
                   r.stop_reason, wall);
      }
      std::fflush(stdout);
    });
  });

  std::vector<RunRow> ok;
  for (size_t i = 0; i < matrix.size(); ++i) {
    if (errors[i].empty()) ok.push_back(rows[i]);
  }
  try {
    std::filesystem::create_directories(out);
    std::ofstream(out + "/results.csv") << resultsCsv(ok);
    std::ofstream(out + "/report.md") << benchReport(ok, config.vehicle.max_speed);
  } catch (const std::exception& e) {
    fmt::print(stderr, "topex bench: {}: {}\n", out, e.what());
    return 2;
  }
  if (!o.no_plots) drawPlots("plot_bench.py", out);
  const double wall = std::chrono::duration<double>(std::chrono::steady_clock::now() - bench_begin).count();
  fmt::print("\n{}\nresults: {}/results.csv, {}/report.md ({:.0f} s wall)\n",
             benchReport(ok, config.vehicle.max_speed), out, out, wall);
  const bool failed = std::any_of(errors.begin(), errors.end(), [](const std::string& e) { return !e.empty(); });
  return failed ? 1 : 0;
}

void addWorldsCommand(CLI::App& app) {
  app.add_subcommand("worlds", "List the worlds with their reachable volume and extent");
}

int runWorlds() {
  const TopexConfig config = defaultConfig();
  fmt::print("{:<28} {:>14} {:>30}  {}\n", "world", "reachable m³", "extent m (reachable)", "start");
  for (const std::string& name : worldNames()) {
    try {
      WorldRequest request;
      request.name = name;
      request.seed = config.cave.seed;
      const GeneratedWorld world = makeWorld(request, config);
      const GroundTruth truth(world.world, world.start, config.truth);
      const Eigen::Vector3d extent = truth.reachableBounds().sizes();
      fmt::print("{:<28} {:>14.0f} {:>30}  ({:.1f}, {:.1f}, {:.1f})\n",
                 name + (isProcedural(name) ? " (seed 11)" : ""), truth.reachableVolume(),
                 fmt::format("{:.0f} × {:.0f} × {:.0f}", extent.x(), extent.y(), extent.z()),
                 world.start.x(), world.start.y(), world.start.z());
    } catch (const std::exception& e) {
      fmt::print("{:<28} unavailable: {}\n", name, e.what());
    }
    std::fflush(stdout);
  }
  return 0;
}

}  // namespace topex
