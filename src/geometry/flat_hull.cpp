// The hull of points that all lie in one plane of the grid (quickhull.hpp): their convex polygon
// (Andrew's monotone chain, exact on the grid) covered by a top and a bottom fan of triangles, so
// that the output is still a closed triangulated surface (V − E + F = 2) with outward windings.
// Its volume is zero. The top and bottom planes bound the slab of the input points; the rim
// planes, one per polygon edge and perpendicular to the plane, bound it sideways, where a thin
// joggled hull would have had its sliver side facets.

#include <algorithm>
#include <cmath>
#include <limits>
#include <tuple>

#include "hull_grid.hpp"
#include "topex/geometry/convex_polyhedron.hpp"

namespace topex::hull_grid {
namespace {

// Orientation of (a, b, c) seen along axis `k`, in the plane of the other two (k + 1, k + 2).
Int128 cross2(const GridPoint& a, const GridPoint& b, const GridPoint& c, std::size_t k) {
  const std::size_t u = (k + 1) % 3;
  const std::size_t v = (k + 2) % 3;
  return Int128(b[u] - a[u]) * Int128(c[v] - a[v]) - Int128(b[v] - a[v]) * Int128(c[u] - a[u]);
}

// The triangles across each edge, by matching the two uses of every edge; false unless every
// edge has exactly two, run in opposite directions.
bool linkNeighbours(HullScratch& out) {
  std::vector<QuickhullWork::EdgeUse>& edges = out.work.edges;
  edges.clear();
  for (std::size_t t = 0; t < out.triangles.size(); ++t) {
    for (int s = 0; s < 3; ++s) {
      const int a = out.triangles[t][static_cast<std::size_t>(s)];
      const int b = out.triangles[t][static_cast<std::size_t>((s + 1) % 3)];
      edges.push_back({std::min(a, b), std::max(a, b), static_cast<int>(t), s});
    }
  }
  std::sort(edges.begin(), edges.end(), [](const auto& x, const auto& y) {
    return std::tie(x.low, x.high, x.triangle, x.side) < std::tie(y.low, y.high, y.triangle, y.side);
  });
  out.neighbors.assign(out.triangles.size(), {-1, -1, -1});
  for (std::size_t i = 0; i < edges.size(); i += 2) {
    if (i + 1 >= edges.size()) return false;
    const auto& x = edges[i];
    const auto& y = edges[i + 1];
    if (x.low != y.low || x.high != y.high) return false;
    if (i + 2 < edges.size() && edges[i + 2].low == x.low && edges[i + 2].high == x.high) {
      return false;
    }
    const auto from = [&](const QuickhullWork::EdgeUse& e) {
      return out.triangles[static_cast<std::size_t>(e.triangle)][static_cast<std::size_t>(e.side)];
    };
    if (from(x) == from(y)) return false;
    out.neighbors[static_cast<std::size_t>(x.triangle)][static_cast<std::size_t>(x.side)] =
        y.triangle;
    out.neighbors[static_cast<std::size_t>(y.triangle)][static_cast<std::size_t>(y.side)] =
        x.triangle;
  }
  return true;
}

}  // namespace

bool flatHull(std::span<const Eigen::Vector3d> points, const Normal& normal, HullScratch& out) {
  QuickhullWork& w = out.work;
  const std::vector<GridPoint>& grid = w.grid;
  // Seen along the normal's largest axis the plane projects one to one.
  std::size_t k = 0;
  for (std::size_t i = 1; i < 3; ++i) {
    const Int128 m = normal[i] < 0 ? -normal[i] : normal[i];
    const Int128 best = normal[k] < 0 ? -normal[k] : normal[k];
    if (m > best) k = i;
  }
  const std::size_t u = (k + 1) % 3;
  const std::size_t v = (k + 2) % 3;
  w.order.resize(points.size());
  for (std::size_t i = 0; i < w.order.size(); ++i) w.order[i] = static_cast<int>(i);
  std::sort(w.order.begin(), w.order.end(), [&](int a, int b) {
    const GridPoint& p = grid[static_cast<std::size_t>(a)];
    const GridPoint& q = grid[static_cast<std::size_t>(b)];
    return std::tie(p[u], p[v], a) < std::tie(q[u], q[v], b);
  });

  // Monotone chain, lower then upper, counter-clockwise in (u, v); collinear points dropped.
  std::vector<int>& poly = w.polygon;
  poly.clear();
  const auto turn = [&](int a, int b, int c) {
    return cross2(grid[static_cast<std::size_t>(a)], grid[static_cast<std::size_t>(b)],
                  grid[static_cast<std::size_t>(c)], k);
  };
  for (const int p : w.order) {
    while (poly.size() >= 2 && turn(poly[poly.size() - 2], poly.back(), p) <= 0) poly.pop_back();
    poly.push_back(p);
  }
  const std::size_t lower = poly.size() + 1;
  for (auto it = w.order.rbegin() + 1; it != w.order.rend(); ++it) {
    while (poly.size() >= lower && turn(poly[poly.size() - 2], poly.back(), *it) <= 0) {
      poly.pop_back();
    }
    poly.push_back(*it);
  }
  poly.pop_back();  // the first point again
  const int m = static_cast<int>(poly.size());
  if (m < 3) return false;

  // Counter-clockwise in (u, v) is counter-clockwise about +axis k: the top normal is the one
  // with a positive k component.
  Eigen::Vector3d top(static_cast<double>(normal[0]), static_cast<double>(normal[1]),
                      static_cast<double>(normal[2]));
  if (normal[k] < 0) top = -top;
  top.normalize();

  for (const int p : poly) out.vertex_ids.push_back(p);
  double high = -std::numeric_limits<double>::infinity();
  double low = std::numeric_limits<double>::infinity();
  for (const Eigen::Vector3d& p : points) {
    high = std::max(high, top.dot(p));
    low = std::min(low, top.dot(p));
  }
  for (int i = 1; i + 1 < m; ++i) {
    out.triangles.push_back({0, i, i + 1});
    out.planes.push_back({top, -high});
  }
  for (int j = 2; j < m; ++j) {
    out.triangles.push_back({1, (j + 1) % m, j});
    out.planes.push_back({-top, low});
  }
  for (int i = 0; i < m; ++i) {
    const std::size_t a = static_cast<std::size_t>(poly[static_cast<std::size_t>(i)]);
    const std::size_t b = static_cast<std::size_t>(poly[static_cast<std::size_t>((i + 1) % m)]);
    const Eigen::Vector3d edge(static_cast<double>(grid[b][0] - grid[a][0]),
                               static_cast<double>(grid[b][1] - grid[a][1]),
                               static_cast<double>(grid[b][2] - grid[a][2]));
    const Eigen::Vector3d outward = edge.cross(top).normalized();
    out.rim_planes.push_back(
        {outward, -std::max(outward.dot(points[a]), outward.dot(points[b]))});
  }
  return linkNeighbours(out);
}

}  // namespace topex::hull_grid
