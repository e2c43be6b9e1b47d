#include "topex/daemon/carrot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace topex::daemon {

Carrot carrotAlong(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& position,
                   double current_yaw, double lookahead) {
  Carrot c{position, current_yaw};
  if (path.empty()) return c;
  Eigen::Vector3d target = path.front();
  if (path.size() > 1) {
    // Arc length of the closest point over every segment.
    double best = std::numeric_limits<double>::infinity();
    double best_s = 0.0;
    double s = 0.0;
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const Eigen::Vector3d d = path[i + 1] - path[i];
      const double len = d.norm();
      const double t = len > 1e-9 ? std::clamp((position - path[i]).dot(d) / (len * len), 0.0, 1.0) : 0.0;
      const double dist = (path[i] + t * d - position).norm();
      if (dist < best) {
        best = dist;
        best_s = s + t * len;
      }
      s += len;
    }
    double want = std::min(best_s + std::max(lookahead, 0.0), s);
    target = path.back();
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const double len = (path[i + 1] - path[i]).norm();
      if (want <= len) {
        target = len > 1e-9 ? path[i] + (want / len) * (path[i + 1] - path[i]) : path[i];
        break;
      }
      want -= len;
    }
  }
  c.position = target;
  const Eigen::Vector2d ahead = (target - position).head<2>();
  if (ahead.norm() >= 0.2) c.yaw = std::atan2(ahead.y(), ahead.x());
  return c;
}

}  // namespace topex::daemon
