#include "point_cloud_ops.hpp"

#include <boost/sort/pdqsort/pdqsort.hpp>
#include <boost/sort/spreadsort/integer_sort.hpp>
#include <pcl/common/centroid.h>
#include <pcl/filters/voxel_grid.h>
#include <pcl/point_cloud.h>
#include <pcl/point_types.h>

#include <algorithm>
#include <cmath>
#include <cstddef>
#include <cstdint>
#include <limits>

namespace topex::detail {
namespace {

// The points in float, as PCL's PointXYZ holds them, into `cloud` (previous contents replaced).
void toFloats(std::span<const Eigen::Vector3d> points, std::vector<Eigen::Vector3f>& cloud) {
  cloud.clear();
  for (const Eigen::Vector3d& p : points) {
    cloud.emplace_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                       static_cast<float>(p.z()));
  }
}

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
  toFloats(points, cloud);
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

namespace {

// The squared distance FLANN's L2_Simple<float> gives pcl::KdTreeFLANN (query minus point,
// axis by axis, summed in float in this order). This file is built with -ffp-contract=off so
// that it is rounded as in the PCL library.
float flannDistance(const Eigen::Vector3f& q, const Eigen::Vector3f& p) {
  float result = 0.0f;
  for (int a = 0; a < 3; ++a) {
    const float diff = q[a] - p[a];
    result += diff * diff;
  }
  return result;
}

bool cellLess(const EuclideanClusterScratch::Cell& c, std::int64_t x, std::int64_t y,
              std::int64_t z) {
  return c.x != x ? c.x < x : (c.y != y ? c.y < y : c.z < z);
}

// Grid coordinate of `v` for cells `inv` to a metre; clamping keeps huge coordinates in range
// and never moves two values further apart, so neighbours stay in adjacent cells.
std::int64_t cellCoordinate(float v, double inv) {
  constexpr double kLimit = 4611686018427387904.0;  // 2^62
  return static_cast<std::int64_t>(std::clamp(std::floor(static_cast<double>(v) * inv), -kLimit, kLimit));
}

}  // namespace

void euclideanClusters(std::span<const Eigen::Vector3d> points, double tolerance, int min_size,
                       EuclideanClusterScratch& scratch) {
  std::vector<int>& members = scratch.members;
  std::vector<int>& starts = scratch.starts;
  members.clear();
  starts.clear();
  starts.push_back(0);
  if (points.empty()) {
    return;
  }
  std::vector<Eigen::Vector3f>& cloud = scratch.cloud;
  toFloats(points, cloud);
  const int n = static_cast<int>(cloud.size());

  // The search radius as it reaches FLANN: EuclideanClusterExtraction passes the tolerance as a
  // float, KdTreeFLANN::radiusSearch squares it in double and casts the square to float, and a
  // point is a neighbour when its squared distance is strictly below that (RadiusResultSet).
  // A zero or NaN square finds nothing, not even the query point.
  const auto tol = static_cast<double>(static_cast<float>(tolerance));
  const auto radius_sq = static_cast<float>(tol * tol);
  const bool searches = radius_sq > 0.0f;

  if (searches) {
    // Cells a little wider than the radius: a pair whose float distance is below radius_sq is
    // less than sqrt(radius_sq) (1 + 2^-23) apart on each axis, so in the same or adjacent cells.
    const double inv = 1.0 / (std::sqrt(static_cast<double>(radius_sq)) * (1.0 + 1.0 / 1024.0));
    using Entry = EuclideanClusterScratch::Entry;
    using Cell = EuclideanClusterScratch::Cell;
    std::vector<Entry>& entries = scratch.entries;
    entries.clear();
    for (int k = 0; k < n; ++k) {
      const Eigen::Vector3f& q = cloud[static_cast<std::size_t>(k)];
      entries.push_back(Entry{cellCoordinate(q.x(), inv), cellCoordinate(q.y(), inv),
                              cellCoordinate(q.z(), inv), k});
    }
    std::sort(entries.begin(), entries.end(), [](const Entry& a, const Entry& b) {
      if (a.x != b.x) return a.x < b.x;
      if (a.y != b.y) return a.y < b.y;
      if (a.z != b.z) return a.z < b.z;
      return a.point < b.point;
    });
    std::vector<Cell>& cells = scratch.cells;
    std::vector<int>& cell_of_point = scratch.cell_of_point;
    cells.clear();
    cell_of_point.resize(static_cast<std::size_t>(n));
    for (int e = 0; e < n; ++e) {
      const Entry& entry = entries[static_cast<std::size_t>(e)];
      if (cells.empty() || cells.back().x != entry.x || cells.back().y != entry.y ||
          cells.back().z != entry.z) {
        cells.push_back(Cell{entry.x, entry.y, entry.z, e, e});
      }
      cells.back().last = e + 1;
      cell_of_point[static_cast<std::size_t>(entry.point)] = static_cast<int>(cells.size()) - 1;
    }
    std::vector<int>& neighbor_cells = scratch.neighbor_cells;
    std::vector<int>& neighbor_starts = scratch.neighbor_starts;
    neighbor_cells.clear();
    neighbor_starts.clear();
    for (const Cell& c : cells) {
      neighbor_starts.push_back(static_cast<int>(neighbor_cells.size()));
      for (std::int64_t dx = -1; dx <= 1; ++dx) {
        for (std::int64_t dy = -1; dy <= 1; ++dy) {
          for (std::int64_t dz = -1; dz <= 1; ++dz) {
            const std::int64_t x = c.x + dx, y = c.y + dy, z = c.z + dz;
            const auto it = std::lower_bound(
                cells.begin(), cells.end(), 0,
                [&](const Cell& cell, int) { return cellLess(cell, x, y, z); });
            if (it != cells.end() && it->x == x && it->y == y && it->z == z) {
              neighbor_cells.push_back(static_cast<int>(it - cells.begin()));
            }
          }
        }
      }
    }
    neighbor_starts.push_back(static_cast<int>(neighbor_cells.size()));
  }

  // pcl::extractEuclideanClusters: seeds in index order, each grown breadth first through the
  // radius searches of its points. Its result depends only on which points each search adds,
  // not on their order: the cluster is the closure of the seed under "a point adds its
  // unprocessed neighbours". One exception is copied: the k-d tree sorts its results (by
  // distance, then index) and the clustering skips the first as the query point itself, which
  // is the lowest-indexed point at distance 0, a duplicate of the query when there is one.
  std::vector<unsigned char>& processed = scratch.processed;
  processed.assign(static_cast<std::size_t>(n), 0);
  const auto min_points = static_cast<std::size_t>(std::max(1, min_size));
  const auto visit = [&](int j) {
    if (processed[static_cast<std::size_t>(j)] == 0) {
      processed[static_cast<std::size_t>(j)] = 1;
      members.push_back(j);
    }
  };
  for (int seed = 0; seed < n; ++seed) {
    if (processed[static_cast<std::size_t>(seed)] != 0) {
      continue;
    }
    const std::size_t begin = members.size();
    visit(seed);
    for (std::size_t next = begin; searches && next < members.size(); ++next) {
      const int i = members[next];
      const Eigen::Vector3f& q = cloud[static_cast<std::size_t>(i)];
      const auto cell = static_cast<std::size_t>(scratch.cell_of_point[static_cast<std::size_t>(i)]);
      int skipped = -1;  // the lowest index at distance 0 so far
      for (int nb = scratch.neighbor_starts[cell]; nb < scratch.neighbor_starts[cell + 1]; ++nb) {
        const EuclideanClusterScratch::Cell& c =
            scratch.cells[static_cast<std::size_t>(scratch.neighbor_cells[static_cast<std::size_t>(nb)])];
        for (int e = c.first; e < c.last; ++e) {
          const int j = scratch.entries[static_cast<std::size_t>(e)].point;
          const float d = flannDistance(q, cloud[static_cast<std::size_t>(j)]);
          if (!(d < radius_sq)) {
            continue;
          }
          if (d == 0.0f && (skipped < 0 || j < skipped)) {
            if (skipped >= 0) visit(skipped);
            skipped = j;
          } else {
            visit(j);
          }
        }
      }
    }
    if (members.size() - begin >= min_points) {
      std::sort(members.begin() + static_cast<std::ptrdiff_t>(begin), members.end());
      starts.push_back(static_cast<int>(members.size()));
    } else {
      members.resize(begin);
    }
  }
}

}  // namespace topex::detail
