#include "topex/planning/path_safety.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace topex::path_safety {

bool segmentSafe(const OccupancyMap& map, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                 const Eigen::Vector3d& p, double radius, const CylinderAstarParams& astar) {
  constexpr double kSkipNearRobot = 0.8;  // m, as Explorer::segmentClear
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / map.resolution())));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(i) / samples);
    if ((q - p).norm() < kSkipNearRobot) continue;
    if (!map.isSphereClear(q, radius, /*unknown_is_free=*/true)) return false;
  }
  return !steepThroughUnknown(map, a, b, astar.unknown_max_slope_deg, astar.body_radius, p,
                              astar.body_range);
}

bool pathSafe(const OccupancyMap& map, const std::vector<Eigen::Vector3d>& path,
              const Eigen::Vector3d& p, double radius, const CylinderAstarParams& astar) {
  Eigen::Vector3d from = p;
  for (const Eigen::Vector3d& w : path) {
    if (!segmentSafe(map, from, w, p, radius, astar)) return false;
    from = w;
  }
  return true;
}

void trimPassed(std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p) {
  if (path.size() < 2) return;
  size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d ab = path[i + 1] - path[i];
    const double t =
        std::clamp((p - path[i]).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0);
    const double d = (path[i] + t * ab - p).norm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  path.erase(path.begin(), path.begin() + static_cast<long>(best));
}

double pathLength(const std::vector<Eigen::Vector3d>& path) {
  double length = 0.0;
  for (size_t i = 1; i < path.size(); ++i) length += (path[i] - path[i - 1]).norm();
  return length;
}

}  // namespace topex::path_safety
