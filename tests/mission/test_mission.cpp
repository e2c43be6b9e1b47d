#include "topex/config/config.hpp"
#include "topex/mission/lockstep_mission.hpp"
#include "topex/planning/explorer.hpp"
#include "topex/sim/cave_generator.hpp"
#include "topex/sim/lidar_simulator.hpp"
#include "topex/sim/tunnel_generator.hpp"
#include "topex/sim/voxel_world.hpp"

#include "../support/shared_worlds.hpp"
#include "../support/test_worlds.hpp"

#include <gtest/gtest.h>


namespace topex {
namespace {

using test::tWorld;

// Holds still, or flies one fixed path: a stand-in planner for the runner's own checks.
class FixedPathPlanner final : public ExplorationPlanner {
 public:
  explicit FixedPathPlanner(std::vector<Eigen::Vector3d> path) : path_(std::move(path)) {}
  std::string name() const override { return "fixed"; }
  PlanOutput step(const Scan& scan, const Pose&, double) override {
    map_.insertScan(scan.points, scan.origin);
    PlanOutput out;
    out.status = PlannerStatus::Exploring;
    out.path = path_;
    out.path_changed = !sent_ && !path_.empty();
    sent_ = true;
    return out;
  }
  const OccupancyMap& map() const override { return map_; }

 private:
  std::vector<Eigen::Vector3d> path_;
  OccupancyMap map_;
  bool sent_ = false;
};

MissionParams shortMission(double limit) {
  MissionParams m;
  m.time_limit = limit;
  return m;
}

TEST(Mission, EfficiencyIsTheMedianOfPerSecondRates) {
  std::vector<TimelineRow> rows(5);
  const double explored[] = {0, 10, 12, 30, 31};  // rates 10, 2, 18, 1 → median 6
  for (int i = 0; i < 5; ++i) {
    rows[i].t = i;
    rows[i].explored_m3 = explored[i];
  }
  EXPECT_DOUBLE_EQ(explorationEfficiency(rows), 6.0);
  EXPECT_DOUBLE_EQ(explorationEfficiency({}), 0.0);
}

TEST(Mission, ActiveEfficiencyStopsWhereTheRunHeld99PercentOfItsFinalVolume) {
  // Rates 10, 20, 30, 38.5, then a tail of zeros: 99 % of the final 100 m³ is first held at
  // t = 4 (99.5 m³), so the active median is over {10, 20, 30, 38.5} = 25, while the whole-run
  // median over the same rates plus five zeros and the last 0.5 is 0.25 (between 0 and 0.5).
  const double explored[] = {1, 11, 31, 61, 99.5, 99.5, 99.5, 99.5, 99.5, 99.5, 100};
  std::vector<TimelineRow> rows(std::size(explored));
  for (size_t i = 0; i < rows.size(); ++i) {
    rows[i].t = static_cast<double>(i);
    rows[i].explored_m3 = explored[i];
  }
  EXPECT_DOUBLE_EQ(activeExplorationEnd(rows), 4.0);
  EXPECT_DOUBLE_EQ(activeExplorationEfficiency(rows), 25.0);
  EXPECT_DOUBLE_EQ(explorationEfficiency(rows), 0.25);
  // A lower fraction ends it sooner: 61 m³ is 61 % of 100.
  EXPECT_DOUBLE_EQ(activeExplorationEnd(rows, 0.6), 3.0);
  EXPECT_DOUBLE_EQ(activeExplorationEfficiency(rows, 0.6), 20.0);
  EXPECT_DOUBLE_EQ(activeExplorationEfficiency({}), 0.0);
  EXPECT_DOUBLE_EQ(activeExplorationEnd({}), 0.0);
}

TEST(Mission, HoveringExploresLittleAndStalls) {
  const VoxelWorld world = tWorld();
  MissionParams params = shortMission(300);
  params.stall_timeout = 10;
  LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, {}, {}, params);
  FixedPathPlanner hover({});
  const MissionResult r = mission.run(hover);
  EXPECT_EQ(r.stop_reason, "stalled");
  EXPECT_LT(r.sim_time_s, 30.0);
  EXPECT_GT(r.explored_volume_m3, 10.0);
  EXPECT_LT(r.coverage, 0.5);  // the branch is out of sight from the start
  EXPECT_EQ(r.collisions, 0);
  EXPECT_DOUBLE_EQ(r.distance_m, 0.0);
}

TEST(Mission, APlateauEndsTheRunWhenAsked) {
  const VoxelWorld world = tWorld();
  MissionParams params = shortMission(300);
  params.plateau_window = 15;
  LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, {}, {}, params);
  FixedPathPlanner hover({});
  const MissionResult r = mission.run(hover);
  // The first scan explores what it sees; after that nothing grows, and 15 s later the run ends
  // (long before the 120 s stall rule would).
  EXPECT_EQ(r.stop_reason, "plateau");
  EXPECT_NEAR(r.sim_time_s, 15.0, 1.0);
}

TEST(Mission, PlateauWindowCoversCrossingsOfTheReachableSpace) {
  MissionParams params;
  params.plateau_window = 180;
  params.plateau_crossings = 2;
  // Two 131 m diagonals at 0.75 m/s take 349.3 s, longer than the fixed window.
  EXPECT_NEAR(plateauWindow(params, 131.0, 0.75), 2 * 131.0 / 0.75, 1e-9);
  // A small world keeps the fixed window.
  EXPECT_DOUBLE_EQ(plateauWindow(params, 30.0, 0.75), 180.0);
  params.plateau_crossings = 0;
  EXPECT_DOUBLE_EQ(plateauWindow(params, 131.0, 0.75), 180.0);
  params.plateau_window = 0;  // the rule is off whatever the world
  params.plateau_crossings = 2;
  EXPECT_DOUBLE_EQ(plateauWindow(params, 131.0, 0.75), 0.0);

  // In the mission: the T's reachable box is some 20 m across, so with one crossing at
  // 0.5 m/s the hovering run ends after that flight time, not after the 15 s window.
  const VoxelWorld world = tWorld();
  params.plateau_window = 15;
  params.plateau_crossings = 1;
  params.time_limit = 300;
  VehicleParams slow;
  slow.max_speed = 0.5;
  LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, slow, {}, params);
  FixedPathPlanner hover({});
  const MissionResult r = mission.run(hover);
  EXPECT_EQ(r.stop_reason, "plateau");
  EXPECT_GT(r.plateau_window_s, 30.0);
  EXPECT_NEAR(r.sim_time_s, r.plateau_window_s, 1.0);
}

TEST(Mission, FlyingIntoAWallIsACollision) {
  const VoxelWorld world = tWorld();
  LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, {}, {}, shortMission(30));
  FixedPathPlanner crash({{4, 8, 2.5}, {4, 14, 2.5}});  // straight through the corridor wall
  const MissionResult r = mission.run(crash);
  EXPECT_GE(r.collisions, 1);
}

TEST(Mission, TopologicalPlannerExploresTheT) {
  const VoxelWorld world = tWorld();
  LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, {}, {}, shortMission(400));
  Explorer explorer;
  const MissionResult r = mission.run(explorer);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.coverage, 0.9) << "stop: " << r.stop_reason;
  EXPECT_TRUE(r.completed) << "stop: " << r.stop_reason;
  ASSERT_TRUE(r.time_to_90_s.has_value());
  // 54 m of corridor at 0.75 m/s, seen 10 m ahead: well under two minutes.
  EXPECT_LT(*r.time_to_90_s, 120.0);
  EXPECT_LT(r.sim_time_s, 300.0);
  EXPECT_GT(explorer.graph()->numNodes(NodeKind::Coverage), 3);
  // Every frontier was cleared: the planner reports completion with no frontier node left.
  EXPECT_EQ(explorer.graph()->numNodes(NodeKind::Frontier), 0);
}

// The topological planner with the built-in defaults (or `config`) on a procedural world, as
// `topex sim` flies it, for `time_limit` simulated seconds.
MissionResult flyTopo(const GeneratedWorld& world, double time_limit,
                      const TopexConfig& config = defaultConfig()) {
  MissionParams mission_params = config.mission;
  mission_params.time_limit = time_limit;
  LockstepMission mission(world.world, world.start, world.start_yaw, config.lidar, config.vehicle,
                          config.truth, mission_params);
  Explorer explorer(config.explorer);
  return mission.run(explorer);
}

// A closed 24 × 24 × 4 m room with an 8 × 8 m bay 8 m high in its roof, the robot under the
// bay: the method explores it all. What the map leaves as frontier after that is the unseen
// floor and ceiling between the LiDAR's rings, and the closing sweep must not chase it (with
// the peer's 1 m floor-gap clearance and no stall rule it flew from patch to patch until the
// run stalled).
TEST(Mission, TheClosingSweepLeavesTheGapsBetweenTheRingsAlone) {
  VoxelWorld world(Eigen::Vector3d::Zero(), Eigen::Vector3i(140, 140, 75), 0.2, true);
  test::carveBox(world, {2.0, 2.0, 1.0}, {26.0, 26.0, 5.0});
  test::carveBox(world, {10.0, 10.0, 5.0}, {18.0, 18.0, 13.0});
  auto fly = [&](bool sweep) {
    ExplorerParams params;
    params.closing_sweep = sweep;
    LockstepMission mission(world, {14, 14, 2.5}, 0.0, {}, {}, {}, shortMission(600));
    Explorer explorer(params);
    return mission.run(explorer);
  };
  const MissionResult method_only = fly(false);
  ASSERT_TRUE(method_only.completed) << "stop: " << method_only.stop_reason;
  const MissionResult swept = fly(true);
  EXPECT_EQ(swept.collisions, 0);
  EXPECT_TRUE(swept.completed) << "stop: " << swept.stop_reason;
  EXPECT_GE(swept.coverage, method_only.coverage - 1e-9);
  EXPECT_LT(swept.sim_time_s, method_only.sim_time_s + 60.0)
      << "the sweep flew on for " << swept.sim_time_s - method_only.sim_time_s << " s";
}

// The SubT vertical shaft tile (../shared/data/worlds): its upper chamber is a vault 26 m
// across whose roof, 7–9 m over where the robot flies, no beam of the ±15° LiDAR reaches within
// ζ_detect. The method alone calls the exploration complete with that vault unseen; the
// closing sweep climbs into it.
TEST(Mission, TheClosingSweepExploresTheVerticalShaftsVault) {
  std::string missing;
  const std::optional<GeneratedWorld> shaft = test::sharedWorld("subt_cave_vertical_shaft", missing);
  if (!shaft) GTEST_SKIP() << "shared world not found at " << missing;
  const GeneratedWorld& world = *shaft;
  TopexConfig config = defaultConfig();
  config.explorer.closing_sweep = false;
  const MissionResult method_only = flyTopo(world, 900.0, config);
  ASSERT_TRUE(method_only.completed) << "stop: " << method_only.stop_reason;
  EXPECT_LT(method_only.coverage, 0.9);
  config.explorer.closing_sweep = true;
  const MissionResult swept = flyTopo(world, 900.0, config);
  EXPECT_EQ(swept.collisions, 0);
  EXPECT_TRUE(swept.completed) << "stop: " << swept.stop_reason;
  EXPECT_GE(swept.coverage, 0.95) << "stop: " << swept.stop_reason;
}

// The procedural tunnel of seed 3, as `topex sim --world tunnel --seed 3` flies it: the
// region where the first tunnel turns into the upper network lies round a bend that a link
// search bounded at 8000 expansions never got round; the region was given up, and with no
// frontier node left the planner called the exploration complete at 21.5 % after 175 s.
TEST(Mission, TopologicalPlannerTakesTheTunnelRoundTheBend) {
  TunnelParams params;
  params.seed = 3;
  const MissionResult r = flyTopo(generateTunnels(params), 240.0);
  EXPECT_FALSE(r.completed) << "called complete at " << r.coverage * 100 << " % after "
                            << r.sim_time_s << " s";
  EXPECT_GT(r.coverage, 0.4);
  EXPECT_EQ(r.collisions, 0);
}

// The procedural cave of seed 13: at 386 s the global route turned back 125° into a side
// passage 0.65 m from a wall, then ran 0.45 m from it, and the robot grazed it (0.35 m). The
// stretch ahead was seen too close, but every repair also turned back there with less than the
// reversal clearance, so each was declined; the repair that turns with more room is now taken.
// The flight is the one of the 0.3 m region margin that led the robot there: with the tighter
// default it explores the cave in another order (75 % by 400 s, 90 % at 541 s), and this
// flight's checks would no longer say whether the turn was flown.
TEST(Mission, TopologicalPlannerTurnsBackIntoTheCavesSidePassageWithRoom) {
  CaveParams params;
  params.seed = 13;
  TopexConfig config = defaultConfig();
  config.explorer.frontier.region_margin = 0.3;
  const MissionResult r = flyTopo(generateCave(params), 400.0, config);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GT(r.coverage, 0.8);
}

TEST(Mission, SameInputsGiveTheSameRun) {
  const VoxelWorld world = tWorld();
  auto once = [&] {
    LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, {}, {}, shortMission(60));
    Explorer explorer;
    return mission.run(explorer);
  };
  const MissionResult a = once();
  const MissionResult b = once();
  EXPECT_EQ(a.explored_volume_m3, b.explored_volume_m3);
  EXPECT_EQ(a.distance_m, b.distance_m);
  ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
  EXPECT_EQ(a.trajectory.back().position, b.trajectory.back().position);
}

}  // namespace
}  // namespace topex
