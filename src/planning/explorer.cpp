#include "topex/planning/explorer.hpp"

#include "topex/planning/planning_due.hpp"

#include <cassert>

namespace topex {

Explorer::Explorer(const ExplorerParams& params)
    : params_(params),
      map_(params.map),
      sampler_(params.coverage, params.coverage_spacing),
      ders_(params.frontier, params.der),
      graph_(params.graph, params.track_spacing),
      planner_(params),
      sweep_(params.sweep) {}

PlanOutput Explorer::step(const Scan& scan, const Pose& pose, double time) {
  const Eigen::Vector3d& p = pose.position;
  assert(p.allFinite());
  if (!started_) {
    // The vehicle occupies its start: nothing solid is there, seen or not.
    map_.markFree(p, params_.start_free_radius);
    started_ = true;
  }
  map_.insertScan(scan.points, scan.origin);
  // §IV-A.2: frontier points come from the raw scans; they are clustered at the planning rate.
  ders_.addScan(scan);
  planner_.observe(p);
  graph_.trackPose(p);

  PlanOutput out;
  const std::vector<Eigen::Vector3d> previous_path = planner_.path();
  const bool was_sweeping = sweeping_;
  if (planningDue(time, last_plan_time_, params_.planning_period)) {
    last_plan_time_ = time;
    const DerUpdate changes = ders_.update(sampler_.sample(map_, p), map_);
    graph_.update(p, changes, ders_.coverage(), ders_.ders(), map_);
    DirectGraphAccess access(graph_, ders_.ders(), map_);
    planner_.plan(p, map_, access);
    const bool method_done = ders_.hasCoverage() &&
                             graph_.graph().numNodes(NodeKind::Frontier) == 0 &&
                             !planner_.hasGoal();
    if (method_done && params_.closing_sweep && !sweeping_) {
      // The sweep's frontier is found on the whole map when it starts; from then on round the
      // robot, where the map changes.
      sweep_.updateWholeMap(map_);
      sweeping_ = true;
    } else if (!method_done && sweeping_) {
      // The flight found regions again: the method goes on from here.
      sweep_.clearGoal();
      sweeping_ = false;
    }
    if (method_done && !params_.closing_sweep) {
      status_ = PlannerStatus::Complete;
    } else if (planner_.hasGoal()) {
      status_ = PlannerStatus::Exploring;
    }
  }
  if (sweeping_) {
    status_ = sweep_.step(map_, p, time) == PlannerStatus::Complete ? PlannerStatus::Complete
                                                                    : PlannerStatus::Exploring;
  }
  // Any re-plan counts, even one to the same goal with as many waypoints: the vehicle must drop
  // a path the planner found blocked. Trimming passed waypoints alone is no change.
  // After a restore the path is the old planner's, but no reader has had it yet.
  const bool restored_now = restored_;
  const bool sweep_changed = sweep_.takePathChanged();
  out.path_changed = restored_ || was_sweeping != sweeping_ ||
                     (sweeping_ ? sweep_changed : planner_.path() != previous_path);
  restored_ = false;
  planner_.trimPassed(p);
  out.status = status_;
  out.path = sweeping_ ? sweep_.path() : planner_.path();
  // The planner keeps the path as the original run would have (its checkpoint's test holds it
  // to that); the vehicle is handed it from where it is.
  if (restored_now) startPathAt(out.path, p);
  if (!out.path.empty()) out.goal = out.path.back();
  out.mode = sweeping_ ? "sweep" : planner_.mode();
  return out;
}

ExplorerState Explorer::state() const {
  ExplorerState s;
  s.map = std::make_shared<const OccupancyMap>(map_.copy());
  s.coverage = std::make_shared<const PolyhedronSet>(ders_.coverage());
  s.ders = std::make_shared<const DerSet>(ders_.ders());
  s.last_sample = sampler_.lastSample();
  s.graph = graph_.state();
  s.planner = planner_.state();
  return s;
}

void Explorer::restore(const ExplorerState& state) {
  map_ = state.map->copy();
  ders_.restore(*state.coverage, *state.ders);
  sampler_.restore(state.last_sample);
  graph_.restore(state.graph);
  planner_.restore(state.planner);
  // The planning clock starts again with the new run's sensor time. The start was marked free
  // when the mission began; marking the resumed pose too would make the map differ from the
  // one that would have been, for space the vehicle's own sensor has not seen.
  last_plan_time_ = -1e9;
  status_ = PlannerStatus::Starting;
  started_ = true;
  restored_ = true;
}

}  // namespace topex
