#include "bench_report.hpp"

#include <fmt/core.h>

#include <algorithm>
#include <map>
#include <set>
#include <sstream>
#include <stdexcept>

namespace topex {

namespace {

const char* kHeader =
    "world,planner,seed,sim_time_s,explored_volume_m3,detected_volume_m3,reachable_volume_m3,"
    "coverage,efficiency_m3s,time_to_50_s,time_to_90_s,distance_m,avg_speed_ms,max_speed_ms,"
    "collisions,completed,stop_reason,planner_ms_p50,planner_ms_p99,planner_ms_max";
const char* kHeaderActive = ",efficiency_active_m3s";

std::string optionalField(const std::optional<double>& v) {
  return v ? fmt::format("{:.6g}", *v) : std::string();
}

std::vector<std::string> splitCsv(const std::string& line) {
  std::vector<std::string> out;
  std::string field;
  for (char c : line) {
    if (c == ',') {
      out.push_back(field);
      field.clear();
    } else {
      field += c;
    }
  }
  out.push_back(field);
  return out;
}

std::string cell(const std::optional<double>& v, const char* format) {
  return v ? fmt::format(fmt::runtime(format), *v) : std::string("—");
}

}  // namespace

RunRow makeRunRow(const RunInfo& info, const MissionResult& r) {
  RunRow row;
  row.world = info.world;
  row.planner = info.planner;
  row.seed = info.seed;
  row.sim_time_s = r.sim_time_s;
  row.explored_volume_m3 = r.explored_volume_m3;
  row.detected_volume_m3 = r.detected_volume_m3;
  row.reachable_volume_m3 = r.reachable_volume_m3;
  row.coverage = r.coverage;
  row.efficiency_m3s = r.efficiency_m3s;
  row.time_to_50_s = r.time_to_50_s;
  row.time_to_90_s = r.time_to_90_s;
  row.distance_m = r.distance_m;
  row.avg_speed_ms = r.avg_speed_ms;
  row.max_speed_ms = r.max_speed_ms;
  row.collisions = r.collisions;
  row.completed = r.completed;
  row.stop_reason = r.stop_reason;
  row.planner_ms_p50 = r.planner_ms_p50;
  row.planner_ms_p99 = r.planner_ms_p99;
  row.planner_ms_max = r.planner_ms_max;
  row.efficiency_active_m3s = r.efficiency_active_m3s;
  return row;
}

std::string resultsCsv(const std::vector<RunRow>& rows) {
  std::string out = std::string(kHeader) + kHeaderActive + "\n";
  for (const RunRow& r : rows) {
    out += fmt::format(
        "{},{},{},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{:.6g},{},{},{:.6g},{:.6g},{:.6g},{},{},{},"
        "{:.6g},{:.6g},{:.6g},{}\n",
        r.world, r.planner, r.seed, r.sim_time_s, r.explored_volume_m3, r.detected_volume_m3,
        r.reachable_volume_m3, r.coverage, r.efficiency_m3s, optionalField(r.time_to_50_s),
        optionalField(r.time_to_90_s), r.distance_m, r.avg_speed_ms, r.max_speed_ms, r.collisions,
        r.completed ? "true" : "false", r.stop_reason, r.planner_ms_p50, r.planner_ms_p99,
        r.planner_ms_max, optionalField(r.efficiency_active_m3s));
  }
  return out;
}

std::vector<RunRow> parseResultsCsv(const std::string& text) {
  std::istringstream in(text);
  std::string line;
  std::vector<RunRow> rows;
  int number = 0;
  size_t fields = 20;
  while (std::getline(in, line)) {
    ++number;
    if (!line.empty() && line.back() == '\r') line.pop_back();
    if (number == 1) {
      if (line == std::string(kHeader) + kHeaderActive) {
        fields = 21;
      } else if (line != kHeader) {
        throw std::runtime_error("results.csv line 1: unexpected header");
      }
      continue;
    }
    if (line.empty()) continue;
    const std::vector<std::string> f = splitCsv(line);
    if (f.size() != fields) {
      throw std::runtime_error(fmt::format("results.csv line {}: {} fields, expected {}", number,
                                           f.size(), fields));
    }
    try {
      auto num = [](const std::string& s) { return std::stod(s); };
      auto opt = [&](const std::string& s) -> std::optional<double> {
        if (s.empty()) return std::nullopt;
        return num(s);
      };
      RunRow r;
      r.world = f[0];
      r.planner = f[1];
      r.seed = std::stoull(f[2]);
      r.sim_time_s = num(f[3]);
      r.explored_volume_m3 = num(f[4]);
      r.detected_volume_m3 = num(f[5]);
      r.reachable_volume_m3 = num(f[6]);
      r.coverage = num(f[7]);
      r.efficiency_m3s = num(f[8]);
      r.time_to_50_s = opt(f[9]);
      r.time_to_90_s = opt(f[10]);
      r.distance_m = num(f[11]);
      r.avg_speed_ms = num(f[12]);
      r.max_speed_ms = num(f[13]);
      r.collisions = std::stoi(f[14]);
      if (f[15] != "true" && f[15] != "false") throw std::invalid_argument("completed");
      r.completed = f[15] == "true";
      r.stop_reason = f[16];
      r.planner_ms_p50 = num(f[17]);
      r.planner_ms_p99 = num(f[18]);
      r.planner_ms_max = num(f[19]);
      if (fields == 21) r.efficiency_active_m3s = opt(f[20]);
      rows.push_back(std::move(r));
    } catch (const std::exception& e) {
      throw std::runtime_error(fmt::format("results.csv line {}: bad value ({})", number, e.what()));
    }
  }
  return rows;
}

std::optional<double> median(std::vector<double> values) {
  if (values.empty()) return std::nullopt;
  std::sort(values.begin(), values.end());
  const size_t n = values.size();
  return n % 2 == 1 ? values[n / 2] : 0.5 * (values[n / 2 - 1] + values[n / 2]);
}

std::string benchReport(const std::vector<RunRow>& rows, double max_speed) {
  std::vector<std::string> worlds;
  std::vector<std::string> planners;
  for (const RunRow& r : rows) {
    if (std::find(worlds.begin(), worlds.end(), r.world) == worlds.end()) worlds.push_back(r.world);
    if (std::find(planners.begin(), planners.end(), r.planner) == planners.end()) {
      planners.push_back(r.planner);
    }
  }
  struct Stats {
    int runs = 0;
    std::optional<double> efficiency, active, t90, coverage, distance, speed_ratio, p50, p99;
    int collisions = 0;
    int reached90 = 0;
  };
  std::ostringstream md;
  md << "# Exploration benchmark\n\n"
     << "Medians over seeds. Efficiency is the median of the per-second exploration rates of a "
        "run (the paper's definition); time to 90 % is of the reachable volume; a run that never "
        "reached 90 % counts as missing there (runs reaching 90 % are counted). Active "
        "efficiency is the same median over the exploration itself, up to the second the run "
        "first held 99 % of its own final explored volume: the whole-run median also counts a "
        "run's tail after it stopped finding space (a stopping rule's wait, flying on to the "
        "time limit), which no planner declaring completion pays; — where a results.csv "
        "predates the column.\n";
  for (const std::string& world : worlds) {
    std::map<std::string, Stats> stats;
    for (const std::string& planner : planners) {
      std::vector<double> eff, active, t90, cov, dist, speed, p50, p99;
      bool all_active = true;
      Stats s;
      for (const RunRow& r : rows) {
        if (r.world != world || r.planner != planner) continue;
        ++s.runs;
        eff.push_back(r.efficiency_m3s);
        if (r.efficiency_active_m3s) {
          active.push_back(*r.efficiency_active_m3s);
        } else {
          all_active = false;
        }
        if (r.time_to_90_s) {
          t90.push_back(*r.time_to_90_s);
          ++s.reached90;
        }
        cov.push_back(r.coverage);
        dist.push_back(r.distance_m);
        speed.push_back(r.avg_speed_ms / max_speed);
        p50.push_back(r.planner_ms_p50);
        p99.push_back(r.planner_ms_p99);
        s.collisions += r.collisions;
      }
      if (s.runs == 0) continue;
      s.efficiency = median(eff);
      // A median over only some seeds would not be comparable with the other planners'.
      if (all_active) s.active = median(active);
      s.t90 = median(t90);
      s.coverage = median(cov);
      s.distance = median(dist);
      s.speed_ratio = median(speed);
      s.p50 = median(p50);
      s.p99 = median(p99);
      stats[planner] = s;
    }
    const auto base = stats.find("gbplanner");
    const auto oracle = stats.find("oracle");
    md << "\n## " << world << "\n\n"
       << "| planner | runs | efficiency m³/s | × gbplanner | active efficiency m³/s | × gbplanner "
          "| time to 90 % | × oracle | reached 90 % | coverage | distance m | avg speed / max | "
          "collisions | step p50 ms | step p99 ms |\n"
       << "|---|---|---|---|---|---|---|---|---|---|---|---|---|---|---|\n";
    for (const std::string& planner : planners) {
      const auto it = stats.find(planner);
      if (it == stats.end()) continue;
      const Stats& s = it->second;
      std::optional<double> eff_ratio, active_ratio, t90_ratio;
      if (base != stats.end() && base->second.efficiency && *base->second.efficiency > 0.0) {
        eff_ratio = *s.efficiency / *base->second.efficiency;
      }
      if (base != stats.end() && s.active && base->second.active && *base->second.active > 0.0) {
        active_ratio = *s.active / *base->second.active;
      }
      if (oracle != stats.end() && oracle->second.t90 && s.t90 && *oracle->second.t90 > 0.0) {
        t90_ratio = *s.t90 / *oracle->second.t90;
      }
      md << "| " << planner << " | " << s.runs << " | " << cell(s.efficiency, "{:.2f}") << " | "
         << cell(eff_ratio, "{:.2f}") << " | " << cell(s.active, "{:.2f}") << " | "
         << cell(active_ratio, "{:.2f}") << " | " << cell(s.t90, "{:.0f} s") << " | "
         << cell(t90_ratio, "{:.2f}") << " | " << s.reached90 << "/" << s.runs << " | "
         << cell(s.coverage ? std::optional<double>(100.0 * *s.coverage) : std::nullopt,
                 "{:.1f} %")
         << " | " << cell(s.distance, "{:.0f}") << " | " << cell(s.speed_ratio, "{:.2f}") << " | "
         << s.collisions << " | " << cell(s.p50, "{:.1f}") << " | " << cell(s.p99, "{:.1f}")
         << " |\n";
    }
  }
  return md.str();
}

}  // namespace topex
