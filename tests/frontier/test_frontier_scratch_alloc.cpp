// The scratch-taking extractFrontierPoints gives the plain function's points, bit for bit and in
// the same order (DER clustering depends on the order), and once its scratch has held a scan
// this large it allocates nothing (STYLE.md rule 7: the DER stage thread calls it every scan).

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "der_scenes.hpp"
#include "topex/frontier/frontier_points.hpp"
#include "topex_rt/alloc_counter.hpp"

namespace topex {
namespace {

using test::box;

// A scan-like cloud: returns on a few walls with noise, clustered so that voxels hold many
// points (the order within a voxel sets its centroid's float sum), some non-finite, some far.
std::vector<Eigen::Vector3d> scanCloud(std::size_t n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-12.0, 12.0);
  std::normal_distribution<double> noise(0.0, 0.05);
  std::vector<Eigen::Vector3d> out;
  out.reserve(n);
  for (std::size_t k = 0; k < n; ++k) {
    const double a = u(rng);
    const double b = u(rng) * 0.3;
    switch (k % 5) {
      case 0: out.emplace_back(8.0 + noise(rng), a, b); break;
      case 1: out.emplace_back(a, -7.5 + noise(rng), b); break;
      case 2: out.emplace_back(a, b * 2.0, -2.0 + noise(rng)); break;
      case 3: out.emplace_back(u(rng), u(rng), u(rng)); break;
      default: out.emplace_back(a * 3.0, 30.0, b); break;  // beyond ζ_detect
    }
  }
  for (std::size_t k = 7; k < n; k += 997) {
    out[k].y() = std::numeric_limits<double>::quiet_NaN();
  }
  return out;
}

void expectSamePoints(const std::vector<Eigen::Vector3d>& expected,
                      const std::vector<Eigen::Vector3d>& got) {
  ASSERT_EQ(got.size(), expected.size());
  for (std::size_t k = 0; k < got.size(); ++k) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(got[k][a], expected[k][a]) << "point " << k << " axis " << a;
    }
  }
}

PolyhedronSet someCoverage() {
  PolyhedronSet coverage;
  coverage.add(box({-3, -3, -1.5}, {3, 3, 1.5}));
  coverage.add(box({4, -6, -1}, {7, -1, 1}));
  return coverage;
}

TEST(FrontierScratch, GivesThePlainFunctionsPointsInTheSameOrder) {
  const PolyhedronSet coverage = someCoverage();
  const Eigen::Vector3d origin(0.3, -0.2, 0.1);
  FrontierScratch scratch;
  std::vector<Eigen::Vector3d> out;
  // Small scans take the voxel grid's comparison sort, large ones its radix sort; a tiny leaf
  // overflows the voxel index (PCL then returns the points unfiltered); leaf 0 does not
  // down-sample.
  for (const std::size_t n : {0u, 1u, 600u, 5000u, 30000u, 120000u}) {
    for (const double leaf : {0.5, 0.2, 1.3, 1e-6, 0.0}) {
      for (const unsigned seed : {1u, 2u}) {
        SCOPED_TRACE(testing::Message() << "n " << n << " leaf " << leaf << " seed " << seed);
        const std::vector<Eigen::Vector3d> scan = scanCloud(n, seed);
        FrontierParams params;
        params.downsample_leaf = leaf;
        const std::vector<Eigen::Vector3d> plain =
            extractFrontierPoints(scan, origin, coverage, params);
        extractFrontierPoints(scan, origin, coverage, params, scratch, out);
        expectSamePoints(plain, out);
        // No coverage: every down-sampled point, the order of the whole voxel grid output.
        const PolyhedronSet none;
        extractFrontierPoints(scan, origin, none, params, scratch, out);
        expectSamePoints(extractFrontierPoints(scan, origin, none, params), out);
      }
    }
  }
}

TEST(FrontierScratch, SecondScanAllocatesNothing) {
  const PolyhedronSet coverage = someCoverage();
  const Eigen::Vector3d origin = Eigen::Vector3d::Zero();
  const FrontierParams params;
  const std::vector<Eigen::Vector3d> first = scanCloud(40000, 3);
  const std::vector<Eigen::Vector3d> second = scanCloud(40000, 4);
  const std::vector<Eigen::Vector3d> expected =
      extractFrontierPoints(second, origin, coverage, params);

  FrontierScratch scratch;
  std::vector<Eigen::Vector3d> out;
  extractFrontierPoints(first, origin, coverage, params, scratch, out);  // grows the scratch
  out.reserve(expected.size() * 2);
  {
    const rt::alloc_counter::Scope scope;
    extractFrontierPoints(second, origin, coverage, params, scratch, out);
    EXPECT_EQ(scope.allocations(), 0u);
  }
  expectSamePoints(expected, out);
  EXPECT_GT(out.size(), 100u);

  // Reserved up front instead of grown: the first scan allocates nothing either.
  FrontierScratch reserved;
  reserved.reserve(second.size());
  {
    const rt::alloc_counter::Scope scope;
    extractFrontierPoints(second, origin, coverage, params, reserved, out);
    EXPECT_EQ(scope.allocations(), 0u);
  }
  expectSamePoints(expected, out);
}

}  // namespace
}  // namespace topex
