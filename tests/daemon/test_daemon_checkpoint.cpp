// Checkpoint and resume end to end: topexd flies the simulated cave with a state folder and is
// killed with SIGKILL, no clean stop; started again on the same folder it resumes from the last
// checkpoint — the map and graph come back, the vehicle starts where it was, and exploration
// goes on without finding again what was known. A corrupt checkpoint is moved aside and the
// daemon starts afresh; an unusable state folder stops it before anything starts.

#include <gtest/gtest.h>

#include <signal.h>
#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <optional>
#include <string>
#include <thread>
#include <vector>

#include "subprocess.hpp"
#include "topex/config/config.hpp"
#include "topex/planning/explorer_state.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using Clock = std::chrono::steady_clock;
using test::Subprocess;
using namespace std::chrono_literals;

// A fresh folder per test, removed at the end.
struct TempDir {
  fs::path path;
  explicit TempDir(const std::string& name)
      : path(fs::temp_directory_path() /
             ("topexd-ckpt-" + std::to_string(getpid()) + "-" + name)) {
    fs::remove_all(path);
    fs::create_directories(path / "state");
    std::ofstream(path / "config.yaml") << "daemon:\n  checkpoint_period_s: 1.0\n";
  }
  ~TempDir() { fs::remove_all(path); }
  fs::path state() const { return path / "state"; }
  fs::path checkpoint() const { return state() / "checkpoint.tpxstate"; }
  std::string str(const char* name) const { return (path / name).string(); }
};

std::vector<std::string> daemonArgs(const TempDir& dir, const std::string& pipeline,
                                    const std::string& world = "cave") {
  return {TOPEX_DAEMON_BINARY, "--config", dir.str("config.yaml"), "--sensor", "sim", "--world",
          world, "--pipeline", pipeline, "--fc-bind", "127.0.0.1:0", "--control-socket",
          dir.str("control.sock"), "--state-dir", dir.state().string()};
}

std::optional<StateFile> readCheckpoint(const fs::path& path) {
  std::ifstream in(path, std::ios::binary);
  if (!in) return std::nullopt;
  try {
    return readExplorerState(in, defaultConfig().explorer);
  } catch (const StateError&) {
    return std::nullopt;
  }
}

// The label a checkpoint of the default cave carries.
std::string cave() { return "sim:cave:seed " + std::to_string(defaultConfig().cave.seed); }

nlohmann::json readJson(const std::string& path) {
  return nlohmann::json::parse(test::readFile(path));
}

// Flies until the checkpoint holds two coverage nodes (an edge between places) and at least
// `polyhedra` coverage polyhedra, and `min_s` have passed, then SIGKILL: the checkpoint as the
// kill left it.
StateFile flyAndKill(const TempDir& dir, const std::string& pipeline, int polyhedra,
                     std::chrono::seconds min_s, std::chrono::seconds max_s) {
  Subprocess daemon(daemonArgs(dir, pipeline), dir.str("first.err"));
  const auto begin = Clock::now();
  for (;;) {
    std::this_thread::sleep_for(500ms);
    EXPECT_FALSE(daemon.wait(0ms)) << "the daemon ended by itself: " << test::readFile(dir.str("first.err"));
    if (testing::Test::HasFailure()) break;
    const std::optional<StateFile> c = readCheckpoint(dir.checkpoint());
    const bool enough = c && c->state.coverage->size() >= polyhedra &&
                        c->state.graph.graph->numNodes(NodeKind::Coverage) >= 2;
    if ((enough && Clock::now() - begin >= min_s) || Clock::now() - begin >= max_s) break;
  }
  daemon.signal(SIGKILL);
  EXPECT_EQ(daemon.wait(5s), 128 + SIGKILL);
  std::optional<StateFile> left = readCheckpoint(dir.checkpoint());
  if (!left) {
    ADD_FAILURE() << "no valid checkpoint after the kill; stderr:\n" << test::readFile(dir.str("first.err"));
    return {};
  }
  return std::move(*left);
}

void killedAndResumed(const std::string& pipeline) {
  TempDir dir("resume-" + pipeline);
  const StateFile before = flyAndKill(dir, pipeline, 5, 10s, 35s);
  if (testing::Test::HasFailure()) return;
  const ExplorerState& c1 = before.state;
  const TopologicalGraph& g1 = *c1.graph.graph;
  const double known_before = c1.map->freeVolume();
  ASSERT_GE(c1.coverage->size(), 5) << "the first run got nowhere: nothing to resume";
  ASSERT_GE(g1.numNodes(NodeKind::Coverage), 2);
  ASSERT_GT(known_before, 50.0);
  EXPECT_EQ(before.meta.label, cave());

  const std::string stats_path = dir.str("second.json");
  std::vector<std::string> args = daemonArgs(dir, pipeline);
  args.insert(args.end(), {"--duration", "12", "--stats", stats_path});
  Subprocess second(args, dir.str("second.err"));
  ASSERT_EQ(second.wait(60s), 0) << test::readFile(dir.str("second.err"));
  const std::string log = test::readFile(dir.str("second.err"));
  EXPECT_NE(log.find("resumed from " + dir.checkpoint().string()), std::string::npos) << log;

  const nlohmann::json stats = readJson(stats_path);
  const nlohmann::json& ex = stats["exploration"];
  // The map and graph came back: exactly what the last checkpoint before the kill held.
  EXPECT_TRUE(ex["resumed"].get<bool>());
  EXPECT_NEAR(ex["known_volume_at_start_m3"].get<double>(), known_before, 1e-6 * known_before);
  EXPECT_EQ(ex["graph_nodes_at_start"].get<int>(), static_cast<int>(g1.nodes().size()));
  // The vehicle resumed where the checkpoint left it, not at the world's start.
  for (int k = 0; k < 3; ++k) {
    EXPECT_NEAR(ex["start_position"][k].get<double>(), c1.pose.position[k], 1e-9);
  }
  // Exploration went on.
  EXPECT_GT(ex["known_volume_m3"].get<double>(), known_before + 5.0);
  EXPECT_EQ(ex["collisions"].get<int>(), 0);
  const nlohmann::json& ck = stats["checkpoint"];
  EXPECT_GE(ck["written"].get<int>(), 5);
  EXPECT_EQ(ck["failed"].get<int>(), 0);
  EXPECT_TRUE(ck["final_written"].get<bool>());
  EXPECT_GT(ck["last_bytes"].get<int>(), 0);

  // The clean stop's checkpoint: the first run's graph is in it, grown, not begun again.
  const std::optional<StateFile> after = readCheckpoint(dir.checkpoint());
  ASSERT_TRUE(after);
  const ExplorerState& c2 = after->state;
  const TopologicalGraph& g2 = *c2.graph.graph;
  for (int id : g1.nodesOfKind(NodeKind::Coverage)) {
    const GraphNode* n = g2.node(id);
    ASSERT_NE(n, nullptr) << "coverage node " << id << " of the first run is gone";
    EXPECT_EQ(n->kind, NodeKind::Coverage);
    EXPECT_EQ(n->position, g1.node(id)->position);
  }
  EXPECT_GT(g2.nodes().size() + g2.nextId(), g1.nodes().size() + g1.nextId());
  EXPECT_GE(c2.coverage->size(), c1.coverage->size());
  EXPECT_GT(c2.map->freeVolume(), known_before);
  // Without re-exploring: no region found in the second run lies in space the first run's
  // coverage polyhedra held. A resume that kept only the map (or nothing) would find regions
  // all over the known space round the vehicle, whose scans it would take for new frontier.
  int new_regions = 0;
  for (const auto& [id, der] : c2.ders->regions()) {
    if (id < c1.ders->nextId()) continue;
    ++new_regions;
    EXPECT_FALSE(c1.coverage->containsAny(der.polyhedron.centroid()))
        << "region " << id << " at " << der.polyhedron.centroid().transpose()
        << " lies in space covered before the kill";
  }
  std::printf("%s: before the kill %zu nodes, %.0f m³ known; resumed to %zu nodes, %.0f m³, %d "
              "new regions\n",
              pipeline.c_str(), g1.nodes().size(), known_before, g2.nodes().size(),
              c2.map->freeVolume(), new_regions);
}

TEST(DaemonCheckpoint, KilledAndResumedStaged) { killedAndResumed("staged"); }

TEST(DaemonCheckpoint, KilledAndResumedSerial) { killedAndResumed("serial"); }

TEST(DaemonCheckpoint, ACorruptCheckpointIsMovedAsideAndTheRunStartsAfresh) {
  TempDir dir("corrupt");
  const std::string garbage = "TPXSTATE but not much else";
  std::ofstream(dir.checkpoint(), std::ios::binary) << garbage;
  std::ofstream(dir.state() / "checkpoint.tpxstate.tmp", std::ios::binary) << "half a write";

  const std::string stats_path = dir.str("stats.json");
  std::vector<std::string> args = daemonArgs(dir, "staged");
  args.insert(args.end(), {"--duration", "3", "--stats", stats_path});
  Subprocess daemon(args, dir.str("err"));
  ASSERT_EQ(daemon.wait(60s), 0) << test::readFile(dir.str("err"));
  const std::string log = test::readFile(dir.str("err"));
  EXPECT_NE(log.find(dir.checkpoint().string() + " is not a valid checkpoint: truncated"),
            std::string::npos)
      << log;

  // Nothing lost: the bad file is beside, byte for byte; the cut-short write is gone.
  std::vector<fs::path> aside;
  for (const auto& e : fs::directory_iterator(dir.state())) {
    if (e.path().filename().string().starts_with("checkpoint.tpxstate.bad-")) aside.push_back(e.path());
  }
  ASSERT_EQ(aside.size(), 1u);
  EXPECT_EQ(test::readFile(aside[0].string()), garbage);
  EXPECT_FALSE(fs::exists(dir.state() / "checkpoint.tpxstate.tmp"));
  EXPECT_NE(log.find(aside[0].string()), std::string::npos) << log;

  const nlohmann::json stats = readJson(stats_path);
  EXPECT_FALSE(stats["exploration"]["resumed"].get<bool>());
  EXPECT_EQ(stats["exploration"]["known_volume_at_start_m3"].get<double>(), 0.0);
  EXPECT_GT(stats["exploration"]["known_volume_m3"].get<double>(), 0.0);
  const nlohmann::json& resume = stats["checkpoint"]["resume"];
  EXPECT_NE(resume["error"].get<std::string>().find("truncated"), std::string::npos);
  EXPECT_EQ(resume["moved_to"].get<std::string>(), aside[0].string());
  EXPECT_TRUE(resume["removed_tmp"].get<bool>());
  // And the fresh run checkpointed afresh.
  const std::optional<StateFile> fresh = readCheckpoint(dir.checkpoint());
  ASSERT_TRUE(fresh);
  EXPECT_GT(fresh->state.map->freeVolume(), 0.0);

  // That checkpoint is the cave's: a run in another world refuses it and leaves it alone.
  std::vector<std::string> other = daemonArgs(dir, "staged", "tunnel");
  other.insert(other.end(), {"--duration", "3"});
  const std::string before = test::readFile(dir.checkpoint().string());
  Subprocess elsewhere(other, dir.str("err2"));
  EXPECT_EQ(elsewhere.wait(60s), 2);
  const std::string err = test::readFile(dir.str("err2"));
  EXPECT_NE(err.find("was written by '" + cave() + "', this run is 'sim:tunnel:seed " +
                     std::to_string(defaultConfig().cave.seed) + "'"),
            std::string::npos)
      << err;
  EXPECT_EQ(test::readFile(dir.checkpoint().string()), before);
}

TEST(DaemonCheckpoint, AnUnusableStateFolderStopsTheStart) {
  TempDir dir("unusable");
  const fs::path missing = dir.path / "no-such-folder";
  Subprocess a({TOPEX_DAEMON_BINARY, "--sensor", "sim", "--fc-bind", "127.0.0.1:0",
                "--state-dir", missing.string(), "--duration", "1"},
               dir.str("err"));
  EXPECT_EQ(a.wait(60s), 2);
  EXPECT_NE(test::readFile(dir.str("err")).find(missing.string() + ": the state folder does not exist"),
            std::string::npos)
      << test::readFile(dir.str("err"));

  const fs::path file = dir.path / "config.yaml";
  Subprocess b({TOPEX_DAEMON_BINARY, "--sensor", "sim", "--fc-bind", "127.0.0.1:0",
                "--state-dir", file.string(), "--duration", "1"},
               dir.str("err"));
  EXPECT_EQ(b.wait(60s), 2);
  EXPECT_NE(test::readFile(dir.str("err")).find(file.string() + ": not a folder"), std::string::npos)
      << test::readFile(dir.str("err"));

  if (geteuid() != 0) {  // root may write anywhere
    const fs::path locked = dir.path / "locked";
    fs::create_directory(locked);
    fs::permissions(locked, fs::perms::owner_read | fs::perms::owner_exec);
    Subprocess c({TOPEX_DAEMON_BINARY, "--sensor", "sim", "--fc-bind", "127.0.0.1:0",
                  "--state-dir", locked.string(), "--duration", "1"},
                 dir.str("err"));
    EXPECT_EQ(c.wait(60s), 2);
    EXPECT_NE(test::readFile(dir.str("err")).find(locked.string() + ": cannot write"),
              std::string::npos)
        << test::readFile(dir.str("err"));
    fs::permissions(locked, fs::perms::owner_all);
  }
}

}  // namespace
}  // namespace topex::daemon
