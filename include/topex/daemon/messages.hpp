#pragma once
// What travels on the daemon's ring edges: a scan with the pose it was taken at, and the plan
// made from it, each carrying the scan's sensor timestamp for the deadline monitor.

#include "topex/mapping/scan.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex_rt/clock.hpp"

#include <cstdint>
#include <memory>
#include <optional>
#include <string>
#include <vector>

namespace topex::daemon {

// One sensor update for the planner.
struct ScanMessage {
  Scan scan;
  Pose pose;               // vehicle pose when the scan was taken (ENU)
  rt::TimePoint stamp{};   // sensor timestamp on the pipeline's clock
  std::uint64_t seq = 0;   // per source, from 0
};

// The planner's mode as a number: a message carries it instead of the planner's string
// ("global-uncertain" is past the short-string buffer, so copying it allocated), and the thread
// that plans publishes it in an atomic for stats() read from any thread while running.
enum class ModeCode : std::uint8_t { None = 0, Local, Global, GlobalUncertain, Coast, Home, Other, Sweep };
ModeCode modeCode(const std::string& mode) noexcept;
const char* modeName(ModeCode code) noexcept;  // "" for None

// A plan's waypoints from the vehicle's position on; empty = hold.
using PlanPath = std::vector<Eigen::Vector3d>;

// The planner's answer to one scan. The path is shared, not copied: it is one of PlanEdges'
// buffers, which the planning thread writes only while no reader holds it (plan_edges.hpp).
struct PlanMessage {
  PlannerStatus status = PlannerStatus::Starting;
  std::shared_ptr<const PlanPath> path;  // null reads as an empty path
  bool path_changed = false;             // the path differs from the previous plan's
  std::optional<Eigen::Vector3d> goal;   // where the path ends, if anywhere
  ModeCode mode = ModeCode::None;
  Pose pose;                      // the pose of the scan it was planned from
  rt::TimePoint origin{};         // that scan's sensor timestamp
  std::uint64_t scan_seq = 0;
  // Increments whenever the path changes, so that a reader behind a keep-latest edge, which
  // may never see the message whose path_changed was set, still knows to follow the new path.
  std::uint64_t path_version = 0;

  const PlanPath& waypoints() const noexcept {
    static const PlanPath kNone;
    return path ? *path : kNone;
  }
};

}  // namespace topex::daemon
