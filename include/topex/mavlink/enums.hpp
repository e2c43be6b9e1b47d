#pragma once
// The few MAVLink enum values topex uses, named as in the XML.

#include <cstdint>

namespace topex::mavlink {

// MAV_TYPE
inline constexpr std::uint8_t kMavTypeQuadrotor = 2;
inline constexpr std::uint8_t kMavTypeOnboardController = 18;
// MAV_AUTOPILOT
inline constexpr std::uint8_t kMavAutopilotPx4 = 12;
inline constexpr std::uint8_t kMavAutopilotInvalid = 8;  // "not a flight controller"
// MAV_STATE
inline constexpr std::uint8_t kMavStateStandby = 3;
inline constexpr std::uint8_t kMavStateActive = 4;
// MAV_COMPONENT
inline constexpr std::uint8_t kMavCompIdAutopilot1 = 1;
inline constexpr std::uint8_t kMavCompIdOnboardComputer = 191;
// MAV_FRAME
inline constexpr std::uint8_t kMavFrameLocalNed = 1;
inline constexpr std::uint8_t kMavFrameBodyFrd = 12;
inline constexpr std::uint8_t kMavFrameLocalFrd = 20;
inline constexpr std::uint8_t kMavFrameLocalFlu = 21;
// POSITION_TARGET_TYPEMASK: a set bit means "ignore this field".
inline constexpr std::uint16_t kTypeMaskPositionOnly = 0x0DF8;
inline constexpr std::uint16_t kTypeMaskPositionYaw = 0x09F8;
inline constexpr std::uint16_t kTypeMaskPositionYawRate = 0x05F8;
inline constexpr std::uint16_t kTypeMaskVelocityOnly = 0x0DC7;
// MAV_SEVERITY
inline constexpr std::uint8_t kSeverityEmergency = 0;
inline constexpr std::uint8_t kSeverityAlert = 1;
inline constexpr std::uint8_t kSeverityCritical = 2;
inline constexpr std::uint8_t kSeverityError = 3;
inline constexpr std::uint8_t kSeverityWarning = 4;
inline constexpr std::uint8_t kSeverityNotice = 5;
inline constexpr std::uint8_t kSeverityInfo = 6;
inline constexpr std::uint8_t kSeverityDebug = 7;
// MAV_CMD, MAV_RESULT
inline constexpr std::uint16_t kMavCmdDoSetMode = 176;
inline constexpr std::uint16_t kMavCmdComponentArmDisarm = 400;
inline constexpr std::uint8_t kMavResultAccepted = 0;

}  // namespace topex::mavlink
