#include "ctl_command.hpp"

#include "topex/daemon/control_socket.hpp"

#include <fmt/core.h>

#include <cstdio>
#include <stdexcept>

namespace topex {

void addCtlCommand(CLI::App& app, CtlOptions& options) {
  CLI::App* ctl = app.add_subcommand("ctl", "Send an operator command to the running topexd");
  ctl->add_option("command", options.command, "start | pause | resume | home | stop | status")
      ->required()
      ->check(CLI::IsMember({"start", "pause", "resume", "home", "stop", "status"}));
  ctl->add_option("--socket", options.socket,
                  "the daemon's control socket (default: $XDG_RUNTIME_DIR/topexd.sock, else "
                  "/run/topexd/control.sock)");
  ctl->add_option("--timeout", options.timeout_ms, "ms to wait for the answer")
      ->check(CLI::Range(1, 600000));
  ctl->add_flag("--json", options.json, "print the daemon's answer as JSON");
}

CtlOutcome ctl(const CtlOptions& options) {
  CtlOutcome outcome;
  const std::string path =
      options.socket.empty() ? daemon::defaultControlSocketPath() : options.socket;
  nlohmann::json reply;
  try {
    reply = daemon::sendControlRequest(path, {{"command", options.command}}, options.timeout_ms);
  } catch (const daemon::ControlClientError& e) {
    outcome.exit_code = kCtlUnreachable;
    outcome.err = fmt::format("topex ctl: {}\n", e.what());
    return outcome;
  }
  if (options.json) outcome.out = reply.dump(2) + "\n";

  if (!reply.value("ok", false)) {
    outcome.exit_code = kCtlRefused;
    const auto error = reply.find("error");
    outcome.err = fmt::format("topex ctl: {} (from topexd on {})\n",
                              error != reply.end() && error->is_string()
                                  ? error->get<std::string>()
                                  : std::string("an error without a reason"),
                              path);
    return outcome;
  }
  const bool accepted = reply.value("accepted", false);
  outcome.exit_code = accepted ? kCtlAccepted : kCtlRefused;
  const std::string reason = reply.value("reason", std::string());
  const std::string state = reply.value("state", std::string("?"));
  if (!accepted) {
    outcome.err = fmt::format("topex ctl: {} (state: {})\n", reason, state);
    return outcome;
  }
  if (options.json) return outcome;
  if (options.command == "status") {
    const auto status = reply.find("status");
    if (status == reply.end()) {
      outcome.exit_code = kCtlRefused;
      outcome.err = "topex ctl: the daemon's status answer has no status object\n";
      return outcome;
    }
    try {
      outcome.out = daemon::formatStatus(daemon::statusFromJson(*status));
    } catch (const std::invalid_argument& e) {
      outcome.exit_code = kCtlRefused;
      outcome.err = fmt::format("topex ctl: unreadable status from topexd: {}\n", e.what());
    }
    return outcome;
  }
  outcome.out = fmt::format("{} (state: {})\n", reason, state);
  return outcome;
}

int runCtl(const CtlOptions& options) {
  const CtlOutcome outcome = ctl(options);
  std::fputs(outcome.out.c_str(), stdout);
  std::fputs(outcome.err.c_str(), stderr);
  return outcome.exit_code;
}

}  // namespace topex
