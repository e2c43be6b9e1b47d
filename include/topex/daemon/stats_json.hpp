#pragma once
// The daemon's stats file: latencies against their budgets, ring drops, link traffic, the
// exploration state and what each thread was granted, as one JSON object.

#include "topex/daemon/checkpoint.hpp"
#include "topex/daemon/fc_link_thread.hpp"
#include "topex/daemon/network_sensor.hpp"
#include "topex/daemon/recording.hpp"
#include "topex/daemon/replay_source.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/daemon/sim_sensor.hpp"
#include "topex_rt/deadline_monitor.hpp"

#include <nlohmann/json.hpp>

#include <optional>
#include <string>
#include <vector>

namespace topex::daemon {

// How the run began: from a checkpoint or afresh.
struct ResumeInfo {
  bool resumed = false;
  double known_volume_at_start_m3 = 0.0;  // of the map as loaded
  int graph_nodes_at_start = 0;
  double restore_ms = 0.0;                // the pipeline taking the loaded state in
  ResumeResult load;                      // what the state folder held (load.loaded unused)
};

// Everything the stats file is made of, gathered after the threads stopped.
struct StatsInputs {
  rt::MonitorReport monitor;
  PipelineStats pipeline;
  FcThreadStats fc;
  std::optional<SimStats> sim;
  std::optional<NetworkSensorStats> sensor_input;  // vlp16 / scan
  std::optional<RecorderStats> recorder;
  std::optional<ReplayStats> replay;
  ResumeInfo resume;
  std::string state_dir;                      // empty: no checkpoints
  std::optional<CheckpointStats> checkpoint;  // with a state folder
  std::vector<rt::StageThreadApplied> threads;
  double run_s = 0.0;   // from the threads' start to the stop request
  double stop_ms = 0.0; // from the stop request until every thread was joined
  std::string world;
  std::string sensor;
};

nlohmann::json makeStats(const StatsInputs& in);
// Writes `stats` to `path` through a temporary file renamed into place, so that a reader never
// sees half a file. Throws std::runtime_error naming the path.
void writeStats(const nlohmann::json& stats, const std::string& path);

}  // namespace topex::daemon
