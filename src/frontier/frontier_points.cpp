#include "topex/frontier/frontier_points.hpp"

#include "point_cloud_ops.hpp"

namespace topex {

void VoxelDownsampleScratch::reserve(std::size_t points) {
  cloud.reserve(points);
  entries.reserve(points);
  // The radix sort's bin cache: up to 2^11 bins a level, three levels for a 32-bit voxel index.
  bins.reserve(std::size_t{3} << 11);
}

void FrontierScratch::reserve(std::size_t points) {
  detected.reserve(points);
  voxel.reserve(points);
}

// §IV-A.2: V_frontier = V_detect \ V_known. V_detect is sampled by the scan points within
// ζ_detect; V_known ⊆ ∪ Λ_coverage, so a point inside (or within the margin of) any coverage
// polyhedron is known space, not frontier.
std::vector<Eigen::Vector3d> extractFrontierPoints(std::span<const Eigen::Vector3d> scan,
                                                   const Eigen::Vector3d& origin,
                                                   const PolyhedronSet& coverage,
                                                   const FrontierParams& params) {
  const double range_sq = params.detection_range * params.detection_range;
  std::vector<Eigen::Vector3d> detected;
  detected.reserve(scan.size());
  for (const Eigen::Vector3d& p : scan) {
    if (p.allFinite() && (p - origin).squaredNorm() <= range_sq) {
      detected.push_back(p);
    }
  }

  // Down-sample before the coverage test: fewer polyhedron queries, and a voxel centroid stands
  // for all the points it replaces.
  std::vector<Eigen::Vector3d> frontier = detail::voxelDownsample(detected, params.downsample_leaf);
  std::erase_if(frontier, [&](const Eigen::Vector3d& p) {
    return coverage.containsAny(p, params.coverage_margin);
  });
  return frontier;
}

void extractFrontierPoints(std::span<const Eigen::Vector3d> scan, const Eigen::Vector3d& origin,
                           const PolyhedronSet& coverage, const FrontierParams& params,
                           FrontierScratch& scratch, std::vector<Eigen::Vector3d>& out) {
  const double range_sq = params.detection_range * params.detection_range;
  std::vector<Eigen::Vector3d>& detected = scratch.detected;
  detected.clear();
  for (const Eigen::Vector3d& p : scan) {
    if (p.allFinite() && (p - origin).squaredNorm() <= range_sq) {
      detected.push_back(p);
    }
  }
  detail::voxelDownsample(detected, params.downsample_leaf, scratch.voxel, out);
  std::erase_if(out, [&](const Eigen::Vector3d& p) {
    return coverage.containsAny(p, params.coverage_margin);
  });
}

}  // namespace topex
