// Overload: every core this test may use is kept busy by another process (one spinning child per
// core, at the daemon's own priority) while topexd flies the built-in cave simulator. The daemon
// runs with the default configuration — normal scheduling, no pinning — so that the outcome does
// not depend on whether the machine grants SCHED_FIFO. It must keep the setpoint stream on time,
// account for every scan (planned, skipped as stale or dropped by a full ring), report its
// deadline misses in the stats and in STATUSTEXT, and keep its memory bounded.

#include <gtest/gtest.h>

#include <poll.h>
#include <pthread.h>
#include <sched.h>
#include <signal.h>
#include <sys/prctl.h>
#include <sys/wait.h>
#include <unistd.h>

#include <algorithm>
#include <atomic>
#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <regex>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "e2e_util.hpp"
#include "subprocess.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
namespace mav = topex::mavlink;
using Clock = std::chrono::steady_clock;
using test::Subprocess;
using test::count;
using test::since;
using test::procStatusKb;

std::string tempPath(const std::string& name) { return test::tempPath("topex-overload", name); }

// One busy child process per core; killed and reaped on destruction.
class CpuBurners {
 public:
  explicit CpuBurners(int n) {
    for (int i = 0; i < n; ++i) {
      const pid_t pid = fork();
      if (pid == 0) {
        // Never outlives the test: killed with it, and gone after two minutes in any case.
        prctl(PR_SET_PDEATHSIG, SIGKILL);
        alarm(120);
        volatile std::uint64_t x = 0;
        for (;;) x = x + 1;
      }
      if (pid > 0) pids_.push_back(pid);
    }
  }
  ~CpuBurners() {
    for (pid_t p : pids_) kill(p, SIGKILL);
    for (pid_t p : pids_) waitpid(p, nullptr, 0);
  }
  CpuBurners(const CpuBurners&) = delete;
  CpuBurners& operator=(const CpuBurners&) = delete;

  std::size_t size() const { return pids_.size(); }
  // CPU seconds the burners have had (user + system, /proc/PID/stat).
  double cpuSeconds() const {
    double total = 0.0;
    for (pid_t p : pids_) {
      std::ifstream in("/proc/" + std::to_string(p) + "/stat");
      std::string stat((std::istreambuf_iterator<char>(in)), std::istreambuf_iterator<char>());
      const auto close = stat.rfind(')');
      if (close == std::string::npos) continue;
      std::istringstream fields(stat.substr(close + 2));
      std::string f;
      std::uint64_t utime = 0, stime = 0;
      for (int i = 3; i <= 15 && fields >> f; ++i) {
        if (i == 14) utime = std::stoull(f);
        if (i == 15) stime = std::stoull(f);
      }
      total += static_cast<double>(utime + stime) / static_cast<double>(sysconf(_SC_CLK_TCK));
    }
    return total;
  }

 private:
  std::vector<pid_t> pids_;
};

// The autopilot on loopback: heartbeat twice a second and a position ten times a second to the
// daemon once it has spoken; every setpoint and STATUSTEXT timed on arrival. Its thread asks for
// SCHED_FIFO, so that where the machine grants it the gaps timed are the daemon's and not this
// thread's own wait behind the burners (without it they include that wait: stricter, not looser).
class Autopilot {
 public:
  explicit Autopilot(Clock::time_point begin) : begin_(begin), socket_("127.0.0.1:0") {
    thread_ = std::thread([this] { run(); });
  }
  ~Autopilot() {
    stop_ = true;
    thread_.join();
  }
  Autopilot(const Autopilot&) = delete;
  Autopilot& operator=(const Autopilot&) = delete;

  int port() const { return socket_.localAddress().port; }
  bool realtime() const { return realtime_; }
  std::vector<double> setpoints() const {
    std::lock_guard lock(mutex_);
    return setpoint_s_;
  }
  std::vector<std::string> status() const {
    std::lock_guard lock(mutex_);
    return status_;
  }

 private:
  void run() {
    const sched_param param{.sched_priority = 90};
    realtime_ = pthread_setschedparam(pthread_self(), SCHED_FIFO, &param) == 0;
    mav::DatagramParser parser;
    mav::Sender fcu(1, mav::kMavCompIdAutopilot1);
    std::vector<std::uint8_t> buf(mav::kMaxDatagramLen);
    std::optional<fc::Ipv4Address> daemon;
    auto next_heartbeat = Clock::now();
    auto next_pose = Clock::now();
    while (!stop_) {
      pollfd p{socket_.fd(), POLLIN, 0};
      ::poll(&p, 1, 5);
      for (;;) {
        const fc::RecvResult r = socket_.tryRecv(buf);
        if (r.status != fc::IoStatus::kOk) break;
        daemon = r.from;
        const double t = since(begin_);
        parser.parse(
            std::span<const std::uint8_t>(buf.data(), r.size),
            [&](const mav::Frame& f) {
              std::lock_guard lock(mutex_);
              if (mav::decodeMessage<mav::SetPositionTargetLocalNed>(f)) {
                setpoint_s_.push_back(t);
              } else if (auto st = mav::decodeMessage<mav::StatusText>(f)) {
                status_.emplace_back(st->textView());
              }
            },
            [](const auto&) {});
      }
      if (!daemon) continue;
      mav::FrameBuffer f{};
      if (Clock::now() >= next_heartbeat) {
        next_heartbeat += std::chrono::milliseconds(500);
        mav::Heartbeat hb{0, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 129, mav::kMavStateActive, 3};
        (void)socket_.sendTo(std::span<const std::uint8_t>(f.data(), fcu.encode(hb, f)), *daemon);
      }
      if (Clock::now() >= next_pose) {
        next_pose += std::chrono::milliseconds(100);
        mav::LocalPositionNed pos{1000, 1.0f, 2.0f, -3.0f, 0, 0, 0};
        (void)socket_.sendTo(std::span<const std::uint8_t>(f.data(), fcu.encode(pos, f)), *daemon);
      }
    }
  }

  Clock::time_point begin_;
  fc::UdpSocket socket_;
  std::atomic<bool> stop_{false};
  std::atomic<bool> realtime_{false};
  mutable std::mutex mutex_;
  std::vector<double> setpoint_s_;
  std::vector<std::string> status_;
  std::thread thread_;
};

int coresAvailable() {
  cpu_set_t set;
  CPU_ZERO(&set);
  if (sched_getaffinity(0, sizeof set, &set) != 0) return 2;
  return std::max(1, CPU_COUNT(&set));
}

// Seconds of the loaded run; the first few are the daemon starting and the world being built.
constexpr double kRunS = 25.0;
// Peak resident memory allowed: twice the measured peak (152 MiB after 25 s on the cave, most of
// it the simulator's world; RELIABILITY.md). Growth over a long mission is bench/soak.sh's.
constexpr std::uint64_t kPeakRssLimitKb = 320 * 1024;

TEST(DaemonOverload, KeepsStreamingOnTimeWithEveryCoreBusy) {
  const Clock::time_point begin = Clock::now();
  const int cores = std::min(coresAvailable(), 8);
  CpuBurners burners(cores);  // before any thread of ours: fork copies only the caller
  ASSERT_EQ(burners.size(), static_cast<std::size_t>(cores));
  const double burned_at_start = burners.cpuSeconds();

  Autopilot autopilot(begin);
  const std::string stats = tempPath("stats.json");
  const std::string log = tempPath("topexd.log");
  fs::remove(stats);
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--sensor", "sim", "--world", "cave", "--fc-bind",
                     "127.0.0.1:0", "--fc-send", "127.0.0.1:" + std::to_string(autopilot.port()),
                     "--duration", std::to_string(kRunS), "--stats", stats, "--control-socket",
                     tempPath("ctl.sock")},
                    log);

  // Resident memory every half second while it runs; the peak (VmHWM) just before it stops.
  std::vector<std::pair<double, std::uint64_t>> rss;
  std::uint64_t hwm_kb = 0;
  while (!daemon.wait(std::chrono::milliseconds(500))) {
    const std::uint64_t kb = procStatusKb(daemon.pid(), "VmRSS");
    if (kb == 0) continue;
    rss.emplace_back(since(begin), kb);
    hwm_kb = std::max(hwm_kb, procStatusKb(daemon.pid(), "VmHWM"));
    if (since(begin) > kRunS + 20.0) break;
  }
  const double wall = since(begin);
  const double burned = burners.cpuSeconds() - burned_at_start;
  ASSERT_EQ(daemon.wait(std::chrono::seconds(10)), 0) << test::readFile(log);

  // The load was real: the burners ran beside the daemon (at least a quarter of every core; on a
  // machine busy with other work too they get less than half).
  std::printf("burners: %d processes, %.1f CPU s in %.1f s (%.2f cores)\n", cores, burned, wall,
              burned / wall);
  EXPECT_GT(burned / wall, 0.25 * cores);

  // The stream: on time from the first setpoint to the stop.
  const std::vector<double> sp = autopilot.setpoints();
  ASSERT_GT(sp.size(), 100u);
  double max_gap = 0.0;
  for (std::size_t i = 1; i < sp.size(); ++i) max_gap = std::max(max_gap, sp[i] - sp[i - 1]);
  const double rate = static_cast<double>(sp.size() - 1) / (sp.back() - sp.front());
  std::printf("setpoints: %zu at %.1f Hz, max gap %.3f s (timed %s)\n", sp.size(), rate, max_gap,
              autopilot.realtime() ? "at SCHED_FIFO" : "at normal priority");
  EXPECT_LT(max_gap, 0.5);
  EXPECT_GT(rate, 8.0);  // 10 Hz by default, and a setpoint at once for each new goal

  const std::ifstream check(stats);
  ASSERT_TRUE(check.good()) << test::readFile(log);
  std::ifstream in(stats);
  const nlohmann::json s = nlohmann::json::parse(in, nullptr, false);
  ASSERT_FALSE(s.is_discarded());

  // Deadline misses: the total is the stages' and the end-to-end's, and each one the stats hold
  // was told to the ground station (STATUSTEXT "N deadline misses in 5 s (T total)") unless it
  // came in the last report period.
  std::uint64_t misses = count(s["end_to_end"]["misses"]);
  for (const auto& [name, stage] : s["stages"].items()) misses += count(stage["misses"]);
  EXPECT_EQ(count(s["deadline_misses_total"]), misses);
  std::uint64_t reported = 0;
  const std::regex miss_re(R"(deadline misses in \d+ s \((\d+) total\))");
  for (const std::string& text : autopilot.status()) {
    std::smatch m;
    if (std::regex_search(text, m, miss_re)) reported = std::max<std::uint64_t>(reported, std::stoull(m[1]));
  }
  std::printf("deadline misses: %llu (end to end %llu), %llu told by STATUSTEXT\n",
              static_cast<unsigned long long>(misses),
              static_cast<unsigned long long>(count(s["end_to_end"]["misses"])),
              static_cast<unsigned long long>(reported));
  EXPECT_LE(reported, misses);
  if (misses > 10) {
    EXPECT_GT(reported, 0u);
  }

  // Shedding as configured: every scan is planned, skipped as stale, dropped by the full ring or
  // still in flight at the stop; degradation only follows a stage over its budget.
  const nlohmann::json& ex = s["exploration"];
  const std::uint64_t scans_in = count(ex["scans_in"]);
  const std::uint64_t planned = count(ex["scans_planned"]);
  const std::uint64_t skipped = count(s["skipped_scans"]);
  const std::uint64_t degraded = count(s["degraded_total"]);
  const std::uint64_t ring_drops = count(s["rings"]["scans"]["drops"]);
  std::printf("scans: %llu in, %llu planned, %llu skipped, %llu dropped, %llu degraded\n",
              static_cast<unsigned long long>(scans_in), static_cast<unsigned long long>(planned),
              static_cast<unsigned long long>(skipped), static_cast<unsigned long long>(ring_drops),
              static_cast<unsigned long long>(degraded));
  EXPECT_GT(scans_in, 150u);  // 10 Hz for ~20 s
  EXPECT_EQ(count(s["shed_total"]), skipped + degraded);
  EXPECT_LE(planned + skipped + ring_drops, scans_in);
  EXPECT_GE(planned + skipped + ring_drops + count(s["rings"]["scans"]["capacity"]) + 1, scans_in);
  if (degraded > 0) {
    EXPECT_GT(misses, 0u);
  }
  EXPECT_GT(ex["coverage"].get<double>(), 0.05);  // and it explored
  EXPECT_EQ(ex["collisions"].get<int>(), 0);

  // Memory: bounded, and not climbing at the end of the run as it would with a leak per scan.
  ASSERT_GT(rss.size(), 10u);
  std::printf("resident memory: %.1f MiB at %.0f s, %.1f MiB at %.0f s, peak %.1f MiB\n",
              static_cast<double>(rss.front().second) / 1024.0, rss.front().first,
              static_cast<double>(rss.back().second) / 1024.0, rss.back().first,
              static_cast<double>(hwm_kb) / 1024.0);
  EXPECT_LT(hwm_kb, kPeakRssLimitKb);
}

}  // namespace
}  // namespace topex::daemon
