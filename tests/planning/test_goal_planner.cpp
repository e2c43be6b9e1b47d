#include "topex/planning/goal_planner.hpp"

#include "../mapping/synthetic_world.hpp"
#include "topex/geometry/fibonacci_sphere.hpp"

#include <gtest/gtest.h>

#include <limits>
#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;

// The graph alone, edited in place as the lock-step pipeline does; the current node is the
// coverage node nearest the robot.
class TestAccess : public GraphAccess {
 public:
  explicit TestAccess(TopologicalGraph& g) : g_(g) {}
  const TopologicalGraph& graph() const override { return g_; }
  int currentNode() const override { return current; }
  void removeNode(int node) override { g_.removeNode(node); }
  void removeEdge(int a, int b) override { g_.removeEdge(a, b); }
  void giveUp(int der) override { given_up.push_back(der); }
  bool linkAllRegions() override { return false; }
  int current = -1;
  std::vector<int> given_up;

 private:
  TopologicalGraph& g_;
};

// A corridor 40 m long and 4 m wide with a side room off it at x = 18…22, scanned from
// along its axis and from inside the room; coverage nodes every 10 m along the axis and a
// frontier node at the far end, linked to the last coverage node.
//
//                 ┌────┐ side room, y 2..8
//   ┌─────────────┘    └──────────────────┐
//   c0 ──── c1 ──── c2 ──── c3 ────── F    y = 0
//   └─────────────────────────────────────┘
//   x=0     10      20      30        38
struct Corridor {
  test::SyntheticWorld world;
  OccupancyMap map;
  TopologicalGraph g;
  int c0, c1, c2, c3, far;
  Corridor() {
    world.interior = {V(-2, -2, -1.5), V(40, 8, 1.5)};
    world.solids.push_back({V(-2, 2, -1.5), V(18, 8, 1.5)});
    world.solids.push_back({V(22, 2, -1.5), V(40, 8, 1.5)});
    const std::vector<V> dirs = fibonacciSphere(4000);
    for (double x = 0; x <= 38; x += 2) map.insertScan(world.scan(V(x, 0, 0), dirs), V(x, 0, 0));
    for (const V& o : {V(20, 3, 0), V(20, 6, 0)}) map.insertScan(world.scan(o, dirs), o);
    c0 = g.addCoverageNode(V(0, 0, 0), 0);
    c1 = g.addCoverageNode(V(10, 0, 0), 1);
    c2 = g.addCoverageNode(V(20, 0, 0), 2);
    c3 = g.addCoverageNode(V(30, 0, 0), 3);
    far = g.addFrontierNode(0, V(38, 0, 0), 50.0);
    for (auto [a, b] : {std::pair{c0, c1}, {c1, c2}, {c2, c3}, {c3, far}}) link(a, b);
  }
  void link(int a, int b) {
    const V& pa = g.node(a)->position;
    const V& pb = g.node(b)->position;
    g.addEdge(a, b, (pb - pa).norm(), {pa, pb});
  }
};

TEST(GoalPlanner, ARegionBesideTheGlobalRouteIsExploredOnTheWay) {
  for (const double detour_radius : {12.0, 0.0}) {
    SCOPED_TRACE(detour_radius);
    Corridor c;
    ExplorerParams params;
    params.detour_radius = detour_radius;
    GoalPlanner planner(params);
    TestAccess access(c.g);

    // At the start no frontier node hangs off c0: a local dead end, Eq. (2) picks the far end.
    access.current = c.c0;
    planner.plan(V(0.5, 0, 0), c.map, access);
    ASSERT_TRUE(planner.hasGoal());
    EXPECT_EQ(planner.mode(), "global");
    EXPECT_LT((planner.path().back() - V(38, 0, 0)).norm(), 1.0);

    // Halfway there a region turns up in the side room, 6 m off the route and linked to no
    // coverage node yet.
    const int side = c.g.addFrontierNode(1, V(20, 5, 0), 5.0);
    access.current = c.c1;
    planner.plan(V(16, 0, 0), c.map, access);
    ASSERT_TRUE(planner.hasGoal());
    if (detour_radius > 0.0) {
      EXPECT_EQ(planner.mode(), "local");
      EXPECT_LT((planner.path().back() - c.g.node(side)->position).norm(), 1.0);
    } else {
      EXPECT_EQ(planner.mode(), "global");  // the paper's Eq. (2) alone flies past it
      EXPECT_LT((planner.path().back() - V(38, 0, 0)).norm(), 1.0);
    }
  }
}

// A region reached and not covered is given up: else it would be chosen again forever. But a
// region that grew on while the robot flew to it (the far end of a tunnel, seen further as it
// came nearer) is not the one its viewpoint was chosen for: it is chosen afresh. Giving such a
// region up ended a cave run at 28 % (cave seed 1, the region's centroid 10 m beyond the
// viewpoint by the time the robot got there).
TEST(GoalPlanner, ARegionThatMovedOnWhileTheRobotFlewToItIsNotGivenUp) {
  for (const bool moved : {false, true}) {
    SCOPED_TRACE(moved);
    Corridor c;
    c.g.removeNode(c.far);
    const int region = c.g.addFrontierNode(4, V(33, 0, 0), 10.0);
    c.link(c.c3, region);
    GoalPlanner planner{ExplorerParams{}};
    TestAccess access(c.g);
    access.current = c.c3;
    planner.plan(V(30, 0, 0), c.map, access);
    ASSERT_TRUE(planner.hasGoal());
    ASSERT_LT((planner.path().back() - V(33, 0, 0)).norm(), 1.0);

    if (moved) {  // the region as the graph has it after the points seen on the way merged
      c.g.mutableNode(region)->position = V(37, 0, 0);
      c.g.removeEdge(c.c3, region);
      c.link(c.c3, region);
    }
    planner.plan(V(32.6, 0, 0), c.map, access);  // arrived, the region still there
    if (moved) {
      EXPECT_TRUE(access.given_up.empty());
      ASSERT_TRUE(planner.hasGoal());
      EXPECT_LT((planner.path().back() - V(37, 0, 0)).norm(), 1.0);
    } else {
      EXPECT_EQ(access.given_up, (std::vector<int>{4}));
    }
  }
}

TEST(GoalPlanner, NoDetourToARegionFartherThanTheGoal) {
  Corridor c;
  ExplorerParams params;
  params.detour_radius = 30.0;
  GoalPlanner planner(params);
  TestAccess access(c.g);
  access.current = c.c2;
  planner.plan(V(28, 0, 0), c.map, access);
  ASSERT_EQ(planner.mode(), "global");
  // The goal is 5 m ahead; a region 14 m back, within the detour radius, is for later.
  c.g.addFrontierNode(1, V(20, 5, 0), 5.0);
  access.current = c.c3;
  planner.plan(V(33, 0, 0), c.map, access);
  EXPECT_EQ(planner.mode(), "global");
  EXPECT_LT((planner.path().back() - V(38, 0, 0)).norm(), 1.0);
}

TEST(GoalPlanner, ARestoredPathStartsWhereTheRobotIsOnIt) {
  // The checkpoint kept the path from its last re-plan, 4 m behind the robot: a vehicle handed
  // that path after the restart flew back to its first waypoint before going on.
  GoalPlanner::State state;
  state.goal_node = 3;
  state.goal_der = 2;
  state.mode = "local";
  state.path = {V(0, 0, 0), V(10, 0, 0), V(10, 5, 0)};
  GoalPlanner planner{ExplorerParams{}};
  planner.restore(state);
  planner.startAt(V(4, 0.3, 0));
  EXPECT_EQ(planner.path(), (std::vector<V>{V(4, 0, 0), V(10, 0, 0), V(10, 5, 0)}));
  planner.restore(state);
  planner.startAt(V(10.2, 2, 0));  // past the corner: the first leg goes
  EXPECT_EQ(planner.path(), (std::vector<V>{V(10, 2, 0), V(10, 5, 0)}));
}

TEST(GoalPlanner, AHoverNextToUnknownSpaceKeepsItsPath) {
  // The robot hovers 0.4 m below its path's first point, at the edge of the space
  // it has seen: a hop that steep next to unknown space would be a climb into the unseen, but
  // this one is where the robot already is. Calling it blocked made the planner re-plan every
  // period while the robot stayed put.
  OccupancyMap map;
  map.markFree(V(0, 0, 0), 3.0);
  TopologicalGraph g;
  const int node = g.addCoverageNode(V(0, 0, 0), 0);
  const int goal = g.addFrontierNode(7, V(-1.5, 0, 0), 5.0);
  g.addEdge(node, goal, 1.5, {V(0, 0, 0), V(-1.5, 0, 0)});
  TestAccess access(g);
  access.current = node;

  const V hover(2.7, 0, -0.2);
  GoalPlanner::State state;
  state.goal_node = goal;
  state.goal_der = 7;
  state.mode = "local";
  state.path = {V(2.6, 0, 0.2), V(0, 0, 0.2), V(-1.5, 0, 0)};
  ExplorerParams params;
  // The hop is 76° steep and the body sphere round the hover reaches unknown space.
  ASSERT_TRUE(steepThroughUnknown(map, hover, state.path[0], params.path.unknown_max_slope_deg,
                                  params.path.body_radius, hover, params.path.body_range));
  GoalPlanner planner(params);
  planner.restore(state);
  planner.plan(hover, map, access);
  EXPECT_EQ(planner.path(), state.path);

  // A steep leg farther along is still refused: there the robot would climb into the unseen.
  state.path = {V(2.6, 0, 0.2), V(2.6, 0, 1.9), V(-1.5, 0, 0)};
  ASSERT_TRUE(steepThroughUnknown(map, state.path[0], state.path[1],
                                  params.path.unknown_max_slope_deg, params.path.body_radius,
                                  hover, params.path.body_range));
  GoalPlanner second(params);
  second.restore(state);
  second.plan(hover, map, access);
  EXPECT_NE(second.path(), state.path);
}


// Every point of the path from 0.8 m past p on keeps `radius` from the map's occupied cells.
bool keepsClear(const OccupancyMap& map, const std::vector<V>& path, const V& p, double radius) {
  V a = p;
  for (const V& b : path) {
    for (int k = 0; k <= 50; ++k) {
      const V q = a + (b - a) * (k / 50.0);
      if ((q - p).norm() >= 0.8 && !map.isSphereClear(q, radius, true)) return false;
    }
    a = b;
  }
  return true;
}

// A room 22 m by 6 m, scanned along y = -1, and a goal 10 m ahead of the robot.
struct FinRoom {
  test::SyntheticWorld world;
  OccupancyMap map;
  TopologicalGraph g;
  int node = -1, goal = -1;
  FinRoom(const std::vector<test::Box>& solids, const V& interior_hi) {
    world.interior = {V(-2, -3, -1.5), interior_hi};
    world.solids = solids;
    const std::vector<V> dirs = fibonacciSphere(4000);
    for (double x = 0; x <= 18; x += 1) map.insertScan(world.scan(V(x, -1, 0), dirs), V(x, -1, 0));
  }
  GoalPlanner::State stateFor(const V& from, const std::vector<V>& path) {
    node = g.addCoverageNode(from, 0);
    goal = g.addFrontierNode(7, path.back(), 20.0);
    g.addEdge(node, goal, (path.back() - from).norm(), {from, path.back()});
    GoalPlanner::State s;
    s.goal_node = goal;
    s.goal_der = 7;
    s.mode = "local";
    s.path = path;
    return s;
  }
};

TEST(GoalPlanner, AStretchAheadThatCameCloseToAWallIsReplannedRoundIt) {
  // A fin from the far wall reaches to 0.45 m of the path 3 m ahead: seen after the path was
  // made, as an edge's path is made while the wall is unknown. The re-check's 0.4 m passes it.
  FinRoom room({{V(8, 0.4, -1.5), V(9, 3, 1.5)}}, V(20, 3, 1.5));
  const V p(5, -0.05, 0), goal(15, -0.05, 0);
  const GoalPlanner::State state = room.stateFor(p, {p, goal});
  ASSERT_TRUE(keepsClear(room.map, state.path, p, 0.4));
  ASSERT_FALSE(keepsClear(room.map, state.path, p, 0.5));
  TestAccess access(room.g);
  access.current = room.node;
  for (const double range : {4.0, 0.0}) {
    SCOPED_TRACE(range);
    ExplorerParams params;
    params.path_repair_range = range;
    GoalPlanner planner(params);
    planner.restore(state);
    planner.plan(p, room.map, access);
    ASSERT_TRUE(planner.hasGoal());
    EXPECT_EQ(planner.mode(), "local");
    EXPECT_EQ(planner.path().back(), goal);  // the goal and the path's far part stand
    if (range > 0.0) {
      EXPECT_TRUE(keepsClear(room.map, planner.path(), p, params.path_repair_radius));
      // Only the stretch by the fin was flown round: the path is back on y = -0.05 by x = 10.
      EXPECT_LE(planner.path().size(), 6u);
    } else {
      EXPECT_EQ(planner.path(), state.path);
    }
  }
}

TEST(GoalPlanner, AReversalBesideAWallIsReplannedWithMoreRoom) {
  // The path climbs to 0.7 m of the room's far wall (y = 3.7), turns back 135° and goes on:
  // joined edge paths leave such kinks, and the robot swings wide of them into the wall.
  FinRoom room({}, V(20, 3.7, 1.5));
  const V p(0, 0, 0), kink(0, 3, 0), goal(8, 2.5, 0);
  const GoalPlanner::State state = room.stateFor(p, {p, kink, V(0.5, 2.5, 0), goal});
  TestAccess access(room.g);
  access.current = room.node;
  for (const double reversal_clearance : {0.8, 0.5}) {
    SCOPED_TRACE(reversal_clearance);
    ExplorerParams params;
    params.path_reversal_clearance = reversal_clearance;
    ASSERT_TRUE(keepsClear(room.map, state.path, p, params.path_repair_radius));
    GoalPlanner planner(params);
    planner.restore(state);
    planner.plan(p, room.map, access);
    ASSERT_TRUE(planner.hasGoal());
    EXPECT_EQ(planner.path().back(), goal);
    if (reversal_clearance > params.path_repair_radius) {
      for (const V& w : planner.path()) EXPECT_LT(w.y(), 2.9);  // the kink is cut off
    } else {
      EXPECT_EQ(planner.path(), state.path);  // 0.7 m is room enough for a plain stretch
    }
  }
}

TEST(GoalPlanner, ACoveredGoalWithNothingBeyondItIsFlownOnTo) {
  // The far end's region is taken by the coverage while the robot is 6 m short of it, and a
  // region back in the side room is the only one left: coasting flies on to where the goal
  // was and chooses there, or on the way as soon as a region turns up near it.
  for (const bool coast : {true, false}) {
    SCOPED_TRACE(coast);
    Corridor c;
    ExplorerParams params;
    params.coast_to_covered_goal = coast;
    GoalPlanner planner(params);
    TestAccess access(c.g);
    access.current = c.c3;
    planner.plan(V(30, 0, 0), c.map, access);
    ASSERT_EQ(planner.mode(), "local");
    ASSERT_LT((planner.path().back() - V(38, 0, 0)).norm(), 1.0);

    c.g.removeNode(c.far);
    const int side = c.g.addFrontierNode(1, V(20, 5, 0), 5.0);
    c.link(c.c2, side);
    planner.plan(V(32, 0, 0), c.map, access);
    ASSERT_TRUE(planner.hasGoal());
    if (!coast) {
      EXPECT_NE(planner.mode(), "coast");
      EXPECT_LT((planner.path().back() - V(20, 5, 0)).norm(), 1.5);
      continue;
    }
    EXPECT_EQ(planner.mode(), "coast");
    EXPECT_LT((planner.path().back() - V(38, 0, 0)).norm(), 1.0);
    planner.plan(V(34, 0, 0), c.map, access);
    EXPECT_EQ(planner.mode(), "coast");

    // A region appears 1 m short of the old goal: it is the goal now.
    const int beyond = c.g.addFrontierNode(2, V(37, 0, 0), 8.0);
    c.link(c.c3, beyond);
    planner.plan(V(35, 0, 0), c.map, access);
    EXPECT_EQ(planner.mode(), "local");
    EXPECT_LT((planner.path().back() - V(37, 0, 0)).norm(), 1.0);
  }
}

TEST(GoalPlanner, CoastingEndsAtTheOldGoalsPlace) {
  Corridor c;
  ExplorerParams params;
  params.coast_to_covered_goal = true;
  GoalPlanner planner(params);
  TestAccess access(c.g);
  access.current = c.c3;
  planner.plan(V(30, 0, 0), c.map, access);
  c.g.removeNode(c.far);
  const int side = c.g.addFrontierNode(1, V(20, 5, 0), 5.0);
  c.link(c.c2, side);
  planner.plan(V(32, 0, 0), c.map, access);
  ASSERT_EQ(planner.mode(), "coast");
  // Arrived where the goal was, with nothing near: the side room is chosen.
  planner.plan(V(37.5, 0, 0), c.map, access);
  ASSERT_TRUE(planner.hasGoal());
  EXPECT_NE(planner.mode(), "coast");
  EXPECT_LT((planner.path().back() - V(20, 5, 0)).norm(), 1.5);
}

}  // namespace
}  // namespace topex
