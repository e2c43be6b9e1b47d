// The scratch-taking extractFrontierPoints gives the plain function's points, bit for bit and in
// the same order (DER clustering depends on the order), and once its scratch has held a scan
// this large it allocates nothing (STYLE.md rule 7: the DER stage thread calls it every scan).
// The same for the period's DerSet::update (Alg. 1) and the hulls it builds.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <vector>

#include "der_scenes.hpp"
#include "topex/frontier/der_set.hpp"
#include "topex/frontier/frontier_points.hpp"
#include "topex/geometry/convex_polyhedron.hpp"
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

void expectSameHull(const ConvexPolyhedron& expected, const ConvexPolyhedron& got) {
  ASSERT_EQ(got.vertices().size(), expected.vertices().size());
  for (std::size_t k = 0; k < got.vertices().size(); ++k) {
    ASSERT_EQ(got.vertices()[k], expected.vertices()[k]) << "vertex " << k;
  }
  ASSERT_EQ(got.triangles(), expected.triangles());
  ASSERT_EQ(got.planes().size(), expected.planes().size());
  for (std::size_t k = 0; k < got.planes().size(); ++k) {
    ASSERT_EQ(got.planes()[k].normal, expected.planes()[k].normal) << "plane " << k;
    ASSERT_EQ(got.planes()[k].offset, expected.planes()[k].offset) << "plane " << k;
  }
  ASSERT_EQ(got.centroid(), expected.centroid());
  ASSERT_EQ(got.volume(), expected.volume());
  ASSERT_EQ(got.boundingRadius(), expected.boundingRadius());
  ASSERT_EQ(got.boundingBox().min(), expected.boundingBox().min());
  ASSERT_EQ(got.boundingBox().max(), expected.boundingBox().max());
}

void expectSameRegions(const DerSet& expected, const DerSet& got) {
  ASSERT_EQ(got.nextId(), expected.nextId());
  ASSERT_EQ(got.regions().size(), expected.regions().size());
  for (const auto& [id, region] : expected.regions()) {
    SCOPED_TRACE(testing::Message() << "region " << id);
    const Der* other = got.find(id);
    ASSERT_NE(other, nullptr);
    expectSamePoints(region.points, other->points);
    expectSameHull(region.polyhedron, other->polyhedron);
  }
}

TEST(HullScratch, GivesThePlainHullAndAllocatesNothingOnceGrown) {
  HullScratch scratch;
  ConvexPolyhedron hull;
  std::mt19937 rng(17);
  std::uniform_real_distribution<double> u(-4.0, 4.0);
  for (const std::size_t n : {3u, 4u, 30u, 500u, 12u, 2000u, 8u}) {
    std::vector<Eigen::Vector3d> points;
    for (std::size_t k = 0; k < n; ++k) points.emplace_back(u(rng), u(rng), u(rng));
    const auto plain = ConvexPolyhedron::fromPoints(points);
    ASSERT_EQ(ConvexPolyhedron::fromPoints(points, scratch, hull), plain.has_value());
    if (plain) expectSameHull(*plain, hull);
  }
  // Flat input (a joggled thin hull) and a box, into a polyhedron that held a larger hull.
  std::vector<Eigen::Vector3d> flat;
  for (int k = 0; k < 20; ++k) flat.emplace_back(u(rng), u(rng), 1.0);
  ASSERT_TRUE(ConvexPolyhedron::fromPoints(flat, scratch, hull));
  expectSameHull(*ConvexPolyhedron::fromPoints(flat), hull);
  const ConvexPolyhedron cube = box({0, 0, 0}, {1, 2, 3});
  ASSERT_TRUE(ConvexPolyhedron::fromPoints(cube.vertices(), scratch, hull));
  expectSameHull(*ConvexPolyhedron::fromPoints(cube.vertices()), hull);

  std::vector<Eigen::Vector3d> points;
  for (int k = 0; k < 400; ++k) points.emplace_back(u(rng), u(rng), u(rng));
  const rt::alloc_counter::Scope scope;
  ASSERT_TRUE(ConvexPolyhedron::fromPoints(points, scratch, hull));
  EXPECT_EQ(scope.allocations(), 0u);  // operator new and malloc both
}

// A frontier that is re-observed every period: blobs of scan-like points around the regions,
// with a little noise so each period's points differ (but stay in the same 0.5 m voxels, so a
// region keeps its number of points), and a speck too small to be a cluster.
std::vector<Eigen::Vector3d> periodFrontier(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> noise(0.0, 0.02);
  std::vector<Eigen::Vector3d> out;
  for (const Eigen::Vector3d& c : {test::kG1, test::kG2, test::kG3, test::kG4}) {
    for (const Eigen::Vector3d& p : test::blob(c)) {
      out.push_back(p + Eigen::Vector3d::Constant(0.25) +
                    Eigen::Vector3d(noise(rng), noise(rng), noise(rng)));
    }
  }
  out.emplace_back(30.0, 0.0, 0.0);
  out.emplace_back(30.2, 0.0, 0.0);
  out.emplace_back(std::numeric_limits<double>::quiet_NaN(), 0.0, 0.0);
  return out;
}

TEST(DerScratch, GivesThePlainUpdatesRegions) {
  const OccupancyMap map = test::mapWithWall(test::kWallX);
  const PolyhedronSet coverage = test::coverageBetweenG1AndG4();
  DerSet plain;
  DerSet scratched;
  DerScratch scratch;
  std::vector<int> touched;
  // New regions, merges by visibility and by contiguity, one region absorbing another.
  const std::vector<std::vector<Eigen::Vector3d>> periods = {
      test::blob(test::kG3), test::blob(test::kG1), test::blob(test::kG2), periodFrontier(1),
      periodFrontier(2),
      test::concat({test::rod(2.0, 8.0, 2.0, 2.0), test::blob({2.0, 10.0, 2.0})}),
      periodFrontier(3), {}};
  for (std::size_t k = 0; k < periods.size(); ++k) {
    SCOPED_TRACE(testing::Message() << "period " << k);
    const std::vector<int> expected = plain.update(periods[k], map, coverage);
    scratched.update(periods[k], map, coverage, scratch, touched);
    EXPECT_EQ(touched, expected);
    expectSameRegions(plain, scratched);
  }
}

TEST(DerScratch, SteadyPeriodAllocatesNothing) {
  const OccupancyMap map = test::mapWithWall(test::kWallX);
  const PolyhedronSet coverage = test::coverageBetweenG1AndG4();
  DerSet ders;
  DerScratch scratch;
  std::vector<int> touched;
  // The regions form, then each period's re-observation merges into them (contiguous).
  for (unsigned seed = 1; seed <= 3; ++seed) {
    ders.update(periodFrontier(seed), map, coverage, scratch, touched);
  }
  const std::size_t regions = ders.regions().size();
  ASSERT_GE(regions, 3u);
  DerSet plain = ders;
  for (unsigned seed = 4; seed <= 6; ++seed) {
    const std::vector<Eigen::Vector3d> frontier = periodFrontier(seed);
    const std::vector<int> expected = plain.update(frontier, map, coverage);
    const rt::alloc_counter::Scope scope;
    ders.update(frontier, map, coverage, scratch, touched);
    EXPECT_EQ(scope.allocations(), 0u) << "period " << seed;
    EXPECT_EQ(touched, expected);
  }
  EXPECT_EQ(ders.regions().size(), regions);
  expectSameRegions(plain, ders);
}

TEST(DerSetAssign, ASnapshotOfTheSameRegionsIsRefreshedWithoutAllocating) {
  const OccupancyMap map = test::mapWithWall(test::kWallX);
  const PolyhedronSet coverage = test::coverageBetweenG1AndG4();
  DerSet live;
  DerScratch scratch;
  std::vector<int> touched;
  for (unsigned seed = 1; seed <= 3; ++seed) {
    live.update(periodFrontier(seed), map, coverage, scratch, touched);
  }
  DerSet snapshot;
  snapshot.assign(live);  // new regions: allocates
  expectSameRegions(live, snapshot);
  EXPECT_EQ(snapshot.nextId(), live.nextId());
  // Periods of re-observation change the regions' points, not their ids.
  for (unsigned seed = 4; seed <= 6; ++seed) {
    live.update(periodFrontier(seed), map, coverage, scratch, touched);
    snapshot.assign(live);  // the vectors grow to this period's sizes
    live.update(periodFrontier(seed), map, coverage, scratch, touched);
    const rt::alloc_counter::Scope scope;
    snapshot.assign(live);
    EXPECT_EQ(scope.allocations(), 0u) << "period " << seed;
    expectSameRegions(live, snapshot);
  }
  // A region gone from the live set goes from the snapshot too.
  const int gone = live.regions().begin()->first;
  live.restore([&] {
    std::vector<Der> kept;
    for (const auto& [id, region] : live.regions()) {
      if (id != gone) kept.push_back(region);
    }
    return kept;
  }(), live.nextId());
  snapshot.assign(live);
  EXPECT_EQ(snapshot.find(gone), nullptr);
  expectSameRegions(live, snapshot);
}

}  // namespace
}  // namespace topex
