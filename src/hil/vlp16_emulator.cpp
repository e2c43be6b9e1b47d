#include "topex/hil/vlp16_emulator.hpp"

#include <algorithm>
#include <cmath>
#include <numbers>
#include <stdexcept>

namespace topex::hil {

namespace {
constexpr double kDeg = std::numbers::pi / 180.0;
constexpr std::size_t kSequencesPerPacket = 2 * sensors::kVlp16Blocks;
}  // namespace

Vlp16Emulator::Vlp16Emulator(const LidarParams& lidar, double sensor_clock_offset_s)
    : lidar_(lidar),
      offset_s_(sensor_clock_offset_s),
      azimuths_(std::max(1L, std::lround(360.0 / std::max(lidar.horizontal_resolution_deg, 1e-3)))),
      period_s_(1.0 / (std::max(lidar.rate_hz, 1e-3) * static_cast<double>(azimuths_))) {
  if (lidar.horizontal_resolution_deg > kMaxResolutionDeg + 1e-9) {
    throw std::invalid_argument(
        "VLP-16 emulation needs lidar.horizontal_resolution_deg <= 1 (a decoder does not "
        "interpolate between blocks more than 2° apart)");
  }
}

void Vlp16Emulator::advance(const VoxelWorld& world, GroundTruth* truth,
                            const Eigen::Vector3d& position, double yaw, double t,
                            const PacketSink& send) {
  while (static_cast<double>(sequence_) * period_s_ <= t) {
    if (in_packet_ == 0) {
      const double sensor_s = static_cast<double>(sequence_) * period_s_ + offset_s_;
      const double us = std::fmod(std::max(0.0, sensor_s) * 1e6, 3.6e9);
      firings_.timestamp_us = static_cast<std::uint32_t>(us);
      firings_.mode = sensors::Vlp16ReturnMode::kStrongest;
    }
    fire(world, truth, position, yaw);
    ++sequence_;
    if (++in_packet_ == kSequencesPerPacket) {
      sensors::encodeVlp16(firings_, buffer_);
      send(std::span<const std::uint8_t>(buffer_.data(), buffer_.size()));
      ++packets_;
      in_packet_ = 0;
    }
  }
}

void Vlp16Emulator::fire(const VoxelWorld& world, GroundTruth* truth,
                         const Eigen::Vector3d& position, double yaw) {
  const double step_deg = 360.0 / static_cast<double>(azimuths_);
  const std::size_t block = in_packet_ / 2;
  const std::size_t half = in_packet_ % 2;
  // The block's azimuth is that of its first sequence; a decoder spreads the block's 32
  // firings uniformly over the step to the next block (VLP-16 manual §9.5), so each laser is
  // cast where the decoder will place it.
  const std::uint64_t first = sequence_ - half;
  const double block_deg =
      360.0 * static_cast<double>(first % static_cast<std::uint64_t>(azimuths_)) /
      static_cast<double>(azimuths_);
  if (half == 0) firings_.blocks[block].azimuth_deg = block_deg;
  const double detect = truth != nullptr ? truth->params().detection_range : 0.0;
  const double cover = truth != nullptr ? truth->params().coverage_range : 0.0;
  for (std::size_t laser = 0; laser < sensors::kVlp16Lasers; ++laser) {
    const double in_block_us = sensors::kVlp16FiringPeriodUs * static_cast<double>(half) +
                               sensors::kVlp16LaserSpacingUs * static_cast<double>(laser);
    const double azimuth_deg =
        block_deg + 2.0 * step_deg * in_block_us / (2.0 * sensors::kVlp16FiringPeriodUs);
    // Azimuth clockwise from the sensor's y axis (VLP-16 manual, Fig. 9-1); with y along the
    // body's left, azimuth a points at body angle 90° - a counter-clockwise from forward.
    const double heading = yaw + (90.0 - azimuth_deg) * kDeg;
    const double el = sensors::vlp16ElevationDeg(laser) * kDeg;
    const Eigen::Vector3d dir(std::cos(el) * std::cos(heading), std::cos(el) * std::sin(heading),
                              std::sin(el));
    const double range = world.castRay(position, dir, lidar_.max_range, [&](size_t cell, double d) {
      if (truth == nullptr) return;
      if (d <= cover) {
        truth->markExplored(cell);
      } else if (d <= detect) {
        truth->markDetected(cell);
      }
    });
    sensors::Vlp16Return& r = firings_.blocks[block].returns[half * sensors::kVlp16Lasers + laser];
    r.distance_m = range < lidar_.max_range ? range : 0.0;
    r.reflectivity = range < lidar_.max_range ? 100 : 0;
  }
}

}  // namespace topex::hil
