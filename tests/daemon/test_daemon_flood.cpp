// A flood of garbage on every port topexd listens on, while it flies: hundreds of thousands of
// datagrams a second for a few seconds on loopback — random bytes of random lengths and
// near-valid ones (a MAVLink 2 frame with a bad checksum, a VLP-16 packet with one bad field, a
// scan chunk with a bad CRC or header) — to the flight-controller port and the sensor port, and
// garbage lines and over-long lines on the control socket. The daemon must survive, count what it
// dropped, keep handling the valid traffic in between (rotations assembled, poses taken, the map
// growing during the flood) and keep the setpoint stream on time.
//
// The first test flies the cave with `topex sim --serve` as the drone (VLP-16 sensor); a relay in
// this test stands between the daemon's setpoints and the simulator, so that the stream's gaps
// are timed on arrival. The second runs the registered-scan sensor with this test as the SLAM
// system and the autopilot.

#include <gtest/gtest.h>

#include <arpa/inet.h>
#include <netinet/in.h>
#include <poll.h>
#include <sys/socket.h>
#include <sys/un.h>
#include <unistd.h>

#include <Eigen/Core>
#include <algorithm>
#include <array>
#include <atomic>
#include <chrono>
#include <cmath>
#include <cstdio>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <limits>
#include <mutex>
#include <nlohmann/json.hpp>
#include <optional>
#include <random>
#include <regex>
#include <string>
#include <thread>
#include <vector>

#include "garbage.hpp"
#include "e2e_util.hpp"
#include "subprocess.hpp"
#include "topex/fc/ned_enu.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/messages.hpp"
#include "topex/mavlink/sender.hpp"
#include "topex/sensors/scan_protocol.hpp"
#include "topex/sensors/vlp16_packet.hpp"

namespace topex::daemon {
namespace {

namespace fs = std::filesystem;
namespace mav = topex::mavlink;
using Clock = std::chrono::steady_clock;
using test::Bytes;
using test::ControlFlood;
using test::Flooder;
using test::Port;
using test::Subprocess;
using test::count;
using test::since;
using test::ctlStatus;
using test::floodControlSocket;
using test::garbagePool;

std::string tempPath(const std::string& name) { return test::tempPath("topex-flood", name); }

// A loopback UDP port nobody holds right now (bound, read, closed).
int freePort() {
  fc::UdpSocket s("127.0.0.1:0");
  return s.localAddress().port;
}

std::string loopback(int port) { return "127.0.0.1:" + std::to_string(port); }

nlohmann::json readJson(const std::string& path) {
  std::ifstream in(path);
  EXPECT_TRUE(in.good()) << path;
  return nlohmann::json::parse(in, nullptr, /*allow_exceptions=*/false);
}

// ---- The setpoint stream ---------------------------------------------------------------------

struct Setpoint {
  double t = 0.0;  // s since the test began, on arrival
  Eigen::Vector3d enu = Eigen::Vector3d::Zero();
};

// The longest wait for a setpoint that falls in [from, to], counting the wait into the window
// and out of it; and how many arrived within it.
struct Stream {
  double max_gap_s = 0.0;
  std::size_t count = 0;
  double rate_hz = 0.0;
};

Stream streamWithin(const std::vector<Setpoint>& s, double from, double to) {
  Stream r;
  for (std::size_t i = 1; i < s.size(); ++i) {
    if (s[i].t < from || s[i - 1].t > to) continue;
    r.max_gap_s = std::max(r.max_gap_s, s[i].t - s[i - 1].t);
  }
  for (const Setpoint& p : s) r.count += p.t >= from && p.t <= to ? 1 : 0;
  r.rate_hz = to > from ? static_cast<double>(r.count) / (to - from) : 0.0;
  // No setpoint after the window: the wait is still running at its end.
  if (s.empty() || s.back().t < to) r.max_gap_s = std::numeric_limits<double>::infinity();
  return r;
}

// Between the daemon and the simulator: takes the daemon's datagrams on its own port, times each
// setpoint as it arrives and hands the datagram on unchanged.
class SetpointRelay {
 public:
  SetpointRelay(Clock::time_point begin, std::optional<fc::Ipv4Address> forward_to)
      : begin_(begin), socket_("127.0.0.1:0"), forward_to_(forward_to) {
    thread_ = std::thread([this] { run(); });
  }
  ~SetpointRelay() {
    stop_ = true;
    thread_.join();
  }
  SetpointRelay(const SetpointRelay&) = delete;
  SetpointRelay& operator=(const SetpointRelay&) = delete;

  int port() const { return socket_.localAddress().port; }
  fc::UdpSocket& socket() { return socket_; }
  std::optional<fc::Ipv4Address> daemon() const {
    std::lock_guard lock(mutex_);
    return daemon_;
  }
  std::vector<Setpoint> setpoints() const {
    std::lock_guard lock(mutex_);
    return setpoints_;
  }

 private:
  void run() {
    mav::DatagramParser parser;
    Bytes buf(mav::kMaxDatagramLen);
    while (!stop_) {
      pollfd p{socket_.fd(), POLLIN, 0};
      ::poll(&p, 1, 5);
      for (;;) {
        const fc::RecvResult r = socket_.tryRecv(buf);
        if (r.status != fc::IoStatus::kOk) break;
        const double t = since(begin_);
        const std::span<const std::uint8_t> bytes(buf.data(), r.size);
        parser.parse(
            bytes,
            [&](const mav::Frame& f) {
              if (auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(f)) {
                std::lock_guard lock(mutex_);
                setpoints_.push_back({t, fc::nedToEnu(Eigen::Vector3d(sp->x, sp->y, sp->z))});
              }
            },
            [](const auto&) {});
        {
          std::lock_guard lock(mutex_);
          daemon_ = r.from;
        }
        if (forward_to_) (void)socket_.sendTo(bytes, *forward_to_);
      }
    }
  }

  Clock::time_point begin_;
  fc::UdpSocket socket_;
  std::optional<fc::Ipv4Address> forward_to_;
  std::atomic<bool> stop_{false};
  mutable std::mutex mutex_;
  std::vector<Setpoint> setpoints_;
  std::optional<fc::Ipv4Address> daemon_;
  std::thread thread_;
};

double distance(const nlohmann::json& a, const nlohmann::json& b) {
  if (!a.is_array() || !b.is_array()) return 0.0;
  const Eigen::Vector3d p(a[0].get<double>(), a[1].get<double>(), a[2].get<double>());
  const Eigen::Vector3d q(b[0].get<double>(), b[1].get<double>(), b[2].get<double>());
  return (p - q).norm();
}

// The flood's size: per UDP port, paced; small enough to stay within a few seconds on a loaded
// 2-core machine, large enough to be a flood (the kernel drops what the daemon cannot take).
constexpr double kRatePerPort = 150'000.0;  // datagrams/s
constexpr std::uint64_t kLimitPerPort = 450'000;
constexpr auto kFloodFor = std::chrono::milliseconds(4000);
// Of what was sent, the share the daemon must have read and counted (the rest the kernel dropped
// at the full receive buffer): measured 43–95 % per port on a busy 2-core machine (RELIABILITY.md).
constexpr double kCountedShare = 0.05;

TEST(DaemonFlood, GarbageOnEveryPortWhileFlyingTheVlp16Mission) {
  const Clock::time_point begin = Clock::now();
  const int fc_port = freePort();
  const int lidar_port = freePort();
  const int sim_port = freePort();
  const std::string stats = tempPath("vlp16-stats.json");
  const std::string run = tempPath("vlp16-run");
  const std::string ctl = tempPath("vlp16.sock");
  fs::remove_all(run);
  fs::remove(stats);

  SetpointRelay relay(begin, fc::resolve(loopback(sim_port)));
  Subprocess planner({TOPEX_DAEMON_BINARY, "--sensor", "vlp16", "--sensor-bind", loopback(lidar_port),
                      "--fc-bind", loopback(fc_port), "--fc-send", loopback(relay.port()),
                      "--duration", "90", "--stats", stats, "--control-socket", ctl},
                     tempPath("vlp16-topexd.log"));
  Subprocess drone({TOPEX_BINARY, "sim", "--serve", "--world", "cave", "--time-limit", "24",
                    "--mavlink-send", loopback(fc_port), "--mavlink-bind", loopback(sim_port),
                    "--lidar-send", loopback(lidar_port), "--out", run, "--no-plots", "--quiet"},
                   tempPath("vlp16-serve.log"));

  // Exploring first: the flood begins once the vehicle is flying the planner's goals.
  std::optional<nlohmann::json> before;
  while (since(begin) < 30.0) {
    std::this_thread::sleep_for(std::chrono::milliseconds(250));
    ASSERT_FALSE(planner.wait(std::chrono::milliseconds(0)))
        << test::readFile(tempPath("vlp16-topexd.log"));
    before = ctlStatus(ctl);
    if (since(begin) > 7.0 && before && before->value("planner_status", "") == "exploring" &&
        relay.setpoints().size() > 20) {
      break;
    }
  }
  ASSERT_TRUE(before) << "no status over the control socket";
  ASSERT_EQ(before->value("planner_status", ""), "exploring") << before->dump();

  const double flood_begin = since(begin);
  Flooder fc_flood(fc_port, garbagePool(Port::kMavlink, 4096, 1), kRatePerPort, kLimitPerPort,
                   kFloodFor);
  Flooder lidar_flood(lidar_port, garbagePool(Port::kVlp16, 4096, 2), kRatePerPort, kLimitPerPort,
                      kFloodFor);
  ControlFlood control[2];
  std::thread control_threads[2];
  for (int i = 0; i < 2; ++i) {
    control_threads[i] = std::thread(
        [&, i] { control[i] = floodControlSocket(ctl, kFloodFor, 10 + static_cast<std::uint32_t>(i)); });
  }
  // A legitimate client during the flood is served.
  std::this_thread::sleep_for(kFloodFor / 2);
  const std::optional<nlohmann::json> during = ctlStatus(ctl);
  fc_flood.join();
  lidar_flood.join();
  for (auto& t : control_threads) t.join();
  const double flood_end = since(begin);
  const std::optional<nlohmann::json> after = ctlStatus(ctl);

  std::string drone_out;
  while (auto line = drone.readLine(std::chrono::seconds(60))) drone_out += *line + "\n";
  ASSERT_EQ(drone.wait(std::chrono::seconds(10)), 0)
      << drone_out << test::readFile(tempPath("vlp16-serve.log"));
  planner.signal(SIGTERM);
  ASSERT_EQ(planner.wait(std::chrono::seconds(15)), 0) << test::readFile(tempPath("vlp16-topexd.log"));

  // The flood was one: what was sent, at what rate.
  const double fc_rate = fc_flood.rate();
  const double lidar_rate = lidar_flood.rate();
  ControlFlood c;
  for (const ControlFlood& f : control) {
    c.connections += f.connections;
    c.lines += f.lines;
    c.long_lines += f.long_lines;
    c.answers += f.answers;
  }
  std::printf("flood %.1f-%.1f s: fc %llu datagrams at %.0f/s, vlp16 %llu at %.0f/s; control socket "
              "%llu connections, %llu garbage lines, %llu over-long, %llu answers\n",
              flood_begin, flood_end, static_cast<unsigned long long>(fc_flood.sent()), fc_rate,
              static_cast<unsigned long long>(lidar_flood.sent()), lidar_rate,
              static_cast<unsigned long long>(c.connections), static_cast<unsigned long long>(c.lines),
              static_cast<unsigned long long>(c.long_lines), static_cast<unsigned long long>(c.answers));
  EXPECT_GT(fc_flood.sent() + lidar_flood.sent(), 200'000u);
  EXPECT_GT(c.lines, 100u);

  // The goal stream kept its time through the flood (20 Hz; PX4 leaves offboard below 2 Hz).
  const std::vector<Setpoint> setpoints = relay.setpoints();
  const Stream flood = streamWithin(setpoints, flood_begin, flood_end);
  const Stream whole = streamWithin(setpoints, setpoints.empty() ? 0.0 : setpoints.front().t, flood_end + 5.0);
  std::printf("setpoints during the flood: %zu at %.1f Hz, max gap %.3f s (from the first to 5 s "
              "after the flood: %.1f Hz, max gap %.3f s)\n",
              flood.count, flood.rate_hz, flood.max_gap_s, whole.rate_hz, whole.max_gap_s);
  EXPECT_LT(flood.max_gap_s, 0.5);
  EXPECT_GT(flood.rate_hz, 5.0);

  // A client of the control socket was served during the flood, and the vehicle kept moving on
  // the daemon's goals.
  ASSERT_TRUE(during) << "the control socket did not answer a status request during the flood";
  ASSERT_TRUE(after);
  const double moved = distance((*after)["position"], (*before)["position"]);
  std::printf("during the flood the vehicle moved %.1f m\n", moved);
  EXPECT_GT(moved, 0.5);
  EXPECT_TRUE(after->value("fc_alive", false));

  const nlohmann::json s = readJson(stats);
  ASSERT_FALSE(s.is_discarded());
  // What the simulator sent that was valid.
  const std::regex sent_re(R"(sent (\d+) VLP-16 packets \((\d+) rotations\), (\d+) heartbeats, (\d+) poses)");
  std::smatch m;
  ASSERT_TRUE(std::regex_search(drone_out, m, sent_re)) << drone_out;
  const std::uint64_t sim_packets = std::stoull(m[1]);
  const std::uint64_t sim_rotations = std::stoull(m[2]);
  const std::uint64_t sim_poses = std::stoull(m[4]);
  const std::uint64_t sim_frames = std::stoull(m[3]) + sim_poses;

  // The flight-controller port: every garbage datagram read was counted (rejected, or foreign
  // when well-formed), and a good part of the flood was read rather than lost in the kernel.
  const std::uint64_t fc_in = count(s["datagrams"]["in"]);
  const std::uint64_t fc_rejected = count(s["datagrams"]["rejected"]);
  const std::uint64_t fc_foreign = count(s["fc"]["foreign_frames"]);
  const std::uint64_t fc_garbage_read = fc_in > sim_frames ? fc_in - sim_frames : 0;
  std::printf("fc port: %llu datagrams read (%llu valid sent by the simulator), %llu rejected, %llu "
              "foreign; %.0f %% of the flood read\n",
              static_cast<unsigned long long>(fc_in), static_cast<unsigned long long>(sim_frames),
              static_cast<unsigned long long>(fc_rejected), static_cast<unsigned long long>(fc_foreign),
              100.0 * static_cast<double>(fc_garbage_read) / static_cast<double>(fc_flood.sent()));
  EXPECT_GE(fc_rejected + fc_foreign, fc_garbage_read) << s["fc"].dump(2);
  EXPECT_GT(static_cast<double>(fc_garbage_read), kCountedShare * static_cast<double>(fc_flood.sent()));
  for (const char* reason : {"bad_magic", "bad_crc", "truncated", "unknown_message", "incompat_flags"}) {
    EXPECT_GT(count(s["fc"]["rejected_by_reason"][reason]), 0u) << reason;
  }
  EXPECT_GT(fc_foreign, 0u);

  // The VLP-16 port: one reject per garbage datagram read, by reason; the rotations assembled.
  const nlohmann::json& in = s["sensor_input"];
  const std::uint64_t lidar_in = count(in["datagrams"]);
  const std::uint64_t lidar_rejected = count(in["rejected"]);
  const std::uint64_t lidar_garbage_read = lidar_in > sim_packets ? lidar_in - sim_packets : 0;
  std::printf("vlp16 port: %llu datagrams read (%llu valid sent), %llu rejected; %.0f %% of the flood "
              "read; rotations %llu of the simulator's %llu\n",
              static_cast<unsigned long long>(lidar_in), static_cast<unsigned long long>(sim_packets),
              static_cast<unsigned long long>(lidar_rejected),
              100.0 * static_cast<double>(lidar_garbage_read) / static_cast<double>(lidar_flood.sent()),
              static_cast<unsigned long long>(count(in["vlp16"]["rotations"])),
              static_cast<unsigned long long>(sim_rotations));
  EXPECT_GE(lidar_rejected, lidar_garbage_read) << in.dump(2);
  EXPECT_LE(lidar_rejected, lidar_in);
  EXPECT_GT(static_cast<double>(lidar_garbage_read),
            kCountedShare * static_cast<double>(lidar_flood.sent()));
  for (const char* reason : {"truncated", "oversized", "bad_block_flag", "bad_azimuth", "bad_timestamp",
                             "bad_return_mode", "bad_product_id"}) {
    EXPECT_GT(count(in["reject_reasons"][reason]), 0u) << reason << "\n" << in.dump(2);
  }
  // Valid traffic handled during the flood: of the rotations and poses the simulator sent while
  // it lasted (10 and 50 a second), fewer than half the rotations and three quarters of the poses
  // went missing (measured: 1–8 of ~41 rotations, 25–55 of ~205 poses).
  const double flood_s = flood_end - flood_begin;
  const std::uint64_t rotations = count(in["vlp16"]["rotations"]);
  const std::uint64_t poses = count(s["fc"]["poses_in"]);
  EXPECT_LT(static_cast<double>(sim_rotations - std::min(sim_rotations, rotations)), 0.5 * 10.0 * flood_s)
      << in.dump(2);
  EXPECT_LT(static_cast<double>(sim_poses - std::min(sim_poses, poses)), 0.75 * 50.0 * flood_s)
      << s["fc"].dump(2);
  std::printf("valid traffic: %llu of %llu rotations assembled, %llu of %llu poses taken\n",
              static_cast<unsigned long long>(rotations), static_cast<unsigned long long>(sim_rotations),
              static_cast<unsigned long long>(poses), static_cast<unsigned long long>(sim_poses));

  // The control socket: every garbage line answered with an error and counted; the over-long
  // ones closed their connection.
  const nlohmann::json& sock = s["operator"]["socket"];
  EXPECT_GE(count(sock["malformed"]) + count(sock["oversize"]), c.answers) << sock.dump();
  EXPECT_GE(c.answers, (c.lines + c.long_lines) * 9 / 10);
  EXPECT_GE(count(sock["oversize"]), c.long_lines * 9 / 10);
  EXPECT_EQ(s["operator"]["state"], "exploring");  // no garbage line commanded anything

  // And the mission: the vehicle flew the daemon's goals, without a collision, and saw more.
  const nlohmann::json summary = readJson(run + "/summary.json");
  ASSERT_FALSE(summary.is_discarded());
  EXPECT_GT(summary["distance_m"].get<double>(), 5.0) << drone_out;
  EXPECT_EQ(summary["collisions"].get<int>(), 0) << drone_out;
  fs::remove_all(run);
}

// A synthetic registered scan: a corridor along +x (walls at y = ±2, floor and ceiling) that the
// sender sees farther down with every scan, up to 8 m. Two chunks: a scan is lost with any one of
// its chunks, and the test is of the daemon's handling, not of how the kernel's drops compound.
Scan corridorScan(int k) {
  Scan scan;
  scan.origin = Eigen::Vector3d(0, 0, 1.5);
  scan.stamp = 0.1 * k;
  const double length = std::min(4.0 + 0.25 * k, 8.0);
  for (double x = 0.5; x <= length; x += 0.5) {
    for (double z = 0.25; z < 3.0; z += 0.5) {
      scan.points.emplace_back(x, 2.0, z);
      scan.points.emplace_back(x, -2.0, z);
    }
    scan.points.emplace_back(x, 0.0, 0.0);
    scan.points.emplace_back(x, 0.0, 3.0);
  }
  return scan;
}

TEST(DaemonFlood, GarbageOnTheRegisteredScanPort) {
  const Clock::time_point begin = Clock::now();
  const int fc_port = freePort();
  const int scan_port = freePort();
  const std::string stats = tempPath("scan-stats.json");
  const std::string ctl = tempPath("scan.sock");
  fs::remove(stats);

  SetpointRelay autopilot(begin, std::nullopt);  // this test is the autopilot
  Subprocess planner({TOPEX_DAEMON_BINARY, "--sensor", "scan", "--sensor-bind", loopback(scan_port),
                      "--fc-bind", loopback(fc_port), "--fc-send", loopback(autopilot.port()),
                      "--duration", "60", "--stats", stats, "--control-socket", ctl},
                     tempPath("scan-topexd.log"));

  // The SLAM system: a scan every 100 ms; and the autopilot's heartbeat and position.
  std::atomic<bool> stop{false};
  std::atomic<std::uint64_t> chunks_sent{0};
  std::atomic<std::uint64_t> scans_sent{0};
  std::thread sender([&] {
    fc::UdpSocket out("127.0.0.1:0");
    const fc::Ipv4Address scan_to = fc::resolve(loopback(scan_port));
    const fc::Ipv4Address fc_to = fc::resolve(loopback(fc_port));
    mav::Sender fcu(1, mav::kMavCompIdAutopilot1);
    auto next = Clock::now();
    for (int k = 0; !stop; ++k) {
      chunks_sent += sensors::encodeScan(corridorScan(k), static_cast<std::uint32_t>(k),
                                         [&](std::span<const std::uint8_t> d) { (void)out.sendTo(d, scan_to); });
      ++scans_sent;
      mav::FrameBuffer f{};
      mav::LocalPositionNed pos{static_cast<std::uint32_t>(k * 100), 0.0f, 0.0f, -1.5f, 0, 0, 0};
      (void)out.sendTo(std::span<const std::uint8_t>(f.data(), fcu.encode(pos, f)), fc_to);
      if (k % 5 == 0) {
        mav::Heartbeat hb{0, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 129, mav::kMavStateActive, 3};
        (void)out.sendTo(std::span<const std::uint8_t>(f.data(), fcu.encode(hb, f)), fc_to);
      }
      next += std::chrono::milliseconds(100);
      std::this_thread::sleep_until(next);
    }
  });

  std::this_thread::sleep_for(std::chrono::seconds(4));
  const std::optional<nlohmann::json> before = ctlStatus(ctl);
  const double flood_begin = since(begin);
  const std::uint64_t scans_before = scans_sent;
  Flooder scan_flood(scan_port, garbagePool(Port::kScan, 4096, 3), kRatePerPort, kLimitPerPort, kFloodFor);
  Flooder fc_flood(fc_port, garbagePool(Port::kMavlink, 4096, 4), kRatePerPort, kLimitPerPort, kFloodFor);
  scan_flood.join();
  fc_flood.join();
  const double flood_end = since(begin);
  const std::uint64_t scans_during = scans_sent - scans_before;
  const std::optional<nlohmann::json> after = ctlStatus(ctl);
  std::this_thread::sleep_for(std::chrono::seconds(1));
  stop = true;
  sender.join();
  planner.signal(SIGTERM);
  ASSERT_EQ(planner.wait(std::chrono::seconds(15)), 0) << test::readFile(tempPath("scan-topexd.log"));

  std::printf("flood %.1f-%.1f s: scan %llu datagrams at %.0f/s, fc %llu at %.0f/s\n", flood_begin,
              flood_end, static_cast<unsigned long long>(scan_flood.sent()), scan_flood.rate(),
              static_cast<unsigned long long>(fc_flood.sent()), fc_flood.rate());
  EXPECT_GT(scan_flood.sent() + fc_flood.sent(), 200'000u);

  const Stream flood = streamWithin(autopilot.setpoints(), flood_begin, flood_end);
  std::printf("setpoints during the flood: %zu at %.1f Hz, max gap %.3f s\n", flood.count, flood.rate_hz,
              flood.max_gap_s);
  EXPECT_LT(flood.max_gap_s, 0.5);
  EXPECT_GT(flood.rate_hz, 5.0);
  ASSERT_TRUE(before);
  ASSERT_TRUE(after) << "the control socket did not answer right after the flood";
  EXPECT_TRUE(after->value("fc_alive", false));

  const nlohmann::json s = readJson(stats);
  ASSERT_FALSE(s.is_discarded());
  const nlohmann::json& in = s["sensor_input"];
  const std::uint64_t read = count(in["datagrams"]);
  const std::uint64_t rejected = count(in["rejected"]);
  const std::uint64_t garbage_read = read > chunks_sent ? read - chunks_sent : 0;
  std::printf("scan port: %llu datagrams read (%llu valid chunks sent in %llu scans), %llu rejected; "
              "%.0f %% of the flood read; scans completed %llu\n",
              static_cast<unsigned long long>(read), static_cast<unsigned long long>(chunks_sent.load()),
              static_cast<unsigned long long>(scans_sent.load()), static_cast<unsigned long long>(rejected),
              100.0 * static_cast<double>(garbage_read) / static_cast<double>(scan_flood.sent()),
              static_cast<unsigned long long>(count(in["scan"]["scans_completed"])));
  EXPECT_GE(rejected, garbage_read) << in.dump(2);
  EXPECT_GT(static_cast<double>(garbage_read), kCountedShare * static_cast<double>(scan_flood.sent()));
  for (const char* reason : {"truncated", "oversized", "bad_magic", "bad_version", "bad_crc",
                             "bad_point_count", "bad_flags", "bad_chunk_index", "non_finite_header"}) {
    EXPECT_GT(count(in["reject_reasons"][reason]), 0u) << reason << "\n" << in.dump(2);
  }
  // None of the refused chunks broke a scan in flight.
  EXPECT_EQ(count(in["reject_reasons"]["stale"]) + count(in["reject_reasons"]["inconsistent"]) +
                count(in["reject_reasons"]["duplicate"]),
            0u)
      << in.dump(2);
  // Valid scans handled during the flood: of those sent while it lasted, at least a quarter
  // completed. (The kernel drops valid chunks at the full receive buffer like the garbage: 5 to 11
  // of 30 scans were lost in the runs measured, RELIABILITY.md.)
  const std::uint64_t completed = count(in["scan"]["scans_completed"]);
  const std::uint64_t sent = scans_sent;
  std::printf("valid traffic: %llu of %llu scans completed (%llu sent during the flood)\n",
              static_cast<unsigned long long>(completed), static_cast<unsigned long long>(sent),
              static_cast<unsigned long long>(scans_during));
  EXPECT_LT(sent - std::min(sent, completed), scans_during * 3 / 4) << in.dump(2);
  EXPECT_GE(count(s["datagrams"]["rejected"]) + count(s["fc"]["foreign_frames"]),
            count(s["datagrams"]["in"]) - std::min<std::uint64_t>(count(s["datagrams"]["in"]), sent * 2));
}

}  // namespace
}  // namespace topex::daemon
