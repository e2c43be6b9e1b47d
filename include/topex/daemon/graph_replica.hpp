#pragma once
// The planning stage's copy of the topological graph: it plans on it, edits it where a plan
// failed, and sends each edit back to the graph stage, whose graph stays the one that counts.

#include "topex/graph/topological_graph.hpp"
#include "topex/planning/graph_access.hpp"

#include <cstdint>
#include <deque>
#include <memory>
#include <vector>

namespace topex::daemon {

// One edit of the planner's, in the order made.
struct GraphEdit {
  enum class Kind : std::uint8_t { RemoveNode, RemoveEdge, GiveUp, LinkAllRegions };
  Kind kind = Kind::RemoveNode;
  int a = -1;  // node (RemoveNode), first node (RemoveEdge), DER (GiveUp)
  int b = -1;  // second node (RemoveEdge)
  std::uint64_t seq = 0;  // from 1, per replica
};

class GraphReplica final : public GraphAccess {
 public:
  // A graph published by the graph stage after it applied our edits up to seq `applied`: it
  // becomes the replica, with the edits it has not seen yet made again on it, so a region the
  // planner set aside does not come back for a period.
  void reset(const TopologicalGraph& graph, int current_node, std::uint64_t applied);
  // The same for a published graph: when it is the one the replica was last reset from and it
  // acknowledges no further edits, the replica is already that graph with its pending edits
  // made, so nothing is copied (the graph stage publishes its last graph again when unchanged).
  void reset(const std::shared_ptr<const TopologicalGraph>& graph, int current_node,
             std::uint64_t applied);

  const TopologicalGraph& graph() const override { return graph_; }
  int currentNode() const override { return current_node_; }
  void removeNode(int node) override;
  void removeEdge(int a, int b) override;
  void giveUp(int der) override;
  // Deferred: the request goes to the graph stage, which has the regions and the map; false
  // until the graph it publishes after that shows the result.
  bool linkAllRegions() override;

  // Edits made since the last call, to send to the graph stage.
  std::vector<GraphEdit>& outbox() { return outbox_; }
  // True while a link-all request is on its way or not yet reflected in the replica.
  bool relinkPending() const;
  // True when the graph stage has answered a link-all request and the graph it published after
  // it still had no frontier node: the planner asks again every period it finds none, so one is
  // always pending, and this is how the planning stage knows there is nothing left to link.
  bool relinkFoundNothing() const { return relink_found_nothing_; }
  std::uint64_t applied() const { return applied_; }

 private:
  void apply(const GraphEdit& edit);
  void record(GraphEdit edit);

  TopologicalGraph graph_;
  std::shared_ptr<const TopologicalGraph> source_;  // what graph_ was last copied from
  int current_node_ = -1;
  std::uint64_t next_seq_ = 1;
  std::uint64_t applied_ = 0;
  std::deque<GraphEdit> pending_;  // sent, not yet in a published graph
  std::uint64_t last_relink_seq_ = 0;  // the last link-all request's seq (0: none yet)
  bool relink_found_nothing_ = false;
  std::vector<GraphEdit> outbox_;
};

}  // namespace topex::daemon
