#include "topex/daemon/daemon.hpp"

#include "topex/daemon/checkpoint.hpp"
#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/fc_link_thread.hpp"
#include "topex/daemon/network_sensor.hpp"
#include "topex/daemon/operator_loop.hpp"
#include "topex/daemon/recording.hpp"
#include "topex/daemon/replay_source.hpp"
#include "topex/daemon/serial_pipeline.hpp"
#include "topex/daemon/sim_sensor.hpp"
#include "topex/daemon/staged_pipeline.hpp"
#include "topex/daemon/stats_json.hpp"
#include "topex/fc/endpoint.hpp"
#include "topex/fc/udp_socket.hpp"
#include "topex_rt/async_logger.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "world_catalog.hpp"

#include <fmt/core.h>
#include <spdlog/sinks/stdout_sinks.h>

#include <pthread.h>
#include <signal.h>

#include <cerrno>
#include <chrono>
#include <ctime>
#include <filesystem>
#include <memory>

namespace topex::daemon {

namespace {

using std::chrono::duration;
using std::chrono::duration_cast;

rt::Duration fromMs(double ms) {
  return duration_cast<rt::Duration>(duration<double, std::milli>(ms));
}

// SIGINT and SIGTERM are taken synchronously by the main thread (sigtimedwait), never by a
// handler: blocking them before any thread starts makes every thread inherit the mask, and
// the previous mask comes back when the run ends.
class SignalGate {
 public:
  SignalGate() {
    sigemptyset(&set_);
    sigaddset(&set_, SIGINT);
    sigaddset(&set_, SIGTERM);
    pthread_sigmask(SIG_BLOCK, &set_, &previous_);
  }
  ~SignalGate() { pthread_sigmask(SIG_SETMASK, &previous_, nullptr); }
  SignalGate(const SignalGate&) = delete;
  SignalGate& operator=(const SignalGate&) = delete;

  // The signal that arrived within `timeout`, or 0.
  int wait(std::chrono::milliseconds timeout) {
    timespec ts{static_cast<time_t>(timeout.count() / 1000),
                static_cast<long>((timeout.count() % 1000) * 1000000)};
    const int s = sigtimedwait(&set_, nullptr, &ts);
    return s > 0 ? s : 0;
  }

 private:
  sigset_t set_;
  sigset_t previous_;
};

struct Loaded {
  TopexConfig core;
  DaemonConfig daemon;
};

std::optional<Loaded> load(const DaemonOptions& o) {
  const std::string origin = o.config.empty() ? "command line" : o.config;
  try {
    Loaded l;
    if (o.config.empty()) {
      l.core = defaultConfig();
    } else {
      DaemonFiles files = loadDaemonFiles(o.config);
      l.core = files.core;
      l.daemon = files.daemon;
    }
    if (o.sensor) l.daemon.sensor = *o.sensor;
    if (o.pipeline) l.daemon.pipeline = *o.pipeline;
    if (o.world) l.daemon.world = *o.world;
    if (o.fc_send) l.daemon.fc.send = *o.fc_send;
    if (o.fc_bind) l.daemon.fc.bind = *o.fc_bind;
    if (o.duration_s) l.daemon.duration_s = *o.duration_s;
    if (o.stats) l.daemon.stats_path = *o.stats;
    if (o.sensor_bind) l.daemon.sensor_input.bind = *o.sensor_bind;
    if (o.record) l.daemon.record_dir = *o.record;
    if (o.replay) l.daemon.replay_dir = *o.replay;
    if (o.replay_speed) l.daemon.replay_speed = *o.replay_speed;
    if (o.control_socket) l.daemon.control_socket = *o.control_socket;
    if (o.wait_for_start) l.daemon.wait_for_start = true;
    if (o.state_dir) l.daemon.state_dir = *o.state_dir;
    validate(l.daemon, o.config.empty() ? "command line" : origin + " with the command line");
    return l;
  } catch (const std::exception& e) {
    fmt::print(stderr, "topexd: {}\n", e.what());
    return std::nullopt;
  }
}

rt::DeadlineMonitorConfig monitorConfig(const DaemonConfig& c) {
  rt::DeadlineMonitorConfig m;
  if (c.pipeline == "serial") {
    m.stages = {{"sensor", fromMs(c.sensor_stage.budget_ms)},
                {"planning", fromMs(c.planning.budget_ms)},
                {"fc_link", fromMs(c.fc_link.budget_ms)}};
  } else {
    m.stages = {{"sensor", fromMs(c.sensor_stage.budget_ms)},
                {"ingest", fromMs(c.ingest.budget_ms)},
                {"polyhedron", fromMs(c.polyhedron.budget_ms)},
                {"der", fromMs(c.der.budget_ms)},
                {"graph", fromMs(c.graph.budget_ms)},
                {"planning", fromMs(c.planning.budget_ms)},
                {"fc_link", fromMs(c.fc_link.budget_ms)}};
  }
  m.end_to_end_budget = fromMs(c.end_to_end_budget_ms);
  m.report_period = fromMs(c.report_period_s * 1000.0);
  return m;
}

// The sensor's part of the progress line: ground truth for the simulator, traffic otherwise.
std::string sensorProgress(const SimSensor* sim, const NetworkSensor* net) {
  if (sim != nullptr) return fmt::format("coverage {:.1f} %", 100.0 * sim->stats().coverage);
  const NetworkSensorStats n = net->stats();
  return fmt::format("sensor datagrams {} rejected {} scans {} poses {}", n.datagrams, n.rejected,
                     n.scans, n.poses);
}

void logProgress(spdlog::logger& log, const rt::DeadlineMonitor& monitor,
                 const Pipeline& pipeline, const std::string& sensor, const FcLinkThread& link) {
  const rt::MonitorReport m = monitor.snapshot();
  const PipelineStats p = pipeline.stats();
  const FcThreadStats f = link.stats();
  std::uint64_t drops = 0;
  for (const RingStats& r : p.rings) drops += r.drops;
  log.info("{}: scans {} planned {} shed {} dropped {}; end-to-end p50 {:.1f} ms p99 {:.1f} ms, "
           "{} misses; graph {} nodes; {}; setpoints {} datagrams in {} rejected {}",
           p.status, p.scans_in, p.scans_planned, p.shed, drops, m.end_to_end.latency.p50_ms,
           m.end_to_end.latency.p99_ms, m.end_to_end.misses, p.graph_nodes, sensor,
           f.setpoints_out, f.datagrams_in, f.rejected);
}

// What a checkpoint says wrote it: a simulated mission resumes only in the same world.
std::string checkpointLabel(const DaemonConfig& config, const TopexConfig& core,
                            const std::string& sensor) {
  if (config.sensor == "sim") return fmt::format("sim:{}:seed {}", config.world, core.cave.seed);
  return sensor;
}

// The state folder's last checkpoint read, before any stage thread starts.
// nullopt (after saying why on stderr) when the daemon must not start.
std::optional<ResumeResult> openStateDir(const DaemonConfig& config, const TopexConfig& core,
                                         const std::string& label, spdlog::logger& log) {
  ResumeResult r;
  try {
    r = loadCheckpoint(config.state_dir, core.explorer, unixMillis());
  } catch (const CheckpointError& e) {
    fmt::print(stderr, "topexd: --state-dir: {}\n", e.what());
    return std::nullopt;
  }
  const std::string path = (std::filesystem::path(config.state_dir) / kCheckpointName).string();
  if (r.removed_tmp) {
    log.warn("checkpoint: removed {}.tmp, left by a write that was cut short", path);
  }
  if (!r.error.empty()) {
    log.error("checkpoint: {} is not a valid checkpoint: {}; moved aside to {}, starting afresh",
              path, r.error, r.moved_to);
  }
  if (r.loaded && r.loaded->meta.label != label) {
    const std::string& theirs = r.loaded->meta.label;
    if (theirs.starts_with("sim:") || label.starts_with("sim:")) {
      // A vehicle resumed in another world would start inside its rock.
      fmt::print(stderr,
                 "topexd: --state-dir: {} was written by '{}', this run is '{}': resume with the "
                 "same sensor and world, or give another state folder\n",
                 path, theirs, label);
      return std::nullopt;
    }
    log.warn("checkpoint: {} was written with sensor '{}', this run's is '{}'", path, theirs,
             label);
  }
  return r;
}

}  // namespace

int runDaemon(const DaemonOptions& options) {
  std::optional<Loaded> loaded = load(options);
  if (!loaded) return 2;
  const TopexConfig& core = loaded->core;
  const DaemonConfig& config = loaded->daemon;
  if (!config.state_dir.empty()) {
    try {
      checkStateDir(config.state_dir);  // before the world is built: a clear error at once
    } catch (const CheckpointError& e) {
      fmt::print(stderr, "topexd: --state-dir: {}\n", e.what());
      return 2;
    }
  }

  const bool simulated = config.sensor == "sim";
  // A replay runs the network sensor of the recorded kind on a loopback port of its own.
  DaemonConfig sensor_config = config;
  std::optional<RecordingReader> recording;
  if (config.sensor == "replay") {
    try {
      recording.emplace(config.replay_dir);
    } catch (const std::exception& e) {
      fmt::print(stderr, "topexd: replay: {}\n", e.what());
      return 2;
    }
    sensor_config.sensor = recording->sensor();
    sensor_config.sensor_input.bind = "127.0.0.1:0";
  }
  GeneratedWorld world;
  if (simulated) {
    try {
      WorldRequest request;
      request.name = config.world;
      request.seed = core.cave.seed;
      world = makeWorld(request, core);
    } catch (const std::exception& e) {
      fmt::print(stderr, "topexd: world '{}': {}\n", config.world, e.what());
      return 2;
    }
  }

  SignalGate signals;  // before the first thread, the logger's included
  rt::AsyncLogger log = rt::make_async_logger(
      {.name = "topexd", .queue_size = 8192, .thread_name = "topex-log"},
      {std::make_shared<spdlog::sinks::stderr_sink_mt>()});
  log.logger->set_pattern("%Y-%m-%d %H:%M:%S.%e %^%l%$ topexd: %v");
  log.logger->flush_on(spdlog::level::warn);

  const std::string label = checkpointLabel(config, core, sensor_config.sensor);
  ResumeInfo resume;
  if (!config.state_dir.empty()) {
    std::optional<ResumeResult> opened = openStateDir(config, core, label, *log.logger);
    if (!opened) return 2;
    resume.load = std::move(*opened);
  }

  rt::SteadyClock clock;
  rt::DeadlineMonitor monitor(clock, monitorConfig(config), log.logger);
  const rt::TimePoint t0 = clock.now();
  std::unique_ptr<Pipeline> pipeline_owner;
  CheckpointedPipeline* checkpointed = nullptr;
  if (config.pipeline == "serial") {
    auto serial = std::make_unique<SerialPipeline>(core.explorer, config, clock, monitor, t0);
    checkpointed = serial.get();
    pipeline_owner = std::move(serial);
  } else {
    auto staged = std::make_unique<StagedPipeline>(core.explorer, config, clock, monitor, t0);
    checkpointed = staged.get();
    pipeline_owner = std::move(staged);
  }
  Pipeline& pipeline = *pipeline_owner;
  std::optional<Pose> resume_pose;
  if (resume.load.loaded) {
    const ExplorerState& state = resume.load.loaded->state;
    const rt::TimePoint restore_begin = clock.now();
    checkpointed->restore(state);
    resume.restore_ms = duration<double, std::milli>(clock.now() - restore_begin).count();
    resume.resumed = true;
    resume.known_volume_at_start_m3 = state.map->freeVolume();
    resume.graph_nodes_at_start = static_cast<int>(state.graph.graph->nodes().size());
    resume_pose = state.pose;
    log.logger->info(
        "resumed from {}: {} graph nodes ({} coverage, {} frontier), {} coverage polyhedra, "
        "{} regions, known volume {:.0f} m³, vehicle at ({:.1f}, {:.1f}, {:.1f}); written {:.1f} s "
        "ago, {:.1f} MB loaded in {:.0f} ms, restored in {:.0f} ms",
        (std::filesystem::path(config.state_dir) / kCheckpointName).string(),
        resume.graph_nodes_at_start, state.graph.graph->numNodes(NodeKind::Coverage),
        state.graph.graph->numNodes(NodeKind::Frontier), state.coverage->size(),
        state.ders->regions().size(), resume.known_volume_at_start_m3, state.pose.position.x(),
        state.pose.position.y(), state.pose.position.z(), resume.load.age_s,
        static_cast<double>(resume.load.bytes) / 1e6, resume.load.load_ms, resume.restore_ms);
    resume.load.loaded.reset();  // the pipeline has its own copies now
  }
  std::unique_ptr<CheckpointWriter> checkpoints;
  if (!config.state_dir.empty()) {
    checkpoints = std::make_unique<CheckpointWriter>(config.state_dir, label, log.logger);
    checkpointed->setCheckpointSink(checkpoints.get());
  }
  std::unique_ptr<FcLinkThread> link;
  try {
    // The link learns the sensor kind a replay plays: a VLP-16 needs its poses from the start.
    link = std::make_unique<FcLinkThread>(sensor_config, clock, monitor, pipeline, log.logger);
  } catch (const std::exception& e) {
    fmt::print(stderr, "topexd: flight-controller link (bind {}, send {}): {}\n", config.fc.bind,
               config.fc.send, e.what());
    return 2;
  }
  std::unique_ptr<SimSensor> sim;
  std::unique_ptr<NetworkSensor> net;
  std::unique_ptr<Recorder> recorder;
  std::unique_ptr<ReplaySource> replay;
  std::string sensor_text;
  if (simulated) {
    sim = std::make_unique<SimSensor>(std::move(world), core, config.sensor_stage, clock, monitor,
                                      pipeline, t0, resume_pose);
    sensor_text = fmt::format("sim, world '{}' ({:.0f} m³ reachable)", config.world,
                              sim->stats().reachable_m3);
  } else {
    try {
      // VLP-16 rotations are placed with the autopilot's poses; registered scans carry their
      // origin and take only the heading from them.
      PoseFeed poses = [&l = *link](fc::VehiclePose& p) { return l.takePose(p); };
      net = std::make_unique<NetworkSensor>(sensor_config, clock, monitor, pipeline,
                                            std::move(poses), log.logger, t0);
    } catch (const std::exception& e) {
      fmt::print(stderr, "topexd: sensor {} (bind {}): {}\n", sensor_config.sensor,
                 sensorBind(sensor_config), e.what());
      return 2;
    }
    sensor_text = fmt::format("{} on {}", sensor_config.sensor, net->localAddress().toString());
    if (!config.record_dir.empty()) {
      try {
        RecorderSettings rs;
        rs.dir = config.record_dir;
        rs.sensor = config.sensor;
        rs.max_file_bytes = static_cast<std::size_t>(config.record_max_file_mb * 1024.0 * 1024.0);
        rs.max_files = static_cast<std::size_t>(config.record_max_files);
        recorder = std::make_unique<Recorder>(rs, t0, log.logger);
      } catch (const std::exception& e) {
        fmt::print(stderr, "topexd: --record: {}\n", e.what());
        return 2;
      }
      net->setTap([&r = *recorder](std::span<const std::uint8_t> bytes, rt::TimePoint at) {
        r.record(Channel::Sensor, bytes, at);
      });
      link->setTap([&r = *recorder](std::span<const std::uint8_t> bytes, rt::TimePoint at) {
        r.record(Channel::Autopilot, bytes, at);
      });
      sensor_text += fmt::format(", recording to {}", config.record_dir);
    }
    if (recording) {
      try {
        replay = std::make_unique<ReplaySource>(std::move(*recording), config.replay_speed,
                                                net->localAddress(), link->localAddress(), clock);
      } catch (const std::exception& e) {
        fmt::print(stderr, "topexd: replay: {}\n", e.what());
        return 2;
      }
      sensor_text = fmt::format("replay of {} at {}x ({})", config.replay_dir, config.replay_speed,
                                sensor_text);
    }
  }

  std::unique_ptr<OperatorLoop> operator_loop;
  try {
    operator_loop = std::make_unique<OperatorLoop>(config, pipeline, *link, sim.get(), monitor,
                                                   log.logger, t0);
  } catch (const std::exception& e) {
    fmt::print(stderr, "topexd: control socket: {}\n", e.what());
    return 2;
  }

  link->start();
  if (checkpoints) checkpoints->start();
  pipeline.start();
  if (sim) sim->start();
  if (recorder) recorder->start();
  if (net) net->start();
  if (replay) replay->start();
  const rt::TimePoint started = clock.now();
  log.logger->info("started: sensor {}, pipeline {}, fc link {} -> {}, end-to-end budget {} ms{}{}; "
                   "operator {}{}",
                   sensor_text, config.pipeline, link->localAddress().toString(), config.fc.send,
                   config.end_to_end_budget_ms,
                   config.duration_s > 0 ? fmt::format(", for {} s", config.duration_s) : "",
                   checkpoints ? fmt::format(", checkpoints every {} s to {}{}",
                                             config.checkpoint_period_s, config.state_dir,
                                             resume.resumed ? " (resumed)" : "")
                               : std::string(),
                   toString(operator_loop->state()),
                   operator_loop->socketPath().empty()
                       ? std::string()
                       : fmt::format(", control socket {}", operator_loop->socketPath()));

  const rt::Duration report_period = fromMs(config.report_period_s * 1000.0);
  rt::TimePoint next_progress = started + report_period;
  // The far future when there is no duration, rather than an optional GCC warns about.
  const rt::TimePoint end = config.duration_s > 0 ? started + fromMs(config.duration_s * 1000.0)
                                                  : rt::TimePoint::max();
  int signal = 0;
  std::optional<rt::TimePoint> replay_done;
  for (;;) {
    signal = signals.wait(std::chrono::milliseconds(50));
    const rt::TimePoint now = clock.now();
    if (signal != 0 || now >= end) break;
    if (replay && replay->finished()) {
      // What the last datagrams set off is planned and sent before the run ends.
      if (!replay_done) replay_done = now;
      if (now - *replay_done >= std::chrono::seconds(1)) break;
    }
    monitor.report(now);
    operator_loop->tick(now);
    if (now >= next_progress) {
      next_progress = now + report_period;
      logProgress(*log.logger, monitor, pipeline, sensorProgress(sim.get(), net.get()), *link);
    }
  }
  const rt::TimePoint stop_begin = clock.now();
  log.logger->info("stopping ({})", signal != 0          ? strsignal(signal)
                                    : replay_done.has_value() ? "replay finished"
                                                              : "duration reached");
  if (replay) replay->stop();
  if (sim) sim->stop();
  if (net) net->stop();
  pipeline.stop();
  link->stop();
  if (recorder) recorder->stop();
  if (checkpoints) checkpoints->stop();
  const rt::TimePoint stop_end = clock.now();
  if (checkpoints) {
    // A clean stop keeps everything up to the last scan, not only up to the last period.
    if (std::optional<ExplorerState> last = checkpointed->finalState()) {
      if (checkpoints->writeNow(*last)) {
        const CheckpointStats c = checkpoints->stats();
        log.logger->info("checkpoint: final state written to {} ({:.1f} MB in {:.0f} ms)",
                         checkpoints->path().string(), static_cast<double>(c.last_bytes) / 1e6,
                         c.last_write_ms);
      }
    }
  }

  StatsInputs in;
  in.monitor = monitor.snapshot();
  in.pipeline = pipeline.stats();
  in.fc = link->stats();
  if (sim) {
    in.sim = sim->stats();
    if (auto a = sim->applied()) in.threads.push_back(*a);
  }
  if (net) {
    in.sensor_input = net->stats();
    if (auto a = net->applied()) in.threads.push_back(*a);
  }
  if (recorder) in.recorder = recorder->stats();
  if (replay) {
    in.replay = replay->stats();
    if (in.replay->error) log.logger->error("replay stopped early: {}", *in.replay->error);
  }
  for (const auto& t : in.pipeline.threads) in.threads.push_back(t);
  if (auto a = link->applied()) in.threads.push_back(*a);
  in.run_s = duration<double>(stop_begin - started).count();
  in.stop_ms = duration<double, std::milli>(stop_end - stop_begin).count();
  in.world = config.world;
  in.sensor = config.sensor;
  in.resume = std::move(resume);
  in.state_dir = config.state_dir;
  if (checkpoints) in.checkpoint = checkpoints->stats();
  nlohmann::json stats = makeStats(in);
  {
    nlohmann::json op = {{"state", toString(operator_loop->state())},
                         {"control_socket", operator_loop->socketPath()}};
    if (const auto c = operator_loop->socketCounters()) {
      op["socket"] = {{"connections", c->connections},
                      {"requests", c->requests},
                      {"permission_denied", c->permission_denied},
                      {"malformed", c->malformed},
                      {"oversize", c->oversize},
                      {"too_many_clients", c->too_many_clients}};
    }
    stats["operator"] = op;
  }
  log.logger->info("stopped in {:.0f} ms: end-to-end p50 {:.1f} ms p99 {:.1f} ms, {} deadline "
                   "misses, {} drops, {} shed, {}",
                   in.stop_ms, in.monitor.end_to_end.latency.p50_ms,
                   in.monitor.end_to_end.latency.p99_ms, stats["deadline_misses_total"].get<std::uint64_t>(),
                   stats["drops_total"].get<std::uint64_t>(), stats["shed_total"].get<std::uint64_t>(),
                   sensorProgress(sim.get(), net.get()));
  if (!config.stats_path.empty()) {
    try {
      writeStats(stats, config.stats_path);
    } catch (const std::exception& e) {
      log.logger->error("{}", e.what());
      return 1;
    }
  }
  return 0;
}

}  // namespace topex::daemon
