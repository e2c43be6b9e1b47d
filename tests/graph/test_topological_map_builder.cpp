#include "topex/graph/topological_map_builder.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <limits>
#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;
using Box = Eigen::AlignedBox3d;

// ---- synthetic world: a box room (free inside, walls on its boundary) with solid boxes in it ----

struct Scene {
  Box room;
  std::vector<Box> solids;
};

// Distance along unit `d` from `o` (inside the room) to the first surface.
double castScene(const Scene& scene, const V& o, const V& d) {
  double t = std::numeric_limits<double>::infinity();
  for (int i = 0; i < 3; ++i) {
    if (d[i] > 1e-12) t = std::min(t, (scene.room.max()[i] - o[i]) / d[i]);
    if (d[i] < -1e-12) t = std::min(t, (scene.room.min()[i] - o[i]) / d[i]);
  }
  for (const Box& b : scene.solids) {
    double t0 = 0.0;
    double t1 = std::numeric_limits<double>::infinity();
    bool hit = true;
    for (int i = 0; i < 3 && hit; ++i) {
      if (std::abs(d[i]) < 1e-12) {
        hit = o[i] >= b.min()[i] && o[i] <= b.max()[i];
        continue;
      }
      double a = (b.min()[i] - o[i]) / d[i];
      double c = (b.max()[i] - o[i]) / d[i];
      if (a > c) std::swap(a, c);
      t0 = std::max(t0, a);
      t1 = std::min(t1, c);
      hit = t0 <= t1;
    }
    if (hit) t = std::min(t, t0);
  }
  return t;
}

void sampleBoxSurface(const Box& b, double spacing, std::vector<V>& out) {
  const V lo = b.min();
  const V hi = b.max();
  for (int axis = 0; axis < 3; ++axis) {
    const int u = (axis + 1) % 3;
    const int w = (axis + 2) % 3;
    for (double side : {lo[axis], hi[axis]}) {
      for (double a = lo[u]; a <= hi[u] + 1e-9; a += spacing) {
        for (double c = lo[w]; c <= hi[w] + 1e-9; c += spacing) {
          V q;
          q[axis] = side;
          q[u] = a;
          q[w] = c;
          out.push_back(q);
        }
      }
    }
  }
}

// One LiDAR-like scan from `origin`: a return on every visible surface patch of the scene.
void scan(OccupancyMap& map, const Scene& scene, const V& origin, double spacing = 0.15) {
  std::vector<V> targets;
  sampleBoxSurface(scene.room, spacing, targets);
  for (const Box& b : scene.solids) sampleBoxSurface(b, spacing, targets);
  std::vector<V> hits;
  hits.reserve(targets.size());
  for (const V& q : targets) {
    const V d = (q - origin).normalized();
    // Slightly past the surface so the end cell lies inside the wall, not on a cell boundary.
    hits.push_back(origin + (castScene(scene, origin, d) + 0.05) * d);
  }
  map.insertScan(hits, origin);
}

ConvexPolyhedron boxPolyhedron(const V& lo, const V& hi) {
  std::vector<V> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                         (i & 4) ? hi.z() : lo.z());
  }
  auto poly = ConvexPolyhedron::fromPoints(corners);
  EXPECT_TRUE(poly.has_value());
  return *poly;
}

// Frontier points filling a cube of half-size 0.6 around c: one cluster, one DER centred at c.
std::vector<V> frontierCluster(const V& c) {
  std::vector<V> pts;
  for (double x = -0.6; x <= 0.61; x += 0.3) {
    for (double y = -0.6; y <= 0.61; y += 0.3) {
      for (double z = -0.6; z <= 0.61; z += 0.3) pts.push_back(c + V(x, y, z));
    }
  }
  return pts;
}

bool containsId(const std::vector<int>& ids, int id) {
  return std::find(ids.begin(), ids.end(), id) != ids.end();
}

// A hall 18 m × 10 m × 4 m seen from x = 0 and x = 6, optionally with a floor-to-ceiling pillar
// between those two points.
struct Hall {
  OccupancyMap map;
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  TopologicalMapBuilder builder;
  explicit Hall(bool pillar = false) {
    Scene scene{Box(V(-6, -5, -2), V(12, 5, 2)), {}};
    if (pillar) scene.solids.emplace_back(V(2.5, -0.5, -2.0), V(3.5, 0.5, 2.0));
    scan(map, scene, V(0, 0, 0));
    scan(map, scene, V(6, 0, 0));
  }
  TopologicalMapBuilder::Result add(const V& p, const V& lo, const V& hi,
                                    const std::vector<int>& changed = {}) {
    const int index = coverage.add(boxPolyhedron(lo, hi));
    return builder.addCoverage(p, index, coverage, ders, changed, map, graph);
  }
};

// ---- Alg. 2, lines 5–16: coverage nodes ----

TEST(TopologicalMapBuilder, CentroidInsideExistingPolyhedronMerges) {
  Hall h;
  const auto first = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(4, 4, 1.5));
  EXPECT_FALSE(first.merged);
  ASSERT_GE(first.coverage_node, 0);

  // Centroid (1, 0.5, 0) lies inside the first polyhedron → MergeNode.
  const auto second = h.add(V(1, 0.5, 0), V(-3, -3.5, -1.5), V(5, 4.5, 1.5));
  EXPECT_TRUE(second.merged);
  EXPECT_EQ(second.coverage_node, first.coverage_node);
  EXPECT_EQ(h.graph.numNodes(NodeKind::Coverage), 1);
  // The node keeps its own region: the new polyhedron marks known space in the coverage set but
  // does not grow the node.
  EXPECT_EQ(h.graph.node(first.coverage_node)->polyhedra, (std::vector<int>{0}));
  EXPECT_TRUE(h.graph.edges().empty());

  // So a centroid (4.5, 0, 0) outside polyhedron 0 but inside polyhedron 1 makes a new node, with
  // an edge to the first (their regions overlap): the robot travelling on leaves node 0 behind.
  const auto third = h.add(V(4.5, 0, 0), V(1, -3, -1.5), V(8, 3, 1.5));
  EXPECT_FALSE(third.merged);
  EXPECT_NE(third.coverage_node, first.coverage_node);
  EXPECT_EQ(h.graph.numNodes(NodeKind::Coverage), 2);
  EXPECT_TRUE(h.graph.hasEdge(first.coverage_node, third.coverage_node));
  // The node keeps the position it was made at.
  EXPECT_TRUE(h.graph.node(first.coverage_node)->position.isApprox(V(0, 0, 0)));
}

TEST(TopologicalMapBuilder, OverlapWithCentroidOutsideAddsNodeAndEdge) {
  Hall h;
  const int n0 = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(4, 4, 1.5)).coverage_node;
  const auto r = h.add(V(6, 0, 0), V(2, -4, -1.5), V(10, 4, 1.5));  // centroid (6, 0, 0)
  EXPECT_FALSE(r.merged);
  EXPECT_NE(r.coverage_node, n0);
  EXPECT_EQ(h.graph.numNodes(NodeKind::Coverage), 2);
  EXPECT_TRUE(h.graph.node(r.coverage_node)->position.isApprox(V(6, 0, 0)));
  EXPECT_EQ(h.graph.node(r.coverage_node)->polyhedra, std::vector<int>{1});
  ASSERT_TRUE(h.graph.hasEdge(n0, r.coverage_node));
  const auto e = h.graph.edge(n0, r.coverage_node);
  // Open hall: the straight segment is flyable.
  EXPECT_NEAR(e->cost, 6.0, 1e-9);
  ASSERT_EQ(e->path.size(), 2u);
  EXPECT_TRUE(e->path.front().isApprox(V(0, 0, 0)));
  EXPECT_TRUE(e->path.back().isApprox(V(6, 0, 0)));
}

TEST(TopologicalMapBuilder, FarPolyhedronAddsNodeWithoutEdge) {
  Hall h;
  const int n0 = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(4, 4, 1.5)).coverage_node;
  const auto r = h.add(V(10, 0, 0), V(8, -4, -1.5), V(12, 4, 1.5));  // no overlap
  EXPECT_FALSE(r.merged);
  EXPECT_EQ(h.graph.numNodes(NodeKind::Coverage), 2);
  EXPECT_FALSE(h.graph.hasEdge(n0, r.coverage_node));
  EXPECT_TRUE(h.graph.edges().empty());
}

TEST(TopologicalMapBuilder, BlockedStraightLineGetsCylinderAstarEdge) {
  Hall h(/*pillar=*/true);
  ASSERT_FALSE(h.map.isSegmentFree(V(0, 0, 0), V(6, 0, 0), false));
  const int n0 = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(4, 4, 1.5)).coverage_node;
  const int n1 = h.add(V(6, 0, 0), V(2, -4, -1.5), V(10, 4, 1.5)).coverage_node;
  ASSERT_TRUE(h.graph.hasEdge(n0, n1));
  const auto e = h.graph.edge(n0, n1);
  EXPECT_GT(e->path.size(), 2u);
  EXPECT_GT(e->cost, 6.3);  // round the pillar
  EXPECT_LT((e->path.front() - V(0, 0, 0)).norm(), 1e-9);
  EXPECT_LT((e->path.back() - V(6, 0, 0)).norm(), 1e-9);
  double length = 0.0;
  for (std::size_t i = 1; i < e->path.size(); ++i) {
    length += (e->path[i] - e->path[i - 1]).norm();
    EXPECT_TRUE(h.map.isSegmentFree(e->path[i - 1], e->path[i], false)) << "segment " << i;
  }
  EXPECT_NEAR(e->cost, length, 1e-9);
}

TEST(TopologicalMapBuilder, OverlapThroughThinWallGetsNoEdge) {
  // Two sealed rooms side by side; each coverage hull bleeds 0.8 m through the wall between.
  OccupancyMap map;
  scan(map, Scene{Box(V(-6, -3, -1.5), V(0, 3, 1.5)), {}}, V(-3, 0, 0));
  scan(map, Scene{Box(V(0.4, -3, -1.5), V(6.4, 3, 1.5)), {}}, V(3.4, 0, 0));
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  TopologicalMapBuilder builder;
  const int i0 = coverage.add(boxPolyhedron(V(-6, -3, -1.5), V(0.8, 3, 1.5)));
  const int n0 = builder.addCoverage(V(-3, 0, 0), i0, coverage, ders, {}, map, graph).coverage_node;
  const int i1 = coverage.add(boxPolyhedron(V(-0.4, -3, -1.5), V(6.4, 3, 1.5)));
  ASSERT_TRUE(coverage[i0].overlaps(coverage[i1]));
  const auto r = builder.addCoverage(V(3.4, 0, 0), i1, coverage, ders, {}, map, graph);
  EXPECT_FALSE(r.merged);
  EXPECT_EQ(graph.numNodes(NodeKind::Coverage), 2);
  EXPECT_FALSE(graph.hasEdge(n0, r.coverage_node));
}

// ---- edges along the flown track ----

TEST(TopologicalMapBuilder, FlownTrackLinksNodesWhoseHullsNeverOverlapped) {
  Hall h(/*pillar=*/true);
  const int n0 = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(1, 4, 1.5)).coverage_node;
  const int n1 = h.add(V(6, 0, 0), V(5, -4, -1.5), V(10, 4, 1.5)).coverage_node;
  ASSERT_FALSE(h.graph.hasEdge(n0, n1));  // the hulls are apart: Alg. 2 made no edge
  // The robot flew round the pillar, with an excursion into a dead end and back on the way.
  const std::vector<V> track{V(0.5, 0, 0), V(1.5, 1.5, 0), V(2.5, 2.0, 0), V(2.5, 3.5, 0),
                             V(2.6, 2.1, 0), V(3.5, 2.0, 0), V(4.5, 1.5, 0), V(5.5, 0.2, 0)};
  ASSERT_TRUE(h.builder.linkAlongTrack(n0, n1, track, h.map, h.graph));
  const auto e = h.graph.edge(n0, n1);
  ASSERT_TRUE(e.has_value());
  EXPECT_LT((e->path.front() - V(0, 0, 0)).norm(), 1e-9);
  EXPECT_LT((e->path.back() - V(6, 0, 0)).norm(), 1e-9);
  double length = 0.0;
  for (std::size_t i = 1; i < e->path.size(); ++i) {
    length += (e->path[i] - e->path[i - 1]).norm();
    EXPECT_TRUE(h.map.isSegmentFree(e->path[i - 1], e->path[i], false)) << "segment " << i;
    for (double t = 0.0; t <= 1.0; t += 0.05) {  // the planner's clearance, all along
      const V x = e->path[i - 1] + t * (e->path[i] - e->path[i - 1]);
      EXPECT_TRUE(h.map.isSphereClear(x, h.builder.params().astar.robot_radius, true)) << x.transpose();
    }
  }
  EXPECT_NEAR(e->cost, length, 1e-9);
  EXPECT_GT(e->cost, 6.3);     // round the pillar,
  EXPECT_LT(e->cost, 6.0 + 3.0);  // not out into the dead end at y = 3.5 and back
  for (const V& x : e->path) EXPECT_LT(x.y(), 3.0) << "the excursion was kept";
}

TEST(TopologicalMapBuilder, TrackThatCannotKeepClearanceGivesNoEdge) {
  Hall h(/*pillar=*/true);
  const int n0 = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(1, 4, 1.5)).coverage_node;
  const int n1 = h.add(V(6, 0, 0), V(5, -4, -1.5), V(10, 4, 1.5)).coverage_node;
  // A "track" straight through the pillar is no proof of a way through.
  const std::vector<V> track{V(1, 0, 0), V(3, 0, 0), V(5, 0, 0)};
  EXPECT_FALSE(h.builder.linkAlongTrack(n0, n1, track, h.map, h.graph));
  EXPECT_FALSE(h.graph.hasEdge(n0, n1));
}

// ---- Alg. 2, line 3 and lines 17–24: frontier nodes ----

TEST(TopologicalMapBuilder, FrontierNodeInsideNewCoverageIsDeleted) {
  for (bool der_still_changed : {false, true}) {
    Hall h;
    const std::vector<int> changed =
        h.ders.update(frontierCluster(V(6, 0, 0)), h.map, h.coverage);
    ASSERT_EQ(h.ders.regions().size(), 1u);
    const int der = h.ders.regions().begin()->first;
    const auto r0 = h.add(V(0, 0, 0), V(-4, -4, -1.5), V(4, 4, 1.5), changed);
    ASSERT_EQ(r0.added_frontier_nodes.size(), 1u);
    const int f = r0.added_frontier_nodes.front();
    EXPECT_EQ(h.graph.frontierNodeOfDer(der), f);
    EXPECT_TRUE(h.graph.hasEdge(r0.coverage_node, f));
    EXPECT_TRUE(h.graph.node(f)->position.isApprox(V(6, 0, 0), 1e-6));

    // The new polyhedron contains the DER centroid: DeleteOverlapFrontierNodes. Even when the DER
    // is reported as changed again it must not come back in the same update.
    const auto r1 = h.add(V(6, 0, 0), V(2, -4, -1.5), V(10, 4, 1.5),
                          der_still_changed ? changed : std::vector<int>{});
    EXPECT_TRUE(containsId(r1.removed_frontier_nodes, f));
    EXPECT_TRUE(r1.added_frontier_nodes.empty());
    EXPECT_EQ(h.graph.numNodes(NodeKind::Frontier), 0);
    EXPECT_FALSE(h.graph.frontierNodeOfDer(der).has_value());
    EXPECT_EQ(h.graph.node(f), nullptr);
  }
}

TEST(TopologicalMapBuilder, FrontierLinksToCheapestPathNotNearestNode) {
  // Room A (x < 0) and room B (x > 0.4) are sealed from each other. The DER at (2, 0, 0) in room B
  // is 3.5 m from node N1 in room A, but N1 is behind the wall; N2 in room B is 5.5 m away with a
  // clear path.
  OccupancyMap map;
  scan(map, Scene{Box(V(-8, -3, -1.5), V(0, 3, 1.5)), {}}, V(-4, 0, 0));
  scan(map, Scene{Box(V(0.4, -3, -1.5), V(9, 3, 1.5)), {}}, V(4.5, 0, 0));
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  TopologicalMapBuilder builder;
  const V centroid(2, 0, 0);
  const std::vector<int> changed = ders.update(frontierCluster(centroid), map, coverage);
  ASSERT_EQ(ders.regions().size(), 1u);
  const int der = ders.regions().begin()->first;
  const V n1_pos(-1.5, 0, 0);
  const V n2_pos(7.5, 0, 0);
  ASSERT_FALSE(cylinderAstar(map, n1_pos, centroid, builder.params().astar).found());
  ASSERT_TRUE(cylinderAstar(map, n2_pos, centroid, builder.params().astar).found());

  // Only N1 so far: the DER is unreachable and gets no frontier node.
  const int i1 = coverage.add(boxPolyhedron(V(-7, -2.5, -1), V(-0.5, 2.5, 1)));
  const auto r1 = builder.addCoverage(n1_pos, i1, coverage, ders, changed, map, graph);
  EXPECT_TRUE(r1.added_frontier_nodes.empty());
  EXPECT_EQ(graph.numNodes(NodeKind::Frontier), 0);
  EXPECT_FALSE(graph.frontierNodeOfDer(der).has_value());

  // N2 arrives: both are in Γ_c, N1 is nearer, N2 has the only (hence cheapest) path.
  const int i2 = coverage.add(boxPolyhedron(V(5, -2.5, -1), V(9, 2.5, 1)));
  const auto r2 = builder.addCoverage(n2_pos, i2, coverage, ders, changed, map, graph);
  ASSERT_EQ(r2.added_frontier_nodes.size(), 1u);
  const int f = r2.added_frontier_nodes.front();
  EXPECT_TRUE(graph.hasEdge(f, r2.coverage_node));
  EXPECT_FALSE(graph.hasEdge(f, r1.coverage_node));
  EXPECT_EQ(graph.neighbours(f).size(), 1u);
  const auto e = graph.edge(r2.coverage_node, f);
  EXPECT_TRUE(e->path.front().isApprox(n2_pos));
  EXPECT_LE((e->path.back() - centroid).norm(), builder.params().astar.goal_tolerance + 1e-9);
  EXPECT_GT(e->cost, 0.0);
  EXPECT_NEAR(graph.node(f)->volume, ders.find(der)->polyhedron.volume(), 1e-9);
}

TEST(TopologicalMapBuilder, LinksToCheapestSurroundingNodeNotTheNewOne) {
  // Two nodes both reach the DER; the one with the cheaper path wins over the node just made
  // at p, which would get it if frontier nodes were simply hung off the current node.
  Hall h;
  const std::vector<int> changed = h.ders.update(frontierCluster(V(9, 0, 0)), h.map, h.coverage);
  ASSERT_EQ(h.ders.regions().size(), 1u);
  const int near = h.add(V(6, 0, 0), V(4.5, -1, -1), V(7.5, 1, 1)).coverage_node;
  const auto r = h.add(V(0, 0, 0), V(-2, -2, -1), V(2, 2, 1), changed);
  ASSERT_EQ(r.added_frontier_nodes.size(), 1u);
  EXPECT_TRUE(h.graph.hasEdge(r.added_frontier_nodes.front(), near));
  EXPECT_FALSE(h.graph.hasEdge(r.added_frontier_nodes.front(), r.coverage_node));
}

TEST(TopologicalMapBuilder, FrontierNodeLosingItsPathIsRemoved) {
  // First nothing is known: the DER is reachable through unknown space. Then a wall is seen
  // between the node and the DER.
  OccupancyMap open;
  OccupancyMap walled;
  std::vector<V> wall;
  for (double y = -5.0; y <= 5.0; y += 0.1) {
    for (double z = -5.0; z <= 5.0; z += 0.1) wall.emplace_back(1.55, y, z);
  }
  walled.insertScan(wall, V(0, 0, 0));
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  TopologicalMapBuilder builder;
  const std::vector<int> changed = ders.update(frontierCluster(V(3, 0, 0)), open, coverage);
  ASSERT_EQ(ders.regions().size(), 1u);
  const int i0 = coverage.add(boxPolyhedron(V(-1, -1, -1), V(1, 1, 1)));
  const auto r0 = builder.addCoverage(V(0, 0, 0), i0, coverage, ders, changed, open, graph);
  ASSERT_EQ(r0.added_frontier_nodes.size(), 1u);
  const int f = r0.added_frontier_nodes.front();

  // Re-linking keeps the node's id (FrontierNodeFromRegion reuses it) and restores its data.
  graph.mutableNode(f)->position = V(50, 50, 50);
  const auto again = builder.updateFrontiers(V(0, 0, 0), ders, changed, open, graph);
  EXPECT_TRUE(again.added_frontier_nodes.empty());
  EXPECT_TRUE(again.removed_frontier_nodes.empty());
  EXPECT_EQ(graph.frontierNodeOfDer(ders.regions().begin()->first), f);
  EXPECT_TRUE(graph.node(f)->position.isApprox(V(3, 0, 0), 1e-6));
  EXPECT_EQ(graph.neighbours(f), std::vector<int>{r0.coverage_node});
  EXPECT_EQ(again.coverage_node, r0.coverage_node);

  const auto r1 = builder.updateFrontiers(V(0, 0, 0), ders, changed, walled, graph);
  EXPECT_TRUE(containsId(r1.removed_frontier_nodes, f));
  EXPECT_EQ(graph.numNodes(NodeKind::Frontier), 0);
}

TEST(TopologicalMapBuilder, FrontierBeyondMaxLinkGetsNoNode) {
  OccupancyMap map;
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  GraphParams params;
  params.max_frontier_link = 2.0;
  TopologicalMapBuilder builder(params);
  const std::vector<int> changed = ders.update(frontierCluster(V(3, 0, 0)), map, coverage);
  ASSERT_EQ(ders.regions().size(), 1u);
  const int i0 = coverage.add(boxPolyhedron(V(-1, -1, -1), V(1, 1, 1)));
  const auto r = builder.addCoverage(V(0, 0, 0), i0, coverage, ders, changed, map, graph);
  EXPECT_TRUE(r.added_frontier_nodes.empty());
  EXPECT_EQ(graph.numNodes(NodeKind::Frontier), 0);
}

TEST(TopologicalMapBuilder, FrontierNodeOfVanishedDerIsRemoved) {
  OccupancyMap map;
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  TopologicalMapBuilder builder;
  const std::vector<int> changed = ders.update(frontierCluster(V(3, 0, 0)), map, coverage);
  const int i0 = coverage.add(boxPolyhedron(V(-1, -1, -1), V(1, 1, 1)));
  const auto r0 = builder.addCoverage(V(0, 0, 0), i0, coverage, ders, changed, map, graph);
  ASSERT_EQ(r0.added_frontier_nodes.size(), 1u);
  const DerSet none;  // every region gone
  const auto r1 = builder.updateFrontiers(V(0, 0, 0), none, {}, map, graph);
  EXPECT_EQ(r1.removed_frontier_nodes, r0.added_frontier_nodes);
  EXPECT_EQ(graph.numNodes(NodeKind::Frontier), 0);
  EXPECT_EQ(graph.numNodes(NodeKind::Coverage), 1);
}


TEST(TopologicalMapBuilder, RegionRoundTheInsideOfABendIsAimedAtTheFreeSpaceBesideIt) {
  // A corridor along x turns into one along y at x = 3…6; the block x < 3, y > 1.5 is the
  // inside of the bend. The region is the block's two faces seen so far, so its centroid lies
  // 1 m into the block, in unknown space: planning into it cannot succeed.
  const Scene scene{Box(V(-6, -1.5, -1.5), V(6, 10, 1.5)), {Box(V(-6, 1.5, -1.5), V(3, 10, 1.5))}};
  OccupancyMap map;
  scan(map, scene, V(0, 0, 0));
  scan(map, scene, V(4.5, 0, 0));
  std::vector<V> points;
  for (double t = 0.0; t <= 4.0 + 1e-9; t += 0.3) {
    for (double z = -1.0; z <= 1.0 + 1e-9; z += 0.5) {
      points.emplace_back(3.0, 1.5 + t, z);  // the block's face toward the y corridor
      points.emplace_back(3.0 - t, 1.5, z);  // and toward the x corridor
    }
  }
  PolyhedronSet coverage;
  DerSet ders;
  TopologicalGraph graph;
  TopologicalMapBuilder builder;
  const std::vector<int> changed = ders.update(points, map, coverage);
  ASSERT_EQ(ders.regions().size(), 1u);
  const V centroid = ders.regions().begin()->second.polyhedron.centroid();
  ASSERT_TRUE(map.isUnknown(centroid));
  ASSERT_TRUE(map.isSphereClear(centroid, builder.params().astar.robot_radius, true));

  const int i0 = coverage.add(boxPolyhedron(V(-1, -1, -1), V(1, 1, 1)));
  const auto r = builder.addCoverage(V(0, 0, 0), i0, coverage, ders, changed, map, graph);
  ASSERT_EQ(r.added_frontier_nodes.size(), 1u);
  const int f = r.added_frontier_nodes.front();
  EXPECT_TRUE(graph.node(f)->position.isApprox(centroid));  // coverage still takes it there
  const auto e = graph.edge(r.coverage_node, f);
  ASSERT_TRUE(e.has_value());
  const V end = e->path.back();
  EXPECT_TRUE(map.isFree(end));  // in the corridor, where the robot can see the faces
  EXPECT_LE((end - centroid).norm(), builder.params().max_target_pull + 0.7);
}

}  // namespace
}  // namespace topex
