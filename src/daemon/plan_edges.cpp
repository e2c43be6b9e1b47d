#include "topex/daemon/plan_edges.hpp"

namespace topex::daemon {

namespace {
constexpr const char* kNames[kPlanReaders] = {"plans_fc", "plans_sim"};
}  // namespace

PlanEdges::PlanEdges(const DaemonConfig& config) {
  for (std::size_t i = 0; i < rings_.size(); ++i) {
    if (static_cast<PlanReader>(i) == PlanReader::Sensor && config.sensor != "sim") continue;
    rings_[i] = std::make_unique<rt::PolicyRing<PlanMessage>>(config.plans.capacity, config.plans.policy);
  }
}

void PlanEdges::push(PlanMessage&& message) {
  // Copies for all but the last reader with an edge, which takes the message itself.
  std::size_t last = rings_.size();
  while (last > 0 && !rings_[last - 1]) --last;
  for (std::size_t i = 0; i + 1 < last; ++i) {
    if (rings_[i]) rings_[i]->push(message);
  }
  if (last > 0) rings_[last - 1]->push(std::move(message));
}

bool PlanEdges::latest(PlanReader reader, PlanMessage& out) {
  const auto& ring = rings_[static_cast<std::size_t>(reader)];
  return ring && ring->try_pop(out);
}

void PlanEdges::appendStats(std::vector<RingStats>& rings) const {
  for (std::size_t i = 0; i < rings_.size(); ++i) {
    if (!rings_[i]) continue;
    const auto& r = *rings_[i];
    rings.push_back({kNames[i], r.pushed(), r.dropped(), r.capacity(), policyName(r.policy())});
  }
}

}  // namespace topex::daemon
