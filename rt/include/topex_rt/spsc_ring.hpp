// Bounded lock-free single-producer/single-consumer ring buffer for the stage-to-stage edges
// of the real-time pipeline (DESIGN.md, "The real-time pipeline"; STYLE.md, "Ring buffers").
#pragma once

#include <atomic>
#include <bit>
#include <cassert>
#include <cstddef>
#include <limits>
#include <memory>
#include <new>
#include <stdexcept>
#include <type_traits>
#include <utility>

namespace topex::rt {

/// Size of the cache line that separates producer-owned from consumer-owned state. A constant
/// rather than std::hardware_destructive_interference_size, whose value may differ between
/// translation units compiled with different tuning flags.
inline constexpr std::size_t kCacheLine = 64;

/// Bounded wait-free SPSC queue of T.
///
/// Capacity rule: the requested capacity is rounded up to the next power of two, and every
/// one of those slots is usable (capacity() reports the rounded value). The indices run freely
/// over the full std::size_t range and are masked into the slot array, so "full" is
/// `head - tail == capacity` and no slack slot is needed to tell full from empty.
///
/// Threading: exactly one thread calls the producer side (try_push, try_emplace) and exactly
/// one thread the consumer side (front, pop, try_pop). size() and empty() may be called from
/// either and are approximate while the other side runs. All storage is allocated once in the
/// constructor; no member function allocates afterwards.
///
/// Elements are constructed in place in raw storage (T needs no default constructor) and
/// destroyed by pop() or by the destructor. The slot array starts on a cache line and fills
/// whole lines: an element of a line's size or a divisor of it lies in one line, never across
/// two, so the consumer reading one slot does not share a line with the producer writing the
/// next (with the heap's 16-byte alignment a 64-byte element straddled two lines, each shared
/// with a neighbour).
template <typename T>
class SpscRing {
  static_assert(std::is_nothrow_destructible_v<T>, "pop() and the destructor are noexcept");

 public:
  /// Throws std::invalid_argument when capacity is zero or cannot be rounded up to a power of
  /// two, and std::bad_alloc when the storage cannot be allocated.
  explicit SpscRing(std::size_t capacity)
      : capacity_(round_capacity(capacity)), mask_(capacity_ - 1) {
    slots_ = static_cast<T*>(::operator new(storage_bytes(), std::align_val_t{kSlotAlign}));
  }

  ~SpscRing() {
    const std::size_t head = head_.load(std::memory_order_relaxed);
    for (std::size_t i = tail_.load(std::memory_order_relaxed); i != head; ++i) {
      std::destroy_at(slot(i));
    }
    ::operator delete(slots_, storage_bytes(), std::align_val_t{kSlotAlign});
  }

  SpscRing(const SpscRing&) = delete;
  SpscRing& operator=(const SpscRing&) = delete;
  SpscRing(SpscRing&&) = delete;
  SpscRing& operator=(SpscRing&&) = delete;

  // ---- producer side ----------------------------------------------------------------------

  /// Constructs an element from args at the back; false (and nothing constructed) when full.
  /// If the constructor throws, the ring is unchanged.
  template <typename... Args>
  [[nodiscard]] bool try_emplace(Args&&... args) noexcept(
      std::is_nothrow_constructible_v<T, Args&&...>) {
    static_assert(std::is_constructible_v<T, Args&&...>);
    const std::size_t head = head_.load(std::memory_order_relaxed);
    if (head - tail_cache_ == capacity_) {
      // Only when the cached consumer index says full is the shared line read again.
      tail_cache_ = tail_.load(std::memory_order_acquire);
      if (head - tail_cache_ == capacity_) {
        return false;
      }
    }
    std::construct_at(slot(head), std::forward<Args>(args)...);
    head_.store(head + 1, std::memory_order_release);
    return true;
  }

  [[nodiscard]] bool try_push(const T& value) noexcept(
      std::is_nothrow_copy_constructible_v<T>) {
    return try_emplace(value);
  }

  [[nodiscard]] bool try_push(T&& value) noexcept(std::is_nothrow_move_constructible_v<T>) {
    return try_emplace(std::move(value));
  }

  // ---- consumer side ----------------------------------------------------------------------

  /// The oldest element, or nullptr when empty. Valid until the next pop().
  [[nodiscard]] T* front() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    if (tail == head_cache_) {
      head_cache_ = head_.load(std::memory_order_acquire);
      if (tail == head_cache_) {
        return nullptr;
      }
    }
    return slot(tail);
  }

  /// Destroys the oldest element. Precondition: front() != nullptr (checked in debug builds).
  void pop() noexcept {
    const std::size_t tail = tail_.load(std::memory_order_relaxed);
    assert(tail != head_.load(std::memory_order_acquire) && "pop() on an empty SpscRing");
    std::destroy_at(slot(tail));
    tail_.store(tail + 1, std::memory_order_release);
  }

  /// Moves the oldest element into out and pops it; false when empty.
  [[nodiscard]] bool try_pop(T& out) noexcept(std::is_nothrow_move_assignable_v<T>) {
    T* const p = front();
    if (p == nullptr) {
      return false;
    }
    out = std::move(*p);
    pop();
    return true;
  }

  // ---- either side ------------------------------------------------------------------------

  /// Number of elements; exact when the other side is idle, otherwise a snapshot in
  /// [0, capacity()].
  [[nodiscard]] std::size_t size() const noexcept {
    // Tail first: the head read afterwards can only be larger, so the difference is never
    // negative; it can exceed capacity when the consumer pops in between, hence the clamp.
    const std::size_t tail = tail_.load(std::memory_order_acquire);
    const std::size_t head = head_.load(std::memory_order_acquire);
    const std::size_t n = head - tail;
    return n < capacity_ ? n : capacity_;
  }

  [[nodiscard]] bool empty() const noexcept {
    return tail_.load(std::memory_order_acquire) == head_.load(std::memory_order_acquire);
  }

  [[nodiscard]] std::size_t capacity() const noexcept { return capacity_; }

 private:
  // The slot array starts on a line and is rounded up to whole lines, so no neighbouring heap
  // object shares a line with the first or last slot.
  static constexpr std::size_t kSlotAlign = alignof(T) > kCacheLine ? alignof(T) : kCacheLine;

  std::size_t storage_bytes() const noexcept {
    return (capacity_ * sizeof(T) + kCacheLine - 1) / kCacheLine * kCacheLine;
  }

  static std::size_t round_capacity(std::size_t requested) {
    constexpr std::size_t kMax = (std::numeric_limits<std::size_t>::max() / sizeof(T)) / 4;
    if (requested == 0 || requested > kMax) {
      throw std::invalid_argument("SpscRing: capacity must be in [1, max/sizeof(T)/4]");
    }
    return std::bit_ceil(requested);
  }

  T* slot(std::size_t index) const noexcept { return slots_ + (index & mask_); }

  // Producer's line: its own index and its cached copy of the consumer's.
  alignas(kCacheLine) std::atomic<std::size_t> head_{0};
  std::size_t tail_cache_{0};
  // Consumer's line: its own index and its cached copy of the producer's.
  alignas(kCacheLine) std::atomic<std::size_t> tail_{0};
  std::size_t head_cache_{0};
  // Read-only after construction; shared by both sides without contention.
  alignas(kCacheLine) const std::size_t capacity_;
  const std::size_t mask_;
  T* slots_{nullptr};
  // alignof(SpscRing) == kCacheLine, so the size is a whole number of lines and whatever
  // follows the object starts on a line of its own.
};

}  // namespace topex::rt
