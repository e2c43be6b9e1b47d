// The serial pipeline in-process: every scan is accounted for (planned, shed or dropped), a
// flood is shed or dropped instead of queued, both readers get the newest plan, and the
// deadline monitor sees the planning stage.

#include <gtest/gtest.h>

#include <chrono>
#include <thread>

#include "pipeline_fixture.hpp"
#include "topex/daemon/serial_pipeline.hpp"

namespace topex::daemon {
namespace {

using namespace std::chrono_literals;

using pipeline_test::waitFor;

// The serial pipeline's budgets; every scan is from the cave's start.
struct Fixture : pipeline_test::CaveFixture {
  Fixture() : CaveFixture(pipeline_test::serialMonitorConfig()) {}
};

TEST(SerialPipeline, PlansEveryScanAtTheSensorRateAndFeedsBothReaders) {
  Fixture f;
  DaemonConfig config;
  SerialPipeline pipeline(f.core.explorer, config, f.clock, f.monitor, f.clock.now());
  pipeline.start();
  for (std::uint64_t i = 0; i < 5; ++i) {
    ASSERT_TRUE(pipeline.pushScan(f.scanAt(f.clock.now(), i)));
    ASSERT_TRUE(waitFor([&] { return pipeline.stats().scans_planned == i + 1; }, 5s));
  }
  PlanMessage fc;
  PlanMessage sim;
  ASSERT_TRUE(pipeline.latestPlan(PlanReader::FcLink, fc));
  ASSERT_TRUE(pipeline.latestPlan(PlanReader::Sensor, sim));
  EXPECT_EQ(fc.scan_seq, 4u) << "keep-latest: the newest plan";
  EXPECT_EQ(sim.scan_seq, 4u);
  EXPECT_FALSE(pipeline.latestPlan(PlanReader::FcLink, fc)) << "each plan is taken once";
  EXPECT_GE(fc.path_version, 1u) << "the first plan set a path";
  EXPECT_FALSE(fc.waypoints().empty());
  EXPECT_EQ(pipeline.stats().mode, modeName(fc.mode)) << "the mode, read while the thread runs";
  EXPECT_FALSE(pipeline.stats().mode.empty());
  pipeline.stop();
  const PipelineStats s = pipeline.stats();
  EXPECT_EQ(s.scans_in, 5u);
  EXPECT_EQ(s.shed, 0u);
  EXPECT_EQ(s.rings.size(), 3u);
  EXPECT_GT(s.graph_nodes, 0);
  EXPECT_GE(s.graph_edges, 0);
  EXPECT_EQ(s.status, "exploring");
  ASSERT_EQ(s.threads.size(), 1u);
  EXPECT_EQ(s.threads[0].name, "topex-plan");
  const rt::MonitorReport m = f.monitor.snapshot();
  EXPECT_EQ(m.stages[1].name, "planning");
  EXPECT_EQ(m.stages[1].service.count, 5u);
}

TEST(SerialPipeline, AFloodOfStaleScansIsShedOrDroppedNotQueued) {
  Fixture f;
  DaemonConfig config;
  config.scans.capacity = 4;
  config.shed_age_ms = 50.0;
  SerialPipeline pipeline(f.core.explorer, config, f.clock, f.monitor, f.clock.now());
  // Stamped a second ago: every one is stale by the time the planner looks at it.
  const rt::TimePoint old = f.clock.now() - 1s;
  constexpr std::uint64_t kScans = 40;
  std::vector<ScanMessage> scans;
  for (std::uint64_t i = 0; i < kScans; ++i) scans.push_back(f.scanAt(old, i));
  // All pushed before the planner starts, so what happens is deterministic: the edge keeps the
  // newest 4, the planner sheds the 3 stale ones that have a newer one behind them and plans
  // on the last.
  for (auto& s : scans) pipeline.pushScan(std::move(s));
  pipeline.start();
  auto accounted = [&] {
    const PipelineStats s = pipeline.stats();
    return s.scans_planned + s.shed + s.rings[0].drops == kScans;
  };
  ASSERT_TRUE(waitFor(accounted, 10s));
  pipeline.stop();
  const PipelineStats s = pipeline.stats();
  EXPECT_EQ(s.rings[0].drops, kScans - 4) << "a full drop-oldest edge discards, never blocks";
  EXPECT_EQ(s.shed, 3u) << "stale scans with a newer one waiting are shed";
  EXPECT_EQ(s.scans_planned, 1u) << "the newest scan is always planned on";
  EXPECT_EQ(s.scans_planned + s.shed + s.rings[0].drops, kScans);
  PlanMessage p;
  ASSERT_TRUE(pipeline.latestPlan(PlanReader::FcLink, p));
  EXPECT_EQ(p.scan_seq, kScans - 1);
}


TEST(ModeCode, EveryModeThePlannersReportKeepsItsName) {
  // The stats carry the mode as a code; a mode without one would read "other".
  for (const char* mode : {"local", "global", "global-uncertain", "coast", "home"}) {
    EXPECT_NE(modeCode(mode), ModeCode::Other) << mode;
    EXPECT_STREQ(modeName(modeCode(mode)), mode);
  }
  EXPECT_EQ(modeCode("frontier"), ModeCode::Other);
  EXPECT_STREQ(modeName(modeCode("")), "");
}

}  // namespace
}  // namespace topex::daemon
