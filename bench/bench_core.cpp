// The core's per-planning-step pieces on maps built from simulated LiDAR scans: the coverage
// polyhedron (§IV-A.1), its hull alone against qhull's, DER clustering (Alg. 1) and cylinder A*
// (§IV-B). Single-threaded: run under `taskset -c 0`.
//
// The cave maps come from the default procedural cave flown 20 m along its first tunnel at
// 0.75 m/s with config/default.yaml's sensor at 10 Hz, replaying what Explorer::step does up to
// Alg. 1: every scan into the map and through frontier extraction, every 0.5 s a coverage
// polyhedron (2 m apart) and a DerSet::update with the frontier points gathered since. The A*
// hall cases are tests/graph's hall (26 m × 12 m × 3.2 m, and the same with a wall across it
// and a 2 m gap 3.6 m off axis) as voxel worlds scanned by the same sensor.

#include "topex/frontier/der_set.hpp"
#include "topex/frontier/frontier_points.hpp"
#include "topex/geometry/fibonacci_sphere.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/geometry/quickhull.hpp"
#include "topex/graph/cylinder_astar.hpp"
#include "topex/mapping/coverage_polyhedron.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/explorer.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "topex/sim/voxel_world.hpp"
#include "cave_flight.hpp"
#include "qhull_reference.hpp"

#include <benchmark/benchmark.h>

#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <optional>
#include <vector>

namespace {

using Eigen::Vector3d;

constexpr double kScanSpacing = 0.075;  // m: 0.75 m/s at 10 Hz
constexpr int kScansPerPlan = 5;        // planning period 0.5 s at 10 Hz
constexpr int kScans = 267;             // 20 m of flight

using Pose = topex::bench::FlightPose;
using topex::bench::flownPath;

[[noreturn]] void fail(const char* what) {
  std::fprintf(stderr, "bench_core: %s\n", what);
  std::abort();
}

// The planner's state just before the DerSet::update of one planning step.
struct Snapshot {
  std::unique_ptr<topex::OccupancyMap> map;
  topex::PolyhedronSet coverage;
  std::vector<Vector3d> coverage_sites;  // where each coverage polyhedron was built
  std::optional<topex::DerSet> ders;
  std::vector<Vector3d> batch;  // frontier points gathered since the last step, not covered
  std::vector<Pose> flown;
};

// Explorer::step's mapping, coverage and Alg. 1 (no graph, no goal choice) along the flight,
// stopped before the update of planning step `last_step`.
Snapshot replay(const topex::GeneratedWorld& cave, const std::vector<Pose>& path,
                int last_step) {
  const topex::ExplorerParams params;
  const topex::LidarSimulator lidar{topex::LidarParams{}};
  const topex::CoveragePolyhedronBuilder builder(params.coverage);
  Snapshot s;
  s.map = std::make_unique<topex::OccupancyMap>(params.map);
  topex::DerSet ders(params.der);
  std::vector<Vector3d> buffer;
  s.map->markFree(path.front().position, params.start_free_radius);
  for (std::size_t n = 0; n < path.size(); ++n) {
    const Vector3d& p = path[n].position;
    s.flown.push_back(path[n]);
    const topex::Scan scan = lidar.scan(cave.world, p, path[n].yaw, 0.1 * static_cast<double>(n));
    s.map->insertScan(scan.points, scan.origin);
    const auto fresh = topex::extractFrontierPoints(scan.points, scan.origin, s.coverage,
                                                    params.frontier);
    buffer.insert(buffer.end(), fresh.begin(), fresh.end());
    if (n % kScansPerPlan != 0) continue;
    if (s.coverage_sites.empty() ||
        (p - s.coverage_sites.back()).norm() >= params.coverage_spacing) {
      if (std::optional<topex::ConvexPolyhedron> poly = builder.build(*s.map, p)) {
        ders.pruneCovered(*poly);
        s.coverage.add(std::move(*poly));
        s.coverage_sites.push_back(p);
      }
    }
    std::vector<Vector3d> frontier;
    for (const Vector3d& q : buffer) {
      if (!s.coverage.containsAny(q, params.frontier.coverage_margin)) frontier.push_back(q);
    }
    buffer.clear();
    if (static_cast<int>(n) / kScansPerPlan == last_step) {
      s.ders = ders;
      s.batch = std::move(frontier);
      return s;
    }
    if (!s.coverage_sites.empty()) ders.update(frontier, *s.map, s.coverage);
  }
  fail("the flight ended before the requested planning step");
}

// A voxel world of tests/graph's hall: cells whose centre is inside [lo, hi) are free, then
// cells inside the walls solid again.
topex::VoxelWorld hallWorld(bool with_wall) {
  topex::VoxelWorld w(Vector3d(-4, -7, -2.6), Eigen::Vector3i(140, 70, 26), 0.2, true);
  const auto set = [&](const Vector3d& lo, const Vector3d& hi, bool solid) {
    for (int z = 0; z < w.dims().z(); ++z)
      for (int y = 0; y < w.dims().y(); ++y)
        for (int x = 0; x < w.dims().x(); ++x) {
          const Vector3d c = w.centerOf({x, y, z});
          if ((c.array() >= lo.array()).all() && (c.array() < hi.array()).all()) {
            w.setSolidCell({x, y, z}, solid);
          }
        }
  };
  set(Vector3d(-3, -6, -1.6), Vector3d(23, 6, 1.6), false);
  if (with_wall) {
    set(Vector3d(9.8, -6, -1.6), Vector3d(10.2, 2.6, 1.6), true);
    set(Vector3d(9.8, 4.6, -1.6), Vector3d(10.2, 6, 1.6), true);
  }
  return w;
}

std::unique_ptr<topex::OccupancyMap> scannedHall(bool with_wall) {
  const topex::VoxelWorld world = hallWorld(with_wall);
  const topex::LidarSimulator lidar{topex::LidarParams{}};
  auto map = std::make_unique<topex::OccupancyMap>(topex::MapParams{});
  for (double x : {0.0, 4.0, 8.0, 12.0, 16.0, 20.0}) {
    for (double y : {-3.0, 0.0, 3.6}) {
      const topex::Scan scan = lidar.scan(world, Vector3d(x, y, 0.05), 0.0, 0.0);
      map->insertScan(scan.points, scan.origin);
    }
  }
  return map;
}

struct Scenes {
  Snapshot first;   // the first planning step: the start's scan, the first coverage polyhedron
  Snapshot flown;   // the last planning step of the 20 m flight
  std::unique_ptr<topex::OccupancyMap> hall, hall_gap;
  topex::CylinderAstarParams astar = topex::ExplorerParams{}.path;  // the planner's A*
};

Scenes* scenes = nullptr;

void setUp() {
  const topex::GeneratedWorld cave = topex::generateCave(topex::CaveParams{});
  const std::vector<Pose> path = flownPath(cave, kScanSpacing, kScans);
  if (path.size() != static_cast<std::size_t>(kScans)) fail("the first tunnel is too short");
  scenes = new Scenes;
  scenes->first = replay(cave, path, 0);
  scenes->flown = replay(cave, path, (kScans - 1) / kScansPerPlan);
  scenes->hall = scannedHall(false);
  scenes->hall_gap = scannedHall(true);
  const Snapshot& f = scenes->flown;
  std::printf("bench_core: cave flight %.1f m, %zu coverage polyhedra; DER batches: first "
              "%zu points into 0 regions, last %zu points into %zu regions\n",
              (f.flown.back().position - f.flown.front().position).norm(),
              f.coverage_sites.size(), scenes->first.batch.size(), f.batch.size(),
              f.ders->regions().size());
  const auto check = [](const char* name, const topex::OccupancyMap& map, const Vector3d& a,
                        const Vector3d& b, const topex::CylinderAstarParams& params) {
    const topex::Path p = cylinderAstar(map, a, b, params);
    std::printf("  cylinder A* %-9s %.1f m straight, path cost %.1f m, %zu waypoints\n", name,
                (b - a).norm(), p.cost, p.waypoints.size());
    if (!p.found()) fail("a cylinder A* scene has no path");
  };
  check("cave:", *f.map, f.flown.front().position, f.flown.back().position, scenes->astar);
  check("hall:", *scenes->hall, Vector3d(0, 0, 0), Vector3d(20, 0, 0), scenes->astar);
  check("gap:", *scenes->hall_gap, Vector3d(0, 0, 0), Vector3d(20, 0, 0), scenes->astar);
  std::fflush(stdout);
}

// ---- the benchmarks ---------------------------------------------------------------------

// One build per iteration, cycling through the places the flight built its polyhedra.
void BM_CoveragePolyhedron(benchmark::State& state) {
  const Snapshot& f = scenes->flown;
  const topex::CoveragePolyhedronBuilder builder(topex::ExplorerParams{}.coverage);
  std::size_t i = 0;
  for (auto _ : state) {
    auto poly = builder.build(*f.map, f.coverage_sites[i++ % f.coverage_sites.size()]);
    benchmark::DoNotOptimize(poly);
  }
  state.counters["rays"] = builder.params().num_rays;
}

// The hull alone of each coverage polyhedron's points (the ray ends cast at setup), with a warm
// scratch: 0 our Quickhull (ConvexPolyhedron::fromPoints's), 1 qhull "QJ" as it ran before, the
// reference kept in tests/geometry. Both write the same HullScratch triangles and planes.
void BM_CoverageHull(benchmark::State& state) {
  const Snapshot& f = scenes->flown;
  const topex::CoverageParams params = topex::ExplorerParams{}.coverage;
  const std::vector<Vector3d> directions = topex::fibonacciSphere(params.num_rays);
  std::vector<std::vector<Vector3d>> inputs;
  for (const Vector3d& p : f.coverage_sites) {
    std::vector<Vector3d>& points = inputs.emplace_back(1, p);
    for (const Vector3d& d : directions) {
      points.push_back(f.map->castRay(p, d, params.coverage_range).end);
    }
  }
  topex::HullScratch scratch;
  scratch.reserve(inputs.front().size());
  const bool ours = state.range(0) == 0;
  std::size_t i = 0;
  double vertices = 0.0;
  for (auto _ : state) {
    const std::vector<Vector3d>& points = inputs[i++ % inputs.size()];
    const bool ok = ours ? topex::quickhull(points, scratch)
                         : topex::test::qhullReference(points, scratch);
    if (!ok) fail("a coverage hull failed");
    vertices += static_cast<double>(scratch.vertex_ids.size());
    benchmark::DoNotOptimize(scratch.planes.data());
  }
  state.counters["points"] = static_cast<double>(inputs.front().size());
  state.counters["vertices"] = benchmark::Counter(vertices, benchmark::Counter::kAvgIterations);
}

// Alg. 1 on one planning step's frontier batch, from a fresh copy of the regions each time.
void BM_DerUpdate(benchmark::State& state) {
  const Snapshot& s = state.range(0) == 0 ? scenes->first : scenes->flown;
  for (auto _ : state) {
    state.PauseTiming();
    topex::DerSet ders = *s.ders;
    state.ResumeTiming();
    auto changed = ders.update(s.batch, *s.map, s.coverage);
    benchmark::DoNotOptimize(changed);
    state.PauseTiming();
    ders = topex::DerSet{};  // the copy's teardown stays out of the timing
    state.ResumeTiming();
  }
  state.counters["points"] = static_cast<double>(s.batch.size());
  state.counters["regions"] = static_cast<double>(s.ders->regions().size());
}

void BM_CylinderAstar(benchmark::State& state) {
  const topex::OccupancyMap* map = nullptr;
  Vector3d a(0, 0, 0), b(20, 0, 0);
  switch (state.range(0)) {
    case 0:
      map = scenes->flown.map.get();
      a = scenes->flown.flown.front().position;
      b = scenes->flown.flown.back().position;
      break;
    case 1:
      map = scenes->hall.get();
      break;
    default:
      map = scenes->hall_gap.get();
      break;
  }
  for (auto _ : state) {
    auto path = cylinderAstar(*map, a, b, scenes->astar);
    benchmark::DoNotOptimize(path);
  }
}

BENCHMARK(BM_CoveragePolyhedron)->Unit(benchmark::kMillisecond);
// 0: ours; 1: qhull.
BENCHMARK(BM_CoverageHull)->ArgName("qhull")->Arg(0)->Arg(1)->Unit(benchmark::kMicrosecond);
// 0: the first step (empty set); 1: after 20 m of flight.
BENCHMARK(BM_DerUpdate)->ArgName("after_20m")->Arg(0)->Arg(1)->Unit(benchmark::kMillisecond);
// 0: cave tunnel, start to 20 m along; 1: free hall, 20 m; 2: hall with the wall and side gap.
BENCHMARK(BM_CylinderAstar)
    ->ArgName("scene")
    ->Arg(0)
    ->Arg(1)
    ->Arg(2)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  setUp();
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  delete scenes;
  return 0;
}
