#pragma once
// The one place where the autopilot's NED frame (x north, y east, z down, yaw clockwise from
// north) meets the planner's ENU frame (x east, y north, z up, yaw counter-clockwise from east).
// Both maps are their own inverse up to the yaw wrap.

#include <Eigen/Core>
#include <cmath>
#include <numbers>

namespace topex::fc {

// Wraps an angle into (-π, π].
inline double wrapAngle(double a) noexcept {
  a = std::remainder(a, 2.0 * std::numbers::pi);  // [-π, π]
  return a <= -std::numbers::pi ? a + 2.0 * std::numbers::pi : a;
}

inline Eigen::Vector3d nedToEnu(const Eigen::Vector3d& ned) noexcept {
  return {ned.y(), ned.x(), -ned.z()};
}

inline Eigen::Vector3d enuToNed(const Eigen::Vector3d& enu) noexcept {
  return {enu.y(), enu.x(), -enu.z()};
}

inline double yawNedToEnu(double yaw_ned) noexcept {
  return wrapAngle(std::numbers::pi / 2.0 - yaw_ned);
}

inline double yawEnuToNed(double yaw_enu) noexcept {
  return wrapAngle(std::numbers::pi / 2.0 - yaw_enu);
}

// Heading (rotation about the down axis) of the body-to-NED rotation q = (w, x, y, z). The
// unnormalised form keeps it scale-invariant, so a slightly off-unit quaternion is fine.
inline double yawFromQuaternionNed(double w, double x, double y, double z) noexcept {
  return std::atan2(2.0 * (w * z + x * y), w * w + x * x - y * y - z * z);
}

}  // namespace topex::fc
