#pragma once
// The simulated LiDAR as a VLP-16 on the wire: fires the 16 lasers sequence by sequence as the
// head spins, each from the vehicle pose of its own moment, against the ground truth, and
// packs the returns into 1206-byte data packets as the sensor sends them.

#include "topex/sensors/vlp16_packet.hpp"
#include "topex/sim/ground_truth.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "topex/sim/voxel_world.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <functional>
#include <span>

namespace topex::hil {

// Receives one encoded packet.
using PacketSink = std::function<void(std::span<const std::uint8_t>)>;

// Spins at lidar.rate_hz with one firing sequence per lidar.horizontal_resolution_deg; at the
// VLP-16's own 0.2° (10 Hz) that is its real 754 packets per second. Between two sequences the
// sensor clock advances by the spin, not by the VLP-16's fixed 55.296 µs, so a decoder places
// the points of one packet up to a few ms early at coarser resolutions.
class Vlp16Emulator {
 public:
  static constexpr double kMaxResolutionDeg = 1.0;

  // `sensor_clock_offset_s`: sensor time minus simulation time (the packet timestamps are µs
  // past the hour of sensor time). Throws std::invalid_argument for a resolution coarser than
  // kMaxResolutionDeg.
  Vlp16Emulator(const LidarParams& lidar, double sensor_clock_offset_s);

  // Fires every sequence due up to simulation time `t` (s) from the body pose (position, yaw;
  // the sensor sits at the body origin, level, its y axis along azimuth 0 = the body's left),
  // marks what the beams traverse in `truth` as the lock-step LiDAR does, and calls `send` for
  // every packet completed.
  void advance(const VoxelWorld& world, GroundTruth* truth, const Eigen::Vector3d& position,
               double yaw, double t, const PacketSink& send);

  std::uint64_t packets() const noexcept { return packets_; }
  std::uint64_t rotations() const noexcept { return sequence_ / azimuths_; }
  double sequencePeriod() const noexcept { return period_s_; }

 private:
  void fire(const VoxelWorld& world, GroundTruth* truth, const Eigen::Vector3d& position,
            double yaw);

  LidarParams lidar_;
  double offset_s_;
  long azimuths_;
  double period_s_;  // between two firing sequences
  std::uint64_t sequence_ = 0;  // next sequence to fire
  std::size_t in_packet_ = 0;   // sequences already in firings_
  sensors::Vlp16Firings firings_{};
  sensors::Vlp16Buffer buffer_{};
  std::uint64_t packets_ = 0;
};

}  // namespace topex::hil
