// The graph stage's scratch paths (STYLE.md rule 7: the topex-graph thread re-links the changed
// regions every period): a cylinder A* query on a reused CylinderAstarScratch gives the plain
// function's path whatever the scratch held before, and once the scratch has held a search that
// large, a query allocates nothing; the same for the frontier links of Algorithm 2 on a
// GraphScratch, and for re-linking a frontier node to the coverage node it had.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <memory>
#include <string>
#include <vector>

#include "../mapping/synthetic_world.hpp"
#include "hall_maps.hpp"
#include "topex/frontier/der_set.hpp"
#include "topex/geometry/convex_polyhedron.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/graph/cylinder_astar.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/graph/topological_map_builder.hpp"
#include "topex_rt/alloc_counter.hpp"

namespace topex {
namespace {

using Eigen::Vector3d;
using test::SyntheticWorld;


struct Query {
  std::string name;
  const OccupancyMap* map;
  Vector3d start, goal;
  CylinderAstarParams params;
};

void expectSamePath(const Path& expected, const Path& got) {
  ASSERT_EQ(got.waypoints.size(), expected.waypoints.size());
  for (std::size_t w = 0; w < got.waypoints.size(); ++w) {
    for (int a = 0; a < 3; ++a) {
      ASSERT_EQ(got.waypoints[w][a], expected.waypoints[w][a]) << "waypoint " << w << " axis " << a;
    }
  }
  if (std::isinf(expected.cost)) {
    EXPECT_TRUE(std::isinf(got.cost));
  } else {
    EXPECT_EQ(got.cost, expected.cost);
  }
}

class CylinderAstarScratchTest : public test::HallMapsTest {
 protected:
  // Found paths, searches that exhaust the cylinder or hit max_expansions (both leave states on
  // the open list), unknown space, the slope rule's per-state cache, and degenerate input.
  static std::vector<Query> queries() {
    const Vector3d o(0, 0, 0), far(20, 0, 0);
    CylinderAstarParams thin;
    thin.radius_factor = 0.05;
    CylinderAstarParams bounded;
    bounded.max_expansions = 200;
    CylinderAstarParams known;
    known.allow_unknown = false;
    CylinderAstarParams body;
    body.body_radius = 0.6;
    body.body_range = 6.0;
    return {
        {"straight", open_.get(), o, far, {}},
        {"gap detour", gap_.get(), o, far, {}},
        {"gap outside the cylinder", gap_.get(), o, far, thin},
        {"expansion bound", gap_.get(), o, far, bounded},
        {"goal in unknown space", partial_.get(), o, far, {}},
        {"unknown not allowed", partial_.get(), o, far, known},
        {"climb near unknown", partial_.get(), Vector3d(1, 0, -1), Vector3d(6, 1, 1.2), body},
        {"start by a wall", open_.get(), Vector3d(2, -5.7, 0), Vector3d(10, -3, 0), {}},
        {"within tolerance", open_.get(), Vector3d(1, 1, 0), Vector3d(1.3, 1, 0), {}},
        {"start is goal", open_.get(), Vector3d(4, 2, 0), Vector3d(4, 2, 0), {}},
        {"not finite", open_.get(), Vector3d(std::nan(""), 0, 0), far, {}},
    };
  }
};

TEST_F(CylinderAstarScratchTest, GivesThePlainFunctionsPathWhateverTheScratchHeld) {
  const std::vector<Query> qs = queries();
  std::vector<Path> plain;
  for (const Query& q : qs) plain.push_back(cylinderAstar(*q.map, q.start, q.goal, q.params));
  ASSERT_TRUE(plain[1].found());
  ASSERT_FALSE(plain[2].found());
  ASSERT_FALSE(plain[3].found());
  // One scratch and one output through the queries forwards, backwards, and each after the
  // largest search (its node table grown far beyond a small query's).
  std::vector<std::size_t> order;
  for (std::size_t k = 0; k < qs.size(); ++k) order.push_back(k);
  for (std::size_t k = qs.size(); k-- > 0;) order.push_back(k);
  for (std::size_t k = 0; k < qs.size(); ++k) {
    order.push_back(1);
    order.push_back(k);
  }
  CylinderAstarScratch scratch;
  Path out;
  for (std::size_t k : order) {
    const Query& q = qs[k];
    SCOPED_TRACE(q.name);
    const bool found = cylinderAstar(*q.map, q.start, q.goal, q.params, scratch, out);
    EXPECT_EQ(found, out.found());
    expectSamePath(plain[k], out);
  }
}

TEST_F(CylinderAstarScratchTest, RepeatedQueryAllocatesNothing) {
  CylinderAstarScratch scratch;
  Path out;
  for (const Query& q : queries()) {
    SCOPED_TRACE(q.name);
    (void)cylinderAstar(*q.map, q.start, q.goal, q.params, scratch, out);
    const Path first = out;
    const rt::alloc_counter::Scope scope;
    (void)cylinderAstar(*q.map, q.start, q.goal, q.params, scratch, out);
    EXPECT_EQ(scope.allocations(), 0u);
    expectSamePath(first, out);
  }
}

TEST_F(CylinderAstarScratchTest, SmallerQueriesAfterTheLargestAllocateNothing) {
  const std::vector<Query> qs = queries();
  CylinderAstarScratch scratch;
  Path out;
  for (const Query& q : qs) (void)cylinderAstar(*q.map, q.start, q.goal, q.params, scratch, out);
  const rt::alloc_counter::Scope scope;
  for (const Query& q : qs) (void)cylinderAstar(*q.map, q.start, q.goal, q.params, scratch, out);
  EXPECT_EQ(scope.allocations(), 0u);
}

// ---- TopologicalGraph::setOnlyEdge ----

const std::vector<Vector3d> kPath{{0, 0, 0}, {1, 0.5, 0}, {2, 0, 0.25}};

// Coverage nodes 0, 1, 2 and frontier node 3; edges 0–1, 1–3, 2–3.
TopologicalGraph smallGraph() {
  TopologicalGraph g;
  for (int k = 0; k < 3; ++k) g.addCoverageNode(Vector3d(3.0 * k, 0, 0), k);
  g.addFrontierNode(7, Vector3d(3, 3, 0), 2.0);
  g.addEdge(0, 1, 3.0, {{0, 0, 0}, {3, 0, 0}});
  g.addEdge(1, 3, 3.5, {{3, 0, 0}, {3, 1, 0}, {3, 3, 0}});
  g.addEdge(2, 3, 4.5, {{6, 0, 0}, {3, 3, 0}});
  return g;
}

TEST(SetOnlyEdge, IsRemovingEveryEdgeOfTheNodeThenAddingOne) {
  // a: an old neighbour, a new one, a coverage node's neighbour, a missing node, b itself.
  for (const auto& [a, b] : {std::pair{1, 3}, {0, 3}, {2, 3}, {3, 1}, {9, 3}, {3, 3}}) {
    SCOPED_TRACE(testing::Message() << a << "-" << b);
    TopologicalGraph expected = smallGraph();
    for (int other : expected.neighbours(b)) expected.removeEdge(b, other);
    expected.addEdge(a, b, 2.5, kPath);
    TopologicalGraph got = smallGraph();
    got.setOnlyEdge(a, b, 2.5, kPath);
    EXPECT_TRUE(got == expected);
    EXPECT_EQ(got.edges(), expected.edges());
  }
}

TEST(SetOnlyEdge, RelinkingToTheSameNodeAllocatesNothing) {
  TopologicalGraph g = smallGraph();
  g.setOnlyEdge(1, 3, 2.5, kPath);
  const std::vector<Vector3d> moved{{0, 0, 0}, {1, 0.7, 0}, {2.1, 0, 0.3}};
  const rt::alloc_counter::Scope scope;
  g.setOnlyEdge(1, 3, 2.6, moved);
  EXPECT_EQ(scope.allocations(), 0u);
  ASSERT_TRUE(g.edge(3, 1).has_value());
  EXPECT_EQ(g.edge(3, 1)->path.front(), moved.back());
  EXPECT_EQ(g.edge(1, 3)->cost, 2.6);
}

// ---- the frontier links of Algorithm 2 ----

ConvexPolyhedron boxPolyhedron(const Vector3d& lo, const Vector3d& hi) {
  std::vector<Vector3d> corners;
  for (int i = 0; i < 8; ++i) {
    corners.emplace_back((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(),
                         (i & 4) ? hi.z() : lo.z());
  }
  return *ConvexPolyhedron::fromPoints(corners);
}

// Frontier points filling a cube of half-size 0.6 around c: one DER centred at c.
void addCluster(const Vector3d& c, std::vector<Vector3d>& pts) {
  for (double x = -0.6; x <= 0.61; x += 0.3) {
    for (double y = -0.6; y <= 0.61; y += 0.3) {
      for (double z = -0.6; z <= 0.61; z += 0.3) pts.push_back(c + Vector3d(x, y, z));
    }
  }
}

void expectSameResult(const TopologicalMapBuilder::Result& expected,
                      const TopologicalMapBuilder::Result& got) {
  EXPECT_EQ(got.coverage_node, expected.coverage_node);
  EXPECT_EQ(got.merged, expected.merged);
  EXPECT_EQ(got.added_frontier_nodes, expected.added_frontier_nodes);
  EXPECT_EQ(got.removed_frontier_nodes, expected.removed_frontier_nodes);
}

TEST_F(CylinderAstarScratchTest, FrontierLinksOnAScratchAreThePlainOnesAndReuseIt) {
  // Regions on both sides of the gapped wall, one behind a node's back, one out of reach.
  std::vector<Vector3d> pts;
  for (const Vector3d& c : {Vector3d(6, -3, 0), Vector3d(14, 3.5, 0), Vector3d(18, -4, 0.5),
                            Vector3d(-2, 4, 0), Vector3d(60, 0, 0)}) {
    addCluster(c, pts);
  }
  DerParams separate;
  separate.merge_search_radius = 1.0;  // five regions, not merged along lines of sight
  DerSet ders(separate);
  const PolyhedronSet no_coverage;
  const std::vector<int> changed = ders.update(pts, *gap_, no_coverage);
  ASSERT_EQ(ders.regions().size(), 5u);
  PolyhedronSet coverage;
  const int i0 = coverage.add(boxPolyhedron(Vector3d(-1, -1, -1), Vector3d(1, 1, 1)));
  const int i1 = coverage.add(boxPolyhedron(Vector3d(3, -1, -1), Vector3d(5, 1, 1)));
  const int i2 = coverage.add(boxPolyhedron(Vector3d(3.5, -0.5, -0.5), Vector3d(4.5, 0.5, 0.5)));

  TopologicalMapBuilder plain_builder;
  TopologicalMapBuilder scratch_builder;
  TopologicalGraph plain;
  TopologicalGraph reused;
  GraphScratch scratch;
  TopologicalMapBuilder::Result out;
  // A new node, a second new node, one that merges into it, then frontier-only periods.
  const auto step = [&](const std::string& what, auto plain_call, auto scratch_call) {
    SCOPED_TRACE(what);
    const TopologicalMapBuilder::Result expected = plain_call();
    scratch_call();
    expectSameResult(expected, out);
    EXPECT_TRUE(reused == plain);
  };
  for (const auto& [p, index] : {std::pair{Vector3d(0, 0, 0), i0}, {Vector3d(4, 0, 0), i1},
                                 {Vector3d(4.2, 0, 0), i2}}) {
    step(
        "addCoverage",
        [&] { return plain_builder.addCoverage(p, index, coverage, ders, changed, *gap_, plain); },
        [&] {
          scratch_builder.addCoverage(p, index, coverage, ders, changed, *gap_, reused, scratch,
                                      out);
        });
  }
  ASSERT_GE(plain.numNodes(NodeKind::Frontier), 3);
  const Vector3d p(4.2, 0, 0);
  for (int period = 0; period < 3; ++period) {
    step(
        "updateFrontiers",
        [&] { return plain_builder.updateFrontiers(p, ders, changed, *gap_, plain); },
        [&] { scratch_builder.updateFrontiers(p, ders, changed, *gap_, reused, scratch, out); });
  }

  // The held vehicle's period: the same regions re-linked to the nodes they had.
  const TopologicalGraph before = reused;
  const rt::alloc_counter::Scope scope;
  scratch_builder.updateFrontiers(p, ders, changed, *gap_, reused, scratch, out);
  EXPECT_EQ(scope.allocations(), 0u);
  EXPECT_TRUE(reused == before);
}

}  // namespace
}  // namespace topex
