#include "topex/planning/graph_maintainer.hpp"

#include <algorithm>

namespace topex {

GraphMaintainer::GraphMaintainer(const GraphParams& params, double track_spacing)
    : builder_(params), track_spacing_(track_spacing) {}

void GraphMaintainer::trackPose(const Eigen::Vector3d& p) {
  if (track_.empty() || (p - track_.back()).norm() >= track_spacing_) track_.push_back(p);
}

void GraphMaintainer::update(const Eigen::Vector3d& p, const DerUpdate& changes,
                             const PolyhedronSet& coverage, const DerSet& ders,
                             const OccupancyMap& map) {
  std::vector<int>& changed = ders_to_link_;
  changed.assign(changes.changed.begin(), changes.changed.end());
  std::erase_if(changed, [&](int id) { return givenUp(id); });

  if (changes.coverage_index >= 0) {  // Alg. 2
    builder_.addCoverage(p, changes.coverage_index, coverage, ders, changed, map, graph_, scratch_,
                         result_);
    const int previous = current_node_;
    current_node_ = result_.coverage_node;
    if (previous >= 0 && previous != current_node_ && graph_.node(previous) != nullptr) {
      // The robot flew from one node's region into another's: that flight is an edge, whether
      // or not their polyhedra overlapped when the later node was made.
      if (track_.empty() || (p - track_.back()).norm() > 1e-9) track_.push_back(p);
      builder_.linkAlongTrack(previous, current_node_, track_, map, graph_);
    }
    if (previous != current_node_) track_.assign(1, p);
    // A new coverage node is a new place to link from: regions that no node could reach
    // before get another try.
    if (!result_.merged) relinkUnlinked(p, ders, map);
  } else if (current_node_ >= 0) {
    builder_.updateFrontiers(p, ders, changed, map, graph_, scratch_, result_);
  }
  for (int der : given_up_) {
    if (std::optional<int> node = graph_.frontierNodeOfDer(der)) graph_.removeNode(*node);
  }
}

void GraphMaintainer::giveUp(int der) {
  given_up_.insert(der);
  if (std::optional<int> node = graph_.frontierNodeOfDer(der)) graph_.removeNode(*node);
}

void GraphMaintainer::relinkUnlinked(const Eigen::Vector3d& p, const DerSet& ders,
                                     const OccupancyMap& map) {
  std::vector<int>& unlinked = ders_to_link_;
  unlinked.clear();
  for (const auto& [id, der] : ders.regions()) {
    if (givenUp(id) || graph_.frontierNodeOfDer(id)) continue;
    if ((der.polyhedron.centroid() - p).norm() <= builder_.params().max_frontier_link) {
      unlinked.push_back(id);
    }
  }
  if (!unlinked.empty()) {
    builder_.updateFrontiers(p, ders, unlinked, map, graph_, scratch_, result_);
  }
}

bool GraphMaintainer::linkAllRegions(const DerSet& ders, const OccupancyMap& map) {
  for (const auto& [id, der] : ders.regions()) {
    if (givenUp(id) || graph_.frontierNodeOfDer(id)) continue;
    ders_to_link_.assign(1, id);
    builder_.updateFrontiers(der.polyhedron.centroid(), ders, ders_to_link_, map, graph_, scratch_,
                             result_);
    if (!graph_.frontierNodeOfDer(id)) given_up_.insert(id);
  }
  return graph_.numNodes(NodeKind::Frontier) > 0;
}

GraphMaintainer::State GraphMaintainer::state() const {
  return State{std::make_shared<const TopologicalGraph>(graph_), current_node_, track_, given_up_};
}

void GraphMaintainer::restore(const State& state) {
  graph_ = state.graph ? *state.graph : TopologicalGraph{};
  current_node_ = state.current_node;
  track_ = state.track;
  given_up_ = state.given_up;
}

}  // namespace topex
