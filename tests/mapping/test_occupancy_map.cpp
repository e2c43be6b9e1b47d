#include "topex/mapping/occupancy_map.hpp"

#include "synthetic_world.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <map>
#include <random>
#include <tuple>

namespace topex {
namespace {

using test::Box;
using test::SyntheticWorld;
using Eigen::Vector3d;

// 6 m × 6 m × 3 m room, walls on the 0.2 m grid.
SyntheticWorld boxRoom() { return {{Vector3d(-3, -3, -1.4), Vector3d(3, 3, 1.6)}, {}, true}; }

OccupancyMap scannedRoom(const SyntheticWorld& world, const MapParams& params = {}) {
  OccupancyMap map(params);
  const auto dirs = test::sphereDirections(20000);
  for (const Vector3d& o : {Vector3d(0.05, 0.05, 0.05), Vector3d(-1.5, -1.5, 0.5),
                            Vector3d(1.5, 1.5, -0.5), Vector3d(1.5, -1.5, 0.5),
                            Vector3d(-1.5, 1.5, -0.5)}) {
    const auto pts = world.scan(o, dirs);
    map.insertScan(pts, o);
  }
  return map;
}

// Every leaf expanded to full depth: key → log-odds.
std::map<std::tuple<int, int, int>, float> leafCells(const octomap::OcTree& tree) {
  octomap::OcTree copy(tree);
  copy.expand();
  std::map<std::tuple<int, int, int>, float> cells;
  for (auto it = copy.begin_leafs(); it != copy.end_leafs(); ++it) {
    const octomap::OcTreeKey k = it.getKey();
    cells[{k[0], k[1], k[2]}] = it->getLogOdds();
  }
  return cells;
}

std::vector<Vector3d> occupiedCentres(const octomap::OcTree& tree) {
  std::vector<Vector3d> out;
  for (auto it = tree.begin_leafs(); it != tree.end_leafs(); ++it) {
    if (tree.isNodeOccupied(*it)) out.emplace_back(it.getX(), it.getY(), it.getZ());
  }
  return out;
}

octomap::Pointcloud toCloud(const std::vector<Vector3d>& pts) {
  octomap::Pointcloud cloud;
  for (const Vector3d& p : pts) {
    cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                    static_cast<float>(p.z()));
  }
  return cloud;
}

TEST(OccupancyMap, RayCellsFreeAndEndOccupied) {
  OccupancyMap map;
  const Vector3d o(0.1, 0.1, 0.1);
  const std::vector<Vector3d> pts = {Vector3d(3.1, 0.1, 0.1)};
  map.insertScan(pts, o);
  for (double x = 0.1; x < 2.95; x += 0.2) EXPECT_TRUE(map.isFree({x, 0.1, 0.1})) << x;
  EXPECT_TRUE(map.isOccupied(pts[0]));
  EXPECT_TRUE(map.isUnknown({3.3, 0.1, 0.1}));
  EXPECT_TRUE(map.isUnknown({1.1, 0.5, 0.1}));
  EXPECT_EQ(occupiedCentres(map.octree()).size(), 1u);
}

TEST(OccupancyMap, PointBeyondDetectionRangeIsCutAndLeavesNoHit) {
  MapParams params;
  params.detection_range = 5.0;
  OccupancyMap map(params);
  const std::vector<Vector3d> pts = {Vector3d(10.1, 0.1, 0.1)};
  map.insertScan(pts, Vector3d(0.1, 0.1, 0.1));
  EXPECT_TRUE(occupiedCentres(map.octree()).empty());
  EXPECT_TRUE(map.isFree({4.7, 0.1, 0.1}));
  EXPECT_TRUE(map.isUnknown({5.5, 0.1, 0.1}));
  EXPECT_TRUE(map.isUnknown(pts[0]));
}

TEST(OccupancyMap, NonFinitePointsAreIgnored) {
  const double nan = std::numeric_limits<double>::quiet_NaN();
  const double inf = std::numeric_limits<double>::infinity();
  const Vector3d o(0.1, 0.1, 0.1);
  OccupancyMap clean, dirty;
  const std::vector<Vector3d> good = {Vector3d(2.1, 1.1, 0.1)};
  const std::vector<Vector3d> bad = {Vector3d(nan, 0, 0), good[0], Vector3d(1, inf, 0),
                                     Vector3d(0, 0, -inf)};
  clean.insertScan(good, o);
  dirty.insertScan(bad, o);
  EXPECT_EQ(leafCells(clean.octree()), leafCells(dirty.octree()));
  EXPECT_TRUE(dirty.isOccupied(good[0]));
}

// The batched insertion must give exactly what OctoMap's own insertPointCloud (discretised,
// non-lazy) gives, also on a second scan that updates and expands pruned nodes.
TEST(OccupancyMap, AgreesWithOctomapInsertPointCloud) {
  MapParams params;
  params.detection_range = 4.0;  // so part of the room is cut at range
  SyntheticWorld world = boxRoom();
  world.solids.push_back({Vector3d(0.6, -0.4, -1.4), Vector3d(1.0, 0.4, 0.2)});
  const auto dirs = test::sphereDirections(8000);
  OccupancyMap map(params);
  octomap::OcTree ref(params.resolution);
  ref.setProbHit(params.prob_hit);
  ref.setProbMiss(params.prob_miss);
  ref.setClampingThresMin(params.clamp_min);
  ref.setClampingThresMax(params.clamp_max);
  ref.setOccupancyThres(params.occupancy_threshold);
  for (const Vector3d& o : {Vector3d(-0.9, 0.33, 0.1), Vector3d(2.2, 2.0, -0.3),
                            Vector3d(-0.9, 0.33, 0.1)}) {
    const auto pts = world.scan(o, dirs);
    map.insertScan(pts, o);
    ref.insertPointCloud(toCloud(pts), octomap::point3d(o.x(), o.y(), o.z()),
                         params.detection_range, false, true);
  }
  const auto ours = leafCells(map.octree());
  const auto theirs = leafCells(ref);
  ASSERT_EQ(ours.size(), theirs.size());
  std::size_t occupied = 0;
  for (const auto& [key, value] : theirs) {
    const auto it = ours.find(key);
    ASSERT_NE(it, ours.end());
    EXPECT_FLOAT_EQ(it->second, value);
    occupied += value >= ref.getOccupancyThresLog();
  }
  EXPECT_GT(occupied, 500u);
  EXPECT_EQ(occupiedCentres(map.octree()).size() > 0, true);
}

// insertScan casts one ray per end cell however often and in whatever order the scan lists its
// points (a bitmap near the sensor, a sort beyond it): a shuffled scan with every point twice,
// and points far past the scratch grid around the sensor, give OctoMap's map exactly.
TEST(OccupancyMap, AgreesWithOctomapForRepeatedShuffledAndFarPoints) {
  MapParams params;
  params.detection_range = 5.0;
  SyntheticWorld world = boxRoom();
  world.solids.push_back({Vector3d(-0.6, 0.8, -1.4), Vector3d(0.2, 1.4, 0.6)});
  const auto dirs = test::sphereDirections(6000);
  std::mt19937 rng(7);
  OccupancyMap map(params);
  octomap::OcTree ref(params.resolution);
  ref.setProbHit(params.prob_hit);
  ref.setProbMiss(params.prob_miss);
  ref.setClampingThresMin(params.clamp_min);
  ref.setClampingThresMax(params.clamp_max);
  ref.setOccupancyThres(params.occupancy_threshold);
  for (const Vector3d& o : {Vector3d(0.13, -0.41, 0.07), Vector3d(-2.1, 1.9, 0.9)}) {
    std::vector<Vector3d> pts = world.scan(o, dirs);
    for (std::size_t i = 0; i < dirs.size(); i += 3) pts.push_back(o + 80.0 * dirs[i]);  // far
    const std::size_t n = pts.size();
    for (std::size_t i = 0; i < n; ++i) pts.push_back(pts[i]);
    std::shuffle(pts.begin(), pts.end(), rng);
    map.insertScan(pts, o);
    ref.insertPointCloud(toCloud(pts), octomap::point3d(o.x(), o.y(), o.z()),
                         params.detection_range, false, true);
  }
  const auto ours = leafCells(map.octree());
  EXPECT_EQ(ours, leafCells(ref));
  EXPECT_GT(occupiedCentres(map.octree()).size(), 300u);
}

// Inner nodes must hold the max of their children (OctoMap's invariant), which lazy insertion
// alone breaks; isSphereClear relies on it.
TEST(OccupancyMap, InnerNodesHoldMaxChildOccupancy) {
  OccupancyMap map = scannedRoom(boxRoom());
  octomap::OcTree fixed(map.octree());
  fixed.updateInnerOccupancy();
  std::size_t inner = 0;
  auto a = map.octree().begin_tree(), b = fixed.begin_tree();
  for (; a != map.octree().end_tree() && b != fixed.end_tree(); ++a, ++b) {
    ASSERT_EQ(a.getKey(), b.getKey());
    ASSERT_EQ(a.getDepth(), b.getDepth());
    EXPECT_FLOAT_EQ(a->getLogOdds(), b->getLogOdds());
    inner += !a.isLeaf();
  }
  EXPECT_GT(inner, 100u);
  // Touched subtrees are pruned as OctoMap's non-lazy insertion would.
  octomap::OcTree pruned(map.octree());
  pruned.prune();
  EXPECT_EQ(pruned.size(), map.octree().size());
}

TEST(OccupancyMap, CastRayHitUnknownAndMaxRange) {
  const OccupancyMap room = scannedRoom(boxRoom());
  const Vector3d c(0.05, 0.05, 0.05);
  const RayResult hit = room.castRay(c, Vector3d::UnitX(), 10.0);
  EXPECT_EQ(hit.outcome, RayOutcome::Hit);
  EXPECT_NEAR(hit.distance, 3.0 - 0.05, 0.2);
  EXPECT_TRUE(room.isOccupied(hit.end));
  const RayResult down = room.castRay(c, -Vector3d::UnitZ(), 10.0);
  EXPECT_EQ(down.outcome, RayOutcome::Hit);
  EXPECT_NEAR(down.distance, 1.45, 0.2);
  const RayResult short_ray = room.castRay(c, Vector3d(1, 1, 0).normalized(), 2.0);
  EXPECT_EQ(short_ray.outcome, RayOutcome::MaxRange);
  EXPECT_NEAR(short_ray.distance, 2.0, 1e-9);
  EXPECT_TRUE(short_ray.end.isApprox(c + 2.0 * Vector3d(1, 1, 0).normalized()));

  // A large room seen with a 3 m detection range: beyond it the map is unknown.
  MapParams params;
  params.detection_range = 3.0;
  OccupancyMap partial(params);
  const SyntheticWorld big{{Vector3d(-20, -20, -5), Vector3d(20, 20, 5)}, {}, true};
  const auto pts = big.scan(c, test::sphereDirections(20000));
  partial.insertScan(pts, c);
  const RayResult unknown = partial.castRay(c, Vector3d(1, 0.3, 0.1).normalized(), 10.0);
  EXPECT_EQ(unknown.outcome, RayOutcome::Unknown);
  EXPECT_NEAR(unknown.distance, 3.0, 0.25);
  EXPECT_TRUE(partial.isFree(c + (unknown.distance - 0.05) * Vector3d(1, 0.3, 0.1).normalized()));
  // Starting in unknown space stops at once.
  EXPECT_EQ(partial.castRay({8, 0, 0}, Vector3d::UnitX(), 5.0).outcome, RayOutcome::Unknown);
  EXPECT_NEAR(partial.castRay({8, 0, 0}, Vector3d::UnitX(), 5.0).distance, 0.0, 1e-9);
}

TEST(OccupancyMap, SegmentFree) {
  SyntheticWorld world = boxRoom();
  world.solids.push_back({Vector3d(-0.2, -3, -1.4), Vector3d(0.2, 0.0, 1.6)});  // half wall
  const OccupancyMap map = scannedRoom(world);
  EXPECT_TRUE(map.isSegmentFree({-2, 1.5, 0}, {2, 1.5, 0}, false));
  EXPECT_FALSE(map.isSegmentFree({-2, -1.5, 0}, {2, -1.5, 0}, true));
  EXPECT_FALSE(map.isSegmentFree({0, 0, 0}, {0, 5, 0}, true));  // through the outer wall
}

TEST(OccupancyMap, SphereClear) {
  const OccupancyMap room = scannedRoom(boxRoom());
  EXPECT_TRUE(room.isSphereClear({0, 0, 0}, 0.5, false));
  EXPECT_TRUE(room.isSphereClear({0, 0, 0}, 1.2, false));
  EXPECT_FALSE(room.isSphereClear({2.6, 0, 0}, 0.5, true));   // 0.4 m from the wall
  EXPECT_FALSE(room.isSphereClear({0, 0, 1.3}, 0.5, true));   // 0.3 m below the ceiling
  EXPECT_TRUE(room.isSphereClear({2.2, 0, 0}, 0.5, false));   // 0.8 m from the wall
  EXPECT_TRUE(room.isSphereClear({30, 0, 0}, 0.5, true));     // unknown space
  EXPECT_FALSE(room.isSphereClear({30, 0, 0}, 0.5, false));
}

// The tree-descent query must equal a brute-force check of every cell the sphere touches.
TEST(OccupancyMap, SphereClearMatchesBruteForce) {
  SyntheticWorld world = boxRoom();
  world.solids.push_back({Vector3d(-1.0, -1.0, -1.4), Vector3d(-0.4, 0.2, 0.4)});
  MapParams params;
  params.detection_range = 3.5;  // leaves unknown corners
  OccupancyMap map(params);
  const auto dirs = test::sphereDirections(6000);
  for (const Vector3d& o : {Vector3d(0.5, 0.5, 0.1), Vector3d(-2.0, 1.8, 0.5)}) {
    map.insertScan(world.scan(o, dirs), o);
  }
  const double res = map.resolution();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> ux(-3.5, 3.5), uz(-1.8, 2.0), ur(0.1, 0.9);
  int differing_flags = 0;
  for (int n = 0; n < 400; ++n) {
    const Vector3d c(ux(rng), ux(rng), uz(rng));
    const double r = ur(rng);
    bool clear_free = true, clear_strict = true;
    const Eigen::Vector3i lo = (c.array() - r).unaryExpr([&](double v) {
      return std::floor(v / res); }).cast<int>();
    const Eigen::Vector3i hi = (c.array() + r).unaryExpr([&](double v) {
      return std::floor(v / res); }).cast<int>();
    for (int i = lo.x(); i <= hi.x(); ++i)
      for (int j = lo.y(); j <= hi.y(); ++j)
        for (int k = lo.z(); k <= hi.z(); ++k) {
          const Eigen::Array3d cell_lo(i * res, j * res, k * res);
          const Eigen::Array3d d =
              (cell_lo - c.array()).max(0.0).max(c.array() - (cell_lo + res));
          if (d.matrix().squaredNorm() > r * r) continue;
          const CellState s = map.state((cell_lo + 0.5 * res).matrix());
          if (s == CellState::Occupied) clear_free = clear_strict = false;
          if (s == CellState::Unknown) clear_strict = false;
        }
    EXPECT_EQ(map.isSphereClear(c, r, true), clear_free) << c.transpose() << " r " << r;
    EXPECT_EQ(map.isSphereClear(c, r, false), clear_strict) << c.transpose() << " r " << r;
    differing_flags += clear_free != clear_strict;
  }
  EXPECT_GT(differing_flags, 10);
}

TEST(OccupancyMap, FreeVolumeOfScannedRoom) {
  const OccupancyMap room = scannedRoom(boxRoom());
  const double analytic = 6.0 * 6.0 * 3.0;
  EXPECT_NEAR(room.freeVolume(), analytic, 0.02 * analytic);
  EXPECT_EQ(OccupancyMap().freeVolume(), 0.0);
}

TEST(OccupancyMap, WriteBinaryRoundTrips) {
  const OccupancyMap room = scannedRoom(boxRoom());
  const std::string path =
      (std::filesystem::temp_directory_path() / "topex_test_map.bt").string();
  ASSERT_TRUE(room.writeBinary(path));
  octomap::OcTree back(0.1);
  ASSERT_TRUE(back.readBinary(path));
  EXPECT_EQ(back.getNumLeafNodes(), room.octree().getNumLeafNodes());
  EXPECT_DOUBLE_EQ(back.getResolution(), room.resolution());
  EXPECT_EQ(occupiedCentres(back).size(), occupiedCentres(room.octree()).size());
  std::filesystem::remove(path);
  EXPECT_FALSE(room.writeBinary("/nonexistent-dir/x.bt"));
}

TEST(OccupancyMap, MoveKeepsTheMap) {
  OccupancyMap room = scannedRoom(boxRoom());
  OccupancyMap moved(std::move(room));
  EXPECT_TRUE(moved.isFree({0, 0, 0}));
  OccupancyMap assigned;
  assigned = std::move(moved);
  EXPECT_TRUE(assigned.isOccupied({3.1, 0.1, 0.1}));
  static_assert(std::is_nothrow_move_constructible_v<OccupancyMap>);
  static_assert(std::is_nothrow_move_assignable_v<OccupancyMap>);
}

// VLP-16-like scans (16 rings × 360, ±15°) flown along a 4 m-radius tunnel at 0.75 m/s, 10 Hz;
// compared with OctoMap's own insertion on the same scans.
TEST(OccupancyMapBench, TunnelScanInsertion) {
  std::vector<Vector3d> dirs;
  for (int ring = 0; ring < 16; ++ring) {
    const double el = (-15.0 + 2.0 * ring) * std::numbers::pi / 180.0;
    for (int az = 0; az < 360; ++az) {
      const double a = az * std::numbers::pi / 180.0;
      dirs.emplace_back(std::cos(el) * std::cos(a), std::cos(el) * std::sin(a), std::sin(el));
    }
  }
  auto tunnelScan = [&](const Vector3d& o) {  // tunnel axis along x through (·, 0, 0)
    std::vector<Vector3d> pts;
    for (const Vector3d& d : dirs) {
      const double a = d.y() * d.y() + d.z() * d.z();
      const double b = 2 * (o.y() * d.y() + o.z() * d.z());
      const double c = o.y() * o.y() + o.z() * o.z() - 16.0;
      const double t = (-b + std::sqrt(b * b - 4 * a * c)) / (2 * a);
      pts.push_back(o + (a > 1e-12 ? std::min(t, 1000.0) : 1000.0) * d);
    }
    return pts;
  };
  const MapParams params;
  OccupancyMap map(params);
  octomap::OcTree ref(params.resolution);
  constexpr int kScans = 40;
  double ours_ms = 0.0, ref_ms = 0.0;
  for (int i = 0; i < kScans; ++i) {
    const Vector3d o(0.075 * i, 0.3, -0.2);
    const auto pts = tunnelScan(o);
    ASSERT_EQ(pts.size(), 5760u);
    auto t0 = std::chrono::steady_clock::now();
    map.insertScan(pts, o);
    auto t1 = std::chrono::steady_clock::now();
    ref.insertPointCloud(toCloud(pts), octomap::point3d(o.x(), o.y(), o.z()),
                         params.detection_range, false, true);
    auto t2 = std::chrono::steady_clock::now();
    ours_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    ref_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  std::printf("[bench] 5760-point tunnel scan: insertScan %.2f ms, "
              "OcTree::insertPointCloud(discretize) %.2f ms per scan (%zu nodes)\n",
              ours_ms / kScans, ref_ms / kScans, map.octree().size());
  EXPECT_EQ(occupiedCentres(map.octree()).size() > 1000, true);
}

}  // namespace
}  // namespace topex
