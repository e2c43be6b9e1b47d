// Alg. 1's clustering on the scratch grid gives exactly the clusters PCL's
// EuclideanClusterExtraction on a k-d tree gave (the implementation it replaced, kept here as
// the reference): random clouds, points exactly at and around the tolerance, duplicates, points
// whose float distance underflows to 0, large coordinates, and the min_size filter.

#include <gtest/gtest.h>

#include <pcl/point_cloud.h>
#include <pcl/point_types.h>
#include <pcl/search/kdtree.h>
#include <pcl/segmentation/extract_clusters.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "point_cloud_ops.hpp"

namespace topex {
namespace {

// The former detail::euclideanClusters, PCL's k-d tree and cluster extraction.
std::vector<std::vector<int>> pclClusters(const std::vector<Eigen::Vector3d>& points,
                                          double tolerance, int min_size) {
  if (points.empty()) {
    return {};
  }
  auto cloud = pcl::make_shared<pcl::PointCloud<pcl::PointXYZ>>();
  for (const Eigen::Vector3d& p : points) {
    cloud->push_back(pcl::PointXYZ(static_cast<float>(p.x()), static_cast<float>(p.y()),
                                   static_cast<float>(p.z())));
  }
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
  for (const pcl::PointIndices& c : found) {
    std::vector<int> indices(c.indices.begin(), c.indices.end());
    std::sort(indices.begin(), indices.end());
    clusters.push_back(std::move(indices));
  }
  std::sort(clusters.begin(), clusters.end(),
            [](const auto& a, const auto& b) { return a.front() < b.front(); });
  return clusters;
}

std::vector<std::vector<int>> gridClusters(const std::vector<Eigen::Vector3d>& points,
                                           double tolerance, int min_size,
                                           EuclideanClusterScratch& scratch) {
  detail::euclideanClusters(points, tolerance, min_size, scratch);
  std::vector<std::vector<int>> clusters;
  for (std::size_t k = 0; k < scratch.clusters(); ++k) {
    const auto c = scratch.cluster(k);
    clusters.emplace_back(c.begin(), c.end());
  }
  return clusters;
}

// Same clusters as PCL for each min_size; returns how many clusters PCL found at min_size 1.
std::size_t expectSameAsPcl(const std::vector<Eigen::Vector3d>& points, double tolerance,
                            EuclideanClusterScratch& scratch) {
  std::size_t found = 0;
  for (const int min_size : {-3, 0, 1, 2, 4, 9}) {
    SCOPED_TRACE(testing::Message() << points.size() << " points, tolerance " << tolerance
                                    << ", min_size " << min_size);
    const auto expected = pclClusters(points, tolerance, min_size);
    EXPECT_EQ(gridClusters(points, tolerance, min_size, scratch), expected);
    if (min_size == 1) found = expected.size();
  }
  return found;
}

TEST(EuclideanClusters, RandomCloudsMatchPcl) {
  EuclideanClusterScratch scratch;  // shared across calls, as the DER stage does
  std::mt19937 rng(7);
  for (const std::size_t n : {0u, 1u, 2u, 5u, 40u, 300u, 2000u}) {
    for (const double extent : {2.0, 10.0, 40.0}) {
      for (const double tolerance : {0.3, 1.0, 2.5}) {
        std::uniform_real_distribution<double> u(-extent, extent);
        std::vector<Eigen::Vector3d> points;
        for (std::size_t k = 0; k < n; ++k) points.emplace_back(u(rng), u(rng), u(rng));
        expectSameAsPcl(points, tolerance, scratch);
      }
    }
  }
}

// Points on a lattice of spacing equal to the tolerance: each neighbour's float distance is at,
// just below or just above the float radius, so the strict comparison decides.
TEST(EuclideanClusters, PointsExactlyAtTheToleranceMatchPcl) {
  EuclideanClusterScratch scratch;
  for (const double tolerance : {1.0, 0.5, 0.1, 0.3, 0.7, 1.1, 2.0 / 3.0}) {
    for (const Eigen::Vector3d& origin :
         {Eigen::Vector3d(0, 0, 0), Eigen::Vector3d(0.05, -3.3, 7.1),
          Eigen::Vector3d(1234.5, -987.25, 31.0)}) {
      std::vector<Eigen::Vector3d> points;
      for (int i = 0; i < 6; ++i) {
        for (int j = 0; j < 4; ++j) {
          for (int k = 0; k < 3; ++k) {
            points.push_back(origin + tolerance * Eigen::Vector3d(i, j * 1.0, k));
          }
        }
      }
      // Pairs one float ulp either side of the tolerance, along an axis and along a diagonal.
      const float t = static_cast<float>(tolerance);
      for (const float d : {std::nextafter(t, 0.0f), t, std::nextafter(t, 10.0f)}) {
        const Eigen::Vector3d base = origin + Eigen::Vector3d(50, 50, 50);
        points.push_back(base);
        points.push_back(base + Eigen::Vector3d(static_cast<double>(d), 0, 0));
        const double diag = static_cast<double>(d) / std::sqrt(2.0);
        points.push_back(base + Eigen::Vector3d(0, 20, 0));
        points.push_back(base + Eigen::Vector3d(diag, 20 + diag, 0));
      }
      expectSameAsPcl(points, tolerance, scratch);
    }
  }
}

// Around the tolerance at random: each point's distance to the last is the tolerance times
// (1 ± a few 1e-7), in random directions, so chains break or hold on the float rounding.
TEST(EuclideanClusters, ChainsAroundTheToleranceMatchPcl) {
  EuclideanClusterScratch scratch;
  std::mt19937 rng(11);
  std::normal_distribution<double> gauss(0.0, 1.0);
  std::uniform_real_distribution<double> jitter(-4e-7, 4e-7);
  std::size_t splits = 0;
  for (int trial = 0; trial < 60; ++trial) {
    const double tolerance = trial % 3 == 0 ? 1.0 : 0.25 + 0.05 * trial;
    std::vector<Eigen::Vector3d> points;
    Eigen::Vector3d p(gauss(rng) * 100, gauss(rng) * 100, gauss(rng) * 10);
    for (int k = 0; k < 80; ++k) {
      points.push_back(p);
      Eigen::Vector3d dir(gauss(rng), gauss(rng), gauss(rng));
      if (k % 4 == 0) dir = Eigen::Vector3d::Unit(k % 3);  // along an axis
      p += dir.normalized() * tolerance * (1.0 + jitter(rng));
    }
    splits += expectSameAsPcl(points, tolerance, scratch);
  }
  EXPECT_GT(splits, 60u * 2);  // the chains did break somewhere
}

TEST(EuclideanClusters, DuplicatesMatchPcl) {
  EuclideanClusterScratch scratch;
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Eigen::Vector3d> base;
    for (int k = 0; k < 10; ++k) base.emplace_back(u(rng), u(rng), u(rng));
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k < 30; ++k) points.push_back(base[static_cast<std::size_t>(pick(rng))]);
    // Distinct doubles that are one float.
    points.push_back(base[0] + Eigen::Vector3d(1e-12, 0, 0));
    expectSameAsPcl(points, 0.8, scratch);
  }
  // Only duplicates: one cluster of all of them, or none below min_size.
  const std::vector<Eigen::Vector3d> same(7, Eigen::Vector3d(1.5, -2.0, 0.25));
  EXPECT_EQ(expectSameAsPcl(same, 1.0, scratch), 1u);
}

// Near the origin a float squared distance underflows to 0 between distinct points; PCL's
// clustering then skips the lowest-indexed of them as if it were the query point.
TEST(EuclideanClusters, UnderflowingDistancesMatchPcl) {
  EuclideanClusterScratch scratch;
  std::mt19937 rng(5);
  std::uniform_real_distribution<double> tiny(-1e-23, 1e-23);
  for (int trial = 0; trial < 40; ++trial) {
    std::vector<Eigen::Vector3d> points;
    for (int k = 0; k < 12; ++k) points.emplace_back(tiny(rng), tiny(rng), tiny(rng));
    points.emplace_back(0.6, 0.0, 0.0);
    points.emplace_back(1.2, 0.0, 0.0);
    std::shuffle(points.begin(), points.end(), rng);
    expectSameAsPcl(points, 1.0, scratch);
    expectSameAsPcl(points, 1e-22, scratch);
  }
}

TEST(EuclideanClusters, DegenerateTolerancesMatchPcl) {
  EuclideanClusterScratch scratch;
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-5.0, 5.0);
  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 200; ++k) points.emplace_back(u(rng), u(rng), u(rng));
  points.push_back(points[3]);
  // Zero finds no neighbours (every point alone); a negative tolerance searches |tolerance|;
  // a tolerance too small for a float square finds nothing; a huge one joins everything.
  for (const double tolerance : {0.0, -1.0, 1e-30, 1e-20, 1e3, 1e30}) {
    expectSameAsPcl(points, tolerance, scratch);
  }
}

TEST(EuclideanClusters, OrderedByFirstIndexWithAscendingMembers) {
  EuclideanClusterScratch scratch;
  const std::vector<Eigen::Vector3d> points = {{10, 0, 0}, {0, 0, 0},   {10.5, 0, 0},
                                               {0.5, 0, 0}, {20, 0, 0}, {10.2, 0.3, 0}};
  detail::euclideanClusters(points, 1.0, 2, scratch);
  ASSERT_EQ(scratch.clusters(), 2u);
  EXPECT_EQ(std::vector<int>(scratch.cluster(0).begin(), scratch.cluster(0).end()),
            (std::vector<int>{0, 2, 5}));
  EXPECT_EQ(std::vector<int>(scratch.cluster(1).begin(), scratch.cluster(1).end()),
            (std::vector<int>{1, 3}));
}

}  // namespace
}  // namespace topex
