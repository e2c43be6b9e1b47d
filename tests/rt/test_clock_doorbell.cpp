// Clocks and the Doorbell: ManualClock moves only forward, wait() returns on a ring and on
// its timeout, and no ring is lost between a producer and a sleeping consumer.

#include "topex_rt/clock.hpp"
#include "topex_rt/doorbell.hpp"
#include "topex_rt/spsc_ring.hpp"

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <stdexcept>
#include <thread>

namespace topex::rt {
namespace {

using namespace std::chrono_literals;

static_assert(noexcept(std::declval<const Clock&>().now()));
static_assert(noexcept(std::declval<Doorbell&>().ring()));

TEST(ManualClock, MovesOnlyWhenAdvancedAndNeverBack) {
  ManualClock clock(TimePoint{5s});
  const Clock& c = clock;
  EXPECT_EQ(c.now(), TimePoint{5s});
  clock.advance(250ms);
  EXPECT_EQ(c.now(), TimePoint{5250ms});
  clock.set(TimePoint{6s});
  EXPECT_EQ(c.now(), TimePoint{6s});
  EXPECT_THROW(clock.advance(-1ns), std::invalid_argument);
  EXPECT_THROW(clock.set(TimePoint{5s}), std::invalid_argument);
  EXPECT_EQ(c.now(), TimePoint{6s});
}

TEST(ManualClock, ReadersSeeEveryAdvance) {
  ManualClock clock;
  constexpr int kSteps = 100'000;
  std::atomic<bool> backwards{false};
  std::thread reader([&] {
    TimePoint last = clock.now();
    while (last < TimePoint{Duration{kSteps}}) {
      const TimePoint t = clock.now();
      if (t < last) {
        backwards = true;
      }
      last = t;
    }
  });
  for (int i = 0; i < kSteps; ++i) {
    clock.advance(1ns);
  }
  reader.join();
  EXPECT_FALSE(backwards.load());
}

TEST(SteadyClock, IsMonotonic) {
  SteadyClock clock;
  TimePoint last = clock.now();
  for (int i = 0; i < 10'000; ++i) {
    const TimePoint t = clock.now();
    ASSERT_GE(t, last);
    last = t;
  }
}

TEST(Doorbell, RingBeforeWaitReturnsAtOnce) {
  Doorbell bell;
  const std::uint32_t token = bell.token();
  bell.ring();
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_TRUE(bell.wait(token, 10s));
  EXPECT_LT(std::chrono::steady_clock::now() - t0, 1s);
  EXPECT_NE(bell.token(), token);
}

TEST(Doorbell, WaitTimesOutWithoutRing) {
  Doorbell bell;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_FALSE(bell.wait(bell.token(), 20ms));
  const auto waited = std::chrono::steady_clock::now() - t0;
  EXPECT_GE(waited, 19ms) << "the timeout is honoured, no busy return";
  EXPECT_LT(waited, 2s);
}

TEST(Doorbell, RingWakesASleepingWaiterPromptly) {
  Doorbell bell;
  std::atomic<bool> woke{false};
  std::chrono::steady_clock::duration latency{};
  std::atomic<bool> sleeping{false};
  std::thread waiter([&] {
    const std::uint32_t token = bell.token();
    sleeping = true;
    const auto t0 = std::chrono::steady_clock::now();
    woke = bell.wait(token, 30s);
    latency = std::chrono::steady_clock::now() - t0;
  });
  while (!sleeping) {
    std::this_thread::yield();
  }
  std::this_thread::sleep_for(20ms);  // most likely asleep in the kernel by now
  bell.ring();
  waiter.join();
  EXPECT_TRUE(woke.load());
  EXPECT_LT(latency, 5s) << "woken by the ring, not by the 30 s timeout";
}

// Producer pushes n items, ringing after each; the consumer follows the token / try_pop /
// wait pattern with a long timeout. A lost wake-up shows as a wait that lasts the whole timeout.
TEST(DoorbellConcurrent, NoLostWakeups) {
  constexpr std::uint64_t kN = 200'000;
  SpscRing<std::uint64_t> ring(16);
  Doorbell bell;
  std::uint64_t timeouts = 0;
  std::uint64_t received = 0;
  std::uint64_t out_of_order = 0;
  std::thread consumer([&] {
    std::uint64_t v = 0;
    while (received < kN) {
      const std::uint32_t token = bell.token();
      if (ring.try_pop(v)) {
        out_of_order += (v != received) ? 1 : 0;
        ++received;
        continue;
      }
      // wait() may return early without a ring (EINTR); only a full timeout is a lost ring.
      const auto t0 = std::chrono::steady_clock::now();
      if (!bell.wait(token, 2s) && std::chrono::steady_clock::now() - t0 >= 2s) {
        ++timeouts;
        if (timeouts > 3) {
          return;  // the test has failed; don't hang
        }
      }
    }
  });
  for (std::uint64_t i = 0; i < kN;) {
    if (ring.try_push(i)) {
      ++i;
      bell.ring();
    } else {
      std::this_thread::yield();
    }
  }
  consumer.join();
  EXPECT_EQ(received, kN);
  EXPECT_EQ(out_of_order, 0u);
  EXPECT_EQ(timeouts, 0u) << "a ring was lost while the consumer slept";
}

}  // namespace
}  // namespace topex::rt
