#include "topex/config/config.hpp"
#include "topex/config/yaml_section.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <fstream>
#include <functional>
#include <set>
#include <sstream>

namespace topex {

namespace {

// The core loader's sections check for unknown keys when they go out of scope, so that each
// block below reads as the list of its keys.
class Section : public YamlSection<ConfigError> {
 public:
  using Base = YamlSection<ConfigError>;
  Section(const YAML::Node& node, std::string path, const std::string& origin)
      : Base(node, std::move(path), origin) {}
  explicit Section(Base base) : Base(std::move(base)) {}
  Section(const Section&) = delete;
  Section& operator=(const Section&) = delete;
  ~Section() noexcept(false) {
    if (std::uncaught_exceptions() == 0) finish();
  }
  Section sub(const std::string& key) { return Section(Base::sub(key)); }
};

constexpr double kBig = 1e6;

void readAstar(Section s, CylinderAstarParams& a) {
  s.real("step", a.step, 0.05, 5.0);
  s.real("radius_factor", a.radius_factor, 0.0, 10.0);
  s.real("min_radius", a.min_radius, 0.0, 100.0);
  s.real("robot_radius", a.robot_radius, 0.0, 5.0);
  s.boolean("allow_unknown", a.allow_unknown);
  s.real("unknown_penalty", a.unknown_penalty, 1.0, 100.0);
  s.real("unknown_max_slope_deg", a.unknown_max_slope_deg, 0.0, 90.0);
  s.real("body_radius", a.body_radius, 0.0, 5.0);
  s.real("body_range", a.body_range, 0.0, 100.0);
  s.real("goal_tolerance", a.goal_tolerance, 0.0, 10.0);
  s.integer("max_expansions", a.max_expansions, 1, 10000000);
}

void readAll(Section root, TopexConfig& c) {
  root.ignore("daemon");  // topexd's own section, read and checked by the daemon's loader
  // One place for the two sensor ranges of the paper; every module that uses them follows.
  double detection = c.explorer.map.detection_range;
  double coverage = c.explorer.coverage.coverage_range;
  {
    Section s = root.sub("ranges");
    s.real("detection", detection, 0.5, 200.0);  // ζ_detect
    s.real("coverage", coverage, 0.5, 200.0);    // ζ_coverage
  }
  if (coverage > detection) root.fail("ranges.coverage", "must not exceed ranges.detection");
  c.explorer.map.detection_range = detection;
  c.explorer.frontier.detection_range = detection;
  c.truth.detection_range = detection;
  c.explorer.coverage.coverage_range = coverage;
  c.truth.coverage_range = coverage;

  {
    Section s = root.sub("map");
    MapParams& m = c.explorer.map;
    s.real("resolution", m.resolution, 0.01, 5.0);
    s.real("prob_hit", m.prob_hit, 0.5, 1.0);
    s.real("prob_miss", m.prob_miss, 0.0, 0.5);
    s.real("clamp_min", m.clamp_min, 0.0, 1.0);
    s.real("clamp_max", m.clamp_max, 0.0, 1.0);
    s.real("occupancy_threshold", m.occupancy_threshold, 0.0, 1.0);
  }
  {
    Section s = root.sub("coverage");
    s.integer("num_rays", c.explorer.coverage.num_rays, 8, 100000);
  }
  {
    Section s = root.sub("weave");
    FanWeaveParams& w = c.explorer.weave;
    s.real("half_period", w.half_period, 0.0, 1000.0);
    s.real("min_height", w.min_height, 0.0, 1000.0);
    s.real("clearance", w.clearance, 0.0, 100.0);
    s.real("ramp", w.ramp, 0.0, 1000.0);
    s.real("step", w.step, 0.1, 100.0);
  }
  {
    Section s = root.sub("frontier");
    s.real("downsample_leaf", c.explorer.frontier.downsample_leaf, 0.01, 10.0);
    s.real("coverage_margin", c.explorer.frontier.coverage_margin, 0.0, 10.0);
    s.real("region_margin", c.explorer.frontier.region_margin, 0.0, 10.0);
  }
  {
    Section s = root.sub("der");
    DerParams& d = c.explorer.der;
    s.real("cluster_tolerance", d.cluster_tolerance, 0.01, 50.0);
    s.integer("min_cluster_size", d.min_cluster_size, 1, 1000000);
    s.real("merge_search_radius", d.merge_search_radius, 0.0, kBig);
    s.real("point_leaf", d.point_leaf, 0.01, 10.0);
    s.real("visibility_margin", d.visibility_margin, 0.0, 10.0);
    s.integer("min_region_points", d.min_region_points, 4, 1000000);
    s.boolean("split_around_robot", d.split_around_robot);
  }
  {
    Section s = root.sub("graph");
    s.real("surrounding_radius", c.explorer.graph.surrounding_radius, 0.0, kBig);
    s.real("max_frontier_link", c.explorer.graph.max_frontier_link, 0.0, kBig);
    s.real("max_target_pull", c.explorer.graph.max_target_pull, 0.0, 100.0);
    s.real("room_first_volume", c.explorer.graph.room_first_volume, 0.0, kBig);
    readAstar(s.sub("astar"), c.explorer.graph.astar);
  }
  {
    Section s = root.sub("local_planner");
    s.real("min_factor", c.explorer.local.min_factor, 1e-6, 1.0);
  }
  {
    Section s = root.sub("global_planner");
    s.real("sigma", c.explorer.global.sigma, 0.0, kBig);  // σ
    s.real("gamma", c.explorer.global.gamma, 1.0, kBig);  // γ
    readAstar(s.sub("astar"), c.explorer.global.astar);
  }
  {
    Section s = root.sub("explorer");
    ExplorerParams& e = c.explorer;
    s.real("planning_period", e.planning_period, 0.01, 60.0);
    s.real("coverage_spacing", e.coverage_spacing, 0.1, 100.0);
    s.real("goal_reached_distance", e.goal_reached_distance, 0.1, 100.0);
    s.real("goal_continuation_radius", e.goal_continuation_radius, 0.0, 100.0);
    s.real("region_moved_distance", e.region_moved_distance, 0.0, 100.0);
    s.boolean("coast_to_covered_goal", e.coast_to_covered_goal);
    s.real("detour_radius", e.detour_radius, 0.0, 100.0);
    s.integer("max_goal_failures", e.max_goal_failures, 1, 1000);
    s.real("start_free_radius", e.start_free_radius, 0.0, 10.0);
    s.real("path_check_radius", e.path_check_radius, 0.0, 5.0);
    s.real("path_repair_range", e.path_repair_range, 0.0, 100.0);
    s.real("path_repair_radius", e.path_repair_radius, 0.0, 5.0);
    s.real("path_reversal_clearance", e.path_reversal_clearance, 0.0, 5.0);
    s.real("track_spacing", e.track_spacing, 0.05, 10.0);
    readAstar(s.sub("path_astar"), e.path);
    s.boolean("closing_sweep", e.closing_sweep);
    Section w = s.sub("sweep");
    w.real("floor_gap_clearance", e.sweep.floor_gap_clearance, 0.0, 10.0);
    w.real("wall_clearance", e.sweep.wall_clearance, 0.0, 10.0);
    w.integer("min_cluster_cells", e.sweep.min_cluster_cells, 1, 1000000);
    w.integer("stall_goals", e.sweep.stall_goals, 0, 1000000);
    w.real("stall_min_gain", e.sweep.stall_min_gain, 0.0, 1e9);
  }
  {
    Section s = root.sub("lidar");
    LidarParams& l = c.lidar;
    s.integer("rings", l.rings, 1, 256);
    s.real("min_elevation_deg", l.min_elevation_deg, -90.0, 90.0);
    s.real("max_elevation_deg", l.max_elevation_deg, -90.0, 90.0);
    s.real("horizontal_resolution_deg", l.horizontal_resolution_deg, 0.05, 45.0);
    s.real("max_range", l.max_range, 0.5, 500.0);
    s.real("rate_hz", l.rate_hz, 0.1, 100.0);
    if (l.min_elevation_deg > l.max_elevation_deg) {
      s.fail("lidar.min_elevation_deg", "must not exceed lidar.max_elevation_deg");
    }
  }
  {
    Section s = root.sub("vehicle");
    VehicleParams& v = c.vehicle;
    s.real("max_speed", v.max_speed, 0.01, 50.0);
    s.real("max_accel", v.max_accel, 0.01, 100.0);
    s.real("max_yaw_rate", v.max_yaw_rate, 0.01, 100.0);
    s.real("collision_radius", v.collision_radius, 0.0, 10.0);
    s.real("lookahead", v.lookahead, 0.05, 50.0);
  }
  c.truth.collision_radius = c.vehicle.collision_radius;
  {
    Section s = root.sub("mission");
    MissionParams& m = c.mission;
    s.real("time_limit", m.time_limit, 1.0, 1e7);
    s.real("vehicle_dt", m.vehicle_dt, 0.001, 1.0);
    s.real("stall_timeout", m.stall_timeout, 1.0, 1e7);
    s.real("stop_at_coverage", m.stop_at_coverage, 0.0, 2.0);
    s.real("plateau_window", m.plateau_window, 0.0, 1e7);
    s.real("plateau_gain", m.plateau_gain, 0.0, 1.0);
    s.real("plateau_crossings", m.plateau_crossings, 0.0, 100.0);
  }
  {
    Section s = root.sub("cave");
    CaveParams& k = c.cave;
    s.unsigned64("seed", k.seed);
    s.real("resolution", k.resolution, 0.05, 2.0);
    s.real("size_xy", k.size_xy, 10.0, 2000.0);
    s.real("height", k.height, 5.0, 500.0);
    s.real("total_length", k.total_length, 10.0, 10000.0);
    s.real("min_radius", k.min_radius, 0.5, 50.0);
    s.real("max_radius", k.max_radius, 0.5, 50.0);
    s.real("min_half_height", k.min_half_height, 0.5, 50.0);
    s.real("max_half_height", k.max_half_height, 0.5, 50.0);
    s.real("max_slope_deg", k.max_slope_deg, 0.0, 80.0);
    s.integer("chambers", k.chambers, 0, 100);
    s.real("chamber_max_radius", k.chamber_max_radius, 0.5, 100.0);
    s.real("chamber_max_half_height", k.chamber_max_half_height, 0.5, 100.0);
    s.integer("loops", k.loops, 0, 100);
    if (k.min_radius > k.max_radius) s.fail("cave.min_radius", "must not exceed cave.max_radius");
    if (k.min_half_height > k.max_half_height) {
      s.fail("cave.min_half_height", "must not exceed cave.max_half_height");
    }
  }
}

}  // namespace

TopexConfig defaultConfig() {
  TopexConfig c;
  c.explorer.frontier.detection_range = c.explorer.map.detection_range;
  c.truth.detection_range = c.explorer.map.detection_range;
  c.truth.coverage_range = c.explorer.coverage.coverage_range;
  c.truth.collision_radius = c.vehicle.collision_radius;
  return c;
}

TopexConfig parseConfig(const std::string& yaml_text, const std::string& origin) {
  YAML::Node root;
  try {
    root = YAML::Load(yaml_text);
  } catch (const YAML::Exception& e) {
    throw ConfigError(origin + ": line " + std::to_string(e.mark.line + 1) + ": " + e.msg);
  }
  TopexConfig config = defaultConfig();
  readAll(Section(root, "", origin), config);
  return config;
}

TopexConfig loadConfig(const std::string& path) {
  std::ifstream in(path);
  if (!in) throw ConfigError(path + ": cannot open config file");
  std::stringstream text;
  text << in.rdbuf();
  return parseConfig(text.str(), path);
}

}  // namespace topex
