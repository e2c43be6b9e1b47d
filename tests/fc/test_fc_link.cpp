// FcLink with hand-built frames and simulated time: pose in (NED -> ENU), setpoints out
// (ENU -> NED) at an exact rate, hold without a goal, heartbeat timeout, bad input counted.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <numbers>
#include <random>
#include <string>
#include <vector>

#include "../mavlink/hex.hpp"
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

constexpr double kPi = std::numbers::pi;
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
const TimePoint kT0 = TimePoint{} + 1000s;

// Frames as the autopilot (sysid 1, compid 1) or another system would send them.
class Peer {
 public:
  explicit Peer(std::uint8_t sysid = 1, std::uint8_t compid = 1) : sender_(sysid, compid) {}
  template <class Msg>
  std::vector<std::uint8_t> frame(const Msg& m) {
    mav::FrameBuffer buf{};
    const std::size_t n = sender_.encode(m, buf);
    return {buf.begin(), buf.begin() + static_cast<long>(n)};
  }

 private:
  mav::Sender sender_;
};

// The autopilot's HEARTBEAT: goals stream only while it keeps coming.
const mav::Heartbeat kPx4Heartbeat{393216, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 153,
                                   mav::kMavStateActive, 3};

mav::Odometry odometry(float x, float y, float z, double yaw_ned) {
  mav::Odometry o;
  o.time_usec = 123;
  o.x = x;
  o.y = y;
  o.z = z;
  o.q = {static_cast<float>(std::cos(yaw_ned / 2)), 0, 0,
         static_cast<float>(std::sin(yaw_ned / 2))};
  o.frame_id = mav::kMavFrameLocalNed;
  o.child_frame_id = mav::kMavFrameBodyFrd;
  return o;
}

// The frames of one poll, decoded.
std::vector<mav::Frame> decodeAll(std::span<const OutgoingFrame> out) {
  std::vector<mav::Frame> frames;
  mav::DatagramParser parser;
  for (const OutgoingFrame& f : out) {
    const auto parsed = parser.parse(f.view());
    EXPECT_TRUE(parsed.rejections.empty());
    frames.insert(frames.end(), parsed.frames.begin(), parsed.frames.end());
  }
  return frames;
}

std::optional<mav::SetPositionTargetLocalNed> setpointIn(std::span<const OutgoingFrame> out) {
  for (const mav::Frame& f : decodeAll(out)) {
    if (auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(f)) return sp;
  }
  return std::nullopt;
}

TEST(FcLink, OdometryPoseIsConvertedToEnu) {
  FcLink link;
  Peer fc;
  const auto s = link.onDatagram(fc.frame(odometry(1, 2, -3, 0.3)), kT0);
  EXPECT_EQ(s.frames, 1u);
  ASSERT_TRUE(link.pose());
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(2, 1, 3));
  EXPECT_NEAR(link.pose()->yaw_enu, kPi / 2 - 0.3, 1e-6);
  EXPECT_TRUE(link.pose()->has_yaw);
  EXPECT_EQ(link.pose()->source, PoseSource::kOdometry);
  EXPECT_EQ(link.pose()->fc_time_us, 123u);
  EXPECT_EQ(link.pose()->received, kT0);
}

TEST(FcLink, LocalPositionAndAttitudeFromTheTestVectors) {
  FcLink link;
  // node-mavlink's LOCAL_POSITION_NED (1, 2, -3) and ATTITUDE yaw 0.5, both from sysid 1 comp 1.
  const auto lpn = mav::test::fromHex(
      "fd1c0000040101200000881300000000803f00000040000040c00000003f00000000000080be9f4f");
  const auto att = mav::test::fromHex(
      "fd1c00000501011e00008813000000000000000000000000003f0000000000000000cdcccc3dd6fb");
  link.onDatagram(lpn, kT0);
  ASSERT_TRUE(link.pose());
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(2, 1, 3));
  EXPECT_FALSE(link.pose()->has_yaw);  // no ATTITUDE yet
  EXPECT_EQ(link.pose()->fc_time_us, 5'000'000u);
  link.onDatagram(att, kT0 + 10ms);
  EXPECT_TRUE(link.pose()->has_yaw);
  EXPECT_NEAR(link.pose()->yaw_enu, kPi / 2 - 0.5, 1e-7);
  EXPECT_EQ(link.pose()->source, PoseSource::kLocalPositionNed);
  EXPECT_EQ(link.counters().poses, 1u);
  EXPECT_EQ(link.counters().attitudes, 1u);
}

TEST(FcLink, GoalGoesOutInNedAsTheTestVectorSays) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(odometry(0, 0, 0, 0)), kT0);  // time_boot_ms counts from here
  link.onDatagram(fc.frame(kPx4Heartbeat), kT0 + 900ms);
  link.onDatagram(fc.frame(odometry(0, 0, 0, 0)), kT0 + 900ms);  // a pose stream, not a lost one
  ASSERT_TRUE(link.setGoal(nedToEnu({1, 2, -3}), yawNedToEnu(0.5)));
  EXPECT_EQ(link.target()->position_enu, Eigen::Vector3d(2, 1, 3));
  const auto out = link.poll(kT0 + 1000ms);
  const auto sp = setpointIn(out);
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->x, 1.0f);
  EXPECT_EQ(sp->y, 2.0f);
  EXPECT_EQ(sp->z, -3.0f);
  EXPECT_FLOAT_EQ(sp->yaw, 0.5f);
  EXPECT_EQ(sp->type_mask, mav::kTypeMaskPositionYaw);
  EXPECT_EQ(sp->coordinate_frame, mav::kMavFrameLocalNed);
  EXPECT_EQ(sp->target_system, 1);
  EXPECT_EQ(sp->target_component, 1);
  EXPECT_EQ(sp->time_boot_ms, 1000u);
  // Payload byte for byte as node-mavlink encodes the same setpoint (the vector's frame minus
  // header and CRC: ours has another seq, as a HEARTBEAT went out first).
  const auto vector = mav::test::fromHex(
      "fd3500000001bf540000e80300000000803f00000040000040c0000000000000000000000000000000000000"
      "0000000000000000003f00000000f8090101010519");
  for (const OutgoingFrame& f : out) {
    if (f.msgid != mav::SetPositionTargetLocalNed::kMsgId) continue;
    ASSERT_EQ(f.size, vector.size());
    EXPECT_TRUE(std::equal(vector.begin() + 10, vector.end() - 2, f.bytes.begin() + 10));
    EXPECT_EQ(f.bytes[5], 1);    // our sysid
    EXPECT_EQ(f.bytes[6], 191);  // MAV_COMP_ID_ONBOARD_COMPUTER
  }
}

TEST(FcLink, EnuNedRoundTripThroughTheWire) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(odometry(0, 0, 0, 0)), kT0);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-50, 50);
  TimePoint t = kT0;
  for (int i = 0; i < 200; ++i) {
    const Eigen::Vector3d goal(u(rng), u(rng), u(rng));
    const double yaw = wrapAngle(u(rng));
    ASSERT_TRUE(link.setGoal(goal, yaw));
    t += 100ms;
    link.onDatagram(fc.frame(kPx4Heartbeat), t);
    link.onDatagram(fc.frame(odometry(0, 0, 0, 0)), t);
    const auto sp = setpointIn(link.poll(t));
    ASSERT_TRUE(sp);
    // Back through an FC that reports the setpoint as its pose.
    const double yaw_ned = sp->yaw;
    FcLink echo;
    echo.onDatagram(fc.frame(odometry(sp->x, sp->y, sp->z, yaw_ned)), t);
    ASSERT_TRUE(echo.pose());
    EXPECT_NEAR((echo.pose()->position_enu - goal).norm(), 0.0, 1e-4);
    EXPECT_NEAR(wrapAngle(echo.pose()->yaw_enu - yaw), 0.0, 1e-5);
  }
}

TEST(FcLink, SetpointAndHeartbeatRatesAreExactOverSimulatedTime) {
  for (double rate : {2.0, 7.0, 10.0, 50.0}) {
    SCOPED_TRACE(rate);
    FcLinkConfig cfg;
    cfg.setpoint_rate_hz = rate;
    FcLink link(cfg);
    Peer fc;
    ASSERT_TRUE(link.setGoal({1, 2, 3}, 0));
    std::size_t setpoints = 0, heartbeats = 0;
    std::optional<TimePoint> last;
    std::chrono::nanoseconds min_gap = 1h;
    for (TimePoint t = kT0; t < kT0 + 10s; t += 1ms) {
      if ((t - kT0) % 1s == 0ns) link.onDatagram(fc.frame(kPx4Heartbeat), t);
      for (const OutgoingFrame& f : link.poll(t)) {
        if (f.msgid == mav::Heartbeat::kMsgId) ++heartbeats;
        if (f.msgid == mav::SetPositionTargetLocalNed::kMsgId) {
          ++setpoints;
          if (last) min_gap = std::min(min_gap, std::chrono::nanoseconds(t - *last));
          last = t;
        }
      }
    }
    EXPECT_EQ(setpoints, static_cast<std::size_t>(std::ceil(rate * 10.0 - 1e-9)));
    EXPECT_EQ(heartbeats, 10u);
    const auto period = std::chrono::duration<double>(1.0 / rate);
    EXPECT_GE(std::chrono::duration<double>(min_gap).count(), period.count() - 0.001);
    EXPECT_EQ(link.counters().setpoints_out, setpoints);
  }
}

TEST(FcLink, JitteredPollingKeepsTheAverageRateWithoutBursts) {
  FcLink link;  // 10 Hz
  Peer fc;
  ASSERT_TRUE(link.setGoal({0, 0, 1}, 0));
  std::mt19937 rng(3);
  std::uniform_int_distribution<int> step_ms(1, 40);
  std::size_t setpoints = 0;
  for (TimePoint t = kT0; t < kT0 + 60s; t += std::chrono::milliseconds(step_ms(rng))) {
    link.onDatagram(fc.frame(kPx4Heartbeat), t);
    std::size_t in_this_poll = 0;
    for (const OutgoingFrame& f : link.poll(t)) {
      in_this_poll += f.msgid == mav::SetPositionTargetLocalNed::kMsgId;
    }
    EXPECT_LE(in_this_poll, 1u);
    setpoints += in_this_poll;
  }
  EXPECT_NEAR(static_cast<double>(setpoints), 600.0, 2.0);
  // A stall of 5 s is followed by one setpoint, not fifty.
  const TimePoint later = kT0 + 65s;
  link.onDatagram(fc.frame(kPx4Heartbeat), later);
  std::size_t after_stall = 0;
  for (const OutgoingFrame& f : link.poll(later)) {
    after_stall += f.msgid == mav::SetPositionTargetLocalNed::kMsgId;
  }
  EXPECT_EQ(after_stall, 1u);
}

TEST(FcLink, HoldsWhereTheVehicleWasWhileThereIsNoGoal) {
  FcLink link;
  Peer fc;
  // No goal and no pose: nothing safe to send, but the heartbeat goes.
  auto out = link.poll(kT0);
  EXPECT_FALSE(setpointIn(out));
  EXPECT_EQ(out.size(), 1u);
  EXPECT_EQ(link.counters().setpoints_skipped_no_pose, 1u);
  EXPECT_FALSE(link.target());

  link.onDatagram(fc.frame(kPx4Heartbeat), kT0 + 50ms);
  link.onDatagram(fc.frame(odometry(5, 6, -7, 0.25)), kT0 + 50ms);
  auto sp = setpointIn(link.poll(kT0 + 100ms));
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->x, 5.0f);
  EXPECT_EQ(sp->y, 6.0f);
  EXPECT_EQ(sp->z, -7.0f);
  EXPECT_NEAR(sp->yaw, 0.25f, 1e-6);
  EXPECT_EQ(sp->type_mask, mav::kTypeMaskPositionYaw);
  ASSERT_TRUE(link.target());
  EXPECT_TRUE(link.target()->hold);

  // The vehicle drifts; the hold stays where it was latched.
  link.onDatagram(fc.frame(odometry(5.5f, 6, -7, 0.25)), kT0 + 150ms);
  sp = setpointIn(link.poll(kT0 + 200ms));
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->x, 5.0f);

  // A goal, then clearGoal: the new hold latches the position at that time.
  ASSERT_TRUE(link.setGoal({0, 0, 10}, 0));
  EXPECT_FALSE(link.target()->hold);
  sp = setpointIn(link.poll(kT0 + 300ms));
  EXPECT_EQ(sp->z, -10.0f);
  link.onDatagram(fc.frame(odometry(6.5f, 7, -6.5f, 0.25)), kT0 + 350ms);
  link.clearGoal();
  sp = setpointIn(link.poll(kT0 + 400ms));
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->x, 6.5f);
  EXPECT_EQ(sp->y, 7.0f);
  EXPECT_EQ(sp->z, -6.5f);
}

TEST(FcLink, HoldWithoutYawSendsPositionOnly) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(mav::LocalPositionNed{1, 1, 2, -3, 0, 0, 0}), kT0);
  const auto sp = setpointIn(link.poll(kT0));
  ASSERT_TRUE(sp);
  EXPECT_EQ(sp->type_mask, mav::kTypeMaskPositionOnly);
}

TEST(FcLink, HeartbeatTimeoutIsObservable) {
  FcLink link;  // 3 s timeout
  Peer fc;
  Peer gcs(255, 190);
  EXPECT_FALSE(link.fcAlive(kT0));
  EXPECT_FALSE(link.lastFcHeartbeat());
  // A ground station's heartbeat is not the autopilot's.
  link.onDatagram(gcs.frame(mav::Heartbeat{0, 6, 8, 0, 4, 3}), kT0);
  EXPECT_FALSE(link.fcAlive(kT0));
  EXPECT_EQ(link.counters().foreign_frames, 1u);

  const mav::Heartbeat px4{393216, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 153, 4, 3};
  link.onDatagram(fc.frame(px4), kT0 + 1s);
  EXPECT_TRUE(link.fcAlive(kT0 + 1s));
  EXPECT_TRUE(link.fcAlive(kT0 + 4s));
  EXPECT_FALSE(link.fcAlive(kT0 + 4s + 1ms));
  EXPECT_EQ(*link.lastFcHeartbeat(), kT0 + 1s);
  EXPECT_EQ(link.fcHeartbeat()->custom_mode, 393216u);
  EXPECT_EQ(link.counters().fc_heartbeats, 1u);
  link.onDatagram(fc.frame(px4), kT0 + 4s);
  EXPECT_TRUE(link.fcAlive(kT0 + 6s));
}

TEST(FcLink, OurHeartbeatSaysOnboardController) {
  FcLink link;
  const auto frames = decodeAll(link.poll(kT0));
  ASSERT_EQ(frames.size(), 1u);
  const auto hb = mav::decodeMessage<mav::Heartbeat>(frames[0]);
  ASSERT_TRUE(hb);
  EXPECT_EQ(hb->type, mav::kMavTypeOnboardController);
  EXPECT_EQ(hb->autopilot, mav::kMavAutopilotInvalid);
  EXPECT_EQ(hb->mavlink_version, 3);
  EXPECT_EQ(frames[0].header.sysid, 1);
  EXPECT_EQ(frames[0].header.compid, 191);
}

TEST(FcLink, BadDatagramsAreCountedByReason) {
  FcLink link;
  Peer fc;
  auto good = fc.frame(odometry(1, 2, -3, 0));
  auto bad_crc = good;
  bad_crc[20] ^= 0x40;
  const DatagramSummary s1 = link.onDatagram(bad_crc, kT0);
  EXPECT_EQ(s1.frames, 0u);
  EXPECT_EQ(s1.rejected, 1u);
  EXPECT_EQ(*s1.first_reject, mav::RejectReason::kBadCrc);
  link.onDatagram(std::span(good).first(good.size() - 5), kT0);
  const std::vector<std::uint8_t> garbage{'h', 'e', 'l', 'l', 'o'};
  link.onDatagram(garbage, kT0);
  link.onDatagram({}, kT0);
  EXPECT_FALSE(link.pose());  // nothing got through

  const FcLinkCounters c = link.counters();
  EXPECT_EQ(c.parse.datagrams, 4u);
  EXPECT_EQ(c.parse.frames, 0u);
  EXPECT_EQ(c.parse.rejectedBy(mav::RejectReason::kBadCrc), 1u);
  EXPECT_EQ(c.parse.rejectedBy(mav::RejectReason::kTruncated), 2u);
  EXPECT_EQ(c.parse.rejectedBy(mav::RejectReason::kBadMagic), 1u);

  // Random noise: never a crash, never a pose.
  std::mt19937 rng(5);
  std::uniform_int_distribution<int> b(0, 255);
  for (int i = 0; i < 3000; ++i) {
    std::vector<std::uint8_t> d(static_cast<std::size_t>(b(rng)));
    for (auto& x : d) x = static_cast<std::uint8_t>(b(rng));
    if (!d.empty()) d[0] = mav::kMagicV2;
    link.onDatagram(d, kT0);
  }
  EXPECT_EQ(link.counters().parse.datagrams, 3004u);
}

TEST(FcLink, NonFiniteGoalsAndPosesAreRefusedAndCounted) {
  FcLink link;
  Peer fc;
  ASSERT_TRUE(link.setGoal({1, 2, 3}, 0.5));
  EXPECT_FALSE(link.setGoal({kNaN, 0, 0}, 0));
  EXPECT_FALSE(link.setGoal({0, std::numeric_limits<double>::infinity(), 0}, 0));
  EXPECT_FALSE(link.setGoal({0, 0, 0}, std::nan("")));
  EXPECT_EQ(link.counters().goals_rejected_nonfinite, 3u);
  EXPECT_EQ(link.target()->position_enu, Eigen::Vector3d(1, 2, 3));  // the last good goal stays

  link.onDatagram(fc.frame(odometry(kNaN, 0, 0, 0)), kT0);
  auto o = odometry(1, 1, 1, 0);
  o.q = {0, 0, 0, 0};
  link.onDatagram(fc.frame(o), kT0);
  o.q = {kNaN, 0, 0, 1};
  link.onDatagram(fc.frame(o), kT0);
  link.onDatagram(fc.frame(mav::LocalPositionNed{0, 1, kNaN, 0, 0, 0, 0}), kT0);
  link.onDatagram(fc.frame(mav::Attitude{0, 0, 0, kNaN, 0, 0, 0}), kT0);
  EXPECT_FALSE(link.pose());
  EXPECT_EQ(link.counters().poses_rejected_nonfinite, 5u);
}

TEST(FcLink, OdometryIsPreferredAndOnlyConvertibleFramesAccepted) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(odometry(1, 2, -3, 0)), kT0);
  link.onDatagram(fc.frame(mav::LocalPositionNed{0, 9, 9, 9, 0, 0, 0}), kT0 + 100ms);
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(2, 1, 3));
  EXPECT_EQ(link.counters().poses_superseded, 1u);
  // ODOMETRY stopped: LOCAL_POSITION_NED takes over after odometry_preference_s.
  link.onDatagram(fc.frame(mav::LocalPositionNed{0, 9, 8, -7, 0, 0, 0}), kT0 + 1500ms);
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(8, 9, 7));
  EXPECT_EQ(link.pose()->source, PoseSource::kLocalPositionNed);

  auto flu = odometry(1, 2, 3, 0);
  flu.frame_id = mav::kMavFrameLocalFlu;
  link.onDatagram(fc.frame(flu), kT0 + 2s);
  EXPECT_EQ(link.counters().odometry_bad_frame, 1u);
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(8, 9, 7));

  // Another vehicle's pose does not move ours.
  Peer other(2, 1);
  link.onDatagram(other.frame(odometry(100, 100, -100, 0)), kT0 + 3s);
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(8, 9, 7));
}

TEST(FcLink, CommandsForUsBecomeEvents) {
  FcLink link;
  Peer gcs(255, 190);
  mav::CommandLong start;
  start.command = 31000;  // a user command id, for the operator handler to define
  start.param1 = 1;
  start.target_system = 1;
  start.target_component = 191;
  link.onDatagram(gcs.frame(start), kT0);
  mav::CommandLong for_fc = start;
  for_fc.target_component = 1;  // the autopilot's, not ours
  link.onDatagram(gcs.frame(for_fc), kT0);
  mav::CommandLong broadcast = start;
  broadcast.target_system = 0;
  broadcast.target_component = 0;
  link.onDatagram(gcs.frame(broadcast), kT0 + 1s);

  auto e = link.popCommand();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->command.command, 31000);
  EXPECT_EQ(e->from_sysid, 255);
  EXPECT_EQ(e->from_compid, 190);
  EXPECT_EQ(e->received, kT0);
  e = link.popCommand();
  ASSERT_TRUE(e);
  EXPECT_EQ(e->received, kT0 + 1s);
  EXPECT_FALSE(link.popCommand());
  EXPECT_EQ(link.counters().commands, 2u);

  for (int i = 0; i < 20; ++i) link.onDatagram(gcs.frame(start), kT0);
  EXPECT_EQ(link.counters().commands_dropped, 12u);  // queue of 8
}

TEST(FcLink, StatusTextIsQueuedTruncatedAndPaced) {
  FcLinkConfig cfg;
  cfg.status_queue = 6;
  cfg.status_per_poll = 4;
  FcLink link(cfg);
  link.sendStatus(mav::kSeverityWarning, std::string(60, 'w'));
  for (int i = 0; i < 6; ++i) link.sendStatus(42, "line " + std::to_string(i));
  EXPECT_EQ(link.counters().status_dropped, 1u);  // the 60-char one, the oldest

  std::vector<mav::StatusText> got;
  for (const mav::Frame& f : decodeAll(link.poll(kT0))) {
    if (auto st = mav::decodeMessage<mav::StatusText>(f)) got.push_back(*st);
  }
  ASSERT_EQ(got.size(), 4u);
  EXPECT_EQ(got[0].textView(), "line 0");
  EXPECT_EQ(got[0].severity, mav::kSeverityDebug);  // 42 clamped
  for (const mav::Frame& f : decodeAll(link.poll(kT0 + 1ms))) {
    if (auto st = mav::decodeMessage<mav::StatusText>(f)) got.push_back(*st);
  }
  ASSERT_EQ(got.size(), 6u);
  EXPECT_EQ(got[5].textView(), "line 5");

  link.sendStatus(mav::kSeverityInfo, std::string(60, 'x'));
  const auto frames = decodeAll(link.poll(kT0 + 2ms));
  ASSERT_EQ(frames.size(), 1u);
  EXPECT_EQ(mav::decodeMessage<mav::StatusText>(frames[0])->textView(), std::string(50, 'x'));
  EXPECT_EQ(link.counters().status_out, 7u);
}

TEST(FcLink, SequenceNumbersRunAcrossAllOurFrames) {
  FcLink link;
  ASSERT_TRUE(link.setGoal({0, 0, 1}, 0));
  link.sendStatus(mav::kSeverityInfo, "hi");
  std::vector<int> seqs;
  for (TimePoint t = kT0; t < kT0 + 1s; t += 100ms) {
    for (const OutgoingFrame& f : link.poll(t)) seqs.push_back(f.bytes[4]);
  }
  for (std::size_t i = 0; i < seqs.size(); ++i) EXPECT_EQ(seqs[i], static_cast<int>(i));
}

TEST(FcLink, ConfigIsValidated) {
  FcLinkConfig slow;
  slow.setpoint_rate_hz = 1.0;
  EXPECT_THROW(FcLink{slow}, std::invalid_argument);
  FcLinkConfig nan_rate;
  nan_rate.heartbeat_rate_hz = std::nan("");
  EXPECT_THROW(FcLink{nan_rate}, std::invalid_argument);
  FcLinkConfig no_queue;
  no_queue.status_queue = 0;
  EXPECT_THROW(FcLink{no_queue}, std::invalid_argument);
  EXPECT_NO_THROW(FcLink{FcLinkConfig{}});
}

}  // namespace
}  // namespace topex::fc
