// What the staged pipeline's map scheme costs its writer once per planning period, on maps of
// growing size built from full-rate VLP-16-like scans (16 rings, 0.2°) flown along the default
// cave's first tunnel, one scan every 0.5 m. Single-threaded: run under `taskset -c 0`.
//
// Side by side on the same maps:
//  - BM_MapCopy: OccupancyMap::copy(), the deep copy the ingest stage used to publish;
//  - BM_SnapshotUpdate: MapSnapshots::publish() with its buffer one period behind, in flight:
//    the map after the next period's five scans (0.075 m apart, the paper's 0.75 m/s at 10 Hz),
//    into new space, so the buffer's new nodes are in it;
//  - BM_SnapshotHeld: the same with the vehicle held where it took the map's last scan (its
//    five scans taken three times before, so the cells they see are clamped): the steady
//    state, where publish copies the few cells still changing and allocates nothing.
//
// The alternative it is measured against is a reader-writer lock on the live map: the writer
// would then wait out the longest reader (a graph-stage link search or a planner A*, tens of
// ms, see bench_pipeline), every time. The copy's cost is paid once per period by the writer
// alone, and no reader ever waits.

#include "topex/mapping/map_snapshots.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "cave_flight.hpp"

#include <benchmark/benchmark.h>
#include <octomap/OcTree.h>

#include <cmath>
#include <map>
#include <memory>
#include <utility>
#include <vector>

namespace {

const topex::GeneratedWorld& cave() {
  static const topex::GeneratedWorld world = topex::generateCave(topex::CaveParams{});
  return world;
}

topex::LidarSimulator fullRateLidar() {
  topex::LidarParams lidar;
  lidar.horizontal_resolution_deg = 0.2;
  return topex::LidarSimulator(lidar);
}

// The map after `scans` scans 0.5 m apart (built once per size).
const topex::OccupancyMap& mapAfter(int scans) {
  static std::map<int, std::unique_ptr<topex::OccupancyMap>> maps;
  auto& slot = maps[scans];
  if (!slot) {
    const topex::LidarSimulator sim = fullRateLidar();
    slot = std::make_unique<topex::OccupancyMap>(topex::MapParams{});
    const auto path = topex::bench::flownPath(cave(), 0.5, scans);
    for (std::size_t i = 0; i < path.size(); ++i) {
      const topex::Scan s = sim.scan(cave().world, path[i].position, path[i].yaw, 0.1 * i);
      slot->insertScan(s.points, s.origin);
    }
  }
  return *slot;
}

void BM_MapCopy(benchmark::State& state) {
  const topex::OccupancyMap& map = mapAfter(static_cast<int>(state.range(0)));
  for (auto _ : state) {
    topex::OccupancyMap copy = map.copy();
    benchmark::DoNotOptimize(copy);
  }
  state.counters["leaves"] = static_cast<double>(map.octree().getNumLeafNodes());
  state.counters["MB"] = static_cast<double>(map.octree().memoryUsage()) / 1e6;
  state.counters["free_m3"] = map.freeVolume();
}

// The five scans of the planning period after `scans` scans: onward into new space, or (held)
// from where the last of them was taken.
const std::vector<topex::Scan>& periodAfter(int scans, bool held) {
  static std::map<std::pair<int, bool>, std::vector<topex::Scan>> periods;
  auto& out = periods[{scans, held}];
  if (out.empty()) {
    const topex::LidarSimulator sim = fullRateLidar();
    constexpr double kStep = 0.075;
    const auto built = topex::bench::flownPath(cave(), 0.5, scans);
    const auto path = topex::bench::flownPath(
        cave(), kStep, static_cast<int>(std::lround((scans - 1) * 0.5 / kStep)) + 6);
    // The map's last scan (the tunnel may end before `scans` of them) and the fine path on.
    std::size_t first = 0;
    while (first + 6 < path.size() &&
           (path[first].position - built.back().position).norm() > kStep / 2) {
      ++first;
    }
    for (std::size_t k = 0; k < 5; ++k) {
      const auto& pose = held ? built.back() : path[std::min(first + 1 + k, path.size() - 1)];
      out.push_back(sim.scan(cave().world, pose.position, pose.yaw, 0.1 * static_cast<double>(k)));
    }
  }
  return out;
}

void snapshotUpdate(benchmark::State& state, bool held) {
  const int scans = static_cast<int>(state.range(0));
  const topex::OccupancyMap& base = mapAfter(scans);
  const std::vector<topex::Scan>& period = periodAfter(scans, held);
  topex::MapSnapshotParams params;
  params.buffers = 1;
  topex::MapSnapshots snapshots(base.params(), params);
  topex::OccupancyMap live(base.params());
  std::shared_ptr<const topex::OccupancyMap> snap;
  double cells = 0.0;
  double nodes = 0.0;
  for (auto _ : state) {
    state.PauseTiming();
    // The ingest stage's state at the period's end: its buffer published at the last period,
    // the live map has taken this period's scans since (the insertion is not the snapshot's
    // cost and is not timed; nor are the copies that set the scene, nor freeing the last one).
    snap.reset();
    live = base.copy();
    snapshots.attach(live);
    if (held) {
      // Held long enough that every cell the scans see is clamped: the steady state.
      for (int r = 0; r < 3; ++r) {
        for (const topex::Scan& s : period) live.insertScan(s.points, s.origin);
      }
    }
    (void)snapshots.publish(live);  // a deep copy: the buffer as the last period left it
    for (const topex::Scan& s : period) live.insertScan(s.points, s.origin);
    const topex::MapSnapshotStats before = snapshots.stats();
    state.ResumeTiming();
    snap = snapshots.publish(live);
    benchmark::DoNotOptimize(snap);
    state.PauseTiming();
    const topex::MapSnapshotStats after = snapshots.stats();
    cells = static_cast<double>(after.cells_copied - before.cells_copied);
    nodes = static_cast<double>(after.nodes_created - before.nodes_created);
    state.ResumeTiming();
  }
  state.counters["cells_copied"] = cells;
  state.counters["nodes_created"] = nodes;
  state.counters["free_m3"] = base.freeVolume();
}

void BM_SnapshotUpdate(benchmark::State& state) { snapshotUpdate(state, false); }
void BM_SnapshotHeld(benchmark::State& state) { snapshotUpdate(state, true); }

}  // namespace

BENCHMARK(BM_MapCopy)->Arg(20)->Arg(60)->Arg(120)->Arg(240)->Unit(benchmark::kMillisecond);
BENCHMARK(BM_SnapshotUpdate)->Arg(20)->Arg(60)->Arg(120)->Arg(240)->Unit(benchmark::kMillisecond);
// Fixed iterations: the timed part is short next to its set-up, which a time target multiplies.
BENCHMARK(BM_SnapshotHeld)->Arg(20)->Arg(60)->Arg(120)->Arg(240)->Iterations(20)->Unit(benchmark::kMillisecond);
BENCHMARK_MAIN();
