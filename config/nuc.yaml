# topexd on an Intel NUC-class companion computer with 2 cores reserved for topex.
# Core keys (map, explorer, lidar, ...) may be added here as in config/default.yaml; anything
# left out takes its default. Run: build/topexd --config config/nuc.yaml
#
# Core 1 is the planning chain's. Core 0 carries the sensor source, the map's writer and the
# flight-controller link, which is tiny per wake-up but must never wait: it gets the highest
# SCHED_FIFO priority so setpoints keep their cadence when the sensor is busy. The logger and
# the main (stats) thread stay at normal priority and take what is left. Without CAP_SYS_NICE the threads run
# at normal priority and the daemon says so once (stats JSON: threads.*.fifo_error).

daemon:
  sensor: sim              # sim (the built-in simulator in real time) | vlp16 | scan | replay
  world: cave              # sim: world name or file
  duration: 0              # s; 0 = until SIGINT/SIGTERM
  stats: ""                # stats JSON written at stop; "" = none
  fc:
    bind: 127.0.0.1:14540  # we receive here (PX4 SITL's offboard API sends to 14540)
    send: 127.0.0.1:14580  # the autopilot (PX4 SITL listens on 14580)
    sysid: 1
    compid: 191            # MAV_COMP_ID_ONBOARD_COMPUTER
    target_sysid: 1
    target_compid: 1
    setpoint_rate_hz: 20   # ≥ 2 Hz for PX4 offboard; 20 Hz keeps the wait for the next setpoint short
    heartbeat_rate_hz: 1
    heartbeat_timeout_s: 3
    setpoint_lookahead: 1.5  # m along the path ahead of the vehicle
    poll_interval_ms: 2
    status_period_s: 5     # deadline-miss STATUSTEXT at most this often
    log_period_s: 5
    gcs_sysids: [255]      # COMMAND_LONG only from these systems and the autopilot
    pose_timeout_s: 0.5    # no pose this long (after a first one): hold at the last good pose
    max_pose_jump_m: 2     # a pose farther than this + max_pose_speed_mps x gap from the last is refused
    max_pose_speed_mps: 10
    # MAVLink 2 signing, off without a key. The key file holds 64 hex digits and must be mode 0600
    # or 0400 (openssl rand -hex 32 > mavlink.key; chmod 600 mavlink.key); the autopilot and the
    # ground station need the same key.
    # signing_key: /etc/topex/mavlink.key
    # signing_link_id: 0
    # accept_unsigned: false  # true lets unsigned frames in too: only while moving a fleet to signing
  sensor_input:            # vlp16 / scan: the sensor on the network
    bind: ""               # "" = 127.0.0.1:2368 (vlp16) or 127.0.0.1:2369 (scan); 0.0.0.0:2368 for a real VLP-16
    max_range_m: 100       # returns farther are dropped (the VLP-16's rated range)
    min_range_m: 0.5       # returns nearer are the airframe
    point_stride: 1        # keep every n-th return (a 0.2° rotation is 28,800)
    mount_x: 0             # m, sensor origin in the body frame (FLU)
    mount_y: 0
    mount_z: 0
    mount_roll_deg: 0      # sensor frame -> body frame
    mount_pitch_deg: 0
    mount_yaw_deg: 0
    pose_wait_s: 0.1       # a finished rotation waits this long for a pose past its end
    max_pose_gap_s: 0.1    # no interpolation across a longer gap between autopilot poses
    scan_timeout_s: 0.5    # scan: a scan's chunks must arrive within this
  record_dir: ""           # "" = no recording; else every inbound datagram (docs/recording.md)
  record_max_file_mb: 256
  record_max_files: 8
  replay_dir: ""           # sensor replay: the recording to play
  replay_speed: 1
  # Checkpoint and resume (docs/checkpoint.md): the map and graph written to state_dir (an
  # existing folder) every checkpoint_period_s and at stop; a start on it resumes.
  state_dir: ""            # "" = no checkpoints, e.g. /var/lib/topexd
  checkpoint_period_s: 5   # s of sensor time between checkpoints
  # The operator's controls (docs/control-socket.md).
  wait_for_start: false    # true: hold until topex ctl start / MAV_CMD_MISSION_START
  mission_time_budget_s: 0 # 0 = none; then home
  battery_return_percent: 0  # 0 = off; at or below (SYS_STATUS), home
  home_when_complete: true
  home_reached_distance: 1 # m
  control_socket: ""       # "" = $XDG_RUNTIME_DIR/topexd.sock, else /run/topexd/control.sock
  control_group: ""        # "" = the daemon's user only (0600); a group gets 0660
  status_summary_period_s: 10
  end_to_end_budget_ms: 100  # scan sensor stamp -> setpoint on the wire
  pipeline: staged         # staged: a thread per stage (DESIGN.md); serial: one planning thread
  stages:
    # Core 0: what must never wait (the link), what feeds everything (sensor, ingest).
    # Core 1: the period's chain. The planner outranks the graph stage, so a long Alg. 2 link
    # search never delays the per-scan path trim that keeps the setpoint fresh.
    sensor:     {budget_ms: 30, core: 0, fifo_priority: 60}
    ingest:     {budget_ms: 20, core: 0, fifo_priority: 55}
    polyhedron: {budget_ms: 30, core: 1, fifo_priority: 40}
    der:        {budget_ms: 40, core: 1, fifo_priority: 40}
    graph:      {budget_ms: 60, core: 1, fifo_priority: 35}
    planning:   {budget_ms: 80, core: 1, fifo_priority: 50}  # serial: the whole Explorer step
    fc_link:    {budget_ms: 2,  core: 0, fifo_priority: 70}
  rings:
    scans: {capacity: 4, policy: drop_oldest}  # sensor -> planning
    plans: {capacity: 2, policy: keep_latest}  # planning -> fc link and sim
  shed_age_ms: 200         # a scan this old is skipped when a newer one waits
  degrade_point_stride: 2  # a stage over budget keeps every 2nd point of its next scan
  degrade_rays: 250        # the polyhedron stage over budget casts 250 rays, not 500, next time
  report_period_s: 10
