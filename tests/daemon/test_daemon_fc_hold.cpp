// topexd on the built-in cave with this test as the autopilot, which stops its pose stream and
// later its HEARTBEAT: the daemon holds at the last good pose each time, says so in STATUSTEXT,
// and resumes by itself; bad poses (NaN, back in time, a jump of a kilometre) are counted and
// never flown to. Every setpoint is decoded and checked finite.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <limits>
#include <nlohmann/json.hpp>
#include <string>
#include <thread>
#include <vector>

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

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("topexd-hold-" + std::to_string(getpid()) + "-" + name))
      .string();
}

struct Setpoint {
  double t = 0;  // s since the first contact
  mav::SetPositionTargetLocalNed sp;
};

struct Status {
  double t = 0;
  std::string text;
};

// The script, in seconds since the daemon's first datagram.
constexpr double kPosesStop = 2.0, kPosesBack = 3.5;
constexpr double kHeartbeatsStop = 5.0, kHeartbeatsBack = 7.0;

bool isHold(const mav::SetPositionTargetLocalNed& sp) {
  // The last good pose, LOCAL_POSITION_NED (1, 2, -3), without yaw: position only.
  return sp.x == 1.0f && sp.y == 2.0f && sp.z == -3.0f &&
         sp.type_mask == mav::kTypeMaskPositionOnly;
}

TEST(DaemonFcHold, PoseAndAutopilotLossHoldAndResume) {
  fc::UdpSocket socket("127.0.0.1:0");
  const std::string config = tempPath("hold.yaml");
  std::ofstream(config) << "daemon:\n  fc:\n    heartbeat_timeout_s: 1\n    pose_timeout_s: 0.5\n";
  const std::string stats_path = tempPath("stats.json");
  const std::string err_path = tempPath("stderr.txt");
  fs::remove(stats_path);
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--config", config, "--world", "cave", "--fc-bind",
                     "127.0.0.1:0", "--fc-send",
                     "127.0.0.1:" + std::to_string(socket.localAddress().port), "--duration", "9",
                     "--stats", stats_path},
                    err_path);

  mav::DatagramParser parser;
  mav::Sender autopilot(1, mav::kMavCompIdAutopilot1);
  std::vector<std::uint8_t> buf(mav::kMaxDatagramLen);
  std::vector<Setpoint> setpoints;
  std::vector<Status> status;
  std::optional<fc::Ipv4Address> to;
  std::optional<Clock::time_point> begin;
  Clock::time_point next_pose{}, next_heartbeat{};
  std::uint32_t boot_ms = 1000;
  bool bad_sent = false;
  auto send = [&](const auto& msg) {
    mav::FrameBuffer frame{};
    const std::size_t n = autopilot.encode(msg, frame);
    (void)socket.sendTo(std::span<const std::uint8_t>(frame.data(), n), *to);
  };
  const auto limit = Clock::now() + std::chrono::seconds(30);
  while (Clock::now() < limit && !daemon.wait(std::chrono::milliseconds(0))) {
    const fc::RecvResult r = socket.tryRecv(buf);
    const Clock::time_point now = Clock::now();
    if (r.status == fc::IoStatus::kOk) {
      if (!begin) begin = now;
      to = r.from;
      const double t = std::chrono::duration<double>(now - *begin).count();
      parser.parse(
          std::span<const std::uint8_t>(buf.data(), r.size),
          [&](const mav::Frame& f) {
            if (auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(f)) {
              setpoints.push_back({t, *sp});
            }
            if (auto st = mav::decodeMessage<mav::StatusText>(f)) {
              status.push_back({t, std::string(st->textView())});
            }
          },
          [](const mav::Rejection&) { ADD_FAILURE() << "the daemon sent a malformed frame"; });
      continue;
    }
    if (begin) {
      const double t = std::chrono::duration<double>(now - *begin).count();
      const bool poses = t < kPosesStop || t >= kPosesBack;
      const bool heartbeats = t < kHeartbeatsStop || t >= kHeartbeatsBack;
      if (heartbeats && now >= next_heartbeat) {
        next_heartbeat = now + std::chrono::milliseconds(200);
        send(mav::Heartbeat{393216, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 129,
                            mav::kMavStateActive, 3});
      }
      if (poses && now >= next_pose) {
        next_pose = now + std::chrono::milliseconds(50);
        boot_ms += 50;
        send(mav::LocalPositionNed{boot_ms, 1.0f, 2.0f, -3.0f, 0, 0, 0});
        if (t > 1.0 && !bad_sent) {
          // One of each bad pose, among good ones: none may reach a setpoint.
          const float nan = std::numeric_limits<float>::quiet_NaN();
          send(mav::LocalPositionNed{boot_ms + 1, nan, 2.0f, -3.0f, 0, 0, 0});
          send(mav::LocalPositionNed{boot_ms - 500, 1.5f, 2.0f, -3.0f, 0, 0, 0});
          send(mav::LocalPositionNed{boot_ms + 2, 1000.0f, 2.0f, -3.0f, 0, 0, 0});
          bad_sent = true;
        }
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  const auto code = daemon.wait(std::chrono::seconds(5));
  ASSERT_TRUE(code.has_value()) << "topexd did not end after --duration 9";
  EXPECT_EQ(*code, 0) << test::readFile(err_path);
  ASSERT_GE(setpoints.size(), 50u);

  int goals = 0;
  for (const Setpoint& s : setpoints) {
    ASSERT_TRUE(std::isfinite(s.sp.x) && std::isfinite(s.sp.y) && std::isfinite(s.sp.z) &&
                std::isfinite(s.sp.yaw))
        << "at " << s.t << " s";
    EXPECT_NE(s.sp.x, 1.5f) << "the pose from the past was flown to";
    EXPECT_NE(s.sp.x, 1000.0f) << "the jump was flown to";
    const bool pose_lost = s.t > kPosesStop + 0.7 && s.t < kPosesBack;
    const bool fc_lost = s.t > kHeartbeatsStop + 1.3 && s.t < kHeartbeatsBack;
    if (pose_lost || fc_lost) {
      EXPECT_TRUE(isHold(s.sp)) << "at " << s.t << " s: (" << s.sp.x << ", " << s.sp.y << ", "
                                << s.sp.z << ") mask " << s.sp.type_mask;
    }
    goals += !isHold(s.sp);
  }
  EXPECT_GT(goals, 20) << "goals never streamed";
  // The goal stream came back after each loss.
  auto goalsBetween = [&](double a, double b) {
    int n = 0;
    for (const Setpoint& s : setpoints) n += s.t > a && s.t < b && !isHold(s.sp);
    return n;
  };
  EXPECT_GT(goalsBetween(kPosesBack + 0.2, kHeartbeatsStop), 5);
  EXPECT_GT(goalsBetween(kHeartbeatsBack + 0.2, kHeartbeatsBack + 1.5), 5);

  std::vector<std::string> texts;
  for (const Status& s : status) {
    if (s.text.find("pose") != std::string::npos || s.text.find("autopilot") != std::string::npos ||
        s.text.find("resumed") != std::string::npos) {
      texts.push_back(s.text);
    }
  }
  EXPECT_EQ(texts, (std::vector<std::string>{
                       "topex: no pose from the autopilot, holding", "topex: pose back",
                       "topex: goals resumed", "topex: autopilot heartbeat lost, holding",
                       "topex: autopilot heartbeat back", "topex: goals resumed"}));

  const nlohmann::json s = nlohmann::json::parse(test::readFile(stats_path));
  const auto& f = s["fc"];
  EXPECT_EQ(f["pose_losses"].get<int>(), 1);
  EXPECT_EQ(f["fc_losses"].get<int>(), 1);
  EXPECT_EQ(f["poses_rejected"]["nonfinite"].get<int>(), 1);
  EXPECT_EQ(f["poses_rejected"]["time"].get<int>(), 1);
  EXPECT_EQ(f["poses_rejected"]["jump"].get<int>(), 1);
  EXPECT_GT(f["setpoints_held"].get<int>(), 15);
  EXPECT_EQ(f["setpoints_rejected_nonfinite"].get<int>(), 0);
  EXPECT_EQ(f["hold_reason"], "none");
  const std::string log = test::readFile(err_path);
  EXPECT_NE(log.find("no pose from the autopilot for 0.5 s"), std::string::npos) << log;
  EXPECT_NE(log.find("autopilot heartbeat lost"), std::string::npos) << log;
  fs::remove(config);
  fs::remove(stats_path);
  fs::remove(err_path);
}

}  // namespace
}  // namespace topex::daemon
