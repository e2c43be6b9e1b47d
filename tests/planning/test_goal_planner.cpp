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
  void giveUp(int) override {}
  bool linkAllRegions() override { return false; }
  int current = -1;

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

}  // namespace
}  // namespace topex
