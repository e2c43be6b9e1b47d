#pragma once
// `topex ctl start|pause|resume|home|stop|status`: one request to the running daemon over its
// control socket (docs/control-socket.md), the answer printed.

#include <CLI/CLI.hpp>

#include <string>

namespace topex {

struct CtlOptions {
  std::string command;  // start | pause | resume | home | stop | status
  std::string socket;   // empty: the daemon's default path
  int timeout_ms = 3000;
  bool json = false;    // print the daemon's JSON answer as it came
};

// Exit codes: 0 accepted, 1 refused (or an error answer), 2 bad arguments, 3 the daemon could
// not be reached (not running, permission denied, no answer).
inline constexpr int kCtlAccepted = 0;
inline constexpr int kCtlRefused = 1;
inline constexpr int kCtlUnreachable = 3;

struct CtlOutcome {
  int exit_code = kCtlUnreachable;
  std::string out;  // for stdout
  std::string err;  // for stderr
};

void addCtlCommand(CLI::App& app, CtlOptions& options);
// Sends the request and renders the answer; prints nothing itself.
CtlOutcome ctl(const CtlOptions& options);
// ctl() printed; returns the exit code.
int runCtl(const CtlOptions& options);

}  // namespace topex
