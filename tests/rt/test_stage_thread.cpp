// StageThread: name, pinning checked against sched_getcpu, SCHED_FIFO checked against the
// kernel's view, the once-per-process warning when the right is missing, bounded stop, idle
// stages that sleep instead of spinning, and no lost work between producer and stage.

#include "topex_rt/doorbell.hpp"
#include "topex_rt/spsc_ring.hpp"
#include "topex_rt/stage_thread.hpp"

#include <linux/capability.h>
#include <pthread.h>
#include <sched.h>
#include <sys/resource.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <gtest/gtest.h>
#include <spdlog/sinks/ringbuffer_sink.h>
#include <spdlog/spdlog.h>

#include <algorithm>
#include <atomic>
#include <cerrno>
#include <chrono>
#include <condition_variable>
#include <cstdint>
#include <memory>
#include <mutex>
#include <stdexcept>
#include <string>
#include <thread>
#include <vector>

namespace topex::rt {
namespace {

using namespace std::chrono_literals;
using SteadyTime = std::chrono::steady_clock;

// The spdlog default logger, replaced by one that keeps its messages for the test's lifetime.
class CapturedLog {
 public:
  CapturedLog()
      : sink_(std::make_shared<spdlog::sinks::ringbuffer_sink_mt>(256)),
        previous_(spdlog::default_logger()) {
    sink_->set_pattern("%v");
    spdlog::set_default_logger(std::make_shared<spdlog::logger>("captured", sink_));
  }
  ~CapturedLog() { spdlog::set_default_logger(previous_); }
  [[nodiscard]] int count_containing(const std::string& text) const {
    const auto lines = sink_->last_formatted();
    return static_cast<int>(std::count_if(lines.begin(), lines.end(), [&](const auto& l) {
      return l.find(text) != std::string::npos;
    }));
  }

 private:
  std::shared_ptr<spdlog::sinks::ringbuffer_sink_mt> sink_;
  std::shared_ptr<spdlog::logger> previous_;
};

std::vector<int> allowed_cores() {
  cpu_set_t set;
  CPU_ZERO(&set);
  std::vector<int> cores;
  if (sched_getaffinity(0, sizeof set, &set) == 0) {
    for (int c = 0; c < CPU_SETSIZE; ++c) {
      if (CPU_ISSET(c, &set)) {
        cores.push_back(c);
      }
    }
  }
  return cores;
}

TEST(StageThread, RejectsInvalidConfig) {
  const auto body = [](std::stop_token) {};
  EXPECT_THROW(StageThread(StageThreadConfig{}, body), std::invalid_argument);
  EXPECT_THROW(StageThread(StageThreadConfig{"x", -2, 0}, body), std::invalid_argument);
  EXPECT_THROW(StageThread(StageThreadConfig{"x", -1, 100}, body), std::invalid_argument);
  EXPECT_THROW(StageThread(StageThreadConfig{"x", -1, -1}, body), std::invalid_argument);
  EXPECT_THROW(StageThread(StageThreadConfig{"x", -1, 0, 0ms}, body), std::invalid_argument);
}

TEST(StageThread, NameIsSetAndTruncatedTo15Characters) {
  std::string seen;
  {
    StageThread t(StageThreadConfig{"polyhedron-stage-long"}, [&](std::stop_token) {
      char buf[16] = {};
      pthread_getname_np(pthread_self(), buf, sizeof buf);
      seen = buf;
    });
    t.join();
    EXPECT_EQ(t.applied().name, "polyhedron-stag");
  }
  EXPECT_EQ(seen, "polyhedron-stag");
}

TEST(StageThread, PinningHoldsOnEveryStep) {
  for (const int core : allowed_cores()) {
    Doorbell bell;
    std::atomic<int> samples{0};
    std::atomic<int> off_core{0};
    std::atomic<int> last_cpu{-1};
    StageThreadConfig config{"pin-test", core, 0, 1ms};
    StageThread t(config, bell, [&] {
      const int cpu = sched_getcpu();
      last_cpu = cpu;
      off_core += (cpu != core) ? 1 : 0;
      ++samples;
      return false;  // sleep 1 ms between samples: each wake-up may migrate an unpinned thread
    });
    EXPECT_TRUE(t.applied().pinned());
    EXPECT_EQ(t.applied().core, core);
    EXPECT_EQ(t.applied().pin_error, 0);
    const auto end = SteadyTime::now() + 10s;
    while (samples < 50 && SteadyTime::now() < end) {
      std::this_thread::sleep_for(1ms);
    }
    t.stop();
    EXPECT_GE(samples.load(), 50);
    EXPECT_EQ(off_core.load(), 0) << "core " << core << ", last seen on " << last_cpu;
  }
}

TEST(StageThread, UnavailableCoreRunsUnpinnedAndSaysSo) {
  CapturedLog log;
  std::atomic<bool> ran{false};
  StageThread t(StageThreadConfig{"bad-core", CPU_SETSIZE - 1},
                [&](std::stop_token) { ran = true; });
  t.join();
  EXPECT_TRUE(ran.load());
  EXPECT_FALSE(t.applied().pinned());
  EXPECT_EQ(t.applied().pin_error, EINVAL);
  EXPECT_EQ(log.count_containing("cannot pin to core"), 1);
}

// Whatever the process's rights, applied() must agree with what the kernel says.
TEST(StageThread, FifoPriorityAppliedOrReportedRefused) {
  CapturedLog log;
  int policy = -1;
  sched_param param{};
  StageThread t(StageThreadConfig{"fifo-test", -1, 5}, [&](std::stop_token) {
    pthread_getschedparam(pthread_self(), &policy, &param);
  });
  t.join();
  if (t.applied().fifo()) {
    EXPECT_EQ(t.applied().fifo_priority, 5);
    EXPECT_EQ(t.applied().fifo_error, 0);
    EXPECT_EQ(policy, SCHED_FIFO);
    EXPECT_EQ(param.sched_priority, 5);
  } else {
    EXPECT_EQ(t.applied().fifo_error, EPERM);
    EXPECT_EQ(policy, SCHED_OTHER);
    EXPECT_TRUE(fifo_refused_in_process());
  }
  // No priority asked, none applied.
  StageThread normal(StageThreadConfig{"normal"}, [&](std::stop_token) {
    pthread_getschedparam(pthread_self(), &policy, &param);
  });
  normal.join();
  EXPECT_FALSE(normal.applied().fifo());
  EXPECT_EQ(policy, SCHED_OTHER);
}

// Capabilities are per thread on Linux and inherited by the threads a thread creates; a
// thread that drops CAP_SYS_NICE creates stage threads that lack the right.
bool drop_cap_sys_nice_on_this_thread() {
  __user_cap_header_struct header{_LINUX_CAPABILITY_VERSION_3, 0};
  __user_cap_data_struct data[_LINUX_CAPABILITY_U32S_3] = {};
  if (syscall(SYS_capget, &header, data) != 0) {
    return false;
  }
  const unsigned word = CAP_SYS_NICE / 32;
  const std::uint32_t bit = 1u << (CAP_SYS_NICE % 32);
  data[word].effective &= ~bit;
  data[word].permitted &= ~bit;
  data[word].inheritable &= ~bit;
  return syscall(SYS_capset, &header, data) == 0;
}

TEST(StageThread, WithoutTheRightRunsNormallyAndWarnsOncePerProcess) {
  rlimit rt{};
  ASSERT_EQ(getrlimit(RLIMIT_RTPRIO, &rt), 0);
  if (rt.rlim_cur >= 10) {
    GTEST_SKIP() << "RLIMIT_RTPRIO allows SCHED_FIFO without privileges here";
  }
  CapturedLog log;
  const bool reported_before = fifo_refused_in_process();
  std::vector<StageThreadApplied> applied;
  std::atomic<int> ran{0};
  bool dropped = false;
  // A helper thread whose credentials the test can change without touching the others.
  std::thread unprivileged([&] {
    dropped = drop_cap_sys_nice_on_this_thread();
    if (!dropped) {
      return;
    }
    for (int i = 0; i < 4; ++i) {
      StageThread t(StageThreadConfig{"no-right-" + std::to_string(i), -1, 10},
                    [&](std::stop_token) { ++ran; });
      t.join();
      applied.push_back(t.applied());
    }
  });
  unprivileged.join();
  ASSERT_TRUE(dropped) << "capset failed";
  EXPECT_EQ(ran.load(), 4) << "refused threads still run";
  for (const auto& a : applied) {
    EXPECT_FALSE(a.fifo());
    EXPECT_EQ(a.fifo_error, EPERM);
  }
  EXPECT_TRUE(fifo_refused_in_process());
  EXPECT_EQ(log.count_containing("SCHED_FIFO needs"), reported_before ? 0 : 1)
      << "said once per process, not once per thread";
}

TEST(StageThread, StopWakesASleepingStageAtOnce) {
  // idle_wait is 10 s: only the ring from request_stop() can end the wait in time.
  std::vector<SteadyTime::duration> latencies;
  for (int i = 0; i < 5; ++i) {
    Doorbell bell;
    std::atomic<int> steps{0};
    StageThread t(StageThreadConfig{"idle", -1, 0, 10'000ms}, bell, [&] {
      ++steps;
      return false;
    });
    while (steps == 0) {
      std::this_thread::yield();
    }
    std::this_thread::sleep_for(5ms);  // asleep on the doorbell by now
    const auto t0 = SteadyTime::now();
    t.stop();
    latencies.push_back(SteadyTime::now() - t0);
    EXPECT_TRUE(t.finished());
  }
  std::sort(latencies.begin(), latencies.end());
  EXPECT_LT(latencies[2], 50ms) << "median stop latency";
  EXPECT_LT(latencies.back(), 1s);
}

TEST(StageThread, BodyStageSeesStopTokenWithinBound) {
  std::mutex m;
  std::condition_variable_any cv;
  StageThread t(StageThreadConfig{"body"}, [&](std::stop_token stop) {
    std::unique_lock lock(m);
    cv.wait(lock, stop, [] { return false; });  // returns when stop is requested
  });
  std::this_thread::sleep_for(5ms);
  EXPECT_FALSE(t.finished());
  const auto t0 = SteadyTime::now();
  t.stop();
  EXPECT_LT(SteadyTime::now() - t0, 1s);
  EXPECT_TRUE(t.finished());
}

TEST(StageThread, DestructorStopsAndJoins) {
  std::atomic<bool> body_returned{false};
  {
    Doorbell bell;
    StageThread t(StageThreadConfig{"dtor"}, [&](std::stop_token stop) {
      while (!stop.stop_requested()) {
        std::this_thread::sleep_for(1ms);
      }
      body_returned = true;
    });
  }
  EXPECT_TRUE(body_returned.load()) << "the thread ended before its object";
}

TEST(StageThread, IdleStageSleepsInsteadOfSpinning) {
  Doorbell bell;
  std::atomic<int> steps{0};
  StageThread t(StageThreadConfig{"sleepy", -1, 0, 40ms}, bell, [&] {
    ++steps;
    return false;
  });
  std::this_thread::sleep_for(200ms);
  t.stop();
  // About 200 / 40 = 5 calls; a spinning loop would make millions.
  EXPECT_LE(steps.load(), 12);
  EXPECT_GE(steps.load(), 2);
}

// Producer pushes and rings; the stage drains the ring in step(). Every item arrives in
// order although the stage sleeps up to 10 s whenever the ring is empty.
TEST(StageThreadConcurrent, ProducerRingsStageDrainsEverything) {
  constexpr std::uint64_t kN = 100'000;
  SpscRing<std::uint64_t> ring(64);
  Doorbell bell;
  std::atomic<std::uint64_t> received{0};
  std::atomic<std::uint64_t> out_of_order{0};
  StageThread stage(StageThreadConfig{"drain", -1, 0, 10'000ms}, bell, [&] {
    std::uint64_t v = 0;
    if (!ring.try_pop(v)) {
      return false;
    }
    const std::uint64_t r = received.load(std::memory_order_relaxed);
    if (v != r) {
      out_of_order.fetch_add(1, std::memory_order_relaxed);
    }
    received.store(r + 1, std::memory_order_release);
    return true;
  });
  for (std::uint64_t i = 0; i < kN;) {
    if (ring.try_push(i)) {
      ++i;
      bell.ring();
    } else {
      std::this_thread::yield();
    }
  }
  const auto end = SteadyTime::now() + 60s;
  while (received.load(std::memory_order_acquire) < kN && SteadyTime::now() < end) {
    std::this_thread::sleep_for(1ms);
  }
  stage.stop();
  EXPECT_EQ(received.load(), kN);
  EXPECT_EQ(out_of_order.load(), 0u);
}

}  // namespace
}  // namespace topex::rt
