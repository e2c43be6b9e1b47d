// topexd as a subprocess on the built-in cave, with this test playing the autopilot on
// loopback: HEARTBEAT at ~1 Hz, SET_POSITION_TARGET_LOCAL_NED at >= 2 Hz decoded by our
// decoder, a goal that moves, the stats file, bad input counted, SIGTERM obeyed within 1 s,
// and a bad config refused with exit code 2 before anything starts.

#include <gtest/gtest.h>

#include <unistd.h>

#include <chrono>
#include <cmath>
#include <filesystem>
#include <fstream>
#include <nlohmann/json.hpp>
#include <random>
#include <string>
#include <vector>

#include "subprocess.hpp"
#include "topex/fc/ned_enu.hpp"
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
  return (fs::temp_directory_path() / ("topexd-" + std::to_string(getpid()) + "-" + name)).string();
}

constexpr int kNoisePerReply = 40;

// What the fake autopilot saw.
struct Seen {
  std::vector<double> heartbeat_s;  // arrival times since the start, s
  std::vector<double> setpoint_s;
  std::vector<mav::SetPositionTargetLocalNed> setpoints;
  std::vector<std::string> status;
  std::size_t rejected = 0;
  bool replied = false;
  int noise_sent = 0;  // hostile datagrams sent
};

// Receives until the daemon exits (or `limit`), answering as the autopilot: HEARTBEAT twice a
// second, LOCAL_POSITION_NED ten times (a pose stream slower than the daemon's 0.5 s pose timeout
// would make it hold), and garbage.
Seen playAutopilot(fc::UdpSocket& socket, Subprocess& daemon, std::chrono::seconds limit,
                   bool stop_after_first_setpoint = false) {
  Seen seen;
  mav::DatagramParser parser;
  mav::Sender autopilot(1, mav::kMavCompIdAutopilot1);
  std::optional<fc::Ipv4Address> daemon_address;
  std::vector<std::uint8_t> buf(mav::kMaxDatagramLen);
  std::mt19937 rng(7);
  std::vector<std::uint8_t> noise;
  const auto begin = Clock::now();
  auto next_reply = begin;
  auto next_pose = begin;
  while (Clock::now() - begin < limit) {
    if (daemon.wait(std::chrono::milliseconds(0))) break;
    const fc::RecvResult r = socket.tryRecv(buf);
    const double t = std::chrono::duration<double>(Clock::now() - begin).count();
    if (r.status == fc::IoStatus::kOk) {
      daemon_address = r.from;
      parser.parse(
          std::span<const std::uint8_t>(buf.data(), r.size),
          [&](const mav::Frame& f) {
            EXPECT_EQ(f.header.sysid, 1);
            EXPECT_EQ(f.header.compid, mav::kMavCompIdOnboardComputer);
            if (auto hb = mav::decodeMessage<mav::Heartbeat>(f)) {
              EXPECT_EQ(hb->type, mav::kMavTypeOnboardController);
              seen.heartbeat_s.push_back(t);
            } else if (auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(f)) {
              seen.setpoint_s.push_back(t);
              seen.setpoints.push_back(*sp);
            } else if (auto st = mav::decodeMessage<mav::StatusText>(f)) {
              seen.status.emplace_back(st->textView());
            }
          },
          [&](const mav::Rejection&) { ++seen.rejected; });
      if (stop_after_first_setpoint && !seen.setpoints.empty()) break;
      continue;
    }
    if (daemon_address && Clock::now() >= next_pose) {
      next_pose = Clock::now() + std::chrono::milliseconds(100);
      mav::FrameBuffer frame{};
      mav::LocalPositionNed pos{1000, 1.0f, 2.0f, -3.0f, 0, 0, 0};
      const std::size_t n = autopilot.encode(pos, frame);
      (void)socket.sendTo(std::span<const std::uint8_t>(frame.data(), n), *daemon_address);
    }
    if (daemon_address && Clock::now() >= next_reply) {
      next_reply = Clock::now() + std::chrono::milliseconds(500);
      mav::FrameBuffer frame{};
      mav::Heartbeat hb{393216, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 129,
                        mav::kMavStateActive, 3};
      const std::size_t n = autopilot.encode(hb, frame);
      (void)socket.sendTo(std::span<const std::uint8_t>(frame.data(), n), *daemon_address);
      // Hostile input: a truncated HEARTBEAT once, then with each reply a batch of random
      // datagrams of random sizes, half starting with the v2 magic byte (batches, so that the
      // kernel's receive buffer does not overflow and the count below is exact). Each must be
      // counted and dropped, never crash or stall the setpoint stream (gaps checked below).
      if (!seen.replied) {
        const std::uint8_t junk[] = {0xFD, 0x09, 0x00, 0x00, 0x00, 0x01, 0x01, 0x00, 0x00, 0x00, 0x42};
        if (socket.sendTo(junk, *daemon_address).status == fc::IoStatus::kOk) ++seen.noise_sent;
        seen.replied = true;
      }
      for (int i = 0; i < kNoisePerReply; ++i) {
        noise.resize(1 + rng() % 600);
        for (auto& b : noise) b = static_cast<std::uint8_t>(rng());
        if (i % 2 == 0) noise[0] = mav::kMagicV2;
        if (socket.sendTo(noise, *daemon_address).status == fc::IoStatus::kOk) ++seen.noise_sent;
      }
    }
    std::this_thread::sleep_for(std::chrono::milliseconds(1));
  }
  return seen;
}

double rate(const std::vector<double>& t) {
  return t.size() < 2 ? 0.0 : static_cast<double>(t.size() - 1) / (t.back() - t.front());
}

TEST(DaemonRun, StreamsToTheAutopilotAndWritesStats) {
  fc::UdpSocket autopilot("127.0.0.1:0");
  const std::string stats_path = tempPath("stats.json");
  const std::string err_path = tempPath("stderr.txt");
  fs::remove(stats_path);
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--world", "cave", "--fc-bind", "127.0.0.1:0",
                     "--fc-send", "127.0.0.1:" + std::to_string(autopilot.localAddress().port),
                     "--duration", "3", "--stats", stats_path},
                    err_path);
  const Seen seen = playAutopilot(autopilot, daemon, std::chrono::seconds(20));
  const auto code = daemon.wait(std::chrono::seconds(5));
  ASSERT_TRUE(code.has_value()) << "topexd did not end after --duration 3";
  EXPECT_EQ(*code, 0) << test::readFile(err_path);

  // HEARTBEAT at ~1 Hz over ~3 s.
  ASSERT_GE(seen.heartbeat_s.size(), 3u);
  EXPECT_LE(seen.heartbeat_s.size(), 5u);
  for (std::size_t i = 1; i < seen.heartbeat_s.size(); ++i) {
    EXPECT_NEAR(seen.heartbeat_s[i] - seen.heartbeat_s[i - 1], 1.0, 0.25);
  }
  // Setpoints at no less than the configured 10 Hz, never below the 2 Hz offboard floor. A new
  // goal goes out at once and restarts the schedule, so the stream runs faster while plans come
  // unevenly (a loaded machine: 12-13 Hz), but never faster than one slot plus one plan per scan.
  ASSERT_GE(seen.setpoints.size(), 10u);
  EXPECT_GE(rate(seen.setpoint_s), 2.0);
  EXPECT_GE(rate(seen.setpoint_s), 8.0);
  EXPECT_LE(rate(seen.setpoint_s), 22.0);
  for (std::size_t i = 1; i < seen.setpoint_s.size(); ++i) {
    EXPECT_LT(seen.setpoint_s[i] - seen.setpoint_s[i - 1], 0.5) << "gap before setpoint " << i;
  }
  double spread = 0.0;
  const Eigen::Vector3d first(seen.setpoints.front().x, seen.setpoints.front().y,
                              seen.setpoints.front().z);
  for (const auto& sp : seen.setpoints) {
    EXPECT_EQ(sp.coordinate_frame, mav::kMavFrameLocalNed);
    EXPECT_EQ(sp.type_mask, mav::kTypeMaskPositionYaw);
    EXPECT_EQ(sp.target_system, 1);
    EXPECT_EQ(sp.target_component, 1);
    EXPECT_TRUE(std::isfinite(sp.x) && std::isfinite(sp.y) && std::isfinite(sp.z));
    spread = std::max(spread, (Eigen::Vector3d(sp.x, sp.y, sp.z) - first).norm());
  }
  // Exploration makes progress: the vehicle flies at up to 0.75 m/s and the setpoint leads it.
  EXPECT_GT(spread, 0.5) << "the setpoint did not move";
  EXPECT_EQ(seen.rejected, 0u);
  EXPECT_NE(std::find(seen.status.begin(), seen.status.end(), "topex: exploration started"),
            seen.status.end());
  EXPECT_NE(std::find(seen.status.begin(), seen.status.end(), "topex: daemon stopping"),
            seen.status.end());

  const nlohmann::json s = nlohmann::json::parse(test::readFile(stats_path));
  for (const char* k : {"p50_ms", "p99_ms", "max_ms", "misses"}) {
    EXPECT_TRUE(s["end_to_end"].contains(k)) << k;
  }
  EXPECT_GT(s["end_to_end"]["count"].get<int>(), 0);
  EXPECT_EQ(s["pipeline"], "staged") << "the default pipeline";
  for (const char* stage :
       {"sensor", "ingest", "polyhedron", "der", "graph", "planning", "fc_link"}) {
    ASSERT_TRUE(s["stages"].contains(stage)) << stage;
    for (const char* k : {"p50_ms", "p99_ms", "max_ms", "misses"}) {
      EXPECT_TRUE(s["stages"][stage].contains(k)) << stage << "." << k;
    }
    EXPECT_GT(s["stages"][stage]["count"].get<int>(), 0) << stage;
  }
  for (const char* ring : {"scans", "der_scans", "periods", "coverage", "regions", "graphs",
                           "poses", "edits", "plans_fc", "plans_sim"}) {
    EXPECT_TRUE(s["rings"][ring].contains("drops")) << ring;
  }
  for (const char* k : {"drops_total", "shed_total", "deadline_misses_total"}) {
    EXPECT_TRUE(s.contains(k)) << k;
  }
  // Scans came in recycled buffers, and the snapshots were buffers brought up to date.
  EXPECT_GT(s["point_buffers"]["takes"].get<int>(), 0);
  EXPECT_GT(s["point_buffers"]["buffers"].get<int>(), 0);
  EXPECT_GT(s["map_snapshots"]["published"].get<int>(), 0);
  EXPECT_GT(s["map_snapshots"]["cells_copied"].get<int>(), 0);
  ASSERT_GE(seen.noise_sent, 3 * kNoisePerReply);
  EXPECT_GE(s["datagrams"]["in"].get<int>(), seen.noise_sent + 3);
  EXPECT_GE(s["datagrams"]["rejected"].get<int>(), seen.noise_sent)
      << "hostile datagrams were not all counted";
  EXPECT_GE(s["datagrams"]["out"].get<std::size_t>(), seen.setpoints.size());
  EXPECT_GE(s["fc"]["heartbeats_in"].get<int>(), 1);
  EXPECT_EQ(s["fc"]["pose_losses"].get<int>(), 0) << "the 10 Hz pose stream never stopped";
  EXPECT_EQ(s["fc"]["fc_losses"].get<int>(), 0);
  ASSERT_FALSE(s["fc"]["pose"].is_null());
  // LOCAL_POSITION_NED (1, 2, -3) north-east-down is (2, 1, 3) east-north-up.
  EXPECT_NEAR(s["fc"]["pose"]["position_enu"][0].get<double>(), 2.0, 1e-6);
  EXPECT_NEAR(s["fc"]["pose"]["position_enu"][2].get<double>(), 3.0, 1e-6);
  EXPECT_GT(s["exploration"]["graph"]["nodes"].get<int>(), 0);
  EXPECT_GE(s["exploration"]["graph"]["edges"].get<int>(), 0);
  EXPECT_EQ(s["exploration"]["state"], "exploring");
  EXPECT_GT(s["exploration"]["coverage"].get<double>(), 0.0);
  EXPECT_GT(s["exploration"]["distance_m"].get<double>(), 0.5);
  EXPECT_EQ(s["exploration"]["collisions"].get<int>(), 0);
  for (const char* t : {"topex-sim", "topex-plan", "topex-fc"}) {
    ASSERT_TRUE(s["threads"].contains(t)) << t;
    EXPECT_TRUE(s["threads"][t].contains("pinned"));
    EXPECT_TRUE(s["threads"][t].contains("fifo"));
  }
  EXPECT_LT(s["stop_ms"].get<double>(), 1000.0);
  fs::remove(stats_path);
  fs::remove(err_path);
}

TEST(DaemonRun, SigtermStopsWithinOneSecond) {
  // Each signal with each pipeline: the staged one on SIGTERM, the serial baseline on SIGINT.
  for (auto [sig, pipeline] : {std::pair{SIGTERM, "staged"}, std::pair{SIGINT, "serial"}}) {
    fc::UdpSocket autopilot("127.0.0.1:0");
    const std::string stats_path = tempPath("stats-sig.json");
    const std::string err_path = tempPath("stderr-sig.txt");
    fs::remove(stats_path);
    Subprocess daemon({TOPEX_DAEMON_BINARY, "--world", "cave", "--fc-bind", "127.0.0.1:0",
                       "--fc-send", "127.0.0.1:" + std::to_string(autopilot.localAddress().port),
                       "--pipeline", pipeline, "--stats", stats_path},
                      err_path);
    // Running for real: wait for its first setpoint, then a little longer.
    const Seen seen = playAutopilot(autopilot, daemon, std::chrono::seconds(15), true);
    ASSERT_FALSE(seen.setpoints.empty()) << test::readFile(err_path);
    std::this_thread::sleep_for(std::chrono::milliseconds(500));
    const auto t0 = Clock::now();
    daemon.signal(sig);
    const auto code = daemon.wait(std::chrono::seconds(3));
    const double stop_s = std::chrono::duration<double>(Clock::now() - t0).count();
    ASSERT_TRUE(code.has_value()) << "still running 3 s after signal " << sig;
    EXPECT_EQ(*code, 0) << test::readFile(err_path);
    EXPECT_LT(stop_s, 1.0) << "signal " << sig;
    const nlohmann::json s = nlohmann::json::parse(test::readFile(stats_path));
    EXPECT_GT(s["exploration"]["scans_in"].get<int>(), 0);
    EXPECT_EQ(s["pipeline"], pipeline);
    EXPECT_GT(s["stages"]["planning"]["count"].get<int>(), 0) << pipeline;
    fs::remove(stats_path);
    fs::remove(err_path);
  }
}

TEST(DaemonRun, BadConfigExitsTwoWithoutStarting) {
  fc::UdpSocket autopilot("127.0.0.1:0");
  const std::string config = tempPath("bad.yaml");
  std::ofstream(config) << "daemon:\n  fc:\n    setpoint_rate_hz: 1\n";
  const std::string err_path = tempPath("stderr-bad.txt");
  Subprocess daemon({TOPEX_DAEMON_BINARY, "--config", config, "--fc-bind", "127.0.0.1:0",
                     "--fc-send", "127.0.0.1:" + std::to_string(autopilot.localAddress().port)},
                    err_path);
  const auto code = daemon.wait(std::chrono::seconds(10));
  ASSERT_TRUE(code.has_value());
  EXPECT_EQ(*code, 2);
  const std::string err = test::readFile(err_path);
  EXPECT_NE(err.find("daemon.fc.setpoint_rate_hz"), std::string::npos) << err;
  EXPECT_NE(err.find("must be in [2, 1000]"), std::string::npos) << err;
  std::vector<std::uint8_t> buf(300);
  EXPECT_EQ(autopilot.tryRecv(buf).status, fc::IoStatus::kWouldBlock) << "it sent something";

  // Command-line values are checked like the file's.
  Subprocess bad_send({TOPEX_DAEMON_BINARY, "--fc-send", "nowhere"}, err_path);
  ASSERT_EQ(bad_send.wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(test::readFile(err_path).find("daemon.fc.send"), std::string::npos);
  Subprocess bad_world({TOPEX_DAEMON_BINARY, "--world", "atlantis", "--fc-bind", "127.0.0.1:0"},
                       err_path);
  ASSERT_EQ(bad_world.wait(std::chrono::seconds(10)), 2);
  EXPECT_NE(test::readFile(err_path).find("unknown world 'atlantis'"), std::string::npos);
  fs::remove(config);
  fs::remove(err_path);
}

TEST(DaemonRun, HelpListsEveryOption) {
  const std::string err_path = tempPath("stderr-help.txt");
  Subprocess help({TOPEX_DAEMON_BINARY, "--help"}, err_path);
  std::string out;
  while (auto line = help.readLine(std::chrono::seconds(5))) out += *line + "\n";
  ASSERT_EQ(help.wait(std::chrono::seconds(5)), 0);
  for (const char* opt : {"--config", "--sensor", "--pipeline", "--world", "--fc-send",
                          "--fc-bind", "--duration", "--stats", "--help"}) {
    EXPECT_NE(out.find(opt), std::string::npos) << opt << " missing from:\n" << out;
  }
  fs::remove(err_path);
}

}  // namespace
}  // namespace topex::daemon
