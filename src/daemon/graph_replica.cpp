#include "topex/daemon/graph_replica.hpp"

#include <cassert>

#include <algorithm>

namespace topex::daemon {

void GraphReplica::reset(const std::shared_ptr<const TopologicalGraph>& graph, int current_node,
                         std::uint64_t applied) {
  assert(graph);
  if (graph == source_ && applied <= applied_) {
    current_node_ = current_node;
    return;
  }
  reset(*graph, current_node, applied);
  source_ = graph;
}

void GraphReplica::reset(const TopologicalGraph& graph, int current_node, std::uint64_t applied) {
  source_.reset();
  // Not operator=: copying a map of maps rebuilds every inner map's nodes, about a hundred
  // allocations a period on the planning thread; assign keeps the nodes of the ids both have.
  graph_.assign(graph);
  current_node_ = current_node;
  applied_ = std::max(applied_, applied);
  while (!pending_.empty() && pending_.front().seq <= applied_) pending_.pop_front();
  if (graph_.numNodes(NodeKind::Frontier) > 0) {
    relink_found_nothing_ = false;
  } else if (last_relink_seq_ > 0 && applied_ >= last_relink_seq_) {
    relink_found_nothing_ = true;
  }
  for (const GraphEdit& edit : pending_) apply(edit);
}

void GraphReplica::apply(const GraphEdit& edit) {
  switch (edit.kind) {
    case GraphEdit::Kind::RemoveNode: graph_.removeNode(edit.a); break;
    case GraphEdit::Kind::RemoveEdge: graph_.removeEdge(edit.a, edit.b); break;
    case GraphEdit::Kind::GiveUp:
      if (std::optional<int> node = graph_.frontierNodeOfDer(edit.a)) graph_.removeNode(*node);
      break;
    case GraphEdit::Kind::LinkAllRegions: break;
  }
}

void GraphReplica::record(GraphEdit edit) {
  edit.seq = next_seq_++;
  apply(edit);
  pending_.push_back(edit);
  outbox_.push_back(edit);
}

void GraphReplica::removeNode(int node) { record({GraphEdit::Kind::RemoveNode, node, -1, 0}); }

void GraphReplica::removeEdge(int a, int b) { record({GraphEdit::Kind::RemoveEdge, a, b, 0}); }

void GraphReplica::giveUp(int der) { record({GraphEdit::Kind::GiveUp, der, -1, 0}); }

bool GraphReplica::linkAllRegions() {
  if (!relinkPending()) {
    record({GraphEdit::Kind::LinkAllRegions, -1, -1, 0});
    last_relink_seq_ = next_seq_ - 1;
  }
  return false;
}

bool GraphReplica::relinkPending() const {
  return std::any_of(pending_.begin(), pending_.end(), [](const GraphEdit& e) {
    return e.kind == GraphEdit::Kind::LinkAllRegions;
  });
}

}  // namespace topex::daemon
