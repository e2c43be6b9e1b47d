#pragma once
// Vertical weave of a path through space taller than the LiDAR's fan covers, so that the fan
// sweeps the floor and the roof on the way.

#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <functional>
#include <vector>

namespace topex {

struct FanWeaveParams {
  // m of horizontal flight from the lowest point of the weave to the highest; 0 turns it off.
  // Mine seeds 1–5, time to 90 % or coverage at 900 s: off 86.6, 87.5, 85.6, 85.5 %, 837 s;
  // 8 m (clearance 1.2, ramp 3) 89.3, 87.6, 85.6, 83.5, 89.4 %; 6 m 848 s, 88.8 %, 860, 847,
  // 872 s; 4 m (clearance 0.8) 85.1, 89.8 %, 773, 899, 838 s.
  double half_period = 6.0;
  // m, floor-to-roof height above which the path weaves. From mid-height the ±15° fan (F_V =
  // 30°) reaches 10 m · sin 15° = 2.6 m up and down at ζ_coverage: a 7 m hall keeps floor and
  // roof bands the fan never covers.
  double min_height = 5.6;
  double clearance = 0.9;  // m, the weave's lowest and highest points from floor and roof
  double ramp = 2.0;       // m of path over which the weave blends out before the goal
  double step = 1.0;       // m between the weave's waypoints
};

// `path` (from the robot at p; p itself not in it) with the altitude of its points replaced by a
// weave between floor + clearance and roof − clearance wherever the map knows floor and roof
// below and above and they are min_height apart or more. The weave goes on from p's altitude
// in direction `climb` (+1 up, -1 down, 0 toward the farther bound), turning at the bounds; it blends out to the path's last
// point, which is kept. Each leg must pass `clear(a, b)`; points whose legs do not keep their
// original altitude. Returns `path` unchanged when nothing weaves.
std::vector<Eigen::Vector3d> weavePath(std::vector<Eigen::Vector3d> path,
                                       const Eigen::Vector3d& p, int climb,
                                       const OccupancyMap& map, const FanWeaveParams& params,
                                       const std::function<bool(const Eigen::Vector3d&,
                                                                const Eigen::Vector3d&)>& clear);

}  // namespace topex
