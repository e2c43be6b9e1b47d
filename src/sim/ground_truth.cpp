#include "topex/sim/ground_truth.hpp"

#include <algorithm>
#include <cmath>

namespace topex {

namespace {

constexpr uint8_t kTested = 16;  // scratch bit during the flood fill

struct Offset {
  Eigen::Vector3i d;
  std::ptrdiff_t delta;  // index difference
  double cost;           // squared distance in cells, used for ordering only
};

std::ptrdiff_t indexDelta(const VoxelWorld& world, const Eigen::Vector3i& d) {
  const std::ptrdiff_t nx = world.dims().x();
  const std::ptrdiff_t nxy = nx * world.dims().y();
  return d.x() + nx * d.y() + nxy * d.z();
}

// Offsets to every cell whose cube is closer than rho cells to a cell centre: the cells that
// collide with a sphere of radius rho (cells) centred there. Sorted nearest first.
std::vector<Offset> collisionOffsets(const VoxelWorld& world, double rho, int& reach) {
  reach = std::max(0, static_cast<int>(std::ceil(rho + 0.5)) - 1);
  std::vector<Offset> out;
  const auto gap = [](int k) { return std::max(0.0, std::abs(k) - 0.5); };
  for (int z = -reach; z <= reach; ++z)
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x) {
        const double c = gap(x) * gap(x) + gap(y) * gap(y) + gap(z) * gap(z);
        if (c < rho * rho) {
          const Eigen::Vector3i d(x, y, z);
          out.push_back({d, indexDelta(world, d), static_cast<double>(d.squaredNorm())});
        }
      }
  std::stable_sort(out.begin(), out.end(),
                   [](const Offset& a, const Offset& b) { return a.cost < b.cost; });
  return out;
}

// Offsets to every cell whose centre lies within rho cells of a cell centre.
std::vector<Offset> dilationOffsets(const VoxelWorld& world, double rho, int& reach) {
  reach = static_cast<int>(std::floor(rho));
  std::vector<Offset> out;
  for (int z = -reach; z <= reach; ++z)
    for (int y = -reach; y <= reach; ++y)
      for (int x = -reach; x <= reach; ++x) {
        const Eigen::Vector3i d(x, y, z);
        if (d.squaredNorm() <= rho * rho + 1e-9)
          out.push_back({d, indexDelta(world, d), static_cast<double>(d.squaredNorm())});
      }
  return out;
}

bool farFromBorder(const VoxelWorld& world, const Eigen::Vector3i& c, int margin) {
  return (c.array() >= margin).all() && (c.array() < world.dims().array() - margin).all();
}

}  // namespace

GroundTruth::GroundTruth(const VoxelWorld& world, const Eigen::Vector3d& start,
                         GroundTruthParams params)
    : world_(&world), params_(params), cell_volume_(world.cellVolume()),
      flags_(world.cellCount(), 0) {
  computeReachable(start);
}

void GroundTruth::computeReachable(const Eigen::Vector3d& start) {
  const VoxelWorld& w = *world_;
  const double rho = params_.collision_radius / w.resolution();
  int fit_reach = 0;
  int dil_reach = 0;
  const std::vector<Offset> fit_offsets = collisionOffsets(w, rho, fit_reach);
  // Centres are sampled at cell centres, but the continuous set of feasible centres reaches
  // up to half a cell further; dilating by rho + 1/2 cell compensates for that sampling.
  const std::vector<Offset> dil_offsets = dilationOffsets(w, rho + 0.5, dil_reach);

  const auto fits = [&](const Eigen::Vector3i& c) {
    if (w.isSolidCell(c)) return false;
    const auto base = static_cast<std::ptrdiff_t>(w.index(c));
    if (farFromBorder(w, c, fit_reach)) {
      for (const Offset& o : fit_offsets)
        if (w.isSolidIndex(static_cast<size_t>(base + o.delta))) return false;
    } else {
      for (const Offset& o : fit_offsets)
        if (w.isSolidCell(c + o.d)) return false;
    }
    return true;
  };

  // Flood fill over feasible centres, 6-connected.
  std::vector<size_t> queue;
  const Eigen::Vector3i s = w.cellOf(start);
  const auto tryPush = [&](const Eigen::Vector3i& c) {
    if (!w.inBounds(c)) return;
    const size_t i = w.index(c);
    if (flags_[i] & kTested) return;
    flags_[i] |= kTested;
    if (fits(c)) {
      flags_[i] |= kCentre;
      queue.push_back(i);
    }
  };
  tryPush(s);
  if (queue.empty()) {
    for (int z = -1; z <= 1; ++z)
      for (int y = -1; y <= 1; ++y)
        for (int x = -1; x <= 1; ++x) tryPush(s + Eigen::Vector3i(x, y, z));
  }
  static const Eigen::Vector3i kNeighbours[6] = {{1, 0, 0},  {-1, 0, 0}, {0, 1, 0},
                                                 {0, -1, 0}, {0, 0, 1},  {0, 0, -1}};
  for (size_t head = 0; head < queue.size(); ++head) {
    const Eigen::Vector3i c = w.cellAt(queue[head]);
    for (const Eigen::Vector3i& n : kNeighbours) tryPush(c + n);
  }

  // Dilate the centres by the collision radius: the cells the body can occupy.
  Eigen::Vector3i lo = w.dims();
  Eigen::Vector3i hi = Eigen::Vector3i::Constant(-1);
  const auto markReachable = [&](size_t i) {
    if ((flags_[i] & kReachable) || w.isSolidIndex(i)) return;
    flags_[i] |= kReachable;
    ++reachable_;
    const Eigen::Vector3i c = w.cellAt(i);
    lo = lo.cwiseMin(c);
    hi = hi.cwiseMax(c);
  };
  for (const size_t i : queue) {
    const Eigen::Vector3i c = w.cellAt(i);
    if (farFromBorder(w, c, dil_reach)) {
      for (const Offset& o : dil_offsets)
        markReachable(static_cast<size_t>(static_cast<std::ptrdiff_t>(i) + o.delta));
    } else {
      for (const Offset& o : dil_offsets)
        if (w.inBounds(c + o.d)) markReachable(w.index(c + o.d));
    }
  }
  for (uint8_t& f : flags_) f &= static_cast<uint8_t>(~kTested);
  if (reachable_ > 0) {
    reachable_bounds_ = Eigen::AlignedBox3d(
        w.origin() + lo.cast<double>() * w.resolution(),
        w.origin() + (hi.array() + 1).cast<double>().matrix() * w.resolution());
  }
}

void GroundTruth::markDetected(size_t cell) {
  uint8_t& f = flags_[cell];
  if ((f & kDetected) || world_->isSolidIndex(cell)) return;
  f |= kDetected;
  ++detected_;
  if (f & kReachable) ++detected_reachable_;
}

void GroundTruth::markExplored(size_t cell) {
  uint8_t& f = flags_[cell];
  if (f & kExplored) return;
  markDetected(cell);
  if (!(f & kDetected)) return;  // solid
  f |= kExplored;
  ++explored_;
  if (f & kReachable) ++explored_reachable_;
}

void GroundTruth::clearObservations() {
  for (uint8_t& f : flags_) f &= static_cast<uint8_t>(kCentre | kReachable);
  detected_ = explored_ = detected_reachable_ = explored_reachable_ = 0;
}

size_t sealUnreachable(VoxelWorld& world, const Eigen::Vector3d& start,
                       const GroundTruthParams& params) {
  const GroundTruth truth(world, start, params);
  if (truth.reachableCellCount() == 0) return 0;  // a bad start: leave the world as it is
  size_t filled = 0;
  for (size_t i = 0; i < world.cellCount(); ++i) {
    if (!world.isSolidIndex(i) && !truth.isReachable(i)) {
      world.setSolidIndex(i, true);
      ++filled;
    }
  }
  return filled;
}

}  // namespace topex
