# topex: every tunable with its default. Any key may be left out; unknown keys are an error.
# Names follow the paper (Yang, Lee, Keller, Scherer) where it names them.

ranges:
  detection: 15.0          # ζ_detect, m: scans are integrated and frontier points taken this far
  coverage: 10.0           # ζ_coverage, m: space within this is faithfully covered

map:
  resolution: 0.2          # m, octree leaf
  prob_hit: 0.7
  prob_miss: 0.4
  clamp_min: 0.12
  clamp_max: 0.97
  occupancy_threshold: 0.5

coverage:
  num_rays: 500            # n, Fibonacci-sphere ray directions for a coverage polyhedron

frontier:
  downsample_leaf: 0.5     # m, voxel leaf of the down-sampled frontier points
  coverage_margin: 0.3     # m, a point this close to a coverage polyhedron counts as covered
  region_margin: 0.15      # m, a region's point this close to a new coverage polyhedron counts as covered

der:                       # Algorithm 1
  cluster_tolerance: 1.0   # m, Euclidean clustering distance
  min_cluster_size: 4
  merge_search_radius: 15.0  # m, NearbyExistDistinctiveRegions
  point_leaf: 0.5          # m, a region's points after a merge
  visibility_margin: 0.3   # m, segment ends skipped in the line-of-sight test
  min_region_points: 4
  split_around_robot: true # a region whose hull holds the robot is split in two across its longest spread

graph:                     # Algorithm 2
  surrounding_radius: 20.0 # m, SurroundingCoverageNodes
  max_frontier_link: 25.0  # m
  astar:                   # Cylinder-Astar-Path-Planning for N_c–N_f and N_c–N_c links
    step: 0.4              # m, lattice spacing
    radius_factor: 0.5     # cylinder radius r = factor · |goal − start| ...
    min_radius: 1.5        # ... but at least this, m
    robot_radius: 0.5      # m, clearance from occupied cells
    allow_unknown: true
    unknown_penalty: 1.5
    goal_tolerance: 0.6    # m, ε
    max_expansions: 30000  # at 8000 regions round bends went unlinked and were given up
  max_target_pull: 3.0     # m, a DER centroid in an obstacle or unknown space is moved this far at most
  room_first_volume: 50.0  # m³, up to this a region with its centroid in unknown space is aimed beside it first

local_planner:             # Eq. (1)
  min_factor: 0.05         # floor that keeps each normalised factor in (0, 1]

weave:                     # paths through space taller than the ±15° fan covers weave up and down
  half_period: 6.0         # m flown from the weave's lowest point to its highest; 0 turns it off
  min_height: 5.6          # m, floor-to-roof height from which paths weave
  clearance: 0.9           # m, lowest and highest point from floor and roof
  ramp: 2.0                # m of path over which the weave eases off before the goal
  step: 1.0                # m between the woven path's waypoints

global_planner:            # Eq. (2), Algorithm 3
  sigma: 12.0              # σ, m
  gamma: 1.5               # γ, uncertainty penalty

explorer:
  planning_period: 0.5     # s, Algorithms 1–3 run at this rate
  coverage_spacing: 2.0    # m, a new coverage polyhedron after moving this far
  goal_reached_distance: 1.5  # m
  goal_continuation_radius: 6.0  # m, a covered goal's successor this close is followed on
  region_moved_distance: 2.0     # m, a region reached uncovered that moved this far since chosen is chosen afresh, not given up
  coast_to_covered_goal: true  # true: with no successor, fly on to the covered goal's place first
  detour_radius: 12.0      # m, a region this close to a global route is explored on the way (0: off)
  start_free_radius: 1.0   # m, assumed free round the first pose
  max_goal_failures: 5     # planning failures before a region is given up
  track_spacing: 0.5       # m, spacing of the flown track kept for edges between nodes
  path_astar:              # A* from the robot to its goal
    step: 0.4
    radius_factor: 0.5
    min_radius: 1.5
    robot_radius: 0.6      # m, clearance; more than the vehicle's 0.4 for the controller's corner cutting
    allow_unknown: true
    unknown_penalty: 1.5
    unknown_max_slope_deg: 15.0  # deg, steeper moves close ahead need known space round the body
    body_radius: 0.45      # m
    body_range: 3.0        # m
    goal_tolerance: 0.6
    max_expansions: 30000
  path_check_radius: 0.4   # m, clearance the remaining path must keep as the map grows
  path_repair_range: 4.0   # m, the stretch ahead re-planned when it comes too close to a wall (0: off)
  path_repair_radius: 0.5  # m, "too close" for that stretch
  path_reversal_clearance: 0.8  # m, the same for a turn sharper than 90° on it
  closing_sweep: true      # with no frontier node left, fly the map's own frontier before calling it complete
  sweep:                   # that nearest-frontier sweep
    floor_gap_clearance: 2.0  # m, a cell with unknown only above or below counts with nothing occupied this close
    wall_clearance: 0.4    # m, a cell this close to a wall is a gap between the LiDAR's rings
    min_cluster_cells: 10  # frontier clusters smaller than this (0.4 m lattice cells) are noise
    stall_goals: 3         # the sweep ends after this many goals in a row that each added under stall_min_gain (0: never)
    stall_min_gain: 10.0   # m³

lidar:                     # the paper's VLP-16-like sensor
  rings: 16
  min_elevation_deg: -15.0
  max_elevation_deg: 15.0
  horizontal_resolution_deg: 1.0
  max_range: 50.0          # m
  rate_hz: 10.0

vehicle:                   # the paper's vehicle
  max_speed: 0.75          # m/s
  max_accel: 1.0           # m/s²
  max_yaw_rate: 1.0        # rad/s
  collision_radius: 0.4    # m
  lookahead: 0.5           # m, carrot distance of the position controller at full speed

mission:
  time_limit: 900.0        # s, 15 simulated minutes
  vehicle_dt: 0.02         # s
  stall_timeout: 120.0     # s without new explored volume ends the run
  stop_at_coverage: 1.01   # > 1: never stop early
  plateau_window: 0.0      # s, end once the last window gained < plateau_gain of the reachable volume (0: never)
  plateau_gain: 0.01       # `topex bench explore` uses a 180 s window unless --plateau says otherwise
  plateau_crossings: 0.0   # the window is at least this many reachable-box diagonals at max speed

cave:
  seed: 11
  resolution: 0.2          # m, ground-truth cell edge
  size_xy: 100.0           # m, square footprint of the grid
  height: 30.0             # m
  total_length: 300.0      # m, centre-line length of all tunnels
  min_radius: 1.6          # m, tunnel horizontal semi-axis
  max_radius: 3.0
  min_half_height: 1.3     # m, tunnel vertical semi-axis
  max_half_height: 2.4
  max_slope_deg: 10.0
  chambers: 4
  chamber_max_radius: 6.0
  chamber_max_half_height: 2.4
  loops: 2
