#include "topex/planning/fan_weave.hpp"

#include <algorithm>
#include <cmath>

namespace topex {

namespace {

struct Sample {
  Eigen::Vector3d original;
  double lo = 0.0, hi = 0.0;  // weave bounds, m (z)
  bool tall = false;          // floor and roof known and min_height apart
  double weight = 0.0;        // 1: on the weave, 0: at the original altitude
  double weave_z = 0.0;
};

// The samples every `step` of the polyline p → path, keeping its corners.
std::vector<Sample> resample(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p,
                             double step) {
  std::vector<Sample> out;
  Eigen::Vector3d a = p;
  for (const Eigen::Vector3d& b : path) {
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int i = 1; i <= n; ++i) out.push_back({a + (b - a) * (static_cast<double>(i) / n)});
    a = b;
  }
  return out;
}

double vertical(const OccupancyMap& map, const Eigen::Vector3d& q, double dir, double range,
                bool* hit) {
  const RayResult r = map.castRay(q, Eigen::Vector3d(0.0, 0.0, dir), range);
  *hit = r.outcome == RayOutcome::Hit;
  return r.end.z();
}

}  // namespace

std::vector<Eigen::Vector3d> weavePath(
    std::vector<Eigen::Vector3d> path, const Eigen::Vector3d& p, int climb,
    const OccupancyMap& map, const FanWeaveParams& params,
    const std::function<bool(const Eigen::Vector3d&, const Eigen::Vector3d&)>& clear) {
  if (params.half_period <= 0.0 || path.empty()) return path;
  std::vector<Sample> samples = resample(path, p, params.step);
  const double probe = 4.0 * params.min_height;
  bool any = false;
  for (Sample& s : samples) {
    bool floor_hit = false, roof_hit = false;
    const double floor = vertical(map, s.original, -1.0, probe, &floor_hit);
    const double roof = vertical(map, s.original, 1.0, probe, &roof_hit);
    s.lo = floor + params.clearance;
    s.hi = roof - params.clearance;
    s.tall = floor_hit && roof_hit && roof - floor >= params.min_height && s.hi > s.lo;
    any = any || s.tall;
  }
  if (!any) return path;

  // The weave as a fraction of the way from lo to hi, going on from the robot's altitude.
  double a = 0.5;
  if (samples.front().tall) {
    a = std::clamp((p.z() - samples.front().lo) / (samples.front().hi - samples.front().lo), 0.0,
                   1.0);
  }
  double dir = climb > 0 ? 1.0 : -1.0;
  if (climb == 0) dir = a < 0.5 ? 1.0 : -1.0;
  Eigen::Vector2d last(p.x(), p.y());
  for (Sample& s : samples) {
    const Eigen::Vector2d xy(s.original.x(), s.original.y());
    a += dir * (xy - last).norm() / params.half_period;
    last = xy;
    if (a >= 1.0) { a = 2.0 - a; dir = -1.0; }
    if (a <= 0.0) { a = -a; dir = 1.0; }
    a = std::clamp(a, 0.0, 1.0);
    s.weave_z = s.lo + a * (s.hi - s.lo);
    s.weight = s.tall ? 1.0 : 0.0;
  }
  samples.back().weight = 0.0;

  // Weights change by at most step / ramp a sample, so that the path eases onto the weave and
  // off it; a leg that fails the check pins its ends to the original altitude and eases again.
  const double dw = params.step / std::max(params.ramp, params.step);
  std::vector<bool> pinned(samples.size(), false);
  pinned.back() = true;
  std::vector<Eigen::Vector3d> out(samples.size());
  for (int attempt = 0; attempt < 8; ++attempt) {
    for (std::size_t i = 0; i < samples.size(); ++i) {
      samples[i].weight = pinned[i] || !samples[i].tall ? 0.0 : 1.0;
    }
    // The first sample eases in from the robot's own altitude unless it is on the weave.
    const double start_gap = std::abs(samples.front().weave_z - p.z());
    double prev = start_gap < 0.3 ? 1.0 : 0.0;
    for (Sample& s : samples) {
      s.weight = std::min(s.weight, prev + dw);
      prev = s.weight;
    }
    for (std::size_t i = samples.size() - 1; i-- > 0;) {
      samples[i].weight = std::min(samples[i].weight, samples[i + 1].weight + dw);
    }
    for (std::size_t i = 0; i < samples.size(); ++i) {
      const Sample& s = samples[i];
      out[i] = s.original;
      out[i].z() = (1.0 - s.weight) * s.original.z() + s.weight * s.weave_z;
    }
    bool ok = true;
    Eigen::Vector3d from = p;
    for (std::size_t i = 0; i < out.size(); ++i) {
      const bool moved = std::abs(out[i].z() - samples[i].original.z()) > 1e-6 ||
                         (i > 0 && std::abs(out[i - 1].z() - samples[i - 1].original.z()) > 1e-6);
      if (moved && !clear(from, out[i])) {
        pinned[i] = true;
        if (i > 0) pinned[i - 1] = true;
        ok = false;
      }
      from = out[i];
    }
    if (ok) return out;
  }
  return path;
}

}  // namespace topex
