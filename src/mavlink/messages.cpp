#include "topex/mavlink/messages.hpp"

#include "topex/mavlink/byte_io.hpp"

#include <algorithm>
#include <cstring>

// Offsets are the wire layout from the message definitions (see mavlink-notes.md §5); the
// static_asserts at the end of each pack pin the last field against the payload length.

namespace topex::mavlink {

void Heartbeat::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, custom_mode);
  putLe(d, 4, type);
  putLe(d, 5, autopilot);
  putLe(d, 6, base_mode);
  putLe(d, 7, system_status);
  putLe(d, 8, mavlink_version);
}

Heartbeat Heartbeat::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  Heartbeat m;
  m.custom_mode = getLe<std::uint32_t>(s, 0);
  m.type = getLe<std::uint8_t>(s, 4);
  m.autopilot = getLe<std::uint8_t>(s, 5);
  m.base_mode = getLe<std::uint8_t>(s, 6);
  m.system_status = getLe<std::uint8_t>(s, 7);
  m.mavlink_version = getLe<std::uint8_t>(s, 8);
  return m;
}

void SysStatus::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, onboard_control_sensors_present);
  putLe(d, 4, onboard_control_sensors_enabled);
  putLe(d, 8, onboard_control_sensors_health);
  putLe(d, 12, load);
  putLe(d, 14, voltage_battery);
  putLe(d, 16, current_battery);
  putLe(d, 18, drop_rate_comm);
  putLe(d, 20, errors_comm);
  putLe(d, 22, errors_count1);
  putLe(d, 24, errors_count2);
  putLe(d, 26, errors_count3);
  putLe(d, 28, errors_count4);
  putLe(d, 30, battery_remaining);
  putLe(d, 31, onboard_control_sensors_present_extended);
  putLe(d, 35, onboard_control_sensors_enabled_extended);
  putLe(d, 39, onboard_control_sensors_health_extended);
  static_assert(39 + 4 == kPayloadLen);
}

SysStatus SysStatus::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  SysStatus m;
  m.onboard_control_sensors_present = getLe<std::uint32_t>(s, 0);
  m.onboard_control_sensors_enabled = getLe<std::uint32_t>(s, 4);
  m.onboard_control_sensors_health = getLe<std::uint32_t>(s, 8);
  m.load = getLe<std::uint16_t>(s, 12);
  m.voltage_battery = getLe<std::uint16_t>(s, 14);
  m.current_battery = getLe<std::int16_t>(s, 16);
  m.drop_rate_comm = getLe<std::uint16_t>(s, 18);
  m.errors_comm = getLe<std::uint16_t>(s, 20);
  m.errors_count1 = getLe<std::uint16_t>(s, 22);
  m.errors_count2 = getLe<std::uint16_t>(s, 24);
  m.errors_count3 = getLe<std::uint16_t>(s, 26);
  m.errors_count4 = getLe<std::uint16_t>(s, 28);
  m.battery_remaining = getLe<std::int8_t>(s, 30);
  m.onboard_control_sensors_present_extended = getLe<std::uint32_t>(s, 31);
  m.onboard_control_sensors_enabled_extended = getLe<std::uint32_t>(s, 35);
  m.onboard_control_sensors_health_extended = getLe<std::uint32_t>(s, 39);
  return m;
}

void Attitude::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, time_boot_ms);
  putLe(d, 4, roll);
  putLe(d, 8, pitch);
  putLe(d, 12, yaw);
  putLe(d, 16, rollspeed);
  putLe(d, 20, pitchspeed);
  putLe(d, 24, yawspeed);
  static_assert(24 + 4 == kPayloadLen);
}

Attitude Attitude::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  Attitude m;
  m.time_boot_ms = getLe<std::uint32_t>(s, 0);
  m.roll = getLe<float>(s, 4);
  m.pitch = getLe<float>(s, 8);
  m.yaw = getLe<float>(s, 12);
  m.rollspeed = getLe<float>(s, 16);
  m.pitchspeed = getLe<float>(s, 20);
  m.yawspeed = getLe<float>(s, 24);
  return m;
}

void LocalPositionNed::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, time_boot_ms);
  putLe(d, 4, x);
  putLe(d, 8, y);
  putLe(d, 12, z);
  putLe(d, 16, vx);
  putLe(d, 20, vy);
  putLe(d, 24, vz);
  static_assert(24 + 4 == kPayloadLen);
}

LocalPositionNed LocalPositionNed::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  LocalPositionNed m;
  m.time_boot_ms = getLe<std::uint32_t>(s, 0);
  m.x = getLe<float>(s, 4);
  m.y = getLe<float>(s, 8);
  m.z = getLe<float>(s, 12);
  m.vx = getLe<float>(s, 16);
  m.vy = getLe<float>(s, 20);
  m.vz = getLe<float>(s, 24);
  return m;
}

void CommandLong::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, param1);
  putLe(d, 4, param2);
  putLe(d, 8, param3);
  putLe(d, 12, param4);
  putLe(d, 16, param5);
  putLe(d, 20, param6);
  putLe(d, 24, param7);
  putLe(d, 28, command);
  putLe(d, 30, target_system);
  putLe(d, 31, target_component);
  putLe(d, 32, confirmation);
  static_assert(32 + 1 == kPayloadLen);
}

CommandLong CommandLong::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  CommandLong m;
  m.param1 = getLe<float>(s, 0);
  m.param2 = getLe<float>(s, 4);
  m.param3 = getLe<float>(s, 8);
  m.param4 = getLe<float>(s, 12);
  m.param5 = getLe<float>(s, 16);
  m.param6 = getLe<float>(s, 20);
  m.param7 = getLe<float>(s, 24);
  m.command = getLe<std::uint16_t>(s, 28);
  m.target_system = getLe<std::uint8_t>(s, 30);
  m.target_component = getLe<std::uint8_t>(s, 31);
  m.confirmation = getLe<std::uint8_t>(s, 32);
  return m;
}

void CommandAck::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, command);
  putLe(d, 2, result);
  putLe(d, 3, progress);
  putLe(d, 4, result_param2);
  putLe(d, 8, target_system);
  putLe(d, 9, target_component);
  static_assert(9 + 1 == kPayloadLen);
}

CommandAck CommandAck::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  CommandAck m;
  m.command = getLe<std::uint16_t>(s, 0);
  m.result = getLe<std::uint8_t>(s, 2);
  m.progress = getLe<std::uint8_t>(s, 3);
  m.result_param2 = getLe<std::int32_t>(s, 4);
  m.target_system = getLe<std::uint8_t>(s, 8);
  m.target_component = getLe<std::uint8_t>(s, 9);
  return m;
}

void SetPositionTargetLocalNed::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, time_boot_ms);
  putLe(d, 4, x);
  putLe(d, 8, y);
  putLe(d, 12, z);
  putLe(d, 16, vx);
  putLe(d, 20, vy);
  putLe(d, 24, vz);
  putLe(d, 28, afx);
  putLe(d, 32, afy);
  putLe(d, 36, afz);
  putLe(d, 40, yaw);
  putLe(d, 44, yaw_rate);
  putLe(d, 48, type_mask);
  putLe(d, 50, target_system);
  putLe(d, 51, target_component);
  putLe(d, 52, coordinate_frame);
  static_assert(52 + 1 == kPayloadLen);
}

SetPositionTargetLocalNed SetPositionTargetLocalNed::unpack(
    std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  SetPositionTargetLocalNed m;
  m.time_boot_ms = getLe<std::uint32_t>(s, 0);
  m.x = getLe<float>(s, 4);
  m.y = getLe<float>(s, 8);
  m.z = getLe<float>(s, 12);
  m.vx = getLe<float>(s, 16);
  m.vy = getLe<float>(s, 20);
  m.vz = getLe<float>(s, 24);
  m.afx = getLe<float>(s, 28);
  m.afy = getLe<float>(s, 32);
  m.afz = getLe<float>(s, 36);
  m.yaw = getLe<float>(s, 40);
  m.yaw_rate = getLe<float>(s, 44);
  m.type_mask = getLe<std::uint16_t>(s, 48);
  m.target_system = getLe<std::uint8_t>(s, 50);
  m.target_component = getLe<std::uint8_t>(s, 51);
  m.coordinate_frame = getLe<std::uint8_t>(s, 52);
  return m;
}

void StatusText::setText(std::string_view s) noexcept {
  text.fill('\0');
  std::copy_n(s.begin(), std::min(s.size(), kTextLen), text.begin());
}

std::string_view StatusText::textView() const noexcept {
  const auto end = std::find(text.begin(), text.end(), '\0');
  return std::string_view(text.data(), static_cast<std::size_t>(end - text.begin()));
}

void StatusText::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, severity);
  std::memcpy(d + 1, text.data(), kTextLen);
  putLe(d, 51, id);
  putLe(d, 53, chunk_seq);
  static_assert(53 + 1 == kPayloadLen);
}

StatusText StatusText::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  StatusText m;
  m.severity = getLe<std::uint8_t>(s, 0);
  std::memcpy(m.text.data(), s + 1, kTextLen);
  m.id = getLe<std::uint16_t>(s, 51);
  m.chunk_seq = getLe<std::uint8_t>(s, 53);
  return m;
}

void Odometry::pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept {
  std::uint8_t* d = p.data();
  putLe(d, 0, time_usec);
  putLe(d, 8, x);
  putLe(d, 12, y);
  putLe(d, 16, z);
  for (std::size_t i = 0; i < q.size(); ++i) putLe(d, 20 + 4 * i, q[i]);
  putLe(d, 36, vx);
  putLe(d, 40, vy);
  putLe(d, 44, vz);
  putLe(d, 48, rollspeed);
  putLe(d, 52, pitchspeed);
  putLe(d, 56, yawspeed);
  for (std::size_t i = 0; i < pose_covariance.size(); ++i) putLe(d, 60 + 4 * i, pose_covariance[i]);
  for (std::size_t i = 0; i < velocity_covariance.size(); ++i) {
    putLe(d, 144 + 4 * i, velocity_covariance[i]);
  }
  putLe(d, 228, frame_id);
  putLe(d, 229, child_frame_id);
  putLe(d, 230, reset_counter);
  putLe(d, 231, estimator_type);
  putLe(d, 232, quality);
  static_assert(232 + 1 == kPayloadLen);
}

Odometry Odometry::unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept {
  const std::uint8_t* s = p.data();
  Odometry m;
  m.time_usec = getLe<std::uint64_t>(s, 0);
  m.x = getLe<float>(s, 8);
  m.y = getLe<float>(s, 12);
  m.z = getLe<float>(s, 16);
  for (std::size_t i = 0; i < m.q.size(); ++i) m.q[i] = getLe<float>(s, 20 + 4 * i);
  m.vx = getLe<float>(s, 36);
  m.vy = getLe<float>(s, 40);
  m.vz = getLe<float>(s, 44);
  m.rollspeed = getLe<float>(s, 48);
  m.pitchspeed = getLe<float>(s, 52);
  m.yawspeed = getLe<float>(s, 56);
  for (std::size_t i = 0; i < m.pose_covariance.size(); ++i) {
    m.pose_covariance[i] = getLe<float>(s, 60 + 4 * i);
  }
  for (std::size_t i = 0; i < m.velocity_covariance.size(); ++i) {
    m.velocity_covariance[i] = getLe<float>(s, 144 + 4 * i);
  }
  m.frame_id = getLe<std::uint8_t>(s, 228);
  m.child_frame_id = getLe<std::uint8_t>(s, 229);
  m.reset_counter = getLe<std::uint8_t>(s, 230);
  m.estimator_type = getLe<std::uint8_t>(s, 231);
  m.quality = getLe<std::int8_t>(s, 232);
  return m;
}

}  // namespace topex::mavlink
