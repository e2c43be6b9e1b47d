#pragma once
// Frontier points (paper §IV-A.2): V_frontier = V_detect \ V_known, represented by the raw scan
// points within ζ_detect that lie outside every coverage polyhedron, down-sampled.

#include "topex/geometry/polyhedron_set.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <span>
#include <vector>

namespace topex {

struct FrontierParams {
  double detection_range = 15.0;  // ζ_detect, m
  double downsample_leaf = 0.5;   // m, voxel-grid leaf for the frontier points
  double coverage_margin = 0.3;   // m, a point this close inside-or-outside a coverage polyhedron counts as covered
  // m, a region's point this close to a new coverage polyhedron counts as covered. Tighter than
  // coverage_margin: the wall points just beyond a polyhedron's rays lie within a cell (0.2 m)
  // of it, and at 0.3 m the tunnel's regions lost points that were still frontier (seeds 1–15:
  // median time to 90 % 562 s at 0.3, 549 s at 0.15; cave 403 s and 396 s).
  double region_margin = 0.15;
};

// Working storage of the voxel-grid down-sampling, kept by its owner between calls so that once
// it has grown to the largest input (or been reserved for it) a call allocates nothing.
struct VoxelDownsampleScratch {
  struct Entry {  // a point's voxel index and its position in the input
    unsigned int idx = 0;
    unsigned int point = 0;
    bool operator<(const Entry& other) const { return idx < other.idx; }
  };
  std::vector<Eigen::Vector3f> cloud;  // the input in single precision, as the voxel grid sees it
  std::vector<Entry> entries;
  std::vector<std::vector<Entry>::iterator> bins;  // the radix sort's bin cache

  void reserve(std::size_t points);
};

// Working storage of extractFrontierPoints, for the overload that allocates nothing once grown.
struct FrontierScratch {
  std::vector<Eigen::Vector3d> detected;  // the scan points within ζ_detect
  VoxelDownsampleScratch voxel;

  // Room for a scan of `points` points (the frontier output is the caller's to reserve).
  void reserve(std::size_t points);
};

// Non-finite points are ignored.
std::vector<Eigen::Vector3d> extractFrontierPoints(std::span<const Eigen::Vector3d> scan,
                                                   const Eigen::Vector3d& origin,
                                                   const PolyhedronSet& coverage,
                                                   const FrontierParams& params);

// The same points in the same order, written into `out` (its previous contents replaced), with
// the working vectors taken from `scratch`: once `scratch` and `out` have held a scan this large,
// the call allocates nothing.
void extractFrontierPoints(std::span<const Eigen::Vector3d> scan, const Eigen::Vector3d& origin,
                           const PolyhedronSet& coverage, const FrontierParams& params,
                           FrontierScratch& scratch, std::vector<Eigen::Vector3d>& out);

}  // namespace topex
