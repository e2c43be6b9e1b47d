#pragma once
// A sensor on the network as the pipeline's scan source: a thread that receives VLP-16 data
// packets (assembled into de-skewed rotations with the autopilot's poses) or registered scans
// (reassembled from their chunks), drops and counts whatever is malformed, and pushes each
// finished scan to the pipeline.

#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/fc/fc_link.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex/sensors/clock_offset.hpp"
#include "topex/sensors/scan_reassembler.hpp"
#include "topex/sensors/vlp16_assembler.hpp"
#include "topex/sensors/vlp16_packet.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "topex_rt/stage_thread.hpp"

#include <spdlog/logger.h>

#include <array>
#include <atomic>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <stop_token>
#include <string>
#include <vector>

namespace topex::daemon {

// Takes the next pose the autopilot reported, oldest first; false when there is none. Called
// from the sensor thread only.
using PoseFeed = std::function<bool(fc::VehiclePose&)>;
// Sees every datagram as it arrived, before decoding (a recorder); from the sensor thread.
using DatagramTap = std::function<void(std::span<const std::uint8_t>, rt::TimePoint)>;

// What came in and what became of it. Counters are live; the decoder and assembler figures are
// complete after stop().
struct NetworkSensorStats {
  std::string kind;  // "vlp16", "scan"
  std::string bind;
  std::uint64_t datagrams = 0;
  std::uint64_t rejected = 0;       // malformed datagrams, every reason together
  std::uint64_t recv_errors = 0;
  std::uint64_t scans = 0;          // handed to the pipeline
  std::uint64_t scans_refused = 0;  // the pipeline's scan edge refused them
  std::uint64_t scans_empty = 0;    // nothing left after the range filter: not pushed
  std::uint64_t poses = 0;          // from the autopilot
  std::uint64_t poses_early = 0;    // arrived before the first packet gave the sensor clock
  std::uint64_t points_near = 0;    // returns nearer than min_range_m (the airframe)
  // After stop() only:
  std::vector<std::pair<std::string, std::uint64_t>> reject_reasons;  // non-zero ones
  std::optional<sensors::Vlp16AssemblerStats> assembler;
  std::optional<sensors::ScanReassemblerStats> reassembler;
  std::optional<double> clock_offset_s;  // vlp16: local clock minus sensor clock
  // vlp16: local clock minus the autopilot's (its ODOMETRY time_usec), which places the poses.
  std::optional<double> pose_clock_offset_s;
  std::uint64_t pose_clock_restarts = 0;  // the autopilot's stamps went back (it rebooted)
};

// The network sensor thread of topexd (`--sensor vlp16|scan`).
class NetworkSensor {
 public:
  // Binds the socket now, so address errors surface at start-up (fc::UdpError,
  // fc::EndpointError). `monitor` must have a stage named "sensor"; `poses` may be empty for
  // registered scans, which carry their origin. Clock, monitor and pipeline outlive this.
  NetworkSensor(const DaemonConfig& config, const rt::Clock& clock, rt::DeadlineMonitor& monitor,
                Pipeline& pipeline, PoseFeed poses, std::shared_ptr<spdlog::logger> logger,
                rt::TimePoint t0);
  ~NetworkSensor();
  NetworkSensor(const NetworkSensor&) = delete;
  NetworkSensor& operator=(const NetworkSensor&) = delete;

  // Before start() only.
  void setTap(DatagramTap tap) { tap_ = std::move(tap); }
  void start();
  void stop();

  NetworkSensorStats stats() const;
  std::optional<rt::StageThreadApplied> applied() const;
  const fc::Ipv4Address& localAddress() const { return socket_.localAddress(); }

 private:
  void run(std::stop_token stop);
  void takePoses();
  void onVlp16(std::span<const std::uint8_t> bytes, rt::TimePoint now);
  void onScanChunk(std::span<const std::uint8_t> bytes, rt::TimePoint now);
  // Filters `scan_` and pushes it with `pose`, stamped `stamp`.
  void publish(const Pose& pose, rt::TimePoint stamp, rt::TimePoint received);
  void logRejects(rt::TimePoint now);
  double seconds(rt::TimePoint t) const;
  rt::TimePoint timeAt(double seconds) const;
  // Local seconds at which the autopilot stamped `p` (its arrival time if it has no stamp).
  double poseTime(const fc::VehiclePose& p);

  const DaemonConfig& config_;
  const rt::Clock& clock_;
  rt::DeadlineMonitor& monitor_;
  rt::StageId stage_;
  Pipeline& pipeline_;
  PoseFeed poses_;
  DatagramTap tap_;
  std::shared_ptr<spdlog::logger> logger_;
  rt::TimePoint t0_;
  bool vlp16_;

  // Sensor thread only.
  fc::UdpSocket socket_;
  std::vector<std::uint8_t> buffer_;
  sensors::Vlp16Assembler assembler_;
  sensors::ScanReassembler reassembler_;
  Scan scan_;
  sensors::ClockOffset sensor_clock_;  // local seconds minus sensor seconds
  // Local seconds minus the autopilot's, one per pose source: each may keep its own clock.
  std::array<sensors::ClockOffset, 2> pose_clocks_{};
  std::array<std::optional<double>, 2> last_fc_time_s_{};
  std::uint64_t pose_clock_restarts_ = 0;
  std::optional<fc::VehiclePose> last_pose_;
  std::array<std::uint64_t, sensors::kVlp16RejectCount> vlp16_rejects_{};
  std::uint64_t truncated_ = 0;
  std::uint64_t rejected_logged_ = 0;
  rt::TimePoint next_log_{};
  std::uint64_t seq_ = 0;

  std::atomic<std::uint64_t> datagrams_{0};
  std::atomic<std::uint64_t> rejected_{0};
  std::atomic<std::uint64_t> recv_errors_{0};
  std::atomic<std::uint64_t> scans_{0};
  std::atomic<std::uint64_t> refused_{0};
  std::atomic<std::uint64_t> empty_{0};
  std::atomic<std::uint64_t> poses_in_{0};
  std::atomic<std::uint64_t> poses_early_{0};
  std::atomic<std::uint64_t> points_near_{0};
  std::atomic<bool> stopped_{false};

  std::optional<rt::StageThread> thread_;  // last: joined before the state above goes
};

}  // namespace topex::daemon
