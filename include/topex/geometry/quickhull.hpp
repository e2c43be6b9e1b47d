#pragma once
// 3D convex hull by Quickhull (Barber, Dobkin and Huhdanpaa, "The Quickhull algorithm for convex
// hulls", ACM TOMS 22(4), 1996) on working memory the caller keeps, for the stage threads that
// must not allocate once warmed (STYLE.md rule 7).
//
// Robustness: the points are snapped to an integer grid of 2^40 steps across their bounding box
// (about 1e-12 of its size), and every combinatorial decision (is a point above a facet) is an
// exact integer orientation test there, behind a floating-point filter. On the grid the hull is
// exactly convex and simplicial, whatever the input: coplanar points on a wall are simply not
// above its facets, duplicates not above anything. The output planes are the grid facets'
// (exact normals, rounded), through the facets' input points, so every input point lies inside
// every plane to within about two grid steps.
//
// Degenerate input, decided on the grid: all points in one plane give a flat hull, the convex
// polygon covered twice (a top and a bottom fan, volume zero) with one plane per rim edge in
// rim_planes, since no triangle faces outward there; all points on one line or one point give
// no hull.

#include <Eigen/Core>

#include <array>
#include <cstddef>
#include <cstdint>
#include <span>
#include <vector>

namespace topex {

struct HullScratch;

// Quickhull's working memory, reused between calls; reserve() sizes it for a number of points.
struct QuickhullWork {
  using GridPoint = std::array<std::int64_t, 3>;

  struct Face {
    std::array<int, 3> vertex{};    // point indices, counter-clockwise seen from outside
    std::array<int, 3> neighbor{};  // the face across edge (vertex[i], vertex[(i + 1) % 3])
    std::array<double, 3> normal{};  // the exact grid normal (b − a) × (c − a), rounded
    double furthest_distance = 0.0;  // normal · (point − a) of the furthest outside point
    int outside = -1;                // first point of the outside set (linked through next)
    int furthest = -1;
    int work_prev = -1;  // the list of faces whose outside set is not empty
    int work_next = -1;
    int index = -1;      // its triangle in the output
    unsigned visit = 0;  // search stamp of the last visibility test
    bool visible = false;
    bool alive = false;
  };
  struct HorizonEdge {
    int from = -1;    // the edge as the visible face ran it
    int to = -1;
    int outer = -1;   // the face beyond it, which stays
    int created = -1;  // the new face over it
  };
  struct EdgeUse {  // one triangle side, for matching neighbours of a flat hull
    int low = 0;
    int high = 0;
    int triangle = 0;
    int side = 0;
  };

  std::vector<GridPoint> grid;  // per input point
  std::vector<int> next;        // per point: the next point of its face's outside set
  std::vector<int> edge_from;   // per point: the horizon edge that starts there, or −1
  std::vector<int> edge_to;     // per point: the horizon edge that ends there, or −1
  std::vector<int> vertex_index;  // per point: its index in the output's vertex_ids, or −1
  std::vector<Face> faces;
  std::vector<int> free_faces;
  std::vector<int> visible;
  std::vector<int> pending;  // the outside points of the faces being replaced
  std::vector<HorizonEdge> horizon;
  std::vector<int> order;    // flat input: points sorted in the plane
  std::vector<int> polygon;  // flat input: the convex polygon, counter-clockwise
  std::vector<EdgeUse> edges;
  unsigned stamp = 0;

  // Room for the hull of up to `points` points (at least doubling the room when it grows).
  void reserve(std::size_t points);
};

// The hull of `points` (finite, at least 4 of them) into `out`: vertex_ids (input indices),
// outward triangles over them, one plane per triangle, the triangles across each edge, and the
// rim planes of a flat hull (empty otherwise). Returns false for points on one line or one
// point; the outputs are then empty. Allocates nothing once out.reserve(points.size()) is done.
bool quickhull(std::span<const Eigen::Vector3d> points, HullScratch& out);

}  // namespace topex
