// The clock-offset estimate: the least-delayed message sets it, a late one does not move it,
// it follows a drifting clock at the allowed rate, and a restarted clock starts it afresh.

#include "topex/sensors/clock_offset.hpp"

#include <gtest/gtest.h>

namespace topex::sensors {
namespace {

TEST(ClockOffset, TheLeastDelayedMessageSetsTheOffset) {
  ClockOffset c;
  EXPECT_FALSE(c.value().has_value());
  // Remote = local − 100 s; each message delayed by the given seconds.
  const double delays[] = {0.030, 0.004, 0.050, 0.001, 0.020, 0.120};
  double local = 10.0;
  for (double d : delays) {
    const double remote = local - 100.0;
    c.update(local + d, remote);
    local += 0.02;
  }
  ASSERT_TRUE(c.value().has_value());
  // The 1 ms message, grown back by 100 ppm over the 0.159 s of local time since.
  EXPECT_NEAR(*c.value(), 100.001 + 1e-4 * 0.159, 1e-9);
  EXPECT_NEAR(c.toLocal(5.0), 105.001 + 1e-4 * 0.159, 1e-9);
}

TEST(ClockOffset, FollowsARemoteClockThatRunsSlowAtTheAllowedRate) {
  // The remote clock loses 50 ppm; with 100 ppm allowed the estimate keeps up, so that a
  // message with no delay is never placed before it was sent.
  ClockOffset c(1e-4);
  for (int i = 0; i <= 10000; ++i) {
    const double local = 0.01 * i;
    const double remote = local * (1.0 - 5e-5);
    c.update(local + 0.002 * (i % 7), remote);
  }
  const double local = 100.0;
  const double true_offset = local - local * (1.0 - 5e-5);
  EXPECT_NEAR(*c.value(), true_offset, 1e-4);
}

TEST(ClockOffset, DoesNotFollowFasterThanAllowed) {
  // A jump of the offset by 1 s (a remote clock stepped back) is followed at 100 ppm only.
  ClockOffset c(1e-4);
  c.update(0.0, 0.0);
  c.update(10.0, 9.0);
  EXPECT_NEAR(*c.value(), 1e-3, 1e-9);
  c.reset();
  EXPECT_FALSE(c.value().has_value());
  c.update(10.0, 9.0);
  EXPECT_DOUBLE_EQ(*c.value(), 1.0);
}

}  // namespace
}  // namespace topex::sensors
