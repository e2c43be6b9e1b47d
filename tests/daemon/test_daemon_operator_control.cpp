#include "topex/daemon/operator_control.hpp"

#include "topex/mavlink/datagram_parser.hpp"

#include <gtest/gtest.h>

#include <stdexcept>
#include <string>
#include <vector>

namespace topex::daemon {
namespace {

using namespace std::chrono_literals;
using S = OperatorState;
using C = OperatorCommand;
using V = Eigen::Vector3d;

const OperatorTime t0{std::chrono::seconds(1000)};

// A control that started exploring at t0 and latched home at the origin.
OperatorControl exploring(OperatorParams params = {}) {
  OperatorControl c(params, t0);
  EXPECT_TRUE(c.handle(C::kStart, t0).accepted);
  EXPECT_FALSE(c.update(t0, V::Zero()).has_value());
  EXPECT_EQ(c.home(), V::Zero());
  return c;
}

TEST(OperatorControl, WaitsForStartOrExploresAtOnce) {
  EXPECT_EQ(OperatorControl({}, t0).state(), S::kWaiting);
  OperatorControl now({.wait_for_start = false}, t0);
  EXPECT_EQ(now.state(), S::kExploring);
  EXPECT_DOUBLE_EQ(now.missionTime(t0 + 5s), 5.0);
}

TEST(OperatorControl, StartFromWaitingStartsTheMissionClock) {
  OperatorControl c({}, t0);
  EXPECT_DOUBLE_EQ(c.missionTime(t0 + 10s), 0.0);
  const CommandResult r = c.handle(C::kStart, t0 + 10s);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(r.mav_result, kMavResultAccepted);
  EXPECT_EQ(r.state, S::kExploring);
  EXPECT_DOUBLE_EQ(c.missionTime(t0 + 15s), 5.0);
}

TEST(OperatorControl, HomeIsTheFirstPositionWhileExploring) {
  OperatorControl c({}, t0);
  c.update(t0, V(9, 9, 9));  // still waiting: not latched
  EXPECT_FALSE(c.home().has_value());
  c.handle(C::kStart, t0);
  c.update(t0, std::nullopt);
  EXPECT_FALSE(c.home().has_value());
  c.update(t0, V(1, 2, 3));
  c.update(t0, V(4, 5, 6));
  EXPECT_EQ(c.home(), V(1, 2, 3));
}

TEST(OperatorControl, PauseAndResumeExploring) {
  OperatorControl c = exploring();
  CommandResult r = c.handle(C::kPause, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.state, S::kPaused);
  EXPECT_TRUE(holdingPosition(c.state()));
  r = c.handle(C::kResume, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_TRUE(r.changed);
  EXPECT_EQ(r.state, S::kExploring);
  EXPECT_TRUE(plannerActive(c.state()));
}

TEST(OperatorControl, PauseWhileReturningHomeResumesTheReturn) {
  OperatorControl c = exploring();
  ASSERT_TRUE(c.handle(C::kHome, t0).accepted);
  EXPECT_EQ(c.handle(C::kPause, t0).state, S::kPaused);
  const CommandResult r = c.handle(C::kResume, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_EQ(r.state, S::kReturningHome);
  EXPECT_TRUE(flyingHome(c.state()));
}

TEST(OperatorControl, RepeatedCommandsAreAcceptedWithoutChange) {
  OperatorControl c = exploring();
  CommandResult r = c.handle(C::kStart, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.changed);
  c.handle(C::kPause, t0);
  r = c.handle(C::kPause, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.changed);
  EXPECT_EQ(r.reason, "pause accepted: already paused");
  c.handle(C::kResume, t0);
  r = c.handle(C::kResume, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.changed);
  c.handle(C::kHome, t0);
  r = c.handle(C::kHome, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.changed);
  c.handle(C::kStop, t0);
  r = c.handle(C::kStop, t0);
  EXPECT_TRUE(r.accepted);
  EXPECT_FALSE(r.changed);
}

TEST(OperatorControl, ResumeRefusedWhenNotPaused) {
  OperatorControl c({}, t0);
  const CommandResult r = c.handle(C::kResume, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "resume refused: not paused");
  EXPECT_EQ(r.mav_result, kMavResultTemporarilyRejected);
  EXPECT_EQ(r.state, S::kWaiting);
}

TEST(OperatorControl, PauseRefusedWhileWaitingOrHome) {
  OperatorControl c({}, t0);
  CommandResult r = c.handle(C::kPause, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "pause refused: not exploring or returning home (waiting)");
  OperatorControl h = exploring();
  h.handle(C::kHome, t0);
  h.update(t0, V(0.2, 0, 0));
  ASSERT_EQ(h.state(), S::kHome);
  r = h.handle(C::kPause, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.state, S::kHome);
}

TEST(OperatorControl, StartRefusedWhenPausedReturningHomeOrStopped) {
  OperatorControl c = exploring();
  c.handle(C::kPause, t0);
  CommandResult r = c.handle(C::kStart, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "start refused: paused (send resume)");
  EXPECT_EQ(r.state, S::kPaused);
  c.handle(C::kResume, t0);
  c.handle(C::kHome, t0);
  r = c.handle(C::kStart, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "start refused: returning_home");
  c.handle(C::kStop, t0);
  r = c.handle(C::kStart, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.mav_result, kMavResultDenied);
  EXPECT_EQ(r.reason, "start refused: stopped");
}

TEST(OperatorControl, HomeRefusedBeforeStartAndWithoutAStartPosition) {
  OperatorControl c({}, t0);
  CommandResult r = c.handle(C::kHome, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.reason, "home refused: not started");
  c.handle(C::kStart, t0);  // no position seen yet
  r = c.handle(C::kHome, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.mav_result, kMavResultFailed);
  EXPECT_EQ(r.reason, "home refused: no start position known");
  c.setHome(V(1, 1, 1));
  EXPECT_TRUE(c.handle(C::kHome, t0).accepted);
}

TEST(OperatorControl, HomeFromExploringPausedAndStopped) {
  for (OperatorCommand before : {C::kStatus, C::kPause, C::kStop}) {
    OperatorControl c = exploring();
    c.handle(before, t0);
    const CommandResult r = c.handle(C::kHome, t0);
    EXPECT_TRUE(r.accepted) << toString(before);
    EXPECT_EQ(r.state, S::kReturningHome);
    EXPECT_EQ(c.homeReason(), HomeReason::kOperator);
  }
}

TEST(OperatorControl, ArrivesHomeWithinTheReachedDistance) {
  OperatorControl c = exploring({.home_reached_distance = 1.0});
  c.update(t0, V(20, 0, 0));
  c.handle(C::kHome, t0);
  EXPECT_FALSE(c.update(t0, V(1.5, 0, 0)).has_value());
  EXPECT_EQ(c.state(), S::kReturningHome);
  const auto t = c.update(t0, V(0.5, 0.5, 0));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->from, S::kReturningHome);
  EXPECT_EQ(t->to, S::kHome);
  EXPECT_EQ(c.state(), S::kHome);
  EXPECT_TRUE(holdingPosition(c.state()));
}

TEST(OperatorControl, StopFromEveryStateAndThenOnlyHomeAndStatus) {
  for (OperatorCommand before : {C::kStatus, C::kStart, C::kPause, C::kHome}) {
    OperatorControl c = exploring();
    if (before == C::kStatus) c = OperatorControl({}, t0);  // waiting
    c.handle(before, t0);
    const CommandResult r = c.handle(C::kStop, t0);
    EXPECT_TRUE(r.accepted);
    EXPECT_TRUE(r.changed);
    EXPECT_EQ(r.state, S::kStopped);
  }
  OperatorControl c = exploring();
  c.handle(C::kStop, t0);
  EXPECT_FALSE(c.handle(C::kPause, t0).accepted);
  EXPECT_FALSE(c.handle(C::kResume, t0).accepted);
  EXPECT_FALSE(c.handle(C::kStart, t0).accepted);
  const CommandResult status = c.handle(C::kStatus, t0);
  EXPECT_TRUE(status.accepted);
  EXPECT_FALSE(status.changed);
  EXPECT_EQ(status.reason, "status: stopped");
  EXPECT_EQ(c.state(), S::kStopped);
}

TEST(OperatorControl, TimeBudgetSendsItHomeWhileExploringOrPaused) {
  for (bool pause : {false, true}) {
    OperatorControl c = exploring({.mission_time_budget_s = 60.0});
    if (pause) c.handle(C::kPause, t0 + 10s);
    EXPECT_DOUBLE_EQ(*c.budgetRemaining(t0 + 59s), 1.0);
    EXPECT_FALSE(c.update(t0 + 59s, V(5, 0, 0)).has_value());
    const auto t = c.update(t0 + 60s, V(5, 0, 0));
    ASSERT_TRUE(t.has_value());
    EXPECT_EQ(t->from, pause ? S::kPaused : S::kExploring);
    EXPECT_EQ(t->to, S::kReturningHome);
    EXPECT_EQ(t->reason, "mission time budget 60 s spent: returning home");
    EXPECT_EQ(c.homeReason(), HomeReason::kTimeBudget);
    // Spent for good: paused and resumed, it goes on home, not back to exploring.
    c.handle(C::kPause, t0 + 61s);
    EXPECT_EQ(c.handle(C::kResume, t0 + 62s).state, S::kReturningHome);
    EXPECT_FALSE(c.update(t0 + 63s, V(5, 0, 0)).has_value());
  }
}

TEST(OperatorControl, NoBudgetNoTimeout) {
  OperatorControl c = exploring();
  EXPECT_FALSE(c.budgetRemaining(t0 + 100000s).has_value());
  EXPECT_FALSE(c.update(t0 + 100000s, V(5, 0, 0)).has_value());
  EXPECT_EQ(c.state(), S::kExploring);
}

TEST(OperatorControl, LowBatterySendsItHome) {
  OperatorControl c = exploring({.battery_return_percent = 20});
  c.onBattery(21);
  EXPECT_FALSE(c.update(t0, V(3, 0, 0)).has_value());
  mavlink::SysStatus sys;
  sys.battery_remaining = 20;
  c.onSysStatus(sys);
  const auto t = c.update(t0, V(3, 0, 0));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->to, S::kReturningHome);
  EXPECT_EQ(t->reason, "battery 20% at or below 20%: returning home");
  EXPECT_EQ(c.homeReason(), HomeReason::kBattery);
}

TEST(OperatorControl, UnknownOrBogusBatteryNeverTriggers) {
  OperatorControl c = exploring({.battery_return_percent = 20});
  c.onBattery(50);
  c.onBattery(-1);  // the autopilot lost track: unknown, not 50 and not low
  EXPECT_FALSE(c.battery().has_value());
  c.onBattery(-7);
  c.onBattery(101);
  EXPECT_FALSE(c.battery().has_value());
  EXPECT_FALSE(c.update(t0, V(3, 0, 0)).has_value());
  EXPECT_EQ(c.state(), S::kExploring);
}

TEST(OperatorControl, BatteryRuleOffByDefault) {
  OperatorControl c = exploring();
  c.onBattery(1);
  EXPECT_FALSE(c.update(t0, V(3, 0, 0)).has_value());
  EXPECT_EQ(c.state(), S::kExploring);
}

TEST(OperatorControl, StartRefusedOnLowBattery) {
  OperatorControl c({.battery_return_percent = 30}, t0);
  c.onBattery(25);
  const CommandResult r = c.handle(C::kStart, t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.mav_result, kMavResultDenied);
  EXPECT_EQ(r.reason, "start refused: battery 25% at or below 30%");
  c.onBattery(90);  // swapped
  EXPECT_TRUE(c.handle(C::kStart, t0).accepted);
}

TEST(OperatorControl, CompletionSendsItHomeUnlessConfiguredNot) {
  OperatorControl c = exploring();
  c.onExplorationComplete();
  const auto t = c.update(t0, V(3, 0, 0));
  ASSERT_TRUE(t.has_value());
  EXPECT_EQ(t->to, S::kReturningHome);
  EXPECT_EQ(c.homeReason(), HomeReason::kComplete);

  OperatorControl stay = exploring({.home_when_complete = false});
  stay.onExplorationComplete();
  EXPECT_FALSE(stay.update(t0, V(3, 0, 0)).has_value());
  EXPECT_EQ(stay.state(), S::kExploring);
}

TEST(OperatorControl, ValidateNamesTheField) {
  auto message = [](const OperatorParams& p) {
    try {
      validate(p);
    } catch (const std::invalid_argument& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  EXPECT_EQ(message({}), "");
  EXPECT_NE(message({.mission_time_budget_s = -1}).find("mission_time_budget_s"),
            std::string::npos);
  EXPECT_NE(message({.battery_return_percent = 101}).find("battery_return_percent"),
            std::string::npos);
  EXPECT_NE(message({.home_reached_distance = 0}).find("home_reached_distance"), std::string::npos);
  EXPECT_THROW(OperatorControl({.battery_return_percent = -1}, t0), std::invalid_argument);
}

TEST(OperatorControl, NamesRoundTrip) {
  for (S s : {S::kWaiting, S::kExploring, S::kPaused, S::kReturningHome, S::kHome, S::kStopped}) {
    EXPECT_EQ(parseOperatorState(toString(s)), s);
  }
  for (C c : {C::kStart, C::kPause, C::kResume, C::kHome, C::kStop, C::kStatus}) {
    EXPECT_EQ(parseOperatorCommand(toString(c)), c);
  }
  EXPECT_STREQ(toString(S::kReturningHome), "returning_home");
  EXPECT_FALSE(parseOperatorCommand("launch").has_value());
  EXPECT_FALSE(parseOperatorState("").has_value());
}

// ---- COMMAND_LONG ----------------------------------------------------------------------------

mavlink::CommandLong cmd(std::uint16_t command, float param1 = 0.0F) {
  mavlink::CommandLong c;
  c.command = command;
  c.param1 = param1;
  return c;
}

TEST(OperatorCommandLong, MapsTheServedCommands) {
  EXPECT_EQ(mapCommandLong(cmd(300)).command, C::kStart);
  EXPECT_EQ(mapCommandLong(cmd(193, 0.0F)).command, C::kPause);
  EXPECT_EQ(mapCommandLong(cmd(193, 1.0F)).command, C::kResume);
  EXPECT_EQ(mapCommandLong(cmd(20)).command, C::kHome);
  EXPECT_EQ(mapCommandLong(cmd(31010)).command, C::kStop);
}

TEST(OperatorCommandLong, UnknownCommandIsUnsupportedAndBadParamDenied) {
  const MappedCommand arm = mapCommandLong(cmd(400, 1.0F));
  EXPECT_FALSE(arm.command.has_value());
  EXPECT_EQ(arm.mav_result, kMavResultUnsupported);
  EXPECT_EQ(arm.reason, "command 400 unsupported");
  const MappedCommand half = mapCommandLong(cmd(193, 0.5F));
  EXPECT_FALSE(half.command.has_value());
  EXPECT_EQ(half.mav_result, kMavResultDenied);

  OperatorControl c = exploring();
  const CommandResult r = handleCommandLong(c, cmd(176), t0);
  EXPECT_FALSE(r.accepted);
  EXPECT_EQ(r.mav_result, kMavResultUnsupported);
  EXPECT_EQ(c.state(), S::kExploring);
}

TEST(OperatorCommandLong, DrivesTheStateMachine) {
  OperatorControl c({}, t0);
  EXPECT_EQ(handleCommandLong(c, cmd(193, 1.0F), t0).mav_result, kMavResultTemporarilyRejected);
  EXPECT_EQ(handleCommandLong(c, cmd(300), t0).mav_result, kMavResultAccepted);
  c.update(t0, V::Zero());
  EXPECT_EQ(handleCommandLong(c, cmd(193, 0.0F), t0).state, S::kPaused);
  EXPECT_EQ(handleCommandLong(c, cmd(193, 1.0F), t0).state, S::kExploring);
  EXPECT_EQ(handleCommandLong(c, cmd(20), t0).state, S::kReturningHome);
  EXPECT_EQ(handleCommandLong(c, cmd(31010), t0).state, S::kStopped);
}

TEST(OperatorCommandLong, AckFrameDecodesBackAddressedToTheSender) {
  fc::CommandEvent event;
  event.command = cmd(20);
  event.from_sysid = 255;
  event.from_compid = 190;
  CommandResult result;
  result.mav_result = kMavResultTemporarilyRejected;

  mavlink::Sender sender(1, 191);
  mavlink::FrameBuffer buf{};
  const std::size_t n = encodeCommandAck(event, result, sender, buf);
  ASSERT_GT(n, 0U);
  EXPECT_EQ(sender.nextSeq(), 1);

  mavlink::DatagramParser parser;
  const std::vector<mavlink::Frame> frames =
      parser.parse(std::span<const std::uint8_t>(buf.data(), n)).frames;
  ASSERT_EQ(frames.size(), 1U);
  EXPECT_EQ(frames[0].header.sysid, 1);
  EXPECT_EQ(frames[0].header.compid, 191);
  const auto ack = mavlink::decodeMessage<mavlink::CommandAck>(frames[0]);
  ASSERT_TRUE(ack.has_value());
  EXPECT_EQ(ack->command, 20);
  EXPECT_EQ(ack->result, kMavResultTemporarilyRejected);
  EXPECT_EQ(ack->target_system, 255);
  EXPECT_EQ(ack->target_component, 190);
}

TEST(OperatorCommandLong, FromTheGroundStationThroughTheLinkAndBack) {
  // A ground station (sysid 255) sends DO_PAUSE_CONTINUE to the companion computer; the link
  // queues it, the state machine acts on it, and the ACK goes back addressed to the station.
  fc::FcLink link;
  const auto now = fc::TimePoint{} + std::chrono::seconds(5);
  mavlink::CommandLong pause = cmd(kMavCmdDoPauseContinue, 0.0F);
  pause.target_system = link.config().sysid;
  pause.target_component = link.config().compid;
  mavlink::Sender gcs(255, 190);
  mavlink::FrameBuffer buf{};
  const std::size_t n = gcs.encode(pause, buf);
  link.onDatagram(std::span<const std::uint8_t>(buf.data(), n), now);
  const std::optional<fc::CommandEvent> event = link.popCommand();
  ASSERT_TRUE(event.has_value());

  OperatorControl control = exploring();
  const CommandResult result = handleCommandLong(control, event->command, now);
  EXPECT_TRUE(result.accepted);
  EXPECT_EQ(control.state(), S::kPaused);
  const mavlink::CommandAck ack = makeCommandAck(*event, result);
  EXPECT_EQ(ack.command, kMavCmdDoPauseContinue);
  EXPECT_EQ(ack.result, kMavResultAccepted);
  EXPECT_EQ(ack.target_system, 255);
  EXPECT_EQ(ack.target_component, 190);
}

// ---- Status readout --------------------------------------------------------------------------

TEST(OperatorStatusText, ReadsLikeAReadout) {
  OperatorStatus s;
  s.state = S::kReturningHome;
  s.home_reason = HomeReason::kBattery;
  s.planner_status = "exploring";
  s.position = V(12.34, -5, 1.5);
  s.home = V::Zero();
  s.coverage_nodes = 14;
  s.frontier_nodes = 3;
  s.deadline_misses = 2;
  s.drops = 7;
  s.battery_percent = 19;
  s.explored_volume_m3 = 1234.4;
  const std::string text = formatStatus(s);
  EXPECT_NE(text.find("state            returning_home (battery)\n"), std::string::npos) << text;
  EXPECT_NE(text.find("position         (12.3, -5.0, 1.5)"), std::string::npos) << text;
  EXPECT_NE(text.find("goal             none"), std::string::npos) << text;
  EXPECT_NE(text.find("14 coverage nodes, 3 frontier nodes"), std::string::npos) << text;
  EXPECT_NE(text.find("deadline misses  2"), std::string::npos) << text;
  EXPECT_NE(text.find("7 ring drops"), std::string::npos) << text;
  EXPECT_NE(text.find("battery          19 %"), std::string::npos) << text;
  EXPECT_NE(text.find("1234 m3"), std::string::npos) << text;
}

}  // namespace
}  // namespace topex::daemon
