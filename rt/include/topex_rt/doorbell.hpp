// Wake-up signal from a producer stage to an idle consumer stage: the producer rings without
// ever blocking, the consumer sleeps in the kernel instead of spinning, with a timeout so that
// it sees a stop request in bounded time (STYLE.md: no spinning waits on real-time threads).
#pragma once

#include <atomic>
#include <chrono>
#include <cstdint>

namespace topex::rt {

/// A futex-backed event counter. Any number of threads may ring; waiters use the
/// token / check / wait pattern so that no ring is lost:
///
///     const auto token = bell.token();   // 1. before looking for work
///     if (!ring.try_pop(msg))            // 2. look for work
///       bell.wait(token, 20ms);          // 3. sleeps only if nobody rang since 1.
///
/// ring() is one atomic increment, plus a FUTEX_WAKE system call only while a thread is
/// waiting; it never blocks and never allocates.
class Doorbell {
 public:
  Doorbell() = default;
  Doorbell(const Doorbell&) = delete;
  Doorbell& operator=(const Doorbell&) = delete;

  /// The current ring count, to pass to wait().
  [[nodiscard]] std::uint32_t token() const noexcept {
    return rings_.load(std::memory_order_acquire);
  }

  /// Wakes every thread waiting on this doorbell.
  void ring() noexcept {
    // seq_cst on both sides: either the waiter sees the new count before it sleeps, or this
    // thread sees the waiter and wakes it (the kernel re-checks the count atomically too).
    rings_.fetch_add(1, std::memory_order_seq_cst);
    if (waiters_.load(std::memory_order_seq_cst) != 0) {
      wake_all();
    }
  }

  /// Sleeps until the doorbell has been rung since token was taken, or timeout passes (on
  /// CLOCK_MONOTONIC; not a simulation clock: this bounds how long a stop request can go
  /// unnoticed). Returns true if it was rung. Spurious early returns are possible and
  /// return false.
  bool wait(std::uint32_t token, std::chrono::nanoseconds timeout) noexcept;

 private:
  void wake_all() noexcept;

  std::atomic<std::uint32_t> rings_{0};
  std::atomic<std::uint32_t> waiters_{0};
  static_assert(sizeof(std::atomic<std::uint32_t>) == sizeof(std::uint32_t) &&
                    std::atomic<std::uint32_t>::is_always_lock_free,
                "the futex word is the atomic's storage");
};

}  // namespace topex::rt
