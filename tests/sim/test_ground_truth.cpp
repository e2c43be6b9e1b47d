#include "topex/sim/ground_truth.hpp"

#include "topex/sim/lidar_simulator.hpp"

#include <gtest/gtest.h>

namespace topex {
namespace {

constexpr double kRes = 0.2;

// Solid grid with the free box [lo, hi) in cells.
VoxelWorld solidWithBox(const Eigen::Vector3i& dims, const Eigen::Vector3i& lo,
                        const Eigen::Vector3i& hi) {
  VoxelWorld w(Eigen::Vector3d::Zero(), dims, kRes, true);
  for (int z = lo.z(); z < hi.z(); ++z)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int x = lo.x(); x < hi.x(); ++x) w.setSolidCell({x, y, z}, false);
  return w;
}

void carve(VoxelWorld& w, const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  for (int z = lo.z(); z < hi.z(); ++z)
    for (int y = lo.y(); y < hi.y(); ++y)
      for (int x = lo.x(); x < hi.x(); ++x) w.setSolidCell({x, y, z}, false);
}

TEST(GroundTruth, ReachableVolumeOfABoxRoomIsItsVolumeLessTheCornersTheBodyCannotReach) {
  // Free box of 20 x 15 x 10 cells = 4 x 3 x 2 m = 24 m³.
  const VoxelWorld w = solidWithBox({24, 19, 14}, {2, 2, 2}, {22, 17, 12});
  const GroundTruth truth(w, Eigen::Vector3d(2.0, 1.5, 1.0), GroundTruthParams{});
  const double box = 24.0;
  EXPECT_LE(truth.reachableVolume(), box + 1e-9);
  // Only the cells along the 12 edges (centre 0.1 m from two faces) are out of the body's
  // reach: 4 x (20 + 15 + 10) edge cells, each corner counted thrice, = 164 cells.
  EXPECT_NEAR(truth.reachableVolume(), box - 164 * w.cellVolume(), 1e-9);
  // Brute force: a free cell is reachable iff some cell centre within r + res/2 of it is a
  // position where the sphere fits (the box is convex, so connectivity is implied).
  for (size_t i = 0; i < w.cellCount(); ++i) {
    if (w.isSolidIndex(i)) continue;
    const Eigen::Vector3i c = w.cellAt(i);
    bool expected = false;
    for (int z = -2; z <= 2; ++z)
      for (int y = -2; y <= 2; ++y)
        for (int x = -2; x <= 2; ++x) {
          const Eigen::Vector3i n = c + Eigen::Vector3i(x, y, z);
          if (Eigen::Vector3i(x, y, z).squaredNorm() * kRes * kRes <= 0.5 * 0.5 + 1e-9 &&
              !w.isSolidCell(n) && !w.sphereCollides(w.centerOf(n), 0.4))
            expected = true;
        }
    EXPECT_EQ(truth.isReachable(i), expected) << c.transpose();
  }
  EXPECT_TRUE(truth.reachableBounds().isApprox(
      Eigen::AlignedBox3d(Eigen::Vector3d(0.4, 0.4, 0.4), Eigen::Vector3d(4.4, 3.4, 2.4))));
  // Feasible centres are exactly those the collision sphere fits at.
  for (size_t i = 0; i < w.cellCount(); ++i) {
    if (w.isSolidIndex(i)) continue;
    EXPECT_EQ(truth.isFeasibleCentre(i), !w.sphereCollides(w.centerOf(w.cellAt(i)), 0.4)) << i;
  }
  EXPECT_EQ(truth.coverage(), 0.0);
}

TEST(GroundTruth, SlotNarrowerThanTheBodyBlocksTheRoomBehindIt) {
  // Two rooms of 10^3 cells joined through a slot of width w_slot cells in y and z.
  const auto make = [](int w_slot) {
    VoxelWorld w = solidWithBox({40, 14, 14}, {2, 2, 2}, {12, 12, 12});
    carve(w, {26, 2, 2}, {36, 12, 12});
    const int lo = 7 - w_slot / 2;
    carve(w, {12, lo, lo}, {26, lo + w_slot, lo + w_slot});
    return w;
  };
  const Eigen::Vector3d start(1.4, 1.4, 1.4);
  const Eigen::Vector3d behind(6.2, 1.4, 1.4);
  // 0.6 m < 0.8 m: the sphere does not fit; 1.0 m: it does.
  const VoxelWorld narrow = make(3);
  const VoxelWorld wide = make(5);
  const GroundTruth tn(narrow, start, GroundTruthParams{});
  const GroundTruth tw(wide, start, GroundTruthParams{});
  EXPECT_FALSE(tn.isReachable(narrow.index(narrow.cellOf(behind))));
  EXPECT_TRUE(tw.isReachable(wide.index(wide.cellOf(behind))));
  EXPECT_GT(tw.reachableVolume(), 1.9 * tn.reachableVolume());
  // The body still reaches into the mouth of the narrow slot, not through it.
  EXPECT_TRUE(tn.isReachable(narrow.index(narrow.cellOf(Eigen::Vector3d(2.5, 1.4, 1.4)))));
  EXPECT_FALSE(tn.isReachable(narrow.index(narrow.cellOf(Eigen::Vector3d(3.5, 1.4, 1.4)))));
}

TEST(GroundTruth, SealingFillsWhatTheBodyCannotReachAndKeepsWhatItCan) {
  // The same two rooms through a 0.6 m slot: a sensor sees through it into the far room, where
  // the vehicle can never go. Sealed, the far room and the slot beyond the body's reach are rock.
  VoxelWorld w = solidWithBox({40, 14, 14}, {2, 2, 2}, {12, 12, 12});
  carve(w, {26, 2, 2}, {36, 12, 12});
  carve(w, {12, 6, 6}, {26, 9, 9});
  const Eigen::Vector3d start(1.4, 1.4, 1.4);
  const Eigen::Vector3d far_room(6.2, 1.4, 1.4);
  const GroundTruth before(w, start, GroundTruthParams{});
  ASSERT_FALSE(w.isSolid(far_room));
  const double free_before = static_cast<double>(w.freeCellCount());

  const size_t filled = sealUnreachable(w, start, GroundTruthParams{});
  EXPECT_EQ(static_cast<double>(filled), free_before - static_cast<double>(w.freeCellCount()));
  EXPECT_GE(filled, 1000u);  // the far room's 10³ cells and more of the slot
  EXPECT_TRUE(w.isSolid(far_room));
  EXPECT_TRUE(w.isSolid(Eigen::Vector3d(3.5, 1.4, 1.4)));  // the slot past the body's reach
  // What the body reaches is as it was, cell for cell.
  const GroundTruth after(w, start, GroundTruthParams{});
  EXPECT_EQ(after.reachableCellCount(), before.reachableCellCount());
  EXPECT_EQ(static_cast<size_t>(w.freeCellCount()), after.reachableCellCount());
  // A ray from the near room along the slot now stops in it instead of crossing the far room.
  const double hit = w.castRay(Eigen::Vector3d(1.5, 1.5, 1.5), Eigen::Vector3d::UnitX(), 20.0,
                               [](size_t, double) {});
  EXPECT_LT(hit, 3.0);
  // A start in rock (nothing reachable) leaves the world alone.
  VoxelWorld untouched = w;
  EXPECT_EQ(sealUnreachable(untouched, Eigen::Vector3d(0.1, 0.1, 0.1), GroundTruthParams{}), 0u);
}

TEST(GroundTruth, ExploredGrowsWithScansIsBoundedByDetectedAndCoverageStaysInRange) {
  // A long corridor 30 m x 3 m x 3 m.
  const VoxelWorld w = solidWithBox({160, 19, 19}, {2, 2, 2}, {152, 17, 17});
  GroundTruth truth(w, Eigen::Vector3d(2.0, 1.8, 1.8), GroundTruthParams{});
  const LidarSimulator lidar(LidarParams{});
  double last = 0.0;
  for (int k = 0; k < 5; ++k) {
    const Eigen::Vector3d p(2.0 + 5.0 * k, 1.8, 1.8);
    lidar.scan(w, p, 0.0, k, &truth);
    EXPECT_GT(truth.exploredVolume(), last);
    last = truth.exploredVolume();
    EXPECT_LE(truth.exploredVolume(), truth.detectedVolume());
    EXPECT_LE(truth.exploredReachableVolume(), truth.exploredVolume());
    EXPECT_LE(truth.detectedReachableVolume(), truth.reachableVolume());
    EXPECT_GE(truth.coverage(), 0.0);
    EXPECT_LE(truth.coverage(), 1.0);
  }
  // Marking twice counts once; solid cells are ignored.
  const size_t free_cell = w.index(w.cellOf(Eigen::Vector3d(29.0, 1.8, 1.8)));
  const double before = truth.exploredVolume();
  const bool was_explored = truth.isExplored(free_cell);
  truth.markExplored(free_cell);
  truth.markExplored(free_cell);
  truth.markExplored(0);  // solid corner
  EXPECT_TRUE(truth.isExplored(free_cell));
  EXPECT_NEAR(truth.exploredVolume() - before, was_explored ? 0.0 : w.cellVolume(), 1e-12);
  EXPECT_FALSE(truth.isDetected(0));
  truth.clearObservations();
  EXPECT_EQ(truth.exploredVolume(), 0.0);
  EXPECT_EQ(truth.detectedVolume(), 0.0);
  EXPECT_GT(truth.reachableVolume(), 0.0);
}

TEST(GroundTruth, FullSweepCoversEverything) {
  const VoxelWorld w = solidWithBox({24, 24, 14}, {2, 2, 2}, {22, 22, 12});
  GroundTruth truth(w, Eigen::Vector3d(2.2, 2.2, 1.4), GroundTruthParams{});
  for (size_t i = 0; i < w.cellCount(); ++i)
    if (!w.isSolidIndex(i)) truth.markExplored(i);
  EXPECT_DOUBLE_EQ(truth.coverage(), 1.0);
  EXPECT_DOUBLE_EQ(truth.exploredVolume(), truth.detectedVolume());
  EXPECT_NEAR(truth.exploredVolume(), 4.0 * 4.0 * 2.0, 1e-9);
}

}  // namespace
}  // namespace topex
