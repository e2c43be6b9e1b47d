// FcLink's operator-facing behaviour with hand-built frames and simulated time: a new goal goes
// out at once instead of waiting for its slot in the stream (never closer together than the
// minimum interval), the operator's hold holds like a lost link's, and SYS_STATUS gives the
// battery.

#include <gtest/gtest.h>

#include <numbers>
#include <vector>

#include "topex/fc/fc_link.hpp"
#include "topex/fc/ned_enu.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/sender.hpp"

namespace topex::fc {
namespace {

namespace mav = topex::mavlink;
using namespace std::chrono_literals;

const TimePoint kT0 = TimePoint{} + 1000s;

class Autopilot {
 public:
  template <class Msg>
  std::vector<std::uint8_t> frame(const Msg& m) {
    mav::FrameBuffer buf{};
    const std::size_t n = sender_.encode(m, buf);
    return {buf.begin(), buf.begin() + static_cast<long>(n)};
  }

 private:
  mav::Sender sender_{1, 1};
};

// The setpoints among `frames`, decoded (ENU positions).
std::vector<Eigen::Vector3d> setpoints(std::span<const OutgoingFrame> frames) {
  std::vector<Eigen::Vector3d> out;
  mav::DatagramParser parser;
  for (const OutgoingFrame& f : frames) {
    parser.parse(
        f.view(),
        [&](const mav::Frame& fr) {
          if (auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(fr)) {
            out.push_back(nedToEnu(Eigen::Vector3d(sp->x, sp->y, sp->z)));
          }
        },
        [](const auto&) {});
  }
  return out;
}

// A link with a live autopilot and a pose, its first poll done.
struct LiveLink {
  FcLink link;
  Autopilot ap;
  TimePoint now = kT0;

  explicit LiveLink(FcLinkConfig c = {}) : link(c) {
    feed(now);
    link.poll(now);
  }
  void feed(TimePoint t) {
    mav::Heartbeat hb;
    hb.type = mav::kMavTypeQuadrotor;
    hb.autopilot = mav::kMavAutopilotPx4;
    link.onDatagram(ap.frame(hb), t);
    mav::Odometry o;
    o.time_usec = static_cast<std::uint64_t>((t - kT0) / 1us) + 1000;
    o.q = {1, 0, 0, 0};
    o.frame_id = mav::kMavFrameLocalNed;
    o.child_frame_id = mav::kMavFrameBodyFrd;
    link.onDatagram(ap.frame(o), t);
  }
  // Advances by `dt`, keeping the autopilot alive, and returns the setpoints that went out.
  std::vector<Eigen::Vector3d> step(std::chrono::milliseconds dt) {
    now += dt;
    feed(now);
    return setpoints(link.poll(now));
  }
};

TEST(FcLinkOperator, ANewGoalGoesOutAtOnceNotAtItsSlot) {
  LiveLink l;  // 10 Hz stream: the next slot is 100 ms after the first setpoint
  l.step(30ms);
  ASSERT_TRUE(l.link.setGoal(Eigen::Vector3d(1, 2, 3), 0.0));
  const auto now = l.step(5ms);  // 35 ms in: far from the next slot, past the 20 ms minimum
  ASSERT_EQ(now.size(), 1u);
  EXPECT_TRUE(now[0].isApprox(Eigen::Vector3d(1, 2, 3), 1e-5));
  // The same goal again is not new: nothing until the stream's own slot, 100 ms after.
  ASSERT_TRUE(l.link.setGoal(Eigen::Vector3d(1, 2, 3), 0.0));
  EXPECT_TRUE(l.step(50ms).empty());
  EXPECT_EQ(l.step(50ms).size(), 1u);
}

TEST(FcLinkOperator, NewGoalsAreNeverCloserTogetherThanTheMinimumInterval) {
  FcLinkConfig c;
  c.min_setpoint_interval_s = 0.05;
  LiveLink l(c);
  int sent = 0;
  for (int i = 0; i < 40; ++i) {  // a new goal every 5 ms for 200 ms
    ASSERT_TRUE(l.link.setGoal(Eigen::Vector3d(i, 0, 2), 0.0));
    sent += static_cast<int>(l.step(5ms).size());
  }
  EXPECT_GE(sent, 3);
  EXPECT_LE(sent, 5);  // 200 ms / 50 ms, and no slot of the 10 Hz stream on top
}

TEST(FcLinkOperator, WithoutImmediateGoalsTheStreamKeepsItsSlots) {
  FcLinkConfig c;
  c.immediate_goals = false;
  LiveLink l(c);
  ASSERT_TRUE(l.link.setGoal(Eigen::Vector3d(1, 2, 3), 0.0));
  EXPECT_TRUE(l.step(5ms).empty());
}

TEST(FcLinkOperator, TheOperatorsHoldHoldsWhereTheVehicleIsAndEndsByItself) {
  LiveLink l;
  ASSERT_TRUE(l.link.setGoal(Eigen::Vector3d(10, 0, 2), 0.0));
  l.step(5ms);
  l.link.setOperatorHold(true);
  std::vector<Eigen::Vector3d> out;
  for (int i = 0; i < 3; ++i) {
    for (const auto& p : l.step(100ms)) out.push_back(p);
  }
  ASSERT_FALSE(out.empty());
  for (const auto& p : out) EXPECT_TRUE(p.isApprox(Eigen::Vector3d::Zero(), 1e-6)) << p.transpose();
  EXPECT_EQ(l.link.holdReason(), HoldReason::kOperator);
  l.link.setOperatorHold(false);
  out = l.step(100ms);
  ASSERT_EQ(out.size(), 1u);
  EXPECT_TRUE(out[0].isApprox(Eigen::Vector3d(10, 0, 2), 1e-5));
  EXPECT_EQ(l.link.holdReason(), HoldReason::kNone);
}

TEST(FcLinkOperator, SysStatusGivesTheBatteryWhenTheAutopilotKnowsIt) {
  LiveLink l;
  EXPECT_FALSE(l.link.battery().has_value());
  mav::SysStatus s;
  s.battery_remaining = -1;  // unknown
  l.link.onDatagram(l.ap.frame(s), l.now);
  EXPECT_FALSE(l.link.battery().has_value());
  s.battery_remaining = 42;
  l.link.onDatagram(l.ap.frame(s), l.now);
  EXPECT_EQ(l.link.battery(), 42);
}

}  // namespace
}  // namespace topex::fc

namespace topex::fc {
namespace {

TEST(FcLinkAttitude, OdometryGivesTheFullAttitudeInEnuFlu) {
  LiveLink l;
  // Facing east (NED yaw +90°), nose up 10° (FRD pitch +10°).
  const double yaw = std::numbers::pi / 2, pitch = 10.0 * std::numbers::pi / 180.0;
  const Eigen::Quaterniond q = attitudeFromEulerNed(0.0, pitch, yaw);
  mav::Odometry o;
  o.time_usec = 5'000'000;
  o.q = {static_cast<float>(q.w()), static_cast<float>(q.x()), static_cast<float>(q.y()),
         static_cast<float>(q.z())};
  o.frame_id = mav::kMavFrameLocalNed;
  o.child_frame_id = mav::kMavFrameBodyFrd;
  l.link.onDatagram(l.ap.frame(o), l.now + 10ms);
  ASSERT_TRUE(l.link.pose().has_value());
  const Eigen::Quaterniond r = l.link.pose()->orientation_enu;
  // Forward (FLU x) points east and up; left (FLU y) points north; up stays mostly up.
  const Eigen::Vector3d forward = r * Eigen::Vector3d::UnitX();
  EXPECT_NEAR(forward.x(), std::cos(pitch), 1e-5);
  EXPECT_NEAR(forward.y(), 0.0, 1e-5);
  EXPECT_NEAR(forward.z(), std::sin(pitch), 1e-5);
  const Eigen::Vector3d left = r * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(left.y(), 1.0, 1e-5);
  EXPECT_NEAR(l.link.pose()->yaw_enu, 0.0, 1e-5);  // east is ENU yaw 0
}

TEST(FcLinkAttitude, AttitudeRollTiltsTheLocalPositionPose) {
  FcLinkConfig c;
  c.odometry_preference_s = 0.0;
  LiveLink l(c);
  const double roll = 15.0 * std::numbers::pi / 180.0;  // right wing down (FRD)
  mav::Attitude a;
  a.roll = static_cast<float>(roll);
  a.yaw = 0.0f;  // facing north
  l.link.onDatagram(l.ap.frame(a), l.now + 10ms);
  mav::LocalPositionNed lp{2000, 1.0f, 2.0f, -3.0f, 0, 0, 0};
  l.link.onDatagram(l.ap.frame(lp), l.now + 2s);  // after the odometry preference lapsed
  ASSERT_TRUE(l.link.pose().has_value());
  ASSERT_EQ(l.link.pose()->source, PoseSource::kLocalPositionNed);
  // Facing north, right wing down: the body's left (FLU y, pointing west) tilts up.
  const Eigen::Vector3d left = l.link.pose()->orientation_enu * Eigen::Vector3d::UnitY();
  EXPECT_NEAR(left.x(), -std::cos(roll), 1e-5);
  EXPECT_NEAR(left.z(), std::sin(roll), 1e-5);
}

}  // namespace
}  // namespace topex::fc
