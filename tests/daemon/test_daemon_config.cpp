// The daemon: section: defaults, every error naming its key and reason, the NUC profile, and
// the core config still read (and still checked) from the same file.

#include <gtest/gtest.h>

#include <filesystem>
#include <fstream>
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

void expectError(const std::string& yaml, const std::string& key, const std::string& why) {
  const std::string e = errorOf(yaml);
  ASSERT_FALSE(e.empty()) << "no error for: " << yaml;
  EXPECT_NE(e.find("test.yaml: " + key + ": "), std::string::npos) << e;
  EXPECT_NE(e.find(why), std::string::npos) << e;
}

TEST(DaemonConfig, DefaultsWithoutASection) {
  const DaemonConfig c = parseDaemonConfig("map: {resolution: 0.2}\n", "test.yaml");
  const DaemonConfig d;
  EXPECT_EQ(c.fc.bind, "127.0.0.1:14540");
  EXPECT_EQ(c.fc.send, "127.0.0.1:14580");
  EXPECT_EQ(c.fc.setpoint_rate_hz, 10.0);
  EXPECT_EQ(c.end_to_end_budget_ms, 100.0);
  EXPECT_EQ(c.planning.core, -1);
  EXPECT_EQ(c.planning.fifo_priority, 0);
  EXPECT_EQ(c.scans.policy, d.scans.policy);
  EXPECT_EQ(c.plans.policy, rt::OverflowPolicy::KeepLatest);
  EXPECT_EQ(parseDaemonConfig("", "test.yaml").sensor, "sim");
}

TEST(DaemonConfig, ReadsEveryKindOfValue) {
  const DaemonConfig c = parseDaemonConfig(
      "daemon:\n"
      "  world: mine\n"
      "  duration: 12.5\n"
      "  fc: {bind: '0.0.0.0:0', send: '10.0.0.2:14557', sysid: 3, setpoint_rate_hz: 25}\n"
      "  stages: {planning: {budget_ms: 40, core: 1, fifo_priority: 50}, graph: {budget_ms: 90}}\n"
      "  rings: {scans: {capacity: 8, policy: reject}}\n"
      "  pipeline: serial\n"
      "  degrade_point_stride: 4\n"
      "  end_to_end_budget_ms: 75\n",
      "test.yaml");
  EXPECT_EQ(c.world, "mine");
  EXPECT_EQ(c.duration_s, 12.5);
  EXPECT_EQ(c.fc.bind, "0.0.0.0:0");
  EXPECT_EQ(c.fc.send, "10.0.0.2:14557");
  EXPECT_EQ(c.fc.sysid, 3);
  EXPECT_EQ(c.fc.setpoint_rate_hz, 25.0);
  EXPECT_EQ(c.planning.budget_ms, 40.0);
  EXPECT_EQ(c.planning.core, 1);
  EXPECT_EQ(c.planning.fifo_priority, 50);
  EXPECT_EQ(c.scans.capacity, 8u);
  EXPECT_EQ(c.scans.policy, rt::OverflowPolicy::Reject);
  EXPECT_EQ(c.end_to_end_budget_ms, 75.0);
  EXPECT_EQ(c.pipeline, "serial");
  EXPECT_EQ(c.graph.budget_ms, 90.0);
  EXPECT_EQ(c.degrade_point_stride, 4);
}

TEST(DaemonConfig, ErrorsNameTheKeyAndTheReason) {
  expectError("daemon: {bogus: 1}\n", "daemon.bogus", "unknown key");
  expectError("daemon:\n  ? [x]\n  : 1\n", "daemon", "keys must be plain names");
  expectError("daemon: {pipeline: threaded}\n", "daemon.pipeline", "unknown pipeline 'threaded'");
  expectError("daemon: {fc: {rate: 10}}\n", "daemon.fc.rate", "unknown key");
  expectError("daemon: {stages: {mapping: {core: 0}}}\n", "daemon.stages.mapping", "unknown key");
  expectError("daemon: {stages: {planning: {cores: 0}}}\n", "daemon.stages.planning.cores",
              "unknown key");
  expectError("daemon: {fc: {setpoint_rate_hz: 1}}\n", "daemon.fc.setpoint_rate_hz",
              "must be in [2, 1000], got 1");
  expectError("daemon: {fc: {setpoint_rate_hz: fast}}\n", "daemon.fc.setpoint_rate_hz",
              "expected a number, got 'fast'");
  expectError("daemon: {stages: {planning: {core: 1.5}}}\n", "daemon.stages.planning.core",
              "must be an integer");
  expectError("daemon: {stages: {fc_link: {fifo_priority: 100}}}\n",
              "daemon.stages.fc_link.fifo_priority", "must be in [0, 99]");
  expectError("daemon: {stages: {sensor: {budget_ms: 0}}}\n", "daemon.stages.sensor.budget_ms",
              "must be in");
  expectError("daemon: {rings: {scans: {policy: fifo}}}\n", "daemon.rings.scans.policy",
              "expected drop_oldest, keep_latest or reject, got 'fifo'");
  expectError("daemon: {rings: {scans: {capacity: 0}}}\n", "daemon.rings.scans.capacity",
              "must be in [1,");
  expectError("daemon: {rings: {plans: {policy: reject}}}\n", "daemon.rings.plans.policy",
              "newest plan");
  expectError("daemon: {fc: {send: '127.0.0.1'}}\n", "daemon.fc.send", "HOST:PORT");
  expectError("daemon: {fc: {send: '127.0.0.1:0'}}\n", "daemon.fc.send", "1..65535");
  expectError("daemon: {fc: {bind: '127.0.0.1:99999'}}\n", "daemon.fc.bind", "0..65535");
  expectError("daemon: {sensor: velodyne}\n", "daemon.sensor", "unknown sensor source 'velodyne'");
  expectError("daemon: {end_to_end_budget_ms: -5}\n", "daemon.end_to_end_budget_ms", "must be in");
  expectError("daemon: [1, 2]\n", "daemon", "must be a mapping");
  expectError("daemon: {fc: 3}\n", "daemon.fc", "must be a mapping");
  EXPECT_NE(errorOf("daemon: {fc: {bind: [}\n").find("test.yaml: line "), std::string::npos);
}

TEST(DaemonConfig, SensorRecordingAndOperatorKeys) {
  const DaemonConfig c = parseDaemonConfig(
      "daemon:\n  sensor: vlp16\n  sensor_input: {bind: '0.0.0.0:2368', point_stride: 2, "
      "mount_z: 0.1, mount_yaw_deg: 90, min_range_m: 0.3}\n  record_dir: /tmp/rec\n"
      "  wait_for_start: true\n  mission_time_budget_s: 600\n  battery_return_percent: 25\n"
      "  control_socket: /tmp/x.sock\n",
      "test.yaml");
  EXPECT_EQ(c.sensor, "vlp16");
  EXPECT_EQ(sensorBind(c), "0.0.0.0:2368");
  EXPECT_EQ(c.sensor_input.point_stride, 2);
  EXPECT_DOUBLE_EQ(c.sensor_input.mount_yaw_deg, 90.0);
  EXPECT_EQ(c.record_dir, "/tmp/rec");
  EXPECT_TRUE(c.wait_for_start);
  EXPECT_EQ(c.battery_return_percent, 25);
  EXPECT_EQ(c.control_socket, "/tmp/x.sock");
  DaemonConfig scan;
  scan.sensor = "scan";
  EXPECT_EQ(sensorBind(scan), "127.0.0.1:2369");  // each kind has its default port

  expectError("daemon: {sensor: replay}\n", "daemon.replay_dir", "needs the recording");
  expectError("daemon: {record_dir: /tmp/r}\n", "daemon.record_dir", "only a network sensor");
  expectError("daemon: {sensor: scan, sensor_input: {bind: 'nowhere'}}\n",
              "daemon.sensor_input.bind", "HOST:PORT");
  expectError("daemon: {sensor_input: {point_stride: 0}}\n", "daemon.sensor_input.point_stride",
              "must be in");
  expectError("daemon: {sensor: vlp16, sensor_input: {min_range_m: 5, max_range_m: 2}}\n",
              "daemon.sensor_input.min_range_m", "less than max_range_m");
  expectError("daemon: {replay_speed: 0}\n", "daemon.replay_speed", "must be in");
  expectError("daemon: {battery_return_percent: 101}\n", "daemon.battery_return_percent",
              "must be in");
  expectError("daemon: {wait_for_start: maybe}\n", "daemon.wait_for_start", "");
}

namespace fs = std::filesystem;

std::string writeTemp(const std::string& name, const std::string& text) {
  const fs::path p = fs::temp_directory_path() / (std::to_string(getpid()) + "-" + name);
  std::ofstream(p) << text;
  return p.string();
}

TEST(DaemonConfig, NucProfileLoads) {
  const DaemonFiles f = loadDaemonFiles(std::string(TOPEX_SOURCE_DIR) + "/config/nuc.yaml");
  EXPECT_EQ(f.daemon.planning.core, 1);
  EXPECT_GT(f.daemon.planning.fifo_priority, 0);
  EXPECT_EQ(f.daemon.sensor_stage.core, 0);
  EXPECT_EQ(f.daemon.fc_link.core, 0);
  EXPECT_GT(f.daemon.fc_link.fifo_priority, f.daemon.planning.fifo_priority);
  EXPECT_GE(f.daemon.fc.setpoint_rate_hz, 2.0);
  EXPECT_EQ(f.daemon.end_to_end_budget_ms, 100.0);
  EXPECT_EQ(f.daemon.pipeline, "staged");
  EXPECT_EQ(f.daemon.ingest.core, 0) << "the map's writer beside the sensor";
  EXPECT_EQ(f.daemon.graph.core, 1);
  EXPECT_GT(f.daemon.planning.fifo_priority, f.daemon.graph.fifo_priority)
      << "a long graph update must not delay the per-scan plan";
  EXPECT_EQ(f.core.explorer.map.resolution, defaultConfig().explorer.map.resolution);
}

TEST(DaemonConfig, CoreKeysBesideTheSectionAreReadAndChecked) {
  const std::string good = writeTemp("good.yaml",
                                     "map: {resolution: 0.3}\n"
                                     "daemon: {world: tunnel}\n");
  const DaemonFiles f = loadDaemonFiles(good);
  EXPECT_EQ(f.core.explorer.map.resolution, 0.3);
  EXPECT_EQ(f.daemon.world, "tunnel");

  const std::string bad = writeTemp("bad.yaml",
                                    "map: {resolutoin: 0.3}\n"
                                    "daemon: {world: tunnel}\n");
  try {
    loadDaemonFiles(bad);
    ADD_FAILURE() << "a misspelt core key passed";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("map.resolutoin: unknown key"), std::string::npos)
        << e.what();
    EXPECT_NE(std::string(e.what()).find(bad), std::string::npos) << e.what();
  }
  EXPECT_THROW(loadDaemonFiles("/nonexistent/topex.yaml"), ConfigError);
  fs::remove(good);
  fs::remove(bad);
}

}  // namespace
}  // namespace topex::daemon
