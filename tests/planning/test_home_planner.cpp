#include "topex/planning/home_planner.hpp"

#include "../mapping/synthetic_world.hpp"
#include "../support/test_worlds.hpp"
#include "topex/geometry/fibonacci_sphere.hpp"
#include "topex/mission/lockstep_mission.hpp"
#include "topex/planning/explorer.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;

// Every segment of `path` free of occupied cells and `radius` clear of them.
void expectCollisionFree(const OccupancyMap& map, const std::vector<V>& path, double radius) {
  for (std::size_t i = 1; i < path.size(); ++i) {
    const V& a = path[i - 1];
    const V& b = path[i];
    EXPECT_TRUE(map.isSegmentFree(a, b, /*unknown_is_free=*/true)) << "segment " << i;
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int k = 0; k <= n; ++k) {
      const V q = a + (b - a) * (static_cast<double>(k) / n);
      ASSERT_TRUE(map.isSphereClear(q, radius, /*unknown_is_free=*/true))
          << "segment " << i << " at " << q.transpose();
    }
  }
}

double pathLength(const std::vector<V>& path) {
  double total = 0.0;
  for (std::size_t i = 1; i < path.size(); ++i) total += (path[i] - path[i - 1]).norm();
  return total;
}

// A room split by a wall with one passage round its end:
//
//   y=14 ┌──────────────────────────┐
//        │ n1 ──── n2 ──── n3 ── n4 │   passage, y 9..14
//   y=9  │ │    ┌──────┐         │  │
//        │ │    │ wall │         │  │
//        │ n0   │      │        n5  │   home near n0, the vehicle near n5
//   y=-2 └──────┴──────┴────────────┘
//        x=-2  8      12            22
//
// The graph also holds an edge n0–n5 straight through the wall (made before the wall was seen)
// and a frontier node off n3.
struct SplitRoom {
  test::SyntheticWorld world;
  OccupancyMap map;
  TopologicalGraph g;
  int n0, n1, n2, n3, n4, n5, f;
  explicit SplitRoom(bool pillar = false) {
    world.interior = {V(-2, -2, -1.5), V(22, 14, 1.5)};
    world.solids.push_back({V(8, -2, -1.5), V(12, 9, 1.5)});
    if (pillar) world.solids.push_back({V(16.5, -0.6, -1.5), V(17.5, 0.6, 1.5)});
    const std::vector<V> dirs = fibonacciSphere(4000);
    for (const V& o : {V(0, 0, 0), V(0, 5, 0), V(0, 11.5, 0), V(5, 11.5, 0), V(10, 11.5, 0),
                       V(15, 11.5, 0), V(20, 11.5, 0), V(20, 5, 0), V(20, 0, 0)}) {
      map.insertScan(world.scan(o, dirs), o);
    }
    n0 = g.addCoverageNode(V(0, 0, 0), 0);
    n1 = g.addCoverageNode(V(0, 11.5, 0), 1);
    n2 = g.addCoverageNode(V(7, 11.5, 0), 2);
    n3 = g.addCoverageNode(V(14, 11.5, 0), 3);
    n4 = g.addCoverageNode(V(20, 11.5, 0), 4);
    n5 = g.addCoverageNode(V(20, 0, 0), 5);
    f = g.addFrontierNode(0, V(14, 13.5, 0), 5.0);
    for (auto [a, b] : {std::pair{n0, n1}, {n1, n2}, {n2, n3}, {n3, n4}, {n4, n5}, {n3, f}}) {
      link(a, b);
    }
    link(n0, n5);  // through the wall
  }
  void link(int a, int b) {
    const V& pa = g.node(a)->position;
    const V& pb = g.node(b)->position;
    g.addEdge(a, b, (pb - pa).norm(), {pa, pb});
  }
};

TEST(HomePlanner, GoesRoundTheWallAlongTheGraph) {
  SplitRoom room;
  ASSERT_TRUE(room.map.isOccupied(V(8.05, 0, 0)));
  const V vehicle(19, 1.5, 0.3);
  const V home(0.5, -0.5, 0);
  const HomePath path = planHome(room.g, room.map, vehicle, home);
  ASSERT_TRUE(path.found()) << path.failure;
  EXPECT_EQ(path.waypoints.front(), vehicle);
  EXPECT_EQ(path.waypoints.back(), home);
  expectCollisionFree(room.map, path.waypoints, 0.35);
  // The blocked edge through the wall was found and left out; the route took the passage.
  EXPECT_EQ(path.blocked_edges, 1);
  EXPECT_EQ(path.nodes.front(), room.n5);
  EXPECT_EQ(path.nodes.back(), room.n0);
  EXPECT_EQ(std::count(path.nodes.begin(), path.nodes.end(), room.f), 0);
  // Round the wall: longer than the 18.6 m straight line, but cut short of the 53 m of edges.
  EXPECT_GT(path.length, 30.0);
  EXPECT_LT(path.length, 50.0);
  EXPECT_NEAR(path.length, pathLength(path.waypoints), 1e-9);
  bool through_passage = false;
  for (const V& w : path.waypoints) through_passage |= w.y() > 9.0;
  EXPECT_TRUE(through_passage);
  // The caller's graph is untouched.
  EXPECT_TRUE(room.g.hasEdge(room.n0, room.n5));
}

TEST(HomePlanner, JoinsTheGraphRoundAnObstacle) {
  SplitRoom room(/*pillar=*/true);
  const V vehicle(15, 0, 0);  // the pillar stands between it and its nearest node, n5
  const std::vector<V> dirs = fibonacciSphere(4000);
  room.map.insertScan(room.world.scan(vehicle, dirs), vehicle);  // the robot sees where it is
  ASSERT_FALSE(room.map.isSegmentFree(vehicle, V(20, 0, 0), true));
  const HomePath path = planHome(room.g, room.map, vehicle, V(0.5, -0.5, 0));
  ASSERT_TRUE(path.found()) << path.failure;
  EXPECT_FALSE(path.joined_through_unknown);
  EXPECT_EQ(path.waypoints.front(), vehicle);
  EXPECT_EQ(path.waypoints.back(), V(0.5, -0.5, 0));
  expectCollisionFree(room.map, path.waypoints, 0.35);
  bool through_passage = false;
  for (const V& w : path.waypoints) through_passage |= w.y() > 9.0;
  EXPECT_TRUE(through_passage);
}

TEST(HomePlanner, JoinsThroughUnknownSpaceOnlyWhenKnownSpaceDoesNot) {
  // The vehicle reported in the pillar's shadow, where no scan reached: no leg through known
  // space leaves it.
  SplitRoom room(/*pillar=*/true);
  const V vehicle(15, 0, 0);
  ASSERT_TRUE(room.map.isUnknown(vehicle));
  HomePlannerParams strict;
  strict.join_through_unknown = false;
  const HomePath none = planHome(room.g, room.map, vehicle, V(0.5, -0.5, 0), strict);
  EXPECT_FALSE(none.found());
  EXPECT_EQ(none.failure, "no coverage node reachable from the vehicle");

  const HomePath path = planHome(room.g, room.map, vehicle, V(0.5, -0.5, 0));
  ASSERT_TRUE(path.found()) << path.failure;
  EXPECT_TRUE(path.joined_through_unknown);
  EXPECT_EQ(path.waypoints.front(), vehicle);
  EXPECT_EQ(path.waypoints.back(), V(0.5, -0.5, 0));
  expectCollisionFree(room.map, path.waypoints, 0.35);
}

TEST(HomePlanner, StraightHomeWhenInPlainSight) {
  SplitRoom room;
  const HomePath path = planHome(room.g, room.map, V(0, 8, 0), V(0.5, 0, 0));
  ASSERT_TRUE(path.found()) << path.failure;
  EXPECT_EQ(path.waypoints, (std::vector<V>{V(0, 8, 0), V(0.5, 0, 0)}));
  EXPECT_TRUE(path.nodes.empty());
}

TEST(HomePlanner, NoRouteWhenOnlyTheBlockedEdgeJoinsThem) {
  SplitRoom room;
  room.g.removeEdge(room.n2, room.n3);  // the passage's edges no longer join the two sides
  const HomePath path = planHome(room.g, room.map, V(19, 1.5, 0), V(0.5, -0.5, 0));
  EXPECT_FALSE(path.found());
  EXPECT_EQ(path.failure, "no route over the graph between the vehicle's and the start's nodes");
  EXPECT_GE(path.blocked_edges, 1);
}

TEST(HomePlanner, ThroughUncertaintyBridgesAGapInTheGraph) {
  SplitRoom room;
  room.g.removeEdge(room.n2, room.n3);  // 7 m apart, in seen free space
  HomePlannerParams params;
  params.through_uncertainty = true;
  const HomePath path = planHome(room.g, room.map, V(19, 1.5, 0), V(0.5, -0.5, 0), params);
  ASSERT_TRUE(path.found()) << path.failure;
  EXPECT_EQ(path.waypoints.back(), V(0.5, -0.5, 0));
  expectCollisionFree(room.map, path.waypoints, 0.35);
}

TEST(HomePlanner, NothingToJoinFromAnEmptyGraphOrUnknownSpace) {
  SplitRoom room;
  const HomePath empty = planHome(TopologicalGraph{}, room.map, V(19, 1.5, 0), V(0.5, -0.5, 0));
  EXPECT_FALSE(empty.found());
  EXPECT_EQ(empty.failure, "no coverage node reachable from the vehicle");
  // A vehicle reported far outside the map, 35 m from any node (beyond join_radius), joins
  // nothing even through unknown space.
  const HomePath outside = planHome(room.g, room.map, V(40, 40, 0), V(0.5, -0.5, 0));
  EXPECT_FALSE(outside.found());
}

TEST(HomePlanner, AfterARealExplorationRun) {
  const VoxelWorld world = test::tWorld();
  const V start(4, 8, 2.5);
  MissionParams mission_params;
  mission_params.time_limit = 90.0;
  LockstepMission mission(world, start, 0.0, {}, {}, {}, mission_params);
  Explorer explorer;
  const MissionResult run = mission.run(explorer);
  ASSERT_EQ(run.collisions, 0);
  const V vehicle = run.trajectory.back().position;
  ASSERT_GT((vehicle - start).norm(), 10.0) << "the run did not get far enough to test anything";

  const HomePath path = planHome(*explorer.graph(), explorer.map(), vehicle, start);
  ASSERT_TRUE(path.found()) << path.failure;
  EXPECT_EQ(path.waypoints.front(), vehicle);
  EXPECT_EQ(path.waypoints.back(), start);
  expectCollisionFree(explorer.map(), path.waypoints, 0.35);
  // And in the ground truth: nothing solid along it.
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    const V a = path.waypoints[i - 1], b = path.waypoints[i];
    const int n = std::max(1, static_cast<int>(std::ceil((b - a).norm() / 0.1)));
    for (int k = 0; k <= n; ++k) {
      ASSERT_FALSE(world.isSolid(a + (b - a) * (static_cast<double>(k) / n)))
          << "segment " << i << " hits the ground truth";
    }
  }
  EXPECT_LT(path.length, 3.0 * (vehicle - start).norm() + 10.0);
}

}  // namespace
}  // namespace topex
