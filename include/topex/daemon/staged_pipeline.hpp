#pragma once
// The pipeline of DESIGN.md: a thread per stage of the method (ingest → polyhedron → DER →
// graph → planning), joined by bounded lock-free rings. The ingest stage is the occupancy map's
// only writer; once per planning period it publishes an immutable snapshot (one of a few map
// buffers brought up to date with the cells changed since, map_snapshots.hpp), which travels
// with the period's messages down the chain, so no reader ever holds up the writer.

#include "topex/daemon/checkpoint.hpp"
#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/graph_replica.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/daemon/plan_edges.hpp"
#include "topex/daemon/home_route.hpp"
#include "topex/planning/nearest_frontier.hpp"
#include "topex/mapping/map_snapshots.hpp"
#include "topex/planning/coverage_sampler.hpp"
#include "topex/planning/der_tracker.hpp"
#include "topex/planning/explorer_params.hpp"
#include "topex/planning/goal_planner.hpp"
#include "topex/planning/graph_maintainer.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "topex_rt/doorbell.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/snapshot_pool.hpp"
#include "topex_rt/stage_thread.hpp"

#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <string>

namespace topex::daemon {

// One planning period as it goes down the chain: the map as of the period's scan, the pose,
// and the track flown since the last period (for the graph's track edges).
struct PeriodMessage {
  static constexpr int kMaxTrack = 32;
  std::shared_ptr<const OccupancyMap> map;
  Pose pose;
  rt::TimePoint stamp{};
  std::uint64_t seq = 0;
  std::array<Eigen::Vector3d, kMaxTrack> track{};
  int track_size = 0;
  // Filled in on the way.
  std::optional<ConvexPolyhedron> polyhedron;   // polyhedron stage: the new coverage polyhedron
  // DER stage: the regions the period created or changed, in a buffer of the stage's pool (a
  // list moved down the chain left the stage's own without capacity, so each period allocated).
  std::shared_ptr<const DerUpdate> changes;
  std::shared_ptr<const DerSet> ders;           // DER stage: the regions after the update
  bool has_coverage = false;                    // DER stage
  // Set by ingest when a checkpoint is due; each stage adds its part on the way down, and the
  // planning stage hands it to the writer. One stage at a time holds it, as the message.
  std::shared_ptr<ExplorerState> checkpoint;
};

// The graph stage's answer to a period, for the planning stage.
struct GraphMessage {
  std::shared_ptr<const TopologicalGraph> graph;
  int current_node = -1;
  std::uint64_t edits_applied = 0;
  std::shared_ptr<const OccupancyMap> map;
  bool has_coverage = false;
  Pose pose;  // of the period's scan
  rt::TimePoint stamp{};
  std::uint64_t seq = 0;
  std::shared_ptr<ExplorerState> checkpoint;  // see PeriodMessage
};

// A pose for the planning stage, per scan: the path is trimmed and the plan sent at scan rate.
struct PoseMessage {
  Pose pose;
  rt::TimePoint stamp{};
  std::uint64_t seq = 0;
};

class StagedPipeline final : public Pipeline, public CheckpointedPipeline {
 public:
  // `monitor` must have stages "ingest", "polyhedron", "der", "graph" and "planning"; it, the
  // clock and the config outlive this. `t0` is the time the planner's clock starts from.
  StagedPipeline(const ExplorerParams& explorer, const DaemonConfig& config,
                 const rt::Clock& clock, rt::DeadlineMonitor& monitor, rt::TimePoint t0);
  ~StagedPipeline() override;

  void start() override;
  void stop() override;
  bool pushScan(ScanMessage&& message) override;
  void reservePointBuffers(std::size_t points) override { point_buffers_.reserve(points); }
  bool takePointBuffer(PointBuffer& out) override { return point_buffers_.take(out); }
  bool latestPlan(PlanReader reader, PlanMessage& out) override;
  void requestHome(const std::optional<Eigen::Vector3d>& home) override { home_.request(home); }
  PipelineStats stats() const override;

  void restore(const ExplorerState& state) override;
  void setCheckpointSink(StateSink* sink) override { checkpoint_sink_ = sink; }
  // Applies the planner's edits the graph stage had not taken yet, then copies every stage's
  // state.
  std::optional<ExplorerState> finalState() override;

  // After stop(): the stages' state, for tests and the stats.
  const OccupancyMap& map() const { return map_; }
  const TopologicalGraph& graph() const { return graph_.graph(); }
  const DerTracker& ders() const { return ders_; }
  // Map snapshots the ingest stage published.
  std::uint64_t snapshots() const { return snapshots_.load(); }
  // How they were made: cells copied, nodes created, deep copies (any thread).
  MapSnapshotStats mapSnapshotStats() const { return map_snapshots_.stats(); }
  // After stop(): the region sets and graphs handed on in a reused buffer, and those copied
  // anew because every buffer was still held.
  std::uint64_t regionSnapshotsReused() const { return der_snapshots_.taken(); }
  std::uint64_t regionSnapshotsCopied() const { return der_snapshots_.noneFree(); }
  std::uint64_t graphSnapshotsReused() const { return graph_snapshots_.taken(); }
  std::uint64_t graphSnapshotsCopied() const { return graph_snapshots_.noneFree(); }

 private:
  bool ingestStep();
  bool polyhedronStep();
  bool derStep();
  bool graphStep();
  bool planningStep();
  void publish(const Pose& pose, rt::TimePoint origin, std::uint64_t seq);
  void applyEdit(const GraphEdit& edit);
  void completeCheckpoint(std::shared_ptr<ExplorerState> checkpoint);

  const ExplorerParams params_;
  const DaemonConfig& config_;
  const rt::Clock& clock_;
  rt::DeadlineMonitor& monitor_;
  rt::TimePoint t0_;
  rt::Duration shed_age_;
  rt::StageId ingest_id_, polyhedron_id_, der_id_, graph_id_, planning_id_;

  // Edges, in pipeline order.
  rt::PolicyRing<ScanMessage> scans_;        // sensor → ingest
  rt::PolicyRing<ScanMessage> der_scans_;    // ingest → DER (frontier points of every scan)
  rt::PolicyRing<PeriodMessage> periods_;    // ingest → polyhedron
  rt::PolicyRing<PeriodMessage> coverage_;   // polyhedron → DER
  rt::PolicyRing<PeriodMessage> regions_;    // DER → graph
  rt::PolicyRing<GraphMessage> graphs_;      // graph → planning
  rt::PolicyRing<PoseMessage> poses_;        // ingest → planning
  rt::PolicyRing<GraphEdit> edits_;          // planning → graph (the planner's edits)
  PlanEdges plans_;
  // Scan points back to the sensor: lane 0 from the DER stage, where a scan's trip ends; lane
  // 1 from ingest, for the scans it sheds.
  PointBufferPool point_buffers_;
  HomeRoute home_;  // planning thread, but for request()
  bool home_changed_ = false;  // planning thread: the way home changed since the last plan
  rt::Doorbell ingest_bell_, polyhedron_bell_, der_bell_, graph_bell_, planning_bell_;
  StateSink* checkpoint_sink_ = nullptr;

  // Ingest stage only.
  OccupancyMap map_;
  MapSnapshots map_snapshots_;  // after map_: detaches from it first
  ScanMessage scan_;
  PeriodMessage next_period_;
  double last_period_time_ = -1e9;
  bool started_ = false;
  bool ingest_degraded_ = false;
  std::optional<Pose> last_pose_;  // of the last scan taken in (or the restored state's)
  double last_stamp_ = 0.0;
  std::optional<double> next_checkpoint_t_;
  // Polyhedron stage only.
  CoverageSampler sampler_;
  PeriodMessage poly_period_;
  bool polyhedron_degraded_ = false;
  // DER stage only.
  DerTracker ders_;
  ScanMessage der_scan_;
  PeriodMessage der_period_;
  bool der_degraded_ = false;
  rt::SnapshotPool<DerSet> der_snapshots_;  // the region sets handed to the graph stage
  rt::SnapshotPool<DerUpdate> der_updates_;  // the periods' lists of changed regions
  // Graph stage only.
  GraphMaintainer graph_;
  PolyhedronSet coverage_replica_;
  DerUpdate graph_changes_;  // the period's changes, with indices into coverage_replica_
  PeriodMessage graph_period_;
  std::uint64_t edits_applied_ = 0;
  bool relink_requested_ = false;
  std::shared_ptr<const TopologicalGraph> published_graph_;  // the last graph sent on
  rt::SnapshotPool<TopologicalGraph> graph_snapshots_;     // the graphs handed to planning
  // Planning stage only.
  GoalPlanner planner_;
  NearestFrontier sweep_;  // ExplorerParams::closing_sweep, as Explorer runs it
  bool sweeping_ = false;
  bool sweep_changed_ = false;  // the sweep's path changed since the last plan was sent
  bool sent_sweep_ = false;     // the last plan sent was the sweep's
  GraphReplica replica_;
  GraphMessage graph_message_;
  PoseMessage pose_;
  bool have_pose_ = false;
  bool have_graph_ = false;
  bool has_coverage_ = false;
  PlannerStatus status_ = PlannerStatus::Starting;
  std::vector<Eigen::Vector3d> sent_path_;
  std::uint64_t path_version_ = 0;
  std::string last_mode_;
  std::atomic<std::uint8_t> mode_code_{0};  // ModeCode of last_mode_, for stats() while running

  // Counters, written by the stages, read by stats() from anywhere.
  std::atomic<std::uint64_t> scans_planned_{0};
  std::atomic<std::uint64_t> shed_{0};         // scans skipped for age
  std::atomic<std::uint64_t> degraded_{0};     // messages handled with reduced work
  std::atomic<std::uint64_t> plans_out_{0};
  std::atomic<std::uint64_t> snapshots_{0};
  std::atomic<std::uint64_t> track_lost_{0};  // track samples beyond a period's room
  std::atomic<int> status_out_{0};
  std::atomic<int> coverage_nodes_{0};
  std::atomic<int> frontier_nodes_{0};
  std::atomic<bool> has_goal_{false};
  std::array<std::atomic<double>, 3> goal_{};

  // Last: joined before the state above goes.
  std::array<std::optional<rt::StageThread>, 5> threads_;
  std::atomic<bool> stopped_{false};
};

}  // namespace topex::daemon
