#pragma once
// Exact predicates on the hull's integer grid (quickhull.hpp). Grid coordinates are below 2^40
// in magnitude, so differences are below 2^41, a cross product of differences below 2^83 and its
// dot with a difference below 3 · 2^124: all exact in a signed 128-bit integer.

#include <array>
#include <cstdint>
#include <span>

#include <Eigen/Core>

#include "topex/geometry/quickhull.hpp"

namespace topex::hull_grid {

__extension__ typedef __int128 Int128;
using GridPoint = QuickhullWork::GridPoint;
using Normal = std::array<Int128, 3>;

constexpr int kGridBits = 40;

inline Normal cross(const GridPoint& a, const GridPoint& b, const GridPoint& c) {
  const Int128 ux = b[0] - a[0], uy = b[1] - a[1], uz = b[2] - a[2];
  const Int128 vx = c[0] - a[0], vy = c[1] - a[1], vz = c[2] - a[2];
  return {uy * vz - uz * vy, uz * vx - ux * vz, ux * vy - uy * vx};
}

// n · (p − a), exactly.
inline Int128 dot(const Normal& n, const GridPoint& p, const GridPoint& a) {
  return n[0] * Int128(p[0] - a[0]) + n[1] * Int128(p[1] - a[1]) + n[2] * Int128(p[2] - a[2]);
}

inline int sign(Int128 v) { return (v > 0) - (v < 0); }

inline bool isZero(const Normal& n) { return n[0] == 0 && n[1] == 0 && n[2] == 0; }

inline std::array<double, 3> rounded(const Normal& n) {
  return {static_cast<double>(n[0]), static_cast<double>(n[1]), static_cast<double>(n[2])};
}

// The flat hull (quickhull.hpp) of points whose grid points all lie in the plane with normal
// `normal` (non-zero), into `out`; `out.work.grid` holds the grid points.
bool flatHull(std::span<const Eigen::Vector3d> points, const Normal& normal, HullScratch& out);

}  // namespace topex::hull_grid
