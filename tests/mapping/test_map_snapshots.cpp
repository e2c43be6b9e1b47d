// MapSnapshots: every snapshot holds exactly the live map's cells (the same bytes as the live
// map writes for a checkpoint, so the same cells, log-odds and nodes) at publish time and keeps
// them while held; the fallbacks (every buffer held, a full change log) stay exact and are
// counted; a map that no longer grows publishes without allocating; and readers holding
// snapshots on other threads while the writer goes on never see one change (the stress test the
// ThreadSanitizer build runs).
//
// Linked with topex_rt_alloc_counter (counting operator new) for the allocation check.

#include "topex/mapping/map_snapshots.hpp"

#include "synthetic_world.hpp"
#include "topex_rt/alloc_counter.hpp"
#include "topex_rt/overflow_policy.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <atomic>
#include <chrono>
#include <cstdint>
#include <deque>
#include <random>
#include <sstream>
#include <string>
#include <thread>
#include <utility>
#include <vector>

namespace topex {
namespace {

using Eigen::Vector3d;
using test::Box;
using test::SyntheticWorld;

// A 40 m corridor with pillars, scanned from points along it: the map grows at every step.
SyntheticWorld corridor() {
  SyntheticWorld w{{Vector3d(-2, -3, -1.4), Vector3d(38, 3, 1.6)}, {}, true};
  for (int i = 0; i < 8; ++i) {
    const double x = 2.0 + 4.5 * i;
    w.solids.push_back({Vector3d(x, -0.4 + 0.3 * (i % 3), -1.4), Vector3d(x + 0.6, 0.5, 1.6)});
  }
  return w;
}

std::string cells(const OccupancyMap& map) {
  std::ostringstream out;
  map.writeCells(out);
  return out.str();
}

Vector3d along(double s) { return Vector3d(s, -1.5 + 0.5 * std::sin(s), 0.2 * std::cos(s)); }

struct Flight {
  SyntheticWorld world = corridor();
  std::vector<Vector3d> dirs = test::sphereDirections(6000);
  std::vector<Vector3d> points;
  double s = 0.0;

  void step(OccupancyMap& map, double ds = 0.5) {
    const Vector3d o = along(s);
    points = world.scan(o, dirs);
    map.insertScan(points, o);
    s += ds;
  }
};

TEST(MapSnapshots, EverySnapshotHoldsTheLiveCellsAndKeepsThemWhileHeld) {
  OccupancyMap live;
  MapSnapshots snapshots(live.params());
  snapshots.attach(live);
  live.markFree(along(0.0), 1.0);
  Flight flight;
  // Held the way the chain holds them: up to two periods back, one of them for a while longer.
  std::deque<std::pair<std::shared_ptr<const OccupancyMap>, std::string>> held;
  for (int i = 0; i < 40; ++i) {
    flight.step(live);
    if (i % 2 == 1) continue;
    auto snap = snapshots.publish(live);
    if (i % 4 == 0) snapshots.catchUp(live);
    const std::string expected = cells(live);
    ASSERT_EQ(cells(*snap), expected) << "publish " << i / 2;
    EXPECT_EQ(snap->octree().size(), live.octree().size());
    held.emplace_back(std::move(snap), expected);
    if (held.size() > 2) held.pop_front();
    for (const auto& [map, bytes] : held) {
      ASSERT_EQ(cells(*map), bytes) << "a held snapshot changed, publish " << i / 2;
    }
  }
  const MapSnapshotStats s = snapshots.stats();
  EXPECT_EQ(s.published, 20u);
  EXPECT_EQ(s.copies_no_buffer, 0u);
  EXPECT_EQ(s.full_resyncs, 0u) << "an empty live map and empty buffers start equal";
  EXPECT_GT(s.cells_copied, 0u);
  EXPECT_GT(s.nodes_created, 0u) << "a growing map grows every buffer";
}

TEST(MapSnapshots, StateQueriesAgreeWithTheLiveMap) {
  OccupancyMap live;
  MapSnapshots snapshots(live.params());
  snapshots.attach(live);
  Flight flight;
  for (int i = 0; i < 12; ++i) flight.step(live, 1.0);
  auto snap = snapshots.publish(live);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> x(-2, 14), y(-3, 3), z(-1.4, 1.6);
  for (int i = 0; i < 2000; ++i) {
    const Vector3d p(x(rng), y(rng), z(rng));
    ASSERT_EQ(snap->state(p), live.state(p));
    ASSERT_EQ(snap->isSphereClear(p, 0.4, false), live.isSphereClear(p, 0.4, false));
  }
  EXPECT_DOUBLE_EQ(snap->freeVolume(), live.freeVolume());
}

TEST(MapSnapshots, EveryBufferHeldMakesACopyAndCountsIt) {
  OccupancyMap live;
  MapSnapshotParams p;
  p.buffers = 2;
  MapSnapshots snapshots(live.params(), p);
  snapshots.attach(live);
  Flight flight;
  flight.step(live);
  auto a = snapshots.publish(live);
  flight.step(live);
  auto b = snapshots.publish(live);
  flight.step(live);
  auto c = snapshots.publish(live);  // a and b held: neither may change
  EXPECT_EQ(snapshots.stats().copies_no_buffer, 1u);
  EXPECT_EQ(cells(*c), cells(live));
  EXPECT_NE(a.get(), c.get());
  EXPECT_NE(b.get(), c.get());
  a.reset();
  flight.step(live);
  auto d = snapshots.publish(live);  // a's buffer is free again
  EXPECT_EQ(snapshots.stats().copies_no_buffer, 1u);
  EXPECT_EQ(cells(*d), cells(live));
}

TEST(MapSnapshots, AFullChangeLogIsCountedAndTheBuffersCopiedWhole) {
  OccupancyMap live;
  MapSnapshotParams p;
  p.change_log_cells = 5000;  // less than one scan of the growing corridor changes
  MapSnapshots snapshots(live.params(), p);
  snapshots.attach(live);
  Flight flight;
  for (int i = 0; i < 6; ++i) {
    flight.step(live);
    auto snap = snapshots.publish(live);
    ASSERT_EQ(cells(*snap), cells(live)) << "publish " << i;
  }
  const MapSnapshotStats s = snapshots.stats();
  EXPECT_GT(s.log_overflows, 0u);
  EXPECT_GT(s.full_resyncs, 0u);
}

TEST(MapSnapshots, AttachingAfterTheLiveMapWasReplacedCopiesWhole) {
  OccupancyMap live;
  MapSnapshots snapshots(live.params());
  snapshots.attach(live);
  Flight flight;
  flight.step(live);
  (void)snapshots.publish(live);
  OccupancyMap other;
  Flight elsewhere;
  elsewhere.s = 20.0;
  elsewhere.step(other);
  live = other.copy();  // a restore
  snapshots.attach(live);
  flight.step(live);
  auto snap = snapshots.publish(live);
  EXPECT_EQ(cells(*snap), cells(live));
  EXPECT_EQ(snapshots.stats().full_resyncs, 1u);
}

TEST(MapSnapshots, AMapThatNoLongerGrowsPublishesWithoutAllocating) {
  OccupancyMap live;
  MapSnapshots snapshots(live.params());
  snapshots.attach(live);
  Flight flight;
  const Vector3d o = along(3.0);
  const std::vector<Vector3d> points = flight.world.scan(o, flight.dirs);
  // Held in place: the same scan over and over until every cell is clamped (five scans), with
  // a period's publish and catch-up every fifth.
  std::shared_ptr<const OccupancyMap> in_flight;
  for (int i = 0; i < 30; ++i) {
    live.insertScan(points, o);
    if (i % 5 == 4) {
      in_flight = snapshots.publish(live);
      snapshots.catchUp(live);
    }
  }
  const std::uint64_t nodes_before = live.nodesCreated() + snapshots.stats().nodes_created;
  rt::alloc_counter::Scope scope;
  for (int i = 0; i < 20; ++i) {
    live.insertScan(points, o);
    if (i % 5 == 4) {
      // The previous snapshot is still held while this one is made, as when the chain is a
      // period behind: another buffer is taken.
      std::shared_ptr<const OccupancyMap> next = snapshots.publish(live);
      in_flight = std::move(next);
      snapshots.catchUp(live);
    }
  }
  const auto counted = scope.counted();
  EXPECT_EQ(counted.allocations, 0u) << counted.bytes << " bytes";
  EXPECT_EQ(counted.deallocations, 0u);
  EXPECT_EQ(live.nodesCreated() + snapshots.stats().nodes_created, nodes_before);
  EXPECT_EQ(cells(*in_flight), cells(live));
}

// The writer flies and publishes every scan to two readers on keep-latest edges, each snapshot
// with the bytes it must hold; the readers keep theirs for a while, query them, and check the
// bytes before and after. A writer touching a held buffer shows as a mismatch, and as a race
// under ThreadSanitizer.
TEST(MapSnapshots, StressReadersHoldSnapshotsWhileTheWriterGoesOn) {
  struct Published {
    std::shared_ptr<const OccupancyMap> map;
    std::string bytes;
  };
  constexpr int kReaders = 2;
  constexpr int kPublishes = 80;
  OccupancyMap live;
  MapSnapshots snapshots(live.params());
  snapshots.attach(live);
  std::vector<std::unique_ptr<rt::PolicyRing<Published>>> edges;
  for (int r = 0; r < kReaders; ++r) {
    edges.push_back(std::make_unique<rt::PolicyRing<Published>>(2, rt::OverflowPolicy::KeepLatest));
  }
  std::atomic<bool> done{false};
  std::atomic<int> mismatches{0};
  std::atomic<int> checked{0};
  std::vector<std::thread> readers;
  for (int r = 0; r < kReaders; ++r) {
    readers.emplace_back([&, r] {
      std::mt19937 rng(static_cast<unsigned>(r));
      Published p;
      while (!done.load() || !edges[static_cast<std::size_t>(r)]->empty()) {
        if (!edges[static_cast<std::size_t>(r)]->try_pop(p)) {
          std::this_thread::sleep_for(std::chrono::microseconds(200));
          continue;
        }
        if (cells(*p.map) != p.bytes) mismatches.fetch_add(1);
        volatile double v = p.map->freeVolume();
        (void)v;
        // Held past the next publishes (the second reader longest, as a checkpoint would).
        std::this_thread::sleep_for(std::chrono::microseconds(rng() % (8000 * (r + 1))));
        if (cells(*p.map) != p.bytes) mismatches.fetch_add(1);
        checked.fetch_add(1);
        p = Published{};
      }
    });
  }
  Flight flight;
  for (int i = 0; i < kPublishes; ++i) {
    flight.step(live, 0.4);
    auto snap = snapshots.publish(live);
    const std::string bytes = cells(live);
    for (auto& e : edges) e->push(Published{snap, bytes});
    snapshots.catchUp(live);
  }
  done.store(true);
  for (auto& t : readers) t.join();
  EXPECT_EQ(mismatches.load(), 0);
  EXPECT_GT(checked.load(), kReaders);
  const MapSnapshotStats s = snapshots.stats();
  EXPECT_EQ(s.published, static_cast<std::uint64_t>(kPublishes));
  std::printf("stress: %d snapshots checked, %llu published, %llu copies with every buffer held\n",
              checked.load(), static_cast<unsigned long long>(s.published),
              static_cast<unsigned long long>(s.copies_no_buffer));
}

}  // namespace
}  // namespace topex
