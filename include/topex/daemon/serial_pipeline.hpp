#pragma once
// The serial baseline: every scan goes through one ring to one planning thread that runs the
// whole Explorer::step on it, and the plan goes out through keep-latest rings. The staged
// pipeline of DESIGN.md is measured against this.

#include "topex/daemon/checkpoint.hpp"
#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex/daemon/plan_edges.hpp"
#include "topex/daemon/home_route.hpp"
#include "topex/planning/explorer.hpp"
#include "topex_rt/clock.hpp"
#include "topex_rt/deadline_monitor.hpp"
#include "topex_rt/doorbell.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/stage_thread.hpp"

#include <array>
#include <atomic>
#include <memory>
#include <optional>
#include <string>

namespace topex::daemon {

// One planning thread running the whole Explorer per scan; the latency benchmark's baseline.
class SerialPipeline final : public Pipeline, public CheckpointedPipeline {
 public:
  // `monitor` must have a stage named "planning"; it, the clock and the config outlive this.
  // `t0` is the time the planner's clock (seconds, as Explorer::step takes it) starts from.
  SerialPipeline(const ExplorerParams& explorer, const DaemonConfig& config, const rt::Clock& clock,
                 rt::DeadlineMonitor& monitor, rt::TimePoint t0);
  ~SerialPipeline() override;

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
  std::optional<ExplorerState> finalState() override;

  // The planner, for reading its map and graph after stop().
  const Explorer& explorer() const { return explorer_; }

 private:
  bool step();  // the planning thread's loop body: false when no scan waits
  void publish(const PlanOutput& plan, const ScanMessage& scan);
  void offerCheckpoint(const Pose& pose, double t);

  const DaemonConfig& config_;
  const rt::Clock& clock_;
  rt::DeadlineMonitor& monitor_;
  rt::StageId stage_;
  rt::TimePoint t0_;
  rt::Duration shed_age_;

  Explorer explorer_;
  rt::PolicyRing<ScanMessage> scans_;
  PlanEdges plans_;
  PointBufferPool point_buffers_;  // scan points back to the sensor from the planning thread
  HomeRoute home_;  // planning thread, but for request()
  rt::Doorbell bell_;

  StateSink* checkpoint_sink_ = nullptr;

  // Planning thread only.
  ScanMessage current_;
  std::optional<Pose> last_pose_;  // of the last scan planned on (or the restored state's)
  double last_stamp_ = 0.0;
  std::optional<double> next_checkpoint_t_;
  std::uint64_t path_version_ = 0;
  std::string last_mode_;
  std::atomic<std::uint8_t> mode_code_{0};  // ModeCode of last_mode_, for stats() while running

  // Written by the planning thread, read by stats() from anywhere.
  std::atomic<std::uint64_t> scans_planned_{0};
  std::atomic<std::uint64_t> shed_{0};
  std::atomic<std::uint64_t> plans_out_{0};
  std::atomic<int> status_{0};
  std::atomic<int> coverage_nodes_{0};
  std::atomic<int> frontier_nodes_{0};
  std::atomic<bool> has_goal_{false};
  std::array<std::atomic<double>, 3> goal_{};

  std::optional<rt::StageThread> thread_;  // last: joined before the state above goes
  std::atomic<bool> stopped_{false};
};

}  // namespace topex::daemon
