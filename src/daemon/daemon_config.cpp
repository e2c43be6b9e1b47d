#include "topex/daemon/daemon_config.hpp"

#include "topex/config/yaml_section.hpp"
#include "topex/fc/endpoint.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <set>
#include <sstream>

namespace topex::daemon {

namespace {

using Reader = YamlSection<DaemonConfigError>;

void readPolicy(Reader& r, const std::string& key, rt::OverflowPolicy& value) {
  std::string name = policyName(value);
  r.text(key, name);
  if (name == "drop_oldest") {
    value = rt::OverflowPolicy::DropOldest;
  } else if (name == "keep_latest") {
    value = rt::OverflowPolicy::KeepLatest;
  } else if (name == "reject") {
    value = rt::OverflowPolicy::Reject;
  } else {
    r.fail(r.join(key), "expected drop_oldest, keep_latest or reject, got '" + name + "'");
  }
}

void readStage(Reader r, StageSettings& s) {
  r.real("budget_ms", s.budget_ms, 0.01, 60000.0);
  r.integer("core", s.core, -1, 1023);
  r.integer("fifo_priority", s.fifo_priority, 0, 99);
  r.finish();
}

void readRing(Reader r, RingSettings& s) {
  r.size("capacity", s.capacity, 1, 1 << 20);
  readPolicy(r, "policy", s.policy);
  r.finish();
}

void readFc(Reader r, FcSettings& f) {
  r.text("bind", f.bind);
  r.text("send", f.send);
  r.integer("sysid", f.sysid, 1, 255);
  r.integer("compid", f.compid, 0, 255);
  r.integer("target_sysid", f.target_sysid, 1, 255);
  r.integer("target_compid", f.target_compid, 0, 255);
  r.real("setpoint_rate_hz", f.setpoint_rate_hz, 2.0, 1000.0);
  r.real("heartbeat_rate_hz", f.heartbeat_rate_hz, 0.1, 100.0);
  r.real("heartbeat_timeout_s", f.heartbeat_timeout_s, 0.1, 3600.0);
  r.real("setpoint_lookahead", f.setpoint_lookahead, 0.0, 100.0);
  r.real("poll_interval_ms", f.poll_interval_ms, 0.1, 100.0);
  r.real("status_period_s", f.status_period_s, 0.5, 3600.0);
  r.real("log_period_s", f.log_period_s, 0.1, 3600.0);
  r.text("signing_key", f.signing_key);
  r.integer("signing_link_id", f.signing_link_id, 0, 255);
  r.boolean("accept_unsigned", f.accept_unsigned);
  r.ignore("gcs_sysids");  // a list: readGcsSysids
  r.real("pose_timeout_s", f.pose_timeout_s, 0.01, 3600.0);
  r.real("max_pose_jump_m", f.max_pose_jump_m, 0.01, 1000.0);
  r.real("max_pose_speed_mps", f.max_pose_speed_mps, 0.0, 1000.0);
  r.finish();
}

void readSensorInput(Reader r, SensorInputSettings& s) {
  r.text("bind", s.bind);
  r.real("max_range_m", s.max_range_m, 1.0, 300.0);
  r.real("min_range_m", s.min_range_m, 0.0, 10.0);
  r.integer("point_stride", s.point_stride, 1, 64);
  r.real("mount_x", s.mount_x, -10.0, 10.0);
  r.real("mount_y", s.mount_y, -10.0, 10.0);
  r.real("mount_z", s.mount_z, -10.0, 10.0);
  r.real("mount_roll_deg", s.mount_roll_deg, -180.0, 180.0);
  r.real("mount_pitch_deg", s.mount_pitch_deg, -180.0, 180.0);
  r.real("mount_yaw_deg", s.mount_yaw_deg, -180.0, 180.0);
  r.real("pose_wait_s", s.pose_wait_s, 0.0, 5.0);
  r.real("max_pose_gap_s", s.max_pose_gap_s, 0.005, 5.0);
  r.real("scan_timeout_s", s.scan_timeout_s, 0.01, 60.0);
  r.real("poll_interval_ms", s.poll_interval_ms, 0.1, 100.0);
  r.real("log_period_s", s.log_period_s, 0.1, 3600.0);
  r.finish();
}

// daemon.fc.gcs_sysids, a list the section reader has no accessor for: [255] or [255, 250].
void readGcsSysids(const YAML::Node& fc, const std::string& origin, FcSettings& f) {
  if (!fc || !fc.IsMap() || !fc["gcs_sysids"]) return;
  const YAML::Node list = fc["gcs_sysids"];
  auto fail = [&](const std::string& why) {
    throw DaemonConfigError(origin + ": daemon.fc.gcs_sysids: " + why);
  };
  if (list.IsNull()) {
    f.gcs_sysids.clear();
    return;
  }
  if (!list.IsSequence()) fail("expected a list of system ids, e.g. [255]");
  f.gcs_sysids.clear();
  for (const YAML::Node& item : list) {
    double x = -1.0;
    if (item.IsScalar()) {
      try {
        x = item.as<double>();
      } catch (const YAML::Exception&) {
        fail("expected system ids, got '" + item.as<std::string>() + "'");
      }
    }
    if (!(x >= 1.0 && x <= 255.0) || x != std::floor(x)) {
      fail("each entry must be a system id in [1, 255]");
    }
    f.gcs_sysids.push_back(static_cast<int>(x));
  }
}

void readDaemon(Reader r, DaemonConfig& c) {
  r.text("sensor", c.sensor);
  r.text("pipeline", c.pipeline);
  r.text("world", c.world);
  r.real("duration", c.duration_s, 0.0, 1e9);
  r.text("stats", c.stats_path);
  readFc(r.sub("fc"), c.fc);
  readSensorInput(r.sub("sensor_input"), c.sensor_input);
  r.text("record_dir", c.record_dir);
  r.real("record_max_file_mb", c.record_max_file_mb, 0.01, 1e6);
  r.integer("record_max_files", c.record_max_files, 1, 100000);
  r.text("replay_dir", c.replay_dir);
  r.text("state_dir", c.state_dir);
  r.real("checkpoint_period_s", c.checkpoint_period_s, 0.1, 3600.0);
  r.boolean("wait_for_start", c.wait_for_start);
  r.real("mission_time_budget_s", c.mission_time_budget_s, 0.0, 1e7);
  r.integer("battery_return_percent", c.battery_return_percent, 0, 100);
  r.boolean("home_when_complete", c.home_when_complete);
  r.real("home_reached_distance", c.home_reached_distance, 0.05, 100.0);
  r.text("control_socket", c.control_socket);
  r.text("control_group", c.control_group);
  r.real("status_summary_period_s", c.status_summary_period_s, 0.0, 3600.0);
  r.real("replay_speed", c.replay_speed, 0.01, 100.0);
  {
    Reader s = r.sub("stages");
    readStage(s.sub("sensor"), c.sensor_stage);
    readStage(s.sub("ingest"), c.ingest);
    readStage(s.sub("polyhedron"), c.polyhedron);
    readStage(s.sub("der"), c.der);
    readStage(s.sub("graph"), c.graph);
    readStage(s.sub("planning"), c.planning);
    readStage(s.sub("fc_link"), c.fc_link);
    s.finish();
  }
  r.real("end_to_end_budget_ms", c.end_to_end_budget_ms, 0.01, 60000.0);
  {
    Reader s = r.sub("rings");
    readRing(s.sub("scans"), c.scans);
    readRing(s.sub("plans"), c.plans);
    s.finish();
  }
  r.real("shed_age_ms", c.shed_age_ms, 0.0, 60000.0);
  r.integer("degrade_point_stride", c.degrade_point_stride, 1, 64);
  r.integer("degrade_rays", c.degrade_rays, 8, 100000);
  r.real("report_period_s", c.report_period_s, 0.1, 3600.0);
  r.finish();
}

YAML::Node loadYaml(const std::string& yaml_text, const std::string& origin) {
  try {
    return YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw DaemonConfigError(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
}

DaemonConfig fromRoot(const YAML::Node& root, const std::string& origin) {
  DaemonConfig c;
  if (root && root.IsMap() && root["daemon"]) {
    readDaemon(Reader(root["daemon"], "daemon", origin), c);
    readGcsSysids(root["daemon"]["fc"], origin, c.fc);
  }
  validate(c, origin);
  return c;
}

}  // namespace

std::string sensorBind(const DaemonConfig& c) {
  if (!c.sensor_input.bind.empty()) return c.sensor_input.bind;
  return c.sensor == "scan" ? "127.0.0.1:2369" : "127.0.0.1:2368";
}

const char* policyName(rt::OverflowPolicy policy) noexcept {
  switch (policy) {
    case rt::OverflowPolicy::DropOldest: return "drop_oldest";
    case rt::OverflowPolicy::KeepLatest: return "keep_latest";
    case rt::OverflowPolicy::Reject: return "reject";
  }
  return "?";
}

void validate(const DaemonConfig& c, const std::string& origin) {
  auto fail = [&](const std::string& key, const std::string& why) {
    throw DaemonConfigError(origin + ": " + key + ": " + why);
  };
  if (c.sensor != "sim" && c.sensor != "vlp16" && c.sensor != "scan" && c.sensor != "replay") {
    fail("daemon.sensor",
         "unknown sensor source '" + c.sensor + "' (available: sim, vlp16, scan, replay)");
  }
  if (c.sensor == "replay" && c.replay_dir.empty()) {
    fail("daemon.replay_dir", "sensor replay needs the recording to play (--replay DIR)");
  }
  if (!c.record_dir.empty() && c.sensor != "vlp16" && c.sensor != "scan") {
    fail("daemon.record_dir", "only a network sensor (vlp16, scan) can be recorded, not '" + c.sensor + "'");
  }
  if (!std::isfinite(c.replay_speed) || c.replay_speed <= 0.0) {
    fail("daemon.replay_speed", "must be a positive factor");
  }
  if (c.sensor == "vlp16" || c.sensor == "scan") {
    try {
      fc::parseEndpoint(sensorBind(c), /*allow_port_zero=*/true);
    } catch (const fc::EndpointError& e) {
      fail("daemon.sensor_input.bind", e.what());
    }
    if (c.sensor_input.min_range_m >= c.sensor_input.max_range_m) {
      fail("daemon.sensor_input.min_range_m", "must be less than max_range_m");
    }
  }
  if (c.world.empty()) fail("daemon.world", "must name a world");
  if (c.pipeline != "staged" && c.pipeline != "serial") {
    fail("daemon.pipeline", "unknown pipeline '" + c.pipeline + "' (available: staged, serial)");
  }
  if (!std::isfinite(c.duration_s) || c.duration_s < 0.0) {
    fail("daemon.duration", "must be a non-negative number of seconds");
  }
  try {
    fc::parseEndpoint(c.fc.bind, /*allow_port_zero=*/true);
  } catch (const fc::EndpointError& e) {
    fail("daemon.fc.bind", e.what());
  }
  try {
    fc::parseEndpoint(c.fc.send);
  } catch (const fc::EndpointError& e) {
    fail("daemon.fc.send", e.what());
  }
  if (c.plans.policy == rt::OverflowPolicy::Reject) {
    // A rejected plan would leave the link flying an older goal than the planner chose.
    fail("daemon.rings.plans.policy", "must be keep_latest or drop_oldest: the newest plan must get through");
  }
}

DaemonConfig parseDaemonConfig(const std::string& yaml_text, const std::string& origin) {
  return fromRoot(loadYaml(yaml_text, origin), origin);
}

DaemonFiles loadDaemonFiles(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::stringstream text;
  text << in.rdbuf();
  YAML::Node root = loadYaml(text.str(), path);
  DaemonFiles files;
  files.daemon = fromRoot(root, path);
  // The shared loader rejects keys it does not know, `daemon` among them: hand it the file
  // without that key. Its messages name keys, not lines, so re-emitting loses nothing.
  if (root && root.IsMap() && root["daemon"]) {
    YAML::Node core = YAML::Clone(root);
    core.remove("daemon");
    YAML::Emitter out;
    out << core;
    files.core = parseConfig(core.size() == 0 ? std::string() : std::string(out.c_str()), path);
  } else {
    files.core = parseConfig(text.str(), path);
  }
  return files;
}

}  // namespace topex::daemon
