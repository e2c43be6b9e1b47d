// topexd: the exploration planner daemon (DESIGN.md, "The real-time pipeline").

#include "topex/daemon/daemon.hpp"

#include <CLI/CLI.hpp>

int main(int argc, char** argv) {
  topex::daemon::DaemonOptions o;
  CLI::App app{
      "topexd: real-time 3D exploration planner daemon. Takes scans from the sensor source, plans\n"
      "with the topological explorer and streams MAVLink setpoints to the autopilot over UDP.\n"
      "Stops cleanly on SIGINT/SIGTERM or after --duration and writes --stats."};
  app.add_option("--config", o.config, "YAML config file (core keys and a daemon: section)")
      ->check(CLI::ExistingFile);
  app.add_option("--sensor", o.sensor,
                 "Sensor source: sim (the built-in simulator, in real time), vlp16 (VLP-16 data "
                 "packets over UDP, placed with the autopilot's pose) or scan (registered scans "
                 "over UDP, docs/scan-protocol.md) or replay (a recording, --replay)");
  app.add_option("--sensor-bind", o.sensor_bind,
                 "vlp16/scan: local HOST:PORT the sensor's datagrams arrive on (default "
                 "127.0.0.1:2368 for vlp16, 127.0.0.1:2369 for scan)");
  app.add_option("--record", o.record,
                 "vlp16/scan: keep every inbound datagram (sensor and autopilot) with its arrival "
                 "time in this folder, in rotated files");
  app.add_option("--control-socket", o.control_socket,
                 "Path of the local control socket for `topex ctl` (default "
                 "$XDG_RUNTIME_DIR/topexd.sock, else /run/topexd/control.sock)");
  app.add_flag("--wait-for-start", o.wait_for_start,
               "Hold position until a start command (topex ctl start, or MAV_CMD_MISSION_START)");
  app.add_option("--replay", o.replay, "With --sensor replay: the recording folder to play back");
  app.add_option("--replay-speed", o.replay_speed,
                 "Replay pace: 1 as recorded (default), 2 twice as fast")
      ->check(CLI::PositiveNumber);
  app.add_option("--pipeline", o.pipeline,
                 "staged (a thread per stage, the default) or serial (one planning thread)");
  app.add_option("--world", o.world, "sim: world name (cave, mine, tunnel, a config/worlds name) or a world file");
  app.add_option("--fc-send", o.fc_send, "Autopilot's HOST:PORT (default 127.0.0.1:14580)");
  app.add_option("--fc-bind", o.fc_bind, "Local HOST:PORT to receive on (default 127.0.0.1:14540; port 0: any)");
  app.add_option("--duration", o.duration_s, "Seconds to run before a clean stop (default: until a signal)")
      ->check(CLI::NonNegativeNumber);
  app.add_option("--stats", o.stats, "Write the stats JSON here at stop");
  app.add_option("--state-dir", o.state_dir,
                 "Checkpoint the map and graph to this (existing) folder every "
                 "daemon.checkpoint_period_s (default 5 s) and at stop; a start with the same "
                 "folder resumes from the last checkpoint (docs/checkpoint.md)");
  try {
    app.parse(argc, argv);
  } catch (const CLI::ParseError& e) {
    // --help exits 0; every other parse error 2, the config-error code.
    return app.exit(e) == 0 ? 0 : 2;
  }
  return topex::daemon::runDaemon(o);
}
