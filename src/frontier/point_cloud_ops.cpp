#include "point_cloud_ops.hpp"

#include <boost/sort/pdqsort/pdqsort.hpp>
#include <boost/sort/spreadsort/integer_sort.hpp>
#include <pcl/common/centroid.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>

namespace topex::detail {
namespace {

pcl::PointCloud<pcl::PointXYZ>::Ptr toCloud(std::span<const Eigen::Vector3d> points) {
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  cloud->reserve(points.size());
  for (const Eigen::Vector3d& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  }
  return cloud;
}

}  // namespace

std::vector<Eigen::Vector3d> voxelDownsample(std::span<const Eigen::Vector3d> points, double leaf) {
  if (!(leaf > 0.0) || points.empty()) {
    return {points.begin(), points.end()};
  }
  const auto cloud = toCloud(points);
  pcl::VoxelGrid<pcl::PointXYZ> grid;
  grid.setInputCloud(cloud);
  const auto l = static_cast<float>(leaf);
  grid.setLeafSize(l, l, l);
  pcl::PointCloud<pcl::PointXYZ> filtered;
  grid.filter(filtered);

  std::vector<Eigen::Vector3d> out;
  out.reserve(filtered.size());
  for (const pcl::PointXYZ& p : filtered) {
    out.emplace_back(p.x, p.y, p.z);
  }
  return out;
}

void voxelDownsample(std::span<const Eigen::Vector3d> points, double leaf,
                     VoxelDownsampleScratch& scratch, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  if (!(leaf > 0.0) || points.empty()) {
    out.assign(points.begin(), points.end());
    return;
  }
  // Step for step pcl::VoxelGrid<pcl::PointXYZ>::applyFilter (PCL 1.13, dense input, no field
  // filter, no minimum count per voxel, all data down-sampled), in the same float arithmetic.
  std::vector<Eigen::Vector3f>& cloud = scratch.cloud;
  cloud.clear();
  for (const Eigen::Vector3d& p : points) {
    cloud.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()));
  }
  const float inv = 1.0f / static_cast<float>(leaf);  // setLeafSize: 1 / leaf, multiplied after

  Eigen::Vector3f min_p = Eigen::Vector3f::Constant(std::numeric_limits<float>::max());
  Eigen::Vector3f max_p = Eigen::Vector3f::Constant(std::numeric_limits<float>::lowest());
  for (const Eigen::Vector3f& q : cloud) {
    min_p = min_p.cwiseMin(q);
    max_p = max_p.cwiseMax(q);
  }
  const auto dx = static_cast<std::int64_t>((max_p[0] - min_p[0]) * inv) + 1;
  const auto dy = static_cast<std::int64_t>((max_p[1] - min_p[1]) * inv) + 1;
  const auto dz = static_cast<std::int64_t>((max_p[2] - min_p[2]) * inv) + 1;
  if (dx * dy * dz > static_cast<std::int64_t>(std::numeric_limits<std::int32_t>::max())) {
    // The voxel grid's index would overflow; PCL returns the input cloud unfiltered.
    for (const Eigen::Vector3f& q : cloud) out.emplace_back(q.x(), q.y(), q.z());
    return;
  }
  int min_b[3];
  int mul[3];
  for (int a = 0; a < 3; ++a) min_b[a] = static_cast<int>(std::floor(min_p[a] * inv));
  const int div0 = static_cast<int>(std::floor(max_p[0] * inv)) - min_b[0] + 1;
  const int div1 = static_cast<int>(std::floor(max_p[1] * inv)) - min_b[1] + 1;
  mul[0] = 1;
  mul[1] = div0;
  mul[2] = div0 * div1;

  using Entry = VoxelDownsampleScratch::Entry;
  std::vector<Entry>& entries = scratch.entries;
  entries.clear();
  for (std::size_t k = 0; k < cloud.size(); ++k) {
    const Eigen::Vector3f& q = cloud[k];
    const int i0 = static_cast<int>(std::floor(q.x() * inv) - static_cast<float>(min_b[0]));
    const int i1 = static_cast<int>(std::floor(q.y() * inv) - static_cast<float>(min_b[1]));
    const int i2 = static_cast<int>(std::floor(q.z() * inv) - static_cast<float>(min_b[2]));
    const int idx = i0 * mul[0] + i1 * mul[1] + i2 * mul[2];
    entries.push_back(Entry{static_cast<unsigned int>(idx), static_cast<unsigned int>(k)});
  }

  // The voxel grid's sort, boost::sort::spreadsort::integer_sort on the voxel index: the sort is
  // not stable, and the order of a voxel's points sets the float sum of its centroid, so it must
  // be the same algorithm. integer_sort keeps its bin cache in a local vector; the same recursion
  // is called here with the scratch's.
  namespace ss = boost::sort::spreadsort::detail;
  const auto shift = [](const Entry& x, const unsigned offset) { return x.idx >> offset; };
  if (entries.size() < static_cast<std::size_t>(ss::min_sort_size)) {
    boost::sort::pdqsort(entries.begin(), entries.end());
  } else {
    std::size_t bin_sizes[1 << ss::max_finishing_splits];
    ss::spreadsort_rec<std::vector<Entry>::iterator, unsigned int, decltype(shift), std::size_t,
                       ss::int_log_mean_bin_size, ss::int_log_min_split_count,
                       ss::int_log_finishing_count>(entries.begin(), entries.end(), scratch.bins,
                                                    0, bin_sizes, shift);
  }

  std::size_t first = 0;
  while (first < entries.size()) {
    std::size_t last = first + 1;
    while (last < entries.size() && entries[last].idx == entries[first].idx) ++last;
    pcl::CentroidPoint<pcl::PointXYZ> centroid;
    for (std::size_t k = first; k < last; ++k) {
      const Eigen::Vector3f& q = cloud[entries[k].point];
      centroid.add(pcl::PointXYZ(q.x(), q.y(), q.z()));
    }
    pcl::PointXYZ c;
    centroid.get(c);
    out.emplace_back(c.x, c.y, c.z);
    first = last;
  }
}

std::vector<std::vector<int>> euclideanClusters(std::span<const Eigen::Vector3d> points,
                                                double tolerance, int min_size) {
  if (points.empty()) {
    return {};
  }
  const auto cloud = toCloud(points);
  auto tree = pcl::make_shared<pcl::search::KdTree<pcl::PointXYZ>>();
  tree->setInputCloud(cloud);

  pcl::EuclideanClusterExtraction<pcl::PointXYZ> extraction;
  extraction.setClusterTolerance(tolerance);
  extraction.setMinClusterSize(std::max(1, min_size));
  extraction.setMaxClusterSize(std::numeric_limits<int>::max());
  extraction.setSearchMethod(tree);
  extraction.setInputCloud(cloud);
  std::vector<pcl::PointIndices> found;
  extraction.extract(found);

  std::vector<std::vector<int>> clusters;
  clusters.reserve(found.size());
  for (const pcl::PointIndices& c : found) {
    std::vector<int> indices(c.indices.begin(), c.indices.end());
    std::sort(indices.begin(), indices.end());
    clusters.push_back(std::move(indices));
  }
  // PCL orders clusters by size with an unstable sort; order by first appearance instead so the
  // merge order of Alg. 1 does not depend on ties.
  std::sort(
      clusters.begin(), clusters.end(),
      [](const std::vector<int>& a, const std::vector<int>& b) { return a.front() < b.front(); });
  return clusters;
}

}  // namespace topex::detail
