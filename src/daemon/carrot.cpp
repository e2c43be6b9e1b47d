#include "topex/daemon/carrot.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace topex::daemon {

namespace {

// Distance from `p` to the segment a-b.
double toSegment(const Eigen::Vector3d& p, const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double t = len2 > 1e-18 ? std::clamp((p - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  return (a + t * d - p).norm();
}

}  // namespace

PathProjection projectOnPath(const std::vector<Eigen::Vector3d>& path,
                             const Eigen::Vector3d& position) {
  PathProjection p;
  double best = std::numeric_limits<double>::infinity();
  double s = 0.0;
  for (std::size_t i = 0; i + 1 < path.size(); ++i) {
    const Eigen::Vector3d d = path[i + 1] - path[i];
    const double len = d.norm();
    const double t = len > 1e-9 ? std::clamp((position - path[i]).dot(d) / (len * len), 0.0, 1.0) : 0.0;
    const double dist = (path[i] + t * d - position).norm();
    if (dist < best) {
      best = dist;
      p.arc_length = s + t * len;
      p.segment = i;
    }
    s += len;
  }
  p.total_length = s;
  return p;
}

Carrot carrotAlong(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& position,
                   double current_yaw, double lookahead, double max_corner_cut) {
  Carrot c{position, current_yaw};
  if (path.empty()) return c;
  Eigen::Vector3d target = path.front();
  if (path.size() > 1) {
    // Arc length of the closest point over every segment.
    const PathProjection on = projectOnPath(path, position);
    const std::size_t best_i = on.segment;
    double want = std::min(on.arc_length + std::max(lookahead, 0.0), on.total_length);
    target = path.back();
    std::size_t target_i = path.size() - 1;  // the last waypoint before the target
    for (std::size_t i = 0; i + 1 < path.size(); ++i) {
      const double len = (path[i + 1] - path[i]).norm();
      if (want <= len) {
        target = len > 1e-9 ? path[i] + (want / len) * (path[i + 1] - path[i]) : path[i];
        target_i = i;
        break;
      }
      want -= len;
    }
    // Waypoints passed on the way to the target, first to last: the target comes back to the
    // first one the chord would cut by more than max_corner_cut.
    for (std::size_t k = best_i + 1; k <= target_i && k < path.size(); ++k) {
      if (toSegment(path[k], position, target) > max_corner_cut) {
        target = path[k];
        // The same check for the waypoints before it, against the shorter chord.
        for (std::size_t j = best_i + 1; j < k; ++j) {
          if (toSegment(path[j], position, target) > max_corner_cut) {
            target = path[j];
            break;
          }
        }
        break;
      }
    }
  }
  c.position = target;
  const Eigen::Vector2d ahead = (target - position).head<2>();
  if (ahead.norm() >= 0.2) c.yaw = std::atan2(ahead.y(), ahead.x());
  return c;
}

}  // namespace topex::daemon
