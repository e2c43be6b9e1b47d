#pragma once
// The MAVLink 2 messages topex sends and reads, as plain structs with pack/unpack over their
// full payload (extensions included). Field names are the XML's; wire order is the XML's
// non-extension fields stably sorted by element size, then the extensions unsorted.

#include <array>
#include <cstdint>
#include <span>
#include <string_view>

namespace topex::mavlink {

// Every message type below provides: kMsgId, kCrcExtra, kPayloadLen (full, with extensions),
// kName, pack(full-length span), unpack(full-length zero-filled span) and a field-wise ==
// (so a message holding a NaN never compares equal, not even to itself).

// HEARTBEAT (0): who is on the link and in what state.
struct Heartbeat {
  static constexpr std::uint32_t kMsgId = 0;
  static constexpr std::uint8_t kCrcExtra = 50;
  static constexpr std::size_t kPayloadLen = 9;
  static constexpr const char* kName = "HEARTBEAT";

  std::uint32_t custom_mode = 0;
  std::uint8_t type = 0;
  std::uint8_t autopilot = 0;
  std::uint8_t base_mode = 0;
  std::uint8_t system_status = 0;
  std::uint8_t mavlink_version = 3;

  bool operator==(const Heartbeat&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static Heartbeat unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// SYS_STATUS (1): the autopilot's sensor health and battery.
struct SysStatus {
  static constexpr std::uint32_t kMsgId = 1;
  static constexpr std::uint8_t kCrcExtra = 124;
  static constexpr std::size_t kPayloadLen = 43;  // 31 without extensions
  static constexpr const char* kName = "SYS_STATUS";

  std::uint32_t onboard_control_sensors_present = 0;
  std::uint32_t onboard_control_sensors_enabled = 0;
  std::uint32_t onboard_control_sensors_health = 0;
  std::uint16_t load = 0;             // d%
  std::uint16_t voltage_battery = 0;  // mV
  std::int16_t current_battery = 0;   // cA, -1 = unknown
  std::uint16_t drop_rate_comm = 0;
  std::uint16_t errors_comm = 0;
  std::uint16_t errors_count1 = 0;
  std::uint16_t errors_count2 = 0;
  std::uint16_t errors_count3 = 0;
  std::uint16_t errors_count4 = 0;
  std::int8_t battery_remaining = 0;  // %, -1 = unknown
  // extensions
  std::uint32_t onboard_control_sensors_present_extended = 0;
  std::uint32_t onboard_control_sensors_enabled_extended = 0;
  std::uint32_t onboard_control_sensors_health_extended = 0;

  bool operator==(const SysStatus&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static SysStatus unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// ATTITUDE (30): roll, pitch, yaw in the autopilot's NED convention (rad).
struct Attitude {
  static constexpr std::uint32_t kMsgId = 30;
  static constexpr std::uint8_t kCrcExtra = 39;
  static constexpr std::size_t kPayloadLen = 28;
  static constexpr const char* kName = "ATTITUDE";

  std::uint32_t time_boot_ms = 0;
  float roll = 0, pitch = 0, yaw = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;

  bool operator==(const Attitude&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static Attitude unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// LOCAL_POSITION_NED (32): position and velocity in the local NED frame (m, m/s).
struct LocalPositionNed {
  static constexpr std::uint32_t kMsgId = 32;
  static constexpr std::uint8_t kCrcExtra = 185;
  static constexpr std::size_t kPayloadLen = 28;
  static constexpr const char* kName = "LOCAL_POSITION_NED";

  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;
  float vx = 0, vy = 0, vz = 0;

  bool operator==(const LocalPositionNed&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static LocalPositionNed unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// COMMAND_LONG (76): a command with seven float parameters (operator start/pause/... later).
struct CommandLong {
  static constexpr std::uint32_t kMsgId = 76;
  static constexpr std::uint8_t kCrcExtra = 152;
  static constexpr std::size_t kPayloadLen = 33;
  static constexpr const char* kName = "COMMAND_LONG";

  float param1 = 0, param2 = 0, param3 = 0, param4 = 0, param5 = 0, param6 = 0, param7 = 0;
  std::uint16_t command = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t confirmation = 0;

  bool operator==(const CommandLong&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static CommandLong unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// COMMAND_ACK (77): the answer to a command.
struct CommandAck {
  static constexpr std::uint32_t kMsgId = 77;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::size_t kPayloadLen = 10;  // 3 without extensions
  static constexpr const char* kName = "COMMAND_ACK";

  std::uint16_t command = 0;
  std::uint8_t result = 0;
  // extensions, in XML order (not sorted)
  std::uint8_t progress = 0;
  std::int32_t result_param2 = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;

  bool operator==(const CommandAck&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static CommandAck unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// SET_POSITION_TARGET_LOCAL_NED (84): the offboard setpoint; type_mask bits say what to ignore.
struct SetPositionTargetLocalNed {
  static constexpr std::uint32_t kMsgId = 84;
  static constexpr std::uint8_t kCrcExtra = 143;
  static constexpr std::size_t kPayloadLen = 53;
  static constexpr const char* kName = "SET_POSITION_TARGET_LOCAL_NED";

  std::uint32_t time_boot_ms = 0;
  float x = 0, y = 0, z = 0;
  float vx = 0, vy = 0, vz = 0;
  float afx = 0, afy = 0, afz = 0;
  float yaw = 0, yaw_rate = 0;
  std::uint16_t type_mask = 0;
  std::uint8_t target_system = 0;
  std::uint8_t target_component = 0;
  std::uint8_t coordinate_frame = 0;

  bool operator==(const SetPositionTargetLocalNed&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static SetPositionTargetLocalNed unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// STATUSTEXT (253): a human-readable event line; text is NUL-padded, not NUL-terminated at 50.
struct StatusText {
  static constexpr std::uint32_t kMsgId = 253;
  static constexpr std::uint8_t kCrcExtra = 83;
  static constexpr std::size_t kPayloadLen = 54;  // 51 without extensions
  static constexpr const char* kName = "STATUSTEXT";
  static constexpr std::size_t kTextLen = 50;

  std::uint8_t severity = 0;
  std::array<char, kTextLen> text{};
  // extensions
  std::uint16_t id = 0;
  std::uint8_t chunk_seq = 0;

  // Copies at most 50 characters and zero-pads the rest.
  void setText(std::string_view s) noexcept;
  // The text up to the first NUL, at most 50 characters.
  std::string_view textView() const noexcept;

  bool operator==(const StatusText&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static StatusText unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

// ODOMETRY (331): pose, orientation quaternion (w, x, y, z) and twist, with covariances.
struct Odometry {
  static constexpr std::uint32_t kMsgId = 331;
  static constexpr std::uint8_t kCrcExtra = 91;
  static constexpr std::size_t kPayloadLen = 233;  // 230 without extensions
  static constexpr const char* kName = "ODOMETRY";

  std::uint64_t time_usec = 0;
  float x = 0, y = 0, z = 0;
  std::array<float, 4> q{};  // w, x, y, z
  float vx = 0, vy = 0, vz = 0;
  float rollspeed = 0, pitchspeed = 0, yawspeed = 0;
  std::array<float, 21> pose_covariance{};      // [0] = NaN: unknown
  std::array<float, 21> velocity_covariance{};  // [0] = NaN: unknown
  std::uint8_t frame_id = 0;
  std::uint8_t child_frame_id = 0;
  // extensions
  std::uint8_t reset_counter = 0;
  std::uint8_t estimator_type = 0;
  std::int8_t quality = 0;

  bool operator==(const Odometry&) const = default;
  void pack(std::span<std::uint8_t, kPayloadLen> p) const noexcept;
  static Odometry unpack(std::span<const std::uint8_t, kPayloadLen> p) noexcept;
};

}  // namespace topex::mavlink
