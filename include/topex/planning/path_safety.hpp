#pragma once
// Path checks shared by the peer planners and the closing sweep, with the rules Explorer uses for the paths it flies:
// sphere clearance against occupied space (unknown may be passed, the sensor sees ahead of a
// level move), and climbs or descents close ahead need known space round the body because the
// ±15° LiDAR never sees straight down or up (steepThroughUnknown).

#include "topex/graph/cylinder_astar.hpp"
#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <vector>

namespace topex::path_safety {

// The straight move a → b keeps `radius` from occupied cells (samples within 0.8 m of the
// robot at `p` are skipped: a robot that drifted near a wall must be able to fly away) and obeys
// the body rule of `astar` near p.
bool segmentSafe(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& p, double radius, const CylinderAstarParams& astar);

// segmentSafe for every segment of p → path[0] → … → path.back().
bool pathSafe(const OccupancyMap& map, const std::vector<Eigen::Vector3d>& path,
              const Eigen::Vector3d& p, double radius, const CylinderAstarParams& astar);

// Drops the waypoints the robot at p has already passed.
void trimPassed(std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p);

double pathLength(const std::vector<Eigen::Vector3d>& path);

}  // namespace topex::path_safety
