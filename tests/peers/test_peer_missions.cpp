#include "../support/shared_worlds.hpp"
#include "../support/test_worlds.hpp"

#include "topex/mission/lockstep_mission.hpp"
#include "topex/peers/frontier_planner.hpp"
#include "topex/peers/gb_planner.hpp"
#include "topex/config/config.hpp"
#include "topex/sim/cave_generator.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cstdio>
#include <cstdlib>
#include <memory>
#include <set>
#include <string>

namespace topex {
namespace {

MissionParams shortMission(double limit) {
  MissionParams m;
  m.time_limit = limit;
  return m;
}

template <typename Planner>
MissionResult flyT(Planner& planner, double limit, std::set<std::string>* modes = nullptr) {
  const VoxelWorld world = test::tWorld();
  LockstepMission mission(world, {4, 8, 2.5}, 0.0, {}, {}, {}, shortMission(limit));
  return mission.run(planner, [&](const MissionProgress& p) {
    if (modes) modes->insert(p.mode);
  });
}

// The SubT vertical shaft tile (../shared/data/worlds), as `topex sim --planner frontier` flies
// it. The last cluster's path, found by A*, was refused by the path check each time it was
// chosen, and the robot held there for 180 s at 33.6 % until the bench's plateau rule ended
// the run: a refused path now fails its target as a search that finds none does.
TEST(PeerMissions, FrontierPlannerExploresTheVerticalShaft) {
  std::string missing;
  const std::optional<GeneratedWorld> shaft = test::sharedWorld("subt_cave_vertical_shaft", missing);
  if (!shaft) GTEST_SKIP() << "shared world not found at " << missing;
  const GeneratedWorld& world = *shaft;
  const TopexConfig config = defaultConfig();
  MissionParams mp = config.mission;
  mp.time_limit = 600.0;
  LockstepMission mission(world.world, world.start, world.start_yaw, config.lidar, config.vehicle,
                          config.truth, mp);
  FrontierPlanner planner;
  const MissionResult r = mission.run(planner);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.coverage, 0.9) << "stop: " << r.stop_reason << " at " << r.sim_time_s << " s";
}

TEST(PeerMissions, FrontierPlannerExploresTheT) {
  FrontierPlanner planner;
  const MissionResult r = flyT(planner, 300);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.coverage, 0.9) << "stop: " << r.stop_reason;
  EXPECT_TRUE(r.completed) << "stop: " << r.stop_reason;
  ASSERT_TRUE(r.time_to_90_s.has_value());
  EXPECT_LT(*r.time_to_90_s, 240.0);
}

TEST(PeerMissions, GbPlannerExploresTheT) {
  GbPlanner planner;
  std::set<std::string> modes;
  const MissionResult r = flyT(planner, 300, &modes);
  EXPECT_EQ(r.collisions, 0);
  EXPECT_GE(r.coverage, 0.9) << "stop: " << r.stop_reason;
  EXPECT_TRUE(r.completed) << "stop: " << r.stop_reason;
  ASSERT_TRUE(r.time_to_90_s.has_value());
  EXPECT_LT(*r.time_to_90_s, 240.0);
  // The T has three dead ends: at least one of them sends the robot back along the global graph
  // to a remembered frontier.
  EXPECT_GE(planner.globalRepositionings(), 1);
  EXPECT_TRUE(modes.count("global"));
}

TEST(PeerMissions, SameInputsGiveTheSameRun) {
  auto frontier = [] {
    FrontierPlanner planner;
    return flyT(planner, 40);
  };
  auto gb = [] {
    GbPlanner planner;
    return flyT(planner, 40);
  };
  for (auto run : {+frontier, +gb}) {
    const MissionResult a = run();
    const MissionResult b = run();
    EXPECT_EQ(a.explored_volume_m3, b.explored_volume_m3);
    ASSERT_EQ(a.trajectory.size(), b.trajectory.size());
    EXPECT_EQ(a.trajectory.back().position, b.trajectory.back().position);
  }
}

// By hand: the benchmark figures of one peer on one world, with progress every 10 s.
//   TOPEX_PEER=frontier|gbplanner TOPEX_WORLD=t|cave [TOPEX_SEED=11] [TOPEX_TIME=900]
//   test_peers --gtest_also_run_disabled_tests --gtest_filter='*DISABLED_Measure*'
TEST(PeerMissions, DISABLED_Measure) {
  const char* peer = std::getenv("TOPEX_PEER");
  const char* world_name = std::getenv("TOPEX_WORLD");
  const std::string which = peer ? peer : "gbplanner";
  const bool cave = world_name && std::string(world_name) == "cave";
  CaveParams cave_params;
  if (const char* s = std::getenv("TOPEX_SEED")) cave_params.seed = std::stoull(s);
  GeneratedWorld generated = cave ? generateCave(cave_params) : GeneratedWorld{};
  const VoxelWorld world = cave ? std::move(generated.world) : test::tWorld();
  const Eigen::Vector3d start = cave ? generated.start : Eigen::Vector3d(4, 8, 2.5);
  const double yaw = cave ? generated.start_yaw : 0.0;
  MissionParams mp;
  if (const char* s = std::getenv("TOPEX_TIME")) mp.time_limit = std::stod(s);
  LockstepMission mission(world, start, yaw, {}, {}, {}, mp);
  std::unique_ptr<ExplorationPlanner> planner;
  if (which == "frontier") planner = std::make_unique<FrontierPlanner>();
  else planner = std::make_unique<GbPlanner>();
  const auto begin = std::chrono::steady_clock::now();
  const MissionResult r = mission.run(*planner, [](const MissionProgress& p) {
    if (static_cast<int>(p.t) % 10 == 0) {
      std::printf("t %5.0f  explored %7.1f  cov %5.3f  pos %6.1f %6.1f %5.1f  goal %s  mode %s\n",
                  p.t, p.explored_m3, p.coverage, p.position.x(), p.position.y(), p.position.z(),
                  p.goal ? "yes" : "no", p.mode.c_str());
    }
  });
  const double wall =
      std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
  std::printf(
      "%s on %s: coverage %.1f %% of %.0f m³, time to 90 %% %s s, collisions %d, stop %s (%.0f s), "
      "distance %.0f m, planner p50 %.1f ms p99 %.1f ms max %.0f ms, wall %.1f s\n",
      which.c_str(), cave ? "cave" : "T", 100.0 * r.coverage, r.reachable_volume_m3,
      r.time_to_90_s ? std::to_string(*r.time_to_90_s).c_str() : "-", r.collisions,
      r.stop_reason.c_str(), r.sim_time_s, r.distance_m, r.planner_ms_p50, r.planner_ms_p99,
      r.planner_ms_max, wall);
  for (const TrajectoryRow& c : r.collision_events) {
    std::printf("collision at t %.1f (%.1f %.1f %.1f) speed %.2f\n", c.t, c.position.x(),
                c.position.y(), c.position.z(), c.speed);
  }
}

}  // namespace
}  // namespace topex
