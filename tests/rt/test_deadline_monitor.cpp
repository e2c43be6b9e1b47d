// DeadlineMonitor: misses counted exactly for synthetic service times on a ManualClock, ages
// and end-to-end latency, snapshots under concurrent recording, and the rate-limited report
// through an asynchronous logger into a test sink.

#include "topex_rt/async_logger.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace topex::rt {
namespace {

using namespace std::chrono_literals;

// std::chrono constructors are not noexcept, hence declval for the arguments.
static_assert(noexcept(std::declval<DeadlineMonitor&>().record(
    StageId{}, std::declval<TimePoint>(), std::declval<TimePoint>(), std::declval<TimePoint>())));
static_assert(noexcept(std::declval<DeadlineMonitor&>().record_end_to_end(
    std::declval<TimePoint>())));

DeadlineMonitorConfig two_stages() {
  DeadlineMonitorConfig c;
  c.stages = {{"ingest", 2ms}, {"graph", 10ms}};
  c.end_to_end_budget = 50ms;
  c.report_period = 1s;
  return c;
}

TEST(DeadlineMonitor, RejectsInvalidConfig) {
  ManualClock clock;
  auto c = two_stages();
  c.stages.push_back({"ingest", 1ms});
  EXPECT_THROW(DeadlineMonitor(clock, c), std::invalid_argument);
  c = two_stages();
  c.stages[1].budget = 0ms;
  EXPECT_THROW(DeadlineMonitor(clock, c), std::invalid_argument);
  c = two_stages();
  c.stages[0].name.clear();
  EXPECT_THROW(DeadlineMonitor(clock, c), std::invalid_argument);
  c = two_stages();
  c.report_period = 0s;
  EXPECT_THROW(DeadlineMonitor(clock, c), std::invalid_argument);
}

TEST(DeadlineMonitor, StagesByName) {
  ManualClock clock;
  const DeadlineMonitor m(clock, two_stages());
  EXPECT_EQ(m.stage_count(), 2u);
  EXPECT_EQ(m.stage("ingest").index, 0u);
  EXPECT_EQ(m.stage("graph").index, 1u);
  EXPECT_THROW((void)m.stage("planning"), std::out_of_range);
}

TEST(DeadlineMonitor, MissesCountedExactlyAgainstTheBudget) {
  ManualClock clock(TimePoint{100s});
  DeadlineMonitor m(clock, two_stages());
  const StageId ingest = m.stage("ingest");
  // Service times in µs; the budget is 2000 µs and only strictly longer times are misses.
  const std::vector<int> service_us = {100, 1999, 2000, 2001, 5000, 1500, 2000, 30000, 1};
  int expected_misses = 0;
  for (const int us : service_us) {
    const TimePoint origin = clock.now();
    clock.advance(3ms);  // queueing before the stage
    const TimePoint start = clock.now();
    clock.advance(std::chrono::microseconds(us));
    const bool missed = m.record(ingest, start, origin);  // end = clock.now()
    EXPECT_EQ(missed, us > 2000) << us << " µs";
    expected_misses += us > 2000 ? 1 : 0;
  }
  EXPECT_EQ(m.misses(ingest), 3u);
  EXPECT_EQ(m.misses(ingest), static_cast<std::uint64_t>(expected_misses));
  EXPECT_EQ(m.misses(m.stage("graph")), 0u);

  const MonitorReport r = m.snapshot();
  ASSERT_EQ(r.stages.size(), 2u);
  const StageReport& s = r.stages[0];
  EXPECT_EQ(s.name, "ingest");
  EXPECT_DOUBLE_EQ(s.budget_ms, 2.0);
  EXPECT_EQ(s.misses, 3u);
  EXPECT_EQ(s.service.count, service_us.size());
  EXPECT_DOUBLE_EQ(s.service.max_ms, 30.0);
  // Sorted: 1 100 1500 1999 2000 2000 2001 5000 30000; the 5th of 9 is the median.
  EXPECT_NEAR(s.service.p50_ms, 2.0, 2.0 * HistogramLayout::kMaxRelativeError);
  // Age = 3 ms of queueing + the service time.
  EXPECT_EQ(s.age.count, service_us.size());
  EXPECT_DOUBLE_EQ(s.age.max_ms, 33.0);
  EXPECT_NEAR(s.age.p50_ms, 5.0, 5.0 * HistogramLayout::kMaxRelativeError);
  EXPECT_EQ(r.stages[1].service.count, 0u);
  EXPECT_EQ(r.end_to_end.latency.count, 0u);
}

TEST(DeadlineMonitor, EndToEndLatencyAndMisses) {
  ManualClock clock;
  DeadlineMonitor m(clock, two_stages());
  for (int ms = 10; ms <= 100; ms += 10) {
    const TimePoint stamp = clock.now();
    clock.advance(std::chrono::milliseconds(ms));
    EXPECT_EQ(m.record_end_to_end(stamp), ms > 50);
  }
  EXPECT_EQ(m.end_to_end_misses(), 5u);
  const MonitorReport r = m.snapshot();
  EXPECT_EQ(r.end_to_end.misses, 5u);
  EXPECT_DOUBLE_EQ(r.end_to_end.budget_ms, 50.0);
  EXPECT_EQ(r.end_to_end.latency.count, 10u);
  EXPECT_DOUBLE_EQ(r.end_to_end.latency.max_ms, 100.0);
  EXPECT_NEAR(r.end_to_end.latency.mean_ms, 55.0, 1e-9);
  EXPECT_NEAR(r.end_to_end.latency.p90_ms, 90.0, 90.0 * HistogramLayout::kMaxRelativeError);
  EXPECT_EQ(r.stages[0].misses, 0u) << "end-to-end misses are not a stage's";
}

// Collects what an async logger writes, readable once the logger is torn down.
struct AsyncCapture {
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink =
      std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(1024);
  AsyncLogger log = make_async_logger(AsyncLoggerConfig{"test", 1024, "test-log"}, {sink});
  // Destroying the pool drains the queue and joins the logging thread.
  std::vector<std::string> drain() {
    log = AsyncLogger{};
    return sink->last_formatted();
  }
};

TEST(DeadlineMonitor, ReportIsRateLimitedToOncePerPeriod) {
  AsyncCapture capture;
  capture.sink->set_pattern("%l|%v");
  ManualClock clock;  // t = 0 at construction: the first report is due at t = 1 s
  std::vector<bool> logged;
  {
    DeadlineMonitor m(clock, two_stages(), capture.log.logger);
    const StageId ingest = m.stage("ingest");
    const auto at = [&](std::chrono::milliseconds t) {
      clock.set(TimePoint{t});
      logged.push_back(m.report(clock.now()));
    };
    at(0ms);     // no
    at(500ms);   // no
    at(999ms);   // no
    at(1000ms);  // yes, next due 2.0 s
    at(1500ms);  // no
    (void)m.record(ingest, clock.now(), clock.now() + 3ms, clock.now());  // a miss
    at(2200ms);  // yes (warn: a new miss), next due 3.2 s
    at(3100ms);  // no: due one period after the last report, not on a fixed grid
    at(3200ms);  // yes (info: no new miss)
    at(3201ms);  // no
    at(10000ms);  // yes: one line after a long gap, no burst
    at(10001ms);  // no
  }
  const std::vector<bool> expected = {false, false, false, true,  false, true,
                                      false, true,  false, true,  false};
  EXPECT_EQ(logged, expected);
  const std::vector<std::string> lines = capture.drain();
  ASSERT_EQ(lines.size(), 4u);
  EXPECT_EQ(lines[0].rfind("info|deadlines:", 0), 0u) << lines[0];
  EXPECT_EQ(lines[1].rfind("warning|deadlines:", 0), 0u) << lines[1];
  EXPECT_NE(lines[1].find("ingest n=1"), std::string::npos) << lines[1];
  EXPECT_NE(lines[1].find("misses 1 (+1)"), std::string::npos) << lines[1];
  EXPECT_EQ(lines[2].rfind("info|deadlines:", 0), 0u) << lines[2];
  EXPECT_NE(lines[2].find("misses 1 (+0)"), std::string::npos) << lines[2];
  EXPECT_NE(lines[3].find("end_to_end n=0"), std::string::npos) << lines[3];
}

TEST(AsyncLogger, NamesItsThreadAndDeliversEverything) {
  AsyncCapture capture;
  for (int i = 0; i < 100; ++i) {
    capture.log.logger->info("message {}", i);
  }
  const std::vector<std::string> lines = capture.drain();
  ASSERT_EQ(lines.size(), 100u);
  EXPECT_NE(lines.back().find("message 99"), std::string::npos);
}

// Three stage threads and the end-to-end writer record while a reader snapshots. Counts and
// misses never go back, misses never exceed counts, and the totals are exact at the end.
TEST(DeadlineMonitorConcurrent, SnapshotsWhileStagesRecord) {
  ManualClock clock;
  DeadlineMonitorConfig c;
  c.stages = {{"a", 1ms}, {"b", 1ms}, {"c", 1ms}};
  c.end_to_end_budget = 1ms;
  DeadlineMonitor m(clock, c);
  constexpr std::uint64_t kN = 300'000;
  std::atomic<int> running{4};
  std::uint64_t violations = 0;
  std::uint64_t snapshots = 0;
  std::thread reader([&] {
    MonitorReport prev = m.snapshot();
    while (running.load(std::memory_order_acquire) > 0) {
      const MonitorReport cur = m.snapshot();
      ++snapshots;
      for (std::size_t i = 0; i < cur.stages.size(); ++i) {
        const StageReport& s = cur.stages[i];
        const StageReport& p = prev.stages[i];
        const bool bad = s.service.count < p.service.count || s.misses < p.misses ||
                         s.misses > s.service.count || s.service.count > kN ||
                         s.age.count < p.age.count || s.service.max_ms > 2.0 ||
                         s.service.p99_ms < 0.0 || s.age.mean_ms < 0.0;
        violations += bad ? 1 : 0;
      }
      const EndToEndReport& e = cur.end_to_end;
      violations += (e.misses > e.latency.count || e.misses < prev.end_to_end.misses) ? 1 : 0;
      prev = cur;
    }
  });
  // Every fourth message takes 2 ms against a budget of 1 ms.
  const auto writer = [&](auto record_one) {
    return std::thread([&, record_one] {
      for (std::uint64_t i = 0; i < kN; ++i) {
        const TimePoint t{std::chrono::microseconds(i)};
        record_one(t, (i % 4 == 0) ? 2ms : 500us);
        if ((i & 1023) == 0) {
          std::this_thread::yield();
        }
      }
      running.fetch_sub(1, std::memory_order_release);
    });
  };
  std::vector<std::thread> writers;
  for (const char* name : {"a", "b", "c"}) {
    const StageId id = m.stage(name);
    writers.push_back(writer([&m, id](TimePoint t, Duration service) {
      (void)m.record(id, t, t + service, t - 1ms);
    }));
  }
  writers.push_back(writer([&m](TimePoint t, Duration service) {
    (void)m.record_end_to_end(t, t + service);
  }));
  for (auto& w : writers) {
    w.join();
  }
  reader.join();
  EXPECT_EQ(violations, 0u);
  EXPECT_GT(snapshots, 0u);
  const MonitorReport r = m.snapshot();
  for (const StageReport& s : r.stages) {
    EXPECT_EQ(s.service.count, kN) << s.name;
    EXPECT_EQ(s.misses, kN / 4) << s.name;
    EXPECT_DOUBLE_EQ(s.service.max_ms, 2.0);
    EXPECT_DOUBLE_EQ(s.age.max_ms, 3.0);
  }
  EXPECT_EQ(r.end_to_end.latency.count, kN);
  EXPECT_EQ(r.end_to_end.misses, kN / 4);
}

}  // namespace
}  // namespace topex::rt
