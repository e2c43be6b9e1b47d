// Per-thread allocation counts for tests and benchmarks that assert "this real-time loop
// allocates nothing after start-up" (STYLE.md, "Real-time threads allocate nothing").
//
// Linking topex_rt_alloc_counter replaces, in the whole executable, the global operator new and
// delete and the C allocation functions (malloc, calloc, realloc, reallocarray, free,
// posix_memalign, aligned_alloc, memalign, valloc, pvalloc) with versions that count on the
// calling thread and forward to glibc's own allocator (__libc_malloc and friends). So the counts
// include what C libraries allocate inside a call (qhull's working memory, a libc function that
// mallocs), and an operator new is counted once: it calls __libc_malloc itself, not the counted
// malloc. It is never linked into the daemon or a library.
//
// Sanitizer builds (AddressSanitizer, ThreadSanitizer, MemorySanitizer) intercept malloc in
// their own runtime, so there the C functions are left to it and only operator new and delete
// are counted, through std::malloc; counts_malloc() says which build this is.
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

/// Counts of this thread's calls into the global operator new / delete (all forms) and, where
/// counts_malloc(), into the C allocation functions. A realloc that succeeds on a non-null
/// pointer with a non-zero size counts as one allocation and one deallocation.
struct Counts {
  std::uint64_t allocations = 0;    // operator new and C allocations together
  std::uint64_t deallocations = 0;  // of non-null pointers, operator delete and free together
  std::uint64_t bytes = 0;          // requested by the allocations
  // The part of the three above made through the C functions (malloc, free, ...).
  std::uint64_t c_allocations = 0;
  std::uint64_t c_deallocations = 0;
  std::uint64_t c_bytes = 0;
};

/// Each field of `later` minus the same field of `earlier`.
[[nodiscard]] constexpr Counts difference(const Counts& later, const Counts& earlier) noexcept {
  return {later.allocations - earlier.allocations,
          later.deallocations - earlier.deallocations,
          later.bytes - earlier.bytes,
          later.c_allocations - earlier.c_allocations,
          later.c_deallocations - earlier.c_deallocations,
          later.c_bytes - earlier.c_bytes};
}

/// False in sanitizer builds, where only operator new and delete are counted.
[[nodiscard]] bool counts_malloc() noexcept;

/// Everything counted on the calling thread since it started.
[[nodiscard]] Counts this_thread() noexcept;

/// Counts the calling thread's allocations from construction on. Use it on one thread.
class Scope {
 public:
  Scope() noexcept : start_(this_thread()) {}

  [[nodiscard]] Counts counted() const noexcept { return difference(this_thread(), start_); }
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
