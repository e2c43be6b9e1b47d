#include "topex/hil/autopilot_emulator.hpp"

#include "topex/fc/ned_enu.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"

#include <cmath>
#include <limits>

namespace topex::hil {

namespace mav = topex::mavlink;

namespace {
// SET_POSITION_TARGET type_mask bits (MAVLink POSITION_TARGET_TYPEMASK).
constexpr std::uint16_t kIgnorePosition = 0x0007;
constexpr std::uint16_t kIgnoreYaw = 0x0400;
}  // namespace

AutopilotEmulator::AutopilotEmulator(AutopilotEmulatorParams params)
    : params_(params), sender_(params.sysid, params.compid) {}

void AutopilotEmulator::onDatagram(std::span<const std::uint8_t> bytes, double now_s) {
  ++counters_.datagrams;
  parser_.parse(
      bytes,
      [&](const mav::Frame& frame) {
        const bool companion =
            frame.header.sysid == params_.companion_sysid &&
            frame.header.compid == params_.companion_compid;
        if (const auto hb = mav::decodeMessage<mav::Heartbeat>(frame)) {
          if (companion) ++counters_.companion_heartbeats;
        } else if (const auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(frame)) {
          const bool for_us = sp->target_system == params_.sysid &&
                              (sp->target_component == params_.compid || sp->target_component == 0);
          const Eigen::Vector3d ned(sp->x, sp->y, sp->z);
          if (!companion || !for_us || sp->coordinate_frame != mav::kMavFrameLocalNed ||
              (sp->type_mask & kIgnorePosition) != 0 || !ned.allFinite()) {
            ++counters_.setpoints_ignored;
            return;
          }
          PositionTarget t;
          t.position = fc::nedToEnu(ned);
          if ((sp->type_mask & kIgnoreYaw) == 0 && std::isfinite(sp->yaw)) {
            t.yaw = fc::yawNedToEnu(sp->yaw);
          }
          t.received_s = now_s;
          target_ = t;
          ++counters_.setpoints;
        } else if (mav::decodeMessage<mav::StatusText>(frame)) {
          ++counters_.status_texts;
        }
      },
      [&](const auto&) { ++counters_.rejected_frames; });
}

std::optional<PositionTarget> AutopilotEmulator::target(double now_s) const {
  if (!target_ || now_s - target_->received_s > params_.setpoint_timeout_s) return std::nullopt;
  return target_;
}

void AutopilotEmulator::poll(double now_s, const Eigen::Vector3d& position,
                             const Eigen::Vector3d& velocity, double yaw, const FrameSink& send) {
  mav::FrameBuffer buffer{};
  if (now_s >= next_heartbeat_s_) {
    next_heartbeat_s_ = now_s + 1.0 / params_.heartbeat_rate_hz;
    mav::Heartbeat hb;
    hb.type = mav::kMavTypeQuadrotor;
    hb.autopilot = mav::kMavAutopilotPx4;
    hb.system_status = mav::kMavStateActive;
    const std::size_t n = sender_.encode(hb, buffer);
    send(std::span<const std::uint8_t>(buffer.data(), n));
    ++counters_.heartbeats_out;
  }
  if (now_s >= next_pose_s_) {
    next_pose_s_ = now_s + 1.0 / params_.pose_rate_hz;
    const Eigen::Vector3d p = fc::enuToNed(position);
    const Eigen::Vector3d v = fc::enuToNed(velocity);
    const double yaw_ned = fc::yawEnuToNed(yaw);
    mav::Odometry o;
    o.time_usec = static_cast<std::uint64_t>(std::llround(now_s * 1e6));
    o.x = static_cast<float>(p.x());
    o.y = static_cast<float>(p.y());
    o.z = static_cast<float>(p.z());
    // Level flight: the attitude is the heading about the NED z axis.
    o.q = {static_cast<float>(std::cos(0.5 * yaw_ned)), 0.0f, 0.0f,
           static_cast<float>(std::sin(0.5 * yaw_ned))};
    o.vx = static_cast<float>(v.x());
    o.vy = static_cast<float>(v.y());
    o.vz = static_cast<float>(v.z());
    o.pose_covariance[0] = std::numeric_limits<float>::quiet_NaN();
    o.velocity_covariance[0] = std::numeric_limits<float>::quiet_NaN();
    o.frame_id = mav::kMavFrameLocalNed;
    o.child_frame_id = mav::kMavFrameBodyFrd;
    const std::size_t n = sender_.encode(o, buffer);
    send(std::span<const std::uint8_t>(buffer.data(), n));
    ++counters_.poses_out;
  }
}

}  // namespace topex::hil
