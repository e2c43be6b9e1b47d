#pragma once
// Exploration metrics from the ground truth: reachable, detected and explored free volume.

#include "topex/sim/voxel_world.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <vector>

namespace topex {

struct GroundTruthParams {
  double coverage_range = 10.0;   // m, ζ_coverage: free space seen this close counts as explored
  double detection_range = 15.0;  // m, ζ_detect: free space seen this close counts as detected
  double collision_radius = 0.4;  // m, radius of the vehicle's collision sphere
};

// Per-cell flags over a VoxelWorld, with O(1) volume counters. The world must outlive it.
class GroundTruth {
 public:
  // Computes the reachable space: a 6-connected flood fill from the start's cell through cell
  // centres where the collision sphere fits (no solid cell closer than collision_radius), then
  // dilated by collision_radius + half a cell (centre to centre; the half cell makes up for
  // sampling centres on the grid) and intersected with free cells — the space the vehicle's
  // body can occupy. If the start's own cell does not fit, fitting cells among its
  // 26 neighbours seed the fill; if none fits, nothing is reachable.
  GroundTruth(const VoxelWorld& world, const Eigen::Vector3d& start, GroundTruthParams params = {});

  const GroundTruthParams& params() const { return params_; }
  const VoxelWorld& world() const { return *world_; }

  // Cell indices come from VoxelWorld::index / castRay; solid cells are ignored.
  void markDetected(size_t cell);
  // Explored implies detected (ζ_coverage ≤ ζ_detect).
  void markExplored(size_t cell);
  // Forget all observations (keeps the reachable space).
  void clearObservations();

  bool isReachable(size_t cell) const { return (flags_[cell] & kReachable) != 0; }
  // True where the vehicle's centre may be (the flood-filled set before dilation).
  bool isFeasibleCentre(size_t cell) const { return (flags_[cell] & kCentre) != 0; }
  bool isDetected(size_t cell) const { return (flags_[cell] & kDetected) != 0; }
  bool isExplored(size_t cell) const { return (flags_[cell] & kExplored) != 0; }

  double exploredVolume() const { return explored_ * cell_volume_; }                   // m³
  double detectedVolume() const { return detected_ * cell_volume_; }                   // m³
  double reachableVolume() const { return reachable_ * cell_volume_; }                 // m³
  double exploredReachableVolume() const { return explored_reachable_ * cell_volume_; }  // m³
  double detectedReachableVolume() const { return detected_reachable_ * cell_volume_; }  // m³
  // explored ∩ reachable / reachable, in [0, 1] (0 when nothing is reachable).
  double coverage() const {
    return reachable_ == 0 ? 0.0
                           : static_cast<double>(explored_reachable_) / static_cast<double>(reachable_);
  }
  size_t reachableCellCount() const { return reachable_; }
  // Axis-aligned box around the reachable cells (empty when nothing is reachable), m.
  const Eigen::AlignedBox3d& reachableBounds() const { return reachable_bounds_; }

 private:
  static constexpr uint8_t kCentre = 1;
  static constexpr uint8_t kReachable = 2;
  static constexpr uint8_t kDetected = 4;
  static constexpr uint8_t kExplored = 8;

  void computeReachable(const Eigen::Vector3d& start);

  const VoxelWorld* world_;
  GroundTruthParams params_;
  double cell_volume_;
  std::vector<uint8_t> flags_;
  size_t reachable_ = 0;
  size_t detected_ = 0;
  size_t explored_ = 0;
  size_t detected_reachable_ = 0;
  size_t explored_reachable_ = 0;
  Eigen::AlignedBox3d reachable_bounds_;
};

// Makes every free cell of `world` that a GroundTruth over it from `start` does not count
// reachable solid, and returns how many. For worlds from files: a mesh is a shell, the space
// outside it (and inside its pillars) is free in the grid, and scans through a hole in the
// shell find frontier there that no vehicle can reach. The reachable space stays the same: the
// cells filled lie beyond the collision radius of every place the vehicle can be.
size_t sealUnreachable(VoxelWorld& world, const Eigen::Vector3d& start,
                       const GroundTruthParams& params = {});

}  // namespace topex
