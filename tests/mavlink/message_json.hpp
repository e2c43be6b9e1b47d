#pragma once
// Each message's fields as JSON, in the node peer's conventions (XML field names; 64-bit
// integers as decimal strings; non-finite floats as "NaN"/"Infinity"/"-Infinity"), so a field
// set from our codec and one from node-mavlink compare with a plain ==.

#include "topex/mavlink/messages.hpp"

#include <nlohmann/json.hpp>

#include <cmath>
#include <string>

namespace topex::mavlink::test {

inline nlohmann::json jf(float v) {
  if (std::isnan(v)) return "NaN";
  if (std::isinf(v)) return v > 0 ? "Infinity" : "-Infinity";
  return static_cast<double>(v);  // exact, as node's readFloatLE gives it
}

template <std::size_t N>
nlohmann::json jf(const std::array<float, N>& a) {
  nlohmann::json out = nlohmann::json::array();
  for (float v : a) out.push_back(jf(v));
  return out;
}

inline nlohmann::json fieldsOf(const Heartbeat& m) {
  return {{"custom_mode", m.custom_mode}, {"type", m.type},
          {"autopilot", m.autopilot},     {"base_mode", m.base_mode},
          {"system_status", m.system_status}, {"mavlink_version", m.mavlink_version}};
}

inline nlohmann::json fieldsOf(const SysStatus& m) {
  return {{"onboard_control_sensors_present", m.onboard_control_sensors_present},
          {"onboard_control_sensors_enabled", m.onboard_control_sensors_enabled},
          {"onboard_control_sensors_health", m.onboard_control_sensors_health},
          {"load", m.load},
          {"voltage_battery", m.voltage_battery},
          {"current_battery", m.current_battery},
          {"drop_rate_comm", m.drop_rate_comm},
          {"errors_comm", m.errors_comm},
          {"errors_count1", m.errors_count1},
          {"errors_count2", m.errors_count2},
          {"errors_count3", m.errors_count3},
          {"errors_count4", m.errors_count4},
          {"battery_remaining", m.battery_remaining},
          {"onboard_control_sensors_present_extended", m.onboard_control_sensors_present_extended},
          {"onboard_control_sensors_enabled_extended", m.onboard_control_sensors_enabled_extended},
          {"onboard_control_sensors_health_extended", m.onboard_control_sensors_health_extended}};
}

inline nlohmann::json fieldsOf(const Attitude& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"roll", jf(m.roll)},
          {"pitch", jf(m.pitch)},           {"yaw", jf(m.yaw)},
          {"rollspeed", jf(m.rollspeed)},   {"pitchspeed", jf(m.pitchspeed)},
          {"yawspeed", jf(m.yawspeed)}};
}

inline nlohmann::json fieldsOf(const LocalPositionNed& m) {
  return {{"time_boot_ms", m.time_boot_ms}, {"x", jf(m.x)},   {"y", jf(m.y)},  {"z", jf(m.z)},
          {"vx", jf(m.vx)},                 {"vy", jf(m.vy)}, {"vz", jf(m.vz)}};
}

inline nlohmann::json fieldsOf(const CommandLong& m) {
  return {{"param1", jf(m.param1)},
          {"param2", jf(m.param2)},
          {"param3", jf(m.param3)},
          {"param4", jf(m.param4)},
          {"param5", jf(m.param5)},
          {"param6", jf(m.param6)},
          {"param7", jf(m.param7)},
          {"command", m.command},
          {"target_system", m.target_system},
          {"target_component", m.target_component},
          {"confirmation", m.confirmation}};
}

inline nlohmann::json fieldsOf(const CommandAck& m) {
  return {{"command", m.command},
          {"result", m.result},
          {"progress", m.progress},
          {"result_param2", m.result_param2},
          {"target_system", m.target_system},
          {"target_component", m.target_component}};
}

inline nlohmann::json fieldsOf(const SetPositionTargetLocalNed& m) {
  return {{"time_boot_ms", m.time_boot_ms},
          {"x", jf(m.x)},
          {"y", jf(m.y)},
          {"z", jf(m.z)},
          {"vx", jf(m.vx)},
          {"vy", jf(m.vy)},
          {"vz", jf(m.vz)},
          {"afx", jf(m.afx)},
          {"afy", jf(m.afy)},
          {"afz", jf(m.afz)},
          {"yaw", jf(m.yaw)},
          {"yaw_rate", jf(m.yaw_rate)},
          {"type_mask", m.type_mask},
          {"target_system", m.target_system},
          {"target_component", m.target_component},
          {"coordinate_frame", m.coordinate_frame}};
}

inline nlohmann::json fieldsOf(const StatusText& m) {
  return {{"severity", m.severity},
          {"text", std::string(m.textView())},
          {"id", m.id},
          {"chunk_seq", m.chunk_seq}};
}

inline nlohmann::json fieldsOf(const Odometry& m) {
  return {{"time_usec", std::to_string(m.time_usec)},
          {"x", jf(m.x)},
          {"y", jf(m.y)},
          {"z", jf(m.z)},
          {"q", jf(m.q)},
          {"vx", jf(m.vx)},
          {"vy", jf(m.vy)},
          {"vz", jf(m.vz)},
          {"rollspeed", jf(m.rollspeed)},
          {"pitchspeed", jf(m.pitchspeed)},
          {"yawspeed", jf(m.yawspeed)},
          {"pose_covariance", jf(m.pose_covariance)},
          {"velocity_covariance", jf(m.velocity_covariance)},
          {"frame_id", m.frame_id},
          {"child_frame_id", m.child_frame_id},
          {"reset_counter", m.reset_counter},
          {"estimator_type", m.estimator_type},
          {"quality", m.quality}};
}

}  // namespace topex::mavlink::test
