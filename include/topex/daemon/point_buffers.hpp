#pragma once
// Scan point buffers recycled from the threads where a scan's trip ends back to the sensor
// thread that fills them, so that no stage thread allocates or frees a scan's points after
// start-up (STYLE.md rule 7). Without this every rotation's vector was allocated by the sensor
// and freed by the DER stage, 10 times a second.
//
// The pipeline owns the pool and knows which threads end a scan's trip; each of them gives
// emptied buffers back on a lane of its own (an SPSC ring, so one producer per lane), and the
// sensor thread takes them from any lane. The buffers are reserved at start-up, by the sensor,
// to the largest scan it can produce.
//
// Accounting: a buffer is only ever lost when a ring edge discards a scan (its policy dropped
// it, counted there), which frees it on that thread. The sensor then finds every lane empty and
// allocates a new one: take() returns false and the sensor counts it as `misses` (the stats
// show both), so the pool's size holds steady and any allocation shows.

#include "topex_rt/spsc_ring.hpp"

#include <Eigen/Core>

#include <array>
#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace topex::daemon {

using PointBuffer = std::vector<Eigen::Vector3d>;

class PointBufferPool {
 public:
  static constexpr std::size_t kMaxLanes = 2;

  // `buffers` empty buffers, none reserved yet; `lanes` giving threads.
  PointBufferPool(std::size_t buffers, std::size_t lanes) : buffers_(buffers) {
    for (std::size_t i = 0; i < lanes && i < kMaxLanes; ++i) {
      // Room for every buffer on each lane: a give() never fails while no extra buffer exists.
      lanes_[i] = std::make_unique<rt::SpscRing<PointBuffer>>(buffers);
    }
  }
  PointBufferPool(const PointBufferPool&) = delete;
  PointBufferPool& operator=(const PointBufferPool&) = delete;

  // Start-up, before the threads run (the sensor's constructor): every buffer reserved to hold
  // `points`; from lane 0. Repeatable: a larger reservation replaces a smaller one.
  void reserve(std::size_t points) {
    if (!lanes_[0]) return;
    reserved_points_ = std::max(reserved_points_, points);
    std::vector<PointBuffer> all;
    PointBuffer b;
    for (auto& lane : lanes_) {
      while (lane && lane->try_pop(b)) all.push_back(std::move(b));
    }
    while (all.size() < buffers_) all.emplace_back();
    for (PointBuffer& v : all) {
      v.reserve(reserved_points_);
      (void)lanes_[0]->try_push(std::move(v));
    }
  }

  // The sensor thread: an empty buffer with the reserved room into `out`, which must hold no
  // storage of its own (a moved-from or new vector), or false when every lane is empty.
  bool take(PointBuffer& out) noexcept {
    for (auto& lane : lanes_) {
      if (lane && lane->try_pop(out)) {
        takes_.store(takes_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
        return true;
      }
    }
    misses_.store(misses_.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
    return false;
  }

  // The thread of `lane`: the buffer goes back emptied, its storage kept; `buffer` is left
  // without storage. A full lane (only when buffers beyond the pool's were allocated) lets it go.
  void give(std::size_t lane, PointBuffer& buffer) noexcept {
    buffer.clear();
    if (buffer.capacity() == 0 || lane >= kMaxLanes || !lanes_[lane]) return;
    if (!lanes_[lane]->try_push(std::move(buffer))) {
      freed_.fetch_add(1, std::memory_order_relaxed);
      PointBuffer().swap(buffer);
    }
  }

  std::size_t buffers() const noexcept { return buffers_; }
  std::size_t reservedPoints() const noexcept { return reserved_points_; }
  std::uint64_t takes() const noexcept { return takes_.load(std::memory_order_relaxed); }
  // Takes that found no buffer: the sensor allocated one.
  std::uint64_t misses() const noexcept { return misses_.load(std::memory_order_relaxed); }
  // Buffers let go because their lane was full.
  std::uint64_t freed() const noexcept { return freed_.load(std::memory_order_relaxed); }

 private:
  std::size_t buffers_;
  std::size_t reserved_points_ = 0;
  std::array<std::unique_ptr<rt::SpscRing<PointBuffer>>, kMaxLanes> lanes_;
  std::atomic<std::uint64_t> takes_{0};   // sensor thread
  std::atomic<std::uint64_t> misses_{0};  // sensor thread
  std::atomic<std::uint64_t> freed_{0};   // either giving thread
};

}  // namespace topex::daemon
