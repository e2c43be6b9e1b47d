#pragma once
// The daemon's own settings (the `daemon:` section of the YAML config): where the autopilot is,
// how the stage threads run, the deadline budgets and the ring edges. The core's settings stay
// in TopexConfig; loadDaemonFiles reads both from the same file.

#include "topex/config/config.hpp"
#include "topex_rt/overflow_policy.hpp"

#include <cstddef>
#include <stdexcept>
#include <string>
#include <vector>

namespace topex::daemon {

// How one stage thread runs and the service-time budget it is held to.
struct StageSettings {
  double budget_ms = 50.0;  // per message; more is a deadline miss
  int core = -1;            // CPU to pin to; -1 = not pinned
  int fifo_priority = 0;    // SCHED_FIFO 1..99; 0 = normal scheduling
};

// One bounded edge between two threads.
struct RingSettings {
  std::size_t capacity = 4;                                  // messages (rounded up to 2^k)
  rt::OverflowPolicy policy = rt::OverflowPolicy::DropOldest;  // what a full edge does
};

// The MAVLink link to the autopilot. The default ports are PX4 SITL's offboard pair: PX4 sends
// to 14540 (we bind it) and listens on 14580 (we send there).
struct FcSettings {
  std::string bind = "127.0.0.1:14540";  // local HOST:PORT we receive on (port 0: any)
  std::string send = "127.0.0.1:14580";  // HOST:PORT of the autopilot
  int sysid = 1;                         // ours: a companion computer shares its vehicle's id
  int compid = 191;                      // MAV_COMP_ID_ONBOARD_COMPUTER
  int target_sysid = 1;                  // the autopilot
  int target_compid = 1;                 // MAV_COMP_ID_AUTOPILOT1
  double setpoint_rate_hz = 10.0;        // ≥ 2: PX4 leaves offboard below 2 Hz
  double heartbeat_rate_hz = 1.0;
  double heartbeat_timeout_s = 3.0;      // the FC counts as lost this long after its HEARTBEAT
  double setpoint_lookahead = 1.5;       // m, the setpoint leads the vehicle this far along the path
  double poll_interval_ms = 2.0;         // longest sleep of the link thread between polls
  double status_period_s = 5.0;          // at most one deadline-miss STATUSTEXT per period
  double log_period_s = 5.0;             // at most one bad-input log line per period
  // MAVLink 2 signing: the key file (64 hex digits, mode 0600 or 0400); empty = signing off.
  // With a key every frame out is signed and every frame in must be, with the same key.
  std::string signing_key;
  int signing_link_id = 0;        // 0..255, our link id in each signature
  bool accept_unsigned = false;   // with a key: let unsigned frames in too (migration only)
  std::vector<int> gcs_sysids = {255};  // COMMAND_LONG from these systems and the autopilot only
  double pose_timeout_s = 0.5;    // s without a pose (after a first one): hold until poses return
  double max_pose_jump_m = 2.0;   // a pose this far from the last, plus the speed term, is refused
  double max_pose_speed_mps = 10.0;  // the allowance grows this fast with the gap between poses
};

// A network sensor: where its datagrams arrive and how they become scans (docs/scan-protocol.md
// for `scan`; the VLP-16 user manual's data packets for `vlp16`).
struct SensorInputSettings {
  std::string bind;              // local HOST:PORT; empty: 127.0.0.1:2368 (vlp16), :2369 (scan)
  double max_range_m = 100.0;    // vlp16: returns farther than this are dropped (rated range)
  double min_range_m = 0.5;      // returns nearer than this are the airframe, dropped
  int point_stride = 1;          // keep every n-th return of a scan (a 0.2° rotation: 28,800)
  // Mounting of the sensor on the vehicle (sensor frame -> body frame FLU): m and degrees.
  double mount_x = 0.0, mount_y = 0.0, mount_z = 0.0;
  double mount_roll_deg = 0.0, mount_pitch_deg = 0.0, mount_yaw_deg = 0.0;
  double pose_wait_s = 0.1;      // vlp16: s a finished rotation waits for a pose past its end
  double max_pose_gap_s = 0.1;   // vlp16: no interpolation across a longer gap in the FC poses
  double scan_timeout_s = 0.5;   // scan: s from a scan's first chunk to its last
  double poll_interval_ms = 5.0; // longest sleep of the sensor thread between polls
  double log_period_s = 5.0;     // at most one bad-input log line per period
};

struct DaemonConfig {
  // sim: the built-in simulator in real time; vlp16: VLP-16 data packets over UDP, placed with
  // the autopilot's pose; scan: registered world-frame scans over UDP; replay: a recording
  // of either played back to the daemon's own sockets (replay_dir).
  std::string sensor = "sim";
  std::string world = "cave";  // sim: world name or file, as `topex sim --world`
  double duration_s = 0.0;     // s of running before a clean stop; 0 = until SIGINT/SIGTERM
  std::string stats_path;      // stats JSON written at stop; empty = none
  FcSettings fc;
  SensorInputSettings sensor_input;
  // Recording of every inbound datagram (vlp16 / scan sensors) and its replay (sensor "replay").
  std::string record_dir;             // empty: no recording
  double record_max_file_mb = 256.0;  // MiB per file before the next one begins
  int record_max_files = 8;           // files kept; the oldest beyond are deleted
  // The operator's controls (docs/control-socket.md). The daemon explores from the start unless
  // wait_for_start is set; the control socket is served at control_socket (empty: the default
  // path, skipped with a warning when its folder does not exist).
  bool wait_for_start = false;
  double mission_time_budget_s = 0.0;  // 0: none; then home
  int battery_return_percent = 0;      // 0: off; at or below, home
  bool home_when_complete = true;      // exploration complete: fly home
  double home_reached_distance = 1.0;  // m
  std::string control_socket;
  std::string control_group;           // empty: owner only (0600)
  double status_summary_period_s = 10.0;  // one-line STATUSTEXT summary at most this often; 0 off
  std::string replay_dir;             // sensor "replay": the recording to play
  // Checkpoints (docs/checkpoint.md): the explorer's state is written to state_dir every
  // checkpoint_period_s of sensor time and at a clean stop, and a start with the same folder
  // resumes from the last one. Empty: no checkpoints. The folder must exist.
  std::string state_dir;
  double checkpoint_period_s = 5.0;
  double replay_speed = 1.0;          // 1: as recorded; 2: twice as fast
  // "staged": a thread per stage of the method (DESIGN.md); "serial": one planning thread
  // running the whole Explorer per scan, the latency benchmark's baseline.
  std::string pipeline = "staged";
  StageSettings sensor_stage{.budget_ms = 30.0};  // sim: vehicle step + one LiDAR scan
  StageSettings ingest{.budget_ms = 20.0};        // staged: one scan into the occupancy map
  StageSettings polyhedron{.budget_ms = 30.0};    // staged: one coverage polyhedron
  StageSettings der{.budget_ms = 40.0};           // staged: frontier points of a scan, or Alg. 1
  StageSettings graph{.budget_ms = 60.0};         // staged: Alg. 2 for one planning period
  StageSettings planning{.budget_ms = 80.0};      // serial: Explorer::step; staged: goal and path
  StageSettings fc_link{.budget_ms = 2.0};        // receive, poll and send one round
  double end_to_end_budget_ms = 100.0;  // scan sensor stamp -> setpoint handed to the socket
  RingSettings scans{.capacity = 4, .policy = rt::OverflowPolicy::DropOldest};  // sensor -> planning
  RingSettings plans{.capacity = 2, .policy = rt::OverflowPolicy::KeepLatest};  // planning -> link, sim
  // ms; a scan older than this when a newer one waits is shed (skipped) instead of planned on,
  // so an overloaded planner catches up rather than falling behind. 0 = never shed.
  double shed_age_ms = 200.0;
  // Staged degradation: a stage that went over its budget on its last message sheds work on
  // the next one. Ingest keeps every n-th point of a scan; the polyhedron stage casts fewer
  // rays; the DER stage keeps every n-th frontier point of a scan.
  int degrade_point_stride = 2;
  int degrade_rays = 250;
  double report_period_s = 10.0;  // deadline-monitor and stats log lines at most this often
};

// A bad daemon setting; what() names the file, the key and the reason.
class DaemonConfigError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

// Both halves of one config file.
struct DaemonFiles {
  TopexConfig core;
  DaemonConfig daemon;
};

// Parses the `daemon:` mapping of `root_yaml` (absent: defaults). Throws DaemonConfigError.
DaemonConfig parseDaemonConfig(const std::string& yaml_text, const std::string& origin);
// Reads `path`: the core config through the shared loader (without the `daemon` key, which it
// does not know) and the daemon section here. Throws ConfigError or DaemonConfigError.
DaemonFiles loadDaemonFiles(const std::string& path);
// Range checks that also apply to values set from the command line; throws DaemonConfigError
// naming the key (origin prefixes it).
void validate(const DaemonConfig& config, const std::string& origin);

// The sensor's bind address with the default port of its kind filled in.
std::string sensorBind(const DaemonConfig& config);

// "drop_oldest", "keep_latest", "reject".
const char* policyName(rt::OverflowPolicy policy) noexcept;

}  // namespace topex::daemon
