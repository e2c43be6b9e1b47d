// Scan insertion at 0.2 m: topex::OccupancyMap::insertScan (batched, Morton-ordered) against
// plain octomap::OcTree::insertPointCloud, non-lazy, with discretize = true and = false, on the
// same full-rate VLP-16-like scans (16 rings over ±15°, 1800 azimuths at 0.2°) simulated in the
// default procedural cave along a flown stretch of its first tunnel. Single-threaded: run under
// `taskset -c 0`.
//
// One iteration is one scan; each repetition starts from an empty map and inserts the flight's
// scans in order, so every repetition does the same work. Before any timing, main() inserts the
// whole flight both ways and aborts unless insertScan's leaves equal insertPointCloud's
// (discretize) exactly, which is what tests/mapping's AgreesWithOctomapInsertPointCloud asserts.

#include "topex/mapping/occupancy_map.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "cave_flight.hpp"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <cstdio>
#include <cstdlib>
#include <utility>
#include <vector>

namespace {

using Eigen::Vector3d;

constexpr int kScans = 30;           // 2.25 m of flight
constexpr double kScanSpacing = 0.075;  // m: 0.75 m/s at 10 Hz, the paper's vehicle and sensor

using Pose = topex::bench::FlightPose;
using topex::bench::flownPath;

topex::MapParams mapParams() { return topex::MapParams{}; }  // 0.2 m, ζ_detect = 15 m

struct Flight {
  std::vector<topex::Scan> scans;
  std::vector<octomap::Pointcloud> clouds;  // the same points, converted once, outside timing
  double mean_points = 0.0;
};

const Flight& flight() {
  static const Flight f = [] {
    const topex::GeneratedWorld cave = topex::generateCave(topex::CaveParams{});
    topex::LidarParams lidar;  // config/default.yaml's sensor (max_range 50 m) at full rate
    lidar.horizontal_resolution_deg = 0.2;
    const topex::LidarSimulator sim(lidar);
    Flight out;
    for (const Pose& pose : flownPath(cave, kScanSpacing, kScans)) {
      topex::Scan scan = sim.scan(cave.world, pose.position, pose.yaw, 0.0);
      octomap::Pointcloud cloud;
      cloud.reserve(scan.points.size());
      for (const Vector3d& p : scan.points) {
        cloud.push_back(static_cast<float>(p.x()), static_cast<float>(p.y()),
                        static_cast<float>(p.z()));
      }
      out.mean_points += static_cast<double>(scan.points.size());
      out.scans.push_back(std::move(scan));
      out.clouds.push_back(std::move(cloud));
    }
    if (out.scans.size() != static_cast<std::size_t>(kScans)) {
      std::fprintf(stderr, "bench_mapping: the first tunnel gave only %zu of %d poses\n",
                   out.scans.size(), kScans);
      std::abort();
    }
    out.mean_points /= static_cast<double>(out.scans.size());
    return out;
  }();
  return f;
}

void configure(octomap::OcTree& tree, const topex::MapParams& params) {
  tree.setProbHit(params.prob_hit);
  tree.setProbMiss(params.prob_miss);
  tree.setClampingThresMin(params.clamp_min);
  tree.setClampingThresMax(params.clamp_max);
  tree.setOccupancyThres(params.occupancy_threshold);
}

octomap::point3d toPoint(const Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// ---- equivalence check, once, outside timing ----------------------------------------------

struct Cell {
  std::uint64_t key;
  float log_odds;
};

// Every leaf expanded to full depth, sorted by packed key.
std::vector<Cell> leafCells(const octomap::OcTree& tree) {
  octomap::OcTree copy(tree);
  copy.expand();
  std::vector<Cell> cells;
  cells.reserve(copy.getNumLeafNodes());
  for (auto it = copy.begin_leafs(); it != copy.end_leafs(); ++it) {
    const octomap::OcTreeKey k = it.getKey();
    cells.push_back({std::uint64_t{k[0]} | (std::uint64_t{k[1]} << 16) |
                         (std::uint64_t{k[2]} << 32),
                     it->getLogOdds()});
  }
  std::sort(cells.begin(), cells.end(), [](const Cell& a, const Cell& b) { return a.key < b.key; });
  return cells;
}

struct Diff {
  std::size_t ours_occupied = 0, ours_free = 0;
  std::size_t only_ours = 0, only_theirs = 0;  // known in one map, unknown in the other
  std::size_t state_differs = 0;               // known in both, occupied in one only
  std::size_t value_differs = 0;               // known in both, different log-odds
};

Diff compare(const std::vector<Cell>& ours, const std::vector<Cell>& theirs, float thres) {
  Diff d;
  for (const Cell& c : ours) (c.log_odds >= thres ? d.ours_occupied : d.ours_free)++;
  std::size_t i = 0, j = 0;
  while (i < ours.size() || j < theirs.size()) {
    if (j == theirs.size() || (i < ours.size() && ours[i].key < theirs[j].key)) {
      ++d.only_ours;
      ++i;
    } else if (i == ours.size() || theirs[j].key < ours[i].key) {
      ++d.only_theirs;
      ++j;
    } else {
      d.state_differs += (ours[i].log_odds >= thres) != (theirs[j].log_odds >= thres);
      d.value_differs += ours[i].log_odds != theirs[j].log_odds;
      ++i;
      ++j;
    }
  }
  return d;
}

void printDiff(const char* name, const Diff& d) {
  std::printf("  vs %-38s only ours %zu, only theirs %zu, occupancy differs %zu, log-odds "
              "differ %zu\n",
              name, d.only_ours, d.only_theirs, d.state_differs, d.value_differs);
}

// Returns false when insertScan and insertPointCloud (discretize) disagree on any leaf.
bool verifySameOccupancy() {
  const Flight& f = flight();
  const topex::MapParams params = mapParams();
  topex::OccupancyMap ours(params);
  octomap::OcTree discrete(params.resolution), raw(params.resolution);
  configure(discrete, params);
  configure(raw, params);
  for (std::size_t i = 0; i < f.scans.size(); ++i) {
    ours.insertScan(f.scans[i].points, f.scans[i].origin);
    const octomap::point3d o = toPoint(f.scans[i].origin);
    discrete.insertPointCloud(f.clouds[i], o, params.detection_range, false, true);
    raw.insertPointCloud(f.clouds[i], o, params.detection_range, false, false);
  }
  const float thres = discrete.getOccupancyThresLog();
  const std::vector<Cell> a = leafCells(ours.octree());
  const Diff exact = compare(a, leafCells(discrete), thres);
  const Diff loose = compare(a, leafCells(raw), thres);
  std::printf("bench_mapping: %zu cave scans, %.0f points each on average; after all of them "
              "insertScan has %zu occupied and %zu free leaf cells\n",
              f.scans.size(), f.mean_points, exact.ours_occupied, exact.ours_free);
  printDiff("insertPointCloud(discretize=true):", exact);
  printDiff("insertPointCloud(discretize=false):", loose);
  // discretize=false casts to the raw points instead of their cells' centres, so it frees a
  // slightly different set of cells; no test claims equality there, it is reported only.
  return exact.only_ours == 0 && exact.only_theirs == 0 && exact.value_differs == 0;
}

// ---- the benchmarks ---------------------------------------------------------------------

void setCounters(benchmark::State& state, const Flight& f) {
  state.SetItemsProcessed(static_cast<std::int64_t>(state.iterations() * f.mean_points));
  state.counters["points"] = f.mean_points;
}

void BM_InsertScan(benchmark::State& state) {
  const Flight& f = flight();
  topex::OccupancyMap map(mapParams());
  std::size_t i = 0;
  for (auto _ : state) {
    const topex::Scan& scan = f.scans[i++ % f.scans.size()];
    map.insertScan(scan.points, scan.origin);
  }
  setCounters(state, f);
}

void BM_OctomapInsertPointCloud(benchmark::State& state) {
  const Flight& f = flight();
  const topex::MapParams params = mapParams();
  const bool discretize = state.range(0) != 0;
  octomap::OcTree tree(params.resolution);
  configure(tree, params);
  std::size_t i = 0;
  for (auto _ : state) {
    const std::size_t k = i++ % f.scans.size();
    tree.insertPointCloud(f.clouds[k], toPoint(f.scans[k].origin), params.detection_range,
                          /*lazy_eval=*/false, discretize);
  }
  setCounters(state, f);
}

BENCHMARK(BM_InsertScan)->Iterations(kScans)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_OctomapInsertPointCloud)
    ->ArgName("discretize")
    ->Arg(1)
    ->Arg(0)
    ->Iterations(kScans)
    ->Unit(benchmark::kMillisecond);

}  // namespace

int main(int argc, char** argv) {
  benchmark::Initialize(&argc, argv);
  if (benchmark::ReportUnrecognizedArguments(argc, argv)) return 1;
  if (!verifySameOccupancy()) {
    std::fprintf(stderr, "bench_mapping: insertScan and insertPointCloud(discretize) differ\n");
    return 2;
  }
  std::fflush(stdout);
  benchmark::RunSpecifiedBenchmarks();
  benchmark::Shutdown();
  return 0;
}
