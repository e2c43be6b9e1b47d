#pragma once
// The graph-maintenance stage: Algorithm 2 on each period's coverage and DER changes, edges
// along the flown track, and the regions the planner gave up kept off the graph.

#include "topex/frontier/der_set.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/graph/topological_map_builder.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/der_tracker.hpp"

#include <Eigen/Core>

#include <memory>
#include <set>
#include <vector>

namespace topex {

class GraphMaintainer {
 public:
  // What a checkpoint keeps of this stage (the builder holds only parameters). The graph is
  // shared: the staged pipeline publishes an immutable copy every period anyway.
  struct State {
    std::shared_ptr<const TopologicalGraph> graph;
    int current_node = -1;
    std::vector<Eigen::Vector3d> track;
    std::set<int> given_up;
  };

  // `track_spacing`: m between the kept samples of the flown track.
  GraphMaintainer(const GraphParams& params, double track_spacing);

  // Every pose the robot reports: the track since the current node became current.
  void trackPose(const Eigen::Vector3d& p);

  // One planning period at p: the period's DER changes (and new coverage polyhedron, if any)
  // into the graph.
  void update(const Eigen::Vector3d& p, const DerUpdate& changes, const PolyhedronSet& coverage,
              const DerSet& ders, const OccupancyMap& map);

  // The planner's edits. A given-up region's node goes and never comes back.
  void giveUp(int der);
  void removeNode(int node) { graph_.removeNode(node); }
  void removeEdge(int a, int b) { graph_.removeEdge(a, b); }
  // Before completion is declared: every region not given up gets one more link attempt from
  // the coverage nodes around it; those that still get none are given up. True when any
  // frontier node is left.
  bool linkAllRegions(const DerSet& ders, const OccupancyMap& map);

  const TopologicalGraph& graph() const { return graph_; }
  int currentNode() const { return current_node_; }
  bool givenUp(int der) const { return given_up_.count(der) > 0; }
  const std::set<int>& givenUpRegions() const { return given_up_; }
  const std::vector<Eigen::Vector3d>& track() const { return track_; }

  // A copy of the stage's state, and the way back from one (before the first update).
  State state() const;
  void restore(const State& state);

 private:
  void relinkUnlinked(const Eigen::Vector3d& p, const DerSet& ders, const OccupancyMap& map);

  TopologicalMapBuilder builder_;
  double track_spacing_;
  TopologicalGraph graph_;
  int current_node_ = -1;
  // Where the robot flew since current_node_ became the current node, every track_spacing.
  std::vector<Eigen::Vector3d> track_;
  std::set<int> given_up_;  // DERs reached or unreachable without being covered
  // Working memory of every update (STYLE.md rule 7): a period that adds no node or edge
  // allocates nothing once these have grown.
  GraphScratch scratch_;
  TopologicalMapBuilder::Result result_;
  std::vector<int> ders_to_link_;
};

}  // namespace topex
