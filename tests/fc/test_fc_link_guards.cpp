// FcLink's guards with hand-built frames and simulated time: signing in and out (accepted or
// rejected by reason), whom commands are taken from, poses that go back in time or jump, the
// hold when poses or the autopilot's HEARTBEAT stop, and no NaN/inf on the wire.

#include <gtest/gtest.h>

#include <cmath>
#include <limits>
#include <random>
#include <string>
#include <vector>

#include "topex/fc/fc_link.hpp"
#include "topex/fc/ned_enu.hpp"
#include "topex/mavlink/codec.hpp"
#include "topex/mavlink/datagram_parser.hpp"
#include "topex/mavlink/enums.hpp"
#include "topex/mavlink/sender.hpp"
#include "topex/mavlink/signing.hpp"

namespace topex::fc {
namespace {

namespace mav = topex::mavlink;
using namespace std::chrono_literals;
using Bytes = std::vector<std::uint8_t>;

const TimePoint kT0 = TimePoint{} + 1000s;
// 2023-11-14 in signing ticks (10 µs since 2015): the wall clock at the link's first call.
constexpr std::uint64_t kStartTicks = mav::signingTimestampFromUnixMicros(1'700'000'000'000'000);
constexpr float kNaN = std::numeric_limits<float>::quiet_NaN();
constexpr float kInf = std::numeric_limits<float>::infinity();

mav::SigningKey key(std::uint8_t seed) {
  mav::SigningKey k;
  for (std::size_t i = 0; i < k.bytes.size(); ++i) k.bytes[i] = static_cast<std::uint8_t>(seed + 7 * i);
  return k;
}

const mav::Heartbeat kPx4{393216, mav::kMavTypeQuadrotor, mav::kMavAutopilotPx4, 153,
                          mav::kMavStateActive, 3};

// Frames as one system would send them, unsigned or signed.
class Peer {
 public:
  explicit Peer(std::uint8_t sysid = 1, std::uint8_t compid = 1) : sender_(sysid, compid) {}
  Peer(const mav::SigningKey& k, std::uint8_t link_id, std::uint64_t start,
       std::uint8_t sysid = 1, std::uint8_t compid = 1)
      : sender_(sysid, compid), signer_(mav::LinkSigner(k, link_id, start)) {}

  template <class Msg>
  Bytes frame(const Msg& m) {
    mav::FrameBuffer buf{};
    std::size_t n = sender_.encode(m, buf);
    if (signer_) n = signer_->sign(buf, n, Msg::kCrcExtra, 0);
    EXPECT_GT(n, 0u);
    return {buf.begin(), buf.begin() + static_cast<long>(n)};
  }

 private:
  mav::Sender sender_;
  std::optional<mav::LinkSigner> signer_;
};

mav::Odometry odometry(float x, float y, float z, std::uint64_t time_usec = 1000) {
  mav::Odometry o;
  o.time_usec = time_usec;
  o.x = x;
  o.y = y;
  o.z = z;
  o.q = {1, 0, 0, 0};
  o.frame_id = mav::kMavFrameLocalNed;
  o.child_frame_id = mav::kMavFrameBodyFrd;
  return o;
}

mav::LocalPositionNed localPosition(float x, float y, float z, std::uint32_t time_boot_ms) {
  return mav::LocalPositionNed{time_boot_ms, x, y, z, 0, 0, 0};
}

struct Decoded {
  std::vector<mav::Frame> frames;
  std::vector<mav::SetPositionTargetLocalNed> setpoints;
  std::vector<std::string> status;
};

Decoded decode(std::span<const OutgoingFrame> out) {
  Decoded d;
  mav::DatagramParser parser;
  for (const OutgoingFrame& f : out) {
    const auto parsed = parser.parse(f.view());
    EXPECT_TRUE(parsed.rejections.empty());
    for (const mav::Frame& frame : parsed.frames) {
      d.frames.push_back(frame);
      if (auto sp = mav::decodeMessage<mav::SetPositionTargetLocalNed>(frame)) d.setpoints.push_back(*sp);
      if (auto st = mav::decodeMessage<mav::StatusText>(frame)) d.status.emplace_back(st->textView());
    }
  }
  return d;
}

FcLinkConfig signedConfig(const mav::SigningKey& k) {
  FcLinkConfig c;
  c.signing_key = k;
  c.signing_link_id = 7;
  c.signing_start_timestamp = kStartTicks;
  return c;
}

// ---- signing ------------------------------------------------------------------------------

TEST(FcLinkSigning, OnlyFramesSignedWithOurKeyAreActedOn) {
  FcLink link(signedConfig(key(1)));
  EXPECT_TRUE(link.signingEnabled());
  Peer fc(key(1), 3, kStartTicks);
  Peer unsigned_fc;
  Peer other_key(key(2), 3, kStartTicks);

  link.onDatagram(unsigned_fc.frame(kPx4), kT0);
  link.onDatagram(unsigned_fc.frame(odometry(9, 9, -9)), kT0);
  EXPECT_FALSE(link.fcAlive(kT0));
  EXPECT_FALSE(link.pose());
  link.onDatagram(other_key.frame(kPx4), kT0);
  link.onDatagram(other_key.frame(odometry(8, 8, -8)), kT0);
  EXPECT_FALSE(link.fcAlive(kT0));
  EXPECT_FALSE(link.pose());

  const Bytes hb = fc.frame(kPx4);
  const Bytes pose = fc.frame(odometry(1, 2, -3));
  link.onDatagram(hb, kT0 + 10ms);
  link.onDatagram(pose, kT0 + 10ms);
  EXPECT_TRUE(link.fcAlive(kT0 + 10ms));
  ASSERT_TRUE(link.pose());
  EXPECT_EQ(link.pose()->position_enu, Eigen::Vector3d(2, 1, 3));

  // The same bytes again, later: a replay, dropped even though the signature is right.
  link.onDatagram(hb, kT0 + 2s);
  link.onDatagram(pose, kT0 + 2s);
  EXPECT_EQ(*link.lastFcHeartbeat(), kT0 + 10ms);
  EXPECT_EQ(link.pose()->received, kT0 + 10ms);

  // A signed command from a ground station is taken; an unsigned one is not.
  Peer gcs(key(1), 9, kStartTicks, 255, 190);
  Peer unsigned_gcs(255, 190);
  mav::CommandLong cmd;
  cmd.command = 31000;
  cmd.target_system = 1;
  cmd.target_component = 191;
  link.onDatagram(unsigned_gcs.frame(cmd), kT0 + 3s);
  EXPECT_FALSE(link.popCommand());
  link.onDatagram(gcs.frame(cmd), kT0 + 3s);
  EXPECT_TRUE(link.popCommand());

  const FcLinkCounters c = link.counters();
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kAccepted), 3u);
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kUnsigned), 3u);
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kBadSignature), 2u);
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kReplay), 2u);
  EXPECT_EQ(c.signing.rejectedTotal(), 7u);
  EXPECT_EQ(c.fc_heartbeats, 1u);
  EXPECT_EQ(c.poses, 1u);
  EXPECT_EQ(c.commands, 1u);
  EXPECT_EQ(c.foreign_frames, 0u) << "rejected frames must not reach the id checks";
}

TEST(FcLinkSigning, StaleAndFarFutureStampsAreRejected) {
  FcLink link(signedConfig(key(1)));
  // A new stream more than a minute behind our clock, and one more than a minute ahead of it.
  Peer stale(key(1), 4, kStartTicks - 2 * mav::kSigningOneMinute);
  Peer ahead(key(1), 5, kStartTicks + 2 * mav::kSigningOneMinute);
  link.onDatagram(stale.frame(kPx4), kT0);
  link.onDatagram(ahead.frame(kPx4), kT0);
  EXPECT_FALSE(link.fcAlive(kT0));
  const FcLinkCounters c = link.counters();
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kTooOld), 1u);
  EXPECT_EQ(c.signing.count(mav::SignatureCheck::kTooFarAhead), 1u);
  // Our clock moved on by 90 s of steady time: the one that was ahead is now in the window.
  Peer ahead_again(key(1), 6, kStartTicks + 2 * mav::kSigningOneMinute);
  link.onDatagram(ahead_again.frame(kPx4), kT0 + 90s);
  EXPECT_TRUE(link.fcAlive(kT0 + 90s));
}

TEST(FcLinkSigning, AcceptUnsignedPassesUnsignedButNeverBadSignatures) {
  FcLinkConfig cfg = signedConfig(key(1));
  cfg.accept_unsigned = true;
  FcLink link(cfg);
  Peer unsigned_fc;
  Peer other_key(key(2), 3, kStartTicks);
  link.onDatagram(other_key.frame(kPx4), kT0);
  EXPECT_FALSE(link.fcAlive(kT0));
  link.onDatagram(unsigned_fc.frame(kPx4), kT0);
  EXPECT_TRUE(link.fcAlive(kT0));
  EXPECT_EQ(link.counters().unsigned_accepted, 1u);
  EXPECT_EQ(link.counters().signing.count(mav::SignatureCheck::kBadSignature), 1u);
}

TEST(FcLinkSigning, EveryFrameOutIsSignedWithOurLinkIdAndRisingStamps) {
  FcLink link(signedConfig(key(1)));
  Peer fc(key(1), 3, kStartTicks);
  link.onDatagram(fc.frame(kPx4), kT0);
  ASSERT_TRUE(link.setGoal({1, 2, 3}, 0.5));
  std::uint64_t last = 0;
  std::size_t frames = 0, setpoints = 0;
  mav::SignatureVerifier ours(key(1));  // as the autopilot would check them
  for (TimePoint t = kT0; t < kT0 + 2s; t += 10ms) {
    if ((t - kT0) % 1s == 0ns) {
      link.sendStatus(mav::kSeverityInfo, "tick");
      link.sendStatus(mav::kSeverityInfo, "tock");  // a burst within one 10 µs tick
      link.onDatagram(fc.frame(kPx4), t);
    }
    const auto out = link.poll(t);
    for (const OutgoingFrame& f : out) {
      EXPECT_TRUE(mav::signatureMatches(key(1), f.view()));
      EXPECT_FALSE(mav::signatureMatches(key(2), f.view()));
    }
    for (const mav::Frame& f : decode(out).frames) {
      ++frames;
      setpoints += f.header.msgid == mav::SetPositionTargetLocalNed::kMsgId;
      ASSERT_TRUE(f.signature);
      EXPECT_EQ(f.signature->link_id, 7);
      EXPECT_GT(f.signature->timestamp, last);
      // The stamp follows the clock: the start plus the steady time since, in 10 µs ticks.
      const auto expected = kStartTicks + static_cast<std::uint64_t>((t - kT0) / 10us);
      EXPECT_GE(f.signature->timestamp, expected);
      EXPECT_LE(f.signature->timestamp, expected + 10);
      last = f.signature->timestamp;
      EXPECT_EQ(ours.verify(f, expected), mav::SignatureCheck::kAccepted);
    }
  }
  EXPECT_EQ(setpoints, 20u);
  EXPECT_GE(frames, 20u + 2u + 4u);
  EXPECT_EQ(link.counters().signing_failures, 0u);
}

TEST(FcLinkSigning, WithoutAKeyNothingIsSignedAndSignedFramesStillPass) {
  FcLink link;
  EXPECT_FALSE(link.signingEnabled());
  Peer fc(key(1), 3, kStartTicks);
  link.onDatagram(fc.frame(kPx4), kT0);
  EXPECT_TRUE(link.fcAlive(kT0));
  for (const mav::Frame& f : decode(link.poll(kT0)).frames) EXPECT_FALSE(f.signature);
}

TEST(FcLinkSigning, CommandAcksGoOutSignedWithTheLinksFrames) {
  FcLink link(signedConfig(key(1)));
  mav::CommandAck ack;
  ack.command = 193;  // MAV_CMD_DO_PAUSE_CONTINUE
  ack.result = 0;
  ack.target_system = 255;
  ack.target_component = 190;
  link.sendCommandAck(ack);
  const auto out = link.poll(kT0);
  int acks = 0;
  for (const OutgoingFrame& f : out) {
    EXPECT_TRUE(mav::signatureMatches(key(1), f.view()));
    acks += f.msgid == mav::CommandAck::kMsgId;
  }
  EXPECT_EQ(acks, 1);
  bool decoded = false;
  for (const mav::Frame& f : decode(out).frames) {
    if (auto a = mav::decodeMessage<mav::CommandAck>(f)) {
      EXPECT_EQ(*a, ack);
      EXPECT_EQ(f.signature->link_id, 7);
      decoded = true;
    }
  }
  EXPECT_TRUE(decoded);
  // At most command_queue (8) answers wait; the oldest goes.
  for (int i = 0; i < 10; ++i) link.sendCommandAck(ack);
  EXPECT_EQ(link.counters().acks_dropped, 2u);
  link.poll(kT0 + 1ms);
  EXPECT_EQ(link.counters().acks_out, 9u);
}

// ---- whom we listen to --------------------------------------------------------------------

TEST(FcLinkSources, VehicleStateOnlyFromTheTargetAutopilot) {
  FcLink link;  // target 1/1
  Peer other_component(1, 2);  // a camera or gimbal on the same vehicle
  Peer other_vehicle(2, 1);
  Peer gcs(255, 190);
  for (Peer* p : {&other_component, &other_vehicle, &gcs}) {
    link.onDatagram(p->frame(kPx4), kT0);
    link.onDatagram(p->frame(odometry(5, 5, -5)), kT0);
    link.onDatagram(p->frame(localPosition(5, 5, -5, 10)), kT0);
  }
  EXPECT_FALSE(link.fcAlive(kT0));
  EXPECT_FALSE(link.pose());
  EXPECT_EQ(link.counters().foreign_frames, 9u);
  EXPECT_EQ(link.counters().fc_heartbeats, 0u);
}

TEST(FcLinkSources, CommandsOnlyFromTheAutopilotOrAGroundStation) {
  FcLinkConfig cfg;
  cfg.gcs_sysids = {255, 200};
  FcLink link(cfg);
  mav::CommandLong cmd;
  cmd.command = 31000;
  cmd.target_system = 1;
  cmd.target_component = 191;
  Peer autopilot(1, 1), gcs(255, 190), second_gcs(200, 1), stranger(42, 190),
      autopilot_camera(1, 100);
  link.onDatagram(autopilot.frame(cmd), kT0);
  link.onDatagram(gcs.frame(cmd), kT0);
  link.onDatagram(second_gcs.frame(cmd), kT0);
  link.onDatagram(stranger.frame(cmd), kT0);
  link.onDatagram(autopilot_camera.frame(cmd), kT0);
  std::vector<int> from;
  while (auto e = link.popCommand()) from.push_back(e->from_sysid);
  EXPECT_EQ(from, (std::vector<int>{1, 255, 200}));
  EXPECT_EQ(link.counters().commands, 3u);
  EXPECT_EQ(link.counters().commands_rejected_source, 2u);

  FcLinkConfig none;
  none.gcs_sysids = {};
  FcLink strict(none);
  strict.onDatagram(gcs.frame(cmd), kT0);
  strict.onDatagram(autopilot.frame(cmd), kT0);
  EXPECT_EQ(strict.popCommand()->from_sysid, 1);
  EXPECT_FALSE(strict.popCommand());
  EXPECT_EQ(strict.counters().commands_rejected_source, 1u);
}

// ---- bad poses ----------------------------------------------------------------------------

TEST(FcLinkPoses, AStampGoingBackIsRejected) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(odometry(1, 0, 0, 5000)), kT0);
  link.onDatagram(fc.frame(odometry(1.1f, 0, 0, 5000)), kT0 + 20ms);  // same stamp: kept
  link.onDatagram(fc.frame(odometry(1.2f, 0, 0, 4999)), kT0 + 40ms);  // back: refused
  EXPECT_FLOAT_EQ(static_cast<float>(link.pose()->position_enu.y()), 1.1f);
  EXPECT_EQ(link.counters().poses_rejected_time, 1u);
  // Each source keeps its own order: LOCAL_POSITION_NED's stamps are not ODOMETRY's.
  link.onDatagram(fc.frame(localPosition(1.3f, 0, 0, 3)), kT0 + 2s);
  EXPECT_EQ(link.pose()->source, PoseSource::kLocalPositionNed);
  link.onDatagram(fc.frame(localPosition(1.4f, 0, 0, 2)), kT0 + 2s + 20ms);
  EXPECT_EQ(link.counters().poses_rejected_time, 2u);
  // After a pose loss (an autopilot reboot restarts its clock) the order starts afresh.
  link.onDatagram(fc.frame(localPosition(1.5f, 0, 0, 1)), kT0 + 3s);
  EXPECT_FLOAT_EQ(static_cast<float>(link.pose()->position_enu.y()), 1.5f);
  EXPECT_EQ(link.counters().poses, 4u);
}

TEST(FcLinkPoses, AJumpBeyondReachIsRejectedAndTheAllowanceGrowsWithTheGap) {
  FcLinkConfig cfg;  // 2 m + 10 m/s × gap
  FcLink link(cfg);
  Peer fc;
  std::uint64_t stamp = 1000;
  link.onDatagram(fc.frame(odometry(0, 0, 0, stamp++)), kT0);
  link.onDatagram(fc.frame(odometry(2.1f, 0, 0, stamp++)), kT0 + 20ms);  // 2.1 > 2.2? no: kept
  EXPECT_EQ(link.counters().poses, 2u);
  link.onDatagram(fc.frame(odometry(30, 0, 0, stamp++)), kT0 + 40ms);  // 28 m in 20 ms
  EXPECT_EQ(link.counters().poses_rejected_jump, 1u);
  EXPECT_FLOAT_EQ(static_cast<float>(link.pose()->position_enu.y()), 2.1f);
  // The estimator stays at 30 m: after (27.9 - 2) / 10 ≈ 2.6 s the allowance reaches it.
  TimePoint t = kT0 + 40ms;
  while (link.pose()->position_enu.y() < 29.0 && t < kT0 + 10s) {
    t += 20ms;
    link.onDatagram(fc.frame(odometry(30, 0, 0, stamp++)), t);
  }
  EXPECT_NEAR(std::chrono::duration<double>(t - (kT0 + 20ms)).count(), 2.59, 0.03);
  EXPECT_GT(link.counters().poses_rejected_jump, 100u);
}

TEST(FcLinkPoses, AnOdometryResetCounterChangeAllowsTheJump) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(odometry(0, 0, 0, 1)), kT0);
  auto reset = odometry(50, 0, 0, 2);
  reset.reset_counter = 1;
  link.onDatagram(fc.frame(reset), kT0 + 20ms);
  EXPECT_FLOAT_EQ(static_cast<float>(link.pose()->position_enu.y()), 50.0f);
  EXPECT_EQ(link.counters().poses_rejected_jump, 0u);
}

TEST(FcLinkPoses, EachSourceIsCheckedAgainstItsOwnLastPose) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(localPosition(0, 0, 0, 100)), kT0);
  // ODOMETRY from an estimator with another origin (and clock) takes over: not a jump.
  link.onDatagram(fc.frame(odometry(30, 0, 0, 5)), kT0 + 20ms);
  EXPECT_EQ(link.pose()->source, PoseSource::kOdometry);
  EXPECT_FLOAT_EQ(static_cast<float>(link.pose()->position_enu.y()), 30.0f);
  // ... but within it a jump is one.
  link.onDatagram(fc.frame(odometry(60, 0, 0, 6)), kT0 + 40ms);
  EXPECT_FLOAT_EQ(static_cast<float>(link.pose()->position_enu.y()), 30.0f);
  EXPECT_EQ(link.counters().poses_rejected_jump, 1u);
  EXPECT_EQ(link.counters().poses_rejected_time, 0u);
}

TEST(FcLinkPoses, ARejectedPoseIsNeitherHeldNorCounted) {
  FcLink link;
  Peer fc;
  link.onDatagram(fc.frame(kPx4), kT0);
  link.onDatagram(fc.frame(odometry(1, 2, -3, 10)), kT0);
  link.onDatagram(fc.frame(odometry(100, 2, -3, 11)), kT0 + 10ms);
  link.onDatagram(fc.frame(odometry(1, 2, -3, 9)), kT0 + 20ms);
  const auto d = decode(link.poll(kT0 + 30ms));
  ASSERT_EQ(d.setpoints.size(), 1u);
  EXPECT_EQ(d.setpoints[0].x, 1.0f);
  EXPECT_EQ(link.counters().poses, 1u);  // what the link thread publishes poses by
}

// ---- pose loss ----------------------------------------------------------------------------

TEST(FcLinkHold, PoseLossHoldsAtTheLastGoodPoseUntilPosesReturn) {
  FcLinkConfig cfg;  // pose_timeout_s 0.5
  cfg.setpoint_rate_hz = 20;  // one setpoint per 50 ms tick
  FcLink link(cfg);
  Peer fc;
  std::uint64_t stamp = 1;
  TimePoint t = kT0;
  auto tick = [&](bool pose, const Eigen::Vector3d& ned) {
    t += 50ms;
    if ((t - kT0) % 1s == 0ns) link.onDatagram(fc.frame(kPx4), t);
    if (pose) {
      link.onDatagram(fc.frame(odometry(static_cast<float>(ned.x()), static_cast<float>(ned.y()),
                                        static_cast<float>(ned.z()), stamp++)),
                      t);
    }
    return decode(link.poll(t));
  };
  link.onDatagram(fc.frame(kPx4), t);
  ASSERT_TRUE(link.setGoal(nedToEnu({10, 0, -2}), 0));
  for (int i = 0; i < 10; ++i) EXPECT_EQ(tick(true, {1, 0, -2}).setpoints.at(0).x, 10.0f);
  EXPECT_EQ(link.holdReason(), HoldReason::kNone);

  // Poses stop: within pose_timeout_s the goal still goes; then the hold at (1, 0, -2).
  std::vector<std::string> status;
  int goal_after_loss = 0;
  for (int i = 0; i < 20; ++i) {
    const Decoded d = tick(false, Eigen::Vector3d::Zero());
    status.insert(status.end(), d.status.begin(), d.status.end());
    if (i < 10) continue;  // 0.5 s
    EXPECT_EQ(link.holdReason(), HoldReason::kPoseLost);
    ASSERT_EQ(d.setpoints.size(), 1u);
    EXPECT_EQ(d.setpoints[0].x, 1.0f);
    EXPECT_EQ(d.setpoints[0].z, -2.0f);
    goal_after_loss += d.setpoints[0].x == 10.0f;
  }
  EXPECT_EQ(goal_after_loss, 0);
  EXPECT_EQ(status, (std::vector<std::string>{"topex: no pose from the autopilot, holding"}));
  // A new goal while held waits; it goes out as soon as poses return.
  ASSERT_TRUE(link.setGoal(nedToEnu({20, 0, -2}), 0));
  EXPECT_EQ(tick(false, Eigen::Vector3d::Zero()).setpoints.at(0).x, 1.0f);
  const Decoded back = tick(true, {1.5, 0, -2});
  EXPECT_EQ(back.setpoints.at(0).x, 20.0f);
  EXPECT_EQ(back.status, (std::vector<std::string>{"topex: pose back", "topex: goals resumed"}));
  EXPECT_EQ(link.holdReason(), HoldReason::kNone);
  const FcLinkCounters c = link.counters();
  EXPECT_EQ(c.pose_losses, 1u);
  EXPECT_EQ(c.setpoints_held, 11u);
}

TEST(FcLinkHold, WithoutAFirstPoseGoalsFlowUnlessThePoseIsRequired) {
  Peer fc;
  FcLink sim;  // the built-in simulator: the autopilot may never send a pose
  sim.onDatagram(fc.frame(kPx4), kT0);
  ASSERT_TRUE(sim.setGoal({1, 2, 3}, 0));
  for (TimePoint t = kT0; t < kT0 + 2s; t += 100ms) {
    if ((t - kT0) % 1s == 0ns) sim.onDatagram(fc.frame(kPx4), t);
    EXPECT_EQ(decode(sim.poll(t)).setpoints.size(), 1u);
  }
  EXPECT_EQ(sim.counters().pose_losses, 0u);

  FcLinkConfig cfg;
  cfg.require_pose = true;  // a sensor that places its data with the autopilot's pose
  FcLink needs(cfg);
  needs.onDatagram(fc.frame(kPx4), kT0);
  ASSERT_TRUE(needs.setGoal({1, 2, 3}, 0));
  EXPECT_TRUE(decode(needs.poll(kT0)).setpoints.empty());
  EXPECT_EQ(needs.holdReason(), HoldReason::kWaitingForPose);
  EXPECT_EQ(needs.counters().setpoints_skipped_no_pose, 1u);
  needs.onDatagram(fc.frame(odometry(0, 0, -1)), kT0 + 100ms);
  const auto d = decode(needs.poll(kT0 + 100ms));
  ASSERT_EQ(d.setpoints.size(), 1u);
  EXPECT_EQ(d.setpoints[0].x, 2.0f);  // the goal, (1, 2, 3) ENU = (2, 1, -3) NED
  EXPECT_TRUE(d.status.empty()) << "a first pose is not a resumption";
}

// ---- autopilot loss -----------------------------------------------------------------------

TEST(FcLinkHold, NoGoalsToASilentAutopilot) {
  FcLink link;
  Peer fc;
  ASSERT_TRUE(link.setGoal({1, 2, 3}, 0));
  // Never a HEARTBEAT and no pose: nothing safe to send at all.
  EXPECT_TRUE(decode(link.poll(kT0)).setpoints.empty());
  EXPECT_EQ(link.holdReason(), HoldReason::kNoFc);
  // Poses but no HEARTBEAT: a hold where the vehicle is, never the goal.
  link.onDatagram(fc.frame(odometry(4, 5, -6, 1)), kT0 + 50ms);
  const auto d = decode(link.poll(kT0 + 100ms));
  ASSERT_EQ(d.setpoints.size(), 1u);
  EXPECT_EQ(d.setpoints[0].x, 4.0f);
  EXPECT_EQ(link.counters().fc_losses, 0u) << "never heard is not lost";
  EXPECT_TRUE(d.status.empty());
}

TEST(FcLinkHold, AutopilotSilenceHoldsAndTheLinkResumesByItself) {
  FcLink link;  // heartbeat_timeout_s 3
  Peer fc;
  std::uint64_t stamp = 1;
  ASSERT_TRUE(link.setGoal(nedToEnu({10, 0, -2}), 0));
  std::vector<std::string> status;
  std::vector<float> xs;
  TimePoint last_heartbeat{};
  for (TimePoint t = kT0; t < kT0 + 12s; t += 100ms) {
    const bool heartbeats = t < kT0 + 2s || t >= kT0 + 8s;  // silent from 2 s to 8 s
    if (heartbeats && (t - kT0) % 500ms == 0ns) {
      link.onDatagram(fc.frame(kPx4), t);
      last_heartbeat = t;
    }
    link.onDatagram(fc.frame(odometry(1, 0, -2, stamp++)), t);  // poses never stop
    const Decoded d = decode(link.poll(t));
    status.insert(status.end(), d.status.begin(), d.status.end());
    ASSERT_EQ(d.setpoints.size(), 1u);
    xs.push_back(d.setpoints[0].x);
    const bool lost = t - last_heartbeat > 3s;
    EXPECT_EQ(link.holdReason(), lost ? HoldReason::kNoFc : HoldReason::kNone) << (t - kT0) / 1ms;
    EXPECT_EQ(d.setpoints[0].x, lost ? 1.0f : 10.0f) << (t - kT0) / 1ms;
  }
  EXPECT_EQ(status, (std::vector<std::string>{"topex: autopilot heartbeat lost, holding",
                                              "topex: autopilot heartbeat back",
                                              "topex: goals resumed"}));
  EXPECT_EQ(link.counters().fc_losses, 1u);
  EXPECT_EQ(std::count(xs.begin(), xs.end(), 1.0f), 34);  // held from 4.6 s to 7.9 s
}

// ---- NaN and inf never reach the wire -----------------------------------------------------

TEST(FcLinkFinite, NoSetpointEverCarriesNanOrInf) {
  // The stream's own slots only (a new goal every poll would otherwise go out every poll), so
  // that the count below is the 10 Hz stream's.
  FcLinkConfig config;
  config.immediate_goals = false;
  FcLink link(config);
  Peer fc;
  std::mt19937 rng(17);
  const float bad[] = {kNaN, kInf, -kInf, 1e30f};
  const double bad_goal[] = {std::nan(""), HUGE_VAL, -HUGE_VAL, 1e39, -1e300};
  std::uniform_int_distribution<int> pick(0, 9);
  std::uniform_real_distribution<float> u(-1, 1);
  std::size_t setpoints = 0;
  std::uint64_t stamp = 1;
  for (TimePoint t = kT0; t < kT0 + 20s; t += 20ms) {
    if ((t - kT0) % 1s == 0ns) link.onDatagram(fc.frame(kPx4), t);
    // Poses: mostly good, some with NaN/inf/absurd values in a coordinate or the quaternion.
    auto o = odometry(u(rng), u(rng), u(rng), stamp++);
    if (pick(rng) < 3) o.x = bad[pick(rng) % 4];
    if (pick(rng) < 2) o.q[pick(rng) % 4] = bad[pick(rng) % 3];
    link.onDatagram(fc.frame(o), t);
    if (pick(rng) < 2) {
      link.onDatagram(fc.frame(mav::Attitude{0, 0, 0, bad[pick(rng) % 3], 0, 0, 0}), t);
    }
    // Goals: good ones and ones that are not finite, or not finite once they are floats.
    Eigen::Vector3d g(u(rng), u(rng), u(rng));
    double yaw = u(rng);
    const int k = pick(rng);
    if (k < 2) g[pick(rng) % 3] = bad_goal[pick(rng) % 5];
    if (k == 2) yaw = bad_goal[pick(rng) % 3];
    const bool accepted = link.setGoal(g, yaw);
    EXPECT_EQ(accepted, k > 2) << g.transpose() << " " << yaw;
    for (const auto& sp : decode(link.poll(t)).setpoints) {
      ++setpoints;
      for (float v : {sp.x, sp.y, sp.z, sp.yaw, sp.vx, sp.vy, sp.vz, sp.afx, sp.afy, sp.afz,
                      sp.yaw_rate}) {
        ASSERT_TRUE(std::isfinite(v)) << "a setpoint carried " << v;
      }
    }
  }
  EXPECT_EQ(setpoints, 200u);
  const FcLinkCounters c = link.counters();
  EXPECT_GT(c.poses_rejected_nonfinite, 100u);
  EXPECT_GT(c.goals_rejected_nonfinite, 100u);
  EXPECT_GT(c.poses_rejected_jump, 10u);  // 1e30 is finite, but no vehicle gets there
  EXPECT_EQ(c.setpoints_rejected_nonfinite, 0u);
}

TEST(FcLinkConfigCheck, NewFieldsAreValidated) {
  auto bad = [](auto edit) {
    FcLinkConfig c;
    edit(c);
    EXPECT_THROW(FcLink{c}, std::invalid_argument);
  };
  bad([](FcLinkConfig& c) { c.pose_timeout_s = 0; });
  bad([](FcLinkConfig& c) { c.pose_timeout_s = std::nan(""); });
  bad([](FcLinkConfig& c) { c.max_pose_jump_m = 0; });
  bad([](FcLinkConfig& c) { c.max_pose_speed_mps = -1; });
  bad([](FcLinkConfig& c) { c.gcs_sysids = {255, 0}; });
  bad([](FcLinkConfig& c) { c.signing_start_timestamp = mav::kMaxSigningTimestamp + 1; });
}

}  // namespace
}  // namespace topex::fc
