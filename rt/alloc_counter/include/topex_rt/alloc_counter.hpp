// Per-thread allocation counts for tests and benchmarks that assert "this real-time loop
// allocates nothing after start-up" (STYLE.md, "Real-time threads allocate nothing").
//
// Linking topex_rt_alloc_counter replaces the global operator new and delete of the whole
// executable with versions that forward to malloc/free and count on the calling thread. It is
// never linked into the daemon or a library.
#pragma once

#include <cstdint>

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

}  // namespace topex::rt::alloc_counter
