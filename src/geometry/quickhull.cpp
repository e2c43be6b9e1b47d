#include "topex/geometry/quickhull.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "hull_grid.hpp"
#include "topex/geometry/convex_polyhedron.hpp"

namespace topex {
namespace {

using hull_grid::GridPoint;
using hull_grid::Normal;
using Face = QuickhullWork::Face;

// The filter's relative bound on n · (p − a) computed in doubles from the rounded normal: four
// roundings (the normal's, three products' and two sums' share) of at most 2^-53 each, with room.
constexpr double kFilter = 1e-15;

// Grid points of `points` into `grid`: the bounding box's centre at zero and a power-of-two step
// that puts every coordinate within 2^kGridBits steps of it. False when the box has no extent
// (all points coincide) or no usable step.
bool snapToGrid(std::span<const Eigen::Vector3d> points, std::vector<GridPoint>& grid) {
  Eigen::Vector3d lo = points[0];
  Eigen::Vector3d hi = points[0];
  for (const Eigen::Vector3d& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double half = 0.5 * (hi - lo).maxCoeff();
  if (!(half > 0.0) || !std::isfinite(half)) return false;
  int exponent = 0;
  (void)std::frexp(half, &exponent);  // half < 2^exponent
  const double step = std::ldexp(1.0, exponent - hull_grid::kGridBits);
  if (!(step > 0.0)) return false;
  const Eigen::Vector3d centre = 0.5 * (lo + hi);
  grid.resize(points.size());
  for (std::size_t i = 0; i < points.size(); ++i) {
    for (int k = 0; k < 3; ++k) {
      grid[i][static_cast<std::size_t>(k)] = std::llround((points[i][k] - centre[k]) / step);
    }
  }
  return true;
}

class Quickhull {
 public:
  Quickhull(std::span<const Eigen::Vector3d> points, HullScratch& out)
      : points_(points), out_(out), w_(out.work), grid_(out.work.grid) {}

  bool run();

 private:
  std::size_t count() const { return points_.size(); }
  Face& face(int f) { return w_.faces[static_cast<std::size_t>(f)]; }
  const GridPoint& at(int p) const { return grid_[static_cast<std::size_t>(p)]; }

  // Sign of the exact grid orientation of point p against face f (> 0: p is above it), with
  // `distance` its rounded value, the furthest-point measure.
  int side(const Face& f, int p, double& distance) const;
  int newFace(int a, int b, int c);
  void releaseFace(int f);
  void addOutside(int f, int p, double distance);
  void unlinkWork(int f);
  bool initialSimplex();
  bool addFurthestPoint(int f);
  void writeOutput();

  std::span<const Eigen::Vector3d> points_;
  HullScratch& out_;
  QuickhullWork& w_;
  std::vector<GridPoint>& grid_;
  int work_head_ = -1;
  std::array<int, 4> simplex_{};
  Normal flat_normal_{};
  bool flat_ = false;
};

int Quickhull::side(const Face& f, int p, double& distance) const {
  const GridPoint& a = at(f.vertex[0]);
  const GridPoint& q = at(p);
  const double dx = static_cast<double>(q[0] - a[0]);
  const double dy = static_cast<double>(q[1] - a[1]);
  const double dz = static_cast<double>(q[2] - a[2]);
  distance = f.normal[0] * dx + f.normal[1] * dy + f.normal[2] * dz;
  const double bound = kFilter * (std::abs(f.normal[0] * dx) + std::abs(f.normal[1] * dy) +
                                  std::abs(f.normal[2] * dz));
  if (distance > bound) return 1;
  if (distance < -bound) return -1;
  const Normal n = hull_grid::cross(a, at(f.vertex[1]), at(f.vertex[2]));
  return hull_grid::sign(hull_grid::dot(n, q, a));
}

// A face over (a, b, c), in a freed slot when there is one; −1 when the three are collinear on
// the grid, which the algorithm never asks for (an eye strictly above a face is off the line of
// any of its edges) and is taken as a failure.
int Quickhull::newFace(int a, int b, int c) {
  const Normal n = hull_grid::cross(at(a), at(b), at(c));
  if (hull_grid::isZero(n)) return -1;
  int f = 0;
  if (!w_.free_faces.empty()) {
    f = w_.free_faces.back();
    w_.free_faces.pop_back();
  } else {
    f = static_cast<int>(w_.faces.size());
    w_.faces.emplace_back();
  }
  Face& F = face(f);
  F = Face{};
  F.vertex = {a, b, c};
  F.normal = hull_grid::rounded(n);
  F.alive = true;
  return f;
}

void Quickhull::releaseFace(int f) {
  if (face(f).outside >= 0) unlinkWork(f);
  face(f).alive = false;
  face(f).outside = -1;
  w_.free_faces.push_back(f);
}

void Quickhull::addOutside(int f, int p, double distance) {
  Face& F = face(f);
  if (F.outside < 0) {  // onto the work list, at its head
    F.work_prev = -1;
    F.work_next = work_head_;
    if (work_head_ >= 0) face(work_head_).work_prev = f;
    work_head_ = f;
  }
  w_.next[static_cast<std::size_t>(p)] = F.outside;
  F.outside = p;
  if (F.furthest < 0 || distance > F.furthest_distance) {
    F.furthest = p;
    F.furthest_distance = distance;
  }
}

void Quickhull::unlinkWork(int f) {
  Face& F = face(f);
  if (F.work_prev >= 0) {
    face(F.work_prev).work_next = F.work_next;
  } else {
    work_head_ = F.work_next;
  }
  if (F.work_next >= 0) face(F.work_next).work_prev = F.work_prev;
  F.work_prev = F.work_next = -1;
}

// The first tetrahedron, from the points furthest apart along an axis, then the furthest from
// their line and from their plane (Barber et al., Sec. 4). False, with flat_ set, when every
// point lies in one plane; false alone when they lie on one line.
bool Quickhull::initialSimplex() {
  const int n = static_cast<int>(count());
  std::array<int, 6> extreme{};
  for (int p = 0; p < n; ++p) {
    for (std::size_t k = 0; k < 3; ++k) {
      if (at(p)[k] < at(extreme[2 * k])[k]) extreme[2 * k] = p;
      if (at(p)[k] > at(extreme[2 * k + 1])[k]) extreme[2 * k + 1] = p;
    }
  }
  double best = 0.0;
  int i0 = 0;
  int i1 = 0;
  for (const int a : extreme) {
    for (const int b : extreme) {
      double d = 0.0;
      for (std::size_t k = 0; k < 3; ++k) {
        const double e = static_cast<double>(at(b)[k] - at(a)[k]);
        d += e * e;
      }
      if (d > best) {
        best = d;
        i0 = a;
        i1 = b;
      }
    }
  }
  if (best == 0.0) return false;
  best = 0.0;
  int i2 = -1;
  for (int p = 0; p < n; ++p) {
    const std::array<double, 3> c = hull_grid::rounded(hull_grid::cross(at(i0), at(i1), at(p)));
    const double d = c[0] * c[0] + c[1] * c[1] + c[2] * c[2];
    if (d > best) {
      best = d;
      i2 = p;
    }
  }
  if (i2 < 0) return false;
  const Normal normal = hull_grid::cross(at(i0), at(i1), at(i2));
  best = 0.0;
  int i3 = -1;
  for (int p = 0; p < n; ++p) {
    const double d = std::abs(static_cast<double>(hull_grid::dot(normal, at(p), at(i0))));
    if (d > best) {
      best = d;
      i3 = p;
    }
  }
  if (i3 < 0) {
    flat_ = true;
    flat_normal_ = normal;
    return false;
  }
  // i3 below the face (i0, i1, i2), so that its winding is counter-clockwise from outside.
  if (hull_grid::dot(normal, at(i3), at(i0)) > 0) std::swap(i1, i2);
  simplex_ = {i0, i1, i2, i3};
  const std::array<int, 4> f = {newFace(i0, i1, i2), newFace(i0, i3, i1), newFace(i1, i3, i2),
                                newFace(i2, i3, i0)};
  for (const int a : f) {
    if (a < 0) return false;
    for (std::size_t k = 0; k < 3; ++k) {
      const int from = face(a).vertex[k];
      const int to = face(a).vertex[(k + 1) % 3];
      for (const int b : f) {
        for (std::size_t j = 0; j < 3; ++j) {
          if (face(b).vertex[j] == to && face(b).vertex[(j + 1) % 3] == from) {
            face(a).neighbor[k] = b;
          }
        }
      }
    }
  }
  for (int p = 0; p < n; ++p) {
    if (std::find(simplex_.begin(), simplex_.end(), p) != simplex_.end()) continue;
    for (const int a : f) {
      double d = 0.0;
      if (side(face(a), p, d) > 0) {
        addOutside(a, p, d);
        break;
      }
    }
  }
  return true;
}

// One step of Quickhull: the furthest point above `start` joins the hull in place of the faces
// it sees. With exact orientations the visible faces form a disk around `start`, reached through
// neighbours, and its rim (the horizon) is one simple cycle; the checks below would only fail on
// a broken invariant, and fail the hull rather than build a wrong one.
bool Quickhull::addFurthestPoint(int start) {
  const int eye = face(start).furthest;
  const unsigned stamp = ++w_.stamp;
  w_.visible.clear();
  w_.visible.push_back(start);
  face(start).visit = stamp;
  face(start).visible = true;
  for (std::size_t i = 0; i < w_.visible.size(); ++i) {
    const Face& g = face(w_.visible[i]);
    for (const int h : g.neighbor) {
      Face& H = face(h);
      if (H.visit == stamp) continue;
      H.visit = stamp;
      double d = 0.0;
      H.visible = side(H, eye, d) > 0;
      if (H.visible) w_.visible.push_back(h);
    }
  }

  w_.horizon.clear();
  w_.pending.clear();
  for (const int g : w_.visible) {
    const Face& G = face(g);
    for (std::size_t k = 0; k < 3; ++k) {
      if (face(G.neighbor[k]).visible) continue;
      const int from = G.vertex[k];
      const int to = G.vertex[(k + 1) % 3];
      int& starts = w_.edge_from[static_cast<std::size_t>(from)];
      int& ends = w_.edge_to[static_cast<std::size_t>(to)];
      if (starts >= 0 || ends >= 0) return false;
      starts = ends = static_cast<int>(w_.horizon.size());
      w_.horizon.push_back({from, to, G.neighbor[k], -1});
    }
    for (int p = G.outside; p >= 0; p = w_.next[static_cast<std::size_t>(p)]) {
      if (p != eye) w_.pending.push_back(p);
    }
  }
  for (const int g : w_.visible) releaseFace(g);

  for (QuickhullWork::HorizonEdge& e : w_.horizon) {
    e.created = newFace(e.from, e.to, eye);
    if (e.created < 0) return false;
  }
  bool linked = true;
  for (const QuickhullWork::HorizonEdge& e : w_.horizon) {
    const int after = w_.edge_from[static_cast<std::size_t>(e.to)];
    const int before = w_.edge_to[static_cast<std::size_t>(e.from)];
    if (after < 0 || before < 0) {
      linked = false;
      continue;
    }
    Face& F = face(e.created);
    F.neighbor = {e.outer, w_.horizon[static_cast<std::size_t>(after)].created,
                  w_.horizon[static_cast<std::size_t>(before)].created};
    Face& outer = face(e.outer);
    bool found = false;
    for (std::size_t j = 0; j < 3; ++j) {
      if (outer.vertex[j] == e.to && outer.vertex[(j + 1) % 3] == e.from) {
        outer.neighbor[j] = e.created;
        found = true;
      }
    }
    linked = linked && found;
  }
  for (const QuickhullWork::HorizonEdge& e : w_.horizon) {
    w_.edge_from[static_cast<std::size_t>(e.from)] = -1;
    w_.edge_to[static_cast<std::size_t>(e.to)] = -1;
  }
  if (!linked) return false;

  // A point that was above a replaced face and is outside the new hull is above one of the new
  // faces (the segment from it into the replaced face leaves the hull through the cone).
  for (const int p : w_.pending) {
    for (const QuickhullWork::HorizonEdge& e : w_.horizon) {
      double d = 0.0;
      if (side(face(e.created), p, d) > 0) {
        addOutside(e.created, p, d);
        break;
      }
    }
  }
  return true;
}

void Quickhull::writeOutput() {
  std::fill(w_.vertex_index.begin(), w_.vertex_index.end(), -1);
  int triangles = 0;
  for (Face& F : w_.faces) {
    if (F.alive) F.index = triangles++;
  }
  for (const Face& F : w_.faces) {
    if (!F.alive) continue;
    std::array<int, 3> tri{};
    std::array<int, 3> adjacent{};
    for (std::size_t k = 0; k < 3; ++k) {
      int& index = w_.vertex_index[static_cast<std::size_t>(F.vertex[k])];
      if (index < 0) {
        index = static_cast<int>(out_.vertex_ids.size());
        out_.vertex_ids.push_back(F.vertex[k]);
      }
      tri[k] = index;
      adjacent[k] = face(F.neighbor[k]).index;
    }
    const Eigen::Vector3d normal =
        Eigen::Vector3d(F.normal[0], F.normal[1], F.normal[2]).normalized();
    double reach = -std::numeric_limits<double>::infinity();
    for (const int v : F.vertex) {
      reach = std::max(reach, normal.dot(points_[static_cast<std::size_t>(v)]));
    }
    out_.triangles.push_back(tri);
    out_.neighbors.push_back(adjacent);
    out_.planes.push_back({normal, -reach});
  }
}

bool Quickhull::run() {
  const std::size_t n = count();
  w_.faces.clear();
  w_.free_faces.clear();
  w_.stamp = 0;
  if (!snapToGrid(points_, grid_)) return false;
  w_.next.assign(n, -1);
  w_.edge_from.assign(n, -1);
  w_.edge_to.assign(n, -1);
  w_.vertex_index.resize(n);
  if (!initialSimplex()) {
    return flat_ && hull_grid::flatHull(points_, flat_normal_, out_);
  }
  while (work_head_ >= 0) {
    if (!addFurthestPoint(work_head_)) return false;
  }
  writeOutput();
  return true;
}

}  // namespace

void QuickhullWork::reserve(std::size_t points) {
  const auto grow = [](auto& v, std::size_t size) {
    if (v.capacity() < size) v.reserve(std::max(size, 2 * v.capacity()));
  };
  // A simplicial hull of V vertices has 2 V − 4 faces; one step frees its visible faces before
  // it makes new ones, so the pool never holds more.
  const std::size_t faces_max = 2 * points + 4;
  grow(grid, points);
  grow(next, points);
  grow(edge_from, points);
  grow(edge_to, points);
  grow(vertex_index, points);
  grow(faces, faces_max);
  grow(free_faces, faces_max);
  grow(visible, faces_max);
  grow(pending, points);
  grow(horizon, points);
  grow(order, points);
  grow(polygon, 2 * points + 1);
  grow(edges, 3 * faces_max);
}

bool quickhull(std::span<const Eigen::Vector3d> points, HullScratch& out) {
  out.vertex_ids.clear();
  out.triangles.clear();
  out.planes.clear();
  out.neighbors.clear();
  out.rim_planes.clear();
  if (points.size() < 4) return false;
  Quickhull hull(points, out);
  if (hull.run()) return true;
  out.vertex_ids.clear();
  out.triangles.clear();
  out.planes.clear();
  out.neighbors.clear();
  out.rim_planes.clear();
  return false;
}

}  // namespace topex
