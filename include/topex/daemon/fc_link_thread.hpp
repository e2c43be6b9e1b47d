#pragma once
// The flight-controller link's thread: owns the UDP socket and the FcLink state machine,
// receives and counts what the autopilot sends, turns the newest plan into the setpoint it
// streams, puts frames on the wire on time, and tells the operator about events in STATUSTEXT.

#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/fc/fc_link.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/stage_thread.hpp"

#include <spdlog/logger.h>

#include <atomic>
#include <cstdint>
#include <array>
#include <functional>
#include <string_view>
#include <span>
#include <memory>
#include <optional>
#include <stop_token>
#include <vector>

namespace topex::daemon {

// What went over the link.
struct FcThreadStats {
  std::uint64_t datagrams_in = 0;
  std::uint64_t frames_out = 0;    // handed to the socket successfully
  std::uint64_t rejected = 0;      // malformed frames and truncated datagrams from the network
  std::uint64_t send_errors = 0;
  std::uint64_t recv_errors = 0;
  std::uint64_t setpoints_out = 0;
  std::uint64_t heartbeats_out = 0;
  std::uint64_t status_out = 0;
  // After stop() only:
  std::optional<fc::FcLinkCounters> link;
  std::optional<fc::VehiclePose> fc_pose;  // the pose the autopilot reported, if any
  bool fc_alive = false;
  std::optional<fc::Target> target;        // the last setpoint target
  bool signing = false;                    // a signing key is configured
  fc::HoldReason hold = fc::HoldReason::kNone;  // why goals were held at the end, if they were
};

// The thread that speaks MAVLink to the autopilot over UDP.
class FcLinkThread {
 public:
  // Binds the socket and reads the signing key now, so address and key errors surface at
  // start-up (fc::UdpError, fc::EndpointError, std::runtime_error naming daemon.fc.signing_key
  // and the file). `monitor` must have a stage named "fc_link".
  FcLinkThread(const DaemonConfig& config, const rt::Clock& clock, rt::DeadlineMonitor& monitor,
               Pipeline& pipeline, std::shared_ptr<spdlog::logger> logger);
  ~FcLinkThread();
  FcLinkThread(const FcLinkThread&) = delete;
  FcLinkThread& operator=(const FcLinkThread&) = delete;

  void start();
  // Sends a last STATUSTEXT, then stops and joins.
  void stop();

  FcThreadStats stats() const;
  std::optional<rt::StageThreadApplied> applied() const;
  const fc::Ipv4Address& localAddress() const { return socket_.localAddress(); }
  // The next pose the autopilot reported, oldest first, for one consumer thread (a network
  // sensor places its scans with them). The edge drops the oldest when nobody takes them.
  bool takePose(fc::VehiclePose& out) { return poses_.try_pop(out); }
  // Sees every datagram from the network as it arrived (a recorder); before start() only.
  void setTap(std::function<void(std::span<const std::uint8_t>, rt::TimePoint)> tap) {
    tap_ = std::move(tap);
  }

  // The operator's side, for one thread (the daemon's main loop); none of these block.
  // The next COMMAND_LONG the link took from the autopilot or a ground station.
  bool takeCommand(fc::CommandEvent& out) { return commands_.try_pop(out); }
  // Its COMMAND_ACK, sent by the link thread in its own (signed, when signing) output.
  void answerCommand(const mavlink::CommandAck& ack) { acks_.push(ack); }
  // A STATUSTEXT line for the ground station (cut at 50 characters).
  void post(std::uint8_t severity, std::string_view text);
  // Hold position instead of streaming goals: paused, stopped or not started.
  void setOperatorHold(bool hold) { operator_hold_.store(hold, std::memory_order_relaxed); }
  // SYS_STATUS battery_remaining (%), once the autopilot sent one it knows.
  std::optional<int> battery() const;
  // The last pose the autopilot reported (its fields may be read a pose apart).
  std::optional<Eigen::Vector3d> position() const;
  std::optional<double> yaw() const;
  // The autopilot's HEARTBEAT is fresh.
  bool fcAlive() const { return alive_.load(std::memory_order_relaxed); }

 private:
  void run(std::stop_token stop);
  void receive(rt::TimePoint now);
  void operatorSide();
  void applyPlan(const PlanMessage& plan);
  void send(rt::TimePoint now);
  void housekeeping(rt::TimePoint now);
  void status(std::uint8_t severity, const std::string& text);

  const DaemonConfig& config_;
  const rt::Clock& clock_;
  rt::DeadlineMonitor& monitor_;
  rt::StageId stage_;
  Pipeline& pipeline_;
  std::shared_ptr<spdlog::logger> logger_;

  // Link thread only.
  fc::FcLink link_;
  fc::UdpSocket socket_;
  fc::Ipv4Address destination_;
  std::vector<std::uint8_t> buffer_;
  PlanMessage plan_;
  bool pending_ = false;  // a plan arrived and its first setpoint has not gone out yet
  rt::TimePoint pending_origin_{};
  PlannerStatus last_status_ = PlannerStatus::Starting;
  bool fc_was_alive_ = false;
  fc::HoldReason last_hold_ = fc::HoldReason::kNone;
  bool holds_reported_ = false;  // the first hold state has been logged
  rt::TimePoint next_status_{};
  rt::TimePoint next_log_{};
  std::uint64_t misses_reported_ = 0;
  std::uint64_t rejected_logged_ = 0;
  std::uint64_t refused_logged_ = 0;
  std::uint64_t truncated_ = 0;
  std::uint64_t poses_published_ = 0;  // link_.counters().poses when the last pose was published
  rt::PolicyRing<fc::VehiclePose> poses_{128, rt::OverflowPolicy::DropOldest};
  std::function<void(std::span<const std::uint8_t>, rt::TimePoint)> tap_;
  struct Post {
    std::uint8_t severity = 0;
    std::array<char, mavlink::StatusText::kTextLen + 1> text{};
  };
  rt::PolicyRing<fc::CommandEvent> commands_{16, rt::OverflowPolicy::DropOldest};
  rt::PolicyRing<mavlink::CommandAck> acks_{16, rt::OverflowPolicy::DropOldest};
  rt::PolicyRing<Post> posts_{16, rt::OverflowPolicy::DropOldest};
  std::atomic<bool> operator_hold_{false};
  std::atomic<int> battery_{-1};
  std::atomic<bool> alive_{false};
  std::atomic<bool> has_pose_{false};
  std::array<std::atomic<double>, 4> pose_{};  // x, y, z, yaw (ENU)

  std::atomic<std::uint64_t> datagrams_in_{0};
  std::atomic<std::uint64_t> frames_out_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> send_errors_{0};
  std::atomic<std::uint64_t> recv_errors_{0};
  std::atomic<std::uint64_t> setpoints_out_{0};
  std::atomic<std::uint64_t> heartbeats_out_{0};
  std::atomic<std::uint64_t> status_out_{0};
  std::atomic<bool> stopped_{false};

  std::optional<rt::StageThread> thread_;  // last: joined before the state above goes
};

// The sum of every stage's misses and the end-to-end misses in a report.
std::uint64_t totalMisses(const rt::MonitorReport& report);

}  // namespace topex::daemon
