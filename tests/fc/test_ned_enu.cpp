// NED <-> ENU: hand-computed cases and round trips.

#include <gtest/gtest.h>

#include <numbers>
#include <random>

#include "topex/fc/ned_enu.hpp"

namespace topex::fc {
namespace {

constexpr double kPi = std::numbers::pi;

TEST(NedEnu, HandComputedPosition) {
  // 1 m north, 2 m east, 3 m up (z down = -3) is x_enu 2 (east), y_enu 1 (north), z_enu 3.
  const Eigen::Vector3d enu = nedToEnu({1, 2, -3});
  EXPECT_EQ(enu, Eigen::Vector3d(2, 1, 3));
  EXPECT_EQ(enuToNed({2, 1, 3}), Eigen::Vector3d(1, 2, -3));
}

TEST(NedEnu, HandComputedYaw) {
  EXPECT_NEAR(yawNedToEnu(0.0), kPi / 2, 1e-12);        // facing north
  EXPECT_NEAR(yawNedToEnu(kPi / 2), 0.0, 1e-12);        // facing east
  EXPECT_NEAR(yawNedToEnu(kPi), -kPi / 2, 1e-12);       // facing south
  EXPECT_NEAR(yawNedToEnu(-kPi / 2), kPi, 1e-12);       // facing west: +π, not -π
  EXPECT_NEAR(yawNedToEnu(0.5), kPi / 2 - 0.5, 1e-12);  // the test vector's yaw
  EXPECT_NEAR(yawEnuToNed(kPi / 2 - 0.5), 0.5, 1e-12);
}

TEST(NedEnu, WrapIsHalfOpen) {
  EXPECT_DOUBLE_EQ(wrapAngle(-kPi), kPi);
  EXPECT_DOUBLE_EQ(wrapAngle(kPi), kPi);
  EXPECT_NEAR(wrapAngle(3 * kPi), kPi, 1e-12);
  EXPECT_NEAR(wrapAngle(2 * kPi), 0.0, 1e-12);
  EXPECT_NEAR(wrapAngle(-7.0), -7.0 + 2 * kPi, 1e-12);
}

TEST(NedEnu, YawFromQuaternion) {
  for (double yaw : {-3.0, -1.0, 0.0, 0.3, 1.5, 3.1}) {
    const double w = std::cos(yaw / 2), z = std::sin(yaw / 2);
    EXPECT_NEAR(yawFromQuaternionNed(w, 0, 0, z), yaw, 1e-12);
    EXPECT_NEAR(yawFromQuaternionNed(2 * w, 0, 0, 2 * z), yaw, 1e-12);  // scale-invariant
  }
  // Roll of 90° does not leak into heading.
  const double h = std::sqrt(0.5);
  EXPECT_NEAR(yawFromQuaternionNed(h, h, 0, 0), 0.0, 1e-12);
}

TEST(NedEnu, RoundTrips) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-100, 100);
  for (int i = 0; i < 1000; ++i) {
    const Eigen::Vector3d p(u(rng), u(rng), u(rng));
    EXPECT_EQ(enuToNed(nedToEnu(p)), p);
    const double yaw = wrapAngle(u(rng));
    EXPECT_NEAR(wrapAngle(yawEnuToNed(yawNedToEnu(yaw)) - yaw), 0.0, 1e-12);
    const double yn = yawEnuToNed(yaw);
    EXPECT_GT(yn, -kPi);
    EXPECT_LE(yn, kPi);
  }
}

}  // namespace
}  // namespace topex::fc
