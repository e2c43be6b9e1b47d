#include "topex/daemon/fc_link_thread.hpp"

#include "topex/daemon/carrot.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"

#include <fmt/core.h>
#include <poll.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <stdexcept>
#include <string>
#include <utility>

namespace topex::daemon {

namespace mav = topex::mavlink;

namespace {

rt::Duration fromSeconds(double s) {
  return std::chrono::duration_cast<rt::Duration>(std::chrono::duration<double>(s));
}

fc::FcLinkConfig linkConfig(const DaemonConfig& daemon) {
  const FcSettings& f = daemon.fc;
  fc::FcLinkConfig c;
  c.sysid = static_cast<std::uint8_t>(f.sysid);
  c.compid = static_cast<std::uint8_t>(f.compid);
  c.target_sysid = static_cast<std::uint8_t>(f.target_sysid);
  c.target_compid = static_cast<std::uint8_t>(f.target_compid);
  c.setpoint_rate_hz = f.setpoint_rate_hz;
  c.heartbeat_rate_hz = f.heartbeat_rate_hz;
  c.heartbeat_timeout_s = f.heartbeat_timeout_s;
  // Element by element: GCC 12's -O3 misjudges a converting vector::assign as an overflow.
  c.gcs_sysids.clear();
  for (const int id : f.gcs_sysids) c.gcs_sysids.push_back(static_cast<std::uint8_t>(id));
  c.pose_timeout_s = f.pose_timeout_s;
  c.max_pose_jump_m = f.max_pose_jump_m;
  c.max_pose_speed_mps = f.max_pose_speed_mps;
  // The VLP-16 places its scans with the autopilot's pose: no goal before there is one. The
  // built-in simulator flies its own vehicle.
  c.require_pose = daemon.sensor == "vlp16";
  if (!f.signing_key.empty()) {
    try {
      c.signing_key = mav::loadSigningKey(f.signing_key);
    } catch (const mav::SigningKeyError& e) {
      throw std::runtime_error(std::string("daemon.fc.signing_key: ") + e.what());
    }
    c.signing_link_id = static_cast<std::uint8_t>(f.signing_link_id);
    c.accept_unsigned = f.accept_unsigned;
    // The spec's clock: 10 µs ticks since 2015, read once; the link advances it on steady time.
    const auto unix_us = std::chrono::duration_cast<std::chrono::microseconds>(
        std::chrono::system_clock::now().time_since_epoch());
    c.signing_start_timestamp = mav::signingTimestampFromUnixMicros(unix_us.count());
  }
  return c;
}

// Misses so far over every stage and end to end, without the allocation of a snapshot.
std::uint64_t missesNow(const rt::DeadlineMonitor& monitor) {
  std::uint64_t n = monitor.end_to_end_misses();
  for (std::uint32_t i = 0; i < monitor.stage_count(); ++i) n += monitor.misses(rt::StageId{i});
  return n;
}

}  // namespace

std::uint64_t totalMisses(const rt::MonitorReport& report) {
  std::uint64_t n = report.end_to_end.misses;
  for (const rt::StageReport& s : report.stages) n += s.misses;
  return n;
}

FcLinkThread::FcLinkThread(const DaemonConfig& config, const rt::Clock& clock,
                           rt::DeadlineMonitor& monitor, Pipeline& pipeline,
                           std::shared_ptr<spdlog::logger> logger)
    : config_(config),
      clock_(clock),
      monitor_(monitor),
      stage_(monitor.stage("fc_link")),
      pipeline_(pipeline),
      logger_(std::move(logger)),
      link_(linkConfig(config)),
      socket_(config.fc.bind),
      destination_(fc::resolve(config.fc.send)),
      buffer_(mav::kMaxDatagramLen) {}

FcLinkThread::~FcLinkThread() { stop(); }

void FcLinkThread::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-fc";
  tc.core = config_.fc_link.core;
  tc.fifo_priority = config_.fc_link.fifo_priority;
  thread_.emplace(tc, [this](std::stop_token stop) { run(std::move(stop)); });
}

void FcLinkThread::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

void FcLinkThread::run(std::stop_token stop) {
  const int timeout_ms = std::max(1, static_cast<int>(std::lround(config_.fc.poll_interval_ms)));
  const rt::TimePoint begin = clock_.now();
  next_status_ = begin + fromSeconds(config_.fc.status_period_s);
  next_log_ = begin + fromSeconds(config_.fc.log_period_s);
  status(mav::kSeverityInfo, "topex: daemon up, waiting for the planner");
  while (!stop.stop_requested()) {
    // Wakes for a datagram or after the poll interval, whichever comes first: the interval
    // bounds how late a setpoint or a new plan can be.
    pollfd p{socket_.fd(), POLLIN, 0};
    ::poll(&p, 1, timeout_ms);
    const rt::TimePoint now = clock_.now();
    receive(now);
    operatorSide();
    if (pipeline_.latestPlan(PlanReader::FcLink, plan_)) applyPlan(plan_);
    send(now);
    housekeeping(now);
  }
  // A last word to the operator, so that a stopped daemon is not mistaken for a lost link.
  status(mav::kSeverityNotice, "topex: daemon stopping");
  send(clock_.now());
}

void FcLinkThread::operatorSide() {
  while (const auto c = link_.popCommand()) commands_.push(*c);
  mavlink::CommandAck ack;
  while (acks_.try_pop(ack)) link_.sendCommandAck(ack);
  Post post;
  while (posts_.try_pop(post)) status(post.severity, std::string(post.text.data()));
  link_.setOperatorHold(operator_hold_.load(std::memory_order_relaxed));
  alive_.store(link_.fcAlive(clock_.now()), std::memory_order_relaxed);
  if (const auto b = link_.battery()) battery_.store(*b, std::memory_order_relaxed);
  if (const auto& p = link_.pose()) {
    for (int k = 0; k < 3; ++k) pose_[k].store(p->position_enu[k], std::memory_order_relaxed);
    pose_[3].store(p->yaw_enu, std::memory_order_relaxed);
    has_pose_.store(true, std::memory_order_release);
  }
}

void FcLinkThread::post(std::uint8_t severity, std::string_view text) {
  Post p;
  p.severity = severity;
  const std::size_t n = std::min(text.size(), p.text.size() - 1);
  std::copy_n(text.data(), n, p.text.data());
  posts_.push(p);
}

std::optional<int> FcLinkThread::battery() const {
  const int b = battery_.load(std::memory_order_relaxed);
  return b >= 0 ? std::optional<int>(b) : std::nullopt;
}

std::optional<Eigen::Vector3d> FcLinkThread::position() const {
  if (!has_pose_.load(std::memory_order_acquire)) return std::nullopt;
  return Eigen::Vector3d(pose_[0].load(std::memory_order_relaxed),
                         pose_[1].load(std::memory_order_relaxed),
                         pose_[2].load(std::memory_order_relaxed));
}

std::optional<double> FcLinkThread::yaw() const {
  if (!has_pose_.load(std::memory_order_acquire)) return std::nullopt;
  return pose_[3].load(std::memory_order_relaxed);
}

void FcLinkThread::receive(rt::TimePoint now) {
  // Bounded, so that a flood cannot starve the setpoint stream.
  for (int i = 0; i < 64; ++i) {
    const fc::RecvResult r = socket_.tryRecv(buffer_);
    if (r.status == fc::IoStatus::kWouldBlock) return;
    if (r.status == fc::IoStatus::kError) {
      recv_errors_.fetch_add(1, std::memory_order_relaxed);
      return;
    }
    datagrams_in_.fetch_add(1, std::memory_order_relaxed);
    if (r.truncated) ++truncated_;  // the parser then counts the cut frame too
    if (tap_) tap_(std::span<const std::uint8_t>(buffer_.data(), r.size), now);
    link_.onDatagram(std::span<const std::uint8_t>(buffer_.data(), r.size), now);
    if (const std::uint64_t n = link_.counters().poses; n != poses_published_ && link_.pose()) {
      poses_published_ = n;
      poses_.push(*link_.pose());
    }
    rejected_.store(link_.counters().parse.rejectedTotal() + truncated_, std::memory_order_relaxed);
  }
}

void FcLinkThread::applyPlan(const PlanMessage& plan) {
  // No path: hold where the planner last saw the vehicle (the link has no pose of its own
  // when the simulator is the sensor, and must not stream nothing).
  const Carrot c = carrotAlong(plan.waypoints(), plan.pose.position, plan.pose.yaw,
                               config_.fc.setpoint_lookahead);
  if (link_.setGoal(c.position, c.yaw)) {
    pending_ = true;
    pending_origin_ = plan.origin;
  }
  if (plan.status != last_status_) {
    if (plan.status == PlannerStatus::Exploring && last_status_ == PlannerStatus::Starting) {
      status(mav::kSeverityInfo, "topex: exploration started");
      logger_->info("exploration started");
    } else if (plan.status == PlannerStatus::Complete) {
      status(mav::kSeverityNotice, "topex: exploration complete");
      logger_->info("exploration complete: no reachable frontier remains");
    }
    last_status_ = plan.status;
  }
}

void FcLinkThread::send(rt::TimePoint now) {
  for (const fc::OutgoingFrame& f : link_.poll(now)) {
    const fc::SendResult r = socket_.sendTo(f.view(), destination_);
    if (r.status != fc::IoStatus::kOk) {
      send_errors_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    frames_out_.fetch_add(1, std::memory_order_relaxed);
    switch (f.msgid) {
      case mav::SetPositionTargetLocalNed::kMsgId: {
        setpoints_out_.fetch_add(1, std::memory_order_relaxed);
        if (pending_ && f.carries_goal) {
          // The first setpoint that carries a plan closes its end-to-end measurement.
          const rt::TimePoint sent = clock_.now();
          monitor_.record_end_to_end(pending_origin_, sent);
          monitor_.record(stage_, now, sent, pending_origin_);
          pending_ = false;
        }
        break;
      }
      case mav::Heartbeat::kMsgId: heartbeats_out_.fetch_add(1, std::memory_order_relaxed); break;
      case mav::StatusText::kMsgId: status_out_.fetch_add(1, std::memory_order_relaxed); break;
      default: break;
    }
  }
}

void FcLinkThread::housekeeping(rt::TimePoint now) {
  const bool alive = link_.fcAlive(now);
  if (alive != fc_was_alive_) {
    if (alive) {
      logger_->info("fc link: autopilot heartbeat from sysid {}", config_.fc.target_sysid);
    } else {
      logger_->warn("fc link: autopilot heartbeat lost ({} s without one), holding",
                    config_.fc.heartbeat_timeout_s);
    }
    fc_was_alive_ = alive;
  }
  const fc::HoldReason hold = link_.holdReason();
  if (hold != last_hold_) {
    if (hold == fc::HoldReason::kPoseLost) {
      logger_->warn("fc link: no pose from the autopilot for {} s, holding at the last good one",
                    config_.fc.pose_timeout_s);
    } else if (hold == fc::HoldReason::kWaitingForPose) {
      logger_->info("fc link: waiting for the autopilot's first pose before streaming goals");
    } else if (hold == fc::HoldReason::kNoFc && !holds_reported_) {
      logger_->info("fc link: waiting for the autopilot's heartbeat before streaming goals");
    } else if (hold == fc::HoldReason::kNone && holds_reported_) {
      logger_->info("fc link: streaming goals");
    }
    holds_reported_ = true;
    last_hold_ = hold;
  }
  if (now >= next_status_) {
    next_status_ = now + fromSeconds(config_.fc.status_period_s);
    const std::uint64_t misses = missesNow(monitor_);
    if (misses > misses_reported_) {
      status(mav::kSeverityWarning,
             fmt::format("topex: {} deadline misses in {:.0f} s ({} total)",
                         misses - misses_reported_, config_.fc.status_period_s, misses));
      misses_reported_ = misses;
    }
  }
  if (now >= next_log_) {
    next_log_ = now + fromSeconds(config_.fc.log_period_s);
    const fc::FcLinkCounters c = link_.counters();
    const std::uint64_t rejected = c.parse.rejectedTotal() + truncated_;
    if (rejected > rejected_logged_) {
      std::string reasons;
      for (std::size_t i = 0; i < mav::kRejectReasonCount; ++i) {
        if (c.parse.rejected[i] == 0) continue;
        reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ",
                               mav::toString(static_cast<mav::RejectReason>(i)), c.parse.rejected[i]);
      }
      logger_->warn("fc link: {} bad frames or datagrams from the network in the last {:.0f} s, dropped "
                    "({} total: {}{})",
                    rejected - rejected_logged_, config_.fc.log_period_s, rejected, reasons,
                    truncated_ ? fmt::format(", truncated datagrams {}", truncated_) : "");
      rejected_logged_ = rejected;
    }
    // Frames that decoded but were not acted on: failed signing, commands from unlisted
    // systems, poses that went back in time or jumped.
    // (accept_unsigned lets unsigned ones through: those are not refused.)
    const std::uint64_t refused = c.signing.rejectedTotal() - c.unsigned_accepted +
                                  c.commands_rejected_source + c.poses_rejected_time +
                                  c.poses_rejected_jump;
    if (refused > refused_logged_) {
      std::string reasons;
      for (std::size_t i = 1; i < mav::kSignatureCheckCount; ++i) {
        const auto check = static_cast<mav::SignatureCheck>(i);
        const std::uint64_t n = c.signing.count(check) -
                                (check == mav::SignatureCheck::kUnsigned ? c.unsigned_accepted : 0);
        if (n == 0) continue;
        reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", mav::toString(check), n);
      }
      for (const auto& [name, n] : {std::pair{"command_source", c.commands_rejected_source},
                                    std::pair{"pose_time", c.poses_rejected_time},
                                    std::pair{"pose_jump", c.poses_rejected_jump}}) {
        if (n > 0) reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", name, n);
      }
      logger_->warn("fc link: {} frames refused in the last {:.0f} s ({} total: {})",
                    refused - refused_logged_, config_.fc.log_period_s, refused, reasons);
      refused_logged_ = refused;
    }
  }
}

void FcLinkThread::status(std::uint8_t severity, const std::string& text) {
  link_.sendStatus(severity, text);
}

FcThreadStats FcLinkThread::stats() const {
  FcThreadStats s;
  s.datagrams_in = datagrams_in_.load(std::memory_order_relaxed);
  s.frames_out = frames_out_.load(std::memory_order_relaxed);
  s.rejected = rejected_.load(std::memory_order_relaxed);
  s.send_errors = send_errors_.load(std::memory_order_relaxed);
  s.recv_errors = recv_errors_.load(std::memory_order_relaxed);
  s.setpoints_out = setpoints_out_.load(std::memory_order_relaxed);
  s.heartbeats_out = heartbeats_out_.load(std::memory_order_relaxed);
  s.status_out = status_out_.load(std::memory_order_relaxed);
  if (stopped_.load() || !thread_) {
    // The link thread is joined: the state machine is ours to read.
    s.link = link_.counters();
    s.fc_pose = link_.pose();
    s.fc_alive = link_.fcAlive(clock_.now());
    s.target = link_.target();
    s.signing = link_.signingEnabled();
    s.hold = link_.holdReason();
  }
  return s;
}

std::optional<rt::StageThreadApplied> FcLinkThread::applied() const {
  if (!thread_) return std::nullopt;
  return thread_->applied();
}

}  // namespace topex::daemon
