#pragma once
// The operator's controls wired to the running daemon, from its main loop: commands from
// MAVLink COMMAND_LONG (answered with COMMAND_ACK) and the local control socket go through the
// operator state machine, whose state then holds the vehicle, sends it home over the graph or
// lets the planner explore; the status readout and a periodic STATUSTEXT summary tell a person
// what it is doing. Not for a real-time thread: it allocates and makes system calls.

#include "topex/daemon/control_socket.hpp"
#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/fc_link_thread.hpp"
#include "topex/daemon/operator_control.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/daemon/sim_sensor.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"

#include <spdlog/logger.h>

#include <memory>
#include <optional>
#include <string>

namespace topex::daemon {

class OperatorLoop {
 public:
  // Opens the control socket (ControlSocketError when an explicitly configured one cannot be
  // served; the default path is skipped with a warning when its folder does not exist).
  // Everything passed outlives this; `sim` may be null.
  OperatorLoop(const DaemonConfig& config, Pipeline& pipeline, FcLinkThread& link, SimSensor* sim,
               const rt::DeadlineMonitor& monitor, std::shared_ptr<spdlog::logger> logger,
               rt::TimePoint t0);

  // Once per main-loop round.
  void tick(rt::TimePoint now);
  OperatorStatus status(rt::TimePoint now) const;
  OperatorState state() const noexcept { return control_.state(); }
  const std::string& socketPath() const noexcept { return socket_path_; }
  std::optional<ControlSocketCounters> socketCounters() const;

 private:
  void apply(OperatorState before);
  void tell(std::uint8_t severity, const std::string& text);
  std::optional<Eigen::Vector3d> position() const;

  const DaemonConfig& config_;
  Pipeline& pipeline_;
  FcLinkThread& link_;
  SimSensor* sim_;
  const rt::DeadlineMonitor& monitor_;
  std::shared_ptr<spdlog::logger> logger_;
  rt::TimePoint t0_;
  OperatorControl control_;
  std::optional<ControlSocket> socket_;
  std::string socket_path_;
  std::optional<rt::TimePoint> next_summary_;
  bool home_requested_ = false;
};

}  // namespace topex::daemon
