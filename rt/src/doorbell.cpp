#include "topex_rt/doorbell.hpp"

#include <linux/futex.h>
#include <sys/syscall.h>
#include <unistd.h>

#include <climits>
#include <ctime>

namespace topex::rt {
namespace {

// glibc has no futex wrapper. The word is the atomic's own storage (checked in the header).
std::uint32_t* futex_word(std::atomic<std::uint32_t>& a) noexcept {
  return reinterpret_cast<std::uint32_t*>(&a);
}

}  // namespace

bool Doorbell::wait(std::uint32_t token, std::chrono::nanoseconds timeout) noexcept {
  waiters_.fetch_add(1, std::memory_order_seq_cst);
  if (rings_.load(std::memory_order_seq_cst) == token && timeout.count() > 0) {
    timespec ts{};
    ts.tv_sec = static_cast<time_t>(timeout.count() / 1'000'000'000);
    ts.tv_nsec = static_cast<long>(timeout.count() % 1'000'000'000);
    // FUTEX_WAIT sleeps only if the word still equals token; its timeout is relative and
    // measured on CLOCK_MONOTONIC. EAGAIN, EINTR and ETIMEDOUT all mean "look again".
    syscall(SYS_futex, futex_word(rings_), FUTEX_WAIT_PRIVATE, token, &ts, nullptr, 0);
  }
  waiters_.fetch_sub(1, std::memory_order_release);
  return rings_.load(std::memory_order_acquire) != token;
}

void Doorbell::wake_all() noexcept {
  syscall(SYS_futex, futex_word(rings_), FUTEX_WAKE_PRIVATE, INT_MAX, nullptr, nullptr, 0);
}

}  // namespace topex::rt
