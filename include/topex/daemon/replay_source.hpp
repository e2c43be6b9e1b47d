#pragma once
// A recording played back to the daemon's own sockets over loopback, at the recorded pace or
// a multiple of it, so that the live receive paths (the sensor thread, the autopilot link) take
// the datagrams exactly as they took them in flight.

#include "topex/daemon/recording.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/stage_thread.hpp"

#include <atomic>
#include <cstdint>
#include <optional>
#include <stop_token>

namespace topex::daemon {

struct ReplayStats {
  std::uint64_t sent = 0;
  std::uint64_t send_errors = 0;
  bool finished = false;  // the whole recording went out
  std::optional<std::string> error;  // a corrupt recording stopped the replay
};

class ReplaySource {
 public:
  // `speed` > 0: 1 is the recorded pace. At other speeds the VLP-16 packets' own timestamps
  // are scaled too, so that they keep in step with the poses. Throws fc::UdpError.
  ReplaySource(RecordingReader reader, double speed, const fc::Ipv4Address& sensor,
               const fc::Ipv4Address& autopilot, const rt::Clock& clock);
  ~ReplaySource();
  ReplaySource(const ReplaySource&) = delete;
  ReplaySource& operator=(const ReplaySource&) = delete;

  void start();
  void stop();
  ReplayStats stats() const;
  bool finished() const noexcept { return finished_.load(std::memory_order_acquire); }

 private:
  void run(std::stop_token stop);
  void rescaleVlp16(RecordedDatagram& d);

  RecordingReader reader_;
  double speed_;
  fc::Ipv4Address sensor_;
  fc::Ipv4Address autopilot_;
  const rt::Clock& clock_;
  fc::UdpSocket socket_;
  bool vlp16_;
  std::optional<std::uint32_t> first_stamp_us_;
  std::uint32_t last_stamp_us_ = 0;
  std::uint64_t stamp_hours_ = 0;
  std::optional<std::string> error_;  // written by the thread before finished_

  std::atomic<std::uint64_t> sent_{0};
  std::atomic<std::uint64_t> send_errors_{0};
  std::atomic<bool> finished_{false};
  std::atomic<bool> stopped_{false};
  std::optional<rt::StageThread> thread_;
};

}  // namespace topex::daemon
