#include "topex/daemon/replay_source.hpp"

#include "topex/sensors/vlp16_packet.hpp"

#include <chrono>
#include <cmath>
#include <thread>

namespace topex::daemon {

ReplaySource::ReplaySource(RecordingReader reader, double speed, const fc::Ipv4Address& sensor,
                           const fc::Ipv4Address& autopilot, const rt::Clock& clock)
    : reader_(std::move(reader)),
      speed_(speed),
      sensor_(sensor),
      autopilot_(autopilot),
      clock_(clock),
      socket_("127.0.0.1:0"),
      vlp16_(reader_.sensor() == "vlp16") {}

ReplaySource::~ReplaySource() { stop(); }

void ReplaySource::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-replay";
  thread_.emplace(tc, [this](std::stop_token stop) { run(std::move(stop)); });
}

void ReplaySource::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

void ReplaySource::rescaleVlp16(RecordedDatagram& d) {
  using sensors::kMicrosPerHour;
  using sensors::kVlp16TimestampOffset;
  if (d.size != sensors::kVlp16PacketSize) return;  // not a data packet: sent as recorded
  std::uint8_t* p = d.bytes.data() + kVlp16TimestampOffset;
  const std::uint32_t stamp = p[0] | (p[1] << 8) | (p[2] << 16) | (std::uint32_t{p[3]} << 24);
  if (stamp >= kMicrosPerHour) return;
  if (!first_stamp_us_) first_stamp_us_ = stamp;
  if (last_stamp_us_ > stamp + kMicrosPerHour / 2) ++stamp_hours_;  // past the hour
  last_stamp_us_ = stamp;
  const double since_first =
      static_cast<double>(stamp_hours_) * kMicrosPerHour + stamp - static_cast<double>(*first_stamp_us_);
  const double scaled = std::fmod(*first_stamp_us_ + since_first / speed_, double{kMicrosPerHour});
  const auto out = static_cast<std::uint32_t>(scaled);
  for (int i = 0; i < 4; ++i) p[i] = static_cast<std::uint8_t>(out >> (8 * i));
}

void ReplaySource::run(std::stop_token stop) {
  const rt::TimePoint begin = clock_.now();
  RecordedDatagram d;
  try {
    while (!stop.stop_requested() && reader_.next(d)) {
      const auto due = begin + std::chrono::duration_cast<rt::Duration>(
                                   std::chrono::nanoseconds(static_cast<std::int64_t>(
                                       static_cast<double>(d.arrival_ns) / speed_)));
      // Sleeps in slices, so that a stop is seen promptly even across a long silence.
      for (rt::TimePoint now = clock_.now(); now < due && !stop.stop_requested(); now = clock_.now()) {
        std::this_thread::sleep_for(std::min<rt::Duration>(due - now, std::chrono::milliseconds(20)));
      }
      if (vlp16_ && d.channel == Channel::Sensor && speed_ != 1.0) rescaleVlp16(d);
      const fc::Ipv4Address& to = d.channel == Channel::Sensor ? sensor_ : autopilot_;
      if (socket_.sendTo(d.view(), to).status == fc::IoStatus::kOk) {
        sent_.fetch_add(1, std::memory_order_relaxed);
      } else {
        send_errors_.fetch_add(1, std::memory_order_relaxed);
      }
    }
  } catch (const RecordingError& e) {
    error_ = e.what();
  }
  finished_.store(true, std::memory_order_release);
}

ReplayStats ReplaySource::stats() const {
  ReplayStats s;
  s.sent = sent_.load(std::memory_order_relaxed);
  s.send_errors = send_errors_.load(std::memory_order_relaxed);
  s.finished = finished();
  if (s.finished) s.error = error_;
  return s;
}

}  // namespace topex::daemon
