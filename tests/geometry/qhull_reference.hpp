#pragma once
// qhull as the reference for our own hull (quickhull.hpp), for tests only: the production path
// never calls it. Run as ConvexPolyhedron::fromPoints ran it before: "qhull QJ Pp" (joggled input,
// so near-flat sets give a thin simplicial hull).

#include <Eigen/Core>

#include <span>

#include "topex/geometry/convex_polyhedron.hpp"

namespace topex::test {

// qhull's hull of `points` into `out`'s vertex_ids, triangles (outward on qhull's joggled
// coordinates), planes and neighbors (in qhull's order, not by edge); rim_planes is left empty.
// False when qhull finds no hull.
bool qhullReference(std::span<const Eigen::Vector3d> points, HullScratch& out);

}  // namespace topex::test
