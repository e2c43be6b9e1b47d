#pragma once
// The one place where the autopilot's NED frame (x north, y east, z down, yaw clockwise from
// north) meets the planner's ENU frame (x east, y north, z up, yaw counter-clockwise from east).
// Both maps are their own inverse up to the yaw wrap.

#include <Eigen/Core>
#include <Eigen/Geometry>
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

// The attitude as a body-to-world rotation, from the autopilot's (body FRD to NED) to the
// planner's (body FLU to ENU): the same physical orientation in the other two frames.
inline Eigen::Quaterniond attitudeNedFrdToEnuFlu(const Eigen::Quaterniond& ned_frd) noexcept {
  Eigen::Matrix3d enu_ned;
  enu_ned << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  const Eigen::Matrix3d frd_flu = Eigen::Vector3d(1, -1, -1).asDiagonal();
  Eigen::Quaterniond q(enu_ned * ned_frd.normalized().toRotationMatrix() * frd_flu);
  return q.normalized();
}

// Body FRD to NED from ATTITUDE's Euler angles (rad; yaw about down, then pitch, then roll).
inline Eigen::Quaterniond attitudeFromEulerNed(double roll, double pitch, double yaw) noexcept {
  return Eigen::Quaterniond(Eigen::AngleAxisd(yaw, Eigen::Vector3d::UnitZ()) *
                            Eigen::AngleAxisd(pitch, Eigen::Vector3d::UnitY()) *
                            Eigen::AngleAxisd(roll, Eigen::Vector3d::UnitX()));
}

}  // namespace topex::fc
