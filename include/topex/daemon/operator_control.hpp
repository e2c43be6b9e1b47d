#pragma once
// The operator's controls as a plain state machine: commands (from MAVLink COMMAND_LONG or the
// control socket) and the time come in as arguments, an accepted/refused answer and the state the
// daemon must act on come out. No threads, sockets or clocks of its own.
//
//   waiting ──start──► exploring ◄──resume── paused ──resume──► returning_home ──arrived──► home
//      │                  │  ▲                 ▲  ▲                 │   ▲
//      │                  │  └─────pause───────┘  └──────pause──────┘   │
//      │                  └──home / time budget / battery / complete────┘
//   any state ──stop──► stopped (holding; only home and status are served from here)

#include "topex/fc/fc_link.hpp"
#include "topex/mavlink/frame.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"

#include <Eigen/Core>

#include <chrono>
#include <cstdint>
#include <optional>
#include <string>
#include <string_view>

namespace topex::daemon {

using OperatorClock = std::chrono::steady_clock;
using OperatorTime = OperatorClock::time_point;

enum class OperatorState : std::uint8_t {
  kWaiting,        // daemon up, not exploring yet (operator.wait_for_start)
  kExploring,      // the planner picks the goals
  kPaused,         // holding position; resume goes back to what was paused
  kReturningHome,  // flying the home path over the topological graph
  kHome,           // holding at the start position
  kStopped,        // holding where the vehicle is; the mission is over
};

enum class OperatorCommand : std::uint8_t { kStart, kPause, kResume, kHome, kStop, kStatus };

// Why the vehicle is going (or went) home.
enum class HomeReason : std::uint8_t { kNone, kOperator, kTimeBudget, kBattery, kComplete };

// Stable snake_case names, used on the socket and in log lines ("returning_home", "pause", ...).
const char* toString(OperatorState state) noexcept;
const char* toString(OperatorCommand command) noexcept;
const char* toString(HomeReason reason) noexcept;
std::optional<OperatorState> parseOperatorState(std::string_view name) noexcept;
std::optional<OperatorCommand> parseOperatorCommand(std::string_view name) noexcept;

// What the daemon does in each state: run the planner, fly the home path, or hold position.
bool plannerActive(OperatorState state) noexcept;  // exploring
bool flyingHome(OperatorState state) noexcept;     // returning_home
bool holdingPosition(OperatorState state) noexcept;  // waiting, paused, home, stopped

struct OperatorParams {
  bool wait_for_start = true;           // false: exploring as soon as the daemon is up
  double mission_time_budget_s = 0.0;   // 0: none. Counted from start, pauses included (the
                                        // vehicle hovers, and spends battery, while paused)
  int battery_return_percent = 0;       // 0: off. Home at or below this SYS_STATUS
                                        // battery_remaining; start is refused there too
  bool home_when_complete = true;       // exploration complete → return home
  double home_reached_distance = 1.0;   // m, within this of the start counts as home
};

// Throws std::invalid_argument naming the field when a value is out of range.
void validate(const OperatorParams& params);

// MAV_RESULT values used in COMMAND_ACK.
inline constexpr std::uint8_t kMavResultAccepted = 0;
inline constexpr std::uint8_t kMavResultTemporarilyRejected = 1;  // wrong state, may work later
inline constexpr std::uint8_t kMavResultDenied = 2;  // will not work (stopped, battery)
inline constexpr std::uint8_t kMavResultUnsupported = 3;
inline constexpr std::uint8_t kMavResultFailed = 4;

// The answer to one command.
struct CommandResult {
  bool accepted = false;
  std::uint8_t mav_result = kMavResultDenied;
  std::string reason;  // e.g. "resume refused: not paused", "pause accepted"
  OperatorState state = OperatorState::kWaiting;  // after the command
  bool changed = false;  // the state changed
};

// A change the state machine made on its own (time budget, battery, arrival, completion).
struct OperatorTransition {
  OperatorState from = OperatorState::kWaiting;
  OperatorState to = OperatorState::kWaiting;
  std::string reason;  // e.g. "battery 19% at or below 20%: returning home"
};

class OperatorControl {
 public:
  // Validates the params (throws std::invalid_argument). Starts in waiting, or in exploring
  // (mission clock started at `now`) when wait_for_start is false.
  OperatorControl(const OperatorParams& params, OperatorTime now);

  // Applies one command at `now`. A repeated command whose state already holds (pause while
  // paused, home while returning home, ...) is accepted without a change, so a ground station
  // that resends after a lost COMMAND_ACK sees success.
  CommandResult handle(OperatorCommand command, OperatorTime now);

  // SYS_STATUS battery_remaining, % (-1: the autopilot does not know). Values outside -1..100 are
  // ignored. Checked against the threshold on the next update().
  void onBattery(int battery_remaining);
  void onSysStatus(const mavlink::SysStatus& status) { onBattery(status.battery_remaining); }
  // The planner found no frontier left.
  void onExplorationComplete() { complete_ = true; }

  // Once per loop with the vehicle's position (ENU) when known: latches the start position as
  // the first position seen while exploring, applies the time budget, the battery rule and
  // completion, and notices arrival home. Returns the change it made, if any.
  std::optional<OperatorTransition> update(OperatorTime now,
                                           const std::optional<Eigen::Vector3d>& position);

  // The daemon may set the start position itself (a takeoff point); otherwise update() latches it.
  void setHome(const Eigen::Vector3d& home) { home_ = home; }

  OperatorState state() const noexcept { return state_; }
  HomeReason homeReason() const noexcept { return home_reason_; }
  const std::optional<Eigen::Vector3d>& home() const noexcept { return home_; }
  std::optional<int> battery() const noexcept { return battery_; }
  // Seconds since start; 0 before it.
  double missionTime(OperatorTime now) const noexcept;
  // Seconds left of the budget; nullopt without a budget.
  std::optional<double> budgetRemaining(OperatorTime now) const noexcept;
  const OperatorParams& params() const noexcept { return params_; }

 private:
  CommandResult accept(OperatorState to, std::string reason);
  CommandResult refuse(std::uint8_t mav_result, std::string reason) const;
  bool batteryLow() const noexcept;
  void goHome(HomeReason reason);

  OperatorParams params_;
  OperatorState state_ = OperatorState::kWaiting;
  OperatorState paused_from_ = OperatorState::kExploring;
  HomeReason home_reason_ = HomeReason::kNone;
  std::optional<OperatorTime> started_;
  std::optional<Eigen::Vector3d> home_;
  std::optional<int> battery_;
  bool complete_ = false;
};

// ---- MAVLink COMMAND_LONG ------------------------------------------------------------------

// MAV_CMD values served. Stop has no standard command: topex takes MAV_CMD_USER_1, which the
// common dialect reserves for user-defined use, with no parameters.
inline constexpr std::uint16_t kMavCmdNavReturnToLaunch = 20;
inline constexpr std::uint16_t kMavCmdDoPauseContinue = 193;  // param1: 0 pause, 1 continue
inline constexpr std::uint16_t kMavCmdMissionStart = 300;
inline constexpr std::uint16_t kMavCmdUser1Stop = 31010;

// The operator command a COMMAND_LONG stands for; without one, the MAV_RESULT to answer
// (UNSUPPORTED for a command we do not serve, DENIED for a bad parameter) and why.
struct MappedCommand {
  std::optional<OperatorCommand> command;
  std::uint8_t mav_result = kMavResultUnsupported;
  std::string reason;
};
MappedCommand mapCommandLong(const mavlink::CommandLong& command);

// Maps and applies one COMMAND_LONG; the result's mav_result goes into the COMMAND_ACK.
CommandResult handleCommandLong(OperatorControl& control, const mavlink::CommandLong& command,
                                OperatorTime now);

// The COMMAND_ACK answering `event`, addressed back to its sender.
mavlink::CommandAck makeCommandAck(const fc::CommandEvent& event, const CommandResult& result);
// Encodes that COMMAND_ACK, unsigned, with `sender`'s next sequence number; returns the frame
// size. On the daemon's link, hand makeCommandAck()'s ACK to FcLink::sendCommandAck() instead:
// it goes out signed (when the link signs) and in the component's one sequence.
std::size_t encodeCommandAck(const fc::CommandEvent& event, const CommandResult& result,
                             mavlink::Sender& sender, mavlink::FrameBuffer& out) noexcept;

// ---- Status readout ------------------------------------------------------------------------

// What `status` reports: the daemon fills it from the state machine, the pipeline's stats and
// the link; the control socket carries it as JSON (see control_socket.hpp).
struct OperatorStatus {
  OperatorState state = OperatorState::kWaiting;
  HomeReason home_reason = HomeReason::kNone;
  std::string planner_status;  // the pipeline's: starting | exploring | complete
  std::string planner_mode;    // local | global | global-uncertain | home | ""
  std::optional<Eigen::Vector3d> position;  // ENU, m
  std::optional<double> yaw;                // ENU, rad
  std::optional<Eigen::Vector3d> home;
  std::optional<Eigen::Vector3d> goal;
  double explored_volume_m3 = 0.0;   // known free volume in the planner's map
  std::optional<double> coverage;    // fraction of the reachable volume, when known (simulator)
  int coverage_nodes = 0;
  int frontier_nodes = 0;
  int graph_edges = -1;  // -1: not counted
  double mission_time_s = 0.0;
  std::optional<double> budget_remaining_s;
  std::optional<int> battery_percent;
  bool fc_alive = false;
  std::uint64_t deadline_misses = 0;
  std::uint64_t drops = 0;  // ring drops, all edges
  std::uint64_t shed = 0;   // scans skipped or thinned on purpose
  double uptime_s = 0.0;

  bool operator==(const OperatorStatus&) const = default;
};

// A multi-line readout for a person.
std::string formatStatus(const OperatorStatus& status);

}  // namespace topex::daemon
