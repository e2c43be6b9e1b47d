// The operator's controls on the running daemon (the built binaries, sim sensor): `topex ctl`
// pauses the vehicle (it stops), a ground station's COMMAND_LONG resumes it (answered with a
// COMMAND_ACK on the MAVLink link; it flies on), and `home` brings it back to its start, where it holds.

#include <gtest/gtest.h>

#include <unistd.h>

#include <Eigen/Core>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>

#include "subprocess.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using namespace std::chrono_literals;
using test::Subprocess;

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("topex-op-" + std::to_string(getpid()) + "-" + name)).string();
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

// Runs `topex ctl COMMAND --json` and returns its exit code and the answer.
std::pair<int, nlohmann::json> ctl(const std::string& socket, const std::string& command) {
  Subprocess p({TOPEX_BINARY, "ctl", command, "--socket", socket, "--json"}, tempPath("ctl.err"));
  std::string out;
  while (auto line = p.readLine(5s)) out += *line;
  const auto code = p.wait(5s);
  return {code.value_or(-1), nlohmann::json::parse(out, nullptr, false)};
}

Eigen::Vector3d positionOf(const nlohmann::json& answer) {
  const auto& p = answer["status"]["position"];
  return {p[0].get<double>(), p[1].get<double>(), p[2].get<double>()};
}

TEST(DaemonOperator, PauseResumeHomeFromTheControlSocketAndAGroundStationsCommand) {
  const std::string socket = tempPath("control.sock");
  const int port = 30000 + static_cast<int>(getpid() % 15000) * 2 % 30000;
  const std::string fc_bind = "127.0.0.1:" + std::to_string(port);
  const std::string gcs_bind = "127.0.0.1:" + std::to_string(port + 1);
  const std::string stats = tempPath("stats.json");
  fc::UdpSocket gcs(gcs_bind);
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--world", "cave", "--duration", "75", "--control-socket",
                     socket, "--fc-bind", fc_bind, "--fc-send", gcs_bind, "--stats", stats},
                    tempPath("topexd.log"));
  // Up and exploring: the socket answers status.
  std::pair<int, nlohmann::json> st;
  for (int i = 0; i < 50; ++i) {
    std::this_thread::sleep_for(200ms);
    st = ctl(socket, "status");
    if (st.first == 0) break;
  }
  ASSERT_EQ(st.first, 0) << readFile(tempPath("topexd.log")) << readFile(tempPath("ctl.err"));
  EXPECT_EQ(st.second["status"]["state"], "exploring") << st.second.dump(2);
  std::this_thread::sleep_for(4s);  // flying by now

  // Pause: the vehicle brakes and stays.
  auto r = ctl(socket, "pause");
  ASSERT_EQ(r.first, 0) << r.second.dump(2);
  EXPECT_EQ(r.second["state"], "paused");
  std::this_thread::sleep_for(1500ms);  // braking from 0.75 m/s at 1 m/s² takes under 1 s
  const Eigen::Vector3d held = positionOf(ctl(socket, "status").second);
  std::this_thread::sleep_for(2s);
  const Eigen::Vector3d still = positionOf(ctl(socket, "status").second);
  EXPECT_LT((still - held).norm(), 0.05) << "moved while paused";
  EXPECT_EQ(ctl(socket, "pause").first, 0);  // repeated: accepted, no change
  EXPECT_EQ(ctl(socket, "start").first, 1);  // refused: not waiting

  // A ground station (system 255) resumes over MAVLink and gets its COMMAND_ACK; the vehicle
  // flies on.
  mavlink::Sender station(255, 190);
  mavlink::CommandLong cmd;
  cmd.command = 193;  // MAV_CMD_DO_PAUSE_CONTINUE
  cmd.param1 = 1;     // continue
  cmd.target_system = 1;
  cmd.target_component = 191;
  mavlink::FrameBuffer frame{};
  const std::size_t n = station.encode(cmd, frame);
  ASSERT_EQ(gcs.sendTo(std::span<const std::uint8_t>(frame.data(), n), fc::resolve(fc_bind)).status,
            fc::IoStatus::kOk);
  std::optional<mavlink::CommandAck> ack;
  mavlink::DatagramParser parser;
  std::vector<std::uint8_t> buf(4096);
  for (const auto until = std::chrono::steady_clock::now() + 3s;
       !ack && std::chrono::steady_clock::now() < until;) {
    const fc::RecvResult rr = gcs.tryRecv(buf);
    if (rr.status != fc::IoStatus::kOk) {
      std::this_thread::sleep_for(2ms);
      continue;
    }
    parser.parse(
        std::span<const std::uint8_t>(buf.data(), rr.size),
        [&](const mavlink::Frame& f) {
          if (auto a = mavlink::decodeMessage<mavlink::CommandAck>(f)) ack = *a;
        },
        [](const auto&) {});
  }
  ASSERT_TRUE(ack.has_value()) << readFile(tempPath("topexd.log"));
  EXPECT_EQ(ack->command, 193);
  EXPECT_EQ(ack->result, 0);  // MAV_RESULT_ACCEPTED
  EXPECT_EQ(ctl(socket, "status").second["status"]["state"], "exploring");
  std::this_thread::sleep_for(3s);
  const Eigen::Vector3d flying = positionOf(ctl(socket, "status").second);
  EXPECT_GT((flying - still).norm(), 1.0) << "did not fly on after continue";


  // Home: the state says so, and the vehicle heads back towards where it started.
  r = ctl(socket, "home");
  ASSERT_EQ(r.first, 0) << r.second.dump(2);
  const nlohmann::json before = ctl(socket, "status").second;
  ASSERT_FALSE(before["status"]["home"].is_null());
  const Eigen::Vector3d home(before["status"]["home"][0].get<double>(),
                             before["status"]["home"][1].get<double>(),
                             before["status"]["home"][2].get<double>());
  const double away = (positionOf(before) - home).norm();
  std::this_thread::sleep_for(5s);
  const nlohmann::json after = ctl(socket, "status").second;
  const std::string state = after["status"]["state"];
  EXPECT_TRUE(state == "returning_home" || state == "home") << after.dump(2);
  EXPECT_LT((positionOf(after) - home).norm(), away - 1.0)
      << "not closer to home: " << away << " m before, " << (positionOf(after) - home).norm();
  // It gets there (within home_reached_distance, 1 m), says so, and holds.
  nlohmann::json there = after;
  for (const auto until = std::chrono::steady_clock::now() + 30s;
       there["status"]["state"] != "home" && std::chrono::steady_clock::now() < until;) {
    std::this_thread::sleep_for(500ms);
    there = ctl(socket, "status").second;
  }
  ASSERT_EQ(there["status"]["state"], "home") << there.dump(2) << readFile(tempPath("topexd.log"));
  const Eigen::Vector3d arrived = positionOf(there);
  EXPECT_LT((arrived - home).norm(), 1.5) << "home, but " << (arrived - home).norm() << " m away";
  // Holding: once it has settled onto the start (the last 0.2 m of the approach takes a
  // second or two, as the speed falls with the distance left), it stays there.
  std::this_thread::sleep_for(2s);
  const Eigen::Vector3d settled = positionOf(ctl(socket, "status").second);
  EXPECT_LT((settled - arrived).norm(), 1.0) << "did not stop at home";
  std::this_thread::sleep_for(2s);
  EXPECT_LT((positionOf(ctl(socket, "status").second) - settled).norm(), 0.1)
      << "did not hold at home";

  r = ctl(socket, "stop");
  EXPECT_EQ(r.first, 0);
  EXPECT_EQ(r.second["state"], "stopped");
  daemon.signal(SIGTERM);
  ASSERT_EQ(daemon.wait(5s), 0) << readFile(tempPath("topexd.log"));
  EXPECT_FALSE(fs::exists(socket)) << "the socket file outlived the daemon";
}

}  // namespace
}  // namespace topex::daemon
