// Deadline monitoring of the real-time pipeline (DESIGN.md, "Deadline monitoring"): per stage
// the service time and the message age in histograms against a budget, and the end-to-end
// age from sensor timestamp to goal on the wire, with a rate-limited log report.
#pragma once

#include <cstddef>
#include <cstdint>
#include <memory>
#include <string>
#include <string_view>
#include <vector>

#include <spdlog/logger.h>

#include "topex_rt/clock.hpp"
#include "topex_rt/latency_histogram.hpp"

namespace topex::rt {

/// A stage and its per-message service-time budget.
struct StageBudget {
  std::string name;
  Duration budget{};  // a message whose service time exceeds this is a miss
};

/// Settings of a DeadlineMonitor; budgets come from the NUC profile in the daemon's config.
struct DeadlineMonitorConfig {
  std::vector<StageBudget> stages;                               // every stage, pipeline order
  Duration end_to_end_budget = std::chrono::milliseconds(500);   // sensor stamp -> goal sent
  Duration report_period = std::chrono::seconds(10);             // at most one log line per
};

/// Index of a stage in the monitor, from DeadlineMonitor::stage().
struct StageId {
  std::uint32_t index = 0;
};

/// A histogram snapshot in milliseconds, for the stats output.
struct LatencyStats {
  std::uint64_t count = 0;
  double p50_ms = 0.0;
  double p90_ms = 0.0;
  double p99_ms = 0.0;
  double max_ms = 0.0;
  double mean_ms = 0.0;
};
[[nodiscard]] LatencyStats summarize(const HistogramSnapshot& s) noexcept;

struct StageReport {
  std::string name;
  double budget_ms = 0.0;
  std::uint64_t misses = 0;  // service time over budget
  LatencyStats service;      // start to end of the stage's work on a message
  LatencyStats age;          // message origin stamp to the end of the stage's work
};

struct EndToEndReport {
  double budget_ms = 0.0;
  std::uint64_t misses = 0;
  LatencyStats latency;  // sensor timestamp to goal on the wire
};

/// Everything the monitor knows, for the daemon's stats JSON.
struct MonitorReport {
  std::vector<StageReport> stages;  // in configuration order
  EndToEndReport end_to_end;
};

/// Per-stage latency histograms and miss counters with a rate-limited log report.
///
/// Stages are fixed at construction; nothing allocates afterwards except snapshot().
/// Threading:
///  - record(id, ...) is wait-free and allocation-free; each StageId is recorded by exactly one
///    thread (its stage thread). record_end_to_end() likewise by exactly one thread (the one
///    that puts goals on the wire).
///  - snapshot() and misses() may be called from any thread at any time.
///  - report() is for one housekeeping thread (the daemon's main/stats loop), never a stage
///    thread: it formats a line and hands it to the logger. With an async logger
///    (make_async_logger) that is a queue insertion; the I/O runs on the logging thread.
class DeadlineMonitor {
 public:
  /// Throws std::invalid_argument on an empty or duplicate stage name, or a non-positive
  /// budget or period. A null logger means spdlog's default logger.
  DeadlineMonitor(const Clock& clock, DeadlineMonitorConfig config,
                  std::shared_ptr<spdlog::logger> logger = nullptr);
  ~DeadlineMonitor();

  DeadlineMonitor(const DeadlineMonitor&) = delete;
  DeadlineMonitor& operator=(const DeadlineMonitor&) = delete;

  /// The id of a configured stage; throws std::out_of_range for an unknown name.
  [[nodiscard]] StageId stage(std::string_view name) const;
  [[nodiscard]] std::size_t stage_count() const noexcept { return stage_count_; }

  /// The monitor's clock, for stages that take their start stamp from it.
  [[nodiscard]] TimePoint now() const noexcept { return clock_.now(); }

  /// One message through stage id: worked on from start to end, originally stamped origin.
  /// Returns true when the service time (end - start) exceeded the budget.
  bool record(StageId id, TimePoint start, TimePoint end, TimePoint origin) noexcept;
  /// As above with end = now().
  bool record(StageId id, TimePoint start, TimePoint origin) noexcept {
    return record(id, start, clock_.now(), origin);
  }

  /// A goal went on the wire at on_wire for a scan stamped origin. True on a budget miss.
  bool record_end_to_end(TimePoint origin, TimePoint on_wire) noexcept;
  bool record_end_to_end(TimePoint origin) noexcept {
    return record_end_to_end(origin, clock_.now());
  }

  /// Misses of stage id so far, e.g. for a stage deciding to degrade.
  [[nodiscard]] std::uint64_t misses(StageId id) const noexcept;
  [[nodiscard]] std::uint64_t end_to_end_misses() const noexcept;

  [[nodiscard]] MonitorReport snapshot() const;

  /// Logs one summary line if a report period has passed since the last one (the first is
  /// due one period after construction); returns whether it logged. The level is warn when
  /// any budget was missed since the previous report, info otherwise.
  bool report(TimePoint now);

 private:
  struct Slot;

  const Clock& clock_;
  std::size_t stage_count_;
  std::unique_ptr<Slot[]> slots_;  // stages, then the end-to-end slot
  Duration report_period_;
  TimePoint next_report_;
  std::vector<std::uint64_t> reported_misses_;  // per slot, as of the last report
  std::shared_ptr<spdlog::logger> logger_;
};

}  // namespace topex::rt
