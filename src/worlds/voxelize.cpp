// Thickened surfaces: every cell whose centre lies within a radius of a triangle or a point.

#include "world_sources.hpp"

#include <algorithm>
#include <cmath>

namespace topex::worlds_detail {

namespace {

double segmentDistanceSq(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b) {
  const Eigen::Vector3d ab = b - a;
  const double len_sq = ab.squaredNorm();
  const double t = len_sq > 0.0 ? std::clamp((p - a).dot(ab) / len_sq, 0.0, 1.0) : 0.0;
  return (a + t * ab - p).squaredNorm();
}

// Closest point on a non-degenerate triangle (Ericson, Real-Time Collision Detection, 5.1.5).
double triangleDistanceSq(const Eigen::Vector3d& p, const Eigen::Vector3d& a,
                          const Eigen::Vector3d& b, const Eigen::Vector3d& c) {
  const Eigen::Vector3d ab = b - a, ac = c - a, ap = p - a;
  const double d1 = ab.dot(ap), d2 = ac.dot(ap);
  if (d1 <= 0.0 && d2 <= 0.0) return ap.squaredNorm();
  const Eigen::Vector3d bp = p - b;
  const double d3 = ab.dot(bp), d4 = ac.dot(bp);
  if (d3 >= 0.0 && d4 <= d3) return bp.squaredNorm();
  const double vc = d1 * d4 - d3 * d2;
  if (vc <= 0.0 && d1 >= 0.0 && d3 <= 0.0) return (a + (d1 / (d1 - d3)) * ab - p).squaredNorm();
  const Eigen::Vector3d cp = p - c;
  const double d5 = ab.dot(cp), d6 = ac.dot(cp);
  if (d6 >= 0.0 && d5 <= d6) return cp.squaredNorm();
  const double vb = d5 * d2 - d1 * d6;
  if (vb <= 0.0 && d2 >= 0.0 && d6 <= 0.0) return (a + (d2 / (d2 - d6)) * ac - p).squaredNorm();
  const double va = d3 * d6 - d5 * d4;
  if (va <= 0.0 && (d4 - d3) >= 0.0 && (d5 - d6) >= 0.0) {
    return (b + ((d4 - d3) / ((d4 - d3) + (d5 - d6))) * (c - b) - p).squaredNorm();
  }
  const double denom = 1.0 / (va + vb + vc);
  return (a + ab * (vb * denom) + ac * (vc * denom) - p).squaredNorm();
}

// Cell range [lo, hi] (clamped to the grid) whose centres may lie in [min, max] along axis a.
// Clamped in double before the conversion: geometry far outside given bounds does not fit an int.
void cellRange(const VoxelWorld& world, int a, double min, double max, int& lo, int& hi) {
  const double res = world.resolution();
  const double last = world.dims()[a] - 1;
  lo = static_cast<int>(std::clamp(std::ceil((min - world.origin()[a]) / res - 0.5), 0.0, last + 1));
  hi = static_cast<int>(std::clamp(std::floor((max - world.origin()[a]) / res - 0.5), -1.0, last));
}

}  // namespace

void stampTriangle(VoxelWorld& world, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c, double radius) {
  const Eigen::Vector3d lo_box = a.cwiseMin(b).cwiseMin(c).array() - radius;
  const Eigen::Vector3d hi_box = a.cwiseMax(b).cwiseMax(c).array() + radius;
  int lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    cellRange(world, k, lo_box[k], hi_box[k], lo[k], hi[k]);
    if (lo[k] > hi[k]) return;
  }
  const Eigen::Vector3d n = (b - a).cross(c - a);
  const double n_norm = n.norm();
  const double scale = std::max({(b - a).norm(), (c - a).norm(), (c - b).norm()});
  const bool degenerate = n_norm <= 1e-12 * scale * scale;
  const double r_sq = radius * radius;
  auto test = [&](const Eigen::Vector3i& cell) {
    const Eigen::Vector3d p = world.centerOf(cell);
    const double d_sq = degenerate ? std::min({segmentDistanceSq(p, a, b),
                                               segmentDistanceSq(p, b, c),
                                               segmentDistanceSq(p, a, c)})
                                   : triangleDistanceSq(p, a, b, c);
    if (d_sq <= r_sq) world.setSolidCell(cell);
  };
  if (degenerate) {
    for (int z = lo[2]; z <= hi[2]; ++z)
      for (int y = lo[1]; y <= hi[1]; ++y)
        for (int x = lo[0]; x <= hi[0]; ++x) test({x, y, z});
    return;
  }
  // Walk columns along the normal's dominant axis k: only cells within radius of the plane can
  // be within radius of the triangle, i.e. |Δk| ≤ radius·|n| / |n_k| about the plane's height.
  int k = 0;
  n.cwiseAbs().maxCoeff(&k);
  const int i = (k + 1) % 3, j = (k + 2) % 3;
  const double half_span = radius * n_norm / std::abs(n[k]);
  const double res = world.resolution();
  Eigen::Vector3i cell;
  for (int ci = lo[i]; ci <= hi[i]; ++ci) {
    const double pi = world.origin()[i] + (ci + 0.5) * res;
    for (int cj = lo[j]; cj <= hi[j]; ++cj) {
      const double pj = world.origin()[j] + (cj + 0.5) * res;
      const double pk = a[k] - (n[i] * (pi - a[i]) + n[j] * (pj - a[j])) / n[k];
      int klo = 0, khi = 0;
      cellRange(world, k, std::max(pk - half_span, lo_box[k]), std::min(pk + half_span, hi_box[k]),
                klo, khi);
      cell[i] = ci;
      cell[j] = cj;
      for (int ck = klo; ck <= khi; ++ck) {
        cell[k] = ck;
        test(cell);
      }
    }
  }
}

void stampPoint(VoxelWorld& world, const Eigen::Vector3d& p, double radius) {
  if (world.bounds().contains(p)) world.setSolidCell(world.cellOf(p));  // even when radius < half a cell
  int lo[3], hi[3];
  for (int k = 0; k < 3; ++k) {
    cellRange(world, k, p[k] - radius, p[k] + radius, lo[k], hi[k]);
    if (lo[k] > hi[k]) return;
  }
  const double r_sq = radius * radius;
  for (int z = lo[2]; z <= hi[2]; ++z)
    for (int y = lo[1]; y <= hi[1]; ++y)
      for (int x = lo[0]; x <= hi[0]; ++x) {
        const Eigen::Vector3i cell(x, y, z);
        if ((world.centerOf(cell) - p).squaredNorm() <= r_sq) world.setSolidCell(cell);
      }
}

}  // namespace topex::worlds_detail
