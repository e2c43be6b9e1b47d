// SpscRing and PolicyRing: edges, wrap-around, element lifetimes, noexcept contracts, and
// concurrent stress (meant to be run under ThreadSanitizer too: TOPEX_RT_TSAN=ON).

#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <memory>
#include <stdexcept>
#include <thread>
#include <type_traits>
#include <utility>
#include <vector>

namespace topex::rt {
namespace {

// ---- helpers ----------------------------------------------------------------------------

// Counts every construction and destruction; a destructor run on an object that is not alive
// (double destroy, or destroy of raw storage) is counted as a bad destroy.
struct Counted {
  static inline std::atomic<long> constructed{0};
  static inline std::atomic<long> destroyed{0};
  static inline std::atomic<long> bad_destroys{0};
  static void reset() {
    constructed = 0;
    destroyed = 0;
    bad_destroys = 0;
  }
  static long live() { return constructed - destroyed; }

  static constexpr std::uint32_t kAlive = 0xA11CEu;
  std::uint32_t magic{kAlive};
  int value{0};

  explicit Counted(int v) noexcept : value(v) { ++constructed; }
  Counted(const Counted& o) noexcept : value(o.value) { ++constructed; }
  Counted(Counted&& o) noexcept : value(o.value) { ++constructed; }
  Counted& operator=(const Counted& o) noexcept {
    value = o.value;
    return *this;
  }
  Counted& operator=(Counted&& o) noexcept {
    value = o.value;
    return *this;
  }
  ~Counted() {
    if (magic != kAlive) {
      ++bad_destroys;
    }
    magic = 0;
    ++destroyed;
  }
};

struct NoDefault {
  NoDefault() = delete;
  explicit NoDefault(int a, int b) noexcept : sum(a + b) {}
  int sum;
};

struct ThrowingCopy {
  ThrowingCopy() = default;
  ThrowingCopy(const ThrowingCopy&) noexcept(false) {}
  ThrowingCopy(ThrowingCopy&&) noexcept = default;
  ThrowingCopy& operator=(const ThrowingCopy&) noexcept(false) { return *this; }
  ThrowingCopy& operator=(ThrowingCopy&&) noexcept = default;
};

struct ThrowsOnNegative {
  explicit ThrowsOnNegative(int v) : value(v) {
    if (v < 0) {
      throw std::runtime_error("negative");
    }
  }
  int value;
};

struct alignas(64) OverAligned {
  std::int64_t v;
};

// Fails a test instead of hanging it: concurrent loops poll this between attempts.
class Deadline {
 public:
  explicit Deadline(std::chrono::seconds budget)
      : end_(std::chrono::steady_clock::now() + budget) {}
  bool expired() const { return std::chrono::steady_clock::now() > end_; }

 private:
  std::chrono::steady_clock::time_point end_;
};
constexpr auto kBudget = std::chrono::seconds(240);

// ---- compile-time contracts -------------------------------------------------------------

static_assert(!std::is_copy_constructible_v<SpscRing<int>>);
static_assert(!std::is_copy_assignable_v<SpscRing<int>>);
static_assert(!std::is_move_constructible_v<SpscRing<int>>);
static_assert(!std::is_move_assignable_v<SpscRing<int>>);
static_assert(!std::is_copy_constructible_v<PolicyRing<int>>);
static_assert(!std::is_move_constructible_v<PolicyRing<int>>);

// Producer and consumer state on separate cache lines.
static_assert(alignof(SpscRing<int>) == kCacheLine);
static_assert(sizeof(SpscRing<int>) >= 3 * kCacheLine);
static_assert(alignof(PolicyRing<int>) == kCacheLine);

// noexcept follows T's operations.
static_assert(noexcept(std::declval<SpscRing<int>&>().try_push(std::declval<const int&>())));
static_assert(noexcept(std::declval<SpscRing<int>&>().try_push(1)));
static_assert(noexcept(std::declval<SpscRing<int>&>().try_emplace(1)));
static_assert(noexcept(std::declval<SpscRing<int>&>().try_pop(std::declval<int&>())));
static_assert(noexcept(std::declval<SpscRing<int>&>().front()));
static_assert(noexcept(std::declval<SpscRing<int>&>().pop()));
static_assert(noexcept(std::declval<SpscRing<Counted>&>().try_emplace(1)));
static_assert(noexcept(std::declval<SpscRing<std::unique_ptr<int>>&>().try_push(
    std::declval<std::unique_ptr<int>&&>())));
static_assert(!noexcept(std::declval<SpscRing<ThrowingCopy>&>().try_push(
    std::declval<const ThrowingCopy&>())));
static_assert(noexcept(std::declval<SpscRing<ThrowingCopy>&>().try_push(ThrowingCopy{})));
static_assert(!noexcept(std::declval<SpscRing<ThrowsOnNegative>&>().try_emplace(1)));
static_assert(noexcept(std::declval<PolicyRing<int>&>().push(1)));
static_assert(noexcept(std::declval<PolicyRing<int>&>().try_pop(std::declval<int&>())));
static_assert(!noexcept(std::declval<PolicyRing<ThrowingCopy>&>().push(
    std::declval<const ThrowingCopy&>())));

// ---- SpscRing, single thread ------------------------------------------------------------

TEST(SpscRing, CapacityIsRoundedUpToAPowerOfTwo) {
  EXPECT_EQ(SpscRing<int>(1).capacity(), 1u);
  EXPECT_EQ(SpscRing<int>(2).capacity(), 2u);
  EXPECT_EQ(SpscRing<int>(3).capacity(), 4u);
  EXPECT_EQ(SpscRing<int>(1000).capacity(), 1024u);
  EXPECT_EQ(SpscRing<int>(1024).capacity(), 1024u);
  EXPECT_THROW(SpscRing<int>(0), std::invalid_argument);
}

TEST(SpscRing, FifoOrder) {
  SpscRing<int> ring(16);
  for (int i = 0; i < 10; ++i) {
    ASSERT_TRUE(ring.try_push(i));
  }
  for (int i = 0; i < 10; ++i) {
    int out = -1;
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
  }
  int out = -1;
  EXPECT_FALSE(ring.try_pop(out));
}

TEST(SpscRing, FullAndEmptyEdgesAtCapacity) {
  SpscRing<int> ring(4);
  EXPECT_TRUE(ring.empty());
  EXPECT_EQ(ring.size(), 0u);
  EXPECT_EQ(ring.front(), nullptr);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_push(i)) << "every slot is usable, no slack slot";
    EXPECT_EQ(ring.size(), static_cast<std::size_t>(i + 1));
  }
  EXPECT_FALSE(ring.try_push(99));
  EXPECT_FALSE(ring.try_emplace(99));
  EXPECT_EQ(ring.size(), 4u);
  ASSERT_NE(ring.front(), nullptr);
  EXPECT_EQ(*ring.front(), 0);
  ring.pop();
  EXPECT_TRUE(ring.try_push(4)) << "one pop frees exactly one slot";
  EXPECT_FALSE(ring.try_push(5));
  for (int expected = 1; expected <= 4; ++expected) {
    ASSERT_NE(ring.front(), nullptr);
    EXPECT_EQ(*ring.front(), expected);
    ring.pop();
  }
  EXPECT_TRUE(ring.empty());
  EXPECT_EQ(ring.front(), nullptr);
}

TEST(SpscRing, CapacityOneAlternates) {
  SpscRing<int> ring(1);
  for (int i = 0; i < 100; ++i) {
    ASSERT_TRUE(ring.try_push(i));
    ASSERT_FALSE(ring.try_push(i));
    int out = -1;
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out, i);
    ASSERT_FALSE(ring.try_pop(out));
  }
}

TEST(SpscRing, WrapsAroundManyTimes) {
  SpscRing<std::uint64_t> ring(8);
  std::uint64_t next_in = 0;
  std::uint64_t next_out = 0;
  // Batches of 1..8 so head and tail cross the slot array's end at every offset.
  for (int round = 0; round < 20000; ++round) {
    const int batch = 1 + round % 8;
    for (int i = 0; i < batch; ++i) {
      ASSERT_TRUE(ring.try_push(next_in++));
    }
    for (int i = 0; i < batch; ++i) {
      std::uint64_t out = 0;
      ASSERT_TRUE(ring.try_pop(out));
      ASSERT_EQ(out, next_out++);
    }
  }
  EXPECT_GT(next_in, 8u * 10000u);
  EXPECT_TRUE(ring.empty());
}

TEST(SpscRing, ConstructsAndDestroysEachElementOnce) {
  Counted::reset();
  {
    SpscRing<Counted> ring(8);
    EXPECT_EQ(Counted::live(), 0) << "storage is raw, nothing constructed up front";
    for (int i = 0; i < 8; ++i) {
      ASSERT_TRUE(ring.try_emplace(i));
    }
    EXPECT_EQ(Counted::constructed, 8) << "emplace constructs in place, no temporaries";
    EXPECT_FALSE(ring.try_emplace(100));
    EXPECT_EQ(Counted::constructed, 8) << "a failed emplace constructs nothing";
    ring.pop();
    ring.pop();
    EXPECT_EQ(Counted::live(), 6);
    Counted out(-1);
    ASSERT_TRUE(ring.try_pop(out));
    EXPECT_EQ(out.value, 2);
    EXPECT_EQ(Counted::live(), 6);  // 5 in the ring + out
    // Wrap, then leave elements behind for the destructor.
    for (int i = 0; i < 3; ++i) {
      ASSERT_TRUE(ring.try_push(Counted(10 + i)));
    }
    EXPECT_EQ(ring.size(), 8u);
  }
  EXPECT_EQ(Counted::live(), 0) << "the destructor destroys the remaining elements";
  EXPECT_EQ(Counted::bad_destroys, 0);
}

TEST(SpscRing, MoveOnlyElements) {
  SpscRing<std::unique_ptr<int>> ring(4);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_push(std::make_unique<int>(i)));
  }
  auto extra = std::make_unique<int>(42);
  EXPECT_FALSE(ring.try_push(std::move(extra)));
  ASSERT_NE(extra, nullptr) << "a failed push must not consume its argument";
  std::unique_ptr<int> out;
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(*out, 0);
  ASSERT_NE(ring.front(), nullptr);
  EXPECT_EQ(**ring.front(), 1);
  ring.pop();
  // Two left in the ring; the destructor frees them (LeakSanitizer would flag a leak).
}

TEST(SpscRing, NonDefaultConstructibleElements) {
  static_assert(!std::is_default_constructible_v<NoDefault>);
  SpscRing<NoDefault> ring(2);
  ASSERT_TRUE(ring.try_emplace(1, 2));
  ASSERT_TRUE(ring.try_push(NoDefault(3, 4)));
  ASSERT_NE(ring.front(), nullptr);
  EXPECT_EQ(ring.front()->sum, 3);
  ring.pop();
  NoDefault out(0, 0);
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(out.sum, 7);
}

TEST(SpscRing, ThrowingConstructorLeavesRingUnchanged) {
  SpscRing<ThrowsOnNegative> ring(2);
  ASSERT_TRUE(ring.try_emplace(1));
  EXPECT_THROW((void)ring.try_emplace(-1), std::runtime_error);
  EXPECT_EQ(ring.size(), 1u);
  ASSERT_TRUE(ring.try_emplace(2));
  EXPECT_EQ(ring.front()->value, 1);
  ring.pop();
  EXPECT_EQ(ring.front()->value, 2);
}

TEST(SpscRing, OverAlignedElementsAreAligned) {
  SpscRing<OverAligned> ring(4);
  for (int i = 0; i < 4; ++i) {
    ASSERT_TRUE(ring.try_push(OverAligned{i}));
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(ring.front()) % alignof(OverAligned), 0u);
  }
}

// A line-sized element with only 8-byte alignment sits in one cache line, never across two
// (each of those lines would be shared with the neighbouring slot), all the way round the
// ring; smaller elements pack from the start of a line.
TEST(SpscRing, LineSizedElementsEachFillOneCacheLine) {
  struct Line {
    std::int64_t words[8];
  };
  static_assert(sizeof(Line) == kCacheLine && alignof(Line) < kCacheLine);
  SpscRing<Line> ring(8);
  for (std::int64_t i = 0; i < 20; ++i) {
    ASSERT_TRUE(ring.try_push(Line{{i, i, i, i, i, i, i, i}}));
    ASSERT_NE(ring.front(), nullptr);
    EXPECT_EQ(reinterpret_cast<std::uintptr_t>(ring.front()) % kCacheLine, 0u) << "item " << i;
    EXPECT_EQ(ring.front()->words[7], i);
    ring.pop();
  }
  SpscRing<std::uint32_t> small(16);
  ASSERT_TRUE(small.try_push(1u));
  EXPECT_EQ(reinterpret_cast<std::uintptr_t>(small.front()) % kCacheLine, 0u);
}

// ---- SpscRing, concurrent ---------------------------------------------------------------

void stress_in_order(std::size_t capacity, std::uint64_t n) {
  SpscRing<std::uint64_t> ring(capacity);
  std::atomic<bool> abort{false};
  std::uint64_t received = 0;
  std::uint64_t mismatches = 0;
  std::thread consumer([&] {
    Deadline deadline(kBudget);
    std::uint64_t expected = 0;
    while (expected < n) {
      const std::uint64_t* p = ring.front();
      if (p == nullptr) {
        if (abort.load(std::memory_order_relaxed) || deadline.expired()) {
          abort = true;
          return;
        }
        std::this_thread::yield();
        continue;
      }
      mismatches += (*p != expected) ? 1 : 0;
      ring.pop();
      ++expected;
      ++received;
    }
  });
  Deadline deadline(kBudget);
  for (std::uint64_t i = 0; i < n && !abort.load(std::memory_order_relaxed);) {
    if (ring.try_push(i)) {
      ++i;
    } else if (deadline.expired()) {
      abort = true;
    } else {
      std::this_thread::yield();
    }
  }
  consumer.join();
  EXPECT_FALSE(abort.load()) << "stress did not finish within the time budget";
  EXPECT_EQ(received, n);
  EXPECT_EQ(mismatches, 0u);
  EXPECT_TRUE(ring.empty());
}

TEST(SpscRingConcurrent, FiveMillionInOrderCapacity1024) { stress_in_order(1024, 5'000'000); }

TEST(SpscRingConcurrent, InOrderCapacity1) { stress_in_order(1, 200'000); }

TEST(SpscRingConcurrent, CountedElementsNoLeakNoDoubleDestroy) {
  Counted::reset();
  constexpr int kN = 300'000;
  {
    SpscRing<Counted> ring(64);
    std::atomic<bool> abort{false};
    long sum = 0;
    std::thread consumer([&] {
      Deadline deadline(kBudget);
      Counted out(0);
      for (int got = 0; got < kN;) {
        if (ring.try_pop(out)) {
          sum += out.value;
          ++got;
        } else if (deadline.expired()) {
          abort = true;
          return;
        } else {
          std::this_thread::yield();
        }
      }
    });
    Deadline deadline(kBudget);
    for (int i = 0; i < kN && !abort.load();) {
      if (ring.try_emplace(i)) {
        ++i;
      } else if (deadline.expired()) {
        abort = true;
      } else {
        std::this_thread::yield();
      }
    }
    consumer.join();
    ASSERT_FALSE(abort.load());
    EXPECT_EQ(sum, static_cast<long>(kN) * (kN - 1) / 2);
  }
  EXPECT_EQ(Counted::live(), 0);
  EXPECT_EQ(Counted::bad_destroys, 0);
}

// ---- PolicyRing, single thread ----------------------------------------------------------

std::vector<int> drain(PolicyRing<int>& ring) {
  std::vector<int> out;
  int v = 0;
  while (ring.try_pop(v)) {
    out.push_back(v);
  }
  return out;
}

TEST(PolicyRing, RejectRefusesAndCounts) {
  PolicyRing<int> ring(4, OverflowPolicy::Reject);
  int accepted = 0;
  for (int i = 0; i < 10; ++i) {
    accepted += ring.push(i) ? 1 : 0;
  }
  EXPECT_EQ(accepted, 4);
  EXPECT_EQ(ring.pushed(), 10u);
  EXPECT_EQ(ring.dropped(), 6u);
  EXPECT_EQ(drain(ring), (std::vector<int>{0, 1, 2, 3}));
  EXPECT_TRUE(ring.push(10)) << "room again after the consumer pops";
  EXPECT_EQ(drain(ring), (std::vector<int>{10}));
  EXPECT_EQ(ring.dropped(), 6u);
}

TEST(PolicyRing, DropOldestKeepsTheNewestCapacityItems) {
  PolicyRing<int> ring(8, OverflowPolicy::DropOldest);
  for (int i = 0; i < 100; ++i) {
    EXPECT_TRUE(ring.push(i));
  }
  EXPECT_EQ(ring.size(), 8u);
  EXPECT_EQ(ring.pushed(), 100u);
  EXPECT_EQ(ring.dropped(), 92u);
  EXPECT_EQ(drain(ring), (std::vector<int>{92, 93, 94, 95, 96, 97, 98, 99}));
  // Below capacity nothing is dropped.
  for (int i = 0; i < 5; ++i) {
    ring.push(i);
  }
  EXPECT_EQ(drain(ring), (std::vector<int>{0, 1, 2, 3, 4}));
  EXPECT_EQ(ring.dropped(), 92u);
}

TEST(PolicyRing, KeepLatestDeliversTheMostRecentValue) {
  PolicyRing<int> ring(4, OverflowPolicy::KeepLatest);
  ring.push(1);
  ring.push(2);
  ring.push(3);
  int v = 0;
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 3);
  EXPECT_FALSE(ring.try_pop(v)) << "each value is delivered at most once";
  EXPECT_EQ(ring.dropped(), 2u);
  for (int i = 0; i < 100; ++i) {
    ring.push(i);
  }
  ASSERT_TRUE(ring.try_pop(v));
  EXPECT_EQ(v, 99);
  EXPECT_EQ(ring.pushed(), 103u);
  EXPECT_EQ(ring.dropped(), 2u + 99u);
  // A consumer that keeps up loses nothing.
  for (int i = 0; i < 10; ++i) {
    ring.push(i);
    ASSERT_TRUE(ring.try_pop(v));
    EXPECT_EQ(v, i);
  }
  EXPECT_EQ(ring.dropped(), 101u);
}

TEST(PolicyRing, CountedElementsUnderEveryPolicy) {
  for (auto policy :
       {OverflowPolicy::Reject, OverflowPolicy::DropOldest, OverflowPolicy::KeepLatest}) {
    Counted::reset();
    {
      PolicyRing<Counted> ring(4, policy);
      EXPECT_EQ(Counted::live(), 0);
      for (int i = 0; i < 20; ++i) {
        ring.emplace(i);
      }
      EXPECT_EQ(Counted::live(), 4) << "dropped elements are destroyed at once";
      Counted out(-1);
      ASSERT_TRUE(ring.try_pop(out));
      ring.emplace(100);
      ring.emplace(101);
    }
    EXPECT_EQ(Counted::live(), 0) << "policy " << static_cast<int>(policy);
    EXPECT_EQ(Counted::bad_destroys, 0);
  }
}

TEST(PolicyRing, MoveOnlyAndNonDefaultConstructible) {
  PolicyRing<std::unique_ptr<int>> ring(2, OverflowPolicy::DropOldest);
  for (int i = 0; i < 5; ++i) {
    ring.push(std::make_unique<int>(i));
  }
  std::unique_ptr<int> out;
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(*out, 3);
  PolicyRing<NoDefault> nd(1, OverflowPolicy::KeepLatest);
  nd.emplace(1, 1);
  nd.emplace(2, 2);
  NoDefault got(0, 0);
  ASSERT_TRUE(nd.try_pop(got));
  EXPECT_EQ(got.sum, 4);
}

TEST(PolicyRing, ThrowingConstructorLeavesQueueUnchanged) {
  PolicyRing<ThrowsOnNegative> ring(1, OverflowPolicy::DropOldest);
  ring.emplace(1);
  EXPECT_THROW(ring.emplace(-1), std::runtime_error);
  ThrowsOnNegative out(0);
  ASSERT_TRUE(ring.try_pop(out));
  EXPECT_EQ(out.value, 1);
  EXPECT_EQ(ring.dropped(), 0u);
}

// ---- PolicyRing, concurrent -------------------------------------------------------------

struct PolicyRun {
  std::vector<std::int64_t> received;  // values in the order the consumer got them
  std::uint64_t rejected = 0;          // push() returned false
  std::uint64_t below_bound = 0;       // delivered value older than the policy allows
  std::int64_t final_value = -1;       // try_pop after the producer finished
  bool timed_out = false;
};

// The producer pushes 0..n-1 once each, never retrying, and publishes the last value it has
// pushed. Before each try_pop the consumer reads that value `seen`; whatever it then receives
// must be at least `seen - window + 1`: the newest value for KeepLatest (window 1), one of the
// newest `capacity` for DropOldest.
PolicyRun run_policy(OverflowPolicy policy, std::size_t capacity, std::int64_t n,
                     std::int64_t window) {
  PolicyRing<std::int64_t> ring(capacity, policy);
  PolicyRun run;
  run.received.reserve(static_cast<std::size_t>(n));
  std::atomic<std::int64_t> last_pushed{-1};
  std::atomic<bool> producer_done{false};
  std::thread consumer([&] {
    Deadline deadline(kBudget);
    std::int64_t v = 0;
    for (;;) {
      const std::int64_t seen = last_pushed.load(std::memory_order_acquire);
      const bool done = producer_done.load(std::memory_order_acquire);
      if (ring.try_pop(v)) {
        run.received.push_back(v);
        if (window > 0 && v < seen - window + 1) {
          ++run.below_bound;
        }
      } else if (done) {
        return;  // empty after the producer finished: everything is accounted for
      } else if (deadline.expired()) {
        run.timed_out = true;
        return;
      } else {
        std::this_thread::yield();
      }
    }
  });
  for (std::int64_t i = 0; i < n; ++i) {
    run.rejected += ring.push(i) ? 0 : 1;
    last_pushed.store(i, std::memory_order_release);
    if ((i & 63) == 0) {
      std::this_thread::yield();  // give the consumer a chance on a loaded 2-core machine
    }
  }
  producer_done.store(true, std::memory_order_release);
  consumer.join();
  run.final_value = run.received.empty() ? -1 : run.received.back();
  EXPECT_EQ(ring.pushed(), static_cast<std::uint64_t>(n));
  EXPECT_EQ(ring.pushed(), run.received.size() + ring.dropped())
      << "every push is either delivered or counted as dropped";
  EXPECT_TRUE(ring.empty());
  return run;
}

bool strictly_increasing(const std::vector<std::int64_t>& v) {
  for (std::size_t i = 1; i < v.size(); ++i) {
    if (v[i] <= v[i - 1]) {
      return false;
    }
  }
  return true;
}

constexpr std::int64_t kPolicyN = 1'000'000;

TEST(PolicyRingConcurrent, RejectDeliversAcceptedInOrder) {
  const PolicyRun run = run_policy(OverflowPolicy::Reject, 4, kPolicyN, 0);
  ASSERT_FALSE(run.timed_out);
  EXPECT_TRUE(strictly_increasing(run.received));
  EXPECT_EQ(run.received.size() + run.rejected, static_cast<std::size_t>(kPolicyN));
}

TEST(PolicyRingConcurrent, DropOldestDeliversFromTheNewestCapacity) {
  constexpr std::size_t kCap = 16;
  const PolicyRun run = run_policy(OverflowPolicy::DropOldest, kCap, kPolicyN, kCap);
  ASSERT_FALSE(run.timed_out);
  EXPECT_EQ(run.rejected, 0u);
  EXPECT_TRUE(strictly_increasing(run.received));
  EXPECT_EQ(run.below_bound, 0u);
  EXPECT_EQ(run.final_value, kPolicyN - 1) << "the newest element is never dropped";
}

TEST(PolicyRingConcurrent, KeepLatestDeliversTheMostRecent) {
  for (std::size_t cap : {std::size_t{1}, std::size_t{8}}) {
    const PolicyRun run = run_policy(OverflowPolicy::KeepLatest, cap, kPolicyN, 1);
    ASSERT_FALSE(run.timed_out);
    EXPECT_EQ(run.rejected, 0u);
    EXPECT_TRUE(strictly_increasing(run.received));
    EXPECT_EQ(run.below_bound, 0u) << "capacity " << cap;
    EXPECT_EQ(run.final_value, kPolicyN - 1);
  }
}

TEST(PolicyRingConcurrent, CountedElementsWithDrops) {
  Counted::reset();
  constexpr int kN = 200'000;
  {
    PolicyRing<Counted> ring(4, OverflowPolicy::DropOldest);
    std::atomic<bool> done{false};
    std::thread consumer([&] {
      Counted out(0);
      Deadline deadline(kBudget);
      while (!deadline.expired()) {
        const bool finished = done.load(std::memory_order_acquire);
        if (!ring.try_pop(out) && finished) {
          return;
        }
      }
    });
    for (int i = 0; i < kN; ++i) {
      ring.emplace(i);
    }
    done.store(true, std::memory_order_release);
    consumer.join();
  }
  EXPECT_EQ(Counted::live(), 0);
  EXPECT_EQ(Counted::bad_destroys, 0);
}

}  // namespace
}  // namespace topex::rt
