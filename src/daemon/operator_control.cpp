#include "topex/daemon/operator_control.hpp"

#include <fmt/format.h>

#include <array>
#include <cmath>
#include <numbers>
#include <stdexcept>
#include <utility>

namespace topex::daemon {

namespace {

constexpr std::array<const char*, 6> kStateNames{"waiting",        "exploring", "paused",
                                                 "returning_home", "home",      "stopped"};
constexpr std::array<const char*, 6> kCommandNames{"start", "pause", "resume",
                                                   "home",  "stop",  "status"};
constexpr std::array<const char*, 5> kHomeReasonNames{"none", "operator", "time_budget",
                                                      "battery", "complete"};

template <class Enum, std::size_t N>
std::optional<Enum> parseName(const std::array<const char*, N>& names, std::string_view name) {
  for (std::size_t i = 0; i < N; ++i) {
    if (name == names[i]) return static_cast<Enum>(i);
  }
  return std::nullopt;
}

}  // namespace

const char* toString(OperatorState state) noexcept {
  return kStateNames.at(static_cast<std::size_t>(state));
}
const char* toString(OperatorCommand command) noexcept {
  return kCommandNames.at(static_cast<std::size_t>(command));
}
const char* toString(HomeReason reason) noexcept {
  return kHomeReasonNames.at(static_cast<std::size_t>(reason));
}
std::optional<OperatorState> parseOperatorState(std::string_view name) noexcept {
  return parseName<OperatorState>(kStateNames, name);
}
std::optional<OperatorCommand> parseOperatorCommand(std::string_view name) noexcept {
  return parseName<OperatorCommand>(kCommandNames, name);
}

bool plannerActive(OperatorState state) noexcept { return state == OperatorState::kExploring; }
bool flyingHome(OperatorState state) noexcept { return state == OperatorState::kReturningHome; }
bool holdingPosition(OperatorState state) noexcept {
  return !plannerActive(state) && !flyingHome(state);
}

void validate(const OperatorParams& p) {
  auto fail = [](const char* what) { throw std::invalid_argument(what); };
  if (!std::isfinite(p.mission_time_budget_s) || p.mission_time_budget_s < 0.0) {
    fail("mission_time_budget_s must be finite and >= 0 (0: no budget)");
  }
  if (p.battery_return_percent < 0 || p.battery_return_percent > 100) {
    fail("battery_return_percent must be in 0..100 (0: off)");
  }
  if (!std::isfinite(p.home_reached_distance) || p.home_reached_distance <= 0.0) {
    fail("home_reached_distance must be finite and > 0");
  }
}

OperatorControl::OperatorControl(const OperatorParams& params, OperatorTime now) : params_(params) {
  validate(params_);
  if (!params_.wait_for_start) {
    state_ = OperatorState::kExploring;
    started_ = now;
  }
}

CommandResult OperatorControl::accept(OperatorState to, std::string reason) {
  CommandResult r;
  r.accepted = true;
  r.mav_result = kMavResultAccepted;
  r.reason = std::move(reason);
  r.changed = to != state_;
  state_ = to;
  r.state = state_;
  return r;
}

CommandResult OperatorControl::refuse(std::uint8_t mav_result, std::string reason) const {
  CommandResult r;
  r.accepted = false;
  r.mav_result = mav_result;
  r.reason = std::move(reason);
  r.state = state_;
  return r;
}

bool OperatorControl::batteryLow() const noexcept {
  return params_.battery_return_percent > 0 && battery_ && *battery_ >= 0 &&
         *battery_ <= params_.battery_return_percent;
}

void OperatorControl::goHome(HomeReason reason) {
  home_reason_ = reason;
  state_ = OperatorState::kReturningHome;
}

CommandResult OperatorControl::handle(OperatorCommand command, OperatorTime now) {
  using S = OperatorState;
  const S s = state_;
  const std::string name = toString(command);
  auto refused = [&](std::uint8_t result, std::string_view why) {
    return refuse(result, fmt::format("{} refused: {}", name, why));
  };
  switch (command) {
    case OperatorCommand::kStatus:
      return accept(s, fmt::format("status: {}", toString(s)));

    case OperatorCommand::kStart:
      if (s == S::kExploring) return accept(s, "start accepted: already exploring");
      if (s == S::kStopped) return refused(kMavResultDenied, "stopped");
      if (s == S::kPaused) return refused(kMavResultTemporarilyRejected, "paused (send resume)");
      if (s != S::kWaiting) return refused(kMavResultTemporarilyRejected, toString(s));
      if (batteryLow()) {
        return refused(kMavResultDenied, fmt::format("battery {}% at or below {}%", *battery_,
                                                     params_.battery_return_percent));
      }
      started_ = now;
      return accept(S::kExploring, "start accepted: exploring");

    case OperatorCommand::kPause:
      if (s == S::kPaused) return accept(s, "pause accepted: already paused");
      if (s != S::kExploring && s != S::kReturningHome) {
        return refused(kMavResultTemporarilyRejected,
                       fmt::format("not exploring or returning home ({})", toString(s)));
      }
      paused_from_ = s;
      return accept(S::kPaused, fmt::format("pause accepted: holding ({} paused)", toString(s)));

    case OperatorCommand::kResume:
      if (s == S::kExploring || s == S::kReturningHome) {
        return accept(s, fmt::format("resume accepted: already {}", toString(s)));
      }
      if (s != S::kPaused) return refused(kMavResultTemporarilyRejected, "not paused");
      return accept(paused_from_, fmt::format("resume accepted: {}", toString(paused_from_)));

    case OperatorCommand::kHome:
      if (s == S::kReturningHome) return accept(s, "home accepted: already returning home");
      if (s == S::kHome) return accept(s, "home accepted: already home");
      if (s == S::kWaiting) return refused(kMavResultTemporarilyRejected, "not started");
      if (!home_) return refused(kMavResultFailed, "no start position known");
      home_reason_ = HomeReason::kOperator;
      return accept(S::kReturningHome, "home accepted: returning home");

    case OperatorCommand::kStop:
      if (s == S::kStopped) return accept(s, "stop accepted: already stopped");
      return accept(S::kStopped, "stop accepted: holding, mission over");
  }
  return refuse(kMavResultUnsupported, "unknown command");
}

void OperatorControl::onBattery(int battery_remaining) {
  if (battery_remaining < -1 || battery_remaining > 100) return;
  if (battery_remaining == -1) {
    battery_.reset();
    return;
  }
  battery_ = battery_remaining;
}

std::optional<OperatorTransition> OperatorControl::update(
    OperatorTime now, const std::optional<Eigen::Vector3d>& position) {
  using S = OperatorState;
  const S from = state_;
  if (position && position->allFinite() && !home_ && from == S::kExploring) home_ = *position;

  auto changed = [&](std::string reason) {
    return std::optional<OperatorTransition>{OperatorTransition{from, state_, std::move(reason)}};
  };
  // The automatic returns apply while paused too: a low battery outranks the operator's hold.
  if ((from == S::kExploring || from == S::kPaused) && home_) {
    if (batteryLow()) {
      goHome(HomeReason::kBattery);
      return changed(fmt::format("battery {}% at or below {}%: returning home", *battery_,
                                 params_.battery_return_percent));
    }
    if (const std::optional<double> left = budgetRemaining(now); left && *left <= 0.0) {
      goHome(HomeReason::kTimeBudget);
      return changed(fmt::format("mission time budget {:.0f} s spent: returning home",
                                 params_.mission_time_budget_s));
    }
  }
  if (from == S::kExploring && complete_ && params_.home_when_complete && home_) {
    goHome(HomeReason::kComplete);
    return changed("exploration complete: returning home");
  }
  if (from == S::kReturningHome && home_ && position &&
      (*position - *home_).norm() <= params_.home_reached_distance) {
    state_ = S::kHome;
    return changed("home reached: holding at the start");
  }
  return std::nullopt;
}

double OperatorControl::missionTime(OperatorTime now) const noexcept {
  if (!started_) return 0.0;
  return std::chrono::duration<double>(now - *started_).count();
}

std::optional<double> OperatorControl::budgetRemaining(OperatorTime now) const noexcept {
  if (params_.mission_time_budget_s <= 0.0) return std::nullopt;
  return params_.mission_time_budget_s - missionTime(now);
}

// ---- MAVLink ---------------------------------------------------------------------------------

MappedCommand mapCommandLong(const mavlink::CommandLong& c) {
  MappedCommand m;
  switch (c.command) {
    case kMavCmdMissionStart:
      m.command = OperatorCommand::kStart;
      break;
    case kMavCmdNavReturnToLaunch:
      m.command = OperatorCommand::kHome;
      break;
    case kMavCmdUser1Stop:
      m.command = OperatorCommand::kStop;
      break;
    case kMavCmdDoPauseContinue:
      if (c.param1 == 0.0F) {
        m.command = OperatorCommand::kPause;
      } else if (c.param1 == 1.0F) {
        m.command = OperatorCommand::kResume;
      } else {
        m.mav_result = kMavResultDenied;
        m.reason = fmt::format("DO_PAUSE_CONTINUE param1 must be 0 or 1, got {}", c.param1);
      }
      break;
    default:
      m.mav_result = kMavResultUnsupported;
      m.reason = fmt::format("command {} unsupported", c.command);
      break;
  }
  return m;
}

CommandResult handleCommandLong(OperatorControl& control, const mavlink::CommandLong& command,
                                OperatorTime now) {
  const MappedCommand mapped = mapCommandLong(command);
  if (mapped.command) return control.handle(*mapped.command, now);
  CommandResult r;
  r.accepted = false;
  r.mav_result = mapped.mav_result;
  r.reason = mapped.reason;
  r.state = control.state();
  return r;
}

mavlink::CommandAck makeCommandAck(const fc::CommandEvent& event, const CommandResult& result) {
  mavlink::CommandAck ack;
  ack.command = event.command.command;
  ack.result = result.mav_result;
  ack.target_system = event.from_sysid;
  ack.target_component = event.from_compid;
  return ack;
}

std::size_t encodeCommandAck(const fc::CommandEvent& event, const CommandResult& result,
                             mavlink::Sender& sender, mavlink::FrameBuffer& out) noexcept {
  return sender.encode(makeCommandAck(event, result), out);
}

// ---- Status ----------------------------------------------------------------------------------

namespace {

std::string vec(const std::optional<Eigen::Vector3d>& v) {
  if (!v) return "unknown";
  return fmt::format("({:.1f}, {:.1f}, {:.1f})", v->x(), v->y(), v->z());
}

}  // namespace

std::string formatStatus(const OperatorStatus& s) {
  std::string out;
  auto line = [&](std::string_view key, const std::string& value) {
    out += fmt::format("{:<17}{}\n", key, value);
  };
  std::string state = toString(s.state);
  if (s.home_reason != HomeReason::kNone &&
      (s.state == OperatorState::kReturningHome || s.state == OperatorState::kHome)) {
    state += fmt::format(" ({})", toString(s.home_reason));
  }
  line("state", state);
  std::string planner = s.planner_status.empty() ? std::string("-") : s.planner_status;
  if (!s.planner_status.empty() && !s.planner_mode.empty()) planner += ", " + s.planner_mode;
  line("planner", planner);
  std::string pose = vec(s.position);
  if (s.position && s.yaw) {
    pose += fmt::format(" m ENU, yaw {:.0f} deg", *s.yaw * 180.0 / std::numbers::pi);
  }
  line("position", pose);
  line("home", vec(s.home));
  line("goal", s.goal ? vec(s.goal) : std::string("none"));
  std::string explored = fmt::format("{:.0f} m3 known free", s.explored_volume_m3);
  if (s.coverage) explored += fmt::format(", coverage {:.1f} %", *s.coverage * 100.0);
  line("explored", explored);
  std::string graph = fmt::format("{} coverage nodes, {} frontier nodes", s.coverage_nodes,
                                  s.frontier_nodes);
  if (s.graph_edges >= 0) graph += fmt::format(", {} edges", s.graph_edges);
  line("graph", graph);
  std::string time = fmt::format("{:.0f} s", s.mission_time_s);
  if (s.budget_remaining_s) {
    time += fmt::format(" ({:.0f} s of budget left)", *s.budget_remaining_s);
  }
  line("mission time", time);
  line("battery", s.battery_percent ? fmt::format("{} %", *s.battery_percent) : "unknown");
  line("autopilot", s.fc_alive ? "alive" : "not heard");
  line("deadline misses", fmt::format("{}", s.deadline_misses));
  line("drops", fmt::format("{} ring drops, {} shed", s.drops, s.shed));
  line("uptime", fmt::format("{:.0f} s", s.uptime_s));
  return out;
}

}  // namespace topex::daemon
