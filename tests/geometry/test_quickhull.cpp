// Our hull (quickhull.hpp) against qhull, the reference it replaced, on the inputs the planner
// gives it: random clouds, spheres, cubes and lattices (many coplanar points), a Fibonacci ray
// cast in a box room (analytic and through the real occupancy map), nearly flat, duplicated and
// collinear sets. Every hull is also checked on its own: its vertices are input points, its
// surface is closed (V − E + F = 2, each edge's neighbour across it), and every input point is
// inside every plane. And a warm scratch allocates nothing, operator new or malloc.

#include "topex/geometry/quickhull.hpp"

#include "qhull_reference.hpp"
#include "topex/geometry/convex_polyhedron.hpp"
#include "topex/geometry/fibonacci_sphere.hpp"
#include "topex/mapping/coverage_polyhedron.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex_rt/alloc_counter.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <random>
#include <vector>

namespace topex {
namespace {

using Eigen::Vector3d;
using Points = std::vector<Vector3d>;

double scaleOf(const Points& pts) {
  double s = 1.0;
  for (const Vector3d& p : pts) s = std::max(s, p.cwiseAbs().maxCoeff());
  return s;
}

double volumeOf(const Points& pts, const HullScratch& h) {
  Vector3d ref = Vector3d::Zero();
  for (const int id : h.vertex_ids) ref += pts[static_cast<std::size_t>(id)];
  ref /= static_cast<double>(h.vertex_ids.size());
  double v = 0.0;
  for (const auto& t : h.triangles) {
    const auto at = [&](int i) { return pts[static_cast<std::size_t>(h.vertex_ids[i])] - ref; };
    v += at(t[0]).dot(at(t[1]).cross(at(t[2]))) / 6.0;
  }
  return v;
}

std::vector<int> sortedVertices(const HullScratch& h) {
  std::vector<int> v = h.vertex_ids;
  std::sort(v.begin(), v.end());
  return v;
}

// Everything a hull must be, whatever its input; `tol` in metres.
void expectValidHull(const Points& pts, const HullScratch& h, double tol) {
  const int V = static_cast<int>(h.vertex_ids.size());
  const int F = static_cast<int>(h.triangles.size());
  ASSERT_GE(V, 3);
  const std::vector<int> ids = sortedVertices(h);
  EXPECT_TRUE(std::adjacent_find(ids.begin(), ids.end()) == ids.end()) << "a vertex twice";
  ASSERT_GE(ids.front(), 0);
  ASSERT_LT(ids.back(), static_cast<int>(pts.size())) << "every vertex is an input point";
  ASSERT_EQ(h.planes.size(), h.triangles.size());
  ASSERT_EQ(h.neighbors.size(), h.triangles.size());
  std::vector<int> uses(static_cast<std::size_t>(V), 0);
  for (int t = 0; t < F; ++t) {
    const auto& tri = h.triangles[static_cast<std::size_t>(t)];
    for (int i = 0; i < 3; ++i) {
      const int a = tri[static_cast<std::size_t>(i)];
      const int b = tri[static_cast<std::size_t>((i + 1) % 3)];
      ASSERT_TRUE(a >= 0 && a < V && a != b);
      ++uses[static_cast<std::size_t>(a)];
      // The neighbour across (a, b) runs the edge as (b, a) and points back.
      const int u = h.neighbors[static_cast<std::size_t>(t)][static_cast<std::size_t>(i)];
      ASSERT_TRUE(u >= 0 && u < F && u != t);
      const auto& other = h.triangles[static_cast<std::size_t>(u)];
      bool back = false;
      for (int j = 0; j < 3; ++j) {
        back = back || (other[static_cast<std::size_t>(j)] == b &&
                        other[static_cast<std::size_t>((j + 1) % 3)] == a &&
                        h.neighbors[static_cast<std::size_t>(u)][static_cast<std::size_t>(j)] == t);
      }
      ASSERT_TRUE(back) << "triangle " << t << " edge " << i;
    }
  }
  EXPECT_EQ(std::count(uses.begin(), uses.end(), 0), 0) << "a vertex on no triangle";
  ASSERT_EQ(3 * F % 2, 0);
  EXPECT_EQ(V - 3 * F / 2 + F, 2) << "Euler characteristic";

  std::vector<ConvexPolyhedron::Plane> planes = h.planes;
  planes.insert(planes.end(), h.rim_planes.begin(), h.rim_planes.end());
  for (std::size_t t = 0; t < h.triangles.size(); ++t) {
    const ConvexPolyhedron::Plane& plane = h.planes[t];
    EXPECT_NEAR(plane.normal.norm(), 1.0, 1e-12);
    for (const int i : h.triangles[t]) {
      const Vector3d& v = pts[static_cast<std::size_t>(h.vertex_ids[static_cast<std::size_t>(i)])];
      EXPECT_NEAR(plane.normal.dot(v) + plane.offset, 0.0, tol) << "a triangle off its plane";
    }
  }
  double worst = -1.0;
  for (const ConvexPolyhedron::Plane& plane : planes) {
    for (const Vector3d& p : pts) worst = std::max(worst, plane.normal.dot(p) + plane.offset);
  }
  EXPECT_LE(worst, tol) << "an input point outside a plane";
}

// Our hull and qhull's of `pts`: ours valid, the volumes within `rel_volume` (relative, or
// `abs_volume`, whichever is larger), and the same vertices when `same_vertices`.
void expectMatchesQhull(const Points& pts, double rel_volume, bool same_vertices,
                        double abs_volume = 0.0) {
  HullScratch ours;
  HullScratch ref;
  ASSERT_TRUE(quickhull(pts, ours));
  ASSERT_TRUE(test::qhullReference(pts, ref));
  const double tol = 1e-10 * scaleOf(pts);
  expectValidHull(pts, ours, tol);
  const double expected = volumeOf(pts, ref);
  EXPECT_NEAR(volumeOf(pts, ours), expected, std::max(rel_volume * expected, abs_volume));
  if (same_vertices) {
    EXPECT_EQ(sortedVertices(ours), sortedVertices(ref));
  }
}

Points randomCloud(std::size_t n, unsigned seed, const Vector3d& centre, bool gaussian) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-3.0, 3.0);
  std::normal_distribution<double> g(0.0, 2.0);
  Points pts;
  for (std::size_t i = 0; i < n; ++i) {
    pts.push_back(gaussian ? centre + Vector3d(g(rng), g(rng), g(rng))
                           : centre + Vector3d(u(rng), u(rng), u(rng)));
  }
  return pts;
}

Eigen::Matrix3d randomRotation(unsigned seed) {
  std::mt19937 rng(seed);
  std::normal_distribution<double> g;
  return Eigen::Quaterniond(g(rng), g(rng), g(rng), g(rng)).normalized().toRotationMatrix();
}

// k × k × k points `spacing` apart from `origin`; only the surface ones when `shell`.
Points lattice(int k, double spacing, const Vector3d& origin, bool shell) {
  Points pts;
  for (int i = 0; i < k; ++i) {
    for (int j = 0; j < k; ++j) {
      for (int l = 0; l < k; ++l) {
        const bool surface = i == 0 || j == 0 || l == 0 || i == k - 1 || j == k - 1 || l == k - 1;
        if (!shell || surface) pts.push_back(origin + spacing * Vector3d(i, j, l));
      }
    }
  }
  return pts;
}

TEST(Quickhull, RandomCloudsMatchQhull) {
  for (const std::size_t n : {4u, 5u, 8u, 20u, 100u, 1000u, 5000u}) {
    for (unsigned seed = 1; seed <= 3; ++seed) {
      for (const bool gaussian : {false, true}) {
        SCOPED_TRACE(testing::Message() << n << " points, seed " << seed << ", " << gaussian);
        const Vector3d centre = seed == 3 ? Vector3d(120.0, -45.0, 7.5) : Vector3d::Zero();
        expectMatchesQhull(randomCloud(n, seed, centre, gaussian), 1e-9, true);
      }
    }
  }
}

TEST(Quickhull, PointsOnASphereAreAllVertices) {
  std::mt19937 rng(5);
  std::normal_distribution<double> g;
  Points random;
  for (int i = 0; i < 2000; ++i) random.push_back(5.0 * Vector3d(g(rng), g(rng), g(rng)).normalized());
  Points fibonacci;
  for (const Vector3d& d : fibonacciSphere(500)) fibonacci.push_back(Vector3d(3, 2, 1) + 2.0 * d);
  for (const Points* pts : {&random, &fibonacci}) {
    expectMatchesQhull(*pts, 1e-9, true);
    HullScratch h;
    ASSERT_TRUE(quickhull(*pts, h));
    EXPECT_EQ(h.vertex_ids.size(), pts->size());
  }
}

TEST(Quickhull, CubesAndLatticesGiveTheirCorners) {
  for (int k = 2; k <= 10; ++k) {
    for (const bool shell : {false, true}) {
      SCOPED_TRACE(testing::Message() << k << "^3 lattice, shell " << shell);
      // 0.1 is not a binary fraction: coplanar points are coplanar only as the same doubles.
      const Points pts = lattice(k, 0.1, Vector3d(-3.3, 1.7, 0.25), shell);
      HullScratch h;
      ASSERT_TRUE(quickhull(pts, h));
      expectValidHull(pts, h, 1e-10 * scaleOf(pts));
      EXPECT_EQ(h.vertex_ids.size(), 8u) << "face points are on, not above, the faces";
      const double side = 0.1 * (k - 1);
      EXPECT_NEAR(volumeOf(pts, h), side * side * side, 1e-12);
      const auto poly = ConvexPolyhedron::fromPoints(pts);
      ASSERT_TRUE(poly.has_value());
      EXPECT_EQ(poly->planes().size(), 6u);
      expectMatchesQhull(pts, 1e-9, false);
    }
  }
}

TEST(Quickhull, RotatedLatticeStaysAccurate) {
  // Rotated, the faces are flat only to rounding: the hull may keep points bulging by an ulp.
  for (unsigned seed = 1; seed <= 4; ++seed) {
    const Eigen::Matrix3d r = randomRotation(seed);
    Points pts;
    for (const Vector3d& p : lattice(9, 0.25, Vector3d::Constant(-1.0), false)) {
      pts.push_back(Vector3d(4, -2, 1) + r * p);
    }
    SCOPED_TRACE(testing::Message() << "seed " << seed);
    HullScratch h;
    ASSERT_TRUE(quickhull(pts, h));
    expectValidHull(pts, h, 1e-10 * scaleOf(pts));
    EXPECT_NEAR(volumeOf(pts, h), 8.0, 8.0 * 1e-12);
    expectMatchesQhull(pts, 1e-9, false);
  }
}

// The coverage polyhedron's input (§IV-A.1): the point p and each ray's end, at a wall of the box
// [lo, hi] or at `range`. With `voxel` > 0 the wall hits are voxel centres in single precision,
// as OccupancyMap::castRay returns them: whole walls of exactly coplanar points.
Points roomRayCast(const Vector3d& p, const Vector3d& lo, const Vector3d& hi, double range,
                   double voxel) {
  Points pts{p};
  for (const Vector3d& d : fibonacciSphere(500)) {
    double t = range;
    for (int k = 0; k < 3; ++k) {
      if (d[k] > 0) t = std::min(t, (hi[k] - p[k]) / d[k]);
      if (d[k] < 0) t = std::min(t, (lo[k] - p[k]) / d[k]);
    }
    Vector3d end = p + t * d;
    if (voxel > 0.0 && t < range) {
      for (int k = 0; k < 3; ++k) {
        end[k] = static_cast<float>((std::floor(end[k] / voxel) + 0.5) * voxel);
      }
    }
    pts.push_back(end);
  }
  return pts;
}

TEST(Quickhull, FibonacciRayCastInABoxRoom) {
  const Vector3d p(0.31, -0.42, 1.13);
  for (const double voxel : {0.0, 0.1}) {
    SCOPED_TRACE(testing::Message() << "voxel " << voxel);
    // A room, then a corridor longer than the 10 m range: part of the hull is the range sphere.
    expectMatchesQhull(roomRayCast(p, {-2.0, -3.0, 0.0}, {4.0, 2.0, 2.5}, 10.0, voxel), 1e-9,
                       false);
    expectMatchesQhull(roomRayCast(p, {-30.0, -1.5, 0.0}, {30.0, 1.5, 2.5}, 10.0, voxel), 1e-9,
                       false);
  }
}

TEST(Quickhull, CoveragePolyhedronOfAScannedRoom) {
  // A closed 6 x 5 x 3 m room scanned from two places, each return 5 cm into its wall.
  const Vector3d lo(-2.9, -2.3, -1.3);
  const Vector3d hi(3.1, 2.7, 1.7);
  OccupancyMap map{MapParams{}};
  for (const Vector3d& o : {Vector3d(0.05, 0.05, 0.05), Vector3d(-1.5, -1, 0.5)}) {
    Points scan;
    for (const Vector3d& d : fibonacciSphere(20000)) {
      double t = 1e9;
      int axis = 0;
      for (int k = 0; k < 3; ++k) {
        const double tk = d[k] > 0 ? (hi[k] - o[k]) / d[k] : d[k] < 0 ? (lo[k] - o[k]) / d[k] : 1e9;
        if (tk < t) {
          t = tk;
          axis = k;
        }
      }
      Vector3d into = Vector3d::Zero();
      into[axis] = d[axis] > 0 ? 0.05 : -0.05;
      scan.push_back(o + t * d + into);
    }
    map.insertScan(scan, o);
  }
  const CoverageParams params;
  const Vector3d p(0.3, -0.2, 0.1);
  // The points CoveragePolyhedronBuilder::build hulls, cast the same way.
  Points pts{p};
  for (const Vector3d& d : fibonacciSphere(params.num_rays)) {
    pts.push_back(map.castRay(p, d, params.coverage_range).end);
  }
  expectMatchesQhull(pts, 1e-9, false);
  const auto built = CoveragePolyhedronBuilder(params).build(map, p);
  const auto direct = ConvexPolyhedron::fromPoints(pts);
  ASSERT_TRUE(built.has_value() && direct.has_value());
  EXPECT_EQ(built->volume(), direct->volume());
  EXPECT_EQ(built->vertices().size(), direct->vertices().size());
}

TEST(Quickhull, NearlyFlatSetsGiveThinHulls) {
  std::mt19937 rng(9);
  std::uniform_real_distribution<double> u(-2.0, 2.0);
  for (const double thickness : {1e-3, 1e-6, 1e-9, 1e-12, 0.0}) {
    for (const bool tilted : {false, true}) {
      SCOPED_TRACE(testing::Message() << "thickness " << thickness << " tilted " << tilted);
      const Eigen::Matrix3d r = tilted ? randomRotation(3) : Eigen::Matrix3d::Identity();
      Points pts;
      for (int i = 0; i < 200; ++i) {
        pts.push_back(Vector3d(1, 2, 0.5) + r * Vector3d(u(rng), u(rng), 0.5 * thickness * u(rng)));
      }
      HullScratch h;
      ASSERT_TRUE(quickhull(pts, h));
      expectValidHull(pts, h, 1e-10 * scaleOf(pts));
      const double volume = volumeOf(pts, h);
      EXPECT_GE(volume, -1e-12);
      EXPECT_LE(volume, 16.0 * 2.0 * thickness + 1e-10);  // area times the slab
      // qhull's joggle (about 1e-11 here) sets its own thin volume; thick sets agree closely.
      expectMatchesQhull(pts, thickness >= 1e-6 ? 1e-9 : 1.0, false, 1e-9);
    }
  }
}

TEST(Quickhull, ExactlyFlatSetIsTheDoubleCoveredPolygon) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  Points pts;
  for (int i = 0; i < 300; ++i) {
    const Vector3d q(u(rng), u(rng), 0.75);
    if (q.head<2>().norm() < 1.0) pts.push_back(q);
  }
  HullScratch h;
  ASSERT_TRUE(quickhull(pts, h));
  expectValidHull(pts, h, 1e-12);
  EXPECT_EQ(h.triangles.size(), 2 * (h.vertex_ids.size() - 2));
  EXPECT_EQ(h.rim_planes.size(), h.vertex_ids.size());
  const auto poly = ConvexPolyhedron::fromPoints(pts);
  ASSERT_TRUE(poly.has_value());
  EXPECT_NEAR(poly->volume(), 0.0, 1e-15);
  EXPECT_TRUE(poly->contains(Vector3d(0.1, -0.2, 0.75), 1e-9));
  EXPECT_FALSE(poly->contains(Vector3d(0.1, -0.2, 0.76), 1e-9)) << "above the plane";
  EXPECT_FALSE(poly->contains(Vector3d(1.2, 0.0, 0.75), 1e-9)) << "in the plane, off the rim";
  EXPECT_FALSE(poly->intersectsSegment({0, 0, 0}, {0, 0, 1})) << "no interior to cut";
  // A square: four vertices, two triangles a side.
  HullScratch square;
  ASSERT_TRUE(quickhull(Points{{0, 0, 1}, {1, 0, 1}, {1, 1, 1}, {0, 1, 1}}, square));
  EXPECT_EQ(square.vertex_ids.size(), 4u);
  EXPECT_EQ(square.triangles.size(), 4u);
}

TEST(Quickhull, DuplicatesChangeNothing) {
  const Points cloud = randomCloud(300, 21, Vector3d::Zero(), false);
  Points repeated;
  for (int r = 0; r < 3; ++r) repeated.insert(repeated.end(), cloud.begin(), cloud.end());
  std::shuffle(repeated.begin(), repeated.end(), std::mt19937(2));
  HullScratch once;
  HullScratch thrice;
  ASSERT_TRUE(quickhull(cloud, once));
  ASSERT_TRUE(quickhull(repeated, thrice));
  expectValidHull(repeated, thrice, 1e-10 * scaleOf(repeated));
  EXPECT_EQ(thrice.vertex_ids.size(), once.vertex_ids.size());
  EXPECT_NEAR(volumeOf(repeated, thrice), volumeOf(cloud, once), 1e-12 * volumeOf(cloud, once));
  Points corners;
  for (int r = 0; r < 5; ++r) {
    for (const Vector3d& c : lattice(2, 1.0, Vector3d::Zero(), false)) corners.push_back(c);
  }
  HullScratch cube;
  ASSERT_TRUE(quickhull(corners, cube));
  EXPECT_EQ(cube.vertex_ids.size(), 8u);
  EXPECT_NEAR(volumeOf(corners, cube), 1.0, 1e-14);
}

TEST(Quickhull, CollinearAndCoincidentGiveNoHull) {
  // Exactly on one line (small integers are exact on any grid): no hull.
  Points line;
  for (int i = 0; i < 10; ++i) line.push_back(Vector3d(1 + i, 2 - 2 * i, 3 + 4 * i));
  HullScratch h;
  EXPECT_FALSE(quickhull(line, h));
  EXPECT_TRUE(h.vertex_ids.empty() && h.triangles.empty());
  EXPECT_FALSE(quickhull(Points(6, Vector3d(1, 2, 3)), h));
  EXPECT_FALSE(ConvexPolyhedron::fromPoints(line).has_value());
  // One point off the line makes it a flat triangle, one more off the plane a tetrahedron.
  line.push_back(Vector3d(0, 0, 0));
  ASSERT_TRUE(quickhull(line, h));
  expectValidHull(line, h, 1e-12);
  EXPECT_EQ(h.vertex_ids.size(), 3u);
  EXPECT_EQ(h.rim_planes.size(), 3u);
  line.push_back(Vector3d(0, 0, 1));
  ASSERT_TRUE(quickhull(line, h));
  expectValidHull(line, h, 1e-12);
  EXPECT_EQ(h.vertex_ids.size(), 4u);
  // A line computed in doubles is straight only to rounding: a needle of a hull or none, and
  // a valid one when there is one.
  Points computed;
  for (int i = 0; i < 10; ++i) {
    computed.push_back(Vector3d(1, 2, 3) + 0.37 * i * Vector3d(1, -2, 0.5));
  }
  if (quickhull(computed, h)) {
    expectValidHull(computed, h, 1e-10 * scaleOf(computed));
    EXPECT_LT(std::abs(volumeOf(computed, h)), 1e-18);
  }
}

// Few points on a small integer lattice, scaled by an inexact 0.1: coplanar, collinear and
// repeated points at every turn, the worst case for a hull without exact decisions.
TEST(Quickhull, RandomLatticeSubsets) {
  std::mt19937 rng(11);
  std::uniform_int_distribution<int> coord(0, 3);
  std::uniform_int_distribution<int> size(4, 40);
  int solids = 0;
  int flats = 0;
  for (int trial = 0; trial < 2000; ++trial) {
    SCOPED_TRACE(testing::Message() << "trial " << trial);
    Points pts;
    const int n = size(rng);
    for (int i = 0; i < n; ++i) {
      pts.push_back(Vector3d(5, -1, 2) + 0.1 * Vector3d(coord(rng), coord(rng), coord(rng)));
    }
    HullScratch h;
    HullScratch ref;
    const bool ours = quickhull(pts, h);
    ASSERT_TRUE(test::qhullReference(pts, ref));
    const double expected = volumeOf(pts, ref);
    if (!ours) {
      EXPECT_LT(expected, 1e-12) << "no hull only for points on a line";
      continue;
    }
    expectValidHull(pts, h, 1e-10 * scaleOf(pts));
    if (::testing::Test::HasFatalFailure()) return;
    const double volume = volumeOf(pts, h);
    EXPECT_NEAR(volume, expected, 1e-9 * std::max(expected, 1e-3));
    (h.rim_planes.empty() ? solids : flats) += 1;
  }
  EXPECT_GT(solids, 1000);
  EXPECT_GT(flats, 0) << "the trials should reach the flat case too";
}

TEST(Quickhull, WarmScratchAllocatesNothing) {
  const Points big = randomCloud(5000, 3, Vector3d::Zero(), true);
  std::vector<Points> inputs = {randomCloud(5000, 4, Vector3d(10, 0, 0), false),
                                lattice(12, 0.1, Vector3d::Zero(), false),
                                randomCloud(37, 5, Vector3d::Zero(), true)};
  Points flat;
  for (const Vector3d& p : randomCloud(400, 6, Vector3d::Zero(), false)) {
    flat.push_back({p.x(), p.y(), 1.0});
  }
  inputs.push_back(flat);
  Points sphere;
  for (const Vector3d& d : fibonacciSphere(4000)) sphere.push_back(2.0 * d);
  inputs.push_back(sphere);

  HullScratch scratch;
  ConvexPolyhedron hull;
  {
    const rt::alloc_counter::Scope cold;
    ASSERT_TRUE(ConvexPolyhedron::fromPoints(big, scratch, hull));
    EXPECT_GT(cold.allocations(), 0u) << "a cold scratch grows";
  }
  for (const Points& pts : inputs) {
    const rt::alloc_counter::Scope scope;
    ASSERT_TRUE(ConvexPolyhedron::fromPoints(pts, scratch, hull));
    const rt::alloc_counter::Counts c = scope.counted();
    EXPECT_EQ(c.allocations, 0u) << pts.size() << " points";
    EXPECT_EQ(c.c_allocations, 0u);
  }
  if (rt::alloc_counter::counts_malloc()) {
    // The reference would not pass: qhull mallocs its working memory in every call.
    HullScratch ref;
    ASSERT_TRUE(test::qhullReference(big, ref));
    const rt::alloc_counter::Scope scope;
    ASSERT_TRUE(test::qhullReference(big, ref));
    EXPECT_GT(scope.counted().c_allocations, 0u);
  }
}

}  // namespace
}  // namespace topex
