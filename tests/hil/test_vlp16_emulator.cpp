// The simulator's VLP-16 against our decoder and assembler: packets of a real-shaped rotation,
// decoded and placed with the vehicle pose, must land on the walls the lock-step LiDAR sees, in
// the directions they were cast in (a mirrored or rotated frame would put them in open space).

#include "topex/hil/vlp16_emulator.hpp"
#include "topex/sensors/vlp16_assembler.hpp"
#include "topex/sensors/vlp16_packet.hpp"
#include "topex/sim/voxel_world.hpp"

#include <gtest/gtest.h>

#include <Eigen/Geometry>

#include <cmath>
#include <vector>

namespace topex::hil {
namespace {

// A closed 20 × 12 × 6 m room, with a pillar off-centre so that a mirrored scan cannot fit.
VoxelWorld room() {
  VoxelWorld w(Eigen::Vector3d(-10, -6, -3), Eigen::Vector3i(100, 60, 30), 0.2, /*solid=*/false);
  for (int x = 0; x < 100; ++x) {
    for (int y = 0; y < 60; ++y) {
      for (int z = 0; z < 30; ++z) {
        const bool wall = x == 0 || y == 0 || z == 0 || x == 99 || y == 59 || z == 29;
        const bool pillar = x >= 60 && x < 65 && y >= 40 && y < 45;
        if (wall || pillar) w.setSolidCell(Eigen::Vector3i(x, y, z));
      }
    }
  }
  return w;
}

struct Decoded {
  std::vector<Eigen::Vector3d> points;
  std::uint64_t packets = 0;
  std::uint64_t rejected = 0;
};

// Spins the emulator for `seconds` at a fixed pose and assembles what it sent.
Decoded spin(const VoxelWorld& world, const Eigen::Vector3d& position, double yaw, double seconds) {
  LidarParams lidar;  // 1°, 10 Hz
  Vlp16Emulator emulator(lidar, /*sensor_clock_offset_s=*/1800.0);
  sensors::Vlp16AssemblerParams params;
  sensors::Vlp16Assembler assembler(params);
  sensors::PoseSample pose;
  pose.position = position;
  pose.orientation = Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()));
  // The sensor clock runs 1800 s ahead of the simulation; poses are stamped in it.
  for (double t = 0.0; t <= seconds + 0.5; t += 0.01) {
    pose.stamp_s = 1800.0 + t;
    assembler.addPose(pose);
  }
  Decoded out;
  Scan scan;
  emulator.advance(world, nullptr, position, yaw, seconds, [&](std::span<const std::uint8_t> bytes) {
    ++out.packets;
    const auto packet = sensors::decodeVlp16(bytes);
    if (!packet) {
      ++out.rejected;
      return;
    }
    assembler.addPacket(*packet);
    if (assembler.takeScan(scan)) {
      out.points.insert(out.points.end(), scan.points.begin(), scan.points.end());
    }
  });
  return out;
}

TEST(Vlp16Emulator, SendsTheVlp16PacketRateAtItsResolution) {
  const VoxelWorld world = room();
  const Decoded d = spin(world, Eigen::Vector3d(0, 0, 0), 0.0, 1.0);
  // 360 sequences per rotation at 1°, 24 per packet: 15 packets per rotation, 10 rotations.
  EXPECT_EQ(d.packets, 150u);
  EXPECT_EQ(d.rejected, 0u);
}

TEST(Vlp16Emulator, DecodedPointsLieOnTheWallsTheSimulatedLidarSees) {
  const VoxelWorld world = room();
  const Eigen::Vector3d position(-2.0, 1.0, 0.3);
  for (const double yaw : {0.0, 0.7, -2.4}) {
    const Decoded d = spin(world, position, yaw, 0.35);
    ASSERT_GT(d.points.size(), 5000u) << "yaw " << yaw;  // 16 × 360 per rotation, all hit
    int off_wall = 0;
    for (const Eigen::Vector3d& p : d.points) {
      // Just behind the return along the beam is solid; 2 mm and 0.01° quantisation apart.
      const Eigen::Vector3d beam = (p - position).normalized();
      if (!world.isSolid(p + 0.05 * beam)) ++off_wall;
    }
    EXPECT_LT(off_wall, static_cast<int>(d.points.size() / 100)) << "yaw " << yaw;

    // Each return at the range the world has in its direction: a frame mirrored or turned by
    // the wrong yaw would put most of them at another wall's distance.
    int wrong_range = 0;
    for (const Eigen::Vector3d& p : d.points) {
      const Eigen::Vector3d beam = p - position;
      const double expected = world.castRay(position, beam.normalized(), 50.0, [](size_t, double) {});
      if (std::abs(expected - beam.norm()) > 0.05) ++wrong_range;
    }
    EXPECT_LT(wrong_range, static_cast<int>(d.points.size() / 100)) << "yaw " << yaw;
  }
}

TEST(Vlp16Emulator, TheTimestampWrapsAtTheHourAsTheSensorsDoes) {
  const VoxelWorld world = room();
  LidarParams lidar;
  Vlp16Emulator emulator(lidar, /*sensor_clock_offset_s=*/3599.95);
  std::vector<std::uint32_t> stamps;
  emulator.advance(world, nullptr, Eigen::Vector3d::Zero(), 0.0, 0.1,
                   [&](std::span<const std::uint8_t> bytes) {
                     const auto packet = sensors::decodeVlp16(bytes);
                     ASSERT_TRUE(packet.has_value());
                     stamps.push_back(packet->timestamp_us);
                   });
  ASSERT_GE(stamps.size(), 10u);
  EXPECT_GT(stamps.front(), 3'599'900'000u);
  EXPECT_LT(stamps.back(), 100'000u);  // past the hour: µs from 0 again
}

}  // namespace
}  // namespace topex::hil
