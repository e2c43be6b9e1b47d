#pragma once
// The topological explorer's parameters, one struct per stage of the method, with the paper's
// names and defaults.

#include "topex/frontier/der_set.hpp"
#include "topex/frontier/frontier_points.hpp"
#include "topex/graph/cylinder_astar.hpp"
#include "topex/graph/topological_map_builder.hpp"
#include "topex/mapping/coverage_polyhedron.hpp"
#include "topex/mapping/map_params.hpp"
#include "topex/planning/fan_weave.hpp"
#include "topex/planning/global_planner.hpp"
#include "topex/planning/local_planner.hpp"
#include "topex/planning/nearest_frontier.hpp"

namespace topex {

struct ExplorerParams {
  MapParams map;
  CoverageParams coverage;
  FrontierParams frontier;
  DerParams der;
  GraphParams graph;
  LocalPlannerParams local;
  GlobalPlannerParams global;
  FanWeaveParams weave;
  // A* from the robot to the chosen goal: extra clearance absorbs the controller's corner
  // cutting, and climbs or descents close ahead need known space round the body.
  CylinderAstarParams path{.robot_radius = 0.6, .body_radius = 0.45};
  double start_free_radius = 1.0;  // m, assumed free round the first pose (the vehicle is there)
  double planning_period = 0.5;      // s, Algorithms 1–3 run at this rate; scans between only map
  double coverage_spacing = 2.0;     // m, a new coverage polyhedron once the robot moved this far
  double goal_reached_distance = 1.5;  // m, a goal this close counts as reached
  double goal_continuation_radius = 6.0;  // m, a covered goal's successor within this is followed
  // m, a goal reached with its region not covered gives the region up, unless the region's
  // centroid moved this far since it was chosen (it grew on as the robot flew): then it is
  // chosen afresh, with a viewpoint for what it is now
  double region_moved_distance = 2.0;
  // A goal whose region the coverage took before the robot got there, with no successor yet:
  // the robot flies on to where the goal was (mode "coast") and chooses again there, or as soon
  // as a region appears near it, instead of turning round at once (false: choose at once, as
  // Eq. (1) alone would).
  bool coast_to_covered_goal = true;
  // m, on the way to a global goal a region whose viewpoint is this close (and nearer than the
  // goal) is explored first; 0 turns it off (the paper's Eq. (2) alone)
  double detour_radius = 12.0;
  int max_goal_failures = 5;         // planning failures before a region is given up
  // m, clearance the remaining path must keep as the map grows. Smaller than the planning
  // clearance: the check is there to catch what was seen since (a wall across the path), and
  // the map's conservative sphere test would otherwise fail paths the planner just made.
  double path_check_radius = 0.4;
  // The stretch of the remaining path within path_repair_range ahead keeps path_repair_radius
  // from walls: one closer, seen since the path was planned (often an edge's path, made while
  // the wall was unknown), is re-planned round it, since the check's 0.4 m leaves a robot that
  // swings wide in a turn no room (tunnel seed 13 grazed a corner so). 0 turns it off.
  double path_repair_range = 4.0;   // m
  double path_repair_radius = 0.5;  // m, between path_check_radius and path.robot_radius
  // m, the same for a turn sharper than 90° on that stretch, which the robot swings wide of
  // (tunnel seed 13 grazed the wall beyond such a turn at 0.67 m)
  double path_reversal_clearance = 0.8;
  double track_spacing = 0.5;  // m, spacing of the flown track kept for edges between nodes
  // When no frontier node is left, the map's own frontier (free space beside unknown space) is
  // explored nearest first (NearestFrontier on the explorer's map) before the explorer reports
  // complete. The method's frontier is made of scan points, so space the ±15° LiDAR never
  // swept has none: the roof of a chamber taller than the band reaches from where the robot
  // flew (the SubT vertical shaft's, 14 % of its volume, was left so). false: complete at once.
  bool closing_sweep = true;
  // The sweep takes the map's frontier the method had no reason to leave: the unseen patches
  // between the LiDAR's rings on a floor or roof the method covered are frontier cells with
  // unknown space only below or above them, and the sweep would chase them one by one (a
  // 24 m room's floor and ceiling kept it busy until the run stalled). Such a cell counts only
  // with nothing occupied within floor_gap_clearance: open air under a roof never seen. And
  // the sweep ends after three goals in a row that added under 10 m³ each to the map (the gaps
  // on the tunnels' walls). A rule by time instead (30 s under 20 m³, gbplanner's stall rule)
  // ended the vertical shaft's sweep on its flight to the vault.
  NearestFrontierParams sweep{.floor_gap_clearance = 2.0, .stall_goals = 3};
};

}  // namespace topex
