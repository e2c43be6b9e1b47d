#pragma once
// The autopilot's side of the MAVLink link, as the simulator plays it: announces itself with
// HEARTBEAT, reports the vehicle pose in ODOMETRY, and takes SET_POSITION_TARGET_LOCAL_NED from
// the companion computer as an offboard position controller would. ENU in, NED on the wire.

#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/sender.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <optional>
#include <span>

namespace topex::hil {

struct AutopilotEmulatorParams {
  std::uint8_t sysid = 1;              // the vehicle
  std::uint8_t compid = 1;             // MAV_COMP_ID_AUTOPILOT1
  std::uint8_t companion_sysid = 1;    // setpoints count only from this component
  std::uint8_t companion_compid = 191;
  double heartbeat_rate_hz = 1.0;
  double pose_rate_hz = 50.0;          // ODOMETRY
  // Offboard control is lost when setpoints stop for this long (PX4's COM_OF_LOSS_T is 1 s):
  // the vehicle then holds where it is.
  double setpoint_timeout_s = 1.0;
};

// Where the companion computer wants the vehicle, in ENU.
struct PositionTarget {
  Eigen::Vector3d position = Eigen::Vector3d::Zero();
  std::optional<double> yaw;  // rad, ENU; absent when the type mask ignores it
  double received_s = 0.0;
};

struct AutopilotEmulatorCounters {
  std::uint64_t datagrams = 0;
  std::uint64_t setpoints = 0;
  std::uint64_t setpoints_ignored = 0;  // wrong target, frame or mask, or not finite
  std::uint64_t companion_heartbeats = 0;
  std::uint64_t rejected_frames = 0;    // malformed on the wire
  std::uint64_t status_texts = 0;
  std::uint64_t heartbeats_out = 0;
  std::uint64_t poses_out = 0;
};

using FrameSink = std::function<void(std::span<const std::uint8_t>)>;

class AutopilotEmulator {
 public:
  explicit AutopilotEmulator(AutopilotEmulatorParams params = {});

  // One datagram from the companion computer, received at simulation time `now_s`.
  void onDatagram(std::span<const std::uint8_t> bytes, double now_s);
  // The newest setpoint, while offboard control holds (not older than setpoint_timeout_s).
  std::optional<PositionTarget> target(double now_s) const;
  // Sends the frames due at `now_s` for the vehicle state (ENU position, velocity and yaw).
  void poll(double now_s, const Eigen::Vector3d& position, const Eigen::Vector3d& velocity,
            double yaw, const FrameSink& send);

  const AutopilotEmulatorCounters& counters() const noexcept { return counters_; }

 private:
  AutopilotEmulatorParams params_;
  mavlink::DatagramParser parser_;
  mavlink::Sender sender_;
  AutopilotEmulatorCounters counters_;
  std::optional<PositionTarget> target_;
  double next_heartbeat_s_ = 0.0;
  double next_pose_s_ = 0.0;
};

}  // namespace topex::hil
