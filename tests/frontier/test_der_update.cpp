// Algorithm 1 beyond the figure: clustering, re-observation, determinism, and pruning regions
// against a new coverage polyhedron.
#include "der_scenes.hpp"

#include <optional>

namespace topex::test {
namespace {

DerParams noMerging() {
  DerParams params;
  params.merge_search_radius = 0.1;  // clusters stay their own regions: tests clustering alone
  return params;
}

TEST(DerClustering, SplitsBlobsFartherApartThanTheTolerance) {
  const OccupancyMap map;
  DerSet ders(noMerging());
  // Gap of 1.5 m between the blobs' nearest points, tolerance 1.0 m.
  ders.update(concat({blob({0.0, 0.0, 0.0}), blob({2.5, 0.0, 0.0})}), map, PolyhedronSet{});
  ASSERT_EQ(ders.regions().size(), 2u);
  for (const auto& [id, region] : ders.regions()) {
    EXPECT_EQ(region.points.size(), 27u);
  }
  EXPECT_NE(regionAt(ders, {0.0, 0.0, 0.0}), regionAt(ders, {2.5, 0.0, 0.0}));

  // A larger tolerance bridges the same gap.
  DerParams wide = noMerging();
  wide.cluster_tolerance = 2.0;
  DerSet bridged(wide);
  bridged.update(concat({blob({0.0, 0.0, 0.0}), blob({2.5, 0.0, 0.0})}), map, PolyhedronSet{});
  EXPECT_EQ(bridged.regions().size(), 1u);
}

TEST(DerClustering, KeepsContiguousPointsTogetherAndDropsSmallClusters) {
  const OccupancyMap map;
  DerSet ders(noMerging());
  const auto long_rod = rod(0.0, 6.0, 0.0, 0.0);  // 13 × 9 points, 6 m long
  const auto near_pair = concat({blob({0.0, 5.0, 0.0}), blob({1.9, 5.0, 0.0})});  // 0.9 m gap
  const std::vector<Eigen::Vector3d> speck = {{20, 0, 0}, {20.3, 0, 0}, {20, 0.3, 0}};
  ders.update(concat({long_rod, near_pair, speck}), map, PolyhedronSet{});

  ASSERT_EQ(ders.regions().size(), 2u);
  const int rod_id = regionAt(ders, {3.0, 0.0, 0.0});
  const int pair_id = regionAt(ders, {0.0, 5.0, 0.0});
  ASSERT_NE(rod_id, -1);
  ASSERT_NE(pair_id, -1);
  EXPECT_NE(rod_id, pair_id);
  EXPECT_EQ(ders.find(rod_id)->points.size(), long_rod.size());
  EXPECT_EQ(ders.find(pair_id)->points.size(), near_pair.size());
  EXPECT_EQ(regionAt(ders, {20.0, 0.0, 0.0}), -1);  // fewer than min_cluster_size points
}

TEST(DerUpdate, ReobservedRegionMergesIntoTheExistingOne) {
  const OccupancyMap map = mapWithWall(kWallX);
  const PolyhedronSet coverage = coverageBetweenG1AndG4();
  DerSet ders;
  EXPECT_EQ(ders.update(blob(kG3), map, coverage), (std::vector<int>{0}));
  EXPECT_EQ(ders.update(blob(kG1), map, coverage), (std::vector<int>{1}));
  // g2 arrives in a later scan, as far from g3's region as from g1's; g3's (lower id) is tried
  // first, is behind the wall, and g2 joins g1's region with its id kept.
  EXPECT_EQ(ders.update(blob(kG2), map, coverage), (std::vector<int>{1}));
  ASSERT_EQ(ders.regions().size(), 2u);
  expectRegionIsExactly(ders, 0, {kG3});
  expectRegionIsExactly(ders, 1, {kG1, kG2});
  // The same points seen again change nothing in the region count and stay down-sampled.
  EXPECT_EQ(ders.update(blob(kG2), map, coverage), (std::vector<int>{1}));
  EXPECT_EQ(ders.regions().size(), 2u);
  EXPECT_EQ(ders.find(1)->points.size(), 54u);
  EXPECT_EQ(ders.find(7), nullptr);
}

TEST(DerUpdate, IsDeterministic) {
  const OccupancyMap map = mapWithWall(kWallX);
  const PolyhedronSet coverage = coverageBetweenG1AndG4();
  DerSet a;
  DerSet b;
  const auto frontier = fig3Frontier();
  EXPECT_EQ(a.update(frontier, map, coverage), b.update(frontier, map, coverage));
  EXPECT_EQ(a.update(blob(kG2 + Eigen::Vector3d(0.2, 0.1, 0.0)), map, coverage),
            b.update(blob(kG2 + Eigen::Vector3d(0.2, 0.1, 0.0)), map, coverage));
  ASSERT_EQ(a.regions().size(), b.regions().size());
  for (const auto& [id, region] : a.regions()) {
    const Der* other = b.find(id);
    ASSERT_NE(other, nullptr);
    EXPECT_EQ(region.points, other->points);
    EXPECT_EQ(region.polyhedron.vertices().size(), other->polyhedron.vertices().size());
    EXPECT_LT((region.polyhedron.centroid() - other->polyhedron.centroid()).norm(), 1e-9);
  }
}

// A hovering vehicle gives a small region the same frontier points every period. A region a
// voxel across down-samples to one point, too few for a hull; its merge kept the raw union,
// copies and all, so the region gained the same points every period without limit. Its points
// must stay bounded and still be the points its hull is made of (a checkpoint re-hulls a region
// from its points).
void expectBoundedUnderIdenticalMerges(const std::vector<Eigen::Vector3d>& seen,
                                       std::size_t at_most) {
  const OccupancyMap map;
  DerSet ders;
  ders.update(seen, map, PolyhedronSet{});
  ASSERT_EQ(ders.regions().size(), 1u) << "the points make a region to begin with";
  const int id = ders.regions().begin()->first;
  std::size_t after_first_merge = 0;
  for (int period = 1; period <= 60; ++period) {
    EXPECT_EQ(ders.update(seen, map, PolyhedronSet{}), (std::vector<int>{id}));
    ASSERT_EQ(ders.regions().size(), 1u);
    const Der& region = *ders.find(id);
    if (period == 1) after_first_merge = region.points.size();
    EXPECT_EQ(region.points.size(), after_first_merge) << "period " << period;
    ASSERT_LE(region.points.size(), at_most) << "period " << period;
  }
  const Der& region = *ders.find(id);
  const std::optional<ConvexPolyhedron> rehulled = ConvexPolyhedron::fromPoints(region.points);
  ASSERT_TRUE(rehulled.has_value());
  EXPECT_EQ(rehulled->vertices(), region.polyhedron.vertices());
  EXPECT_EQ(rehulled->centroid(), region.polyhedron.centroid());
  for (const Eigen::Vector3d& p : seen) {
    EXPECT_LT((region.polyhedron.centroid() - p).norm(), 0.2) << "still where it was seen";
  }
}

TEST(DerUpdate, RegionOfOneVoxelSeenEveryPeriodStaysBounded) {
  // The corners of a 0.1 m octahedron, inside one 0.5 m voxel: six distinct points, all of
  // them corners of the hull.
  const Eigen::Vector3d c(10.25, 10.25, 10.25);
  std::vector<Eigen::Vector3d> seen;
  for (int axis = 0; axis < 3; ++axis) {
    for (const double s : {-0.05, 0.05}) {
      Eigen::Vector3d p = c;
      p[axis] += s;
      seen.push_back(p);
    }
  }
  expectBoundedUnderIdenticalMerges(seen, seen.size());
}

TEST(DerUpdate, CopiesOfOnePointSeenEveryPeriodMakeNoRegion) {
  // The held cave's case before the hull had exact predicates: a scan's frontier point seen by
  // every scan of the period made a region (qhull's joggle gave a speck of a hull), which then
  // gained the same points every period. A point has no hull: no region forms, and nothing
  // accumulates however often it is seen.
  const OccupancyMap map;
  DerSet ders;
  const std::vector<Eigen::Vector3d> seen(5, Eigen::Vector3d(3.3, -1.7, 2.1));
  for (int period = 0; period < 60; ++period) {
    ders.update(seen, map, PolyhedronSet{});
    ASSERT_TRUE(ders.regions().empty()) << "period " << period;
  }
}

// ---- pruneCovered ----------------------------------------------------------------------------

TEST(DerPrune, RemovesCoveredCentroidAndTrimsPartlyCoveredRegion) {
  const OccupancyMap map;
  DerSet ders(noMerging());
  const auto a_points = blob({2.0, 2.0, 2.0});
  const auto b_points = rod(6.0, 10.0, 2.0, 2.0);  // 81 points, centroid (8, 2, 2)
  ders.update(concat({a_points, b_points, blob({20.0, 2.0, 2.0})}), map, PolyhedronSet{});
  ASSERT_EQ(ders.regions().size(), 3u);
  const int a = regionAt(ders, {2.0, 2.0, 2.0});
  const int b = regionAt(ders, {8.0, 2.0, 2.0});
  const int c = regionAt(ders, {20.0, 2.0, 2.0});

  // A small coverage polyhedron around a's centre holds one of its 27 points but its centroid.
  const auto first = ders.pruneCovered(box({1.9, 1.9, 1.9}, {2.1, 2.1, 2.1}));
  EXPECT_EQ(first.removed, (std::vector<int>{a}));
  EXPECT_TRUE(first.changed.empty());
  EXPECT_EQ(ders.find(a), nullptr);

  // Covering b's first three sections trims it but keeps it: its centroid stays outside.
  const ConvexPolyhedron end_cap = box({5.5, 1.0, 1.0}, {7.2, 3.0, 3.0});
  const auto second = ders.pruneCovered(end_cap);
  EXPECT_TRUE(second.removed.empty());
  EXPECT_EQ(second.changed, (std::vector<int>{b}));
  const Der* trimmed = ders.find(b);
  ASSERT_NE(trimmed, nullptr);
  EXPECT_EQ(trimmed->points.size(), b_points.size() - 27);
  for (const Eigen::Vector3d& p : trimmed->points) {
    EXPECT_FALSE(end_cap.contains(p)) << p.transpose();
  }
  EXPECT_GT(trimmed->polyhedron.boundingBox().min().x(), 7.2);  // re-hulled
  EXPECT_NE(ders.find(c), nullptr);                             // untouched
  EXPECT_EQ(ders.find(c)->points.size(), 27u);
}

TEST(DerPrune, DropsRegionLeftWithTooFewPoints) {
  const OccupancyMap map;
  DerParams params = noMerging();
  params.min_region_points = 60;
  DerSet ders(params);
  ders.update(rod(6.0, 10.0, 2.0, 2.0), map, PolyhedronSet{});
  ASSERT_EQ(ders.regions().size(), 1u);
  const auto pruned = ders.pruneCovered(box({5.5, 1.0, 1.0}, {7.2, 3.0, 3.0}));  // 54 left
  EXPECT_EQ(pruned.removed, (std::vector<int>{0}));
  EXPECT_TRUE(pruned.changed.empty());
  EXPECT_TRUE(ders.regions().empty());
}

// A ray of a coverage polyhedron stops short of the occupied cell its hit lies in, so the wall
// points a region is made of lie just outside the polyhedron. A new frontier point there is
// held to be covered (FrontierParams::coverage_margin); a region's points must be too, or the
// region outlives the coverage of its wall and the robot that came to see it gives it up.
TEST(DerPrune, WallPointsWithinTheMarginOfTheNewPolyhedronAreCovered) {
  const OccupancyMap map;
  std::vector<Eigen::Vector3d> near_wall, far_wall;  // patches 0.2 m and 0.6 m beyond x = 5
  for (double y = 1.0; y <= 3.0; y += 0.5) {
    for (double z = 1.0; z <= 3.0; z += 0.5) {
      near_wall.emplace_back(5.2, y, z);
      far_wall.emplace_back(5.6, y + 10.0, z);
    }
  }
  const ConvexPolyhedron coverage = box({0.0, 0.0, 0.0}, {5.0, 14.0, 4.0});
  for (const double margin : {0.0, 0.3}) {
    DerSet ders(noMerging());
    ders.update(concat({near_wall, far_wall}), map, PolyhedronSet{});
    ASSERT_EQ(ders.regions().size(), 2u);
    const int near_id = regionAt(ders, {5.2, 2.0, 2.0});
    const int far_id = regionAt(ders, {5.6, 12.0, 2.0});
    const auto pruned = ders.pruneCovered(coverage, margin);
    EXPECT_TRUE(pruned.changed.empty()) << "margin " << margin;
    if (margin == 0.0) {
      EXPECT_TRUE(pruned.removed.empty());
      EXPECT_NE(ders.find(near_id), nullptr);
    } else {
      EXPECT_EQ(pruned.removed, (std::vector<int>{near_id}));
      EXPECT_EQ(ders.find(near_id), nullptr);
    }
    ASSERT_NE(ders.find(far_id), nullptr) << "margin " << margin;
    EXPECT_EQ(ders.find(far_id)->points.size(), far_wall.size());
  }
}

// The walls and floor of a hall 24 m long and 12 m wide round the robot at the origin, as the
// first scans of a start in mid-hall give them: one contiguous region, its centroid beside the
// robot, which flying to would cover nothing.
std::vector<Eigen::Vector3d> hallRound() {
  std::vector<Eigen::Vector3d> points;
  for (double x = -11.75; x <= 11.75; x += 0.5) {
    for (double z = 0.0; z <= 6.0; z += 0.5) {
      points.emplace_back(x, -6.0, z);
      points.emplace_back(x, 6.0, z);
    }
    for (double y = -5.5; y <= 5.5; y += 0.5) points.emplace_back(x, y, 0.0);
  }
  return points;
}

TEST(DerSplit, ARegionRoundTheRobotIsSplitAcrossItsLongSpread) {
  const OccupancyMap map;
  DerSet ders(noMerging());
  ders.update(concat({hallRound(), blob({30.0, 0.0, 3.0})}), map, PolyhedronSet{});
  ASSERT_EQ(ders.regions().size(), 2u);
  const int hall = regionAt(ders, {-11.75, -6.0, 0.0});
  const int other = regionAt(ders, {30.0, 0.0, 3.0});
  const Eigen::Vector3d robot(0.0, 0.0, 3.0);
  ASSERT_TRUE(ders.find(hall)->polyhedron.contains(robot));

  HullScratch scratch;
  std::vector<int> created, removed;
  ders.splitAround(robot, scratch, created, removed);
  EXPECT_EQ(removed, std::vector<int>{hall});
  ASSERT_EQ(created.size(), 2u);
  EXPECT_EQ(ders.find(hall), nullptr);
  // The halves lie either side of the robot along the hall, neither round it.
  const Der* a = ders.find(created[0]);
  const Der* b = ders.find(created[1]);
  ASSERT_NE(a, nullptr);
  ASSERT_NE(b, nullptr);
  EXPECT_LT(a->polyhedron.centroid().x() * b->polyhedron.centroid().x(), 0.0);
  EXPECT_GT(std::abs(a->polyhedron.centroid().x()), 5.0);
  EXPECT_GT(std::abs(b->polyhedron.centroid().x()), 5.0);
  EXPECT_FALSE(a->polyhedron.contains(robot));
  EXPECT_FALSE(b->polyhedron.contains(robot));
  EXPECT_EQ(a->points.size() + b->points.size(), hallRound().size());
  // A region the robot is not inside stays as it was.
  ASSERT_NE(ders.find(other), nullptr);
  EXPECT_EQ(ders.find(other)->points.size(), 27u);

  // Done again from the same place, nothing is round the robot any more.
  created.clear();
  removed.clear();
  ders.splitAround(robot, scratch, created, removed);
  EXPECT_TRUE(created.empty());
  EXPECT_TRUE(removed.empty());
}

}  // namespace
}  // namespace topex::test
