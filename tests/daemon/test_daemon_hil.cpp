// Hardware in the loop on loopback: `topex sim --serve` plays the drone (VLP-16 packets, MAVLink
// heartbeat and ODOMETRY, flying the setpoints it receives) and topexd flies it with
// `--sensor vlp16`. Both are the built binaries, as a user runs them; the run must explore.
// The daemon records what it received; `--sensor replay` of that recording must command the
// same setpoints (within the stated tolerance) as the live run did.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <sstream>
#include <string>
#include <thread>
#include <vector>

#include "subprocess.hpp"
#include "topex/fc/ned_enu.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/messages.hpp"

#include <Eigen/Core>
#include <algorithm>
#include <cmath>

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
using test::Subprocess;

std::string tempPath(const std::string& name) {
  return (fs::temp_directory_path() / ("topex-hil-" + std::to_string(getpid()) + "-" + name)).string();
}

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// (t, explored_m3) of timeline.csv.
std::vector<std::pair<double, double>> readTimeline(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);  // header
  std::vector<std::pair<double, double>> rows;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string t, explored;
    std::getline(s, t, ',');
    std::getline(s, explored, ',');
    rows.emplace_back(std::stod(t), std::stod(explored));
  }
  return rows;
}

// Positions of setpoints.csv (t,x,y,z,yaw).
std::vector<Eigen::Vector3d> readSetpoints(const std::string& path) {
  std::ifstream in(path);
  std::string line;
  std::getline(in, line);
  std::vector<Eigen::Vector3d> out;
  while (std::getline(in, line)) {
    std::stringstream s(line);
    std::string f[4];
    for (auto& x : f) std::getline(s, x, ',');
    out.emplace_back(std::stod(f[1]), std::stod(f[2]), std::stod(f[3]));
  }
  return out;
}

// For each of `a`, the distance to the nearest of `b`; sorted.
std::vector<double> nearestDistances(const std::vector<Eigen::Vector3d>& a,
                                     const std::vector<Eigen::Vector3d>& b) {
  std::vector<double> d;
  for (const auto& p : a) {
    double best = 1e9;
    for (const auto& q : b) best = std::min(best, (p - q).norm());
    d.push_back(best);
  }
  std::sort(d.begin(), d.end());
  return d;
}

std::string readFile(const std::string& path) {
  std::ifstream in(path);
  std::stringstream s;
  s << in.rdbuf();
  return s.str();
}

TEST(DaemonHil, SimulatorServesTheDaemonOverUdpAndTheVehicleExplores) {
  // Ports of this process alone, so parallel test runs do not cross.
  const int base = 20000 + static_cast<int>(getpid() % 20000) * 2 % 40000;
  const std::string fc = "127.0.0.1:" + std::to_string(base);         // topexd's link
  const std::string sim = "127.0.0.1:" + std::to_string(base + 1);    // the autopilot's
  const std::string lidar = "127.0.0.1:" + std::to_string(base + 2);  // topexd's VLP-16 input
  const std::string stats = tempPath("stats.json");
  const std::string run = tempPath("run");
  fs::remove_all(run);

  const std::string recording = tempPath("recording");
  fs::remove_all(recording);
  // The serial pipeline, so that the replay below can be held to the live run's goals: the
  // staged one's degradation depends on thread timing, and with it the map and the plans.
  Subprocess planner({TOPEX_DAEMON_BINARY, "--sensor", "vlp16", "--sensor-bind", lidar, "--fc-bind",
                      fc, "--fc-send", sim, "--duration", "34", "--stats", stats, "--record",
                      recording, "--pipeline", "serial"},
                     tempPath("topexd.log"));
  Subprocess drone({TOPEX_BINARY, "sim", "--serve", "--world", "cave", "--time-limit", "30",
                    "--mavlink-send", fc, "--mavlink-bind", sim, "--lidar-send", lidar, "--out", run,
                    "--no-plots"},
                   tempPath("serve.log"));
  std::string drone_out;
  while (auto line = drone.readLine(std::chrono::seconds(60))) drone_out += *line + "\n";
  ASSERT_EQ(drone.wait(std::chrono::seconds(10)), 0) << drone_out << readFile(tempPath("serve.log"));
  ASSERT_EQ(planner.wait(std::chrono::seconds(15)), 0) << readFile(tempPath("topexd.log"));

  // The simulator's side: the vehicle flew the daemon's setpoints and saw more of the cave.
  const nlohmann::json summary = readJson(run + "/summary.json");
  ASSERT_FALSE(summary.is_discarded());
  EXPECT_GT(summary["distance_m"].get<double>(), 5.0) << drone_out;
  EXPECT_EQ(summary["collisions"].get<int>(), 0) << drone_out;
  const auto timeline = readTimeline(run + "/timeline.csv");
  ASSERT_GE(timeline.size(), 25u);
  // The first scans see everything around the start; what comes after is the planner's doing.
  const double early = timeline[3].second;
  const double late = timeline.back().second;
  EXPECT_GT(late, early * 1.3) << "explored " << early << " m³ at 3 s, " << late << " m³ at the end\n"
                               << drone_out;

  // The daemon's side: rotations assembled from the packets, placed with the poses, planned on.
  const nlohmann::json s = readJson(stats);
  ASSERT_FALSE(s.is_discarded());
  const nlohmann::json& in = s["sensor_input"];
  EXPECT_EQ(in["kind"], "vlp16");
  EXPECT_EQ(in["rejected"].get<std::uint64_t>(), 0u);
  EXPECT_GT(in["scans"].get<std::uint64_t>(), 200u) << in.dump(2);  // 10 Hz for 30 s
  EXPECT_GT(in["poses"].get<std::uint64_t>(), 1000u) << in.dump(2);  // 50 Hz ODOMETRY
  EXPECT_LT(in["vlp16"]["rotations_without_pose"].get<std::uint64_t>(), 5u) << in.dump(2);
  EXPECT_GT(s["exploration"]["scans_planned"].get<std::uint64_t>(), 50u);
  EXPECT_EQ(s["shed_total"].get<std::uint64_t>(), 0u);  // else the replay may plan on others
  EXPECT_GT(s["exploration"]["graph"]["nodes"].get<int>(), 2);
  EXPECT_GT(s["fc"]["setpoints_out"].get<std::uint64_t>(), 100u) << s["fc"].dump(2);
  EXPECT_EQ(s["recording"]["dropped"].get<std::uint64_t>(), 0u);
  EXPECT_EQ(s["recording"]["recorded"].get<std::uint64_t>(),
            in["datagrams"].get<std::uint64_t>() + s["datagrams"]["in"].get<std::uint64_t>());

  // Replay: the same datagrams at the recorded pace; we take the setpoints where the
  // simulator took them.
  fc::UdpSocket autopilot(sim);
  const std::string replay_stats = tempPath("replay.json");
  Subprocess replayer({TOPEX_DAEMON_BINARY, "--sensor", "replay", "--replay", recording, "--fc-bind",
                       fc, "--fc-send", sim, "--duration", "60", "--stats", replay_stats,
                       "--pipeline", "serial"},
                      tempPath("replay.log"));
  std::vector<Eigen::Vector3d> replayed;
  mavlink::DatagramParser parser;
  std::vector<std::uint8_t> buf(4096);
  while (!replayer.wait(std::chrono::milliseconds(0))) {
    const fc::RecvResult r = autopilot.tryRecv(buf);
    if (r.status != fc::IoStatus::kOk) {
      std::this_thread::sleep_for(std::chrono::milliseconds(2));
      continue;
    }
    parser.parse(
        std::span<const std::uint8_t>(buf.data(), r.size),
        [&](const mavlink::Frame& f) {
          if (auto sp = mavlink::decodeMessage<mavlink::SetPositionTargetLocalNed>(f)) {
            replayed.push_back(fc::nedToEnu(Eigen::Vector3d(sp->x, sp->y, sp->z)));
          }
        },
        [](const auto&) {});
  }
  ASSERT_EQ(replayer.wait(std::chrono::seconds(1)), 0) << readFile(tempPath("replay.log"));
  const nlohmann::json rs = readJson(replay_stats);
  EXPECT_TRUE(rs["replay"]["finished"].get<bool>());
  EXPECT_EQ(rs["replay"]["sent"], s["recording"]["recorded"]);
  EXPECT_EQ(rs["sensor_input"]["rejected"].get<std::uint64_t>(), 0u);
  // Stated tolerance (docs/recording.md): replayed and live setpoints within 0.1 m of each other
  // for 90 % of them and 0.5 m for all (measured: 0 and 0.02 m; the planner runs on the
  // sensor's own clock, so a replay cuts the same planning periods).
  const std::vector<Eigen::Vector3d> live = readSetpoints(run + "/setpoints.csv");
  ASSERT_GT(live.size(), 200u);
  ASSERT_GT(replayed.size(), 200u);
  const char* direction[] = {"replayed to live", "live to replayed"};
  int which = 0;
  for (const auto& d : {nearestDistances(replayed, live), nearestDistances(live, replayed)}) {
    EXPECT_LT(d[d.size() * 9 / 10], 0.1) << direction[which] << ", of " << d.size();
    EXPECT_LT(d.back(), 0.5) << direction[which] << ", of " << d.size();
    std::printf("setpoints %s: p90 %.3f m, max %.3f m over %zu\n", direction[which],
                d[d.size() * 9 / 10], d.back(), d.size());
    ++which;
  }
  fs::remove_all(run);
  fs::remove_all(recording);
}

}  // namespace
}  // namespace topex::daemon
