#pragma once
// `topex bench explore`: the exploration benchmark matrix (worlds × planners × seeds) run in
// parallel, with results.csv, report.md and plots; and `topex worlds`, the list of worlds.

#include <CLI/CLI.hpp>

#include <optional>
#include <string>
#include <vector>

namespace topex {

struct BenchOptions {
  std::string worlds = "cave";
  std::string planners;  // default: every planner
  std::string seeds = "1-5";
  std::optional<double> time_limit;
  int jobs = 0;  // 0: one per core
  std::string out;
  std::string config;
  double plateau = 180.0;  // s, the shared stopping rule (0: off)
  double plateau_crossings = 2.0;  // ... at least this many reachable-box diagonals at max speed
  bool quick = false;
  bool no_plots = false;
  // `topex bench report`: results.csv files to merge into one report
  bool report = false;
  std::vector<std::string> report_csvs;
};

void addBenchCommand(CLI::App& app, BenchOptions& options);
int runBench(const BenchOptions& options);

void addWorldsCommand(CLI::App& app);
int runWorlds();

}  // namespace topex
