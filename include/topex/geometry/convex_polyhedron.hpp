#pragma once
// A closed convex polyhedron (convex hull of a point set), the region type of the paper's
// coverage polyhedra Λ_coverage and DER polyhedra Λ_DER.

#include <Eigen/Core>
#include <Eigen/Geometry>

#include "topex/geometry/quickhull.hpp"

#include <array>
#include <cstddef>
#include <optional>
#include <span>
#include <utility>
#include <vector>

namespace topex {

class ConvexPolyhedron {
 public:
  // Outward plane of one facet: a point x is inside when normal·x + offset <= 0.
  struct Plane {
    Eigen::Vector3d normal;  // unit length, pointing out of the polyhedron
    double offset = 0.0;
  };

  // Convex hull of `points` (quickhull.hpp: exact on a grid of about 1e-12 of their extent).
  // Points that all lie in one plane give a flat hull of volume zero, bounded sideways by its
  // rim's planes. Returns nullopt for fewer than 4 points, non-finite input, or points that all
  // lie on one line or coincide.
  static std::optional<ConvexPolyhedron> fromPoints(std::span<const Eigen::Vector3d> points);
  // The same hull, bit for bit, written into `out` (its previous contents replaced) with the
  // working memory taken from `scratch`: once `scratch` and `out` have held this many points,
  // nothing is allocated (neither operator new nor malloc). Returns false where the other
  // overload returns nullopt; `out` is then unspecified.
  static bool fromPoints(std::span<const Eigen::Vector3d> points, HullScratch& scratch,
                         ConvexPolyhedron& out);
  // Room for the hull of up to `points` points (at least doubling the room when it grows), so
  // that a hull computed into this polyhedron, or copied into it, needs no more memory.
  void reserve(std::size_t points);

  const std::vector<Eigen::Vector3d>& vertices() const { return vertices_; }
  const std::vector<Plane>& planes() const { return planes_; }
  // Triangulated boundary as indices into vertices(), outward winding (for PLY export).
  const std::vector<std::array<int, 3>>& triangles() const { return triangles_; }

  // Volume centroid (not the vertex mean).
  const Eigen::Vector3d& centroid() const { return centroid_; }
  double volume() const { return volume_; }
  const Eigen::AlignedBox3d& boundingBox() const { return box_; }
  // Largest distance from centroid() to a vertex.
  double boundingRadius() const { return radius_; }

  // True when p is inside or within `tolerance` metres outside every facet plane.
  bool contains(const Eigen::Vector3d& p, double tolerance = 0.0) const;
  // Parameter interval [t0, t1] ⊂ [0, 1] of the segment a + t (b − a) inside the polyhedron.
  std::optional<std::pair<double, double>> clipSegment(const Eigen::Vector3d& a,
                                                       const Eigen::Vector3d& b) const;
  // True when the open segment passes through the interior by more than `min_length` metres.
  bool intersectsSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                         double min_length = 1e-6) const;
  // True when the two solids share interior or boundary points (GJK on the vertex sets).
  bool overlaps(const ConvexPolyhedron& other) const;

 private:
  // fromPoints into this polyhedron, its previous contents replaced.
  bool build(std::span<const Eigen::Vector3d> points, HullScratch& scratch);

  std::vector<Eigen::Vector3d> vertices_;
  std::vector<Plane> planes_;
  std::vector<std::array<int, 3>> triangles_;
  Eigen::Vector3d centroid_ = Eigen::Vector3d::Zero();
  double volume_ = 0.0;
  Eigen::AlignedBox3d box_;
  double radius_ = 0.0;
};

// Working storage of ConvexPolyhedron::fromPoints, kept by its owner between calls.
struct HullScratch {
  std::vector<int> vertex_ids;                   // input point index of each hull vertex
  std::vector<std::array<int, 3>> triangles;     // indices into vertex_ids, outward winding
  std::vector<ConvexPolyhedron::Plane> planes;   // one per triangle
  std::vector<std::array<int, 3>> neighbors;     // [t][i]: across edge (t[i], t[(i + 1) % 3])
  std::vector<ConvexPolyhedron::Plane> rim_planes;  // a flat hull's sides, which no triangle faces
  std::vector<int> parent;                       // union-find over the triangles' planes
  QuickhullWork work;

  // Room for the hull of up to `points` points (at least doubling the room when it grows).
  void reserve(std::size_t points);
};

}  // namespace topex
