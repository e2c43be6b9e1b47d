// Replacement global allocation functions ([new.delete]) and C allocation functions that count
// per thread, into a registry of per-thread slots that other threads can read. A thread takes its
// slot on its first allocation; the slots are a fixed array and the thread's pointer to its own is
// a trivially constructible initial-exec thread_local, so counting never allocates itself and
// reading it never calls into the dynamic loader (which could malloc).
#include "topex_rt/alloc_counter.hpp"

#include <dirent.h>
#include <fcntl.h>
#include <malloc.h>
#include <sys/prctl.h>
#include <unistd.h>

#include <algorithm>
#include <cerrno>
#include <atomic>
#include <cstddef>
#include <cstdio>
#include <cstdlib>
#include <cstring>
#include <new>
#include <string>

// The sanitizers' runtimes define malloc themselves; a second definition here would take their
// interceptors' place.
#if defined(__SANITIZE_ADDRESS__) || defined(__SANITIZE_THREAD__)
#define TOPEX_ALLOC_COUNT_MALLOC 0
#elif defined(__has_feature)
#if __has_feature(address_sanitizer) || __has_feature(thread_sanitizer) || \
    __has_feature(memory_sanitizer)
#define TOPEX_ALLOC_COUNT_MALLOC 0
#endif
#endif
#ifndef TOPEX_ALLOC_COUNT_MALLOC
#define TOPEX_ALLOC_COUNT_MALLOC 1
#endif

#if TOPEX_ALLOC_COUNT_MALLOC
// glibc's allocator under the names it exports besides the interposable ones.
extern "C" {
void* __libc_malloc(std::size_t n);
void* __libc_calloc(std::size_t count, std::size_t size);
void* __libc_realloc(void* p, std::size_t n);
void* __libc_memalign(std::size_t alignment, std::size_t n);
void* __libc_valloc(std::size_t n);
void* __libc_pvalloc(std::size_t n);
void __libc_free(void* p);
}
#endif

namespace topex::rt::alloc_counter {
namespace {

constexpr std::size_t kNameSize = 16;  // TASK_COMM_LEN
// Slots are never reused, so that an exited thread's counts stay readable; a test process that
// starts more threads than this shares the last slot among the rest.
constexpr std::size_t kSlots = 4096;

struct Slot {
  std::atomic<std::uint64_t> allocations{0};
  std::atomic<std::uint64_t> deallocations{0};
  std::atomic<std::uint64_t> bytes{0};
  std::atomic<std::uint64_t> c_allocations{0};
  std::atomic<std::uint64_t> c_deallocations{0};
  std::atomic<std::uint64_t> c_bytes{0};
  std::atomic<pid_t> tid{0};
  std::atomic<bool> exited{false};
  char exit_name[kNameSize] = {};  // written by its thread before `exited` is set
};

Slot g_slots[kSlots];
std::atomic<std::size_t> g_used{0};

[[gnu::tls_model("initial-exec")]] thread_local Slot* tls_slot = nullptr;
// Set while the thread takes its slot: registering ExitMark's destructor callocs, and that
// bookkeeping of the counter's own is not the thread's allocation.
[[gnu::tls_model("initial-exec")]] thread_local bool tls_claiming = false;

// Marks the thread's slot exited, with its name as of then: a thread's name can no longer be
// read from /proc once it is gone. Its destructor is registered with the C library (which uses
// malloc, not operator new) the first time a thread touches it.
struct ExitMark {
  ~ExitMark() {
    Slot* s = tls_slot;
    if (s == nullptr) return;
    char name[kNameSize] = {};
    (void)prctl(PR_GET_NAME, name, 0, 0, 0);
    std::memcpy(s->exit_name, name, kNameSize);
    s->exited.store(true, std::memory_order_release);
  }
};

[[gnu::noinline]] Slot* claim() {
  const std::size_t i = std::min(g_used.fetch_add(1, std::memory_order_relaxed), kSlots - 1);
  Slot* s = &g_slots[i];
  s->tid.store(gettid(), std::memory_order_release);
  tls_claiming = true;
  thread_local ExitMark mark;
  (void)mark;
  tls_claiming = false;
  tls_slot = s;
  return s;
}

// The calling thread's slot, or null while it is taking one (nothing is counted then).
Slot* slot() {
  Slot* s = tls_slot;
  if (s != nullptr) return s;
  return tls_claiming ? nullptr : claim();
}

void countAllocation(std::size_t n) {
  if (Slot* s = slot()) {
    s->allocations.fetch_add(1, std::memory_order_relaxed);
    s->bytes.fetch_add(n, std::memory_order_relaxed);
  }
}

void countDeallocation() {
  if (Slot* s = slot()) s->deallocations.fetch_add(1, std::memory_order_relaxed);
}

// operator new's and delete's memory: glibc's allocator directly when the C functions are
// counted (so that a new is not counted a second time as a malloc), else whatever malloc the
// process has.
void* rawAllocate(std::size_t n, std::size_t alignment) {
#if TOPEX_ALLOC_COUNT_MALLOC
  return alignment <= alignof(std::max_align_t) ? __libc_malloc(n) : __libc_memalign(alignment, n);
#else
  if (alignment <= alignof(std::max_align_t)) return std::malloc(n);
  void* p = nullptr;
  return posix_memalign(&p, alignment, n) == 0 ? p : nullptr;
#endif
}

void rawFree(void* p) {
#if TOPEX_ALLOC_COUNT_MALLOC
  __libc_free(p);
#else
  std::free(p);
#endif
}

void* allocate(std::size_t n, std::size_t alignment, bool nothrow) {
  if (n == 0) {
    n = 1;
  }
  for (;;) {
    if (void* p = rawAllocate(n, alignment)) {
      countAllocation(n);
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
    countDeallocation();
    rawFree(p);
  }
}

constexpr std::size_t kDefault = alignof(std::max_align_t);

Counts read(const Slot& s) {
  return {s.allocations.load(std::memory_order_relaxed),
          s.deallocations.load(std::memory_order_relaxed),
          s.bytes.load(std::memory_order_relaxed),
          s.c_allocations.load(std::memory_order_relaxed),
          s.c_deallocations.load(std::memory_order_relaxed),
          s.c_bytes.load(std::memory_order_relaxed)};
}

// The kernel's name of a running thread of this process, "" when it has gone.
std::string liveName(pid_t tid) {
  char path[64];
  std::snprintf(path, sizeof path, "/proc/self/task/%d/comm", static_cast<int>(tid));
  const int fd = ::open(path, O_RDONLY | O_CLOEXEC);
  if (fd < 0) return {};
  char name[kNameSize + 1] = {};
  const ssize_t n = ::read(fd, name, kNameSize);
  ::close(fd);
  std::string out(name, n > 0 ? static_cast<std::size_t>(n) : 0);
  while (!out.empty() && (out.back() == '\n' || out.back() == '\0')) out.pop_back();
  return out;
}

std::vector<pid_t> runningTids() {
  std::vector<pid_t> tids;
  DIR* dir = ::opendir("/proc/self/task");
  if (dir == nullptr) return tids;
  while (const dirent* e = ::readdir(dir)) {
    if (e->d_name[0] >= '0' && e->d_name[0] <= '9') tids.push_back(std::atoi(e->d_name));
  }
  ::closedir(dir);
  return tids;
}

}  // namespace

bool counts_malloc() noexcept { return TOPEX_ALLOC_COUNT_MALLOC != 0; }

Counts this_thread() noexcept {
  const Slot* s = tls_slot;
  return s != nullptr ? read(*s) : Counts{};
}

std::vector<ThreadCounts> threads() {
  const std::vector<pid_t> running = runningTids();
  std::vector<ThreadCounts> out;
  std::vector<pid_t> with_slot;
  const std::size_t used = std::min(g_used.load(std::memory_order_acquire), kSlots);
  for (std::size_t i = 0; i < used; ++i) {
    const Slot& s = g_slots[i];
    ThreadCounts t;
    t.tid = s.tid.load(std::memory_order_acquire);
    if (t.tid == 0) continue;  // claimed, its id not stored yet: it has counted nothing
    const bool exited = s.exited.load(std::memory_order_acquire);
    t.running = !exited && std::find(running.begin(), running.end(), t.tid) != running.end();
    if (t.running) {
      t.name = liveName(t.tid);
      with_slot.push_back(t.tid);
    } else if (exited) {
      t.name = std::string(s.exit_name, strnlen(s.exit_name, kNameSize));
    }
    t.counts = read(s);
    out.push_back(std::move(t));
  }
  for (pid_t tid : running) {
    if (std::find(with_slot.begin(), with_slot.end(), tid) != with_slot.end()) continue;
    ThreadCounts t;
    t.tid = tid;
    t.running = true;
    t.name = liveName(tid);
    out.push_back(std::move(t));
  }
  return out;
}

Counts between(const std::vector<ThreadCounts>& before, const std::vector<ThreadCounts>& after,
               std::string_view name, int* found) {
  Counts sum;
  int n = 0;
  for (const ThreadCounts& a : after) {
    if (!a.running || a.name != name) continue;
    ++n;
    Counts start;
    for (const ThreadCounts& b : before) {
      if (b.tid == a.tid && b.running) start = b.counts;
    }
    const Counts d = difference(a.counts, start);
    sum.allocations += d.allocations;
    sum.deallocations += d.deallocations;
    sum.bytes += d.bytes;
    sum.c_allocations += d.c_allocations;
    sum.c_deallocations += d.c_deallocations;
    sum.c_bytes += d.c_bytes;
  }
  if (found != nullptr) *found = n;
  return sum;
}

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

#if TOPEX_ALLOC_COUNT_MALLOC
namespace topex::rt::alloc_counter {
namespace {

void countCAllocation(void* p, std::size_t n) {
  if (p == nullptr) return;
  if (Slot* s = slot()) {
    s->allocations.fetch_add(1, std::memory_order_relaxed);
    s->bytes.fetch_add(n, std::memory_order_relaxed);
    s->c_allocations.fetch_add(1, std::memory_order_relaxed);
    s->c_bytes.fetch_add(n, std::memory_order_relaxed);
  }
}

void countCDeallocation(void* p) {
  if (p == nullptr) return;
  if (Slot* s = slot()) {
    s->deallocations.fetch_add(1, std::memory_order_relaxed);
    s->c_deallocations.fetch_add(1, std::memory_order_relaxed);
  }
}

bool validAlignment(std::size_t alignment) {
  return alignment != 0 && (alignment & (alignment - 1)) == 0;
}

}  // namespace
}  // namespace topex::rt::alloc_counter

// The interposable C allocation functions of glibc ("Replacing malloc" in its manual): the
// executable's definitions take the place of libc's for every library the process loads.
// The declarations in <cstdlib> and <malloc.h> are noexcept in C++; so are these.
extern "C" {

void* malloc(std::size_t n) noexcept {
  void* p = __libc_malloc(n);
  ac::countCAllocation(p, n);
  return p;
}

void* calloc(std::size_t count, std::size_t size) noexcept {
  void* p = __libc_calloc(count, size);
  ac::countCAllocation(p, count * size);  // no overflow once calloc succeeded
  return p;
}

void* realloc(void* old, std::size_t n) noexcept {
  void* p = __libc_realloc(old, n);
  if (old == nullptr) {
    ac::countCAllocation(p, n);
  } else if (n == 0) {
    ac::countCDeallocation(old);  // glibc frees and returns null
  } else if (p != nullptr) {
    ac::countCAllocation(p, n);
    ac::countCDeallocation(old);
  }
  return p;
}

void* reallocarray(void* old, std::size_t count, std::size_t size) noexcept {
  std::size_t n = 0;
  if (__builtin_mul_overflow(count, size, &n)) {
    errno = ENOMEM;
    return nullptr;
  }
  return realloc(old, n);
}

void free(void* p) noexcept {
  ac::countCDeallocation(p);
  __libc_free(p);
}

void* memalign(std::size_t alignment, std::size_t n) noexcept {
  void* p = __libc_memalign(alignment, n);
  ac::countCAllocation(p, n);
  return p;
}

void* aligned_alloc(std::size_t alignment, std::size_t n) noexcept {
  if (!ac::validAlignment(alignment)) {
    errno = EINVAL;
    return nullptr;
  }
  return memalign(alignment, n);
}

int posix_memalign(void** out, std::size_t alignment, std::size_t n) noexcept {
  if (!ac::validAlignment(alignment) || alignment % sizeof(void*) != 0) return EINVAL;
  void* p = __libc_memalign(alignment, n);
  if (p == nullptr) return ENOMEM;
  ac::countCAllocation(p, n);
  *out = p;
  return 0;
}

void* valloc(std::size_t n) noexcept {
  void* p = __libc_valloc(n);
  ac::countCAllocation(p, n);
  return p;
}

void* pvalloc(std::size_t n) noexcept {
  void* p = __libc_pvalloc(n);
  ac::countCAllocation(p, n);
  return p;
}

}  // extern "C"
#endif  // TOPEX_ALLOC_COUNT_MALLOC
