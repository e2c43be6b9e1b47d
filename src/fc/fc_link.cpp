#include "topex/fc/fc_link.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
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

// What goes on the wire is float: a finite double past FLT_MAX would arrive as infinity.
bool fitsFloat(double x) {
  return std::isfinite(x) && std::abs(x) <= double{std::numeric_limits<float>::max()};
}

nanoseconds secondsToNs(double s) {
  return duration_cast<nanoseconds>(std::chrono::duration<double>(s));
}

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
  if (!(c.pose_timeout_s > 0.0 && std::isfinite(c.pose_timeout_s))) {
    fail("pose_timeout_s must be positive, got " + std::to_string(c.pose_timeout_s));
  }
  if (!(c.max_pose_jump_m > 0.0 && std::isfinite(c.max_pose_jump_m))) {
    fail("max_pose_jump_m must be positive, got " + std::to_string(c.max_pose_jump_m));
  }
  if (!(c.max_pose_speed_mps >= 0.0 && std::isfinite(c.max_pose_speed_mps))) {
    fail("max_pose_speed_mps must be >= 0, got " + std::to_string(c.max_pose_speed_mps));
  }
  for (const std::uint8_t id : c.gcs_sysids) {
    if (id == 0) fail("gcs_sysids: 0 is the broadcast address, not a ground station");
  }
  if (c.signing_start_timestamp > mav::kMaxSigningTimestamp) {
    fail("signing_start_timestamp does not fit in 48 bits");
  }
  if (!(c.min_setpoint_interval_s >= 0.0 && c.min_setpoint_interval_s <= 1.0)) {
    fail("min_setpoint_interval_s must be in [0, 1], got " + std::to_string(c.min_setpoint_interval_s));
  }
  if (c.sysid == 0) fail("sysid 0 is the broadcast address, not a system");
  if (c.target_sysid == 0) fail("target_sysid 0 is the broadcast address, not an autopilot");
}

FcLink::FcLink(FcLinkConfig config)
    : config_((validate(config), config)),
      setpoint_period_(periodOf(config_.setpoint_rate_hz)),
      min_setpoint_interval_(std::chrono::duration_cast<std::chrono::nanoseconds>(
          std::chrono::duration<double>(config_.min_setpoint_interval_s))),
      heartbeat_period_(periodOf(config_.heartbeat_rate_hz)),
      sender_(config_.sysid, config_.compid),
      status_(config_.status_queue),
      commands_(config_.command_queue),
      acks_(config_.command_queue) {
  out_.reserve(2 + config_.status_per_poll + config_.command_queue);
  for (const std::uint8_t id : config_.gcs_sysids) gcs_[id] = true;
  if (config_.signing_key) {
    verifier_ = mav::SignatureVerifier(*config_.signing_key);
    signer_.emplace(*config_.signing_key, config_.signing_link_id,
                    config_.signing_start_timestamp);
  }
}

const char* toString(HoldReason reason) noexcept {
  switch (reason) {
    case HoldReason::kNone: return "none";
    case HoldReason::kNoFc: return "no_fc";
    case HoldReason::kPoseLost: return "pose_lost";
    case HoldReason::kWaitingForPose: return "waiting_for_pose";
    case HoldReason::kOperator: return "operator";
  }
  return "unknown";
}

std::uint64_t FcLink::signingNow(TimePoint now) const noexcept {
  // Without a wall-clock start the link has no signing clock: 0 tells the signer and the
  // verifier so (the signer then only counts up, the verifier skips its lead check).
  if (config_.signing_start_timestamp == 0 || !start_ || now < *start_) return 0;
  const auto us = std::chrono::duration_cast<std::chrono::microseconds>(now - *start_).count();
  return std::min(mav::kMaxSigningTimestamp,
                  config_.signing_start_timestamp + static_cast<std::uint64_t>(us) / 10);
}

bool FcLink::admit(const mav::Frame& frame, TimePoint now) {
  if (!verifier_.enabled()) return true;
  const mav::SignatureCheck check = verifier_.verify(frame, signingNow(now));
  if (check == mav::SignatureCheck::kAccepted) {
    // The spec: a newer correctly signed timestamp moves ours forward.
    signer_->advanceTo(verifier_.localTimestamp());
    return true;
  }
  if (check == mav::SignatureCheck::kUnsigned && config_.accept_unsigned) {
    ++counters_.unsigned_accepted;
    return true;
  }
  return false;
}

bool FcLink::commandSourceAllowed(std::uint8_t sysid, std::uint8_t compid) const noexcept {
  return (sysid == config_.target_sysid && compid == config_.target_compid) || gcs_[sysid];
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
  // Signing first: nothing from a frame that fails it is looked at, not even its ids.
  if (!admit(frame, now)) return;
  // Operator commands come from the autopilot or a configured ground station, addressed to us.
  if (const auto cmd = mav::decodeMessage<mav::CommandLong>(frame)) {
    const bool for_us = (cmd->target_system == 0 || cmd->target_system == config_.sysid) &&
                        (cmd->target_component == 0 || cmd->target_component == config_.compid);
    if (!for_us) {
      ++counters_.foreign_frames;
      return;
    }
    if (!commandSourceAllowed(h.sysid, h.compid)) {
      ++counters_.commands_rejected_source;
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
  } else if (const auto sys = mav::decodeMessage<mav::SysStatus>(frame)) {
    // -1: the autopilot does not know; anything else outside 0..100 is not a percentage.
    if (sys->battery_remaining >= 0 && sys->battery_remaining <= 100) {
      battery_ = sys->battery_remaining;
    }
  }
  // COMMAND_ACK and STATUSTEXT from the FC: decoded and counted by the parser, not used.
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
  p.orientation_enu = attitudeNedFrdToEnuFlu(Eigen::Quaterniond(m.q[0], m.q[1], m.q[2], m.q[3]));
  p.source = PoseSource::kOdometry;
  p.received = now;
  p.fc_time_us = m.time_usec;
  p.reset_counter = m.reset_counter;
  if (!poseAcceptable(p)) return;
  acceptPose(p);
  last_odometry_ = now;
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
  p.orientation_enu = attitude_enu_.value_or(Eigen::Quaterniond::Identity());
  p.source = PoseSource::kLocalPositionNed;
  p.received = now;
  p.fc_time_us = std::uint64_t{m.time_boot_ms} * 1000;
  if (!poseAcceptable(p)) return;
  acceptPose(p);
}

bool FcLink::poseAcceptable(const VehiclePose& p) {
  // Each source is checked against its own last pose: ODOMETRY and LOCAL_POSITION_NED may come
  // from different estimators with their own clocks and origins, and a switch between them is
  // not a glitch of either.
  const std::optional<VehiclePose>& same =
      p.source == PoseSource::kOdometry ? last_odometry_pose_ : last_local_position_pose_;
  if (!same) return true;
  // After a pose loss the autopilot may have rebooted and restarted its clock.
  const bool continuing = p.received - same->received <= secondsToNs(config_.pose_timeout_s);
  if (continuing && p.fc_time_us < same->fc_time_us) {
    ++counters_.poses_rejected_time;
    return false;
  }
  const bool estimator_reset =
      p.source == PoseSource::kOdometry && p.reset_counter != same->reset_counter;
  if (!estimator_reset) {
    const double gap_s = std::chrono::duration<double>(p.received - same->received).count();
    const double allowance =
        config_.max_pose_jump_m + config_.max_pose_speed_mps * std::max(0.0, gap_s);
    if ((p.position_enu - same->position_enu).norm() > allowance) {
      ++counters_.poses_rejected_jump;
      return false;
    }
  }
  return true;
}

void FcLink::acceptPose(const VehiclePose& p) {
  pose_ = p;
  (p.source == PoseSource::kOdometry ? last_odometry_pose_ : last_local_position_pose_) = p;
  last_pose_ = p.received;
  had_pose_ = true;
  ++counters_.poses;
}

void FcLink::onAttitude(const mav::Attitude& m) {
  if (!std::isfinite(m.yaw)) {
    ++counters_.poses_rejected_nonfinite;
    return;
  }
  ++counters_.attitudes;
  attitude_yaw_enu_ = yawNedToEnu(m.yaw);
  // Roll and pitch where they are numbers; a heading alone is taken as level flight.
  const bool tilt = std::isfinite(m.roll) && std::isfinite(m.pitch);
  attitude_enu_ = attitudeNedFrdToEnuFlu(
      attitudeFromEulerNed(tilt ? m.roll : 0.0, tilt ? m.pitch : 0.0, m.yaw));
  if (pose_ && pose_->source == PoseSource::kLocalPositionNed) {
    pose_->yaw_enu = *attitude_yaw_enu_;
    pose_->has_yaw = true;
    pose_->orientation_enu = *attitude_enu_;
  }
}

bool FcLink::setGoal(const Eigen::Vector3d& position_enu, double yaw_enu) {
  if (!fitsFloat(position_enu.x()) || !fitsFloat(position_enu.y()) ||
      !fitsFloat(position_enu.z()) || !std::isfinite(yaw_enu)) {
    ++counters_.goals_rejected_nonfinite;
    return false;
  }
  const Target goal{position_enu, wrapAngle(yaw_enu), true, false};
  if (!goal_ || goal_->position_enu != goal.position_enu || goal_->yaw_enu != goal.yaw_enu) {
    goal_fresh_ = true;
  }
  goal_ = goal;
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

void FcLink::sendCommandAck(const mav::CommandAck& ack) {
  if (!acks_.push(ack)) ++counters_.acks_dropped;
}

std::optional<Target> FcLink::target() const {
  if (hold_reason_ != HoldReason::kNone) return paused_hold_;
  if (goal_) return goal_;
  if (hold_) return hold_;
  if (pose_) return Target{pose_->position_enu, pose_->yaw_enu, pose_->has_yaw, true};
  return std::nullopt;
}

bool FcLink::fcAlive(TimePoint now) const noexcept {
  if (!last_fc_heartbeat_) return false;
  return now - *last_fc_heartbeat_ <= secondsToNs(config_.heartbeat_timeout_s);
}

FcLinkCounters FcLink::counters() const noexcept {
  FcLinkCounters c = counters_;
  c.parse = parser_.counters();
  c.signing = verifier_.counters();
  return c;
}

void FcLink::updateHold(TimePoint now) {
  // A companion computer must not stream goals to an autopilot that does not answer, nor
  // steer by a pose that stopped: both hold where the vehicle last was, and say so once.
  const bool alive = fcAlive(now);
  if (fc_was_alive_ && !alive) {
    ++counters_.fc_losses;
    sendStatus(mav::kSeverityWarning, "topex: autopilot heartbeat lost, holding");
  } else if (!fc_was_alive_ && alive && counters_.fc_losses > 0) {
    sendStatus(mav::kSeverityNotice, "topex: autopilot heartbeat back");
  }
  fc_was_alive_ = alive;

  const bool pose_lost = had_pose_ && now - *last_pose_ > secondsToNs(config_.pose_timeout_s);
  if (pose_lost && !pose_lost_) {
    ++counters_.pose_losses;
    sendStatus(mav::kSeverityWarning, "topex: no pose from the autopilot, holding");
  } else if (!pose_lost && pose_lost_) {
    sendStatus(mav::kSeverityNotice, "topex: pose back");
  }
  pose_lost_ = pose_lost;

  HoldReason reason = HoldReason::kNone;
  if (!alive) {
    reason = HoldReason::kNoFc;
  } else if (pose_lost) {
    reason = HoldReason::kPoseLost;
  } else if (config_.require_pose && !had_pose_) {
    reason = HoldReason::kWaitingForPose;
  } else if (operator_hold_) {
    reason = HoldReason::kOperator;
  }
  if (reason == HoldReason::kNone) {
    if (hold_reason_ != HoldReason::kNone && counters_.fc_losses + counters_.pose_losses > 0) {
      sendStatus(mav::kSeverityNotice, "topex: goals resumed");
    }
    paused_hold_.reset();
  } else if (!paused_hold_ && pose_) {
    // Latched at the last good pose when the pause begins (or at the first pose, when the
    // autopilot was silent from the start), so the hold does not follow a stale stream.
    paused_hold_ = Target{pose_->position_enu, pose_->yaw_enu, pose_->has_yaw, true};
  }
  hold_reason_ = reason;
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
  updateHold(now);
  if (due(next_heartbeat_, now, heartbeat_period_)) emitHeartbeat(now);
  const bool fresh = goal_fresh_ && config_.immediate_goals && hold_reason_ == HoldReason::kNone &&
                     (!last_setpoint_ || now - *last_setpoint_ >= min_setpoint_interval_);
  if (fresh) next_setpoint_ = now + setpoint_period_;
  if (fresh || due(next_setpoint_, now, setpoint_period_)) emitSetpoint(now);
  while (!acks_.empty()) {
    if (emit(*acks_.pop(), now)) ++counters_.acks_out;
  }
  for (std::size_t i = 0; i < config_.status_per_poll && !status_.empty(); ++i) {
    if (emit(*status_.pop(), now)) ++counters_.status_out;
  }
  return out_;
}

template <class Msg>
bool FcLink::emit(const Msg& msg, TimePoint now) {
  OutgoingFrame& f = out_.emplace_back();
  f.size = sender_.encode(msg, f.bytes);
  f.msgid = Msg::kMsgId;
  if (signer_ && f.size > 0) f.size = signer_->sign(f.bytes, f.size, Msg::kCrcExtra, signingNow(now));
  if (f.size == 0) {
    // Unsignable (the 48-bit timestamp used up): an unsigned frame would only be dropped.
    ++counters_.signing_failures;
    out_.pop_back();
    return false;
  }
  return true;
}

void FcLink::emitHeartbeat(TimePoint now) {
  mav::Heartbeat hb;
  hb.type = mav::kMavTypeOnboardController;
  hb.autopilot = mav::kMavAutopilotInvalid;  // we are not a flight controller
  hb.system_status = mav::kMavStateActive;
  if (emit(hb, now)) ++counters_.heartbeats_out;
}

void FcLink::emitSetpoint(TimePoint now) {
  if (!goal_ && !hold_ && pose_) {
    hold_ = Target{pose_->position_enu, pose_->yaw_enu, pose_->has_yaw, true};
  }
  const bool paused = hold_reason_ != HoldReason::kNone;
  const std::optional<Target>& t = paused ? paused_hold_ : goal_ ? goal_ : hold_;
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
  if (!std::isfinite(sp.x) || !std::isfinite(sp.y) || !std::isfinite(sp.z) ||
      !std::isfinite(sp.yaw)) {
    // setGoal and the pose checks keep NaN/inf out; this is the last line before the wire.
    ++counters_.setpoints_rejected_nonfinite;
    return;
  }
  if (!emit(sp, now)) return;
  last_setpoint_ = now;
  out_.back().carries_goal = !paused && goal_.has_value();
  if (out_.back().carries_goal) goal_fresh_ = false;
  ++counters_.setpoints_out;
  if (paused) ++counters_.setpoints_held;
}

}  // namespace topex::fc
