// Poses along the procedural cave's first tunnel, shared by the benchmarks that need scans of a
// real-shaped world taken as the paper's vehicle would fly.
#pragma once

#include "topex/sim/cave_generator.hpp"

#include <Eigen/Core>

#include <cmath>
#include <cstddef>
#include <vector>

namespace topex::bench {

struct FlightPose {
  Eigen::Vector3d position;
  double yaw;
};

// Poses every `spacing` metres along the first tunnel's axis from the start, yawed along it.
inline std::vector<FlightPose> flownPath(const GeneratedWorld& cave, double spacing, int count) {
  const std::vector<Eigen::Vector3d>& line = cave.centerlines.front();
  std::size_t k = 0;
  for (std::size_t i = 1; i < line.size(); ++i) {
    if ((line[i] - cave.start).norm() < (line[k] - cave.start).norm()) k = i;
  }
  std::vector<Eigen::Vector3d> poly = {cave.start};
  poly.insert(poly.end(), line.begin() + static_cast<std::ptrdiff_t>(k) + 1, line.end());
  std::vector<FlightPose> out;
  double seg_start = 0.0;  // arc length at poly[j]
  std::size_t j = 0;
  for (int n = 0; n < count; ++n) {
    const double s = n * spacing;
    while (j + 1 < poly.size() && seg_start + (poly[j + 1] - poly[j]).norm() < s) {
      seg_start += (poly[j + 1] - poly[j]).norm();
      ++j;
    }
    if (j + 1 >= poly.size()) break;
    const Eigen::Vector3d d = poly[j + 1] - poly[j];
    const Eigen::Vector3d p = poly[j] + (s - seg_start) / d.norm() * d;
    out.push_back({p, std::atan2(d.y(), d.x())});
  }
  return out;
}

}  // namespace topex::bench
