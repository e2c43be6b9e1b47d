// The allocation counter counts (so the zero-allocation checks below can fail), and the
// real-time paths of rt allocate nothing once constructed: histogram, monitor, doorbell,
// rings, clocks, and a whole stage loop in steady state.

#include "topex_rt/alloc_counter.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "topex_rt/doorbell.hpp"
#include "topex_rt/latency_histogram.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/spsc_ring.hpp"
#include "topex_rt/stage_thread.hpp"

#include <gtest/gtest.h>

#include <pthread.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <memory>
#include <new>
#include <string>
#include <thread>
#include <vector>

namespace topex::rt {
namespace {

using namespace std::chrono_literals;
using alloc_counter::Scope;

// Keeps the optimiser from removing an allocation whose result is unused.
template <typename T>
void keep(T&& value) {
  asm volatile("" : : "g"(&value) : "memory");
}

TEST(AllocCounter, CountsEveryFormOfNewAndDelete) {
  Scope scope;
  {
    std::vector<int> v;
    v.push_back(1);
    keep(v);
  }
  const auto after_vector = scope.counted();
  EXPECT_EQ(after_vector.allocations, 1u);
  EXPECT_EQ(after_vector.deallocations, 1u);
  EXPECT_EQ(after_vector.bytes, sizeof(int));

  struct alignas(128) Wide {
    char c[128];
  };
  auto* a = new int(3);
  auto* b = new (std::nothrow) int[10];
  auto* c = new Wide;
  keep(a);
  keep(b);
  keep(c);
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(c) % 128, 0u);
  delete a;
  delete[] b;
  delete c;
  const auto after_all = scope.counted();
  EXPECT_EQ(after_all.allocations, 4u);
  EXPECT_EQ(after_all.deallocations, 4u);
}

TEST(AllocCounter, CountsPerThread) {
  Scope scope;
  std::uint64_t other = 0;
  std::thread t([&] {
    Scope inner;
    auto s = std::make_unique<std::string>(100, 'x');
    keep(s);
    other = inner.allocations();
  });
  t.join();
  const std::uint64_t here_before = scope.allocations();  // std::thread's own state, if any
  EXPECT_GE(other, 2u) << "the unique_ptr and the string's buffer";
  auto mine = std::make_unique<int>(1);
  keep(mine);
  EXPECT_EQ(scope.allocations(), here_before + 1) << "the other thread's are not counted here";
}

// C libraries allocate with malloc, not operator new: a thread's malloc, and a libc function's
// own, is counted on that thread, and an operator new once, not again as the malloc under it.
TEST(AllocCounter, CountsMallocOnItsThreadAndNewOnce) {
  if (!alloc_counter::counts_malloc()) {
    GTEST_SKIP() << "sanitizer build: the sanitizer's runtime owns malloc";
  }
  alloc_counter::Counts on_thread;
  std::thread t([&] {
    Scope scope;
    void* volatile p = std::malloc(40);
    keep(p);
    void* volatile q = std::calloc(3, 8);
    keep(q);
    void* volatile r = std::realloc(q, 1000);  // counted as an allocation and a free
    keep(r);
    void* aligned = nullptr;
    ASSERT_EQ(posix_memalign(&aligned, 256, 64), 0);
    keep(aligned);
    char* volatile copy = strdup("libc's own malloc");
    keep(copy);
    std::free(p);
    std::free(r);
    std::free(aligned);
    std::free(copy);
    std::free(nullptr);
    on_thread = scope.counted();
  });
  t.join();
  EXPECT_EQ(on_thread.c_allocations, 5u) << "malloc, calloc, realloc, posix_memalign, strdup";
  EXPECT_EQ(on_thread.c_deallocations, 5u) << "realloc's free of the old block and four frees";
  EXPECT_EQ(on_thread.c_bytes, 40u + 24u + 1000u + 64u + sizeof("libc's own malloc"));
  EXPECT_EQ(on_thread.allocations, on_thread.c_allocations);
  EXPECT_EQ(on_thread.deallocations, on_thread.c_deallocations);

  Scope scope;
  auto* one = new int(7);
  keep(one);
  delete one;
  const auto after_new = scope.counted();
  EXPECT_EQ(after_new.allocations, 1u);
  EXPECT_EQ(after_new.deallocations, 1u);
  EXPECT_EQ(after_new.c_allocations, 0u) << "the malloc under operator new is not counted again";
  EXPECT_EQ(after_new.c_deallocations, 0u);
}

// Another thread's mallocs, read through the registry as the daemon test reads a stage's.
TEST(AllocCounter, RegistryReadsAnotherThreadsMallocs) {
  if (!alloc_counter::counts_malloc()) {
    GTEST_SKIP() << "sanitizer build: the sanitizer's runtime owns malloc";
  }
  std::atomic<int> phase{0};
  std::thread worker([&] {
    pthread_setname_np(pthread_self(), "malloc-worker");
    phase.store(1);
    while (phase.load() != 2) std::this_thread::sleep_for(1ms);
    void* volatile p = std::malloc(123);
    keep(p);
    std::free(p);
    phase.store(3);
    while (phase.load() != 4) std::this_thread::sleep_for(1ms);
  });
  while (phase.load() != 1) std::this_thread::sleep_for(1ms);
  const auto before = alloc_counter::threads();
  phase.store(2);
  while (phase.load() != 3) std::this_thread::sleep_for(1ms);
  const auto after = alloc_counter::threads();
  phase.store(4);
  worker.join();
  int found = 0;
  const auto c = alloc_counter::between(before, after, "malloc-worker", &found);
  EXPECT_EQ(found, 1);
  EXPECT_EQ(c.allocations, 1u);
  EXPECT_EQ(c.c_allocations, 1u);
  EXPECT_EQ(c.c_bytes, 123u);
  EXPECT_EQ(c.c_deallocations, 1u);
}

// What a zero-allocation check must catch: a record path that builds a string.
TEST(AllocCounter, WouldCatchAnAllocatingRecordPath) {
  LatencyHistogram h;
  Scope scope;
  for (int i = 0; i < 10; ++i) {
    h.record(std::chrono::microseconds(i));
    std::string label = "record number " + std::to_string(i) + " of a long-named stage";
    keep(label);
  }
  EXPECT_GE(scope.allocations(), 10u);
}

TEST(ZeroAllocation, HistogramRecordAndSnapshotInto) {
  LatencyHistogram h;
  auto snap = std::make_unique<HistogramSnapshot>();
  Scope scope;
  for (std::uint64_t i = 0; i < 100'000; ++i) {
    h.record_ns(i * 7919);
  }
  h.snapshot_into(*snap);
  const auto p99 = snap->p99();
  snap->merge(*snap);
  keep(p99);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_EQ(snap->count(), 200'000u);
}

TEST(ZeroAllocation, MonitorRecordPaths) {
  ManualClock clock;
  DeadlineMonitorConfig config;
  config.stages = {{"ingest", 1ms}, {"planning", 5ms}};
  DeadlineMonitor m(clock, config);
  const StageId ingest = m.stage("ingest");
  const StageId planning = m.stage("planning");
  Scope scope;
  std::uint64_t missed = 0;
  for (int i = 0; i < 50'000; ++i) {
    const TimePoint origin = clock.now();
    const TimePoint start = m.now();
    clock.advance(std::chrono::microseconds(i % 3000));
    missed += m.record(ingest, start, origin) ? 1 : 0;
    missed += m.record(planning, start, m.now(), origin) ? 1 : 0;
    missed += m.record_end_to_end(origin) ? 1 : 0;
    missed += m.misses(ingest) > 1'000'000 ? 1 : 0;  // the read side, too
  }
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_GT(missed, 0u);
}

TEST(ZeroAllocation, DoorbellClocksAndRings) {
  Doorbell bell;
  SteadyClock steady;
  SpscRing<std::uint64_t> ring(64);
  PolicyRing<std::uint64_t> edge(8, OverflowPolicy::DropOldest);
  Scope scope;
  std::uint64_t sum = 0;
  for (std::uint64_t i = 0; i < 10'000; ++i) {
    const std::uint32_t token = bell.token();
    bell.ring();
    sum += bell.wait(token, 1ms) ? 1 : 0;
    sum += static_cast<std::uint64_t>(steady.now().time_since_epoch().count() & 1);
    std::uint64_t v = 0;
    (void)ring.try_push(i);
    (void)ring.try_pop(v);
    edge.push(i);
    edge.push(i + 1);
    (void)edge.try_pop(v);
    sum += v;
  }
  keep(sum);
  EXPECT_EQ(scope.allocations(), 0u);
}

// A stage as the daemon will run one: a StageThread draining an edge and recording into the
// monitor. After a warm-up the stage thread itself counts its allocations until stopped.
TEST(ZeroAllocation, StageLoopInSteadyState) {
  SteadyClock clock;
  DeadlineMonitorConfig config;
  config.stages = {{"stage", 10ms}};
  DeadlineMonitor monitor(clock, config);
  const StageId id = monitor.stage("stage");
  PolicyRing<TimePoint> edge(16, OverflowPolicy::DropOldest);
  Doorbell bell;
  constexpr std::uint64_t kWarmUp = 100;
  std::atomic<std::uint64_t> processed{0};
  std::atomic<std::uint64_t> steady_allocations{0};
  alloc_counter::Counts at_warm_up{};
  {
    StageThread stage(StageThreadConfig{"alloc-stage", -1, 0, 1ms}, bell, [&] {
      TimePoint origin;
      const TimePoint start = monitor.now();
      if (!edge.try_pop(origin)) {
        return false;
      }
      (void)monitor.record(id, start, origin);
      const std::uint64_t n = processed.load(std::memory_order_relaxed) + 1;
      if (n == kWarmUp) {
        at_warm_up = alloc_counter::this_thread();
      } else if (n > kWarmUp) {
        steady_allocations.store(alloc_counter::this_thread().allocations -
                                     at_warm_up.allocations,
                                 std::memory_order_relaxed);
      }
      processed.store(n, std::memory_order_release);
      return true;
    });
    const auto end = std::chrono::steady_clock::now() + 30s;
    while (processed.load(std::memory_order_acquire) < 20'000 &&
           std::chrono::steady_clock::now() < end) {
      edge.push(clock.now());
      bell.ring();
      if (edge.size() > 8) {
        std::this_thread::yield();
      }
    }
    stage.stop();
  }
  EXPECT_GE(processed.load(), 20'000u);
  EXPECT_EQ(steady_allocations.load(), 0u);
  EXPECT_EQ(monitor.snapshot().stages[0].service.count, processed.load());
}

}  // namespace
}  // namespace topex::rt
