#include "topex/daemon/network_sensor.hpp"

#include <fmt/core.h>
#include <poll.h>

#include <Eigen/Geometry>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <numbers>
#include <utility>

namespace topex::daemon {

namespace {

using std::chrono::duration;
using std::chrono::duration_cast;

rt::Duration fromSeconds(double s) { return duration_cast<rt::Duration>(duration<double>(s)); }

// Larger than either protocol's datagram, so an oversized one shows up as such.
constexpr std::size_t kBufferSize = 2048;
// Datagrams handled per poll round, so that a flood cannot keep the thread from its poses.
constexpr int kBurst = 256;

sensors::Vlp16AssemblerParams assemblerParams(const SensorInputSettings& s) {
  constexpr double kDeg = std::numbers::pi / 180.0;
  sensors::Vlp16AssemblerParams p;
  p.max_pose_wait_s = s.pose_wait_s;
  p.max_pose_gap_s = s.max_pose_gap_s;
  Eigen::Isometry3d mount = Eigen::Isometry3d::Identity();
  mount.translation() = Eigen::Vector3d(s.mount_x, s.mount_y, s.mount_z);
  mount.linear() = (Eigen::AngleAxisd(s.mount_yaw_deg * kDeg, Eigen::Vector3d::UnitZ()) *
                    Eigen::AngleAxisd(s.mount_pitch_deg * kDeg, Eigen::Vector3d::UnitY()) *
                    Eigen::AngleAxisd(s.mount_roll_deg * kDeg, Eigen::Vector3d::UnitX()))
                       .toRotationMatrix();
  p.sensor_to_body = mount;
  return p;
}

sensors::ScanReassemblerParams reassemblerParams(const SensorInputSettings& s) {
  sensors::ScanReassemblerParams p;
  p.timeout_s = s.scan_timeout_s;
  return p;
}

double yawOf(const Eigen::Quaterniond& q) {
  const Eigen::Vector3d x = q * Eigen::Vector3d::UnitX();
  return std::atan2(x.y(), x.x());
}

}  // namespace

NetworkSensor::NetworkSensor(const DaemonConfig& config, const rt::Clock& clock,
                             rt::DeadlineMonitor& monitor, Pipeline& pipeline, PoseFeed poses,
                             std::shared_ptr<spdlog::logger> logger, rt::TimePoint t0)
    : config_(config),
      clock_(clock),
      monitor_(monitor),
      stage_(monitor.stage("sensor")),
      pipeline_(pipeline),
      poses_(std::move(poses)),
      logger_(std::move(logger)),
      t0_(t0),
      vlp16_(config.sensor == "vlp16"),
      socket_(sensorBind(config)),
      buffer_(kBufferSize),
      assembler_(assemblerParams(config.sensor_input)),
      reassembler_(reassemblerParams(config.sensor_input)) {
  // The assembler and the reassembler fill scan_ after reserving it to their maximum: buffers of
  // that size come back from the pipeline, so neither allocates on the sensor thread.
  pipeline_.reservePointBuffers(vlp16_
                                    ? assemblerParams(config.sensor_input).max_points_per_rotation
                                    : reassemblerParams(config.sensor_input).max_points_per_scan);
  (void)pipeline_.takePointBuffer(scan_.points);
}

NetworkSensor::~NetworkSensor() { stop(); }

void NetworkSensor::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-sensor";
  tc.core = config_.sensor_stage.core;
  tc.fifo_priority = config_.sensor_stage.fifo_priority;
  thread_.emplace(tc, [this](std::stop_token stop) { run(std::move(stop)); });
}

void NetworkSensor::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

double NetworkSensor::seconds(rt::TimePoint t) const {
  return duration<double>(t - t0_).count();
}

rt::TimePoint NetworkSensor::timeAt(double s) const { return t0_ + fromSeconds(s); }

void NetworkSensor::run(std::stop_token stop) {
  const int timeout_ms =
      std::max(1, static_cast<int>(std::lround(config_.sensor_input.poll_interval_ms)));
  next_log_ = clock_.now() + fromSeconds(config_.sensor_input.log_period_s);
  while (!stop.stop_requested()) {
    pollfd p{socket_.fd(), POLLIN, 0};
    ::poll(&p, 1, timeout_ms);
    takePoses();
    for (int i = 0; i < kBurst; ++i) {
      const fc::RecvResult r = socket_.tryRecv(buffer_);
      if (r.status == fc::IoStatus::kWouldBlock) break;
      if (r.status == fc::IoStatus::kError) {
        recv_errors_.fetch_add(1, std::memory_order_relaxed);
        break;
      }
      datagrams_.fetch_add(1, std::memory_order_relaxed);
      const rt::TimePoint now = clock_.now();
      if (tap_) tap_(std::span<const std::uint8_t>(buffer_.data(), std::min(r.size, buffer_.size())), now);
      if (r.truncated) {
        // Longer than any datagram of either protocol: neither decoder would take it.
        ++truncated_;
        if (vlp16_) ++vlp16_rejects_[static_cast<std::size_t>(sensors::Vlp16Reject::kOversized)];
      } else if (vlp16_) {
        onVlp16(std::span<const std::uint8_t>(buffer_.data(), r.size), now);
      } else {
        onScanChunk(std::span<const std::uint8_t>(buffer_.data(), r.size), now);
      }
    }
    const rt::TimePoint now = clock_.now();
    if (!vlp16_) reassembler_.expire(seconds(now));
    // A truncated VLP-16 datagram is already among the oversized ones.
    std::uint64_t rejected = 0;
    if (vlp16_) {
      for (std::uint64_t n : vlp16_rejects_) rejected += n;
    } else {
      rejected = truncated_;
      for (std::uint64_t n : reassembler_.stats().rejected) rejected += n;
    }
    rejected_.store(rejected, std::memory_order_relaxed);
    if (now >= next_log_) logRejects(now);
  }
}

void NetworkSensor::takePoses() {
  if (!poses_) return;
  fc::VehiclePose p;
  while (poses_(p)) {
    poses_in_.fetch_add(1, std::memory_order_relaxed);
    last_pose_ = p;
    if (!vlp16_) continue;
    const double local_s = poseTime(p);
    if (!sensor_clock_.value()) {
      // No packet yet, so no sensor clock to place the pose on.
      poses_early_.fetch_add(1, std::memory_order_relaxed);
      continue;
    }
    sensors::PoseSample s;
    s.stamp_s = local_s - *sensor_clock_.value();
    s.position = p.position_enu;
    s.orientation = p.orientation_enu;
    assembler_.addPose(s);
  }
}

double NetworkSensor::poseTime(const fc::VehiclePose& p) {
  const double arrived = seconds(p.received);
  // The autopilot's own stamp says when the pose held; the arrival time adds whatever the link
  // and our threads delayed it by, which differs from one run (or replay) to the next.
  if (p.fc_time_us == 0) return arrived;
  const auto source = static_cast<std::size_t>(p.source);
  const double remote = static_cast<double>(p.fc_time_us) * 1e-6;
  std::optional<double>& last = last_fc_time_s_[source];
  if (last && remote < *last) {
    pose_clocks_[source].reset();
    ++pose_clock_restarts_;
  }
  last = remote;
  pose_clocks_[source].update(arrived, remote);
  return pose_clocks_[source].toLocal(remote);
}

void NetworkSensor::onVlp16(std::span<const std::uint8_t> bytes, rt::TimePoint now) {
  sensors::Vlp16Params params;
  params.max_range_m = config_.sensor_input.max_range_m;
  const auto decoded = sensors::decodeVlp16(bytes, params);
  if (!decoded) {
    ++vlp16_rejects_[static_cast<std::size_t>(decoded.error())];
    return;
  }
  assembler_.addPacket(*decoded);
  // The sensor clock (µs past the hour, free-running or GPS-disciplined) against ours: the
  // smallest difference seen is the one with the least network delay in it.
  const double offset_s = sensor_clock_.update(seconds(now), assembler_.sensorTime());
  if (!assembler_.takeScan(scan_)) return;
  // The scan's stamp is its mid time; the pose there is the vehicle's while it was taken.
  Pose pose;
  if (const auto mid = assembler_.poseAt(scan_.stamp)) {
    pose = Pose{mid->position, yawOf(mid->orientation)};
  } else {
    pose = Pose{scan_.origin, last_pose_ ? last_pose_->yaw_enu : 0.0};
  }
  publish(pose, timeAt(assembler_.sensorTime() + offset_s), now);
}

void NetworkSensor::onScanChunk(std::span<const std::uint8_t> bytes, rt::TimePoint now) {
  const sensors::ReassemblyResult r = reassembler_.addDatagram(bytes, seconds(now), scan_);
  if (!r.completed) return;
  // A registered scan brings its own origin; the heading is the autopilot's when it reports one.
  const double yaw = last_pose_ && now - last_pose_->received < std::chrono::seconds(1)
                         ? last_pose_->yaw_enu
                         : 0.0;
  publish(Pose{scan_.origin, yaw}, now, now);
}

void NetworkSensor::publish(const Pose& pose, rt::TimePoint stamp, rt::TimePoint received) {
  const SensorInputSettings& s = config_.sensor_input;
  const double min2 = s.min_range_m * s.min_range_m;
  const auto stride = static_cast<std::size_t>(s.point_stride);
  std::size_t kept = 0;
  std::uint64_t near = 0;
  for (std::size_t i = 0; i < scan_.points.size(); i += stride) {
    const Eigen::Vector3d& p = scan_.points[i];
    if ((p - scan_.origin).squaredNorm() < min2) {
      ++near;
      continue;
    }
    scan_.points[kept++] = p;
  }
  scan_.points.resize(kept);
  points_near_.fetch_add(near, std::memory_order_relaxed);
  if (scan_.points.empty()) {
    empty_.fetch_add(1, std::memory_order_relaxed);
    return;
  }
  ScanMessage message;
  message.scan = std::move(scan_);
  scan_ = Scan{};
  // The next scan fills a recycled buffer; when none is back yet its filler allocates one (the
  // pipeline counts the miss).
  (void)pipeline_.takePointBuffer(scan_.points);
  message.pose = pose;
  message.stamp = std::min(stamp, received);
  message.seq = seq_++;
  if (!pipeline_.pushScan(std::move(message))) refused_.fetch_add(1, std::memory_order_relaxed);
  scans_.fetch_add(1, std::memory_order_relaxed);
  monitor_.record(stage_, received, clock_.now(), std::min(stamp, received));
}

void NetworkSensor::logRejects(rt::TimePoint now) {
  next_log_ = now + fromSeconds(config_.sensor_input.log_period_s);
  const std::uint64_t rejected = rejected_.load(std::memory_order_relaxed);
  if (rejected <= rejected_logged_) return;
  std::string reasons;
  const auto add = [&](const char* name, std::uint64_t n) {
    if (n > 0) reasons += fmt::format("{}{} {}", reasons.empty() ? "" : ", ", name, n);
  };
  if (vlp16_) {
    for (std::size_t i = 0; i < vlp16_rejects_.size(); ++i) {
      add(sensors::toString(static_cast<sensors::Vlp16Reject>(i)), vlp16_rejects_[i]);
    }
  } else {
    for (std::size_t i = 0; i < sensors::kScanRejectCount; ++i) {
      add(sensors::toString(static_cast<sensors::ScanReject>(i)), reassembler_.stats().rejected[i]);
    }
    add("oversized", truncated_);
  }
  logger_->warn("sensor {}: {} malformed datagrams on {} in the last {:.0f} s, dropped ({} total: {})",
                config_.sensor, rejected - rejected_logged_, socket_.localAddress().toString(),
                config_.sensor_input.log_period_s, rejected, reasons);
  rejected_logged_ = rejected;
}

NetworkSensorStats NetworkSensor::stats() const {
  NetworkSensorStats s;
  s.kind = config_.sensor;
  s.bind = socket_.localAddress().toString();
  s.datagrams = datagrams_.load(std::memory_order_relaxed);
  s.rejected = rejected_.load(std::memory_order_relaxed);
  s.recv_errors = recv_errors_.load(std::memory_order_relaxed);
  s.scans = scans_.load(std::memory_order_relaxed);
  s.scans_refused = refused_.load(std::memory_order_relaxed);
  s.scans_empty = empty_.load(std::memory_order_relaxed);
  s.poses = poses_in_.load(std::memory_order_relaxed);
  s.poses_early = poses_early_.load(std::memory_order_relaxed);
  s.points_near = points_near_.load(std::memory_order_relaxed);
  if (stopped_.load() || !thread_) {
    if (vlp16_) {
      for (std::size_t i = 0; i < vlp16_rejects_.size(); ++i) {
        if (vlp16_rejects_[i] > 0) {
          s.reject_reasons.emplace_back(sensors::toString(static_cast<sensors::Vlp16Reject>(i)),
                                        vlp16_rejects_[i]);
        }
      }
      s.assembler = assembler_.stats();
      s.clock_offset_s = sensor_clock_.value();
      const auto source = static_cast<std::size_t>(
          last_pose_ ? last_pose_->source : fc::PoseSource::kOdometry);
      s.pose_clock_offset_s = pose_clocks_[source].value();
      s.pose_clock_restarts = pose_clock_restarts_;
    } else {
      for (std::size_t i = 0; i < sensors::kScanRejectCount; ++i) {
        if (const std::uint64_t n = reassembler_.stats().rejected[i]; n > 0) {
          s.reject_reasons.emplace_back(sensors::toString(static_cast<sensors::ScanReject>(i)), n);
        }
      }
      if (truncated_ > 0) s.reject_reasons.emplace_back("oversized", truncated_);
      s.reassembler = reassembler_.stats();
    }
  }
  return s;
}

std::optional<rt::StageThreadApplied> NetworkSensor::applied() const {
  if (!thread_) return std::nullopt;
  return thread_->applied();
}

}  // namespace topex::daemon
