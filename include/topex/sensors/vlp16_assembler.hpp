#pragma once
// Full VLP-16 rotations from decoded packets, de-skewed into world-frame scans: every point is
// placed with the vehicle pose interpolated at its own firing time. No clocks or threads: packets
// and poses come in as arguments, in the order they arrived.

#include "topex/mapping/scan.hpp"
#include "topex/sensors/vlp16_packet.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <cstdint>
#include <optional>
#include <vector>

namespace topex::sensors {

// The vehicle (body) pose from the flight controller, in the pose clock.
struct PoseSample {
  double stamp_s = 0.0;                                         // s, pose clock
  Eigen::Vector3d position = Eigen::Vector3d::Zero();           // m, body origin in world (ENU)
  Eigen::Quaterniond orientation = Eigen::Quaterniond::Identity();  // body → world
};

// Time bases: packets carry µs past the hour; the assembler unwraps them into a sensor clock in
// seconds that starts in the hour of the first packet (0-3600 s, then 3600-7200 s after the first
// wrap, ...). Pose clock = sensor clock + time_offset_s; poses, point times and Scan::stamp are all
// in the pose clock.
struct Vlp16AssemblerParams {
  // Points kept per rotation; more are dropped and counted. 300 rpm (the slowest) fires about
  // 3,620 sequences per rotation = 57,900 single returns.
  std::size_t max_points_per_rotation = 60000;
  std::size_t pose_history_size = 512;  // poses kept (5 s at 100 Hz)
  double max_pose_gap_s = 0.1;    // s; no interpolation between poses farther apart than this
  double max_pose_wait_s = 0.1;   // s of sensor time a finished rotation waits for a later pose
  double max_packet_gap_s = 0.1;  // s; a larger jump between packets breaks the rotation
  double time_offset_s = 0.0;     // s; pose clock minus sensor clock
  Eigen::Isometry3d sensor_to_body = Eigen::Isometry3d::Identity();  // mounting extrinsic
  // false places every point with the pose at the rotation's mid time (for comparison only).
  bool deskew = true;
};

struct Vlp16AssemblerStats {
  std::uint64_t packets = 0;
  std::uint64_t scans = 0;                   // emitted by takeScan
  std::uint64_t rotations_partial = 0;       // began after start-up, a reset or a gap, not at a wrap
  std::uint64_t rotations_broken = 0;        // in progress when a reset or gap struck
  std::uint64_t rotations_without_pose = 0;  // no pose at the rotation's mid time
  std::uint64_t rotations_unclaimed = 0;     // replaced by the next one before takeScan took it
  std::uint64_t points_outside_pose_history = 0;
  std::uint64_t points_over_capacity = 0;
  std::uint64_t time_resets = 0;  // packet timestamp went backwards (not an hour wrap)
  std::uint64_t hour_wraps = 0;
  std::uint64_t packet_gaps = 0;  // forward jumps beyond max_packet_gap_s
  std::uint64_t poses_rejected = 0;  // not newer than the last pose, or not finite
};

// Cuts rotations at the azimuth wrap (block granularity) and de-skews them. All buffers are sized
// at construction; addPacket and addPose never allocate, and takeScan allocates only the first
// time a given Scan is filled (its points vector keeps its capacity).
class Vlp16Assembler {
 public:
  explicit Vlp16Assembler(const Vlp16AssemblerParams& params = {});

  // Poses must arrive in increasing stamp order; others are rejected and counted.
  void addPose(const PoseSample& pose) noexcept;
  void addPacket(const Vlp16Packet& packet) noexcept;

  // Moves the finished rotation into `out` once the pose history covers its end (or it waited
  // max_pose_wait_s). Returns false when there is nothing to take, or the rotation had to be
  // dropped for want of a pose.
  bool takeScan(Scan& out);

  // Body pose interpolated at `stamp_s` (pose clock), if the history brackets it.
  std::optional<PoseSample> poseAt(double stamp_s) const noexcept;

  // Sensor clock (s) of the last firing received: where the sensor's time stands now.
  double sensorTime() const noexcept { return sensor_now_s_; }

  const Vlp16AssemblerStats& stats() const noexcept { return stats_; }
  const Vlp16AssemblerParams& params() const noexcept { return params_; }

 private:
  struct Rotation {
    std::vector<Eigen::Vector3f> xyz;  // sensor frame
    std::vector<double> time_s;        // sensor clock
    std::size_t count = 0;
    bool from_wrap = false;  // began at an azimuth wrap, so it is a full 360°
    bool started = false;    // has seen a block
    double begin_s = 0.0;    // sensor clock of its first and last firing
    double end_s = 0.0;
  };

  double unwrapTime(std::uint32_t timestamp_us) noexcept;
  void breakRotation() noexcept;
  void finishRotation() noexcept;
  const PoseSample& pose(std::size_t i) const noexcept;  // 0 = oldest
  // Pose at `stamp_s`; `hint` is the bracket found last time, since point times only increase.
  bool interpolate(double stamp_s, std::size_t& hint, PoseSample& out) const noexcept;

  Vlp16AssemblerParams params_;
  Vlp16AssemblerStats stats_;

  std::vector<PoseSample> poses_;  // ring buffer
  std::size_t pose_head_ = 0;
  std::size_t pose_count_ = 0;

  Rotation current_;
  Rotation finished_;
  bool finished_ready_ = false;

  bool have_time_ = false;
  std::uint32_t last_timestamp_us_ = 0;
  std::uint64_t hours_ = 0;
  double sensor_now_s_ = 0.0;
  std::optional<std::uint16_t> last_azimuth_;
};

}  // namespace topex::sensors
