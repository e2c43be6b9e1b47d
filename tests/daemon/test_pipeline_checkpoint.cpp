// Checkpoints in-process: both pipelines hand complete snapshots to their sink from the
// planning thread at the configured period, a pipeline restored from one goes on from it, the
// writer thread writes them whole and counts what fails, and loading moves a bad file aside.
// The pipeline cases run real threads (the ThreadSanitizer pass runs them).

#include <gtest/gtest.h>
#include <spdlog/spdlog.h>

#include <unistd.h>

#include <chrono>
#include <filesystem>
#include <fstream>
#include <functional>
#include <mutex>
#include <sstream>
#include <thread>
#include <vector>

#include "pipeline_fixture.hpp"
#include "topex/daemon/checkpoint.hpp"
#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/serial_pipeline.hpp"
#include "topex/daemon/staged_pipeline.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;

// Keeps every snapshot offered (from the planning thread).
class CaptureSink final : public StateSink {
 public:
  void offer(std::shared_ptr<const ExplorerState> state) noexcept override {
    std::lock_guard lock(mutex_);
    states_.push_back(std::move(state));
  }
  std::vector<std::shared_ptr<const ExplorerState>> states() const {
    std::lock_guard lock(mutex_);
    return states_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<std::shared_ptr<const ExplorerState>> states_;
};

using pipeline_test::waitFor;

struct Fixture : pipeline_test::CaveFixture {
  DaemonConfig config = [] {
    DaemonConfig c;
    c.checkpoint_period_s = 0.5;
    return c;
  }();

  // Scan `seq` from `ahead` metres into the cave's first tunnel, stamped 0.1 s apart from t0.
  ScanMessage scanFrom(rt::TimePoint t0, std::uint64_t seq, double ahead) const {
    return scanAt(t0 + seq * 100ms, seq, ahead);
  }
};

// Feeds `scans` scans at the sensor's pace, each one planned on before the next.
void fly(Pipeline& pipeline, const Fixture& f, rt::TimePoint t0, std::uint64_t first,
         std::uint64_t scans, double from_m) {
  for (std::uint64_t i = first; i < first + scans; ++i) {
    std::this_thread::sleep_until(t0 + (i - first) * 100ms);
    const double ahead = from_m + 0.05 * static_cast<double>(i - first);
    ASSERT_TRUE(pipeline.pushScan(f.scanFrom(t0, i, ahead)));
    ASSERT_TRUE(waitFor([&] { return pipeline.stats().scans_planned >= i + 1 - first; }, 5s));
  }
}

void expectComplete(const ExplorerState& s) {
  ASSERT_TRUE(s.map);
  ASSERT_TRUE(s.coverage);
  ASSERT_TRUE(s.ders);
  ASSERT_TRUE(s.graph.graph);
  EXPECT_GT(s.map->freeVolume(), 0.0);
  // Whole enough to write and read back.
  std::stringstream bytes;
  writeExplorerState(bytes, s, {});
  const StateFile back = readExplorerState(bytes, defaultConfig().explorer);
  EXPECT_EQ(back.state.graph.graph->nodes().size(), s.graph.graph->nodes().size());
  EXPECT_EQ(back.state.coverage->size(), s.coverage->size());
}

template <class P>
void snapshotsAndResume() {
  Fixture f;
  CaptureSink sink;
  const rt::TimePoint t0 = f.clock.now();
  std::optional<ExplorerState> last;
  std::size_t nodes = 0;
  {
    P pipeline(f.core.explorer, f.config, f.clock, f.monitor, t0);
    pipeline.setCheckpointSink(&sink);
    pipeline.start();
    fly(pipeline, f, t0, 0, 25, 0.0);  // 2.5 s of sensor time: every 0.5 s a snapshot
    ASSERT_TRUE(waitFor([&] { return sink.states().size() >= 3; }, 10s))
        << sink.states().size() << " snapshots";
    pipeline.stop();
    const auto states = sink.states();
    for (std::size_t i = 0; i < states.size(); ++i) {
      SCOPED_TRACE("snapshot " + std::to_string(i));
      expectComplete(*states[i]);
      if (i > 0) {
        // A period apart on the sensor's clock, no sooner.
        EXPECT_GE(states[i]->stamp - states[i - 1]->stamp, f.config.checkpoint_period_s - 1e-9);
      }
    }
    EXPECT_GE(states.front()->stamp, f.config.checkpoint_period_s - 1e-9) << "not before a period";
    last = pipeline.finalState();
    ASSERT_TRUE(last);
    expectComplete(*last);
    EXPECT_NEAR(last->stamp, 2.4, 1e-9) << "the final state is as of the last scan";
    nodes = last->graph.graph->nodes().size();
    EXPECT_GT(nodes, 0u);
    EXPECT_GT(last->coverage->size(), 0);
  }
  // A pipeline restored from the final state starts where it left off.
  const rt::TimePoint t1 = f.clock.now();
  P resumed(f.core.explorer, f.config, f.clock, f.monitor, t1);
  resumed.restore(*last);
  resumed.start();
  fly(resumed, f, t1, 0, 8, 1.2);
  resumed.stop();
  const std::optional<ExplorerState> after = resumed.finalState();
  ASSERT_TRUE(after);
  EXPECT_GE(after->map->freeVolume(), last->map->freeVolume() - 1.0);
  EXPECT_GE(after->coverage->size(), last->coverage->size());
  for (int id : last->graph.graph->nodesOfKind(NodeKind::Coverage)) {
    EXPECT_NE(after->graph.graph->node(id), nullptr) << "coverage node " << id << " lost";
  }
  EXPECT_GE(after->graph.graph->nextId(), last->graph.graph->nextId());
  EXPECT_GE(after->ders->nextId(), last->ders->nextId());
  EXPECT_GE(resumed.stats().known_volume_m3, 0.0);
}

TEST(PipelineCheckpoint, StagedSnapshotsAreCompleteAndResume) { snapshotsAndResume<StagedPipeline>(); }

TEST(PipelineCheckpoint, SerialSnapshotsAreCompleteAndResume) { snapshotsAndResume<SerialPipeline>(); }

TEST(PipelineCheckpoint, NothingToKeepBeforeAScan) {
  Fixture f;
  SerialPipeline serial(f.core.explorer, f.config, f.clock, f.monitor, f.clock.now());
  EXPECT_FALSE(serial.finalState());
  StagedPipeline staged(f.core.explorer, f.config, f.clock, f.monitor, f.clock.now());
  EXPECT_FALSE(staged.finalState());
}

struct TempDir {
  fs::path path = fs::temp_directory_path() /
                  ("topex-ckpt-unit-" + std::to_string(getpid()) + "-" +
                   ::testing::UnitTest::GetInstance()->current_test_info()->name());
  TempDir() {
    fs::remove_all(path);
    fs::create_directories(path);
  }
  ~TempDir() { fs::remove_all(path); }
};

std::shared_ptr<const ExplorerState> smallState(double x) {
  auto s = std::make_shared<ExplorerState>();
  auto map = std::make_shared<OccupancyMap>();
  map->markFree(Eigen::Vector3d(x, 0, 0), 1.0);
  s->map = std::move(map);
  s->coverage = std::make_shared<const PolyhedronSet>();
  s->ders = std::make_shared<const DerSet>();
  s->graph.graph = std::make_shared<const TopologicalGraph>();
  s->pose.position = Eigen::Vector3d(x, 0, 0);
  return s;
}

TEST(CheckpointWriter, WritesWholeFilesAndCountsFailures) {
  TempDir dir;
  ASSERT_NO_THROW(checkStateDir(dir.path));
  CheckpointWriter writer(dir.path, "test", spdlog::default_logger());
  writer.start();
  for (int i = 0; i < 3; ++i) writer.offer(smallState(i));
  // Every snapshot written or replaced by a newer one (stop() would drop one still waiting).
  ASSERT_TRUE(waitFor([&] {
    const CheckpointStats c = writer.stats();
    return c.written + c.superseded == 3;
  }, 5s));
  writer.stop();
  const CheckpointStats s = writer.stats();
  EXPECT_EQ(s.offered, 3u);
  EXPECT_GE(s.written, 1u);
  EXPECT_EQ(s.failed, 0u);
  EXPECT_GT(s.last_bytes, 0u);
  EXPECT_FALSE(fs::exists(dir.path / "checkpoint.tpxstate.tmp"));
  ResumeResult r = loadCheckpoint(dir.path, defaultConfig().explorer, unixMillis());
  ASSERT_TRUE(r.loaded) << r.error;
  EXPECT_EQ(r.loaded->state.pose.position.x(), 2.0) << "the newest snapshot is the one kept";
  EXPECT_EQ(r.loaded->meta.label, "test");
  EXPECT_GE(r.age_s, 0.0);
  EXPECT_LT(r.age_s, 60.0);

  EXPECT_TRUE(writer.writeNow(*smallState(7)));
  EXPECT_TRUE(writer.stats().final_written);
  r = loadCheckpoint(dir.path, defaultConfig().explorer, unixMillis());
  ASSERT_TRUE(r.loaded);
  EXPECT_EQ(r.loaded->state.pose.position.x(), 7.0);

  // The folder gone from under it: counted, the run goes on.
  fs::remove_all(dir.path);
  EXPECT_FALSE(writer.writeNow(*smallState(8)));
  EXPECT_EQ(writer.stats().failed, 1u);
  EXPECT_FALSE(writer.stats().final_written);
}

TEST(CheckpointWriter, AnIncompleteStateIsAFailureNotACrash) {
  TempDir dir;
  CheckpointWriter writer(dir.path, "test", spdlog::default_logger());
  ExplorerState empty;
  empty.graph.graph = std::make_shared<const TopologicalGraph>();
  EXPECT_FALSE(writer.writeNow(empty));
  EXPECT_EQ(writer.stats().failed, 1u);
  EXPECT_FALSE(fs::exists(dir.path / "checkpoint.tpxstate"));
}

TEST(LoadCheckpoint, NothingThereIsAFreshStart) {
  TempDir dir;
  const ResumeResult r = loadCheckpoint(dir.path, defaultConfig().explorer, unixMillis());
  EXPECT_FALSE(r.loaded);
  EXPECT_TRUE(r.error.empty());
  EXPECT_TRUE(r.moved_to.empty());
}

TEST(LoadCheckpoint, BadFilesAreMovedAsideNeverOverwritten) {
  TempDir dir;
  const std::int64_t now = 1700000000000;  // 2023-11-14T22:13:20Z
  for (int k = 0; k < 2; ++k) {
    std::ofstream(dir.path / "checkpoint.tpxstate", std::ios::binary) << "junk " << k;
    const ResumeResult r = loadCheckpoint(dir.path, defaultConfig().explorer, now);
    EXPECT_FALSE(r.loaded);
    EXPECT_EQ(r.error, "not a topex checkpoint (no TPXSTATE magic)");
    const std::string expected = (dir.path / "checkpoint.tpxstate.bad-20231114T221320Z").string() +
                                 (k == 0 ? "" : "-1");
    EXPECT_EQ(r.moved_to, expected);
    std::ifstream in(expected);
    std::string text;
    std::getline(in, text);
    EXPECT_EQ(text, "junk " + std::to_string(k));
  }
  EXPECT_FALSE(fs::exists(dir.path / "checkpoint.tpxstate"));
}

TEST(CheckpointConfig, KeysAreReadAndChecked) {
  const DaemonConfig c = parseDaemonConfig(
      "daemon:\n  state_dir: /var/lib/topexd\n  checkpoint_period_s: 2.5\n", "test.yaml");
  EXPECT_EQ(c.state_dir, "/var/lib/topexd");
  EXPECT_EQ(c.checkpoint_period_s, 2.5);
  const DaemonConfig d = parseDaemonConfig("", "test.yaml");
  EXPECT_TRUE(d.state_dir.empty()) << "checkpoints are off unless asked for";
  EXPECT_EQ(d.checkpoint_period_s, 5.0);
  EXPECT_THROW(parseDaemonConfig("daemon:\n  checkpoint_period_s: 0\n", "test.yaml"),
               DaemonConfigError);
  // The NUC profile lists both keys with the defaults.
  const DaemonFiles nuc = loadDaemonFiles(std::string(TOPEX_SOURCE_DIR) + "/config/nuc.yaml");
  EXPECT_TRUE(nuc.daemon.state_dir.empty());
  EXPECT_EQ(nuc.daemon.checkpoint_period_s, 5.0);
}

TEST(CheckStateDir, SaysWhatIsWrongWithThePath) {
  TempDir dir;
  try {
    checkStateDir(dir.path / "missing");
    ADD_FAILURE() << "no error";
  } catch (const CheckpointError& e) {
    EXPECT_EQ(std::string(e.what()),
              (dir.path / "missing").string() + ": the state folder does not exist (create it first)");
  }
  std::ofstream(dir.path / "file") << "x";
  EXPECT_THROW(checkStateDir(dir.path / "file"), CheckpointError);
}

}  // namespace
}  // namespace topex::daemon
