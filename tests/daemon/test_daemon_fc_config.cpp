// The fc link's guard keys under daemon.fc: defaults, values read, and each bad value reported
// with its key and reason.

#include <gtest/gtest.h>

#include <string>

#include "topex/daemon/daemon_config.hpp"

namespace topex::daemon {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseDaemonConfig(yaml, "test.yaml");
  } catch (const DaemonConfigError& e) {
    return e.what();
  }
  return "";
}

void expectError(const std::string& fc_yaml, const std::string& key, const std::string& why) {
  const std::string e = errorOf("daemon:\n  fc:\n" + fc_yaml);
  ASSERT_FALSE(e.empty()) << "no error for: " << fc_yaml;
  EXPECT_NE(e.find("test.yaml: daemon.fc." + key + ": "), std::string::npos) << e;
  EXPECT_NE(e.find(why), std::string::npos) << e;
}

TEST(DaemonFcConfig, DefaultsAreSigningOffAndTheUsualGroundStation) {
  const FcSettings f = parseDaemonConfig("", "test.yaml").fc;
  EXPECT_TRUE(f.signing_key.empty());
  EXPECT_EQ(f.signing_link_id, 0);
  EXPECT_FALSE(f.accept_unsigned);
  EXPECT_EQ(f.gcs_sysids, (std::vector<int>{255}));
  EXPECT_EQ(f.pose_timeout_s, 0.5);
  EXPECT_EQ(f.max_pose_jump_m, 2.0);
  EXPECT_EQ(f.max_pose_speed_mps, 10.0);
}

TEST(DaemonFcConfig, EveryKeyIsRead) {
  const FcSettings f = parseDaemonConfig(
                           "daemon:\n  fc:\n"
                           "    signing_key: /etc/topex/mavlink.key\n"
                           "    signing_link_id: 200\n"
                           "    accept_unsigned: true\n"
                           "    gcs_sysids: [255, 250, 1]\n"
                           "    pose_timeout_s: 0.25\n"
                           "    max_pose_jump_m: 1.5\n"
                           "    max_pose_speed_mps: 4\n",
                           "test.yaml")
                           .fc;
  EXPECT_EQ(f.signing_key, "/etc/topex/mavlink.key");
  EXPECT_EQ(f.signing_link_id, 200);
  EXPECT_TRUE(f.accept_unsigned);
  EXPECT_EQ(f.gcs_sysids, (std::vector<int>{255, 250, 1}));
  EXPECT_EQ(f.pose_timeout_s, 0.25);
  EXPECT_EQ(f.max_pose_jump_m, 1.5);
  EXPECT_EQ(f.max_pose_speed_mps, 4.0);
  // An empty list: commands from the autopilot only.
  EXPECT_TRUE(parseDaemonConfig("daemon:\n  fc:\n    gcs_sysids: []\n", "test.yaml").fc.gcs_sysids.empty());
}

TEST(DaemonFcConfig, BadValuesNameTheKey) {
  expectError("    signing_link_id: 256\n", "signing_link_id", "must be in [0, 255]");
  expectError("    signing_link_id: 1.5\n", "signing_link_id", "must be an integer");
  expectError("    accept_unsigned: maybe\n", "accept_unsigned", "expected true or false");
  expectError("    signing_key: [a, b]\n", "signing_key", "expected a string");
  expectError("    gcs_sysids: 255\n", "gcs_sysids", "expected a list");
  expectError("    gcs_sysids: [255, 0]\n", "gcs_sysids", "[1, 255]");
  expectError("    gcs_sysids: [256]\n", "gcs_sysids", "[1, 255]");
  expectError("    gcs_sysids: [2.5]\n", "gcs_sysids", "[1, 255]");
  expectError("    gcs_sysids: [gcs]\n", "gcs_sysids", "got 'gcs'");
  expectError("    gcs_sysids: [[1]]\n", "gcs_sysids", "[1, 255]");
  expectError("    pose_timeout_s: 0\n", "pose_timeout_s", "must be in");
  expectError("    max_pose_jump_m: -1\n", "max_pose_jump_m", "must be in");
  expectError("    max_pose_speed_mps: .nan\n", "max_pose_speed_mps", "must be in");
  expectError("    signing_keys: x\n", "signing_keys", "unknown key");
}

}  // namespace
}  // namespace topex::daemon
