// The staged pipeline in-process: every stage runs on its own thread and sees the planning
// period, plans reach both readers, every scan is accounted for, a flood is shed or dropped
// instead of queued, and a fast stream with a reader draining plans beside it (the stress test
// the ThreadSanitizer build runs) loses nothing it does not count.

#include <gtest/gtest.h>

#include <atomic>
#include <chrono>
#include <functional>
#include <thread>

#include "topex/daemon/staged_pipeline.hpp"
#include "pipeline_fixture.hpp"
#include "../support/test_worlds.hpp"

namespace topex::daemon {
namespace {

using namespace std::chrono_literals;

using pipeline_test::waitFor;
using Fixture = pipeline_test::CaveFixture;

std::uint64_t ringDrops(const PipelineStats& s, const std::string& name) {
  for (const RingStats& r : s.rings) {
    if (r.name == name) return r.drops;
  }
  ADD_FAILURE() << "no ring " << name;
  return 0;
}

TEST(StagedPipeline, EveryStageRunsOnItsThreadAndPlansReachBothReaders) {
  Fixture f;
  DaemonConfig config;
  const rt::TimePoint t0 = f.clock.now();
  StagedPipeline pipeline(f.core.explorer, config, f.clock, f.monitor, t0);
  pipeline.start();
  constexpr std::uint64_t kScans = 12;  // 1.1 s of scans at 10 Hz: three planning periods
  for (std::uint64_t i = 0; i < kScans; ++i) {
    // At the sensor's pace, as in flight (and a slow sanitizer build still keeps up).
    std::this_thread::sleep_until(t0 + i * 100ms);
    ASSERT_TRUE(pipeline.pushScan(f.scanAt(t0 + i * 100ms, i)));
    ASSERT_TRUE(waitFor([&] { return pipeline.stats().scans_planned == i + 1; }, 5s));
  }
  ASSERT_TRUE(waitFor([&] { return f.monitor.snapshot().stages[4].service.count >= 3; }, 10s))
      << "the planning stage did not see three periods";
  // The planning stage takes the last pose after ingest counted its scan: read on until the
  // plan of the newest pose comes (each read takes the newest plan not yet taken).
  PlanMessage fc;
  PlanMessage sim;
  bool got_fc = false;
  bool got_sim = false;
  ASSERT_TRUE(waitFor([&] {
    got_fc = pipeline.latestPlan(PlanReader::FcLink, fc) || got_fc;
    got_sim = pipeline.latestPlan(PlanReader::Sensor, sim) || got_sim;
    return got_fc && got_sim && fc.scan_seq == kScans - 1 && sim.scan_seq == kScans - 1;
  }, 5s)) << "plans of scans " << fc.scan_seq << " and " << sim.scan_seq;
  EXPECT_EQ(fc.scan_seq, kScans - 1) << "keep-latest: the plan trimmed at the newest pose";
  EXPECT_EQ(sim.scan_seq, kScans - 1);
  EXPECT_FALSE(fc.waypoints().empty()) << "the start of the cave has frontiers to fly to";
  EXPECT_GE(fc.path_version, 1u);
  EXPECT_EQ(pipeline.stats().mode, modeName(fc.mode)) << "the mode, read while the stages run";
  EXPECT_FALSE(pipeline.stats().mode.empty());
  pipeline.stop();

  const PipelineStats s = pipeline.stats();
  EXPECT_EQ(s.kind, "staged");
  EXPECT_EQ(s.scans_in, kScans);
  EXPECT_EQ(s.shed, 0u);
  for (const char* ring : {"scans", "der_scans", "periods", "coverage", "regions", "edits"}) {
    EXPECT_EQ(ringDrops(s, ring), 0u) << ring;
  }
  EXPECT_EQ(s.status, "exploring");
  EXPECT_GT(s.graph_nodes, 0);
  EXPECT_GT(s.graph_edges, 0);
  ASSERT_EQ(s.threads.size(), 5u);
  std::vector<std::string> names;
  for (const auto& t : s.threads) names.push_back(t.name);
  EXPECT_NE(std::find(names.begin(), names.end(), "topex-ingest"), names.end());
  EXPECT_NE(std::find(names.begin(), names.end(), "topex-plan"), names.end());

  // Periods start at the first scan and every 0.5 s of scan time after: scans 0, 5 and 10.
  EXPECT_EQ(pipeline.snapshots(), 3u);
  const rt::MonitorReport m = f.monitor.snapshot();
  EXPECT_EQ(m.stages[0].service.count, kScans) << "ingest: every scan";
  EXPECT_EQ(m.stages[1].service.count, 3u) << "polyhedron: every period";
  EXPECT_EQ(m.stages[2].service.count, kScans + 3) << "der: every scan's points and every period";
  EXPECT_EQ(m.stages[3].service.count, 3u) << "graph: every period";
  EXPECT_EQ(m.stages[4].service.count, 3u) << "planning: a plan per period";
  EXPECT_GT(pipeline.ders().coverage().size(), 0);
  EXPECT_GT(pipeline.map().freeVolume(), 100.0);
}

// Hovering in a closed 6 × 6 × 2.4 m room: every wall is seen within ζ_coverage, so the method
// has no frontier node left, but the LiDAR's band never meets the floor or the ceiling. The
// planning stage then sweeps the map's own frontier (mode sweep), as the lock-step explorer
// does; without the sweep it calls the exploration complete.
TEST(StagedPipeline, WithNoFrontierNodeLeftThePlanningStageSweepsTheMapsFrontier) {
  VoxelWorld room(Eigen::Vector3d::Zero(), Eigen::Vector3i(40, 40, 25), 0.2, true);
  test::carveBox(room, {1.0, 1.0, 1.0}, {7.0, 7.0, 3.4});
  const Pose pose{Eigen::Vector3d(4.1, 4.1, 2.2), 0.0};
  for (const bool sweep : {true, false}) {
    SCOPED_TRACE(sweep ? "with the sweep" : "without the sweep");
    Fixture f;
    ExplorerParams params = f.core.explorer;
    params.closing_sweep = sweep;
    const rt::TimePoint t0 = f.clock.now();
    StagedPipeline pipeline(params, DaemonConfig{}, f.clock, f.monitor, t0);
    pipeline.start();
    // The room is seen whole from where the robot hovers, so the method runs out of frontier
    // nodes after a few periods while the map keeps a frontier above and below the LiDAR's band.
    bool swept = false;            // a sweep plan with a goal and a path went out
    bool complete_before = false;  // complete before any sweep plan
    for (std::uint64_t i = 0; i < 60; ++i) {
      std::this_thread::sleep_until(t0 + i * 100ms);
      ScanMessage m;
      m.scan = f.lidar.scan(room, pose.position, pose.yaw, 0.1 * static_cast<double>(i));
      m.pose = pose;
      m.stamp = t0 + i * 100ms;
      m.seq = i;
      ASSERT_TRUE(pipeline.pushScan(std::move(m)));
      ASSERT_TRUE(waitFor([&] { return pipeline.stats().scans_planned == i + 1; }, 5s));
      PlanMessage plan;
      if (pipeline.latestPlan(PlanReader::FcLink, plan) && plan.mode == ModeCode::Sweep &&
          plan.goal && !plan.waypoints().empty()) {
        swept = true;
      }
      complete_before = complete_before || (!swept && pipeline.stats().status == "complete");
    }
    // Hovering, the sweep reaches its targets without seeing them and, after stall_goals of
    // them, may end: still sweeping or done after sweeping, depending on how the planning
    // periods fell (a slow build shifts them). Without the sweep the run ends at once.
    if (sweep) {
      EXPECT_FALSE(complete_before) << "complete without sweeping the map's frontier first";
      EXPECT_TRUE(waitFor([&] {
        PlanMessage plan;
        if (pipeline.latestPlan(PlanReader::FcLink, plan) && plan.mode == ModeCode::Sweep &&
            plan.goal && !plan.waypoints().empty()) {
          swept = true;
        }
        return swept;
      }, 5s)) << "no sweep plan with a goal went out";
      const PipelineStats st = pipeline.stats();
      EXPECT_TRUE(st.status == "complete" || (st.status == "exploring" && st.mode == "sweep"))
          << "status " << st.status << ", mode " << st.mode;
    } else {
      EXPECT_FALSE(swept);
      EXPECT_TRUE(waitFor([&] { return pipeline.stats().status == "complete"; }, 5s))
          << "status " << pipeline.stats().status;
      EXPECT_NE(pipeline.stats().mode, "sweep");
    }
    EXPECT_EQ(pipeline.stats().frontier_nodes, 0);
    pipeline.stop();
  }
}

TEST(StagedPipeline, AFloodOfStaleScansIsShedOrDroppedNotQueued) {
  Fixture f;
  DaemonConfig config;
  config.scans.capacity = 4;
  config.shed_age_ms = 50.0;
  StagedPipeline pipeline(f.core.explorer, config, f.clock, f.monitor, f.clock.now());
  const rt::TimePoint old = f.clock.now() - 1s;
  constexpr std::uint64_t kScans = 40;
  std::vector<ScanMessage> scans;
  for (std::uint64_t i = 0; i < kScans; ++i) scans.push_back(f.scanAt(old, i));
  for (auto& s : scans) pipeline.pushScan(std::move(s));
  pipeline.start();
  auto accounted = [&] {
    const PipelineStats s = pipeline.stats();
    return s.scans_planned + s.shed + ringDrops(s, "scans") == kScans;
  };
  ASSERT_TRUE(waitFor(accounted, 10s));
  pipeline.stop();
  const PipelineStats s = pipeline.stats();
  EXPECT_EQ(ringDrops(s, "scans"), kScans - 4) << "a full drop-oldest edge discards, never blocks";
  EXPECT_EQ(s.shed, 3u) << "stale scans with a newer one waiting are shed";
  EXPECT_EQ(s.scans_planned, 1u) << "the newest scan is always taken";
}

TEST(StagedPipeline, StressAFastStreamWithAReaderBesideItCountsEverything) {
  Fixture f;
  DaemonConfig config;
  config.shed_age_ms = 0.0;  // nothing shed: what is not taken must show as a ring drop
  const rt::TimePoint t0 = f.clock.now();
  StagedPipeline pipeline(f.core.explorer, config, f.clock, f.monitor, t0);
  constexpr std::uint64_t kScans = 60;
  std::vector<ScanMessage> scans;
  for (std::uint64_t i = 0; i < kScans; ++i) {
    scans.push_back(f.scanAt(t0 + i * 100ms, i, 0.05 * static_cast<double>(i)));
  }
  pipeline.start();
  std::atomic<bool> done{false};
  std::uint64_t plans_read = 0;
  std::thread reader([&] {
    PlanMessage p;
    while (!done.load()) {
      if (pipeline.latestPlan(PlanReader::FcLink, p)) ++plans_read;
      (void)pipeline.stats();  // stats from a third thread, as the daemon's main thread does
      std::this_thread::sleep_for(1ms);
    }
  });
  // Faster than the stages can take them: the edges fill and the policies act.
  for (auto& s : scans) {
    pipeline.pushScan(std::move(s));
    std::this_thread::sleep_for(5ms);
  }
  auto accounted = [&] {
    const PipelineStats s = pipeline.stats();
    return s.scans_planned + ringDrops(s, "scans") == kScans;
  };
  EXPECT_TRUE(waitFor(accounted, 30s));
  std::this_thread::sleep_for(200ms);  // let the last period run down the chain
  done.store(true);
  reader.join();
  pipeline.stop();
  const PipelineStats s = pipeline.stats();
  EXPECT_EQ(s.scans_planned + ringDrops(s, "scans"), kScans);
  EXPECT_GT(plans_read, 0u);
  EXPECT_GE(pipeline.snapshots(), 1u);
  EXPECT_EQ(ringDrops(s, "edits"), 0u) << "the planner's edits are never lost";
  EXPECT_GT(s.graph_nodes, 0);
}

}  // namespace
}  // namespace topex::daemon
