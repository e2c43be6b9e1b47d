#include "topex/daemon/plan_edges.hpp"

#include "topex/daemon/pool_reserve.hpp"

#include <bit>
#include <utility>

namespace topex::daemon {

namespace {

constexpr const char* kNames[kPlanReaders] = {"plans_fc", "plans_sim"};

// Paths held at once, at most: each reader's ring holds its (rounded) capacity, and the reader
// one more (the plan it took last; while it takes the next, the entry it claimed is no longer
// queued, so the two still count as one more); the planning thread holds the last path it
// shared and the buffer it fills.
std::size_t pathBuffers(const DaemonConfig& config) {
  return kPlanReaders * (std::bit_ceil(config.plans.capacity) + 1) + 2;
}

void bump(std::atomic<std::uint64_t>& c) {
  c.store(c.load(std::memory_order_relaxed) + 1, std::memory_order_relaxed);
}

}  // namespace

PlanEdges::PlanEdges(const DaemonConfig& config) : paths_(pathBuffers(config), PlanPath{}) {
  for (std::size_t i = 0; i < rings_.size(); ++i) {
    if (static_cast<PlanReader>(i) == PlanReader::Sensor && config.sensor != "sim") continue;
    rings_[i] = std::make_unique<rt::PolicyRing<PlanMessage>>(config.plans.capacity, config.plans.policy);
  }
  reserveEach(paths_, [](PlanPath& path) { path.reserve(kReservedWaypoints); });
}

std::shared_ptr<const PlanPath> PlanEdges::share(const PlanPath& path) {
  if (path.size() > longest_.load(std::memory_order_relaxed)) {
    longest_.store(path.size(), std::memory_order_relaxed);
  }
  // A held vehicle's plan, or one between re-plans that trimmed nothing, is the same path at
  // every scan.
  if (last_path_ && *last_path_ == path) {
    bump(reshared_);
    return last_path_;
  }
  last_path_.reset();  // its buffer may be the free one
  if (std::shared_ptr<PlanPath> buffer = paths_.takeFree()) {
    if (path.size() > buffer->capacity()) bump(grown_);
    buffer->assign(path.begin(), path.end());
    bump(refreshed_);
    last_path_ = std::move(buffer);
  } else {
    bump(copied_);
    last_path_ = std::make_shared<const PlanPath>(path);
  }
  return last_path_;
}

void PlanEdges::push(PlanMessage&& message) {
  // Copies for all but the last reader with an edge, which takes the message itself; a copy
  // shares the path, it does not copy it.
  std::size_t last = rings_.size();
  while (last > 0 && !rings_[last - 1]) --last;
  for (std::size_t i = 0; i + 1 < last; ++i) {
    if (rings_[i]) rings_[i]->push(message);
  }
  if (last > 0) rings_[last - 1]->push(std::move(message));
}

bool PlanEdges::latest(PlanReader reader, PlanMessage& out) {
  const auto& ring = rings_[static_cast<std::size_t>(reader)];
  return ring && ring->try_pop(out);
}

void PlanEdges::appendStats(std::vector<RingStats>& rings) const {
  for (std::size_t i = 0; i < rings_.size(); ++i) {
    if (!rings_[i]) continue;
    const auto& r = *rings_[i];
    rings.push_back({kNames[i], r.pushed(), r.dropped(), r.capacity(), policyName(r.policy())});
  }
}

PlanPathStats PlanEdges::pathStats() const {
  PlanPathStats s;
  s.buffers = paths_.buffers();
  s.reserved_waypoints = kReservedWaypoints;
  s.reshared = reshared_.load(std::memory_order_relaxed);
  s.refreshed = refreshed_.load(std::memory_order_relaxed);
  s.grown = grown_.load(std::memory_order_relaxed);
  s.copied = copied_.load(std::memory_order_relaxed);
  s.longest = longest_.load(std::memory_order_relaxed);
  return s;
}

}  // namespace topex::daemon
