// `topex ctl` against a control socket served in-process, and the built binary's exit codes.

#include "ctl_command.hpp"

#include "topex/daemon/control_socket.hpp"

#include <gtest/gtest.h>

#include <sys/wait.h>
#include <unistd.h>

#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <string>
#include <thread>

namespace topex {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using daemon::OperatorClock;

class TempDir {
 public:
  TempDir() {
    std::string tmpl = (fs::temp_directory_path() / "topex-ctl-app-XXXXXX").string();
    path_ = ::mkdtemp(tmpl.data());
  }
  ~TempDir() { fs::remove_all(path_); }
  std::string file(const char* name) const { return (path_ / name).string(); }

 private:
  fs::path path_;
};

// The daemon's side: the socket polled from a thread, commands applied to a state machine, and a
// status the daemon would have filled.
class FakeDaemon {
 public:
  explicit FakeDaemon(const std::string& path)
      : socket_(params(path)), control_({}, OperatorClock::now()), thread_([this] { run(); }) {}
  ~FakeDaemon() {
    done_ = true;
    thread_.join();
  }

 private:
  static daemon::ControlSocketParams params(const std::string& path) {
    daemon::ControlSocketParams p;
    p.path = path;
    return p;
  }
  void run() {
    while (!done_) {
      const auto now = OperatorClock::now();
      control_.update(now, Eigen::Vector3d(2, 3, 1.5));
      for (const daemon::ControlRequest& r : socket_.poll(now)) {
        const daemon::CommandResult result = control_.handle(r.command, now);
        daemon::OperatorStatus s;
        s.state = control_.state();
        s.planner_status = "exploring";
        s.planner_mode = "local";
        s.position = Eigen::Vector3d(2, 3, 1.5);
        s.home = control_.home();
        s.goal = Eigen::Vector3d(10, 3, 1.5);
        s.explored_volume_m3 = 420;
        s.coverage_nodes = 17;
        s.frontier_nodes = 5;
        s.deadline_misses = 4;
        s.drops = 11;
        socket_.answer(r, result, r.command == daemon::OperatorCommand::kStatus ? &s : nullptr);
      }
      std::this_thread::sleep_for(1ms);
    }
  }
  daemon::ControlSocket socket_;
  daemon::OperatorControl control_;
  std::atomic<bool> done_{false};
  std::thread thread_;
};

CtlOutcome run(const std::string& command, const std::string& socket) {
  CtlOptions o;
  o.command = command;
  o.socket = socket;
  return ctl(o);
}

TEST(Ctl, CommandsAcceptedAndRefusedWithTheirExitCodes) {
  TempDir dir;
  const std::string path = dir.file("topexd.sock");
  FakeDaemon daemon(path);

  CtlOutcome r = run("resume", path);
  EXPECT_EQ(r.exit_code, kCtlRefused);
  EXPECT_EQ(r.err, "topex ctl: resume refused: not paused (state: waiting)\n");
  EXPECT_EQ(r.out, "");

  r = run("start", path);
  EXPECT_EQ(r.exit_code, kCtlAccepted);
  EXPECT_EQ(r.out, "start accepted: exploring (state: exploring)\n");
  EXPECT_EQ(r.err, "");

  r = run("pause", path);
  EXPECT_EQ(r.exit_code, kCtlAccepted);
  EXPECT_NE(r.out.find("(state: paused)"), std::string::npos) << r.out;

  r = run("home", path);
  EXPECT_EQ(r.exit_code, kCtlAccepted);
  EXPECT_NE(r.out.find("(state: returning_home)"), std::string::npos) << r.out;

  r = run("stop", path);
  EXPECT_EQ(r.exit_code, kCtlAccepted);
  r = run("start", path);
  EXPECT_EQ(r.exit_code, kCtlRefused);
  EXPECT_EQ(r.err, "topex ctl: start refused: stopped (state: stopped)\n");
}

TEST(Ctl, StatusIsAReadableReadout) {
  TempDir dir;
  const std::string path = dir.file("topexd.sock");
  FakeDaemon daemon(path);
  ASSERT_EQ(run("start", path).exit_code, kCtlAccepted);
  const CtlOutcome r = run("status", path);
  EXPECT_EQ(r.exit_code, kCtlAccepted) << r.err;
  EXPECT_NE(r.out.find("state            exploring\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("planner          exploring, local\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("position         (2.0, 3.0, 1.5)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("home             (2.0, 3.0, 1.5)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("goal             (10.0, 3.0, 1.5)"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("17 coverage nodes, 5 frontier nodes"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("deadline misses  4\n"), std::string::npos) << r.out;
  EXPECT_NE(r.out.find("11 ring drops"), std::string::npos) << r.out;

  CtlOptions o;
  o.command = "status";
  o.socket = path;
  o.json = true;
  const CtlOutcome j = ctl(o);
  EXPECT_EQ(j.exit_code, kCtlAccepted);
  const nlohmann::json reply = nlohmann::json::parse(j.out);
  EXPECT_EQ(reply["status"]["graph"]["coverage_nodes"], 17);
}

TEST(Ctl, NotRunningNamesTheSocket) {
  TempDir dir;
  const std::string path = dir.file("nobody.sock");
  const CtlOutcome r = run("status", path);
  EXPECT_EQ(r.exit_code, kCtlUnreachable);
  EXPECT_EQ(r.err, "topex ctl: topexd is not running: no control socket at " + path + "\n");
}

// The built binary: dispatch, argument checks and exit codes.
int runBinary(const std::string& args, std::string& output) {
  const std::string command = std::string(TOPEX_BINARY) + " " + args + " 2>&1";
  FILE* pipe = ::popen(command.c_str(), "r");
  if (pipe == nullptr) return -1;
  char buf[512];
  while (std::fgets(buf, sizeof(buf), pipe) != nullptr) output += buf;
  const int status = ::pclose(pipe);
  return WIFEXITED(status) ? WEXITSTATUS(status) : -1;
}

TEST(CtlBinary, ExitCodes) {
  TempDir dir;
  const std::string path = dir.file("topexd.sock");
  std::string out;
  EXPECT_EQ(runBinary("ctl status --socket " + path, out), kCtlUnreachable);
  EXPECT_NE(out.find("topexd is not running: no control socket at " + path), std::string::npos)
      << out;
  out.clear();
  EXPECT_EQ(runBinary("ctl launch --socket " + path, out), 2) << out;

  FakeDaemon daemon(path);
  out.clear();
  EXPECT_EQ(runBinary("ctl pause --socket " + path, out), kCtlRefused) << out;
  EXPECT_NE(out.find("pause refused"), std::string::npos) << out;
  out.clear();
  EXPECT_EQ(runBinary("ctl start --socket " + path, out), kCtlAccepted) << out;
  out.clear();
  EXPECT_EQ(runBinary("ctl status --socket " + path, out), kCtlAccepted) << out;
  EXPECT_NE(out.find("state            exploring"), std::string::npos) << out;
}

}  // namespace
}  // namespace topex
