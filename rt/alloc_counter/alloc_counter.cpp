// Replacement global allocation functions ([new.delete]) that count per thread. The counter is
// a trivially constructible thread_local, so touching it never allocates itself.
#include "topex_rt/alloc_counter.hpp"

#include <cstddef>
#include <cstdlib>
#include <new>

namespace topex::rt::alloc_counter {
namespace {

thread_local Counts tls_counts;

void* allocate(std::size_t n, std::size_t alignment, bool nothrow) {
  if (n == 0) {
    n = 1;
  }
  for (;;) {
    void* p = nullptr;
    if (alignment <= alignof(std::max_align_t)) {
      p = std::malloc(n);
    } else if (posix_memalign(&p, alignment, n) != 0) {
      p = nullptr;
    }
    if (p != nullptr) {
      ++tls_counts.allocations;
      tls_counts.bytes += n;
      return p;
    }
    // The standard's loop: call the new-handler until it gives up.
    std::new_handler handler = std::get_new_handler();
    if (handler == nullptr) {
      if (nothrow) {
        return nullptr;
      }
      throw std::bad_alloc();
    }
    handler();
  }
}

void* allocate_nothrow(std::size_t n, std::size_t alignment) noexcept {
  try {
    return allocate(n, alignment, true);
  } catch (...) {
    return nullptr;  // a new-handler threw
  }
}

void release(void* p) noexcept {
  if (p != nullptr) {
    ++tls_counts.deallocations;
    std::free(p);
  }
}

constexpr std::size_t kDefault = alignof(std::max_align_t);

}  // namespace

Counts this_thread() noexcept { return tls_counts; }

}  // namespace topex::rt::alloc_counter

namespace ac = topex::rt::alloc_counter;

void* operator new(std::size_t n) { return ac::allocate(n, ac::kDefault, false); }
void* operator new[](std::size_t n) { return ac::allocate(n, ac::kDefault, false); }
void* operator new(std::size_t n, const std::nothrow_t&) noexcept {
  return ac::allocate_nothrow(n, ac::kDefault);
}
void* operator new[](std::size_t n, const std::nothrow_t&) noexcept {
  return ac::allocate_nothrow(n, ac::kDefault);
}
void* operator new(std::size_t n, std::align_val_t a) {
  return ac::allocate(n, static_cast<std::size_t>(a), false);
}
void* operator new[](std::size_t n, std::align_val_t a) {
  return ac::allocate(n, static_cast<std::size_t>(a), false);
}
void* operator new(std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return ac::allocate_nothrow(n, static_cast<std::size_t>(a));
}
void* operator new[](std::size_t n, std::align_val_t a, const std::nothrow_t&) noexcept {
  return ac::allocate_nothrow(n, static_cast<std::size_t>(a));
}

void operator delete(void* p) noexcept { ac::release(p); }
void operator delete[](void* p) noexcept { ac::release(p); }
void operator delete(void* p, std::size_t) noexcept { ac::release(p); }
void operator delete[](void* p, std::size_t) noexcept { ac::release(p); }
void operator delete(void* p, const std::nothrow_t&) noexcept { ac::release(p); }
void operator delete[](void* p, const std::nothrow_t&) noexcept { ac::release(p); }
void operator delete(void* p, std::align_val_t) noexcept { ac::release(p); }
void operator delete[](void* p, std::align_val_t) noexcept { ac::release(p); }
void operator delete(void* p, std::size_t, std::align_val_t) noexcept { ac::release(p); }
void operator delete[](void* p, std::size_t, std::align_val_t) noexcept { ac::release(p); }
void operator delete(void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  ac::release(p);
}
void operator delete[](void* p, std::align_val_t, const std::nothrow_t&) noexcept {
  ac::release(p);
}
