#pragma once
// topexd from its options to its exit code: load and check the config, build the world, the
// pipeline, the sensor and the link, run until SIGINT/SIGTERM or the duration, stop every
// thread and write the stats.

#include <optional>
#include <string>

namespace topex::daemon {

// The command line; every set field overrides the config file.
struct DaemonOptions {
  std::string config;  // YAML file; empty = built-in defaults
  std::optional<std::string> sensor;
  std::optional<std::string> sensor_bind;
  std::optional<std::string> record;         // folder
  std::optional<std::string> replay;         // folder
  std::optional<double> replay_speed;
  std::optional<std::string> control_socket;
  bool wait_for_start = false;
  std::optional<std::string> pipeline;  // staged | serial
  std::optional<std::string> world;
  std::optional<std::string> fc_send;
  std::optional<std::string> fc_bind;
  std::optional<double> duration_s;
  std::optional<std::string> stats;
  std::optional<std::string> state_dir;  // folder of the checkpoints
};

// 0 after a clean stop, 2 for a bad config, option, world, address or state folder (nothing
// started), 1 when the stats cannot be written.
int runDaemon(const DaemonOptions& options);

}  // namespace topex::daemon
