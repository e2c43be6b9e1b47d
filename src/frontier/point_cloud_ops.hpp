#pragma once
// The frontier module's only contact with PCL (kept out of the public headers): voxel-grid
// down-sampling and Euclidean clustering of plain Eigen point lists, as PCL does them.

#include "topex/frontier/der_set.hpp"
#include "topex/frontier/frontier_points.hpp"

#include <Eigen/Core>
#include <span>
#include <vector>

namespace topex::detail {

// Centroids of the occupied `leaf`-sized voxels (pcl::VoxelGrid), ordered by voxel index, so the
// output is a deterministic function of the input. A non-positive leaf returns the input.
std::vector<Eigen::Vector3d> voxelDownsample(std::span<const Eigen::Vector3d> points, double leaf);

// The same centroids in the same order, bit for bit, written into `out` (previous contents
// replaced): pcl::VoxelGrid's steps (bounds, voxel index, the same radix sort, centroids) done
// on `scratch`'s vectors, so that once they have grown to the input size nothing is allocated.
void voxelDownsample(std::span<const Eigen::Vector3d> points, double leaf,
                     VoxelDownsampleScratch& scratch, std::vector<Eigen::Vector3d>& out);

// Alg. 1, line 1 (EuclideanDistanceCluster), written into `scratch.members` / `scratch.starts`
// (previous contents replaced): the clusters pcl::EuclideanClusterExtraction finds on a
// pcl::search::KdTree of the points in single precision, found instead on a grid of cells held
// in `scratch`, so that once it has held this many points nothing is allocated. Each cluster
// lists indices into `points` in ascending order; clusters are ordered by their smallest index,
// i.e. by where they first appear in the input. Clusters with fewer than `min_size` points are
// dropped. Precondition: all points finite, and finite in single precision.
void euclideanClusters(std::span<const Eigen::Vector3d> points, double tolerance, int min_size,
                       EuclideanClusterScratch& scratch);

}  // namespace topex::detail
