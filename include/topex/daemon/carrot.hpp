#pragma once
// The setpoint the daemon streams to the autopilot: a point a little ahead of the vehicle along
// the planner's path, so that the autopilot's straight-line position controller follows the
// path's corners instead of cutting from the vehicle to the far goal through a wall.

#include <Eigen/Core>

#include <cstddef>
#include <vector>

namespace topex::daemon {

struct Carrot {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();  // ENU, m
  double yaw = 0.0;                                    // ENU, rad: facing along the path
};

// Where `position` projects onto the polyline `path` (at least two points): the segment
// path[segment] → path[segment + 1] holding the closest point, and that point's arc length.
struct PathProjection {
  std::size_t segment = 0;
  double arc_length = 0.0;  // m from path.front()
  double total_length = 0.0;  // m, the whole path
};
PathProjection projectOnPath(const std::vector<Eigen::Vector3d>& path,
                             const Eigen::Vector3d& position);

// The point `lookahead` metres of arc length along `path` beyond the path point closest to
// `position` (clamped to the path's end), facing from `position` toward it; with less than
// 0.2 m to go horizontally the yaw is `current_yaw`. An empty path holds at `position`.
// The straight line from the vehicle to the carrot passes no waypoint between them farther
// than `max_corner_cut`: at a sharper turn the carrot stops at the corner, since the planner's
// clearance from the walls holds along its path, not along a chord across the bend.
Carrot carrotAlong(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& position,
                   double current_yaw, double lookahead, double max_corner_cut = 0.2);

}  // namespace topex::daemon
