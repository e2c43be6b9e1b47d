#include "topex/mapping/map_snapshots.hpp"

#include <octomap/OcTree.h>

#include <algorithm>
#include <cassert>
#include <limits>
#include <stdexcept>
#include <string>

namespace topex {

MapSnapshots::MapSnapshots(const MapParams& map, const MapSnapshotParams& params)
    : params_(params), log_(params.change_log_cells) {
  if (params.buffers < 1) {
    throw std::invalid_argument("MapSnapshots: buffers must be at least 1, got " +
                                std::to_string(params.buffers));
  }
  if (params.change_log_cells < 1) {
    throw std::invalid_argument("MapSnapshots: change_log_cells must be at least 1");
  }
  // All the memory the scheme itself needs, reserved now: the log, the replay scratch, the
  // buffers' maps (their cells are OctoMap's, allocated as the map grows).
  codes_.reserve(params.change_log_cells);
  values_.resize(params.change_log_cells);
  buffers_.reserve(static_cast<std::size_t>(params.buffers));
  for (int i = 0; i < params.buffers; ++i) {
    buffers_.push_back({std::make_shared<OccupancyMap>(map), 0, true});
  }
}

MapSnapshots::~MapSnapshots() {
  if (live_ != nullptr) live_->recordChanges(nullptr);
}

void MapSnapshots::attach(OccupancyMap& live) {
  if (live_ != nullptr && live_ != &live) live_->recordChanges(nullptr);
  live_ = &live;
  live.recordChanges(&log_);
  log_.clear();
  const bool live_empty = live.octree().size() == 0;
  for (Buffer& b : buffers_) {
    // An empty buffer already equals an empty live map: nothing to copy at start-up.
    b.valid = live_empty && b.map->octree().size() == 0;
    b.synced = 0;
  }
}

bool MapSnapshots::isFree(Buffer& b) const {
  if (b.map.use_count() != 1) return false;
  // use_count() is a relaxed read. Taking and dropping a reference through a weak_ptr is an
  // acquire read-modify-write of the same count, which the readers' releasing decrements came
  // before: their last reads of the buffer happen before the writer's changes to it.
  const std::weak_ptr<OccupancyMap> weak = b.map;
  return weak.lock() != nullptr;
}

void MapSnapshots::bringUpToDate(Buffer& b, const OccupancyMap& live) {
  if (!b.valid) {
    *b.map = live.copy();
    b.valid = true;
    b.synced = log_.size();
    full_resyncs_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  const std::span<const std::uint64_t> changed = log_.codes().subspan(b.synced);
  b.synced = log_.size();
  if (changed.empty()) return;
  // A cell changed by several scans since is copied once, in the Morton order copyCells wants.
  codes_.assign(changed.begin(), changed.end());
  std::sort(codes_.begin(), codes_.end());
  codes_.erase(std::unique(codes_.begin(), codes_.end()), codes_.end());
  const std::uint64_t nodes = b.map->copyCells(live, codes_, values_);
  cells_copied_.fetch_add(codes_.size(), std::memory_order_relaxed);
  nodes_created_.fetch_add(nodes, std::memory_order_relaxed);
}

void MapSnapshots::compact() {
  std::size_t oldest = std::numeric_limits<std::size_t>::max();
  for (const Buffer& b : buffers_) {
    if (b.valid) oldest = std::min(oldest, b.synced);
  }
  if (oldest == std::numeric_limits<std::size_t>::max()) {
    log_.clear();  // no buffer follows the log: all of them copy in full when taken
    return;
  }
  log_.dropFront(oldest);
  for (Buffer& b : buffers_) {
    if (b.valid) b.synced -= oldest;
  }
}

std::shared_ptr<const OccupancyMap> MapSnapshots::publish(const OccupancyMap& live) {
  assert(live_ == &live && "MapSnapshots::publish: attach the live map first");
  if (log_.overflowed()) {
    // Changes went unrecorded: no buffer can be brought up to date from the log any more.
    for (Buffer& b : buffers_) b.valid = false;
    log_.clear();
    log_overflows_.fetch_add(1, std::memory_order_relaxed);
  }
  // The free buffer with the least to catch up on.
  Buffer* best = nullptr;
  for (Buffer& b : buffers_) {
    if (!isFree(b)) continue;
    if (best == nullptr || (b.valid && (!best->valid || b.synced > best->synced))) best = &b;
  }
  published_.fetch_add(1, std::memory_order_relaxed);
  if (best == nullptr) {
    copies_no_buffer_.fetch_add(1, std::memory_order_relaxed);
    return std::make_shared<const OccupancyMap>(live.copy());
  }
  bringUpToDate(*best, live);
  compact();
  if (log_.size() > log_.capacity() / 4 * 3) {
    // What is left is pinned by buffers readers still hold: they copy in full when next taken.
    for (Buffer& b : buffers_) {
      if (&b != best && b.valid && b.synced == 0) b.valid = false;
    }
    compact();
  }
  return best->map;
}

void MapSnapshots::catchUp(const OccupancyMap& live) {
  assert(live_ == &live && "MapSnapshots::catchUp: attach the live map first");
  Buffer* behind = nullptr;
  for (Buffer& b : buffers_) {
    if (!b.valid || b.synced == log_.size()) continue;
    if ((behind == nullptr || b.synced < behind->synced) && isFree(b)) behind = &b;
  }
  if (behind == nullptr) return;
  bringUpToDate(*behind, live);
  catch_ups_.fetch_add(1, std::memory_order_relaxed);
  compact();
}

MapSnapshotStats MapSnapshots::stats() const {
  MapSnapshotStats s;
  s.published = published_.load(std::memory_order_relaxed);
  s.cells_copied = cells_copied_.load(std::memory_order_relaxed);
  s.nodes_created = nodes_created_.load(std::memory_order_relaxed);
  s.copies_no_buffer = copies_no_buffer_.load(std::memory_order_relaxed);
  s.full_resyncs = full_resyncs_.load(std::memory_order_relaxed);
  s.log_overflows = log_overflows_.load(std::memory_order_relaxed);
  s.catch_ups = catch_ups_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace topex
