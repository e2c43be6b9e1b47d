#pragma once
// The offset between our clock and a remote one (a sensor's, an autopilot's), estimated from
// stamped messages as they arrive. No clocks: both times come in as arguments.

#include <algorithm>
#include <cassert>
#include <optional>

namespace topex::sensors {

// Local minus remote seconds. Each message's arrival time minus its stamp is the offset plus
// the delay it met on the way; the smallest seen carries the least delay, so the estimate is
// that minimum, allowed to grow back slowly so that clock drift and a one-off early low sample
// are forgotten. Mapping stamps with it, rather than taking arrival times, keeps the jitter of
// the network and of our own threads out of the times.
class ClockOffset {
 public:
  ClockOffset() = default;
  explicit ClockOffset(double drift_allowance) : drift_allowance_(drift_allowance) {}

  // Takes a message stamped `remote_s` that arrived at `local_s`; returns the estimate after it.
  double update(double local_s, double remote_s) noexcept {
    const double sample = local_s - remote_s;
    if (!known_ || sample < offset_) {
      offset_ = sample;
    } else {
      offset_ = std::min(sample, offset_ + drift_allowance_ * (local_s - checked_s_));
    }
    known_ = true;
    checked_s_ = local_s;
    return offset_;
  }

  // The remote clock restarted (a reboot): the old estimate says nothing of the new clock.
  void reset() noexcept { known_ = false; }

  std::optional<double> value() const noexcept {
    return known_ ? std::optional<double>(offset_) : std::nullopt;
  }
  // `remote_s` in local seconds; only once there is an estimate.
  double toLocal(double remote_s) const noexcept {
    assert(known_);
    return remote_s + offset_;
  }

 private:
  double drift_allowance_ = 1e-4;  // 100 ppm: the drift between a free-running clock and ours
  bool known_ = false;
  double offset_ = 0.0;
  double checked_s_ = 0.0;  // local time the estimate last aged
};

}  // namespace topex::sensors
