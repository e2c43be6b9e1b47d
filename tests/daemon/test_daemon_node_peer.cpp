// topexd against node-mavlink (tools/mavlink_peer/autopilot.js) as the autopilot: what our
// daemon puts on the wire must decode in an independent implementation, at the right rates,
// with the right ids, frame and mask, and a goal that moves. Skips without node or
// tools/mavlink_peer/node_modules (tools/setup.sh installs both).

#include <gtest/gtest.h>

#include <unistd.h>

#include <algorithm>
#include <cmath>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

#include "subprocess.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using test::Subprocess;

const fs::path kPeerDir = fs::path(TOPEX_SOURCE_DIR) / "tools" / "mavlink_peer";

TEST(DaemonNodePeer, NodeMavlinkAutopilotDecodesTheStreams) {
  const std::string node = TOPEX_NODE_EXECUTABLE;
  if (node.empty() || !fs::exists(node)) GTEST_SKIP() << "node not found (tools/setup.sh installs nodejs)";
  if (!fs::exists(kPeerDir / "node_modules" / "node-mavlink")) {
    GTEST_SKIP() << "node-mavlink missing: run npm ci in tools/mavlink_peer (tools/setup.sh does)";
  }
  const std::string tag = std::to_string(getpid());
  const std::string node_err = (fs::temp_directory_path() / ("topexd-node-" + tag + ".txt")).string();
  const std::string daemon_err = (fs::temp_directory_path() / ("topexd-np-" + tag + ".txt")).string();
  const std::string stats_path = (fs::temp_directory_path() / ("topexd-np-" + tag + ".json")).string();

  Subprocess peer({node, (kPeerDir / "autopilot.js").string(), "--seconds", "20"}, node_err);
  const auto first = peer.readLine(std::chrono::seconds(10));
  ASSERT_TRUE(first.has_value()) << test::readFile(node_err);
  const int port = nlohmann::json::parse(*first).at("port").get<int>();
  ASSERT_GT(port, 0);

  Subprocess daemon({TOPEX_DAEMON_BINARY, "--world", "cave", "--fc-bind", "127.0.0.1:0",
                     "--fc-send", "127.0.0.1:" + std::to_string(port), "--duration", "3",
                     "--stats", stats_path},
                    daemon_err);
  const auto code = daemon.wait(std::chrono::seconds(20));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 0) << test::readFile(daemon_err);
  const auto line = peer.readLine(std::chrono::seconds(10));
  ASSERT_TRUE(line.has_value()) << test::readFile(node_err);
  const nlohmann::json s = nlohmann::json::parse(*line);

  EXPECT_EQ(s["ended_by"], "status") << "the stopping STATUSTEXT did not arrive";
  EXPECT_EQ(s["invalid"].get<int>(), 0);
  EXPECT_EQ(s["unknown"].get<int>(), 0);
  EXPECT_EQ(s["sources"], nlohmann::json::array({"1/191"}));

  const auto& hb_t = s["times_ms"]["HEARTBEAT"];
  ASSERT_GE(hb_t.size(), 3u);
  EXPECT_LE(hb_t.size(), 5u);
  for (std::size_t i = 1; i < hb_t.size(); ++i) {
    EXPECT_NEAR(hb_t[i].get<double>() - hb_t[i - 1].get<double>(), 1000.0, 250.0);
  }
  EXPECT_EQ(s["heartbeat"]["type"], 18);       // MAV_TYPE_ONBOARD_CONTROLLER
  EXPECT_EQ(s["heartbeat"]["autopilot"], 8);   // MAV_AUTOPILOT_INVALID
  EXPECT_EQ(s["heartbeat"]["mavlink_version"], 3);

  const auto& sp_t = s["times_ms"]["SET_POSITION_TARGET_LOCAL_NED"];
  ASSERT_GE(sp_t.size(), 10u);
  // As received: above PX4's 2 Hz offboard threshold. The stream's own rate from the daemon's
  // time_boot_ms stamps, since arrival times bunch when a loaded machine holds the receiver up
  // (12 Hz measured that way in a CI run).
  const double received_hz = 1000.0 * static_cast<double>(sp_t.size() - 1) /
                             (sp_t.back().get<double>() - sp_t.front().get<double>());
  EXPECT_GE(received_hz, 2.0);
  const auto& sps = s["setpoints"];
  ASSERT_EQ(sps.size(), sp_t.size());
  const double sent_hz =
      1000.0 * static_cast<double>(sps.size() - 1) /
      (sps.back()["time_boot_ms"].get<double>() - sps.front()["time_boot_ms"].get<double>());
  EXPECT_NEAR(sent_hz, 10.0, 1.5);
  double spread = 0.0;
  for (const auto& sp : sps) {
    EXPECT_EQ(sp["coordinate_frame"], 1);  // MAV_FRAME_LOCAL_NED
    EXPECT_EQ(sp["type_mask"], 2552);      // position + yaw
    EXPECT_EQ(sp["target_system"], 1);
    EXPECT_EQ(sp["target_component"], 1);
    const double dx = sp["x"].get<double>() - sps[0]["x"].get<double>();
    const double dy = sp["y"].get<double>() - sps[0]["y"].get<double>();
    const double dz = sp["z"].get<double>() - sps[0]["z"].get<double>();
    spread = std::max(spread, std::sqrt(dx * dx + dy * dy + dz * dz));
  }
  EXPECT_GT(spread, 0.5) << "the goal did not move";
  // time_boot_ms counts up from the link's start.
  EXPECT_LT(sps.front()["time_boot_ms"].get<int>(), sps.back()["time_boot_ms"].get<int>());

  const auto& texts = s["statustext"];
  EXPECT_NE(std::find(texts.begin(), texts.end(), "topex: exploration started"), texts.end())
      << texts.dump();

  // The daemon saw node's HEARTBEATs as the autopilot's.
  const nlohmann::json stats = nlohmann::json::parse(test::readFile(stats_path));
  EXPECT_GE(stats["fc"]["heartbeats_in"].get<int>(), 2);
  EXPECT_EQ(stats["datagrams"]["rejected"].get<int>(), 0);
  EXPECT_EQ(peer.wait(std::chrono::seconds(5)), 0);
  fs::remove(node_err);
  fs::remove(daemon_err);
  fs::remove(stats_path);
}

}  // namespace
}  // namespace topex::daemon
