#pragma once
// The flight-controller link as a plain state machine: datagrams and the time come in as
// arguments, frames due on the wire come out. No sockets, threads or clocks of its own; the
// caller owns the UDP socket and the loop. The NED <-> ENU conversion happens here and only here:
// everything this class takes or gives is ENU (z up), everything on the wire is NED.

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <chrono>
#include <cstdint>
#include <optional>
#include <span>
#include <string_view>
#include <vector>

#include "topex/fc/bounded_queue.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/frame.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"
#include "topex/mavlink/signing.hpp"

namespace topex::fc {

// Same type as topex::rt::TimePoint, so the pipeline's clocks feed it directly.
using TimePoint = std::chrono::steady_clock::time_point;

// The link's parameters with their defaults; validate() says which one is out of range.
struct FcLinkConfig {
  std::uint8_t sysid = 1;          // ours: a companion computer shares its vehicle's system id
  std::uint8_t compid = 191;       // MAV_COMP_ID_ONBOARD_COMPUTER
  std::uint8_t target_sysid = 1;   // the autopilot; HEARTBEAT and pose count only from it
  std::uint8_t target_compid = 1;  // MAV_COMP_ID_AUTOPILOT1
  double setpoint_rate_hz = 10.0;  // at least 2: PX4 leaves offboard below 2 Hz
  double heartbeat_rate_hz = 1.0;
  double heartbeat_timeout_s = 3.0;    // the FC counts as lost this long after its last HEARTBEAT
  double odometry_preference_s = 1.0;  // LOCAL_POSITION_NED is ignored this long after ODOMETRY
  std::size_t status_queue = 16;       // STATUSTEXT lines waiting; the oldest is dropped when full
  std::size_t status_per_poll = 4;     // at most this many STATUSTEXT frames per poll()
  std::size_t command_queue = 8;       // COMMAND_LONG events waiting; the oldest is dropped

  // COMMAND_LONG is taken from the autopilot (target_sysid/compid) and from these systems only.
  std::vector<std::uint8_t> gcs_sysids = {255};

  // MAVLink 2 signing; no key = off. With a key every frame out is signed with signing_link_id
  // and every frame in is verified: unsigned (unless accept_unsigned), wrongly signed and
  // replayed or stale frames are counted by reason and dropped before they are looked at.
  std::optional<mavlink::SigningKey> signing_key;
  std::uint8_t signing_link_id = 0;
  bool accept_unsigned = false;  // a migration aid: unsigned frames pass (counted), bad ones do not
  // The signing clock at the link's first call, in 10 µs ticks since 2015 (the caller reads the
  // wall clock once; the link advances it with the steady time it is given).
  std::uint64_t signing_start_timestamp = 0;

  // Pose checks, each source (ODOMETRY, LOCAL_POSITION_NED) against its own last accepted pose.
  // A pose whose autopilot stamp is older is refused, and so is one farther from it than
  // max_pose_jump_m + max_pose_speed_mps × (local time since it): an estimator glitch rather
  // than flight. The allowance grows with the gap, so after a real jump (an estimator
  // reset) the stream is taken again within (jump - max_pose_jump_m) / max_pose_speed_mps s, and
  // at once when ODOMETRY's reset_counter changes. After pose_timeout_s without a pose the stamp
  // order starts afresh (an autopilot reboot restarts its clock).
  double max_pose_jump_m = 2.0;
  double max_pose_speed_mps = 10.0;
  // Once a pose was accepted, this long without one holds the vehicle (goals paused) until poses
  // return.
  double pose_timeout_s = 0.5;
  // The sensor places its data with the autopilot's pose: no goal goes out before a first pose.
  // Off for the built-in simulator, which has poses of its own.
  bool require_pose = false;
  // A new goal goes out on the next poll() instead of waiting up to a period for its slot in
  // the stream; the stream's schedule then starts again from it. Never closer together than
  // min_setpoint_interval_s.
  bool immediate_goals = true;
  double min_setpoint_interval_s = 0.02;
};

// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const FcLinkConfig& config);

enum class PoseSource : std::uint8_t { kOdometry, kLocalPositionNed };

// The vehicle's pose in the planner's ENU frame.
struct VehiclePose {
  Eigen::Vector3d position_enu = Eigen::Vector3d::Zero();  // m
  double yaw_enu = 0.0;  // rad in (-π, π], counter-clockwise from east
  bool has_yaw = false;  // false for LOCAL_POSITION_NED until an ATTITUDE arrives
  // Body (FLU) to ENU: roll and pitch too, which a LiDAR's points need; level at yaw_enu
  // (identity without a yaw) when the autopilot gave only a heading.
  Eigen::Quaterniond orientation_enu = Eigen::Quaterniond::Identity();
  PoseSource source = PoseSource::kLocalPositionNed;
  TimePoint received{};          // local time of the datagram it came in
  std::uint64_t fc_time_us = 0;  // the autopilot's stamp (time_usec, or time_boot_ms × 1000)
  std::uint8_t reset_counter = 0;  // ODOMETRY's estimator reset count (0 for LOCAL_POSITION_NED)
};

// Why goals are not streamed; kNone while they are.
enum class HoldReason : std::uint8_t {
  kNone,
  kNoFc,          // no HEARTBEAT from the autopilot yet, or none for heartbeat_timeout_s
  kPoseLost,      // poses stopped for pose_timeout_s after there had been one
  kWaitingForPose,  // require_pose and no pose yet
  kOperator,      // the operator paused, stopped or has not started the mission
};
const char* toString(HoldReason reason) noexcept;

// Where the setpoint stream is sending the vehicle, in ENU.
struct Target {
  Eigen::Vector3d position_enu = Eigen::Vector3d::Zero();
  double yaw_enu = 0.0;
  bool has_yaw = true;  // a hold latched from a pose without yaw sends position only
  bool hold = false;    // true: holding where the vehicle was, no goal set
};

// A COMMAND_LONG addressed to us (or broadcast), kept for the operator-command handler.
struct CommandEvent {
  mavlink::CommandLong command;
  std::uint8_t from_sysid = 0;
  std::uint8_t from_compid = 0;
  TimePoint received{};
};

// Every input and output of the link, counted, for the status readout and log lines.
struct FcLinkCounters {
  mavlink::ParseCounters parse;      // datagrams, decoded frames, rejections by reason
  std::uint64_t foreign_frames = 0;  // decoded but neither from the FC nor a command for us
  // Verdicts on frames in (all kAccepted when signing is off). kUnsigned counts every unsigned
  // frame, those accept_unsigned let through included (unsigned_accepted).
  mavlink::SigningCounters signing;
  std::uint64_t unsigned_accepted = 0;  // accept_unsigned let an unsigned frame through
  std::uint64_t signing_failures = 0;   // a frame out that could not be signed (not sent)
  std::uint64_t fc_heartbeats = 0;
  std::uint64_t poses = 0;             // accepted ODOMETRY / LOCAL_POSITION_NED
  std::uint64_t poses_superseded = 0;  // LOCAL_POSITION_NED ignored while ODOMETRY streams
  std::uint64_t attitudes = 0;
  std::uint64_t poses_rejected_nonfinite = 0;  // NaN/inf position, yaw or quaternion
  std::uint64_t odometry_bad_frame = 0;        // ODOMETRY in a frame_id we cannot convert
  std::uint64_t commands = 0;
  std::uint64_t commands_dropped = 0;  // queue full, oldest dropped
  std::uint64_t commands_rejected_source = 0;  // for us, but neither from the FC nor a GCS
  std::uint64_t poses_rejected_time = 0;   // autopilot stamp older than the last accepted
  std::uint64_t poses_rejected_jump = 0;   // farther from the last pose than physically possible
  std::uint64_t pose_losses = 0;           // times the pose stream stopped (hold engaged)
  std::uint64_t fc_losses = 0;             // times the autopilot's HEARTBEAT stopped
  std::uint64_t setpoints_held = 0;        // setpoints sent as a hold while goals were paused
  std::uint64_t setpoints_rejected_nonfinite = 0;  // a setpoint that would carry NaN/inf: not sent
  std::uint64_t goals_rejected_nonfinite = 0;
  std::uint64_t status_dropped = 0;  // queue full, oldest dropped
  std::uint64_t acks_out = 0;
  std::uint64_t acks_dropped = 0;    // queue full, oldest dropped
  std::uint64_t heartbeats_out = 0;
  std::uint64_t setpoints_out = 0;
  std::uint64_t status_out = 0;
  std::uint64_t setpoints_skipped_no_pose = 0;  // neither goal nor pose yet: nothing safe to send
};

// One encoded frame ready for the socket.
struct OutgoingFrame {
  mavlink::FrameBuffer bytes{};
  std::size_t size = 0;
  std::uint32_t msgid = 0;
  bool carries_goal = false;  // a setpoint streaming the goal (not a hold)
  std::span<const std::uint8_t> view() const noexcept { return {bytes.data(), size}; }
};

// What one datagram held, for the caller's log line.
struct DatagramSummary {
  std::size_t frames = 0;
  std::size_t rejected = 0;
  std::optional<mavlink::RejectReason> first_reject;
};

// One MAVLink link to one autopilot: state in, streams out, driven by the caller's loop.
class FcLink {
 public:
  // Validates the config (throws std::invalid_argument); reserves every buffer it will use.
  explicit FcLink(FcLinkConfig config = {});

  // Decodes one datagram received at `now` and updates the FC state. Never throws on bad input.
  DatagramSummary onDatagram(std::span<const std::uint8_t> bytes, TimePoint now);

  // The frames due at `now`: HEARTBEAT at heartbeat_rate_hz, the setpoint at setpoint_rate_hz,
  // queued STATUSTEXT. The span is valid until the next poll(); allocates nothing.
  std::span<const OutgoingFrame> poll(TimePoint now);

  // Streams this goal from the next setpoint on. Non-finite input is refused (returns false,
  // counted) and the previous goal or hold stays.
  [[nodiscard]] bool setGoal(const Eigen::Vector3d& position_enu, double yaw_enu);
  // Holds where the vehicle is when the next setpoint goes out (latched, so it does not drift
  // along with the vehicle).
  void clearGoal();
  // Queues a STATUSTEXT (MAV_SEVERITY 0..7, higher is clamped to 7); text beyond 50 chars is cut.
  void sendStatus(std::uint8_t severity, std::string_view text);
  // The oldest COMMAND_LONG not yet taken.
  std::optional<CommandEvent> popCommand();
  // Queues the answer to a command; it goes out with the next poll(), signed like every other
  // frame of the link. The oldest is dropped when command_queue answers wait.
  void sendCommandAck(const mavlink::CommandAck& ack);

  const std::optional<VehiclePose>& pose() const noexcept { return pose_; }
  // The goal or the latched hold (the pause's hold while goals are held); nullopt while holding
  // with no pose yet.
  std::optional<Target> target() const;
  std::optional<TimePoint> lastFcHeartbeat() const noexcept { return last_fc_heartbeat_; }
  const std::optional<mavlink::Heartbeat>& fcHeartbeat() const noexcept { return fc_heartbeat_; }
  // True while the FC's last HEARTBEAT is at most heartbeat_timeout_s old.
  bool fcAlive(TimePoint now) const noexcept;
  // Why goals were held at the last poll() (kNone: streaming the goal).
  HoldReason holdReason() const noexcept { return hold_reason_; }
  // The operator's hold (pause, stop, not started): goals are held like a lost link's.
  void setOperatorHold(bool hold) noexcept { operator_hold_ = hold; }
  // SYS_STATUS battery_remaining (%) from the autopilot, when it sent one it knows.
  std::optional<int> battery() const noexcept { return battery_; }
  bool signingEnabled() const noexcept { return verifier_.enabled(); }
  FcLinkCounters counters() const noexcept;
  const FcLinkConfig& config() const noexcept { return config_; }

 private:
  void handleFrame(const mavlink::Frame& frame, TimePoint now);
  bool admit(const mavlink::Frame& frame, TimePoint now);
  bool commandSourceAllowed(std::uint8_t sysid, std::uint8_t compid) const noexcept;
  bool poseAcceptable(const VehiclePose& p);
  void acceptPose(const VehiclePose& p);
  void updateHold(TimePoint now);
  std::uint64_t signingNow(TimePoint now) const noexcept;
  // Encodes (and signs) one frame into out_; false, with nothing added, if it cannot be signed.
  template <class Msg>
  bool emit(const Msg& msg, TimePoint now);
  void onOdometry(const mavlink::Odometry& m, TimePoint now);
  void onLocalPosition(const mavlink::LocalPositionNed& m, TimePoint now);
  void onAttitude(const mavlink::Attitude& m);
  void emitHeartbeat(TimePoint now);
  void emitSetpoint(TimePoint now);
  static bool due(std::optional<TimePoint>& next, TimePoint now, std::chrono::nanoseconds period);

  FcLinkConfig config_;
  std::chrono::nanoseconds setpoint_period_;
  std::chrono::nanoseconds min_setpoint_interval_;
  std::chrono::nanoseconds heartbeat_period_;
  mavlink::DatagramParser parser_;
  mavlink::Sender sender_;
  FcLinkCounters counters_;

  std::optional<TimePoint> start_;  // first call: the origin of time_boot_ms
  std::optional<TimePoint> next_heartbeat_;
  std::optional<TimePoint> next_setpoint_;
  std::optional<TimePoint> last_odometry_;
  std::optional<TimePoint> last_fc_heartbeat_;
  std::optional<mavlink::Heartbeat> fc_heartbeat_;
  std::optional<VehiclePose> pose_;
  std::optional<double> attitude_yaw_enu_;
  std::optional<Eigen::Quaterniond> attitude_enu_;  // from ATTITUDE, body FLU to ENU
  std::optional<Target> goal_;
  std::optional<Target> hold_;
  std::optional<Target> paused_hold_;  // where the vehicle holds while goals are paused
  HoldReason hold_reason_ = HoldReason::kNone;
  bool operator_hold_ = false;
  bool goal_fresh_ = false;  // set by setGoal, cleared by the setpoint that carries it
  std::optional<TimePoint> last_setpoint_;
  std::optional<int> battery_;
  bool had_pose_ = false;
  bool fc_was_alive_ = false;
  bool pose_lost_ = false;
  std::optional<TimePoint> last_pose_;  // local time of the last accepted pose
  std::optional<VehiclePose> last_odometry_pose_;  // the stamp order is kept per source
  std::optional<VehiclePose> last_local_position_pose_;
  std::array<bool, 256> gcs_{};  // gcs_sysids as a lookup table

  mavlink::SignatureVerifier verifier_;  // disabled without a key
  std::optional<mavlink::LinkSigner> signer_;

  BoundedQueue<mavlink::StatusText> status_;
  BoundedQueue<CommandEvent> commands_;
  BoundedQueue<mavlink::CommandAck> acks_;
  std::vector<OutgoingFrame> out_;  // reserved at construction, refilled by each poll()
};

}  // namespace topex::fc
