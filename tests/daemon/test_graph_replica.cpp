// The planning stage's graph replica: edits land on it at once, go out once, survive a graph
// published before the graph stage saw them, and stop being re-applied once it has.

#include <gtest/gtest.h>

#include "topex/daemon/graph_replica.hpp"

#include <memory>

namespace topex::daemon {
namespace {

// Two coverage nodes joined by an edge, each with a frontier node (DERs 7 and 8).
TopologicalGraph twoRooms() {
  TopologicalGraph g;
  const int a = g.addCoverageNode({0, 0, 0}, 0);
  const int b = g.addCoverageNode({5, 0, 0}, 1);
  g.addEdge(a, b, 5.0, {{0, 0, 0}, {5, 0, 0}});
  const int f7 = g.addFrontierNode(7, {0, 3, 0}, 1.0);
  const int f8 = g.addFrontierNode(8, {5, 3, 0}, 1.0);
  g.addEdge(a, f7, 3.0, {{0, 0, 0}, {0, 3, 0}});
  g.addEdge(b, f8, 3.0, {{5, 0, 0}, {5, 3, 0}});
  return g;
}

TEST(GraphReplica, EditsApplyAtOnceAndGoOutOnceInOrder) {
  const TopologicalGraph g = twoRooms();
  GraphReplica r;
  r.reset(g, 0, 0);
  EXPECT_EQ(r.currentNode(), 0);
  r.removeEdge(0, 1);
  r.giveUp(7);
  EXPECT_FALSE(r.graph().hasEdge(0, 1));
  EXPECT_FALSE(r.graph().frontierNodeOfDer(7));
  EXPECT_TRUE(g.hasEdge(0, 1)) << "the published graph is not touched";
  ASSERT_EQ(r.outbox().size(), 2u);
  EXPECT_EQ(r.outbox()[0].kind, GraphEdit::Kind::RemoveEdge);
  EXPECT_EQ(r.outbox()[0].seq, 1u);
  EXPECT_EQ(r.outbox()[1].kind, GraphEdit::Kind::GiveUp);
  EXPECT_EQ(r.outbox()[1].a, 7);
  EXPECT_EQ(r.outbox()[1].seq, 2u);
}

TEST(GraphReplica, AGraphPublishedBeforeTheEditsArrivedGetsThemAgain) {
  const TopologicalGraph g = twoRooms();
  GraphReplica r;
  r.reset(g, 0, 0);
  const int f8 = *g.frontierNodeOfDer(8);
  r.removeNode(f8);
  r.outbox().clear();
  // The graph stage published again without having seen edit 1: the node must stay off.
  r.reset(g, 1, 0);
  EXPECT_EQ(r.currentNode(), 1);
  EXPECT_EQ(r.graph().node(f8), nullptr);
  EXPECT_TRUE(r.outbox().empty()) << "re-applied edits are not sent twice";
  // Once it has applied edit 1, its graph is the truth: a node it brought back stays.
  r.reset(g, 1, 1);
  EXPECT_NE(r.graph().node(f8), nullptr);
}

TEST(GraphReplica, TheSamePublishedGraphAgainKeepsTheEditsUntilItAcknowledgesThem) {
  // The graph stage sends its last graph again when a period changed nothing.
  const auto g = std::make_shared<const TopologicalGraph>(twoRooms());
  GraphReplica r;
  r.reset(g, 0, 0);
  const int f8 = *g->frontierNodeOfDer(8);
  r.removeNode(f8);
  r.outbox().clear();
  r.reset(g, 1, 0);
  EXPECT_EQ(r.currentNode(), 1);
  EXPECT_EQ(r.graph().node(f8), nullptr) << "the edit the graph stage has not seen stays made";
  // The same graph, now acknowledging edit 1: it is the truth again (it still has the node),
  // so the replica must be copied from it, not kept.
  r.reset(g, 1, 1);
  EXPECT_NE(r.graph().node(f8), nullptr);
  // A copy of a graph is another publication even when equal.
  r.removeNode(f8);
  r.reset(std::make_shared<const TopologicalGraph>(*g), 0, 1);
  EXPECT_EQ(r.graph().node(f8), nullptr) << "edit 2 is pending on the new graph";
  r.reset(g, 0, 2);
  EXPECT_NE(r.graph().node(f8), nullptr);
}

TEST(GraphReplica, LinkAllRegionsIsDeferredToTheGraphStage) {
  TopologicalGraph g;
  g.addCoverageNode({0, 0, 0}, 0);
  GraphReplica r;
  r.reset(g, 0, 0);
  EXPECT_FALSE(r.linkAllRegions());
  EXPECT_TRUE(r.relinkPending());
  EXPECT_FALSE(r.linkAllRegions());
  EXPECT_EQ(r.outbox().size(), 1u) << "one request while one is on its way";
  r.reset(g, 0, 1);
  EXPECT_FALSE(r.relinkPending()) << "the graph published after the request shows its result";
}

TEST(GraphReplica, ARelinkAnsweredWithNoFrontierNodeSaysThereIsNothingLeft) {
  // The planner asks for a relink every period it finds no frontier node, so one is always on
  // its way; the planning stage tells "nothing left" by the last answered one.
  TopologicalGraph empty;
  empty.addCoverageNode({0, 0, 0}, 0);
  GraphReplica r;
  r.reset(empty, 0, 0);
  EXPECT_FALSE(r.relinkFoundNothing()) << "nothing asked yet";
  r.linkAllRegions();
  EXPECT_FALSE(r.relinkFoundNothing()) << "asked, not answered";
  r.reset(empty, 0, 1);
  EXPECT_TRUE(r.relinkFoundNothing());
  r.linkAllRegions();  // asked again: the last answer still holds
  EXPECT_TRUE(r.relinkPending());
  EXPECT_TRUE(r.relinkFoundNothing());
  r.reset(twoRooms(), 0, 2);  // a region came back
  EXPECT_FALSE(r.relinkFoundNothing());
}

}  // namespace
}  // namespace topex::daemon
