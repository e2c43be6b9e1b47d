#pragma once
// The leaf cells a map's writer changed, as Morton codes of their keys, in storage reserved up
// front: the map's snapshot buffers are brought up to date by copying only these cells' values
// (map_snapshots.hpp). OccupancyMap appends to it in insertScan and markFree when one is
// attached; a full log stops recording and says so, and its reader then copies maps whole.

#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace topex {

class CellChangeLog {
 public:
  explicit CellChangeLog(std::size_t capacity) { codes_.reserve(capacity); }

  // The writer's thread; never allocates.
  void add(std::uint64_t code) noexcept {
    if (codes_.size() < codes_.capacity()) {
      codes_.push_back(code);
    } else {
      overflowed_ = true;
    }
  }

  std::span<const std::uint64_t> codes() const noexcept { return codes_; }
  std::size_t size() const noexcept { return codes_.size(); }
  std::size_t capacity() const noexcept { return codes_.capacity(); }
  // A change was not recorded since the last clear().
  bool overflowed() const noexcept { return overflowed_; }

  // Forgets the first `n` codes, which every reader has taken (no allocation).
  void dropFront(std::size_t n) noexcept {
    if (n == 0) return;
    codes_.erase(codes_.begin(), codes_.begin() + static_cast<std::ptrdiff_t>(n));
  }
  void clear() noexcept {
    codes_.clear();
    overflowed_ = false;
  }

 private:
  std::vector<std::uint64_t> codes_;
  bool overflowed_ = false;
};

}  // namespace topex
