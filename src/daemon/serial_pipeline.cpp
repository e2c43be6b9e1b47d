#include "topex/daemon/serial_pipeline.hpp"

#include "topex/graph/topological_graph.hpp"

#include <bit>
#include <chrono>
#include <utility>

namespace topex::daemon {

namespace {

rt::Duration fromMs(double ms) {
  return std::chrono::duration_cast<rt::Duration>(std::chrono::duration<double, std::milli>(ms));
}

}  // namespace

const char* statusName(PlannerStatus status) noexcept {
  switch (status) {
    case PlannerStatus::Starting: return "starting";
    case PlannerStatus::Exploring: return "exploring";
    case PlannerStatus::Complete: return "complete";
  }
  return "?";
}

ModeCode modeCode(const std::string& mode) noexcept {
  if (mode.empty()) return ModeCode::None;
  if (mode == "local") return ModeCode::Local;
  if (mode == "global") return ModeCode::Global;
  if (mode == "global-uncertain") return ModeCode::GlobalUncertain;
  if (mode == "coast") return ModeCode::Coast;
  if (mode == "home") return ModeCode::Home;
  if (mode == "sweep") return ModeCode::Sweep;
  return ModeCode::Other;
}

const char* modeName(ModeCode code) noexcept {
  switch (code) {
    case ModeCode::None: return "";
    case ModeCode::Local: return "local";
    case ModeCode::Global: return "global";
    case ModeCode::GlobalUncertain: return "global-uncertain";
    case ModeCode::Coast: return "coast";
    case ModeCode::Home: return "home";
    case ModeCode::Other: return "other";
    case ModeCode::Sweep: return "sweep";
  }
  return "?";
}

SerialPipeline::SerialPipeline(const ExplorerParams& explorer, const DaemonConfig& config,
                               const rt::Clock& clock, rt::DeadlineMonitor& monitor,
                               rt::TimePoint t0)
    : config_(config),
      clock_(clock),
      monitor_(monitor),
      stage_(monitor.stage("planning")),
      t0_(t0),
      shed_age_(fromMs(config.shed_age_ms)),
      explorer_(explorer),
      scans_(config.scans.capacity, config.scans.policy),
      plans_(config),
      // One per scan in flight: the sensor's, the edge's, this thread's, one on its way back.
      point_buffers_(std::bit_ceil(config.scans.capacity) + 3, 1) {
}

SerialPipeline::~SerialPipeline() { stop(); }

void SerialPipeline::start() {
  if (thread_) return;
  rt::StageThreadConfig tc;
  tc.name = "topex-plan";
  tc.core = config_.planning.core;
  tc.fifo_priority = config_.planning.fifo_priority;
  thread_.emplace(tc, bell_, [this] { return step(); });
}

void SerialPipeline::stop() {
  if (thread_ && !stopped_.load()) {
    thread_->stop();
    stopped_.store(true);
  }
}

bool SerialPipeline::pushScan(ScanMessage&& message) {
  const bool ok = scans_.push(std::move(message));
  bell_.ring();
  return ok;
}

bool SerialPipeline::latestPlan(PlanReader reader, PlanMessage& out) {
  return plans_.latest(reader, out);
}

bool SerialPipeline::step() {
  if (!scans_.try_pop(current_)) return false;
  const rt::TimePoint start = clock_.now();
  // Graceful degradation: a planner that fell behind skips stale scans while newer ones wait,
  // rather than planning on old data ever later. The newest scan is always planned on.
  if (shed_age_ > rt::Duration::zero() && start - current_.stamp > shed_age_ && !scans_.empty()) {
    shed_.fetch_add(1, std::memory_order_relaxed);
    point_buffers_.give(0, current_.scan.points);
    return true;
  }
  // The planner's clock is the sensor's (Scan::stamp), not the arrival time, so that a replay
  // cuts the same planning periods as the flight did.
  const double t = current_.scan.stamp;
  PlanOutput plan = explorer_.step(current_.scan, current_.pose, t);
  point_buffers_.give(0, current_.scan.points);  // the explorer has taken what it keeps
  last_pose_ = current_.pose;
  last_stamp_ = t;
  const bool toggled = home_.poll();
  if (home_.active()) {
    // The explorer keeps mapping; the way home replaces its goal.
    const bool changed = home_.update(*explorer_.graph(), explorer_.map(), current_.pose.position,
                                      current_.stamp);
    home_.trim(current_.pose.position);
    plan.path = home_.path();
    plan.goal = home_.home();
    plan.mode = "home";
    plan.path_changed = changed || toggled;
  } else if (toggled) {
    plan.path_changed = true;  // back to exploring: the explorer's path again
  }
  offerCheckpoint(current_.pose, t);
  monitor_.record(stage_, start, clock_.now(), current_.stamp);
  publish(plan, current_);
  // After the plan is out: a reader that sees the count finds the plan.
  scans_planned_.fetch_add(1, std::memory_order_release);
  return true;
}

void SerialPipeline::offerCheckpoint(const Pose& pose, double t) {
  if (checkpoint_sink_ == nullptr) return;
  if (!next_checkpoint_t_) next_checkpoint_t_ = t + config_.checkpoint_period_s;
  if (t < *next_checkpoint_t_) return;
  next_checkpoint_t_ = t + config_.checkpoint_period_s;
  // The copy is this thread's whole share of a checkpoint (a map copy as the staged ingest
  // makes every period); serialising and the disk are the writer thread's.
  auto state = std::make_shared<ExplorerState>(explorer_.state());
  state->pose = pose;
  state->stamp = t;
  checkpoint_sink_->offer(std::move(state));
}

void SerialPipeline::restore(const ExplorerState& state) {
  explorer_.restore(state);
  last_pose_ = state.pose;
}

std::optional<ExplorerState> SerialPipeline::finalState() {
  if (!last_pose_) return std::nullopt;
  ExplorerState state = explorer_.state();
  state.pose = *last_pose_;
  state.stamp = last_stamp_;
  return state;
}

void SerialPipeline::publish(const PlanOutput& plan, const ScanMessage& scan) {
  if (plan.path_changed) ++path_version_;
  PlanMessage message;
  message.status = plan.status;
  message.path = plans_.share(plan.path);
  message.path_changed = plan.path_changed;
  message.goal = plan.goal;
  message.mode = modeCode(plan.mode);
  message.pose = scan.pose;
  message.origin = scan.stamp;
  message.scan_seq = scan.seq;
  message.path_version = path_version_;
  mode_code_.store(static_cast<std::uint8_t>(message.mode), std::memory_order_relaxed);
  plans_.push(std::move(message));
  plans_out_.fetch_add(1, std::memory_order_relaxed);

  last_mode_ = plan.mode;
  status_.store(static_cast<int>(plan.status), std::memory_order_relaxed);
  const TopologicalGraph& graph = *explorer_.graph();
  coverage_nodes_.store(graph.numNodes(NodeKind::Coverage), std::memory_order_relaxed);
  frontier_nodes_.store(graph.numNodes(NodeKind::Frontier), std::memory_order_relaxed);
  if (plan.goal) {
    for (int k = 0; k < 3; ++k) goal_[k].store((*plan.goal)[k], std::memory_order_relaxed);
  }
  has_goal_.store(plan.goal.has_value(), std::memory_order_release);
}

PipelineStats SerialPipeline::stats() const {
  PipelineStats s;
  s.kind = "serial";
  s.point_buffers = point_buffers_.buffers();
  s.point_buffer_points = point_buffers_.reservedPoints();
  s.point_buffer_takes = point_buffers_.takes();
  s.point_buffer_misses = point_buffers_.misses();
  s.scans_in = scans_.pushed();
  s.scans_planned = scans_planned_.load(std::memory_order_acquire);
  s.shed = shed_.load(std::memory_order_relaxed);
  s.plans_out = plans_out_.load(std::memory_order_relaxed);
  s.rings.push_back({"scans", scans_.pushed(), scans_.dropped(), scans_.capacity(),
                     policyName(scans_.policy())});
  plans_.appendStats(s.rings);
  s.plan_paths = plans_.pathStats();
  if (thread_) s.threads.push_back(thread_->applied());
  s.status = statusName(static_cast<PlannerStatus>(status_.load(std::memory_order_relaxed)));
  if (has_goal_.load(std::memory_order_acquire)) {
    s.goal = Eigen::Vector3d(goal_[0].load(std::memory_order_relaxed),
                             goal_[1].load(std::memory_order_relaxed),
                             goal_[2].load(std::memory_order_relaxed));
  }
  s.coverage_nodes = coverage_nodes_.load(std::memory_order_relaxed);
  s.frontier_nodes = frontier_nodes_.load(std::memory_order_relaxed);
  s.graph_nodes = s.coverage_nodes + s.frontier_nodes;
  s.mode = modeName(static_cast<ModeCode>(mode_code_.load(std::memory_order_relaxed)));
  if (stopped_.load() || !thread_) {
    // The planning thread is joined: its state is ours to read.
    s.mode = last_mode_;
    s.graph_edges = static_cast<int>(explorer_.graph()->edges().size());
    s.graph_nodes = static_cast<int>(explorer_.graph()->nodes().size());
    s.known_volume_m3 = explorer_.map().freeVolume();
  }
  return s;
}

}  // namespace topex::daemon
