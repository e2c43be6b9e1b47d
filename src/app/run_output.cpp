#include "run_output.hpp"

#include "topex/graph/topological_graph.hpp"
#include "topex/planning/explorer.hpp"

#include <map>
#include <set>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <sstream>
#include <stdexcept>

namespace topex {

namespace {

std::string quoted(const std::string& s) {
  std::string out = "\"";
  for (char ch : s) {
    if (ch == '"' || ch == '\\') {
      out += '\\';
      out += ch;
    } else if (static_cast<unsigned char>(ch) < 0x20) {
      char buf[8];
      std::snprintf(buf, sizeof buf, "\\u%04x", ch);
      out += buf;
    } else {
      out += ch;
    }
  }
  return out + "\"";
}

std::string number(double v) {
  if (!std::isfinite(v)) return "null";
  std::ostringstream s;
  s.precision(10);
  s << v;
  return s.str();
}

std::string optionalNumber(const std::optional<double>& v) { return v ? number(*v) : "null"; }

std::ofstream openOrThrow(const std::filesystem::path& path) {
  std::ofstream out(path);
  if (!out) throw std::runtime_error(path.string() + ": cannot open for writing");
  return out;
}

// Top-down footprint of the reachable space on a 0.4 m raster, for the plots.
void writeFootprint(const std::filesystem::path& path, const GroundTruth& truth) {
  const VoxelWorld& world = truth.world();
  const double raster = 0.4;
  std::set<std::pair<long, long>> columns;
  for (size_t i = 0; i < world.cellCount(); ++i) {
    if (!truth.isReachable(i)) continue;
    const Eigen::Vector3d c = world.centerOf(world.cellAt(i));
    columns.emplace(std::lround(std::floor(c.x() / raster)), std::lround(std::floor(c.y() / raster)));
  }
  std::ofstream out = openOrThrow(path);
  out << "x,y\n";
  for (const auto& [ix, iy] : columns) {
    out << (ix + 0.5) * raster << ',' << (iy + 0.5) * raster << '\n';
  }
}

void writeGraph(const std::filesystem::path& root, const TopologicalGraph& graph) {
  std::ofstream nodes = openOrThrow(root / "graph_nodes.csv");
  nodes << "id,kind,x,y,z,volume_m3\n";
  for (const auto& [id, n] : graph.nodes()) {
    nodes << id << ',' << (n.kind == NodeKind::Coverage ? "coverage" : "frontier") << ','
          << n.position.x() << ',' << n.position.y() << ',' << n.position.z() << ',' << n.volume
          << '\n';
  }
  std::ofstream edges = openOrThrow(root / "graph_edges.csv");
  edges << "a,b,ax,ay,az,bx,by,bz,cost_m\n";
  for (const GraphEdge& e : graph.edges()) {
    const Eigen::Vector3d& a = graph.node(e.a)->position;
    const Eigen::Vector3d& b = graph.node(e.b)->position;
    edges << e.a << ',' << e.b << ',' << a.x() << ',' << a.y() << ',' << a.z() << ',' << b.x()
          << ',' << b.y() << ',' << b.z() << ',' << e.cost << '\n';
  }
}

// The graph as a PLY of vertices (coloured by kind) and edges, for MeshLab or CloudCompare.
void writeGraphPly(const std::filesystem::path& path, const TopologicalGraph& graph) {
  std::map<int, int> index;
  for (const auto& [id, n] : graph.nodes()) index.emplace(id, static_cast<int>(index.size()));
  const std::vector<GraphEdge> edges = graph.edges();
  std::ofstream out = openOrThrow(path);
  out << "ply\nformat ascii 1.0\ncomment topex topological graph: blue coverage, red frontier\n"
      << "element vertex " << index.size() << "\nproperty float x\nproperty float y\n"
      << "property float z\nproperty uchar red\nproperty uchar green\nproperty uchar blue\n"
      << "element edge " << edges.size() << "\nproperty int vertex1\nproperty int vertex2\n"
      << "end_header\n";
  for (const auto& [id, n] : graph.nodes()) {
    const bool coverage = n.kind == NodeKind::Coverage;
    out << n.position.x() << ' ' << n.position.y() << ' ' << n.position.z() << ' '
        << (coverage ? "40 90 220" : "220 40 40") << '\n';
  }
  for (const GraphEdge& e : edges) out << index.at(e.a) << ' ' << index.at(e.b) << '\n';
}

// Polyhedra as one triangle mesh PLY.
void writePolyhedraPly(const std::filesystem::path& path,
                       const std::vector<const ConvexPolyhedron*>& polyhedra) {
  size_t vertices = 0, faces = 0;
  for (const ConvexPolyhedron* p : polyhedra) {
    vertices += p->vertices().size();
    faces += p->triangles().size();
  }
  std::ofstream out = openOrThrow(path);
  out << "ply\nformat ascii 1.0\nelement vertex " << vertices
      << "\nproperty float x\nproperty float y\nproperty float z\nelement face " << faces
      << "\nproperty list uchar int vertex_indices\nend_header\n";
  for (const ConvexPolyhedron* p : polyhedra) {
    for (const Eigen::Vector3d& v : p->vertices()) out << v.x() << ' ' << v.y() << ' ' << v.z() << '\n';
  }
  size_t base = 0;
  for (const ConvexPolyhedron* p : polyhedra) {
    for (const auto& t : p->triangles()) {
      out << "3 " << base + t[0] << ' ' << base + t[1] << ' ' << base + t[2] << '\n';
    }
    base += p->vertices().size();
  }
}

}  // namespace

std::string summaryJson(const RunInfo& info, const MissionResult& r) {
  std::ostringstream j;
  j << "{\n"
    << "  \"world\": " << quoted(info.world) << ",\n"
    << "  \"planner\": " << quoted(info.planner) << ",\n"
    << "  \"seed\": " << info.seed << ",\n"
    << "  \"sim_time_s\": " << number(r.sim_time_s) << ",\n"
    << "  \"explored_volume_m3\": " << number(r.explored_volume_m3) << ",\n"
    << "  \"detected_volume_m3\": " << number(r.detected_volume_m3) << ",\n"
    << "  \"reachable_volume_m3\": " << number(r.reachable_volume_m3) << ",\n"
    << "  \"coverage\": " << number(r.coverage) << ",\n"
    << "  \"efficiency_m3s\": " << number(r.efficiency_m3s) << ",\n"
    << "  \"efficiency_active_m3s\": " << number(r.efficiency_active_m3s) << ",\n"
    << "  \"active_time_s\": " << number(r.active_time_s) << ",\n"
    << "  \"plateau_window_s\": " << number(r.plateau_window_s) << ",\n"
    << "  \"time_to_50_s\": " << optionalNumber(r.time_to_50_s) << ",\n"
    << "  \"time_to_90_s\": " << optionalNumber(r.time_to_90_s) << ",\n"
    << "  \"distance_m\": " << number(r.distance_m) << ",\n"
    << "  \"avg_speed_ms\": " << number(r.avg_speed_ms) << ",\n"
    << "  \"max_speed_ms\": " << number(r.max_speed_ms) << ",\n"
    << "  \"collisions\": " << r.collisions << ",\n"
    << "  \"completed\": " << (r.completed ? "true" : "false") << ",\n"
    << "  \"stop_reason\": " << quoted(r.stop_reason) << ",\n"
    << "  \"planner_ms\": {\"p50\": " << number(r.planner_ms_p50)
    << ", \"p99\": " << number(r.planner_ms_p99) << ", \"max\": " << number(r.planner_ms_max)
    << "},\n"
    << "  \"scans\": " << r.scans << "\n"
    << "}\n";
  return j.str();
}

void writeRunRecord(const std::string& dir, const RunInfo& info, const MissionResult& r,
                    const GroundTruth& truth) {
  namespace fs = std::filesystem;
  std::error_code ec;
  fs::create_directories(dir, ec);
  if (ec) throw std::runtime_error(dir + ": cannot create run folder: " + ec.message());
  const fs::path root(dir);

  openOrThrow(root / "summary.json") << summaryJson(info, r);

  std::ofstream timeline = openOrThrow(root / "timeline.csv");
  timeline << "t,explored_m3,detected_m3,x,y,z,speed_ms,planner_ms,coverage\n";
  for (const TimelineRow& row : r.timeline) {
    timeline << row.t << ',' << row.explored_m3 << ',' << row.detected_m3 << ','
             << row.position.x() << ',' << row.position.y() << ',' << row.position.z() << ','
             << row.speed << ',' << row.planner_ms << ',' << row.coverage << '\n';
  }

  std::ofstream trajectory = openOrThrow(root / "trajectory.csv");
  trajectory << "t,x,y,z,yaw,speed_ms\n";
  for (const TrajectoryRow& row : r.trajectory) {
    trajectory << row.t << ',' << row.position.x() << ',' << row.position.y() << ','
               << row.position.z() << ',' << row.yaw << ',' << row.speed << '\n';
  }

  std::ofstream collisions = openOrThrow(root / "collisions.csv");
  collisions << "t,x,y,z,yaw,speed_ms\n";
  for (const TrajectoryRow& row : r.collision_events) {
    collisions << row.t << ',' << row.position.x() << ',' << row.position.y() << ','
               << row.position.z() << ',' << row.yaw << ',' << row.speed << '\n';
  }

  writeFootprint(root / "footprint.csv", truth);
}

void writeRunFolder(const std::string& dir, const RunInfo& info, const MissionResult& r,
                    const ExplorationPlanner& planner, const GroundTruth& truth) {
  writeRunRecord(dir, info, r, truth);
  const std::filesystem::path root(dir);
  if (const TopologicalGraph* graph = planner.graph()) {
    writeGraph(root, *graph);
    writeGraphPly(root / "graph.ply", *graph);
  }
  if (const auto* explorer = dynamic_cast<const Explorer*>(&planner)) {
    std::vector<const ConvexPolyhedron*> coverage, ders;
    for (int i = 0; i < explorer->coverage().size(); ++i) coverage.push_back(&explorer->coverage()[i]);
    for (const auto& [id, der] : explorer->ders().regions()) ders.push_back(&der.polyhedron);
    writePolyhedraPly(root / "coverage_polyhedra.ply", coverage);
    writePolyhedraPly(root / "der_polyhedra.ply", ders);
  }

  const std::filesystem::path map_path = root / "map.bt";
  if (!planner.map().writeBinary(map_path.string())) {
    throw std::runtime_error(map_path.string() + ": cannot write the occupancy map");
  }
}

}  // namespace topex
