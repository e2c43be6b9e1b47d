#pragma once
// The exploration benchmark's tables: one row per run in results.csv, and report.md's medians
// and ratios per world.

#include "run_output.hpp"
#include "topex/mission/lockstep_mission.hpp"

#include <optional>
#include <string>
#include <vector>

namespace topex {

// One run, as summary.json has it (the fields results.csv keeps).
struct RunRow {
  std::string world;
  std::string planner;
  uint64_t seed = 0;
  double sim_time_s = 0.0;
  double explored_volume_m3 = 0.0;
  double detected_volume_m3 = 0.0;
  double reachable_volume_m3 = 0.0;
  double coverage = 0.0;
  double efficiency_m3s = 0.0;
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
  // Absent in a results.csv written before the column existed.
  std::optional<double> efficiency_active_m3s;
};

RunRow makeRunRow(const RunInfo& info, const MissionResult& result);

// results.csv: a header line, then one line per row; empty fields for absent times.
std::string resultsCsv(const std::vector<RunRow>& rows);
// Parses what resultsCsv wrote, and the older files without the last column
// (efficiency_active_m3s). Throws std::runtime_error naming the line on malformed input.
std::vector<RunRow> parseResultsCsv(const std::string& text);

// report.md: per world, per planner the medians over seeds of efficiency (whole run and active
// exploration, each with its ratio to gbplanner's), time to 90 %,
// coverage, distance, average speed / max_speed, collisions (total), planner step p50/p99, and
// the ratios of each planner's median efficiency to gbplanner's and of its median time to 90 %
// to the oracle's (where those planners ran).
std::string benchReport(const std::vector<RunRow>& rows, double max_speed);

// Median of the values (the mean of the middle two for an even count); nullopt when empty.
std::optional<double> median(std::vector<double> values);

}  // namespace topex
