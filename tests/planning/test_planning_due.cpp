#include "topex/planning/planning_due.hpp"

#include <gtest/gtest.h>

#include <random>

namespace topex {
namespace {

// Counts the planning periods over `seconds` of 10 Hz scans whose stamps jitter by up to
// ±jitter_s, as a sensor's rotations or a thread's wake-ups do.
int periodsOver(double seconds, double jitter_s, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> jitter(-jitter_s, jitter_s);
  double last = -1e9;
  int periods = 0;
  for (int i = 0; i * 0.1 < seconds; ++i) {
    const double t = i * 0.1 + jitter(rng);
    if (planningDue(t, last, 0.5)) {
      last = t;
      ++periods;
    }
  }
  return periods;
}

TEST(PlanningDue, ExactStampsPlanEveryFifthScan) {
  EXPECT_EQ(periodsOver(60.0, 0.0, 1), 120);
}

TEST(PlanningDue, JitteredStampsKeepThePeriod) {
  // A strict `elapsed >= period` lands on the sixth scan about half the time here (~109
  // periods in 60 s, not 120).
  for (unsigned seed = 1; seed <= 5; ++seed) {
    EXPECT_EQ(periodsOver(60.0, 0.002, seed), 120) << "seed " << seed;
  }
}

TEST(PlanningDue, NotBeforeMostOfThePeriod) {
  EXPECT_FALSE(planningDue(0.4, 0.0, 0.5));
  EXPECT_TRUE(planningDue(0.46, 0.0, 0.5));
  EXPECT_TRUE(planningDue(0.6, 0.0, 0.5));
}

}  // namespace
}  // namespace topex
