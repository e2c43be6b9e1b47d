// Per-thread allocation counts for tests and benchmarks that assert "this real-time loop
// allocates nothing after start-up" (STYLE.md, "Real-time threads allocate nothing").
//
// Linking topex_rt_alloc_counter replaces the global operator new and delete of the whole
// executable with versions that forward to malloc/free and count on the calling thread. It is
// never linked into the daemon or a library.
//
// Each thread's counts also sit in a process-wide registry that another thread can read, with
// the thread's kernel id and name, so that a test can drive a whole pipeline and then ask what
// every named stage thread (pthread_setname_np) allocated between two instants.
#pragma once

#include <sys/types.h>

#include <cstdint>
#include <string>
#include <string_view>
#include <vector>

namespace topex::rt::alloc_counter {

/// Counts of this thread's calls into the global operator new / delete (all forms).
struct Counts {
  std::uint64_t allocations = 0;
  std::uint64_t deallocations = 0;  // of non-null pointers
  std::uint64_t bytes = 0;          // requested by the allocations
};

/// Everything counted on the calling thread since it started.
[[nodiscard]] Counts this_thread() noexcept;

/// Counts the calling thread's allocations from construction on. Use it on one thread.
class Scope {
 public:
  Scope() noexcept : start_(this_thread()) {}

  [[nodiscard]] Counts counted() const noexcept {
    const Counts now = this_thread();
    return {now.allocations - start_.allocations, now.deallocations - start_.deallocations,
            now.bytes - start_.bytes};
  }
  [[nodiscard]] std::uint64_t allocations() const noexcept { return counted().allocations; }

 private:
  Counts start_;
};

/// One thread's counts as another thread reads them.
struct ThreadCounts {
  pid_t tid = 0;
  std::string name;      // the kernel's (at most 15 characters); as of its exit when exited
  bool running = false;  // false once the thread has exited
  Counts counts;
};

/// Every thread of the process that is running now (whether it ever allocated or not) and
/// every exited thread that allocated, in the order they first allocated (then the others).
/// Call it from any thread; it allocates on the caller only.
[[nodiscard]] std::vector<ThreadCounts> threads();

/// What each running thread named `name` counted between two threads() readings: the
/// difference per thread id (a thread absent from `before` counts from zero), summed over the
/// threads of that name. `found` says how many such threads `after` holds.
[[nodiscard]] Counts between(const std::vector<ThreadCounts>& before,
                             const std::vector<ThreadCounts>& after, std::string_view name,
                             int* found = nullptr);

}  // namespace topex::rt::alloc_counter
