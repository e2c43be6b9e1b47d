#include "topex_rt/deadline_monitor.hpp"

#include <atomic>
#include <cassert>
#include <iterator>
#include <stdexcept>
#include <utility>

#include <fmt/format.h>
#include <spdlog/spdlog.h>

#include "topex_rt/spsc_ring.hpp"  // kCacheLine

namespace topex::rt {

// One cache line set per stage so that stage threads recording side by side don't share lines.
struct alignas(kCacheLine) DeadlineMonitor::Slot {
  LatencyHistogram service;
  LatencyHistogram age;
  std::atomic<std::uint64_t> misses{0};
  std::string name;
  Duration budget{};
};

namespace {

double to_ms(std::chrono::nanoseconds d) noexcept {
  return std::chrono::duration<double, std::milli>(d).count();
}

// Misses are published after the histogram (release) and read before it (acquire), so a
// snapshot never shows more misses than recorded messages.
void count_miss(std::atomic<std::uint64_t>& misses) noexcept {
  misses.store(misses.load(std::memory_order_relaxed) + 1, std::memory_order_release);
}

}  // namespace

LatencyStats summarize(const HistogramSnapshot& s) noexcept {
  LatencyStats out;
  out.count = s.count();
  out.p50_ms = to_ms(s.p50());
  out.p90_ms = to_ms(s.p90());
  out.p99_ms = to_ms(s.p99());
  out.max_ms = to_ms(s.max());
  out.mean_ms = s.mean_ns() / 1e6;
  return out;
}

DeadlineMonitor::DeadlineMonitor(const Clock& clock, DeadlineMonitorConfig config,
                                 std::shared_ptr<spdlog::logger> logger)
    : clock_(clock),
      stage_count_(config.stages.size()),
      slots_(std::make_unique<Slot[]>(stage_count_ + 1)),
      report_period_(config.report_period),
      next_report_(clock.now() + config.report_period),
      reported_misses_(stage_count_ + 1, 0),
      logger_(logger ? std::move(logger) : spdlog::default_logger()) {
  if (config.report_period <= Duration::zero()) {
    throw std::invalid_argument("DeadlineMonitor: report_period must be positive");
  }
  if (config.end_to_end_budget <= Duration::zero()) {
    throw std::invalid_argument("DeadlineMonitor: end_to_end_budget must be positive");
  }
  for (std::size_t i = 0; i < stage_count_; ++i) {
    StageBudget& s = config.stages[i];
    if (s.name.empty()) {
      throw std::invalid_argument("DeadlineMonitor: empty stage name");
    }
    if (s.budget <= Duration::zero()) {
      throw std::invalid_argument("DeadlineMonitor: stage '" + s.name + "' needs a budget");
    }
    for (std::size_t j = 0; j < i; ++j) {
      if (slots_[j].name == s.name) {
        throw std::invalid_argument("DeadlineMonitor: duplicate stage '" + s.name + "'");
      }
    }
    slots_[i].name = std::move(s.name);
    slots_[i].budget = s.budget;
  }
  slots_[stage_count_].name = "end_to_end";
  slots_[stage_count_].budget = config.end_to_end_budget;
}

DeadlineMonitor::~DeadlineMonitor() = default;

StageId DeadlineMonitor::stage(std::string_view name) const {
  for (std::size_t i = 0; i < stage_count_; ++i) {
    if (slots_[i].name == name) {
      return StageId{static_cast<std::uint32_t>(i)};
    }
  }
  throw std::out_of_range("DeadlineMonitor: no stage '" + std::string(name) + "'");
}

bool DeadlineMonitor::record(StageId id, TimePoint start, TimePoint end,
                             TimePoint origin) noexcept {
  assert(id.index < stage_count_ && "StageId from another monitor");
  Slot& slot = slots_[id.index];
  const Duration service = end - start;
  slot.service.record(service);
  slot.age.record(end - origin);
  const bool missed = service > slot.budget;
  if (missed) {
    count_miss(slot.misses);
  }
  return missed;
}

bool DeadlineMonitor::record_end_to_end(TimePoint origin, TimePoint on_wire) noexcept {
  Slot& slot = slots_[stage_count_];
  const Duration latency = on_wire - origin;
  slot.age.record(latency);
  const bool missed = latency > slot.budget;
  if (missed) {
    count_miss(slot.misses);
  }
  return missed;
}

std::uint64_t DeadlineMonitor::misses(StageId id) const noexcept {
  assert(id.index < stage_count_);
  return slots_[id.index].misses.load(std::memory_order_acquire);
}

std::uint64_t DeadlineMonitor::end_to_end_misses() const noexcept {
  return slots_[stage_count_].misses.load(std::memory_order_acquire);
}

MonitorReport DeadlineMonitor::snapshot() const {
  MonitorReport out;
  out.stages.reserve(stage_count_);
  // One snapshot buffer reused: it is 6.4 kB.
  auto snap = std::make_unique<HistogramSnapshot>();
  for (std::size_t i = 0; i < stage_count_; ++i) {
    const Slot& slot = slots_[i];
    StageReport r;
    r.name = slot.name;
    r.budget_ms = to_ms(slot.budget);
    r.misses = slot.misses.load(std::memory_order_acquire);
    slot.service.snapshot_into(*snap);
    r.service = summarize(*snap);
    slot.age.snapshot_into(*snap);
    r.age = summarize(*snap);
    out.stages.push_back(std::move(r));
  }
  const Slot& e2e = slots_[stage_count_];
  out.end_to_end.budget_ms = to_ms(e2e.budget);
  out.end_to_end.misses = e2e.misses.load(std::memory_order_acquire);
  e2e.age.snapshot_into(*snap);
  out.end_to_end.latency = summarize(*snap);
  return out;
}

bool DeadlineMonitor::report(TimePoint now) {
  if (now < next_report_) {
    return false;
  }
  // Due again one full period after this report, whenever it happened: no catch-up burst
  // after a stall of the reporting thread.
  next_report_ = now + report_period_;
  const MonitorReport r = snapshot();
  bool missed = false;
  fmt::memory_buffer line;
  auto out = std::back_inserter(line);
  fmt::format_to(out, "deadlines:");
  for (std::size_t i = 0; i < stage_count_; ++i) {
    const StageReport& s = r.stages[i];
    const std::uint64_t fresh = s.misses - reported_misses_[i];
    reported_misses_[i] = s.misses;
    missed = missed || fresh > 0;
    fmt::format_to(out,
                   " {} n={} p50/p99/max {:.2f}/{:.2f}/{:.2f} ms (budget {:.2f}) age p99 "
                   "{:.2f} ms misses {} (+{});",
                   s.name, s.service.count, s.service.p50_ms, s.service.p99_ms,
                   s.service.max_ms, s.budget_ms, s.age.p99_ms, s.misses, fresh);
  }
  const EndToEndReport& e = r.end_to_end;
  const std::uint64_t fresh = e.misses - reported_misses_[stage_count_];
  reported_misses_[stage_count_] = e.misses;
  missed = missed || fresh > 0;
  fmt::format_to(out,
                 " end_to_end n={} p50/p99/max {:.2f}/{:.2f}/{:.2f} ms (budget {:.2f}) misses "
                 "{} (+{})",
                 e.latency.count, e.latency.p50_ms, e.latency.p99_ms, e.latency.max_ms,
                 e.budget_ms, e.misses, fresh);
  logger_->log(missed ? spdlog::level::warn : spdlog::level::info, "{}",
               fmt::string_view(line.data(), line.size()));
  return true;
}

}  // namespace topex::rt
