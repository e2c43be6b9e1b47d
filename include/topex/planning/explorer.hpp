#pragma once
// The topological exploration planner of the paper in lock-step: each step integrates a scan
// and, at the planning rate, runs the stages coverage → DERs (Alg. 1) → graph (Alg. 2) → goal
// (Eq. 1, or at a dead end Eq. 2 and Alg. 3) one after the other. The daemon's threaded
// pipeline runs the same stages on their own threads.

#include "topex/frontier/der_set.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/coverage_sampler.hpp"
#include "topex/planning/der_tracker.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex/planning/explorer_params.hpp"
#include "topex/planning/explorer_state.hpp"
#include "topex/planning/goal_planner.hpp"
#include "topex/planning/graph_maintainer.hpp"
#include "topex/planning/nearest_frontier.hpp"

namespace topex {

class Explorer final : public ExplorationPlanner {
 public:
  explicit Explorer(const ExplorerParams& params = {});

  std::string name() const override { return "topo"; }
  PlanOutput step(const Scan& scan, const Pose& pose, double time) override;
  const OccupancyMap& map() const override { return map_; }
  const TopologicalGraph* graph() const override { return &graph_.graph(); }

  const PolyhedronSet& coverage() const { return ders_.coverage(); }
  const DerSet& ders() const { return ders_.ders(); }
  int currentCoverageNode() const { return graph_.currentNode(); }
  // True while the closing sweep (ExplorerParams::closing_sweep) flies the map's frontier.
  bool sweeping() const { return sweeping_; }
  const ExplorerParams& params() const { return params_; }

  // A copy of everything the stages carry between steps (the pose is the caller's to add), and
  // the way back from one: before the first step, to continue a checkpointed mission.
  ExplorerState state() const;
  void restore(const ExplorerState& state);

 private:
  ExplorerParams params_;
  OccupancyMap map_;
  CoverageSampler sampler_;
  DerTracker ders_;
  GraphMaintainer graph_;
  GoalPlanner planner_;
  NearestFrontier sweep_;

  double last_plan_time_ = -1e9;
  PlannerStatus status_ = PlannerStatus::Starting;
  bool started_ = false;
  bool restored_ = false;  // the next output's path is new to whoever reads it
  bool sweeping_ = false;
};

// The planner's edits applied at once to the graph stage's own graph.
class DirectGraphAccess final : public GraphAccess {
 public:
  DirectGraphAccess(GraphMaintainer& graph, const DerSet& ders, const OccupancyMap& map)
      : graph_(graph), ders_(ders), map_(map) {}
  const TopologicalGraph& graph() const override { return graph_.graph(); }
  int currentNode() const override { return graph_.currentNode(); }
  void removeNode(int node) override { graph_.removeNode(node); }
  void removeEdge(int a, int b) override { graph_.removeEdge(a, b); }
  void giveUp(int der) override { graph_.giveUp(der); }
  bool linkAllRegions() override { return graph_.linkAllRegions(ders_, map_); }

 private:
  GraphMaintainer& graph_;
  const DerSet& ders_;
  const OccupancyMap& map_;
};

}  // namespace topex
