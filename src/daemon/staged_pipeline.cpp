#include "topex/daemon/staged_pipeline.hpp"

#include "topex/daemon/pool_reserve.hpp"
#include "topex/planning/planning_due.hpp"

#include <bit>
#include <cassert>
#include <chrono>
#include <utility>

namespace topex::daemon {

namespace {

rt::Duration fromMs(double ms) {
  return std::chrono::duration_cast<rt::Duration>(std::chrono::duration<double, std::milli>(ms));
}

// Keeps every stride-th point, in place (no allocation on the stage thread).
void thin(std::vector<Eigen::Vector3d>& points, int stride) {
  if (stride <= 1) return;
  std::size_t out = 0;
  for (std::size_t i = 0; i < points.size(); i += static_cast<std::size_t>(stride)) {
    points[out++] = points[i];
  }
  points.resize(out);
}

// The chain's edges carry one message per planning period: a few suffice, and a full edge
// drops its oldest, counted.
constexpr std::size_t kPeriodRing = 4;
constexpr std::size_t kGraphRing = 2;
// Scans wait here while the DER stage runs a period's Alg. 1: room for most of a second.
constexpr std::size_t kDerScanRing = 8;
constexpr std::size_t kEditRing = 256;
// Regions a period's change lists hold from start-up; a longer list grows its buffer once.
constexpr std::size_t kChangedRegions = 256;

// Every scan in flight at once holds a point buffer: the sensor's, the scans edge's, ingest's,
// the DER edge's and the DER stage's; one more so that the sensor finds one while the DER
// stage's is on its way back.
std::size_t pointBuffers(const DaemonConfig& config) {
  return std::bit_ceil(config.scans.capacity) + kDerScanRing + 4;
}

}  // namespace

StagedPipeline::StagedPipeline(const ExplorerParams& explorer, const DaemonConfig& config,
                               const rt::Clock& clock, rt::DeadlineMonitor& monitor,
                               rt::TimePoint t0)
    : params_(explorer),
      config_(config),
      clock_(clock),
      monitor_(monitor),
      t0_(t0),
      shed_age_(fromMs(config.shed_age_ms)),
      ingest_id_(monitor.stage("ingest")),
      polyhedron_id_(monitor.stage("polyhedron")),
      der_id_(monitor.stage("der")),
      graph_id_(monitor.stage("graph")),
      planning_id_(monitor.stage("planning")),
      scans_(config.scans.capacity, config.scans.policy),
      der_scans_(kDerScanRing, rt::OverflowPolicy::DropOldest),
      periods_(kPeriodRing, rt::OverflowPolicy::DropOldest),
      coverage_(kPeriodRing, rt::OverflowPolicy::DropOldest),
      regions_(kPeriodRing, rt::OverflowPolicy::DropOldest),
      graphs_(kGraphRing, rt::OverflowPolicy::KeepLatest),
      poses_(2, rt::OverflowPolicy::KeepLatest),
      edits_(kEditRing, rt::OverflowPolicy::Reject),
      plans_(config),
      point_buffers_(pointBuffers(config), 2),
      map_(explorer.map),
      map_snapshots_(explorer.map),
      sampler_(explorer.coverage, explorer.coverage_spacing, config.degrade_rays),
      ders_(explorer.frontier, explorer.der),
      // Every slot of the ring to the next stage, the one that stage works on, a checkpoint's
      // and the one to fill.
      der_snapshots_(kPeriodRing + 3, DerSet(explorer.der)),
      // Every slot of the ring to the graph stage, the one it works on and the one to fill.
      der_updates_(kPeriodRing + 2, DerUpdate{}),
      graph_(explorer.graph, explorer.track_spacing),
      graph_snapshots_(kGraphRing + 3, TopologicalGraph{}),
      planner_(explorer),
      sweep_(explorer.sweep) {
  map_snapshots_.attach(map_);
  reserveEach(der_updates_, [](DerUpdate& u) { u.changed.reserve(kChangedRegions); });
  graph_changes_.changed.reserve(kChangedRegions);
  // Room for the longest mode name, so that taking the planner's never allocates.
  last_mode_.reserve(32);
  sent_path_.reserve(PlanEdges::kReservedWaypoints);
}

StagedPipeline::~StagedPipeline() { stop(); }

void StagedPipeline::start() {
  if (threads_[0]) return;
  auto make = [](const char* name, const StageSettings& s) {
    rt::StageThreadConfig tc;
    tc.name = name;
    tc.core = s.core;
    tc.fifo_priority = s.fifo_priority;
    return tc;
  };
  // Downstream first, so that every consumer is there before its producer sends.
  threads_[4].emplace(make("topex-plan", config_.planning), planning_bell_,
                      [this] { return planningStep(); });
  threads_[3].emplace(make("topex-graph", config_.graph), graph_bell_,
                      [this] { return graphStep(); });
  threads_[2].emplace(make("topex-der", config_.der), der_bell_, [this] { return derStep(); });
  threads_[1].emplace(make("topex-poly", config_.polyhedron), polyhedron_bell_,
                      [this] { return polyhedronStep(); });
  threads_[0].emplace(make("topex-ingest", config_.ingest), ingest_bell_,
                      [this] { return ingestStep(); });
}

void StagedPipeline::stop() {
  if (!threads_[0] || stopped_.load()) return;
  for (auto& thread : threads_) thread->stop();  // upstream first: nothing new flows down
  stopped_.store(true);
}

bool StagedPipeline::pushScan(ScanMessage&& message) {
  const bool ok = scans_.push(std::move(message));
  ingest_bell_.ring();
  return ok;
}

bool StagedPipeline::latestPlan(PlanReader reader, PlanMessage& out) {
  return plans_.latest(reader, out);
}

bool StagedPipeline::ingestStep() {
  if (!scans_.try_pop(scan_)) return false;
  const rt::TimePoint start = clock_.now();
  // A stage that fell behind skips stale scans while newer ones wait; the newest is always
  // taken.
  if (shed_age_ > rt::Duration::zero() && start - scan_.stamp > shed_age_ && !scans_.empty()) {
    shed_.fetch_add(1, std::memory_order_relaxed);
    point_buffers_.give(1, scan_.scan.points);
    return true;
  }
  const Pose pose = scan_.pose;
  const rt::TimePoint stamp = scan_.stamp;
  const std::uint64_t seq = scan_.seq;
  if (!started_) {
    // The vehicle occupies its start: nothing solid is there, seen or not.
    map_.markFree(pose.position, params_.start_free_radius);
    started_ = true;
  }
  if (ingest_degraded_ && config_.degrade_point_stride > 1) {
    thin(scan_.scan.points, config_.degrade_point_stride);
    degraded_.fetch_add(1, std::memory_order_relaxed);
  }
  // The planner's clock is the sensor's (Scan::stamp), not the arrival time, so that a replay
  // cuts the same planning periods as the flight did.
  const double t = scan_.scan.stamp;
  map_.insertScan(scan_.scan.points, scan_.scan.origin);
  last_pose_ = pose;
  last_stamp_ = t;
  // Degradation answers the scans' own cost; the period's snapshot below is paid once per period
  // whatever the scans hold, and thinning a scan would not make it cheaper.
  ingest_degraded_ = clock_.now() - start > fromMs(config_.ingest.budget_ms);
  if (next_period_.track_size < PeriodMessage::kMaxTrack) {
    next_period_.track[static_cast<std::size_t>(next_period_.track_size++)] = pose.position;
  } else {
    track_lost_.fetch_add(1, std::memory_order_relaxed);
  }
  // Frontier points before the period: the DER stage then clusters this scan's points too.
  der_scans_.push(std::move(scan_));
  der_bell_.ring();
  poses_.push(PoseMessage{pose, stamp, seq});
  planning_bell_.ring();

  if (planningDue(t, last_period_time_, params_.planning_period)) {
    last_period_time_ = t;
    next_period_.map = map_snapshots_.publish(map_);
    snapshots_.fetch_add(1, std::memory_order_relaxed);
    next_period_.pose = pose;
    next_period_.stamp = stamp;
    next_period_.seq = seq;
    if (checkpoint_sink_ != nullptr) {
      if (!next_checkpoint_t_) next_checkpoint_t_ = t + config_.checkpoint_period_s;
      if (t >= *next_checkpoint_t_) {
        next_checkpoint_t_ = t + config_.checkpoint_period_s;
        // The period's map snapshot is the checkpoint's map: no copy of its own.
        auto checkpoint = std::make_shared<ExplorerState>();
        checkpoint->map = next_period_.map;
        checkpoint->pose = pose;
        checkpoint->stamp = t;
        next_period_.checkpoint = std::move(checkpoint);
      }
    }
    periods_.push(std::move(next_period_));
    polyhedron_bell_.ring();
    next_period_ = PeriodMessage{};
    map_snapshots_.catchUp(map_);  // after the period is on its way
  }
  monitor_.record(ingest_id_, start, clock_.now(), stamp);
  scans_planned_.fetch_add(1, std::memory_order_relaxed);
  return true;
}

bool StagedPipeline::polyhedronStep() {
  if (!periods_.try_pop(poly_period_)) return false;
  const rt::TimePoint start = clock_.now();
  if (polyhedron_degraded_) degraded_.fetch_add(1, std::memory_order_relaxed);
  poly_period_.polyhedron =
      sampler_.sample(*poly_period_.map, poly_period_.pose.position, polyhedron_degraded_);
  if (poly_period_.checkpoint) poly_period_.checkpoint->last_sample = sampler_.lastSample();
  const rt::TimePoint stamp = poly_period_.stamp;
  coverage_.push(std::move(poly_period_));
  der_bell_.ring();
  // The monitor holds the stage's budget and says whether this message went over it.
  polyhedron_degraded_ = monitor_.record(polyhedron_id_, start, clock_.now(), stamp);
  return true;
}

bool StagedPipeline::derStep() {
  bool worked = false;
  while (der_scans_.try_pop(der_scan_)) {
    const rt::TimePoint start = clock_.now();
    if (der_degraded_ && config_.degrade_point_stride > 1) {
      thin(der_scan_.scan.points, config_.degrade_point_stride);
      degraded_.fetch_add(1, std::memory_order_relaxed);
    }
    ders_.addScan(der_scan_.scan);
    point_buffers_.give(0, der_scan_.scan.points);  // the scan's trip ends here
    der_degraded_ = monitor_.record(der_id_, start, clock_.now(), der_scan_.stamp);
    worked = true;
  }
  if (coverage_.try_pop(der_period_)) {
    const rt::TimePoint start = clock_.now();
    std::shared_ptr<DerUpdate> changes = der_updates_.takeFree();
    if (!changes) changes = std::make_shared<DerUpdate>();  // counted by the pool
    ders_.update(std::move(der_period_.polyhedron), *der_period_.map, *changes);
    // The graph stage keeps its own copy of the coverage set: the new polyhedron goes along.
    der_period_.polyhedron.reset();
    if (changes->coverage_index >= 0) {
      der_period_.polyhedron = ders_.coverage()[changes->coverage_index];
    }
    der_period_.changes = std::move(changes);
    if (std::shared_ptr<DerSet> buffer = der_snapshots_.takeFree()) {
      buffer->assign(ders_.ders());
      der_period_.ders = std::move(buffer);
    } else {
      der_period_.ders = std::make_shared<const DerSet>(ders_.ders());
    }
    der_period_.has_coverage = ders_.hasCoverage();
    if (der_period_.checkpoint) der_period_.checkpoint->ders = der_period_.ders;
    const rt::TimePoint stamp = der_period_.stamp;
    regions_.push(std::move(der_period_));
    graph_bell_.ring();
    der_degraded_ = monitor_.record(der_id_, start, clock_.now(), stamp);
    worked = true;
  }
  return worked;
}

bool StagedPipeline::graphStep() {
  bool worked = false;
  GraphEdit edit;
  while (edits_.try_pop(edit)) {
    applyEdit(edit);
    worked = true;
  }
  if (!regions_.try_pop(graph_period_)) return worked;
  const rt::TimePoint start = clock_.now();
  PeriodMessage& m = graph_period_;
  // Indices into this stage's own coverage set: a period lost on the way shifts nothing.
  DerUpdate& changes = graph_changes_;
  changes.changed.assign(m.changes->changed.begin(), m.changes->changed.end());
  changes.coverage_index = -1;
  if (m.polyhedron) changes.coverage_index = coverage_replica_.add(std::move(*m.polyhedron));
  for (int k = 0; k < m.track_size; ++k) {
    graph_.trackPose(m.track[static_cast<std::size_t>(k)]);
  }
  graph_.update(m.pose.position, changes, coverage_replica_, *m.ders, *m.map);
  if (relink_requested_) {
    relink_requested_ = false;
    if (graph_.graph().numNodes(NodeKind::Frontier) == 0) graph_.linkAllRegions(*m.ders, *m.map);
  }
  GraphMessage out;
  // In steady state the update leaves the graph as it was: the last copy goes again.
  if (!published_graph_ || !(*published_graph_ == graph_.graph())) {
    published_graph_.reset();  // its buffer may be the free one
    if (std::shared_ptr<TopologicalGraph> buffer = graph_snapshots_.takeFree()) {
      buffer->assign(graph_.graph());
      published_graph_ = std::move(buffer);
    } else {
      published_graph_ = std::make_shared<const TopologicalGraph>(graph_.graph());
    }
  }
  out.graph = published_graph_;
  out.current_node = graph_.currentNode();
  out.edits_applied = edits_applied_;
  out.map = m.map;
  out.has_coverage = m.has_coverage;
  out.pose = m.pose;
  out.stamp = m.stamp;
  out.seq = m.seq;
  if (m.checkpoint) {
    // The node indices mean this stage's coverage set, so it is the one kept.
    m.checkpoint->coverage = std::make_shared<const PolyhedronSet>(coverage_replica_);
    m.checkpoint->graph = GraphMaintainer::State{out.graph, graph_.currentNode(), graph_.track(),
                                                 graph_.givenUpRegions()};
    out.checkpoint = std::move(m.checkpoint);
  }
  graphs_.push(std::move(out));
  planning_bell_.ring();
  coverage_nodes_.store(graph_.graph().numNodes(NodeKind::Coverage), std::memory_order_relaxed);
  monitor_.record(graph_id_, start, clock_.now(), m.stamp);
  m = PeriodMessage{};  // the snapshot goes as soon as no stage needs it
  return true;
}

bool StagedPipeline::planningStep() {
  // A request to go home (or back to exploring) is planned on the next graph.
  home_changed_ |= home_.poll();
  bool fresh_pose = false;
  if (poses_.try_pop(pose_)) {
    planner_.observe(pose_.pose.position);
    have_pose_ = true;
    fresh_pose = true;
  }
  bool replanned = false;
  if (graphs_.try_pop(graph_message_)) {
    const rt::TimePoint start = clock_.now();
    if (!have_pose_) {
      pose_ = PoseMessage{graph_message_.pose, graph_message_.stamp, graph_message_.seq};
      have_pose_ = true;
    }
    replica_.reset(graph_message_.graph, graph_message_.current_node,
                   graph_message_.edits_applied);
    has_coverage_ = graph_message_.has_coverage;
    planner_.plan(pose_.pose.position, *graph_message_.map, replica_);
    if (home_.active()) {
      home_changed_ |= home_.update(replica_.graph(), *graph_message_.map, pose_.pose.position,
                                    graph_message_.stamp);
    }
    for (const GraphEdit& edit : replica_.outbox()) edits_.push(edit);
    if (!replica_.outbox().empty()) graph_bell_.ring();
    if (graph_message_.checkpoint) completeCheckpoint(std::move(graph_message_.checkpoint));
    replica_.outbox().clear();
    const bool method_done = has_coverage_ &&
                             replica_.graph().numNodes(NodeKind::Frontier) == 0 &&
                             !planner_.hasGoal() &&
                             (!replica_.relinkPending() || replica_.relinkFoundNothing());
    if (method_done && params_.closing_sweep) {
      // As Explorer: the map's own frontier before complete, found on the whole map when the
      // sweep starts (one longer period) and then round the robot.
      if (!sweeping_) sweep_.updateWholeMap(*graph_message_.map);
      sweeping_ = true;
      const double t =
          std::chrono::duration<double>(graph_message_.stamp.time_since_epoch()).count();
      status_ = sweep_.step(*graph_message_.map, pose_.pose.position, t) ==
                        PlannerStatus::Complete
                    ? PlannerStatus::Complete
                    : PlannerStatus::Exploring;
      sweep_changed_ |= sweep_.takePathChanged();
    } else if (method_done) {
      status_ = PlannerStatus::Complete;
    } else {
      if (sweeping_) sweep_.clearGoal();
      sweeping_ = false;
      if (planner_.hasGoal()) status_ = PlannerStatus::Exploring;
    }
    frontier_nodes_.store(replica_.graph().numNodes(NodeKind::Frontier),
                          std::memory_order_relaxed);
    // The age here is the chain's: from the period's scan to the plan made on it.
    monitor_.record(planning_id_, start, clock_.now(), graph_message_.stamp);
    graph_message_ = GraphMessage{};
    replanned = true;
  }
  if (!fresh_pose && !replanned) return false;
  publish(pose_.pose, pose_.stamp, pose_.seq);
  return true;
}

void StagedPipeline::applyEdit(const GraphEdit& edit) {
  switch (edit.kind) {
    case GraphEdit::Kind::RemoveNode: graph_.removeNode(edit.a); break;
    case GraphEdit::Kind::RemoveEdge: graph_.removeEdge(edit.a, edit.b); break;
    case GraphEdit::Kind::GiveUp: graph_.giveUp(edit.a); break;
    case GraphEdit::Kind::LinkAllRegions: relink_requested_ = true; break;
  }
  edits_applied_ = edit.seq;
}

void StagedPipeline::completeCheckpoint(std::shared_ptr<ExplorerState> checkpoint) {
  // The replica holds the graph with this period's edits made; the regions given up with them
  // are added to the graph stage's, which has not seen them yet.
  checkpoint->graph.graph = std::make_shared<const TopologicalGraph>(replica_.graph());
  for (const GraphEdit& edit : replica_.outbox()) {
    if (edit.kind == GraphEdit::Kind::GiveUp) checkpoint->graph.given_up.insert(edit.a);
  }
  checkpoint->planner = planner_.state();
  checkpoint_sink_->offer(std::move(checkpoint));
}

void StagedPipeline::restore(const ExplorerState& state) {
  map_ = state.map->copy();
  map_snapshots_.attach(map_);  // the buffers copy the restored map whole when next taken
  sampler_.restore(state.last_sample);
  ders_.restore(*state.coverage, *state.ders);
  coverage_replica_ = *state.coverage;
  graph_.restore(state.graph);
  planner_.restore(state.planner);
  planner_.startAt(state.pose.position);
  last_pose_ = state.pose;
  started_ = true;  // the mission's start was marked free when it began (see Explorer::restore)
}

std::optional<ExplorerState> StagedPipeline::finalState() {
  if (!last_pose_) return std::nullopt;
  // The threads are joined: the graph stage's edge is ours to drain.
  GraphEdit edit;
  while (edits_.try_pop(edit)) applyEdit(edit);
  ExplorerState s;
  s.map = std::make_shared<const OccupancyMap>(map_.copy());
  s.coverage = std::make_shared<const PolyhedronSet>(coverage_replica_);
  s.ders = std::make_shared<const DerSet>(ders_.ders());
  s.last_sample = sampler_.lastSample();
  s.graph = graph_.state();
  s.planner = planner_.state();
  s.pose = *last_pose_;
  s.stamp = last_stamp_;
  return s;
}

void StagedPipeline::publish(const Pose& pose, rt::TimePoint origin, std::uint64_t seq) {
  PlanMessage message;
  // As in lock-step: any re-plan counts as a change; trimming passed waypoints does not.
  const PlanPath* path = nullptr;
  if (sweeping_) {
    message.path_changed = sweep_changed_ || !sent_sweep_;
    path = &sweep_.path();
    last_mode_ = "sweep";
  } else {
    message.path_changed = planner_.path() != sent_path_ || sent_sweep_;
    planner_.trimPassed(pose.position);
    sent_path_ = planner_.path();
    path = &planner_.path();
    last_mode_ = planner_.mode();
  }
  sweep_changed_ = false;
  sent_sweep_ = sweeping_;
  message.status = status_;
  if (!path->empty()) message.goal = path->back();
  if (home_.active()) {
    // The planner keeps its goal for later; the way home is what the vehicle flies now.
    home_.trim(pose.position);
    path = &home_.path();
    message.goal = home_.home();
    last_mode_ = "home";
    message.path_changed = home_changed_;
  } else if (home_changed_) {
    message.path_changed = true;  // back to exploring: the planner's path again
  }
  home_changed_ = false;
  if (message.path_changed) ++path_version_;
  message.path = plans_.share(*path);
  message.mode = modeCode(last_mode_);
  message.pose = pose;
  message.origin = origin;
  message.scan_seq = seq;
  message.path_version = path_version_;

  status_out_.store(static_cast<int>(message.status), std::memory_order_relaxed);
  if (message.goal) {
    for (int k = 0; k < 3; ++k) goal_[k].store((*message.goal)[k], std::memory_order_relaxed);
  }
  has_goal_.store(message.goal.has_value(), std::memory_order_release);
  mode_code_.store(static_cast<std::uint8_t>(message.mode), std::memory_order_relaxed);

  plans_.push(std::move(message));
  plans_out_.fetch_add(1, std::memory_order_relaxed);
}

PipelineStats StagedPipeline::stats() const {
  PipelineStats s;
  s.kind = "staged";
  s.point_buffers = point_buffers_.buffers();
  s.point_buffer_points = point_buffers_.reservedPoints();
  s.point_buffer_takes = point_buffers_.takes();
  s.point_buffer_misses = point_buffers_.misses();
  s.map_snapshots = map_snapshots_.stats();
  s.scans_in = scans_.pushed();
  s.scans_planned = scans_planned_.load(std::memory_order_relaxed);
  s.shed = shed_.load(std::memory_order_relaxed);
  s.degraded = degraded_.load(std::memory_order_relaxed);
  s.plans_out = plans_out_.load(std::memory_order_relaxed);
  auto ring = [&](const char* name, const auto& r) {
    s.rings.push_back({name, r.pushed(), r.dropped(), r.capacity(), policyName(r.policy())});
  };
  ring("scans", scans_);
  ring("der_scans", der_scans_);
  ring("periods", periods_);
  ring("coverage", coverage_);
  ring("regions", regions_);
  ring("graphs", graphs_);
  ring("poses", poses_);
  ring("edits", edits_);
  plans_.appendStats(s.rings);
  s.plan_paths = plans_.pathStats();
  for (const auto& thread : threads_) {
    if (thread) s.threads.push_back(thread->applied());
  }
  s.status = statusName(static_cast<PlannerStatus>(status_out_.load(std::memory_order_relaxed)));
  if (has_goal_.load(std::memory_order_acquire)) {
    s.goal = Eigen::Vector3d(goal_[0].load(std::memory_order_relaxed),
                             goal_[1].load(std::memory_order_relaxed),
                             goal_[2].load(std::memory_order_relaxed));
  }
  s.coverage_nodes = coverage_nodes_.load(std::memory_order_relaxed);
  s.frontier_nodes = frontier_nodes_.load(std::memory_order_relaxed);
  s.graph_nodes = s.coverage_nodes + s.frontier_nodes;
  s.mode = modeName(static_cast<ModeCode>(mode_code_.load(std::memory_order_relaxed)));
  if (stopped_.load() || !threads_[0]) {
    s.mode = last_mode_;
    s.graph_edges = static_cast<int>(graph_.graph().edges().size());
    s.graph_nodes = static_cast<int>(graph_.graph().nodes().size());
    s.known_volume_m3 = map_.freeVolume();
  }
  return s;
}

}  // namespace topex::daemon
