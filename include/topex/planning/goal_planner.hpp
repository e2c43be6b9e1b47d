#pragma once
// The planning stage: keeps the current goal while it stands, else picks one among the frontier
// nodes by Eq. (1) or, at a dead end, Eq. (2), and plans the path to it (cylinder A* locally,
// Alg. 3 through uncertainty globally).

#include "topex/graph/cylinder_astar.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/explorer_params.hpp"
#include "topex/planning/graph_access.hpp"

#include <Eigen/Core>

#include <map>
#include <optional>
#include <set>
#include <span>
#include <string>
#include <vector>

namespace topex {

// `path` from where the robot at p is on it: the waypoints it passed dropped, the first moved to
// its place on the first leg. A checkpoint's path starts at the waypoint the robot had passed
// before the checkpoint, which a vehicle handed the path after a restart would fly back to.
void startPathAt(std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p);

class GoalPlanner {
 public:
  // Everything plan() carries from one period to the next, for a checkpoint: the exploration
  // direction, the goal and its path, and the regions that failed.
  struct State {
    Eigen::Vector3d heading = Eigen::Vector3d::Zero();
    Eigen::Vector3d heading_anchor = Eigen::Vector3d::Zero();
    bool have_anchor = false;
    int goal_node = -1;
    int goal_der = -1;
    Eigen::Vector3d goal_region_at = Eigen::Vector3d::Zero();  // its centroid when chosen
    std::string mode;
    std::vector<Eigen::Vector3d> path;
    std::map<int, int> failures;
    std::set<int> detour_failed;
    std::optional<Eigen::Vector3d> repair_declined_at;
  };

  explicit GoalPlanner(const ExplorerParams& params);

  State state() const;
  // Continues from `state` (a checkpoint's): the goal is kept, and checked again on the next
  // plan() against the graph and map restored with it, as every period checks it.
  void restore(const State& state);

  // Every pose: ψ, the exploration direction Eq. (1) prefers.
  void observe(const Eigen::Vector3d& p);
  // One planning period at p on `map` and the graph behind `graph`.
  void plan(const Eigen::Vector3d& p, const OccupancyMap& map, GraphAccess& graph);
  // Drops the waypoints the robot has already passed.
  void trimPassed(const Eigen::Vector3d& p);
  // startPathAt on the planner's own path.
  void startAt(const Eigen::Vector3d& p);

  bool hasGoal() const { return goal_node_ >= 0 || coasting(); }
  const std::vector<Eigen::Vector3d>& path() const { return path_; }
  const std::string& mode() const { return mode_; }

 private:
  bool goalStillValid(const Eigen::Vector3d& p) const;
  void setGoal(int frontier_node);
  bool coasting() const { return mode_ == "coast"; }
  bool goalCovered() const;  // the goal's frontier node is gone or now another region's
  // One period of coasting (ExplorerParams::coast_to_covered_goal); false when it is over.
  bool coast(const Eigen::Vector3d& p);
  bool pathBlocked(const Eigen::Vector3d& p) const;
  // ExplorerParams::path_repair_range: re-plans the stretch ahead that came too close to a
  // wall, keeping the goal and the rest of the path. False when nothing needed it or no
  // better stretch was found.
  bool repairAhead(const Eigen::Vector3d& p);
  struct Violation {
    Eigen::Vector3d at;       // the first sample too close to a wall
    double at_arc = 0.0;      // m along the path from p
    Eigen::Vector3d resume;   // the first sample after it with the planning clearance
    size_t resume_index = 0;  // path[resume_index…] follow resume
  };
  // m, the largest sphere round q clear of walls, from path_check_radius to
  // path_reversal_clearance (0 when even the first is not)
  double clearanceAt(const Eigen::Vector3d& q) const;
  // With `reversals` false every sample is held to path_repair_radius alone.
  std::optional<Violation> tooCloseAhead(std::span<const Eigen::Vector3d> path,
                                         const Eigen::Vector3d& p, bool reversals = true) const;
  Eigen::Vector3d viewpointOf(int frontier_node) const;
  bool flyable(const Path& path, const Eigen::Vector3d& p) const;
  // Cylinder A* from p to `goal` on the planner's own scratch, into `searched_`: once they have
  // held the largest search, a search allocates nothing.
  const Path& search(const Eigen::Vector3d& p, const Eigen::Vector3d& goal);
  // The searched path becomes the goal's path; the two vectors swap storage, so neither
  // allocates once both have held the longest path.
  void takeSearched(const Eigen::Vector3d& p);
  // Makes `path` the planner's, woven (ExplorerParams::weave) from the robot at p.
  void adoptPath(std::vector<Eigen::Vector3d> path, const Eigen::Vector3d& p);
  bool legClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p,
                bool unknown_is_free) const;
  // `from`, when given, is the polyline's first point, ahead of `path`: the re-check of the
  // path from where the robot is, without a copy of the path each period.
  bool polylineClear(std::span<const Eigen::Vector3d> path, const Eigen::Vector3d& p,
                     const Eigen::Vector3d* from = nullptr) const;
  bool segmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& p) const;
  std::vector<Eigen::Vector3d> shortcut(std::vector<Eigen::Vector3d> path,
                                        const Eigen::Vector3d& p) const;
  bool chooseGoal(const Eigen::Vector3d& p, bool goal_covered = false);
  bool continueToward(const Eigen::Vector3d& p, const Eigen::Vector3d& old_goal);
  bool planLocal(const Eigen::Vector3d& p);
  bool pickUpOnTheWay(const Eigen::Vector3d& p);
  bool planGlobal(const Eigen::Vector3d& p);
  bool routeTo(const Eigen::Vector3d& p, int frontier_node);
  bool replanToGoal(const Eigen::Vector3d& p);
  void setAside(int frontier_node);
  void clearGoal();

  ExplorerParams params_;

  // Set for the duration of plan(): what this period plans on.
  const OccupancyMap* map_ = nullptr;
  GraphAccess* access_ = nullptr;
  const TopologicalGraph& graph() const { return access_->graph(); }

  Eigen::Vector3d heading_ = Eigen::Vector3d::Zero();  // ψ, current exploration direction
  Eigen::Vector3d heading_anchor_ = Eigen::Vector3d::Zero();
  bool have_anchor_ = false;

  int goal_node_ = -1;  // frontier node being flown to, -1 = none
  int goal_der_ = -1;
  Eigen::Vector3d goal_region_at_ = Eigen::Vector3d::Zero();  // its centroid when chosen
  std::string mode_;
  std::vector<Eigen::Vector3d> path_;
  std::map<int, int> failures_;  // DER → times no path to it was found
  std::set<int> detour_failed_;  // frontier nodes found out of reach as detours on this route
  CylinderAstarScratch astar_scratch_;
  Path searched_;  // the last search's path
  // Where the last repair that found nothing better was: not tried again there every period.
  std::optional<Eigen::Vector3d> repair_declined_at_;
};

}  // namespace topex
