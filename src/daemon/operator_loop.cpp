#include "topex/daemon/operator_loop.hpp"

#include "topex/mavlink/enums.hpp"

#include <fmt/core.h>

#include <chrono>
#include <filesystem>

namespace topex::daemon {

namespace mav = topex::mavlink;

namespace {

OperatorParams operatorParams(const DaemonConfig& c) {
  OperatorParams p;
  p.wait_for_start = c.wait_for_start;
  p.mission_time_budget_s = c.mission_time_budget_s;
  p.battery_return_percent = c.battery_return_percent;
  p.home_when_complete = c.home_when_complete;
  p.home_reached_distance = c.home_reached_distance;
  return p;
}

// The operator clock is the steady clock, as the pipeline's is.
OperatorTime toOperator(rt::TimePoint t) {
  return OperatorTime(std::chrono::duration_cast<OperatorClock::duration>(t.time_since_epoch()));
}

}  // namespace

OperatorLoop::OperatorLoop(const DaemonConfig& config, Pipeline& pipeline, FcLinkThread& link,
                           SimSensor* sim, const rt::DeadlineMonitor& monitor,
                           std::shared_ptr<spdlog::logger> logger, rt::TimePoint t0)
    : config_(config),
      pipeline_(pipeline),
      link_(link),
      sim_(sim),
      monitor_(monitor),
      logger_(std::move(logger)),
      t0_(t0),
      control_(operatorParams(config), toOperator(t0)) {
  ControlSocketParams sp;
  sp.path = config.control_socket.empty() ? defaultControlSocketPath() : config.control_socket;
  sp.group = config.control_group;
  const std::filesystem::path dir = std::filesystem::path(sp.path).parent_path();
  if (config.control_socket.empty() && !dir.empty() && !std::filesystem::is_directory(dir)) {
    logger_->warn("control socket {} not served: {} does not exist (set daemon.control_socket or "
                  "--control-socket, or XDG_RUNTIME_DIR)",
                  sp.path, dir.string());
  } else {
    socket_.emplace(sp);
    socket_path_ = socket_->path();
  }
  apply(OperatorState::kWaiting);
}

std::optional<Eigen::Vector3d> OperatorLoop::position() const {
  if (const auto p = link_.position()) return p;
  if (sim_ != nullptr) return sim_->position();
  return std::nullopt;
}

void OperatorLoop::tell(std::uint8_t severity, const std::string& text) {
  logger_->info("operator: {}", text);
  link_.post(severity, "topex: " + text);
}

void OperatorLoop::tick(rt::TimePoint now) {
  const OperatorTime t = toOperator(now);
  const OperatorState before = control_.state();

  fc::CommandEvent event;
  while (link_.takeCommand(event)) {
    const CommandResult r = handleCommandLong(control_, event.command, t);
    link_.answerCommand(makeCommandAck(event, r));
    logger_->info("operator: COMMAND_LONG {} from {}/{}: {}", event.command.command, event.from_sysid,
                  event.from_compid, r.reason);
  }
  if (socket_) {
    for (const ControlRequest& req : socket_->poll(t)) {
      const CommandResult r = control_.handle(req.command, t);
      if (req.command == OperatorCommand::kStatus) {
        const OperatorStatus s = status(now);
        socket_->answer(req, r, &s);
      } else {
        socket_->answer(req, r);
        logger_->info("operator: {} from the control socket: {}", toString(req.command), r.reason);
      }
    }
  }
  if (const auto b = link_.battery()) control_.onBattery(*b);
  if (pipeline_.stats().status == "complete") control_.onExplorationComplete();
  if (const auto change = control_.update(t, position())) {
    logger_->info("operator: {} -> {}: {}", toString(change->from), toString(change->to),
                  change->reason);
  }
  if (control_.state() != before) apply(before);

  if (config_.status_summary_period_s > 0.0) {
    if (!next_summary_) {
      next_summary_ = now + std::chrono::duration_cast<rt::Duration>(
                                std::chrono::duration<double>(config_.status_summary_period_s));
    } else if (now >= *next_summary_) {
      *next_summary_ += std::chrono::duration_cast<rt::Duration>(
          std::chrono::duration<double>(config_.status_summary_period_s));
      const OperatorStatus s = status(now);
      // One line a ground station shows whole: state, graph, misses (50 characters at most).
      link_.post(mav::kSeverityInfo,
                 fmt::format("topex: {} {:.0f}s g{} m{} d{}", toString(s.state), s.mission_time_s,
                             s.coverage_nodes + s.frontier_nodes, s.deadline_misses, s.drops));
    }
  }
}

void OperatorLoop::apply(OperatorState before) {
  const OperatorState now = control_.state();
  const bool hold = holdingPosition(now);
  link_.setOperatorHold(hold);
  if (sim_ != nullptr) sim_->setHold(hold);
  const bool home = flyingHome(now);
  if (home && !home_requested_) {
    pipeline_.requestHome(control_.home());
    home_requested_ = true;
  } else if (!home && home_requested_) {
    pipeline_.requestHome(std::nullopt);
    home_requested_ = false;
  }
  if (now != before) {
    tell(now == OperatorState::kReturningHome ? mav::kSeverityNotice : mav::kSeverityInfo,
         fmt::format("{}{}", toString(now),
                     now == OperatorState::kReturningHome
                         ? fmt::format(" ({})", toString(control_.homeReason()))
                         : std::string()));
  }
}

OperatorStatus OperatorLoop::status(rt::TimePoint now) const {
  const OperatorTime t = toOperator(now);
  const PipelineStats p = pipeline_.stats();
  const rt::MonitorReport m = monitor_.snapshot();
  OperatorStatus s;
  s.state = control_.state();
  s.home_reason = control_.homeReason();
  s.planner_status = p.status;
  s.planner_mode = p.mode;
  s.position = position();
  s.yaw = link_.yaw();
  s.home = control_.home();
  s.goal = p.goal;
  if (sim_ != nullptr) {
    const SimStats sim = sim_->stats();
    s.explored_volume_m3 = sim.explored_m3;
    s.coverage = sim.coverage;
  }
  s.coverage_nodes = p.coverage_nodes;
  s.frontier_nodes = p.frontier_nodes;
  s.graph_edges = p.graph_edges;
  s.mission_time_s = control_.missionTime(t);
  s.budget_remaining_s = control_.budgetRemaining(t);
  s.battery_percent = control_.battery();
  s.fc_alive = link_.fcAlive();
  s.deadline_misses = totalMisses(m);
  for (const RingStats& r : p.rings) s.drops += r.drops;
  s.shed = p.shed + p.degraded;
  s.uptime_s = std::chrono::duration<double>(now - t0_).count();
  return s;
}

std::optional<ControlSocketCounters> OperatorLoop::socketCounters() const {
  if (!socket_) return std::nullopt;
  return socket_->counters();
}

}  // namespace topex::daemon
