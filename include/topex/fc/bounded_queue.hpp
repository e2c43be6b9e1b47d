#pragma once
// A FIFO of fixed capacity, sized once at construction, that makes room by dropping its oldest
// element: for event and status queues where the newest news matters most. Single-threaded.

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <utility>
#include <vector>

namespace topex::fc {

// Fixed-capacity FIFO that drops its oldest element when full.
template <class T>
class BoundedQueue {
 public:
  explicit BoundedQueue(std::size_t capacity) : slots_(capacity) {
    if (capacity == 0) throw std::invalid_argument("BoundedQueue: capacity must be at least 1");
  }

  // Appends `value`; returns false if the oldest element had to be dropped to make room.
  bool push(const T& value) {
    bool kept_all = true;
    if (size_ == slots_.size()) {
      head_ = (head_ + 1) % slots_.size();
      --size_;
      kept_all = false;
    }
    slots_[(head_ + size_) % slots_.size()] = value;
    ++size_;
    return kept_all;
  }

  std::optional<T> pop() {
    if (size_ == 0) return std::nullopt;
    std::optional<T> out(std::move(slots_[head_]));
    head_ = (head_ + 1) % slots_.size();
    --size_;
    return out;
  }

  std::size_t size() const noexcept { return size_; }
  bool empty() const noexcept { return size_ == 0; }
  std::size_t capacity() const noexcept { return slots_.size(); }

 private:
  std::vector<T> slots_;
  std::size_t head_ = 0;
  std::size_t size_ = 0;
};

}  // namespace topex::fc
