#include "topex/geometry/convex_polyhedron.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

namespace topex {
namespace {

// A triangulated convex polyhedron has coplanar triangles (two per cube face): keep one plane
// per flat face so contains()/clipSegment() test fewer half-spaces. Triangles of one face are
// connected through neighbours with (to grid rounding) the same plane, so a union-find over
// neighbour pairs finds the faces in linear time.
// Written into `unique` (previous contents replaced).
void facePlanes(HullScratch& raw, double scale, std::vector<ConvexPolyhedron::Plane>& unique) {
  constexpr double kNormalTol = 1e-9;
  const double offset_tol = 1e-9 * scale;
  std::vector<int>& parent = raw.parent;
  parent.resize(raw.planes.size());
  for (std::size_t i = 0; i < parent.size(); ++i) {
    parent[i] = static_cast<int>(i);
  }
  auto find = [&](int i) {
    while (parent[i] != i) {
      parent[i] = parent[parent[i]];
      i = parent[i];
    }
    return i;
  };
  for (std::size_t i = 0; i < raw.planes.size(); ++i) {
    for (const int j : raw.neighbors[i]) {
      const auto& a = raw.planes[i];
      const auto& b = raw.planes[static_cast<std::size_t>(j)];
      if ((a.normal - b.normal).lpNorm<Eigen::Infinity>() < kNormalTol &&
          std::abs(a.offset - b.offset) < offset_tol) {
        parent[find(static_cast<int>(i))] = find(j);
      }
    }
  }
  unique.clear();
  for (std::size_t i = 0; i < raw.planes.size(); ++i) {
    if (find(static_cast<int>(i)) == static_cast<int>(i)) {
      unique.push_back(raw.planes[i]);
    }
  }
}

// Largest absolute coordinate, at least 1: the length scale of numerical tolerances.
double coordinateScale(const Eigen::AlignedBox3d& box) {
  return std::max({1.0, box.min().cwiseAbs().maxCoeff(), box.max().cwiseAbs().maxCoeff()});
}

// Inward margin that makes "interior" robust to the hull's grid rounding: a segment lying in a
// face must not count as cutting the solid.
double interiorMargin(const Eigen::AlignedBox3d& box) { return 1e-9 * coordinateScale(box); }

}  // namespace

std::optional<ConvexPolyhedron> ConvexPolyhedron::fromPoints(
    std::span<const Eigen::Vector3d> points) {
  HullScratch scratch;
  ConvexPolyhedron poly;
  if (!poly.build(points, scratch)) {
    return std::nullopt;
  }
  return poly;
}

bool ConvexPolyhedron::fromPoints(std::span<const Eigen::Vector3d> points, HullScratch& scratch,
                                  ConvexPolyhedron& out) {
  if (points.size() < 4 ||
      points.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3)) {
    return false;
  }
  // Room for the largest hull of this many points, in the scratch and in `out`.
  scratch.reserve(points.size());
  out.reserve(points.size());
  return out.build(points, scratch);
}

bool ConvexPolyhedron::build(std::span<const Eigen::Vector3d> points, HullScratch& scratch) {
  ConvexPolyhedron& poly = *this;
  if (points.size() < 4 ||
      points.size() > static_cast<std::size_t>(std::numeric_limits<int>::max() / 3)) {
    return false;
  }
  for (const auto& p : points) {
    if (!p.allFinite()) {
      return false;
    }
  }
  if (!quickhull(points, scratch)) {
    return false;
  }

  // Vertices are the caller's exact input points (the hull decided on their grid copies).
  poly.vertices_.clear();
  poly.vertices_.reserve(scratch.vertex_ids.size());
  for (const int id : scratch.vertex_ids) {
    poly.vertices_.push_back(points[static_cast<std::size_t>(id)]);
  }
  poly.triangles_.assign(scratch.triangles.begin(), scratch.triangles.end());
  poly.box_.setEmpty();
  for (const auto& v : poly.vertices_) {
    poly.box_.extend(v);
  }
  facePlanes(scratch, coordinateScale(poly.box_), poly.planes_);
  poly.planes_.insert(poly.planes_.end(), scratch.rim_planes.begin(), scratch.rim_planes.end());

  // Volume and volume centroid by decomposing into tetrahedra (ref, a, b, c), one per
  // boundary triangle; ref is the vertex mean so the terms stay well conditioned.
  Eigen::Vector3d ref = Eigen::Vector3d::Zero();
  for (const auto& v : poly.vertices_) {
    ref += v;
  }
  ref /= static_cast<double>(poly.vertices_.size());
  double volume = 0.0;
  Eigen::Vector3d moment = Eigen::Vector3d::Zero();
  for (const auto& t : poly.triangles_) {
    const Eigen::Vector3d& a = poly.vertices_[t[0]];
    const Eigen::Vector3d& b = poly.vertices_[t[1]];
    const Eigen::Vector3d& c = poly.vertices_[t[2]];
    const double v = (a - ref).dot((b - ref).cross(c - ref)) / 6.0;
    volume += v;
    moment += v * (ref + a + b + c) / 4.0;
  }
  const double diag = poly.box_.diagonal().norm();
  // A flat hull has volume at round-off level; its centroid falls back to the vertex
  // mean, which lies in the plane of the points.
  if (volume > 1e-12 * diag * diag * diag) {
    poly.volume_ = volume;
    poly.centroid_ = moment / volume;
  } else {
    poly.volume_ = std::max(volume, 0.0);
    poly.centroid_ = ref;
  }
  poly.radius_ = 0.0;
  for (const auto& v : poly.vertices_) {
    poly.radius_ = std::max(poly.radius_, (v - poly.centroid_).norm());
  }
  return true;
}

namespace {

// Capacity for `n`, at least doubled when it grows, so that inputs growing a little every call
// reallocate only now and then.
template <typename T>
void reserveGrowing(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(std::max(n, 2 * v.capacity()));
}

// A simplicial hull of V <= points vertices has 2 V - 4 triangles.
std::size_t maxTriangles(std::size_t points) { return points >= 4 ? 2 * points - 4 : 0; }

}  // namespace

void ConvexPolyhedron::reserve(std::size_t points) {
  reserveGrowing(vertices_, points);
  reserveGrowing(triangles_, maxTriangles(points));
  // A flat hull's rim planes come on top of its two face planes.
  reserveGrowing(planes_, std::max(maxTriangles(points), points + 2));
}

void HullScratch::reserve(std::size_t points) {
  reserveGrowing(rim_planes, points);
  work.reserve(points);
  reserveGrowing(vertex_ids, points);
  reserveGrowing(triangles, maxTriangles(points));
  reserveGrowing(planes, maxTriangles(points));
  reserveGrowing(neighbors, maxTriangles(points));
  reserveGrowing(parent, maxTriangles(points));
}

bool ConvexPolyhedron::contains(const Eigen::Vector3d& p, double tolerance) const {
  return std::all_of(planes_.begin(), planes_.end(), [&](const Plane& plane) {
    return plane.normal.dot(p) + plane.offset <= tolerance;
  });
}

namespace {

// Cyrus–Beck: clip a + t (b − a), t ∈ [0, 1], against the half-spaces n·x + offset <= −margin.
std::optional<std::pair<double, double>> clipAgainstPlanes(
    const std::vector<ConvexPolyhedron::Plane>& planes, const Eigen::Vector3d& a,
    const Eigen::Vector3d& b, double margin) {
  const Eigen::Vector3d d = b - a;
  double t0 = 0.0;
  double t1 = 1.0;
  for (const auto& plane : planes) {
    const double num = plane.normal.dot(a) + plane.offset + margin;  // > 0: a is outside
    const double den = plane.normal.dot(d);  // < 0: the segment enters through this plane
    if (den == 0.0) {
      if (num > 0.0) {
        return std::nullopt;  // parallel and outside
      }
      continue;
    }
    const double t = -num / den;
    if (den < 0.0) {
      t0 = std::max(t0, t);
    } else {
      t1 = std::min(t1, t);
    }
    if (t0 > t1) {
      return std::nullopt;
    }
  }
  return std::make_pair(t0, t1);
}

}  // namespace

std::optional<std::pair<double, double>> ConvexPolyhedron::clipSegment(
    const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
  return clipAgainstPlanes(planes_, a, b, 0.0);
}

bool ConvexPolyhedron::intersectsSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                         double min_length) const {
  // Cheap reject: the segment must come within the bounding sphere.
  const Eigen::Vector3d d = b - a;
  const double len2 = d.squaredNorm();
  const double s = len2 > 0.0 ? std::clamp((centroid_ - a).dot(d) / len2, 0.0, 1.0) : 0.0;
  if ((a + s * d - centroid_).norm() > radius_) {
    return false;
  }
  const auto interval = clipAgainstPlanes(planes_, a, b, interiorMargin(box_));
  return interval && (interval->second - interval->first) * std::sqrt(len2) > min_length;
}

}  // namespace topex
