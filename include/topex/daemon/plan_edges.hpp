#pragma once
// The pipeline's outgoing edges: one keep-latest ring per plan reader, the sensor's only when
// the built-in simulator is there to fly the plans (a network sensor reads none, and an edge
// nobody drains would count every plan as dropped).

#include "topex/daemon/daemon_config.hpp"
#include "topex/daemon/messages.hpp"
#include "topex/daemon/pipeline.hpp"
#include "topex_rt/overflow_policy.hpp"

#include <array>
#include <memory>
#include <vector>

namespace topex::daemon {

class PlanEdges {
 public:
  explicit PlanEdges(const DaemonConfig& config);

  // From the planning thread: the plan to every reader's edge.
  void push(PlanMessage&& message);
  // From the reader's thread; false when nothing new (or the reader has no edge).
  bool latest(PlanReader reader, PlanMessage& out);
  // Appends "plans_fc" (and "plans_sim") to `rings`.
  void appendStats(std::vector<RingStats>& rings) const;

 private:
  std::array<std::unique_ptr<rt::PolicyRing<PlanMessage>>, kPlanReaders> rings_;
};

}  // namespace topex::daemon
