#include "topex/peers/gb_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace topex {
namespace {

// A scan from `origin` of the inside of the closed box [lo, hi], 0.5° apart over ±25°.
Scan boxScan(const Eigen::Vector3d& origin, const Eigen::Vector3d& lo, const Eigen::Vector3d& hi) {
  Scan scan;
  scan.origin = origin;
  for (double el = -25.0; el <= 25.0; el += 0.5) {
    for (double az = 0.0; az < 360.0; az += 0.5) {
      const double e = el * M_PI / 180.0, a = az * M_PI / 180.0;
      const Eigen::Vector3d d(std::cos(e) * std::cos(a), std::cos(e) * std::sin(a), std::sin(e));
      double t = 1e9;
      for (int i = 0; i < 3; ++i) {
        if (d[i] > 1e-9) t = std::min(t, (hi[i] - origin[i]) / d[i]);
        if (d[i] < -1e-9) t = std::min(t, (lo[i] - origin[i]) / d[i]);
      }
      scan.points.push_back(origin + t * d);
    }
  }
  return scan;
}

// One scan from the centre of a closed box room, dense enough that every ray of the gain model
// runs through known free space to a known wall.
void scanClosedRoom(OccupancyMap& map, const Eigen::Vector3d& c, const Eigen::Vector3d& half) {
  map.insertScan(boxScan(c, c - half, c + half).points, c);
}

TEST(GbPlanner, GlobalGraphRoutesCutAcrossTheTrack) {
  // The robot flies 8 m out along one side of a known room and back along the other, 3 m away.
  // The track alone joins its two ends by 19 m; GBPlanner's global graph joins each new vertex to
  // its free neighbours, so the way back to the start is about 3 m.
  const Eigen::Vector3d lo(-6.0, -3.0, -1.5), hi(6.0, 3.0, 1.5);
  GbPlanner planner;
  double t = 0.0;
  auto fly = [&](const Eigen::Vector3d& p) {
    planner.step(boxScan(p, lo, hi), {p, 0.0}, t);
    t += 0.5;
  };
  for (double x = -4.0; x <= 4.0; x += 1.0) fly({x, -1.5, 0.0});
  for (double y = -0.5; y <= 1.5; y += 1.0) fly({4.0, y, 0.0});
  for (double x = 3.0; x >= -4.0; x -= 1.0) fly({x, 1.5, 0.0});
  const RoadGraph& global = planner.globalGraph();
  int first = -1, last = -1;
  for (int v = 0; v < global.size(); ++v) {
    const Eigen::Vector3d& x = global.vertices[static_cast<size_t>(v)];
    if ((x - Eigen::Vector3d(-4.0, -1.5, 0.0)).norm() < 1e-6) first = v;
    if ((x - Eigen::Vector3d(-4.0, 1.5, 0.0)).norm() < 1e-6) last = v;
  }
  ASSERT_GE(first, 0);
  ASSERT_GE(last, 0);
  EXPECT_LT(dijkstra(global, last).distance[static_cast<size_t>(first)], 4.0);
}

TEST(GbPlanner, GainFacingUnknownSpaceExceedsGainInKnownSpace) {
  const VolumetricGainParams params;
  OccupancyMap open;
  open.markFree(Eigen::Vector3d::Constant(0.1), 2.0);  // a small known bubble in unknown space
  OccupancyMap closed;
  scanClosedRoom(closed, Eigen::Vector3d::Zero(), {3.0, 3.0, 1.5});
  const double facing_unknown = volumetricGain(open, Eigen::Vector3d::Constant(0.1), params);
  const double in_known = volumetricGain(closed, Eigen::Vector3d::Zero(), params);
  // The ±15° band between 2 m and 10 m: 2π · sin15°·2 /3 · (10³ − 2³) ≈ 1075 m³.
  EXPECT_NEAR(facing_unknown, 2.0 * M_PI * 2.0 * std::sin(15.0 * M_PI / 180.0) / 3.0 * 992.0,
              150.0);
  EXPECT_LT(in_known, 1.0);
  EXPECT_GT(facing_unknown, 100.0 * std::max(in_known, 1.0));
}

TEST(GbPlanner, ARayThroughAnUnseenPatchOfASeenWallHasNoGain) {
  // A closed room scanned from its centre, except for a 1.2 m square patch of the +x wall that no
  // beam hit (as between the LiDAR's rings on a wall seen from afar). Behind the patch is rock:
  // rays of the gain model entering it would count up to 10 m of unknown "volume" beyond.
  const Eigen::Vector3d c = Eigen::Vector3d::Zero(), half(3.0, 3.0, 1.5);
  Scan scan = boxScan(c, c - half, c + half);
  std::erase_if(scan.points, [&](const Eigen::Vector3d& q) {
    return q.x() > half.x() - 1e-6 && std::abs(q.y()) < 0.6 && std::abs(q.z()) < 0.6;
  });
  OccupancyMap map;
  map.insertScan(scan.points, scan.origin);
  // The beams that missed the patch carved nothing; other poses saw the air in front of it.
  for (double x = 0.1; x < 2.95; x += 0.2) {
    for (double y = -0.9; y < 0.95; y += 0.2) {
      for (double z = -0.9; z < 0.95; z += 0.2) map.markFree({x, y, z}, 0.1);
    }
  }
  const Eigen::Vector3d beside(1.5, 0.0, 0.0);
  ASSERT_TRUE(map.isUnknown({3.1, 0.0, 0.0}));
  VolumetricGainParams narrow;
  narrow.wall_gap_radius = 0.3;  // catches only gaps under 0.6 m
  // With the old radius the patch is worth tens of m³, and a vertex beside it looks like a
  // frontier for ever; the default radius stops its rays at the wall.
  EXPECT_GT(volumetricGain(map, beside, narrow), 20.0);
  EXPECT_LT(volumetricGain(map, beside, VolumetricGainParams{}), 3.0);  // frontier_gain_min
}

// The corridor x ∈ [-25, 5] of 3 × 3 m section, its x = -25 end open (nothing hit there), and a
// 1.2 m patch of its +y wall at x = 0 that no beam hit, scanned from `p`.
Scan scanCorridor(const Eigen::Vector3d& p) {
  const Eigen::Vector3d lo(-25.0, -1.5, -1.5), hi(5.0, 1.5, 1.5);
  Scan scan = boxScan(p, lo, hi);
  std::erase_if(scan.points, [&](const Eigen::Vector3d& q) {
    const bool open_end = q.x() < lo.x() + 1e-6;
    const bool patch = q.y() > hi.y() - 1e-6 && std::abs(q.x()) < 0.6 && std::abs(q.z()) < 0.6;
    return open_end || patch;
  });
  return scan;
}

GbPlannerParams phantomProne() {
  GbPlannerParams params;
  params.gain.wall_gap_radius = 0.3;  // the patch keeps its phantom gain
  return params;
}

// Flies the corridor from x = -20 to the patch, then holds there; returns the planner's last
// output.
PlanOutput flyToThePatchAndHold(GbPlanner& planner, double hold_s) {
  PlanOutput out;
  double t = 0.0;
  for (double x = -20.0; x <= 0.0 + 1e-9; x += 1.0, t += 0.5) {
    const Eigen::Vector3d p(x, 0.0, 0.0);
    out = planner.step(scanCorridor(p), {p, 0.0}, t);
  }
  const Eigen::Vector3d at(0.0, 0.0, 0.0);
  const Scan scan = scanCorridor(at);
  for (; t < 10.0 + hold_s; t += 0.5) out = planner.step(scan, {at, 0.0}, t);
  return out;
}

TEST(GbPlanner, LocalPlanningThatExploresNothingIsADeadEnd) {
  // Beside the patch some vertex always has gain, so the local planner never meets a dead end;
  // the map stops growing, and the robot is sent back to the open end it passed (more than the
  // local box's 15 m away, so only the global graph remembers it).
  GbPlanner planner(phantomProne());
  const PlanOutput out = flyToThePatchAndHold(planner, 60.0);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_EQ(out.mode, "global");
  EXPECT_LT(out.goal->x(), -12.0);  // toward the open end, 12 m and more from the patch
  EXPECT_EQ(planner.globalRepositionings(), 1);
}

TEST(GbPlanner, WithoutTheStallRuleThePatchHoldsTheRobot) {
  // The same flight with the rule off: this is the shuttling the rule ends.
  GbPlannerParams params = phantomProne();
  params.stall_window = 1e9;
  GbPlanner planner(params);
  const PlanOutput out = flyToThePatchAndHold(planner, 60.0);
  EXPECT_EQ(out.mode, "local");
  EXPECT_EQ(planner.globalRepositionings(), 0);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_GT(out.goal->x(), -12.0);
}

// Root at the origin; a near branch (gain 10 at 4 m) and a far one (gain 30 at 20 m).
struct TwoBranches {
  RoadGraph graph;
  std::vector<double> gains;
  int near_end = -1, far_end = -1;
  TwoBranches() {
    graph.addVertex({0, 0, 0});
    int prev = 0;
    for (double x : {2.0, 4.0}) {
      const int v = graph.addVertex({x, 0, 0});
      graph.addEdge(prev, v);
      prev = v;
    }
    near_end = prev;
    prev = 0;
    for (double y : {5.0, 10.0, 15.0, 20.0}) {
      const int v = graph.addVertex({0, y, 0});
      graph.addEdge(prev, v);
      prev = v;
    }
    far_end = prev;
    gains.assign(graph.vertices.size(), 0.0);
    gains[static_cast<size_t>(near_end)] = 10.0;
    gains[static_cast<size_t>(far_end)] = 30.0;
  }
};

TEST(GbPlanner, DiscountedBranchSelectionFollowsLambda) {
  const TwoBranches scene;
  const ShortestPaths paths = dijkstra(scene.graph, 0);
  EXPECT_DOUBLE_EQ(paths.distance[static_cast<size_t>(scene.far_end)], 20.0);
  // λ = 0: raw gain decides, the far branch wins.
  std::optional<BranchChoice> b = bestBranch(scene.graph, paths, scene.gains, 0.0);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->vertex, scene.far_end);
  EXPECT_DOUBLE_EQ(b->gain, 30.0);
  // λ = 0.2 /m: 10·e^(−0.8) = 4.49 beats 30·e^(−4) = 0.55, the near branch wins.
  b = bestBranch(scene.graph, paths, scene.gains, 0.2);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->vertex, scene.near_end);
  EXPECT_NEAR(b->gain, 10.0 * std::exp(-0.8), 1e-12);
  // The break-even λ = ln 3 / 16 m: just below it the far branch still wins.
  b = bestBranch(scene.graph, paths, scene.gains, 0.9 * std::log(3.0) / 16.0);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->vertex, scene.far_end);
}

TEST(GbPlanner, BranchGainSumsAlongThePath) {
  TwoBranches scene;
  scene.gains[1] = 5.0;  // the near branch's middle vertex, 2 m from the root
  const ShortestPaths paths = dijkstra(scene.graph, 0);
  const std::optional<BranchChoice> b = bestBranch(scene.graph, paths, scene.gains, 0.1);
  ASSERT_TRUE(b);
  EXPECT_EQ(b->vertex, scene.near_end);
  EXPECT_NEAR(b->gain, 5.0 * std::exp(-0.2) + 10.0 * std::exp(-0.4), 1e-12);
}

TEST(GbPlanner, NoGainNoBranch) {
  const TwoBranches scene;
  const ShortestPaths paths = dijkstra(scene.graph, 0);
  EXPECT_FALSE(bestBranch(scene.graph, paths, std::vector<double>(scene.gains.size(), 0.0), 0.1));
}

}  // namespace
}  // namespace topex
