// The network sensor thread on real loopback sockets: registered scans reassembled (a lost
// chunk drops only its scan, garbage is counted), and VLP-16 packets from the simulator's
// emulator assembled into rotations placed with the poses the feed hands over.

#include "topex/daemon/network_sensor.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/hil/vlp16_emulator.hpp"
#include "topex/sensors/scan_protocol.hpp"
#include "topex/sim/voxel_world.hpp"
#include "topex_rt/clock.hpp"

#include <gtest/gtest.h>
#include <spdlog/sinks/null_sink.h>
#include <spdlog/spdlog.h>

#include <chrono>
#include <mutex>
#include <thread>
#include <vector>

namespace topex::daemon {
namespace {

using namespace std::chrono_literals;

// Takes every scan and remembers it; plans nothing.
class CapturePipeline : public Pipeline {
 public:
  void start() override {}
  void stop() override {}
  bool pushScan(ScanMessage&& m) override {
    std::lock_guard lock(mutex_);
    scans_.push_back(std::move(m));
    return true;
  }
  void requestHome(const std::optional<Eigen::Vector3d>&) override {}
  bool latestPlan(PlanReader, PlanMessage&) override { return false; }
  PipelineStats stats() const override { return {}; }
  std::vector<ScanMessage> scans() const {
    std::lock_guard lock(mutex_);
    return scans_;
  }

 private:
  mutable std::mutex mutex_;
  std::vector<ScanMessage> scans_;
};

rt::DeadlineMonitorConfig monitorConfig() {
  rt::DeadlineMonitorConfig m;
  m.stages = {{"sensor", 30ms}};
  m.end_to_end_budget = 100ms;
  return m;
}

std::shared_ptr<spdlog::logger> quietLogger() {
  return std::make_shared<spdlog::logger>("test", std::make_shared<spdlog::sinks::null_sink_mt>());
}

// Waits until `done` holds or 3 s pass.
template <class Pred>
bool eventually(Pred done) {
  const auto until = std::chrono::steady_clock::now() + 3s;
  while (!done()) {
    if (std::chrono::steady_clock::now() > until) return false;
    std::this_thread::sleep_for(5ms);
  }
  return true;
}

Scan registeredScan(double x, std::size_t points) {
  Scan s;
  s.stamp = x;
  s.origin = Eigen::Vector3d(x, 1.0, 2.0);
  for (std::size_t i = 0; i < points; ++i) {
    const double a = 0.01 * static_cast<double>(i);
    s.points.emplace_back(x + 5.0 * std::cos(a), 1.0 + 5.0 * std::sin(a), 2.0 + 0.001 * static_cast<double>(i));
  }
  return s;
}

TEST(NetworkSensor, RegisteredScansArriveWholeAndALostChunkDropsOnlyItsScan) {
  DaemonConfig config;
  config.sensor = "scan";
  config.sensor_input.bind = "127.0.0.1:0";
  rt::SteadyClock clock;
  rt::DeadlineMonitor monitor(clock, monitorConfig());
  CapturePipeline pipeline;
  NetworkSensor sensor(config, clock, monitor, pipeline, {}, quietLogger(), clock.now());
  sensor.start();

  fc::UdpSocket sender("127.0.0.1:0");
  const fc::Ipv4Address to = sensor.localAddress();
  const auto send = [&](std::span<const std::uint8_t> bytes) {
    ASSERT_EQ(sender.sendTo(bytes, to).status, fc::IoStatus::kOk);
  };
  // Scan 0 whole; scan 1 with its second chunk lost; garbage; scan 2 with its chunks reversed.
  const Scan s0 = registeredScan(0.0, 300);
  const Scan s1 = registeredScan(1.0, 300);
  const Scan s2 = registeredScan(2.0, 300);
  ASSERT_GT(sensors::scanChunkCount(300), 2u);
  sensors::encodeScan(s0, 0, send);
  std::size_t chunk = 0;
  sensors::encodeScan(s1, 1, [&](std::span<const std::uint8_t> bytes) {
    if (chunk++ != 1) send(bytes);
  });
  const std::vector<std::uint8_t> garbage(100, 0xAB);
  send(garbage);
  std::vector<std::vector<std::uint8_t>> chunks;
  sensors::encodeScan(s2, 2, [&](std::span<const std::uint8_t> bytes) {
    chunks.emplace_back(bytes.begin(), bytes.end());
  });
  for (auto it = chunks.rbegin(); it != chunks.rend(); ++it) send(*it);

  ASSERT_TRUE(eventually([&] { return pipeline.scans().size() >= 2; }));
  std::this_thread::sleep_for(50ms);
  sensor.stop();
  const std::vector<ScanMessage> got = pipeline.scans();
  ASSERT_EQ(got.size(), 2u);
  EXPECT_NEAR(got[0].pose.position.x(), 0.0, 1e-6);
  EXPECT_NEAR(got[1].pose.position.x(), 2.0, 1e-6);
  ASSERT_EQ(got[1].scan.points.size(), 300u);
  EXPECT_NEAR((got[1].scan.points[299] - s2.points[299]).norm(), 0.0, 1e-5);
  EXPECT_LT(got[0].seq, got[1].seq);
  const NetworkSensorStats st = sensor.stats();
  EXPECT_EQ(st.scans, 2u);
  EXPECT_EQ(st.rejected, 1u);  // the garbage datagram
  ASSERT_TRUE(st.reassembler.has_value());
  EXPECT_EQ(st.reassembler->scans_lost, 1u);  // scan 1, incomplete when scan 2 completed
}

// Poses handed to the sensor thread as the link thread hands them, oldest first.
class PoseQueue {
 public:
  void push(const fc::VehiclePose& p) {
    std::lock_guard lock(mutex_);
    pending_.push_back(p);
  }
  PoseFeed feed() {
    return [this](fc::VehiclePose& out) {
      std::lock_guard lock(mutex_);
      if (pending_.empty()) return false;
      out = pending_.front();
      pending_.erase(pending_.begin());
      return true;
    };
  }

 private:
  std::mutex mutex_;
  std::vector<fc::VehiclePose> pending_;
};

DaemonConfig vlp16Config() {
  DaemonConfig config;
  config.sensor = "vlp16";
  config.sensor_input.bind = "127.0.0.1:0";
  return config;
}

// A VLP-16 network sensor, started, with its pose feed and a socket that sends it packets.
struct Vlp16Rig {
  const DaemonConfig config = vlp16Config();
  rt::SteadyClock clock;
  rt::DeadlineMonitor monitor{clock, monitorConfig()};
  CapturePipeline pipeline;
  PoseQueue poses;
  fc::UdpSocket sender{"127.0.0.1:0"};
  NetworkSensor sensor{config, clock, monitor, pipeline, poses.feed(), quietLogger(), clock.now()};

  Vlp16Rig() { sensor.start(); }
  void send(std::span<const std::uint8_t> bytes) {
    ASSERT_EQ(sender.sendTo(bytes, sensor.localAddress()).status, fc::IoStatus::kOk);
  }
};

// A closed 20 × 12 × 6 m room centred on the origin.
VoxelWorld closedRoom() {
  VoxelWorld world(Eigen::Vector3d(-10, -6, -3), Eigen::Vector3i(100, 60, 30), 0.2, false);
  for (int x = 0; x < 100; ++x) {
    for (int y = 0; y < 60; ++y) {
      for (int z = 0; z < 30; ++z) {
        if (x == 0 || y == 0 || z == 0 || x == 99 || y == 59 || z == 29) {
          world.setSolidCell(Eigen::Vector3i(x, y, z));
        }
      }
    }
  }
  return world;
}

TEST(NetworkSensor, Vlp16RotationsArePlacedWithTheAutopilotPoses) {
  // The vehicle hovers at `at`, turned by `yaw`.
  const VoxelWorld world = closedRoom();
  const Eigen::Vector3d at(3.0, -1.0, 0.5);
  const double yaw = 0.9;

  // The autopilot's poses are stamped when they "arrive", as the link thread stamps them.
  Vlp16Rig rig;
  rt::SteadyClock& clock = rig.clock;
  CapturePipeline& pipeline = rig.pipeline;
  PoseQueue& poses = rig.poses;
  NetworkSensor& sensor = rig.sensor;
  LidarParams lidar;
  hil::Vlp16Emulator emulator(lidar, 1234.5);
  const auto begin = std::chrono::steady_clock::now();
  double t = 0.0;
  while (t < 0.6) {
    // Real time, so that the sensor's clock-offset estimate sees true arrival times.
    std::this_thread::sleep_until(begin + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              std::chrono::duration<double>(t)));
    {
      fc::VehiclePose p;
      p.position_enu = at;
      p.yaw_enu = yaw;
      p.has_yaw = true;
      p.orientation_enu = Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ());
      p.received = clock.now();
      poses.push(p);
    }
    emulator.advance(world, nullptr, at, yaw, t, [&](std::span<const std::uint8_t> bytes) {
      rig.send(bytes);
    });
    t += 0.01;
  }
  ASSERT_TRUE(eventually([&] { return pipeline.scans().size() >= 3; }));
  sensor.stop();
  const std::vector<ScanMessage> got = pipeline.scans();
  for (const ScanMessage& m : got) {
    EXPECT_NEAR((m.pose.position - at).norm(), 0.0, 1e-6);
    EXPECT_NEAR(m.pose.yaw, yaw, 1e-6);
    ASSERT_GT(m.scan.points.size(), 5000u);
    int off_wall = 0;
    for (const Eigen::Vector3d& p : m.scan.points) {
      if (!world.isSolid(p + 0.05 * (p - at).normalized())) ++off_wall;
    }
    EXPECT_LT(off_wall, static_cast<int>(m.scan.points.size() / 100));
  }
  const NetworkSensorStats st = sensor.stats();
  EXPECT_EQ(st.rejected, 0u);
  ASSERT_TRUE(st.assembler.has_value());
  EXPECT_EQ(st.assembler->rotations_without_pose, 0u);
  ASSERT_TRUE(st.clock_offset_s.has_value());
}

TEST(NetworkSensor, PosesArePlacedAtTheAutopilotsStampsNotWhenTheyArrive) {
  // The vehicle flies along x at 2 m/s. The autopilot stamps each pose (ODOMETRY time_usec, on
  // a clock of its own); the link hands them over in bursts every 80 ms, as a loaded link
  // thread does. Placed at their arrival, the poses would lag the vehicle by up to 8 cm.
  const VoxelWorld world = closedRoom();
  const Eigen::Vector3d start(-2.0, 0.5, 0.0);
  const Eigen::Vector3d velocity(2.0, 0.0, 0.0);
  const auto positionAt = [&](double t) -> Eigen::Vector3d { return start + t * velocity; };
  constexpr double kSensorMinusSim = 1234.5;  // s
  constexpr double kAutopilotMinusSim = 77.0;  // s

  Vlp16Rig rig;
  rt::SteadyClock& clock = rig.clock;
  CapturePipeline& pipeline = rig.pipeline;
  PoseQueue& poses = rig.poses;
  NetworkSensor& sensor = rig.sensor;
  LidarParams lidar;
  // The VLP-16's own 0.2°, at which the packets' timing is the real one (coarser, the emulator
  // stamps each packet a few ms before its last firing and the sensor clock lags by that).
  lidar.horizontal_resolution_deg = 0.2;
  hil::Vlp16Emulator emulator(lidar, kSensorMinusSim);
  std::vector<fc::VehiclePose> held;  // stamped by the autopilot, not yet through the link
  const auto begin = std::chrono::steady_clock::now();
  for (int tick = 0; tick <= 100; ++tick) {
    const double t = 0.01 * tick;
    std::this_thread::sleep_until(begin + std::chrono::duration_cast<std::chrono::nanoseconds>(
                                              std::chrono::duration<double>(t)));
    fc::VehiclePose p;
    p.source = fc::PoseSource::kOdometry;
    p.position_enu = positionAt(t);
    p.has_yaw = true;
    p.fc_time_us = static_cast<std::uint64_t>(std::llround((t + kAutopilotMinusSim) * 1e6));
    held.push_back(p);
    if (tick % 8 == 0) {
      for (fc::VehiclePose& h : held) {
        h.received = clock.now();
        poses.push(h);
      }
      held.clear();
    }
    emulator.advance(world, nullptr, positionAt(t), 0.0, t, [&](std::span<const std::uint8_t> bytes) {
      rig.send(bytes);
    });
  }
  ASSERT_TRUE(eventually([&] { return pipeline.scans().size() >= 6; }));
  sensor.stop();
  const NetworkSensorStats st = sensor.stats();
  ASSERT_TRUE(st.assembler.has_value());
  EXPECT_EQ(st.assembler->rotations_without_pose, 0u);
  EXPECT_EQ(st.assembler->poses_rejected, 0u);
  ASSERT_TRUE(st.pose_clock_offset_s.has_value());
  for (const ScanMessage& m : pipeline.scans()) {
    // The scan's stamp is its mid time on the sensor clock.
    const Eigen::Vector3d truth = positionAt(m.scan.stamp - kSensorMinusSim);
    // Placed at arrival they are 2-12 cm off; what is left here is the test's own sending
    // (under 1 mm in a plain build, about 1 cm in a ThreadSanitizer one, where computing the
    // packets delays each send).
    EXPECT_LT((m.pose.position - truth).norm(), 0.025) << "scan at " << m.scan.stamp;
  }
}

}  // namespace
}  // namespace topex::daemon
