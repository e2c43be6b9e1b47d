#pragma once
// The daemon's view of a planning pipeline: scans in, plans out, stats. The serial baseline
// (one planning thread) and a staged pipeline (one thread per stage) both implement it, so the
// daemon and the latency benchmark can run either.

#include "topex/daemon/messages.hpp"
#include "topex/daemon/point_buffers.hpp"
#include "topex/mapping/map_snapshots.hpp"
#include "topex_rt/stage_thread.hpp"

#include <cstdint>
#include <optional>
#include <string>
#include <vector>

namespace topex::daemon {

// Who takes plans off the pipeline; each reader has its own single-consumer edge.
enum class PlanReader : std::uint8_t { FcLink = 0, Sensor = 1 };
inline constexpr std::size_t kPlanReaders = 2;

// One ring edge's counters.
struct RingStats {
  std::string name;
  std::uint64_t pushed = 0;
  std::uint64_t drops = 0;  // rejected, discarded or skipped: never delivered
  std::size_t capacity = 0;
  std::string policy;
};

// The plan paths' buffers (plan_edges.hpp): how many, the waypoints each holds from start-up,
// plans that sent the last path again, that refreshed a free buffer, that grew one (allocated),
// and that found none free (allocated a copy); the most waypoints a plan held.
struct PlanPathStats {
  std::size_t buffers = 0;
  std::size_t reserved_waypoints = 0;
  std::uint64_t reshared = 0;
  std::uint64_t refreshed = 0;
  std::uint64_t grown = 0;
  std::uint64_t copied = 0;
  std::size_t longest = 0;
};

// What the pipeline did. Counters are live; the exploration fields are complete after stop().
struct PipelineStats {
  std::string kind;                 // "serial", "staged"
  std::uint64_t scans_in = 0;       // push calls
  std::uint64_t scans_planned = 0;  // scans the planner stepped on
  std::uint64_t shed = 0;           // scans skipped on purpose because they were too old
  std::uint64_t degraded = 0;       // messages handled with less work (thinned, fewer rays)
  std::uint64_t plans_out = 0;
  std::vector<RingStats> rings;
  std::vector<rt::StageThreadApplied> threads;
  // Exploration state as of the last planner step.
  std::string status = "starting";  // starting | exploring | complete
  std::string mode;
  std::optional<Eigen::Vector3d> goal;
  int graph_nodes = 0;
  int graph_edges = -1;  // -1 until stop(): counting walks every edge
  int coverage_nodes = 0;
  int frontier_nodes = 0;
  double known_volume_m3 = -1.0;  // the map's known free volume; -1 until stop()
  // Scan point buffers (point_buffers.hpp): how many, the points each holds, how often the
  // sensor found one waiting and how often none (it then allocated).
  std::size_t point_buffers = 0;
  std::size_t point_buffer_points = 0;
  std::uint64_t point_buffer_takes = 0;
  std::uint64_t point_buffer_misses = 0;
  PlanPathStats plan_paths;
  // The staged pipeline's map snapshots (map_snapshots.hpp); absent for the serial one.
  std::optional<MapSnapshotStats> map_snapshots;
};

class Pipeline {
 public:
  virtual ~Pipeline() = default;

  // Starts the threads. Call once.
  virtual void start() = 0;
  // Stops and joins every thread; a message in flight is finished first. Safe to repeat.
  virtual void stop() = 0;
  // From the sensor thread only. Never blocks; false when the edge refused it (counted).
  virtual bool pushScan(ScanMessage&& message) = 0;
  // From the sensor's constructor, before start(): the most points a scan of it holds, so that
  // the recycled point buffers are reserved to that now rather than grown on the stage threads.
  virtual void reservePointBuffers(std::size_t points) { (void)points; }
  // From the sensor thread: a recycled empty point buffer into `out` (which holds no storage),
  // or false when none is back yet (the sensor then allocates; counted).
  virtual bool takePointBuffer(PointBuffer& out) {
    (void)out;
    return false;
  }
  // From one thread (the daemon's main loop): fly home to `home` over the topological graph
  // instead of exploring, or (nullopt) explore again. Never blocks.
  virtual void requestHome(const std::optional<Eigen::Vector3d>& home) = 0;
  // The newest plan for `reader` not yet taken, if any. Each reader from one thread only.
  virtual bool latestPlan(PlanReader reader, PlanMessage& out) = 0;
  // Any thread.
  virtual PipelineStats stats() const = 0;
};

const char* statusName(PlannerStatus status) noexcept;

}  // namespace topex::daemon
