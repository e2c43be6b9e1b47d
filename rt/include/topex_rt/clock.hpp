// Monotonic time for stages and the deadline monitor. They take a Clock& so that the daemon
// runs them on the steady clock and the lock-step simulator on a clock it advances itself
// (DESIGN.md: "the simulator can drive the very same core in lock-step").
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>
#include <ratio>
#include <stdexcept>

namespace topex::rt {

/// Time points share std::chrono::steady_clock's type, so message origin stamps taken by a
/// sensor adapter on the steady clock compare directly with either clock below.
using TimePoint = std::chrono::steady_clock::time_point;
using Duration = std::chrono::steady_clock::duration;
static_assert(std::ratio_equal_v<Duration::period, std::nano>, "ns resolution is assumed");

/// Source of monotonic time. now() is callable from any thread, never blocks or allocates.
class Clock {
 public:
  virtual ~Clock() = default;
  [[nodiscard]] virtual TimePoint now() const noexcept = 0;
};

/// The real clock: std::chrono::steady_clock (CLOCK_MONOTONIC, a vDSO read on Linux).
class SteadyClock final : public Clock {
 public:
  [[nodiscard]] TimePoint now() const noexcept override {
    return std::chrono::steady_clock::now();
  }
};

/// A clock that only moves when its owner says so, for lock-step simulation and tests.
/// One thread advances it; any number read it (an acquire load, so whatever the advancing
/// thread wrote before advance() is visible to a reader that sees the new time).
class ManualClock final : public Clock {
 public:
  explicit ManualClock(TimePoint start = TimePoint{}) noexcept
      : ns_(start.time_since_epoch().count()) {}

  [[nodiscard]] TimePoint now() const noexcept override {
    return TimePoint{Duration{ns_.load(std::memory_order_acquire)}};
  }

  /// Moves time forward by step. Throws std::invalid_argument on a negative step: a
  /// monotonic clock never goes back.
  void advance(Duration step) {
    if (step < Duration::zero()) {
      throw std::invalid_argument("ManualClock: negative step");
    }
    ns_.store(ns_.load(std::memory_order_relaxed) + step.count(), std::memory_order_release);
  }

  /// Sets the time to t. Throws std::invalid_argument if t is earlier than now().
  void set(TimePoint t) {
    const std::int64_t target = t.time_since_epoch().count();
    if (target < ns_.load(std::memory_order_relaxed)) {
      throw std::invalid_argument("ManualClock: time cannot go back");
    }
    ns_.store(target, std::memory_order_release);
  }

 private:
  std::atomic<std::int64_t> ns_;
  static_assert(std::atomic<std::int64_t>::is_always_lock_free);
};

}  // namespace topex::rt
