#include "topex/config/config.hpp"

#include <gtest/gtest.h>

#include <fstream>
#include <sstream>

namespace topex {
namespace {

std::string errorOf(const std::string& yaml) {
  try {
    parseConfig(yaml, "test.yaml");
  } catch (const ConfigError& e) {
    return e.what();
  }
  return "";
}

TEST(Config, ShippedDefaultFileMatchesBuiltInDefaults) {
  // config/default.yaml documents the defaults; it must not drift from the structs.
  const TopexConfig file = loadConfig(std::string(TOPEX_SOURCE_DIR) + "/config/default.yaml");
  const TopexConfig def = defaultConfig();
  EXPECT_EQ(file.explorer.map.resolution, def.explorer.map.resolution);
  EXPECT_EQ(file.explorer.map.detection_range, def.explorer.map.detection_range);
  EXPECT_EQ(file.explorer.coverage.coverage_range, def.explorer.coverage.coverage_range);
  EXPECT_EQ(file.explorer.coverage.num_rays, def.explorer.coverage.num_rays);
  EXPECT_EQ(file.explorer.frontier.downsample_leaf, def.explorer.frontier.downsample_leaf);
  EXPECT_EQ(file.explorer.der.cluster_tolerance, def.explorer.der.cluster_tolerance);
  EXPECT_EQ(file.explorer.der.merge_search_radius, def.explorer.der.merge_search_radius);
  EXPECT_EQ(file.explorer.graph.astar.radius_factor, def.explorer.graph.astar.radius_factor);
  EXPECT_EQ(file.explorer.graph.astar.max_expansions, def.explorer.graph.astar.max_expansions);
  EXPECT_EQ(file.explorer.global.sigma, def.explorer.global.sigma);
  EXPECT_EQ(file.explorer.global.gamma, def.explorer.global.gamma);
  EXPECT_EQ(file.explorer.planning_period, def.explorer.planning_period);
  EXPECT_EQ(file.explorer.path.robot_radius, def.explorer.path.robot_radius);
  EXPECT_EQ(file.explorer.path.body_radius, def.explorer.path.body_radius);
  EXPECT_EQ(file.explorer.path.max_expansions, def.explorer.path.max_expansions);
  EXPECT_EQ(file.explorer.graph.max_target_pull, def.explorer.graph.max_target_pull);
  EXPECT_EQ(file.explorer.graph.room_first_volume, def.explorer.graph.room_first_volume);
  EXPECT_EQ(file.explorer.goal_continuation_radius, def.explorer.goal_continuation_radius);
  EXPECT_EQ(file.explorer.region_moved_distance, def.explorer.region_moved_distance);
  EXPECT_EQ(file.explorer.max_goal_failures, def.explorer.max_goal_failures);
  EXPECT_EQ(file.explorer.path_repair_range, def.explorer.path_repair_range);
  EXPECT_EQ(file.explorer.path_repair_radius, def.explorer.path_repair_radius);
  EXPECT_EQ(file.explorer.path_reversal_clearance, def.explorer.path_reversal_clearance);
  EXPECT_EQ(file.explorer.coast_to_covered_goal, def.explorer.coast_to_covered_goal);
  EXPECT_EQ(file.explorer.der.split_around_robot, def.explorer.der.split_around_robot);
  EXPECT_EQ(file.explorer.weave.half_period, def.explorer.weave.half_period);
  EXPECT_EQ(file.explorer.weave.min_height, def.explorer.weave.min_height);
  EXPECT_EQ(file.explorer.weave.clearance, def.explorer.weave.clearance);
  EXPECT_EQ(file.explorer.weave.ramp, def.explorer.weave.ramp);
  EXPECT_EQ(file.explorer.weave.step, def.explorer.weave.step);
  EXPECT_EQ(file.explorer.closing_sweep, def.explorer.closing_sweep);
  EXPECT_EQ(file.explorer.sweep.floor_gap_clearance, def.explorer.sweep.floor_gap_clearance);
  EXPECT_EQ(file.explorer.sweep.wall_clearance, def.explorer.sweep.wall_clearance);
  EXPECT_EQ(file.explorer.sweep.min_cluster_cells, def.explorer.sweep.min_cluster_cells);
  EXPECT_EQ(file.explorer.sweep.stall_goals, def.explorer.sweep.stall_goals);
  EXPECT_EQ(file.explorer.sweep.stall_min_gain, def.explorer.sweep.stall_min_gain);
  EXPECT_EQ(file.vehicle.lookahead, def.vehicle.lookahead);
  EXPECT_EQ(file.lidar.rings, def.lidar.rings);
  EXPECT_EQ(file.lidar.horizontal_resolution_deg, def.lidar.horizontal_resolution_deg);
  EXPECT_EQ(file.vehicle.max_speed, def.vehicle.max_speed);
  EXPECT_EQ(file.vehicle.collision_radius, def.vehicle.collision_radius);
  EXPECT_EQ(file.mission.time_limit, def.mission.time_limit);
  EXPECT_EQ(file.cave.seed, def.cave.seed);
}

TEST(Config, PaperDefaults) {
  const TopexConfig c = defaultConfig();
  EXPECT_EQ(c.explorer.map.detection_range, 15.0);  // ζ_detect
  EXPECT_EQ(c.explorer.coverage.coverage_range, 10.0);  // ζ_coverage
  EXPECT_EQ(c.vehicle.max_speed, 0.75);
  EXPECT_EQ(c.lidar.min_elevation_deg, -15.0);
  EXPECT_EQ(c.lidar.max_elevation_deg, 15.0);
}

TEST(Config, RangesPropagateToEveryModule) {
  const TopexConfig c = parseConfig("ranges: {detection: 20, coverage: 8}", "t");
  EXPECT_EQ(c.explorer.map.detection_range, 20.0);
  EXPECT_EQ(c.explorer.frontier.detection_range, 20.0);
  EXPECT_EQ(c.truth.detection_range, 20.0);
  EXPECT_EQ(c.explorer.coverage.coverage_range, 8.0);
  EXPECT_EQ(c.truth.coverage_range, 8.0);
}

TEST(Config, ValuesOverrideDefaults) {
  const TopexConfig c = parseConfig(
      "global_planner: {sigma: 7.5, gamma: 3}\nvehicle: {collision_radius: 0.3}\n", "t");
  EXPECT_EQ(c.explorer.global.sigma, 7.5);
  EXPECT_EQ(c.explorer.global.gamma, 3.0);
  EXPECT_EQ(c.truth.collision_radius, 0.3);  // follows the vehicle
  const TopexConfig off = parseConfig(
      "explorer: {closing_sweep: false, sweep: {floor_gap_clearance: 1.5}}\n", "t");
  EXPECT_FALSE(off.explorer.closing_sweep);
  EXPECT_EQ(off.explorer.sweep.floor_gap_clearance, 1.5);
  EXPECT_NE(errorOf("explorer: {sweep: {floor_gap_clearance: -1}}").find("explorer.sweep.floor_gap_clearance"),
            std::string::npos);
}

TEST(Config, BadValuesNameTheKeyAndTheReason) {
  EXPECT_NE(errorOf("map: {resolution: -1}").find("map.resolution"), std::string::npos);
  EXPECT_NE(errorOf("map: {resolution: -1}").find("must be in"), std::string::npos);
  EXPECT_NE(errorOf("map: {resolution: fast}").find("expected a number"), std::string::npos);
  EXPECT_NE(errorOf("coverage: {num_rays: 10.5}").find("must be an integer"), std::string::npos);
  EXPECT_NE(errorOf("graph: {astar: {stepp: 1}}").find("graph.astar.stepp: unknown key"),
            std::string::npos);
  EXPECT_NE(errorOf("mapp: {}").find("mapp: unknown key"), std::string::npos);
  EXPECT_NE(errorOf("ranges: {detection: 5, coverage: 10}").find("ranges.coverage"),
            std::string::npos);
  EXPECT_NE(errorOf("map: [1, 2]").find("must be a mapping"), std::string::npos);
  EXPECT_NE(errorOf("map: {resolution: 0.2").find("test.yaml"), std::string::npos);
  EXPECT_EQ(errorOf("map: {resolution: 0.3}"), "");
  // Found by fuzzing: a complex key used to escape as a bare YAML exception (an abort).
  EXPECT_NE(errorOf("map:\n  ? [x]\n  : 1\n").find("map: line 2: keys must be plain names"),
            std::string::npos);
  EXPECT_NE(errorOf("? [x]\n: 1\n").find("keys must be plain names"), std::string::npos);
}

TEST(Config, MissingFileIsAnError) {
  try {
    loadConfig("/nonexistent/topex.yaml");
    FAIL() << "no error";
  } catch (const ConfigError& e) {
    EXPECT_NE(std::string(e.what()).find("/nonexistent/topex.yaml"), std::string::npos);
  }
}

TEST(Config, TheDaemonSectionIsLeftToTheDaemon) {
  // topexd reads `daemon:` from the same file; the core loader must neither reject nor read it,
  // while a typo beside it is still caught.
  const TopexConfig c = parseConfig("daemon: {fc: {setpoint_rate_hz: 20}}\nvehicle: {max_speed: 1.0}\n", "t");
  EXPECT_DOUBLE_EQ(c.vehicle.max_speed, 1.0);
  EXPECT_THROW(parseConfig("daemon: {}\ndaemonn: {}\n", "t"), std::exception);
}

}  // namespace
}  // namespace topex
