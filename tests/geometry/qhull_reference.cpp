#include "qhull_reference.hpp"

#include <array>
#include <cstdio>
#include <vector>

extern "C" {
#include <libqhull_r/qhull_ra.h>
}

namespace topex::test {
namespace {

// qhull writes warnings and errors to a FILE; keep them off the test's output.
FILE* qhullSink() {
  static FILE* const sink = std::fopen("/dev/null", "w");
  return sink;
}

}  // namespace

bool qhullReference(std::span<const Eigen::Vector3d> points, HullScratch& out) {
  out.vertex_ids.clear();
  out.triangles.clear();
  out.planes.clear();
  out.neighbors.clear();
  out.rim_planes.clear();
  FILE* sink = qhullSink();
  if (sink == nullptr || points.size() < 4) return false;
  std::vector<double> coords;
  for (const Eigen::Vector3d& p : points) coords.insert(coords.end(), {p.x(), p.y(), p.z()});
  char command[] = "qhull QJ Pp";
  qhT qh_storage;
  qhT* qh = &qh_storage;
  qh_zero(qh, sink);
  const int numpoints = static_cast<int>(points.size());
  const int exitcode = qh_new_qhull(qh, 3, numpoints, coords.data(), False, command, nullptr, sink);
  bool ok = exitcode == 0;
  if (ok) {
    // Our index of each vertex and facet is kept in its visitid, free once qhull is done.
    vertexT* vertex = nullptr;
    vertexT** vertexp = nullptr;
    FORALLvertices {
      const int point_id = qh_pointid(qh, vertex->point);
      if (point_id < 0 || point_id >= numpoints) {
        ok = false;
        break;
      }
      vertex->visitid = static_cast<unsigned int>(out.vertex_ids.size());
      out.vertex_ids.push_back(point_id);
    }
    facetT* facet = nullptr;
    unsigned int facet_count = 0;
    FORALLfacets { facet->visitid = facet_count++; }
    FORALLfacets {
      if (!ok) break;
      std::array<int, 3> tri{-1, -1, -1};
      std::array<const double*, 3> pts{};
      int k = 0;
      FOREACHvertex_(facet->vertices) {
        if (k < 3 && vertex->visitid < out.vertex_ids.size()) {
          tri[k] = static_cast<int>(vertex->visitid);
          pts[k] = vertex->point;
        }
        ++k;
      }
      if (k != 3 || tri[0] < 0 || tri[1] < 0 || tri[2] < 0) {
        ok = false;  // "QJ" output is simplicial
        break;
      }
      const Eigen::Vector3d n(facet->normal[0], facet->normal[1], facet->normal[2]);
      const Eigen::Map<const Eigen::Vector3d> p0(pts[0]), p1(pts[1]), p2(pts[2]);
      if ((p1 - p0).cross(p2 - p0).dot(n) < 0.0) std::swap(tri[1], tri[2]);
      std::array<int, 3> adjacent{-1, -1, -1};
      facetT* neighbor = nullptr;
      facetT** neighborp = nullptr;
      int m = 0;
      FOREACHneighbor_(facet) {
        if (m < 3 && neighbor->visitid < facet_count) adjacent[m] = static_cast<int>(neighbor->visitid);
        ++m;
      }
      if (m != 3 || adjacent[0] < 0 || adjacent[1] < 0 || adjacent[2] < 0) {
        ok = false;
        break;
      }
      out.triangles.push_back(tri);
      out.planes.push_back({n.normalized(), facet->offset});
      out.neighbors.push_back(adjacent);
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong = 0;
  int totlong = 0;
  qh_memfreeshort(qh, &curlong, &totlong);
  return ok && out.triangles.size() >= 4;
}

}  // namespace topex::test
