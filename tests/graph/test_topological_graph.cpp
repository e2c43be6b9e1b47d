#include "topex/graph/topological_graph.hpp"

#include <gtest/gtest.h>

#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;

TEST(TopologicalGraph, IdsComeFromOneCounterAcrossKinds) {
  TopologicalGraph g;
  const int c0 = g.addCoverageNode(V(0, 0, 0), 0);
  const int f0 = g.addFrontierNode(7, V(1, 0, 0), 3.0);
  const int c1 = g.addCoverageNode(V(2, 0, 0), 1);
  EXPECT_EQ(c0, 0);
  EXPECT_EQ(f0, 1);
  EXPECT_EQ(c1, 2);
  g.removeNode(f0);
  // Removed ids are never reused.
  EXPECT_EQ(g.addFrontierNode(8, V(3, 0, 0), 1.0), 3);

  ASSERT_NE(g.node(c0), nullptr);
  EXPECT_EQ(g.node(c0)->kind, NodeKind::Coverage);
  EXPECT_EQ(g.node(c0)->polyhedra, std::vector<int>{0});
  EXPECT_EQ(g.node(3)->kind, NodeKind::Frontier);
  EXPECT_EQ(g.node(3)->der_id, 8);
  EXPECT_DOUBLE_EQ(g.node(3)->volume, 1.0);
  EXPECT_EQ(g.node(f0), nullptr);
  EXPECT_EQ(g.numNodes(NodeKind::Coverage), 2);
  EXPECT_EQ(g.numNodes(NodeKind::Frontier), 1);
  EXPECT_EQ(g.nodesOfKind(NodeKind::Coverage), (std::vector<int>{c0, c1}));
}

TEST(TopologicalGraph, EdgesAreUndirectedWithOrientedPaths) {
  TopologicalGraph g;
  const int a = g.addCoverageNode(V(0, 0, 0), 0);
  const int b = g.addCoverageNode(V(4, 0, 0), 1);
  const int c = g.addCoverageNode(V(4, 4, 0), 2);
  g.addEdge(a, b, 4.5, {V(0, 0, 0), V(2, 1, 0), V(4, 0, 0)});
  g.addEdge(b, c, 4.0, {V(4, 0, 0), V(4, 4, 0)});

  EXPECT_TRUE(g.hasEdge(a, b));
  EXPECT_TRUE(g.hasEdge(b, a));
  EXPECT_FALSE(g.hasEdge(a, c));

  const auto ab = g.edge(a, b);
  ASSERT_TRUE(ab.has_value());
  EXPECT_EQ(ab->a, a);
  EXPECT_EQ(ab->b, b);
  EXPECT_DOUBLE_EQ(ab->cost, 4.5);
  ASSERT_EQ(ab->path.size(), 3u);
  EXPECT_TRUE(ab->path.front().isApprox(V(0, 0, 0)));
  EXPECT_TRUE(ab->path.back().isApprox(V(4, 0, 0)));

  const auto ba = g.edge(b, a);
  ASSERT_TRUE(ba.has_value());
  EXPECT_EQ(ba->a, b);
  EXPECT_EQ(ba->b, a);
  EXPECT_DOUBLE_EQ(ba->cost, 4.5);
  ASSERT_EQ(ba->path.size(), 3u);
  EXPECT_TRUE(ba->path.front().isApprox(V(4, 0, 0)));
  EXPECT_TRUE(ba->path[1].isApprox(V(2, 1, 0)));
  EXPECT_TRUE(ba->path.back().isApprox(V(0, 0, 0)));

  EXPECT_FALSE(g.edge(a, c).has_value());
  EXPECT_EQ(g.edges().size(), 2u);
  EXPECT_EQ(g.neighbours(b), (std::vector<int>{a, c}));

  // Replacing an edge added from the other side re-orients it.
  g.addEdge(b, a, 4.0, {V(4, 0, 0), V(0, 0, 0)});
  EXPECT_EQ(g.edges().size(), 2u);
  EXPECT_DOUBLE_EQ(g.edge(a, b)->cost, 4.0);
  EXPECT_TRUE(g.edge(a, b)->path.front().isApprox(V(0, 0, 0)));

  g.removeEdge(b, a);
  EXPECT_FALSE(g.hasEdge(a, b));
  EXPECT_FALSE(g.hasEdge(b, a));
  EXPECT_EQ(g.neighbours(a), std::vector<int>{});
  EXPECT_EQ(g.edges().size(), 1u);
}

TEST(TopologicalGraph, RemoveNodeDropsItsEdgesAndDerIndex) {
  TopologicalGraph g;
  const int a = g.addCoverageNode(V(0, 0, 0), 0);
  const int b = g.addCoverageNode(V(4, 0, 0), 1);
  const int f = g.addFrontierNode(5, V(8, 0, 0), 2.0);
  g.addEdge(a, b, 4.0, {V(0, 0, 0), V(4, 0, 0)});
  g.addEdge(b, f, 4.0, {V(4, 0, 0), V(8, 0, 0)});
  ASSERT_EQ(g.frontierNodeOfDer(5), f);

  g.removeNode(f);
  EXPECT_FALSE(g.frontierNodeOfDer(5).has_value());
  EXPECT_FALSE(g.hasEdge(b, f));
  EXPECT_EQ(g.neighbours(b), std::vector<int>{a});

  g.removeNode(b);
  EXPECT_EQ(g.node(b), nullptr);
  EXPECT_TRUE(g.neighbours(a).empty());
  EXPECT_TRUE(g.edges().empty());
  g.removeNode(42);  // unknown: no-op
  EXPECT_EQ(g.nodes().size(), 1u);
}

TEST(TopologicalGraph, FrontierNodeOfDerTracksTheLatestNode) {
  TopologicalGraph g;
  const int f1 = g.addFrontierNode(3, V(1, 0, 0), 1.0);
  const int f2 = g.addFrontierNode(3, V(2, 0, 0), 2.0);
  EXPECT_NE(f1, f2);
  EXPECT_EQ(g.frontierNodeOfDer(3), f2);
  // One node per DER.
  EXPECT_EQ(g.numNodes(NodeKind::Frontier), 1);
  EXPECT_EQ(g.node(f1), nullptr);
}

TEST(TopologicalGraph, NodesWithinIsNearestFirstAndFiltersKind) {
  TopologicalGraph g;
  const int far = g.addCoverageNode(V(5, 0, 0), 0);
  const int near = g.addCoverageNode(V(0, 1, 0), 1);
  const int mid = g.addCoverageNode(V(0, 0, -3), 2);
  g.addCoverageNode(V(10, 0, 0), 3);             // outside the radius
  g.addFrontierNode(0, V(0.5, 0, 0), 1.0);       // wrong kind
  const auto within = g.nodesWithin(V(0, 0, 0), 6.0, NodeKind::Coverage);
  EXPECT_EQ(within, (std::vector<int>{near, mid, far}));
  EXPECT_EQ(g.nodesWithin(V(0, 0, 0), 6.0, NodeKind::Frontier).size(), 1u);
  EXPECT_TRUE(g.nodesWithin(V(0, 0, 0), 0.5, NodeKind::Coverage).empty());
}

TEST(TopologicalGraph, MutableNodeEditsInPlace) {
  TopologicalGraph g;
  const int a = g.addCoverageNode(V(0, 0, 0), 0);
  g.mutableNode(a)->polyhedra.push_back(4);
  EXPECT_EQ(g.node(a)->polyhedra, (std::vector<int>{0, 4}));
  EXPECT_EQ(g.mutableNode(99), nullptr);
}

TEST(TopologicalGraph, AssignCopiesAndKeepsTheStorageOfWhatBothGraphsHave) {
  TopologicalGraph live;
  const int a = live.addCoverageNode(V(0, 0, 0), 0);
  const int f = live.addFrontierNode(3, V(0, 4, 0), 2.0);
  const int g = live.addFrontierNode(4, V(4, 0, 0), 1.0);
  live.addEdge(a, f, 4.0, {V(0, 0, 0), V(0, 2, 0), V(0, 4, 0)});
  live.addEdge(a, g, 4.0, {V(0, 0, 0), V(4, 0, 0)});
  TopologicalGraph snapshot;
  snapshot.assign(live);
  EXPECT_TRUE(snapshot == live);
  const GraphNode* node_before = snapshot.node(a);
  const Eigen::Vector3d* path_before = snapshot.edge(a, f)->path.data();
  (void)path_before;

  // The live graph moves on: a waypoint moves, a region goes, another comes.
  live.addEdge(a, f, 4.1, {V(0, 0, 0), V(0.1, 2, 0), V(0, 4, 0)});
  live.removeNode(g);
  const int h = live.addFrontierNode(5, V(-4, 0, 0), 3.0);
  live.addEdge(a, h, 4.0, {V(0, 0, 0), V(-4, 0, 0)});
  live.mutableNode(a)->polyhedra.push_back(1);
  snapshot.assign(live);
  EXPECT_TRUE(snapshot == live);
  EXPECT_EQ(snapshot.node(a), node_before) << "the node both have kept its map node";
  EXPECT_EQ(snapshot.node(g), nullptr);
  EXPECT_EQ(snapshot.frontierNodeOfDer(5), h);
  EXPECT_FALSE(snapshot.frontierNodeOfDer(4));
  EXPECT_EQ(snapshot.nextId(), live.nextId());
  // Assigned into an emptier graph and back: still equal both ways.
  TopologicalGraph empty;
  snapshot.assign(empty);
  EXPECT_TRUE(snapshot == empty);
  EXPECT_EQ(snapshot.numNodes(NodeKind::Coverage), 0);
}

TEST(TopologicalGraph, EqualityIsNodesEdgesPathsAndTheNextId) {
  const auto build = [] {
    TopologicalGraph g;
    const int a = g.addCoverageNode({0, 0, 0}, 0);
    const int f = g.addFrontierNode(3, {0, 4, 0}, 2.0);
    g.addEdge(a, f, 4.0, {{0, 0, 0}, {0, 2, 0}, {0, 4, 0}});
    return g;
  };
  const TopologicalGraph g = build();
  EXPECT_TRUE(build() == g);

  TopologicalGraph moved_point = build();
  moved_point.addEdge(0, 1, 4.0, {{0, 0, 0}, {0, 2, 1e-9}, {0, 4, 0}});
  EXPECT_FALSE(moved_point == g) << "one waypoint of one path moved";

  TopologicalGraph other_volume = build();
  other_volume.mutableNode(1)->volume = 2.5;
  EXPECT_FALSE(other_volume == g);

  TopologicalGraph removed_and_readded = build();
  removed_and_readded.removeNode(1);
  const int f = removed_and_readded.addFrontierNode(3, {0, 4, 0}, 2.0);
  removed_and_readded.addEdge(0, f, 4.0, {{0, 0, 0}, {0, 2, 0}, {0, 4, 0}});
  EXPECT_FALSE(removed_and_readded == g) << "the same region under a new node id";
}

}  // namespace
}  // namespace topex
