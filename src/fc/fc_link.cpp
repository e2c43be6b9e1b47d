#include "topex/fc/fc_link.hpp"

#include <algorithm>
#include <cmath>
#include <stdexcept>
#include <string>

#include "topex/fc/ned_enu.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/enums.hpp"

namespace topex::fc {

namespace mav = topex::mavlink;
using std::chrono::duration_cast;
using std::chrono::nanoseconds;

namespace {

nanoseconds periodOf(double rate_hz) {
  return duration_cast<nanoseconds>(std::chrono::duration<double>(1.0 / rate_hz));
}

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

}  // namespace

void validate(const FcLinkConfig& c) {
  auto fail = [](const std::string& what) { throw std::invalid_argument("FcLinkConfig: " + what); };
  if (!(c.setpoint_rate_hz >= 2.0 && c.setpoint_rate_hz <= 1000.0)) {
    fail("setpoint_rate_hz must be in [2, 1000] (autopilots leave offboard below 2 Hz), got " +
         std::to_string(c.setpoint_rate_hz));
  }
  if (!(c.heartbeat_rate_hz > 0.0 && c.heartbeat_rate_hz <= 100.0)) {
    fail("heartbeat_rate_hz must be in (0, 100], got " + std::to_string(c.heartbeat_rate_hz));
  }
  if (!(c.heartbeat_timeout_s > 0.0 && std::isfinite(c.heartbeat_timeout_s))) {
    fail("heartbeat_timeout_s must be positive, got " + std::to_string(c.heartbeat_timeout_s));
  }
  if (!(c.odometry_preference_s >= 0.0 && std::isfinite(c.odometry_preference_s))) {
    fail("odometry_preference_s must be >= 0, got " + std::to_string(c.odometry_preference_s));
  }
  if (c.status_queue == 0 || c.status_per_poll == 0 || c.command_queue == 0) {
    fail("status_queue, status_per_poll and command_queue must be at least 1");
  }
  if (c.sysid == 0) fail("sysid 0 is the broadcast address, not a system");
  if (c.target_sysid == 0) fail("target_sysid 0 is the broadcast address, not an autopilot");
}

FcLink::FcLink(FcLinkConfig config)
    : config_((validate(config), config)),
      setpoint_period_(periodOf(config_.setpoint_rate_hz)),
      heartbeat_period_(periodOf(config_.heartbeat_rate_hz)),
      sender_(config_.sysid, config_.compid),
      status_(config_.status_queue),
      commands_(config_.command_queue) {
  out_.reserve(2 + config_.status_per_poll);
}

DatagramSummary FcLink::onDatagram(std::span<const std::uint8_t> bytes, TimePoint now) {
  if (!start_) start_ = now;
  DatagramSummary summary;
  parser_.parse(
      bytes,
      [&](const mav::Frame& frame) {
        ++summary.frames;
        handleFrame(frame, now);
      },
      [&](const mav::Rejection& r) {
        if (summary.rejected++ == 0) summary.first_reject = r.reason;
      });
  return summary;
}

void FcLink::handleFrame(const mav::Frame& frame, TimePoint now) {
  const mav::FrameHeader& h = frame.header;
  // Operator commands may come from any system (a ground station), but must be addressed to us.
  if (const auto cmd = mav::decodeMessage<mav::CommandLong>(frame)) {
    const bool for_us = (cmd->target_system == 0 || cmd->target_system == config_.sysid) &&
                        (cmd->target_component == 0 || cmd->target_component == config_.compid);
    if (!for_us) {
      ++counters_.foreign_frames;
      return;
    }
    ++counters_.commands;
    if (!commands_.push(CommandEvent{*cmd, h.sysid, h.compid, now})) ++counters_.commands_dropped;
    return;
  }
  // Vehicle state only from the autopilot: a ground station's HEARTBEAT must not keep the link
  // "alive", nor another vehicle's pose move ours.
  if (h.sysid != config_.target_sysid || h.compid != config_.target_compid) {
    ++counters_.foreign_frames;
    return;
  }
  if (const auto hb = mav::decodeMessage<mav::Heartbeat>(frame)) {
    ++counters_.fc_heartbeats;
    last_fc_heartbeat_ = now;
    fc_heartbeat_ = *hb;
  } else if (const auto od = mav::decodeMessage<mav::Odometry>(frame)) {
    onOdometry(*od, now);
  } else if (const auto lp = mav::decodeMessage<mav::LocalPositionNed>(frame)) {
    onLocalPosition(*lp, now);
  } else if (const auto att = mav::decodeMessage<mav::Attitude>(frame)) {
    onAttitude(*att);
  }
  // SYS_STATUS, COMMAND_ACK, STATUSTEXT from the FC: decoded and counted by the parser; not
  // used by the link yet.
}

void FcLink::onOdometry(const mav::Odometry& m, TimePoint now) {
  // x, y, z and q are in frame_id. LOCAL_FRD is NED-like (z down, heading not north-aligned),
  // which the planner's local frame tolerates; anything else (FLU, body frames) is refused
  // rather than guessed.
  if (m.frame_id != mav::kMavFrameLocalNed && m.frame_id != mav::kMavFrameLocalFrd) {
    ++counters_.odometry_bad_frame;
    return;
  }
  const Eigen::Vector3d ned(m.x, m.y, m.z);
  const double qn = std::sqrt(double{m.q[0]} * m.q[0] + double{m.q[1]} * m.q[1] +
                              double{m.q[2]} * m.q[2] + double{m.q[3]} * m.q[3]);
  if (!finite(ned) || !std::isfinite(qn) || qn < 1e-6) {
    ++counters_.poses_rejected_nonfinite;
    return;
  }
  VehiclePose p;
  p.position_enu = nedToEnu(ned);
  p.yaw_enu = yawNedToEnu(yawFromQuaternionNed(m.q[0], m.q[1], m.q[2], m.q[3]));
  p.has_yaw = true;
  p.source = PoseSource::kOdometry;
  p.received = now;
  p.fc_time_us = m.time_usec;
  pose_ = p;
  last_odometry_ = now;
  ++counters_.poses;
}

void FcLink::onLocalPosition(const mav::LocalPositionNed& m, TimePoint now) {
  const Eigen::Vector3d ned(m.x, m.y, m.z);
  if (!finite(ned)) {
    ++counters_.poses_rejected_nonfinite;
    return;
  }
  // ODOMETRY carries orientation and is the better source; while it streams, this one would
  // only make the pose jump between two estimators.
  const auto preference =
      duration_cast<nanoseconds>(std::chrono::duration<double>(config_.odometry_preference_s));
  if (last_odometry_ && now - *last_odometry_ <= preference) {
    ++counters_.poses_superseded;
    return;
  }
  VehiclePose p;
  p.position_enu = nedToEnu(ned);
  p.has_yaw = attitude_yaw_enu_.has_value();
  p.yaw_enu = attitude_yaw_enu_.value_or(0.0);
  p.source = PoseSource::kLocalPositionNed;
  p.received = now;
  p.fc_time_us = std::uint64_t{m.time_boot_ms} * 1000;
  pose_ = p;
  ++counters_.poses;
}

void FcLink::onAttitude(const mav::Attitude& m) {
  if (!std::isfinite(m.yaw)) {
    ++counters_.poses_rejected_nonfinite;
    return;
  }
  ++counters_.attitudes;
  attitude_yaw_enu_ = yawNedToEnu(m.yaw);
  if (pose_ && pose_->source == PoseSource::kLocalPositionNed) {
    pose_->yaw_enu = *attitude_yaw_enu_;
    pose_->has_yaw = true;
  }
}

bool FcLink::setGoal(const Eigen::Vector3d& position_enu, double yaw_enu) {
  if (!finite(position_enu) || !std::isfinite(yaw_enu)) {
    ++counters_.goals_rejected_nonfinite;
    return false;
  }
  goal_ = Target{position_enu, wrapAngle(yaw_enu), true, false};
  hold_.reset();
  return true;
}

void FcLink::clearGoal() {
  goal_.reset();
  hold_.reset();
}

void FcLink::sendStatus(std::uint8_t severity, std::string_view text) {
  mav::StatusText st;
  st.severity = std::min<std::uint8_t>(severity, mav::kSeverityDebug);
  st.setText(text);
  if (!status_.push(st)) ++counters_.status_dropped;
}

std::optional<CommandEvent> FcLink::popCommand() { return commands_.pop(); }

std::optional<Target> FcLink::target() const {
  if (goal_) return goal_;
  if (hold_) return hold_;
  if (pose_) return Target{pose_->position_enu, pose_->yaw_enu, pose_->has_yaw, true};
  return std::nullopt;
}

bool FcLink::fcAlive(TimePoint now) const noexcept {
  if (!last_fc_heartbeat_) return false;
  return now - *last_fc_heartbeat_ <=
         duration_cast<nanoseconds>(std::chrono::duration<double>(config_.heartbeat_timeout_s));
}

FcLinkCounters FcLink::counters() const noexcept {
  FcLinkCounters c = counters_;
  c.parse = parser_.counters();
  return c;
}

bool FcLink::due(std::optional<TimePoint>& next, TimePoint now, nanoseconds period) {
  if (next && now < *next) return false;
  // Keep the cadence on the schedule (an exact rate over time), but after a stall start again
  // from now rather than sending a burst to catch up.
  next = next ? *next + period : now + period;
  if (*next <= now) next = now + period;
  return true;
}

std::span<const OutgoingFrame> FcLink::poll(TimePoint now) {
  if (!start_) start_ = now;
  out_.clear();
  if (due(next_heartbeat_, now, heartbeat_period_)) emitHeartbeat();
  if (due(next_setpoint_, now, setpoint_period_)) emitSetpoint(now);
  for (std::size_t i = 0; i < config_.status_per_poll && !status_.empty(); ++i) {
    OutgoingFrame& f = out_.emplace_back();
    f.size = sender_.encode(*status_.pop(), f.bytes);
    f.msgid = mav::StatusText::kMsgId;
    ++counters_.status_out;
  }
  return out_;
}

void FcLink::emitHeartbeat() {
  mav::Heartbeat hb;
  hb.type = mav::kMavTypeOnboardController;
  hb.autopilot = mav::kMavAutopilotInvalid;  // we are not a flight controller
  hb.system_status = mav::kMavStateActive;
  OutgoingFrame& f = out_.emplace_back();
  f.size = sender_.encode(hb, f.bytes);
  f.msgid = mav::Heartbeat::kMsgId;
  ++counters_.heartbeats_out;
}

void FcLink::emitSetpoint(TimePoint now) {
  if (!goal_ && !hold_ && pose_) {
    hold_ = Target{pose_->position_enu, pose_->yaw_enu, pose_->has_yaw, true};
  }
  const std::optional<Target>& t = goal_ ? goal_ : hold_;
  if (!t) {
    // Streaming (0, 0, 0) would fly the vehicle to the origin: send nothing until we know.
    ++counters_.setpoints_skipped_no_pose;
    return;
  }
  const Eigen::Vector3d ned = enuToNed(t->position_enu);
  mav::SetPositionTargetLocalNed sp;
  sp.time_boot_ms = static_cast<std::uint32_t>(
      std::chrono::duration_cast<std::chrono::milliseconds>(now - *start_).count());
  sp.x = static_cast<float>(ned.x());
  sp.y = static_cast<float>(ned.y());
  sp.z = static_cast<float>(ned.z());
  sp.yaw = t->has_yaw ? static_cast<float>(yawEnuToNed(t->yaw_enu)) : 0.0f;
  sp.type_mask = t->has_yaw ? mav::kTypeMaskPositionYaw : mav::kTypeMaskPositionOnly;
  sp.target_system = config_.target_sysid;
  sp.target_component = config_.target_compid;
  sp.coordinate_frame = mav::kMavFrameLocalNed;
  OutgoingFrame& f = out_.emplace_back();
  f.size = sender_.encode(sp, f.bytes);
  f.msgid = mav::SetPositionTargetLocalNed::kMsgId;
  ++counters_.setpoints_out;
}

}  // namespace topex::fc
