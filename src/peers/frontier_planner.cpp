#include "topex/peers/frontier_planner.hpp"

#include <cassert>

namespace topex {

FrontierPlanner::FrontierPlanner(const FrontierPlannerParams& params)
    : params_(params), map_(params.map), frontier_(params) {}

PlanOutput FrontierPlanner::step(const Scan& scan, const Pose& pose, double time) {
  const Eigen::Vector3d& p = pose.position;
  assert(p.allFinite());
  if (!started_) {
    map_.markFree(p, params_.start_free_radius);
    started_ = true;
  }
  map_.insertScan(scan.points, scan.origin);
  PlanOutput out;
  out.status = frontier_.step(map_, p, time);
  out.path = frontier_.path();
  out.path_changed = frontier_.takePathChanged();
  out.goal = frontier_.goal();
  out.mode = frontier_.hasGoal() ? "frontier" : "";
  return out;
}

}  // namespace topex
