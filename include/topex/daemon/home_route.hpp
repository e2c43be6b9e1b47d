#pragma once
// The way home as the planning thread flies it: the operator's request (from the main loop)
// comes in over a keep-latest edge; while it stands, the planner's own goal gives way to
// planHome's path over the topological graph, planned again every few seconds on the newest
// graph and map so that it follows what the map has learned.

#include "topex/graph/topological_graph.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/home_planner.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/overflow_policy.hpp"

#include <Eigen/Core>

#include <optional>
#include <string>
#include <vector>

namespace topex::daemon {

class HomeRoute {
 public:
  explicit HomeRoute(double replan_period_s = 2.0);

  // From the one requesting thread: fly home to `home`, or (nullopt) back to exploring.
  void request(const std::optional<Eigen::Vector3d>& home);

  // The rest from the planning thread only.
  // Takes the newest request; true when it changed whether the route is active.
  bool poll();
  bool active() const noexcept { return home_.has_value(); }
  // Plans again when due or without a path; true when the path changed.
  bool update(const TopologicalGraph& graph, const OccupancyMap& map,
              const Eigen::Vector3d& position, rt::TimePoint now);
  // Drops the waypoints the vehicle has passed (within 1 m, keeping the last).
  void trim(const Eigen::Vector3d& position);
  const std::vector<Eigen::Vector3d>& path() const noexcept { return path_; }
  const std::optional<Eigen::Vector3d>& home() const noexcept { return home_; }
  const std::string& failure() const noexcept { return failure_; }

 private:
  struct Request {
    std::optional<Eigen::Vector3d> home;
  };

  rt::Duration replan_period_;
  rt::PolicyRing<Request> requests_{2, rt::OverflowPolicy::KeepLatest};
  std::optional<Eigen::Vector3d> home_;
  std::vector<Eigen::Vector3d> path_;
  std::optional<rt::TimePoint> next_plan_;
  std::string failure_;
};

}  // namespace topex::daemon
