#include "topex/planning/global_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>
#include <utility>
#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;

TEST(GlobalFrontier, NoFrontierNodeMeansExplorationComplete) {
  TopologicalGraph g;
  g.addCoverageNode(V::Zero(), 0);
  EXPECT_FALSE(selectGlobalFrontier(g, V::Zero()).has_value());
}

TEST(GlobalFrontier, Eq2PrefersLargeAndNearOverSmallAndFar) {
  TopologicalGraph g;
  g.addCoverageNode(V::Zero(), 0);  // ignored: not a frontier node
  // Scores by hand, Volume / (Distance + 1):
  const int near_large = g.addFrontierNode(0, V(4, 0, 0), 10.0);   // 10 / 5  = 2.0
  g.addFrontierNode(1, V(0, 19, 0), 30.0);                         // 30 / 20 = 1.5
  g.addFrontierNode(2, V(0, 0, 0), 1.5);                           // 1.5 / 1 = 1.5
  g.addFrontierNode(3, V(-3, 4, 0), 11.0);                         // 11 / 6  ≈ 1.83
  const auto choice = selectGlobalFrontier(g, V::Zero());
  ASSERT_TRUE(choice.has_value());
  EXPECT_EQ(choice->node, near_large);
  EXPECT_DOUBLE_EQ(choice->score, 2.0);

  // Seen from elsewhere the distances change and so does the choice: from (0, 19, 0) the large
  // far region is at distance 0 → 30.
  const auto there = selectGlobalFrontier(g, V(0, 19, 0));
  ASSERT_TRUE(there.has_value());
  EXPECT_EQ(g.node(there->node)->der_id, 1);
  EXPECT_DOUBLE_EQ(there->score, 30.0);
}

// A U-shaped graph: two arms joined at the bottom, whose top ends S and E are 6 m apart with no
// edge between them. The goal frontier node F hangs off E. The long way round is the graph; the
// short way is through the unexplored gap S–E.
struct UGraph {
  TopologicalGraph g;
  int s, a1, a2, b2, b1, e, f;
  UGraph() {
    s = g.addCoverageNode(V(0, 0, 0), 0);
    a1 = g.addCoverageNode(V(-4, -10, 0), 1);
    a2 = g.addCoverageNode(V(-4, -20, 0), 2);
    b2 = g.addCoverageNode(V(10, -20, 0), 3);
    b1 = g.addCoverageNode(V(10, -10, 0), 4);
    e = g.addCoverageNode(V(6, 0, 0), 5);
    f = g.addFrontierNode(0, V(12, 0, 0), 5.0);
    for (auto [x, y] : {std::pair{s, a1}, {a1, a2}, {a2, b2}, {b2, b1}, {b1, e}, {e, f}}) link(x, y);
  }
  void link(int x, int y) {
    const V& px = g.node(x)->position;
    const V& py = g.node(y)->position;
    g.addEdge(x, y, (py - px).norm(), {px, py});
  }
  double longWayRound() const {
    const std::vector<int> chain{s, a1, a2, b2, b1, e, f};
    double sum = 0.0;
    for (std::size_t i = 1; i < chain.size(); ++i) sum += g.edge(chain[i - 1], chain[i])->cost;
    return sum;
  }
};

void expectCleanWaypoints(const GraphPath& path, const TopologicalGraph& g) {
  ASSERT_FALSE(path.waypoints.empty());
  EXPECT_TRUE(path.waypoints.front().isApprox(g.node(path.nodes.front())->position));
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    EXPECT_GT((path.waypoints[i] - path.waypoints[i - 1]).norm(), 1e-9) << "duplicate joint " << i;
  }
}

TEST(GlobalFrontier, AlongTheGraphARegionBehindAWallRanksByTheWayRound) {
  // The robot at s; region `behind` is 6 m away through a wall but 46 m round by the tunnels;
  // region `ahead` is 20 m away along the tunnel it is in.
  TopologicalGraph g;
  const int s = g.addCoverageNode(V(0, 0, 0), 0);
  const int a = g.addCoverageNode(V(10, 0, 0), 1);
  const int b = g.addCoverageNode(V(10, 20, 0), 2);
  const int c = g.addCoverageNode(V(0, 20, 0), 3);
  g.addEdge(s, a, 10.0, {V(0, 0, 0), V(10, 0, 0)});
  g.addEdge(a, b, 20.0, {V(10, 0, 0), V(10, 20, 0)});
  g.addEdge(b, c, 10.0, {V(10, 20, 0), V(0, 20, 0)});
  const int behind = g.addFrontierNode(0, V(0, 6, 0), 10.0);
  g.addEdge(c, behind, 14.0, {V(0, 20, 0), V(0, 6, 0)});
  const int ahead = g.addFrontierNode(1, V(20, 0, 0), 10.0);
  g.addEdge(a, ahead, 10.0, {V(10, 0, 0), V(20, 0, 0)});

  // Eq. (2) with the Euclidean distance: 10 / 7 beats 10 / 21.
  EXPECT_EQ(selectGlobalFrontier(g, V::Zero())->node, behind);
  // Along the graph: 10 / 55 loses to 10 / 21.
  const auto choice = selectGlobalFrontierAlongGraph(g, V::Zero(), s, 1.5);
  ASSERT_TRUE(choice.has_value());
  EXPECT_EQ(choice->node, ahead);
  EXPECT_NEAR(choice->score, 10.0 / 21.0, 1e-9);
}

TEST(GlobalFrontier, AlongTheGraphAnUnlinkedRegionCostsGammaTimesItsDistance) {
  TopologicalGraph g;
  const int s = g.addCoverageNode(V(0, 0, 0), 0);
  const int linked = g.addFrontierNode(0, V(10, 0, 0), 10.0);
  g.addEdge(s, linked, 12.0, {V(0, 0, 0), V(10, 0, 0)});  // 10 / 13
  const int unlinked = g.addFrontierNode(1, V(0, 7, 0), 10.0);  // 10 / (γ·7 + 1)
  EXPECT_EQ(selectGlobalFrontierAlongGraph(g, V::Zero(), s, 1.5)->node, unlinked);  // 10 / 11.5
  EXPECT_EQ(selectGlobalFrontierAlongGraph(g, V::Zero(), s, 2.0)->node, linked);    // 10 / 15
}

TEST(PlanThroughUncertainty, ShortcutsThroughUnknownGapInsteadOfBacktracking) {
  UGraph u;
  OccupancyMap map;  // nothing observed: the gap is unknown, traversable at a penalty
  GlobalPlannerParams params;
  params.sigma = 8.0;
  params.gamma = 1.5;
  const Path gap = cylinderAstar(map, V(0, 0, 0), V(6, 0, 0), params.astar);
  ASSERT_TRUE(gap.found());
  ASSERT_LT(params.gamma * gap.cost + 6.0, u.longWayRound());

  const GraphPath path = planThroughUncertainty(u.g, map, u.s, u.f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes, (std::vector<int>{u.s, u.e, u.f}));
  EXPECT_EQ(path.shortcuts, 1);
  EXPECT_NEAR(path.cost, params.gamma * gap.cost + 6.0, 1e-9);
  expectCleanWaypoints(path, u.g);
  EXPECT_TRUE(path.waypoints.back().isApprox(V(12, 0, 0)));
  // The shortcut's waypoints pass through the gap, never down the arms.
  for (const V& w : path.waypoints) EXPECT_GT(w.y(), -3.0);
}

TEST(PlanThroughUncertainty, LargeGammaMakesItBacktrack) {
  UGraph u;
  OccupancyMap map;
  GlobalPlannerParams params;
  params.sigma = 8.0;
  params.gamma = 20.0;  // uncertainty judged far too risky
  const GraphPath path = planThroughUncertainty(u.g, map, u.s, u.f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes, (std::vector<int>{u.s, u.a1, u.a2, u.b2, u.b1, u.e, u.f}));
  EXPECT_EQ(path.shortcuts, 0);
  EXPECT_NEAR(path.cost, u.longWayRound(), 1e-9);
  // Straight two-point edges joined without duplicate joints: one waypoint per node.
  EXPECT_EQ(path.waypoints.size(), 7u);
  expectCleanWaypoints(path, u.g);
}

TEST(PlanThroughUncertainty, SigmaSmallerThanGapMakesItBacktrack) {
  UGraph u;
  OccupancyMap map;
  GlobalPlannerParams params;
  params.sigma = 5.0;  // the 6 m gap is out of reach
  params.gamma = 1.5;
  const GraphPath path = planThroughUncertainty(u.g, map, u.s, u.f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes.size(), 7u);
  EXPECT_EQ(path.shortcuts, 0);
  EXPECT_NEAR(path.cost, u.longWayRound(), 1e-9);
}

TEST(PlanThroughUncertainty, KnownFreeGapCostsGammaTimesItsLength) {
  UGraph u;
  OccupancyMap map;
  // Rays along +x past the detection range: the slab between S and E becomes known free.
  std::vector<V> far;
  for (double y = -2.0; y <= 2.0; y += 0.1) {
    for (double z = -2.0; z <= 2.0; z += 0.1) far.emplace_back(40.0, 8.0 * y, 8.0 * z);
  }
  map.insertScan(far, V(-1, 0, 0));
  ASSERT_TRUE(map.isFree(V(3, 0, 0)));
  GlobalPlannerParams params;
  params.sigma = 8.0;
  params.gamma = 1.5;
  const GraphPath path = planThroughUncertainty(u.g, map, u.s, u.f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes, (std::vector<int>{u.s, u.e, u.f}));
  EXPECT_EQ(path.shortcuts, 1);
  // A* through free space is about the straight 6 m (lattice detours allowed).
  EXPECT_GT(path.cost, 1.5 * 5.4 + 6.0);
  EXPECT_LT(path.cost, 1.5 * 6.5 + 6.0 + 1e-9);
}

TEST(PlanThroughUncertainty, WallInTheGapForcesTheLongWay) {
  UGraph u;
  OccupancyMap map;
  std::vector<V> wall;
  for (double y = -6.0; y <= 6.0; y += 0.1) {
    for (double z = -6.0; z <= 6.0; z += 0.1) wall.emplace_back(3.05, y, z);
  }
  map.insertScan(wall, V(0, 0, 0));
  ASSERT_TRUE(map.isOccupied(V(3.05, 0, 0)));
  GlobalPlannerParams params;
  params.sigma = 8.0;
  params.gamma = 1.5;
  const GraphPath path = planThroughUncertainty(u.g, map, u.s, u.f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.shortcuts, 0);
  EXPECT_EQ(path.nodes.size(), 7u);
}

TEST(PlanThroughUncertainty, ShortcutImprovesANodeAlreadyReachedByALongEdge) {
  // S–X is a known but winding 30 m tunnel; S–Y is 2 m and Y–X a 5 m unknown gap. X is reached
  // first through the tunnel (g = 30) and must then be improved through Y: C_ref is g(Y) plus
  // the shortcut, not g(X) plus it (the paper's pseudocode typo).
  TopologicalGraph g;
  const int s = g.addCoverageNode(V(0, 0, 0), 0);
  const int y = g.addCoverageNode(V(0, 2, 0), 1);
  const int x = g.addCoverageNode(V(5, 2, 0), 2);
  const int f = g.addFrontierNode(0, V(10, 2, 0), 1.0);
  g.addEdge(s, x, 30.0, {V(0, 0, 0), V(2, -10, 0), V(5, 2, 0)});
  g.addEdge(s, y, 2.0, {V(0, 0, 0), V(0, 2, 0)});
  g.addEdge(x, f, 5.0, {V(5, 2, 0), V(10, 2, 0)});
  OccupancyMap map;
  GlobalPlannerParams params;
  params.sigma = 8.0;
  params.gamma = 1.5;
  const Path gap = cylinderAstar(map, V(0, 2, 0), V(5, 2, 0), params.astar);
  ASSERT_TRUE(gap.found());
  ASSERT_LT(2.0 + params.gamma * gap.cost, 30.0);
  const GraphPath path = planThroughUncertainty(g, map, s, f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes, (std::vector<int>{s, y, x, f}));
  EXPECT_EQ(path.shortcuts, 1);
  EXPECT_NEAR(path.cost, 2.0 + params.gamma * gap.cost + 5.0, 1e-9);
  for (const V& w : path.waypoints) EXPECT_GT(w.y(), -1.0) << "went down the tunnel";
}

TEST(PlanThroughUncertainty, FrontierNodesAreNotPassedThrough) {
  // A frontier node G in the middle of the gap, hanging off S: a path S → G → E would route
  // through a region nobody has seen the far side of. G is a leaf, so the plan goes S → E.
  UGraph u;
  const int gnode = u.g.addFrontierNode(7, V(3, 0, 0), 50.0);
  u.link(u.s, gnode);
  OccupancyMap map;
  GlobalPlannerParams params;
  params.sigma = 8.0;
  params.gamma = 1.5;
  const GraphPath path = planThroughUncertainty(u.g, map, u.s, u.f, params);
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes, (std::vector<int>{u.s, u.e, u.f}));
  // ...but G itself is a valid goal, reached by its edge.
  const GraphPath to_g = planThroughUncertainty(u.g, map, u.s, gnode, params);
  ASSERT_TRUE(to_g.found());
  EXPECT_EQ(to_g.nodes, (std::vector<int>{u.s, gnode}));
  EXPECT_EQ(to_g.shortcuts, 0);
  EXPECT_NEAR(to_g.cost, 3.0, 1e-9);
}

TEST(PlanThroughUncertainty, UnreachableGoalGivesEmptyPath) {
  UGraph u;
  const int lonely = u.g.addFrontierNode(9, V(100, 0, 0), 5.0);  // no edge, nobody within σ
  OccupancyMap map;
  GlobalPlannerParams params;
  const GraphPath path = planThroughUncertainty(u.g, map, u.s, lonely, params);
  EXPECT_FALSE(path.found());
  EXPECT_TRUE(path.waypoints.empty());
  EXPECT_FALSE(std::isfinite(path.cost));
  EXPECT_FALSE(planThroughUncertainty(u.g, map, u.s, 4242, params).found());
}

TEST(PlanThroughUncertainty, StartIsGoal) {
  UGraph u;
  OccupancyMap map;
  const GraphPath path = planThroughUncertainty(u.g, map, u.e, u.e, GlobalPlannerParams{});
  ASSERT_TRUE(path.found());
  EXPECT_EQ(path.nodes, std::vector<int>{u.e});
  EXPECT_DOUBLE_EQ(path.cost, 0.0);
}

}  // namespace
}  // namespace topex
