#include "topex/daemon/home_route.hpp"

#include <chrono>

namespace topex::daemon {

namespace {
constexpr double kPassedDistance = 1.0;  // m
}  // namespace

HomeRoute::HomeRoute(double replan_period_s)
    : replan_period_(std::chrono::duration_cast<rt::Duration>(
          std::chrono::duration<double>(replan_period_s))) {}

void HomeRoute::request(const std::optional<Eigen::Vector3d>& home) {
  requests_.push(Request{home});
}

bool HomeRoute::poll() {
  Request r;
  if (!requests_.try_pop(r)) return false;
  const bool was = active();
  home_ = r.home;
  path_.clear();
  next_plan_.reset();
  failure_.clear();
  return was != active();
}

bool HomeRoute::update(const TopologicalGraph& graph, const OccupancyMap& map,
                       const Eigen::Vector3d& position, rt::TimePoint now) {
  if (!home_) return false;
  if (!path_.empty() && next_plan_ && now < *next_plan_) return false;
  next_plan_ = now + replan_period_;
  const HomePath p = planHome(graph, map, position, *home_);
  if (!p.found()) {
    // Keep flying the last path found rather than stopping mid-way; say why once.
    failure_ = p.failure;
    return false;
  }
  failure_.clear();
  path_ = p.waypoints;
  return true;
}

void HomeRoute::trim(const Eigen::Vector3d& position) {
  std::size_t passed = 0;
  while (passed + 1 < path_.size() && (path_[passed] - position).norm() < kPassedDistance) ++passed;
  if (passed > 0) path_.erase(path_.begin(), path_.begin() + static_cast<std::ptrdiff_t>(passed));
}

}  // namespace topex::daemon
