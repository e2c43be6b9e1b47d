// topexd with MAVLink 2 signing against node-mavlink (tools/mavlink_peer/autopilot.js --key) as
// a signing autopilot: its signed HEARTBEAT and pose are taken, unsigned, wrongly signed and
// replayed frames are refused and counted by reason, and node finds every frame we send signed
// with our key, our link id and rising timestamps. A bad key file stops the start with exit 2.
// Skips the node runs without node or tools/mavlink_peer/node_modules.

#include <gtest/gtest.h>

#include <sys/stat.h>
#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <string>

#include "subprocess.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using test::Subprocess;

const fs::path kPeerDir = fs::path(TOPEX_SOURCE_DIR) / "tools" / "mavlink_peer";
const std::string kKey = "8f1c3a5e7b9d0f2a4c6e8a0b2d4f6a8c0e2b4d6f8a1c3e5a7b9d1f3a5c7e9b0d";
const std::string kOtherKey = "00112233445566778899aabbccddeeff00112233445566778899aabbccddeeff";
constexpr std::int64_t kOneMinuteTicks = 6'000'000;

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("topexd-sig-" + std::to_string(getpid()) + "-" + name))
      .string();
}

std::string writeKey(const std::string& name, const std::string& text, mode_t mode) {
  const std::string path = tempPath(name);
  fs::remove(path);
  std::ofstream(path) << text;
  ::chmod(path.c_str(), mode);
  return path;
}

std::string writeConfig(const std::string& name, const std::string& key_path) {
  const std::string path = tempPath(name);
  std::ofstream(path) << "daemon:\n  fc:\n    signing_key: " << key_path
                      << "\n    signing_link_id: 7\n";
  return path;
}

bool nodePeerAvailable(std::string& why) {
  const std::string node = TOPEX_NODE_EXECUTABLE;
  if (node.empty() || !fs::exists(node)) {
    why = "node not found (tools/setup.sh installs nodejs)";
    return false;
  }
  if (!fs::exists(kPeerDir / "node_modules" / "node-mavlink")) {
    why = "node-mavlink missing: run npm ci in tools/mavlink_peer (tools/setup.sh does)";
    return false;
  }
  return true;
}

struct PeerRun {
  nlohmann::json peer;   // autopilot.js's summary
  nlohmann::json stats;  // the daemon's stats file
};

// The node autopilot with `peer_args`, topexd with `config` for `seconds`.
PeerRun runAgainstNode(const std::vector<std::string>& peer_args, const std::string& config,
                   int seconds) {
  const std::string node_err = tempPath("node.txt");
  const std::string daemon_err = tempPath("daemon.txt");
  const std::string stats_path = tempPath("stats.json");
  fs::remove(stats_path);
  std::vector<std::string> argv{TOPEX_NODE_EXECUTABLE, (kPeerDir / "autopilot.js").string(),
                                "--seconds", "20"};
  argv.insert(argv.end(), peer_args.begin(), peer_args.end());
  Subprocess peer(argv, node_err);
  PeerRun run;
  const auto first = peer.readLine(std::chrono::seconds(10));
  EXPECT_TRUE(first.has_value()) << test::readFile(node_err);
  if (!first) return run;
  const int port = nlohmann::json::parse(*first).at("port").get<int>();
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--config", config, "--world", "cave", "--fc-bind",
                     "127.0.0.1:0", "--fc-send", "127.0.0.1:" + std::to_string(port),
                     "--duration", std::to_string(seconds), "--stats", stats_path},
                    daemon_err);
  const auto code = daemon.wait(std::chrono::seconds(seconds + 20));
  EXPECT_TRUE(code.has_value());
  EXPECT_EQ(code.value_or(-1), 0) << test::readFile(daemon_err);
  const auto line = peer.readLine(std::chrono::seconds(10));
  EXPECT_TRUE(line.has_value()) << test::readFile(node_err);
  if (line) run.peer = nlohmann::json::parse(*line);
  EXPECT_EQ(peer.wait(std::chrono::seconds(5)), 0);
  run.stats = nlohmann::json::parse(test::readFile(stats_path));
  fs::remove(node_err);
  fs::remove(daemon_err);
  fs::remove(stats_path);
  return run;
}

TEST(DaemonFcSigning, SignedAutopilotIsHeardAndNothingElseIs) {
  std::string why;
  if (!nodePeerAvailable(why)) GTEST_SKIP() << why;
  const std::string key_path = writeKey("key", kKey + "\n", 0600);
  const std::string config = writeConfig("signed.yaml", key_path);
  const PeerRun run = runAgainstNode({"--key", kKey, "--link-id", "3", "--pose", "--hostile"}, config, 4);
  const nlohmann::json& p = run.peer;
  const nlohmann::json& s = run.stats;
  ASSERT_TRUE(p.contains("signing")) << p.dump();

  // node-mavlink finds every frame of ours signed with the key, on link 7, stamps rising and
  // on the spec's clock (10 µs since 2015, within a minute of node's own).
  EXPECT_EQ(p["ended_by"], "status");
  const auto& sig = p["signing"];
  EXPECT_GT(sig["frames"].get<int>(), 40);
  EXPECT_EQ(sig["matched"], sig["frames"]);
  EXPECT_EQ(sig["unsigned"].get<int>(), 0);
  EXPECT_EQ(sig["mismatched"].get<int>(), 0);
  EXPECT_EQ(sig["link_ids"], nlohmann::json::array({7}));
  EXPECT_TRUE(sig["rising"].get<bool>());
  EXPECT_LT(std::llabs(sig["last_ts"].get<std::int64_t>() - sig["end_ts"].get<std::int64_t>()),
            kOneMinuteTicks);

  // The signed autopilot counts: its HEARTBEAT keeps the link alive, so goals stream.
  const auto& sp_t = p["times_ms"]["SET_POSITION_TARGET_LOCAL_NED"];
  ASSERT_GE(sp_t.size(), 20u);
  double spread = 0.0;
  const auto& sps = p["setpoints"];
  for (const auto& sp : sps) {
    const double dx = sp["x"].get<double>() - sps[0]["x"].get<double>();
    const double dy = sp["y"].get<double>() - sps[0]["y"].get<double>();
    spread = std::max(spread, std::hypot(dx, dy));
  }
  EXPECT_GT(spread, 0.5) << "goals did not stream, only a hold";
  EXPECT_GE(s["fc"]["heartbeats_in"].get<int>(), 5);
  EXPECT_GT(s["fc"]["poses_in"].get<int>(), 20);
  // ... and its pose is the one taken: LOCAL_POSITION_NED (1, 2, -3) is (2, 1, 3) in ENU, never
  // the unsigned (100, 100, -100) nor the wrongly signed (50, 50, -50).
  ASSERT_FALSE(s["fc"]["pose"].is_null());
  EXPECT_NEAR(s["fc"]["pose"]["position_enu"][0].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(s["fc"]["pose"]["position_enu"][1].get<double>(), 1.0, 1e-6);
  EXPECT_NEAR(s["fc"]["pose"]["position_enu"][2].get<double>(), 3.0, 1e-6);
  EXPECT_EQ(s["fc"]["poses_rejected"]["jump"].get<int>(), 0)
      << "a refused frame reached the pose checks";
  EXPECT_EQ(s["fc"]["pose_losses"].get<int>(), 0);

  // Every hostile frame refused by its reason. The peer may send one more batch after the
  // daemon stopped reading, hence the range.
  const auto& fs_sig = s["fc"]["signing"];
  EXPECT_TRUE(fs_sig["enabled"].get<bool>());
  const int unsigned_sent = p["sent"]["unsigned"].get<int>();
  const int wrong_sent = p["sent"]["wrong_key"].get<int>();
  const int replays_sent = p["sent"]["replays"].get<int>();
  ASSERT_GE(unsigned_sent, 10);
  EXPECT_LE(fs_sig["unsigned"].get<int>(), unsigned_sent);
  EXPECT_GE(fs_sig["unsigned"].get<int>(), unsigned_sent - 2);
  EXPECT_LE(fs_sig["bad_signature"].get<int>(), wrong_sent);
  EXPECT_GE(fs_sig["bad_signature"].get<int>(), wrong_sent - 2);
  EXPECT_LE(fs_sig["replay"].get<int>(), replays_sent);
  EXPECT_GE(fs_sig["replay"].get<int>(), replays_sent - 1);
  EXPECT_GT(fs_sig["accepted"].get<int>(), 25);
  EXPECT_LE(fs_sig["accepted"].get<int>(), p["sent"]["signed"].get<int>());
  EXPECT_EQ(fs_sig["too_old"].get<int>(), 0);
  EXPECT_EQ(fs_sig["too_far_ahead"].get<int>(), 0);
  EXPECT_EQ(s["datagrams"]["rejected"].get<int>(), 0) << "all of them were well-formed frames";
  fs::remove(key_path);
  fs::remove(config);
}

TEST(DaemonFcSigning, AnAutopilotWithAnotherKeyIsNotHeard) {
  std::string why;
  if (!nodePeerAvailable(why)) GTEST_SKIP() << why;
  const std::string key_path = writeKey("key2", kKey, 0400);
  const std::string config = writeConfig("other.yaml", key_path);
  const PeerRun run = runAgainstNode({"--key", kOtherKey, "--pose"}, config, 2);
  const nlohmann::json& p = run.peer;
  const nlohmann::json& s = run.stats;
  ASSERT_TRUE(p.contains("signing")) << p.dump();
  // Our frames do not match its key, and its frames do not match ours.
  EXPECT_GT(p["signing"]["frames"].get<int>(), 2);
  EXPECT_EQ(p["signing"]["matched"].get<int>(), 0);
  EXPECT_EQ(p["signing"]["mismatched"], p["signing"]["frames"]);
  EXPECT_GT(s["fc"]["signing"]["bad_signature"].get<int>(), 10);
  EXPECT_EQ(s["fc"]["signing"]["accepted"].get<int>(), 0);
  EXPECT_EQ(s["fc"]["heartbeats_in"].get<int>(), 0);
  EXPECT_EQ(s["fc"]["poses_in"].get<int>(), 0);
  EXPECT_TRUE(s["fc"]["pose"].is_null());
  EXPECT_FALSE(s["fc"]["alive"].get<bool>());
  // No autopilot heard, no pose: nothing safe to stream.
  EXPECT_EQ(s["fc"]["setpoints_out"].get<int>(), 0);
  EXPECT_FALSE(p["counts"].contains("SET_POSITION_TARGET_LOCAL_NED"));
  EXPECT_EQ(s["fc"]["hold_reason"], "no_fc");
  fs::remove(key_path);
  fs::remove(config);
}

TEST(DaemonFcSigning, ABadKeyFileIsAStartUpErrorNamingTheFile) {
  const std::string missing = tempPath("no-such-key");
  fs::remove(missing);
  const std::string loose = writeKey("loose-key", kKey, 0644);
  const std::string short_key = writeKey("short-key", kKey.substr(0, 60), 0600);
  const std::string not_hex = writeKey("hex-key", std::string(64, 'g'), 0600);
  for (const auto& [path, reason] : {std::pair{missing, std::string("cannot open")},
                                     std::pair{loose, std::string("mode 0644")},
                                     std::pair{short_key, std::string("64 hex digits")},
                                     std::pair{not_hex, std::string("non-hex")}}) {
    SCOPED_TRACE(path);
    const std::string config = writeConfig("bad-key.yaml", path);
    const std::string err_path = tempPath("stderr-bad-key.txt");
    Subprocess daemon({TOPEX_DAEMON_BINARY, "--config", config, "--fc-bind", "127.0.0.1:0",
                       "--fc-send", "127.0.0.1:9"},
                      err_path);
    const auto code = daemon.wait(std::chrono::seconds(10));
    ASSERT_TRUE(code.has_value());
    EXPECT_EQ(*code, 2);
    const std::string err = test::readFile(err_path);
    EXPECT_NE(err.find("daemon.fc.signing_key"), std::string::npos) << err;
    EXPECT_NE(err.find(path), std::string::npos) << err;
    EXPECT_NE(err.find(reason), std::string::npos) << err;
    fs::remove(config);
    fs::remove(err_path);
  }
  for (const auto& p : {loose, short_key, not_hex}) fs::remove(p);
}

}  // namespace
}  // namespace topex::daemon
