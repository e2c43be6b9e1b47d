#pragma once
// What travels on the daemon's ring edges: a scan with the pose it was taken at, and the plan
// made from it, each carrying the scan's sensor timestamp for the deadline monitor.

#include "topex/mapping/scan.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex_rt/clock.hpp"

#include <cstdint>

namespace topex::daemon {

// One sensor update for the planner.
struct ScanMessage {
  Scan scan;
  Pose pose;               // vehicle pose when the scan was taken (ENU)
  rt::TimePoint stamp{};   // sensor timestamp on the pipeline's clock
  std::uint64_t seq = 0;   // per source, from 0
};

// The planner's answer to one scan.
struct PlanMessage {
  PlanOutput plan;
  Pose pose;                      // the pose of the scan it was planned from
  rt::TimePoint origin{};         // that scan's sensor timestamp
  std::uint64_t scan_seq = 0;
  // Increments whenever plan.path changes, so that a reader behind a keep-latest edge, which
  // may never see the message whose path_changed was set, still knows to follow the new path.
  std::uint64_t path_version = 0;
};

}  // namespace topex::daemon
