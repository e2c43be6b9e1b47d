#pragma once
// The pipeline's outgoing edges: one keep-latest ring per plan reader, the sensor's only when
// the built-in simulator is there to fly the plans (a network sensor reads none, and an edge
// nobody drains would count every plan as dropped).
//
// The plan's path goes by reference into a buffer of a fixed pool (rt::SnapshotPool, as the
// region sets and graphs go down the chain), not by copy. A copy of the path in each message
// allocated on the planning thread once for the message and once per reader's ring slot (the
// rings construct in place and destroy on pop, so a slot keeps no capacity), at scan rate, and
// freed the previous path on each reader's thread. Why not a fixed-capacity path in the message:
// nothing bounds a path's length (a global route through the graph is as long as the mine), so a
// capacity would have to truncate, and the FC link and the simulator would fly a prefix they
// took for the whole plan; and it would make every ring slot as large as the longest route. A
// pooled buffer holds any path; it allocates only when a path is longer than any it held before
// (counted, `grown`) or when every buffer is held (counted, `copied`; the bound below says why
// that does not happen).

#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/messages.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex_rt/overflow_policy.hpp"
#include "topex_rt/snapshot_pool.hpp"

#include <array>
#include <atomic>
#include <memory>
#include <vector>

namespace topex::daemon {

class PlanEdges {
 public:
  // Waypoints each path buffer holds from start-up: over ten times the longest plan (after the
  // line-of-sight shortcut) of 900 s lock-step runs of the cave, mine and tunnel, seeds 1, 2 and
  // 11 (20 waypoints); a longer path grows its buffer once, counted.
  static constexpr std::size_t kReservedWaypoints = 256;

  explicit PlanEdges(const DaemonConfig& config);

  // From the planning thread: `path` as the readers will hold it. The last path shared again
  // when equal, else a free buffer refreshed by assignment (keeps its capacity).
  std::shared_ptr<const PlanPath> share(const PlanPath& path);
  // From the planning thread: the plan to every reader's edge.
  void push(PlanMessage&& message);
  // From the reader's thread; false when nothing new (or the reader has no edge).
  bool latest(PlanReader reader, PlanMessage& out);
  // Appends "plans_fc" (and "plans_sim") to `rings`.
  void appendStats(std::vector<RingStats>& rings) const;
  // Any thread.
  PlanPathStats pathStats() const;

 private:
  std::array<std::unique_ptr<rt::PolicyRing<PlanMessage>>, kPlanReaders> rings_;
  rt::SnapshotPool<PlanPath> paths_;           // planning thread
  std::shared_ptr<const PlanPath> last_path_;  // planning thread: the last one shared
  std::atomic<std::uint64_t> reshared_{0}, refreshed_{0}, grown_{0}, copied_{0};
  std::atomic<std::size_t> longest_{0};
};

}  // namespace topex::daemon
