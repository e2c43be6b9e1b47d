#include "topex/planning/goal_planner.hpp"

#include "topex/planning/global_planner.hpp"
#include "topex/planning/local_planner.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>

namespace topex {

namespace {
constexpr double kSkipNearRobot = 0.8;  // m
// A repaired stretch rejoins the path this far past the trouble at least, so that the join is
// not one more sharp turn beside the same wall.
constexpr double kRejoinBeyond = 1.0;  // m
constexpr double kClearanceStep = 0.05;  // m, the resolution clearanceAt measures in

// The point of segment a–b nearest to p.
Eigen::Vector3d nearestOnSegment(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 const Eigen::Vector3d& p) {
  const Eigen::Vector3d ab = b - a;
  return a + std::clamp((p - a).dot(ab) / std::max(ab.squaredNorm(), 1e-12), 0.0, 1.0) * ab;
}

// The segment of `path` (at least two waypoints) nearest to p.
size_t nearestSegment(const std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p) {
  size_t best = 0;
  double best_d = std::numeric_limits<double>::infinity();
  for (size_t i = 0; i + 1 < path.size(); ++i) {
    const double d = (nearestOnSegment(path[i], path[i + 1], p) - p).norm();
    if (d < best_d) {
      best_d = d;
      best = i;
    }
  }
  return best;
}
}  // namespace

GoalPlanner::GoalPlanner(const ExplorerParams& params) : params_(params) {}

GoalPlanner::State GoalPlanner::state() const {
  return State{heading_,  heading_anchor_, have_anchor_,   goal_node_,
               goal_der_, goal_region_at_, mode_,          path_,
               failures_, detour_failed_,  repair_declined_at_};
}

void GoalPlanner::restore(const State& state) {
  heading_ = state.heading;
  heading_anchor_ = state.heading_anchor;
  have_anchor_ = state.have_anchor;
  goal_node_ = state.goal_node;
  goal_der_ = state.goal_der;
  goal_region_at_ = state.goal_region_at;
  mode_ = state.mode;
  path_ = state.path;
  failures_ = state.failures;
  detour_failed_ = state.detour_failed;
  repair_declined_at_ = state.repair_declined_at;
}

void GoalPlanner::plan(const Eigen::Vector3d& p, const OccupancyMap& map, GraphAccess& graph) {
  map_ = &map;
  access_ = &graph;
  if (coasting()) {
    if (coast(p)) {
      map_ = nullptr;
      access_ = nullptr;
      return;
    }
    clearGoal();
  }
  const bool valid = goalStillValid(p), blocked = pathBlocked(p);
  if (!valid || blocked) {
    bool ok = valid && replanToGoal(p);
    if (!ok) ok = chooseGoal(p, !valid && goalCovered());
    if (!ok && graph.graph().numNodes(NodeKind::Frontier) == 0 && graph.linkAllRegions()) {
      ok = chooseGoal(p);
    }
    if (!ok) clearGoal();
  } else if (mode_.starts_with("global")) {
    pickUpOnTheWay(p);
  }
  if (!path_.empty()) repairAhead(p);
  map_ = nullptr;
  access_ = nullptr;
}

void GoalPlanner::setGoal(int frontier_node) {
  const GraphNode* node = graph().node(frontier_node);
  assert(node != nullptr && node->kind == NodeKind::Frontier);
  goal_node_ = frontier_node;
  goal_der_ = node->der_id;
  goal_region_at_ = node->position;
}

void GoalPlanner::clearGoal() {
  path_.clear();
  goal_node_ = -1;
  goal_der_ = -1;
  mode_.clear();
}

void startPathAt(std::vector<Eigen::Vector3d>& path, const Eigen::Vector3d& p) {
  if (path.size() < 2) return;
  path.erase(path.begin(), path.begin() + static_cast<long>(nearestSegment(path, p)));
  path[0] = nearestOnSegment(path[0], path[1], p);
}

void GoalPlanner::trimPassed(const Eigen::Vector3d& p) {
  // The path then starts at the waypoint segment closest to p.
  if (path_.size() < 2) return;
  path_.erase(path_.begin(), path_.begin() + static_cast<long>(nearestSegment(path_, p)));
}

void GoalPlanner::startAt(const Eigen::Vector3d& p) { startPathAt(path_, p); }

void GoalPlanner::observe(const Eigen::Vector3d& p) {
  // ψ is the direction travelled over the last couple of metres, so hovering noise does not
  // flip it.
  if (!have_anchor_) {
    heading_anchor_ = p;
    have_anchor_ = true;
    return;
  }
  const Eigen::Vector3d moved = p - heading_anchor_;
  if (moved.norm() >= 2.0) {
    heading_ = moved.normalized();
    heading_anchor_ = p;
  }
}

Eigen::Vector3d GoalPlanner::viewpointOf(int frontier_node) const {
  // The link's A* path ends where the robot can be to see the region (its centroid, or a point
  // pulled out of the obstacle the centroid lies in).
  for (int other : graph().neighbours(frontier_node)) {
    if (std::optional<GraphEdge> e = graph().edge(other, frontier_node); e && !e->path.empty()) {
      return e->path.back();
    }
  }
  return graph().node(frontier_node)->position;
}

bool GoalPlanner::goalStillValid(const Eigen::Vector3d& p) const {
  if (goal_node_ < 0 || path_.empty()) return false;
  const GraphNode* node = graph().node(goal_node_);
  // The goal's frontier node is deleted once a coverage polyhedron contains its centroid.
  if (node == nullptr || node->kind != NodeKind::Frontier || node->der_id != goal_der_) return false;
  return (path_.back() - p).norm() > params_.goal_reached_distance;
}

bool GoalPlanner::segmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                            const Eigen::Vector3d& p) const {
  // Samples closer to the robot than kSkipNearRobot are where it already is: a robot that
  // drifted near a wall must still be able to fly away from it.
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / map_->resolution())));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(i) / samples);
    const double d = (q - p).norm();
    if (d < kSkipNearRobot) continue;
    if (!map_->isSphereClear(q, params_.path_check_radius, /*unknown_is_free=*/true)) return false;

  }
  return true;
}

bool GoalPlanner::legClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& p, bool unknown_is_free) const {
  // A new straight leg gets the planner's clearance, not the looser re-check's: a position
  // controller cuts the corners between legs, and a leg that grazes a wall leaves no room.
  if (!map_->isSegmentFree(a, b, unknown_is_free)) return false;
  const double length = (b - a).norm();
  const int samples = std::max(1, static_cast<int>(std::ceil(length / map_->resolution())));
  for (int i = 0; i <= samples; ++i) {
    const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(i) / samples);
    if ((q - p).norm() < 0.5 * params_.path.robot_radius) continue;  // where the robot is now
    if (!map_->isSphereClear(q, params_.path.robot_radius, /*unknown_is_free=*/true)) return false;
  }
  return !steepThroughUnknown(*map_, a, b, params_.path.unknown_max_slope_deg,
                              params_.path.body_radius, p, params_.path.body_range);
}

bool GoalPlanner::polylineClear(std::span<const Eigen::Vector3d> path, const Eigen::Vector3d& p,
                                const Eigen::Vector3d* from) const {
  const size_t lead = from != nullptr ? 1 : 0;
  const auto at = [&](size_t i) -> const Eigen::Vector3d& {
    return i < lead ? *from : path[i - lead];
  };
  const size_t n = path.size() + lead;
  for (size_t i = 1; i < n; ++i) {
    const Eigen::Vector3d& a = at(i - 1);
    const Eigen::Vector3d& b = at(i);
    if (!segmentClear(a, b, p)) return false;
    // A hop from where the robot hovers to its path's first point is where it already is: its
    // slope is the hover's jitter, and calling it a climb into the unknown held a robot beside
    // an unseen rock in place, re-planning every period (cave seed 3).
    if (i == 1 && (b - a).norm() < kSkipNearRobot) continue;
    // Climbs and descents need known space round the body (see CylinderAstarParams).
    if (steepThroughUnknown(*map_, a, b, params_.path.unknown_max_slope_deg,
                            params_.path.body_radius, p, params_.path.body_range)) {
      return false;
    }
  }
  return true;
}

bool GoalPlanner::flyable(const Path& path, const Eigen::Vector3d& p) const {
  // A path the re-check would call blocked at once would be re-planned every period, and the
  // robot would dither in place: such a path counts as no path.
  if (!path.found()) return false;
  return polylineClear(path.waypoints, p, &p);
}

const Path& GoalPlanner::search(const Eigen::Vector3d& p, const Eigen::Vector3d& goal) {
  cylinderAstar(*map_, p, goal, params_.path, astar_scratch_, searched_);
  return searched_;
}

void GoalPlanner::takeSearched(const Eigen::Vector3d& p) {
  if (params_.weave.half_period <= 0.0) {
    std::swap(path_, searched_.waypoints);  // both keep their storage
    return;
  }
  adoptPath(std::move(searched_.waypoints), p);
}

void GoalPlanner::adoptPath(std::vector<Eigen::Vector3d> path, const Eigen::Vector3d& p) {
  // The weave goes on the way the old path was going, so a new path does not turn it round.
  if (params_.weave.half_period <= 0.0) {
    path_ = std::move(path);
    return;
  }
  int climb = 0;
  if (!path_.empty() && std::abs(path_.front().z() - p.z()) > 0.05) {
    climb = path_.front().z() > p.z() ? 1 : -1;
  }
  path_ = weavePath(std::move(path), p, climb, *map_, params_.weave,
                    [&](const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
                      return map_->isSphereClear(b, params_.path.robot_radius, false) &&
                             legClear(a, b, p, /*unknown_is_free=*/false);
                    });
}

std::optional<GoalPlanner::Violation> GoalPlanner::tooCloseAhead(
    std::span<const Eigen::Vector3d> path, const Eigen::Vector3d& p, bool reversals) const {
  const double range = params_.path_repair_range;
  if (range <= 0.0) return std::nullopt;
  const double step = map_->resolution();
  std::optional<Violation> v;
  double arc = 0.0;
  // The path starts at the waypoint before the robot (trimPassed): the walk starts where the
  // robot is along its first segment, since the stretch behind it was flown.
  Eigen::Vector3d a = p;
  size_t first = 0;
  if (path.size() >= 2) {
    a = nearestOnSegment(path[0], path[1], p);
    first = 1;
  }
  for (size_t i = first; i < path.size(); ++i) {
    const Eigen::Vector3d& b = path[i];
    const double length = (b - a).norm();
    const int samples = std::max(1, static_cast<int>(std::ceil(length / step)));
    for (int k = 1; k <= samples; ++k) {
      const double u = static_cast<double>(k) / samples;
      const Eigen::Vector3d q = a + (b - a) * u;
      const double s = arc + length * u;
      if (!v) {
        if (s > range) return std::nullopt;
        if ((q - p).norm() < kSkipNearRobot) continue;  // where the robot already is
        // A reversal (a turn sharper than 90°) needs more room: the robot swings wide in it.
        const bool reversal =
            reversals && k == samples && i + 1 < path.size() && (b - a).dot(path[i + 1] - b) < 0.0;
        const double room =
            reversal ? params_.path_reversal_clearance : params_.path_repair_radius;
        if (!map_->isSphereClear(q, room, /*unknown_is_free=*/true)) {
          v = Violation{q, s, q, i};
        }
      } else if (s > v->at_arc + range) {
        return std::nullopt;  // no clear place to rejoin the path near it
      } else if (s >= v->at_arc + kRejoinBeyond &&
                 map_->isSphereClear(q, params_.path.robot_radius, /*unknown_is_free=*/true)) {
        v->resume = q;
        v->resume_index = k == samples ? i + 1 : i;
        return v;
      }
    }
    arc += length;
    a = b;
  }
  // Close to a wall up to the path's end: that is the goal's own place, which arriving at
  // settles.
  return std::nullopt;
}

double GoalPlanner::clearanceAt(const Eigen::Vector3d& q) const {
  // Steps up to the reversal clearance, the most any check here asks for.
  double clear = 0.0;
  for (double r = params_.path_check_radius; r <= params_.path_reversal_clearance + 1e-9;
       r += kClearanceStep) {
    if (!map_->isSphereClear(q, r, /*unknown_is_free=*/true)) break;
    clear = r;
  }
  return clear;
}

bool GoalPlanner::repairAhead(const Eigen::Vector3d& p) {
  const std::optional<Violation> v = tooCloseAhead(path_, p);
  if (!v) return false;
  if (repair_declined_at_ && (*repair_declined_at_ - v->at).norm() < params_.path_repair_radius) {
    return false;
  }
  const Path& detour = search(p, v->resume);
  if (detour.found()) {
    std::vector<Eigen::Vector3d> repaired = shortcut(detour.waypoints, p);
    if ((repaired.back() - v->resume).norm() > 1e-6) repaired.push_back(v->resume);
    double join_arc = 0.0;
    Eigen::Vector3d a = p;
    for (const Eigen::Vector3d& w : repaired) {
      join_arc += (w - a).norm();
      a = w;
    }
    repaired.insert(repaired.end(), path_.begin() + static_cast<long>(v->resume_index),
                    path_.end());
    // Better if the new stretch keeps its distance all the way to where it rejoins; or, where
    // the way on turns back whichever way it goes (a side passage left behind, so that the
    // repair is a sharp turn too), if it keeps the plain distance and turns with more room than
    // the old stretch had where it came too close (cave seed 13 grazed a wall past such a turn
    // the old stretch took 0.65 m from it, where the repair's turned at 0.75 m).
    const auto keptBeforeJoin = [&](const std::optional<Violation>& left) {
      return !left || left->at_arc > join_arc;
    };
    const std::optional<Violation> left = tooCloseAhead(repaired, p);
    bool better = keptBeforeJoin(left);
    if (!better && keptBeforeJoin(tooCloseAhead(repaired, p, /*reversals=*/false))) {
      better = clearanceAt(left->at) > clearanceAt(v->at) + kClearanceStep / 2;
    }
    if (better && polylineClear(repaired, p, &p)) {
      path_ = std::move(repaired);
      repair_declined_at_.reset();
      return true;
    }
  }
  repair_declined_at_ = v->at;
  return false;
}

bool GoalPlanner::pathBlocked(const Eigen::Vector3d& p) const {
  if (path_.empty()) return false;
  return !polylineClear(path_, p, &p);
}

std::vector<Eigen::Vector3d> GoalPlanner::shortcut(std::vector<Eigen::Vector3d> path,
                                                const Eigen::Vector3d& p) const {
  // Greedy line of sight: joining edge paths end to end leaves detours and reversals (back to a
  // node, then on) that a position controller would cut across.
  if (path.size() < 3) return path;
  std::vector<Eigen::Vector3d> out{path.front()};
  size_t i = 0;
  while (i + 1 < path.size()) {
    size_t j = path.size() - 1;
    while (j > i + 1 && !legClear(path[i], path[j], p, /*unknown_is_free=*/true)) --j;
    out.push_back(path[j]);
    i = j;
  }
  return out;
}

bool GoalPlanner::goalCovered() const {
  if (goal_node_ < 0 || path_.empty()) return false;
  const GraphNode* node = graph().node(goal_node_);
  return node == nullptr || node->kind != NodeKind::Frontier || node->der_id != goal_der_;
}

bool GoalPlanner::coast(const Eigen::Vector3d& p) {
  // Over at the place, when the way there is blocked, or when a region appears near it (then
  // that region is the goal).
  if (path_.empty() || (path_.back() - p).norm() <= params_.goal_reached_distance) return false;
  if (pathBlocked(p)) return false;
  continueToward(p, path_.back());
  return true;
}

bool GoalPlanner::chooseGoal(const Eigen::Vector3d& p, bool goal_covered) {
  // A goal that was reached (or abandoned) without its region being covered would be chosen
  // again forever; give it up.
  if (goal_der_ >= 0 && !path_.empty() && (path_.back() - p).norm() <= params_.goal_reached_distance) {
    if (const std::optional<int> node = graph().frontierNodeOfDer(goal_der_)) {
      // Unless the region moved on since it was chosen: the frontier points seen on the way
      // there merged into it (a tunnel's far end seen further on), and the viewpoint chosen for
      // the old region says nothing of the new one, which is then chosen afresh.
      const GraphNode* region = graph().node(*node);
      const bool moved =
          (region->position - goal_region_at_).norm() > params_.region_moved_distance;
      if (!moved) access_->giveUp(goal_der_);
    }
  }
  const bool had_goal = goal_node_ >= 0 && !path_.empty();
  const Eigen::Vector3d old_goal = had_goal ? path_.back() : p;
  goal_node_ = -1;
  goal_der_ = -1;
  detour_failed_.clear();
  if (access_->currentNode() < 0) return false;
  // The goal's region was covered before the robot got there, and the frontier moved on: keep
  // the intent and follow it (a dead-end's end wall, the far part of a hall), instead of letting
  // Eq. (1) swing the robot back and forth between two far frontiers.
  if (had_goal && (old_goal - p).norm() > params_.goal_reached_distance && continueToward(p, old_goal)) {
    return true;
  }
  // No successor yet: the frontier beyond a covered goal is often seen again a few metres on.
  if (goal_covered && params_.coast_to_covered_goal &&
      (old_goal - p).norm() > params_.goal_reached_distance &&
      !pathBlocked(p)) {
    mode_ = "coast";
    return true;
  }
  if (planLocal(p)) return true;
  return planGlobal(p);
}

bool GoalPlanner::continueToward(const Eigen::Vector3d& p, const Eigen::Vector3d& old_goal) {
  int best = -1;
  double best_d = params_.goal_continuation_radius;
  for (int id : graph().nodesOfKind(NodeKind::Frontier)) {
    const double d = (graph().node(id)->position - old_goal).norm();
    if (d <= best_d) {
      best_d = d;
      best = id;
    }
  }
  if (best < 0) return false;
  if (!flyable(search(p, viewpointOf(best)), p)) return false;
  setGoal(best);
  takeSearched(p);
  mode_ = "local";
  return true;
}

bool GoalPlanner::pickUpOnTheWay(const Eigen::Vector3d& p) {
  // Eq. (2) sends the robot to the best region anywhere; flying past a smaller one close to its
  // route means coming all the way back for it later, the back-and-forth the method is meant to
  // avoid. A region in reach and nearer than the goal is explored on the way.
  if (params_.detour_radius <= 0.0) return false;
  const double to_goal = (path_.back() - p).norm();
  std::vector<std::pair<double, int>> near;
  for (int id : graph().nodesOfKind(NodeKind::Frontier)) {
    if (id == goal_node_ || detour_failed_.contains(id)) continue;
    const double d = (viewpointOf(id) - p).norm();
    if (d <= params_.detour_radius && d < to_goal) near.emplace_back(d, id);
  }
  if (near.empty()) return false;
  // One search a period, the nearest first: an A* that fails fills its whole cylinder, and a
  // period that tried every candidate took over a second.
  const int id = std::min_element(near.begin(), near.end())->second;
  if (!flyable(search(p, viewpointOf(id)), p)) {
    // Not reachable from here is no reason to give the region up: it may be the far side of a
    // wall the route runs along. Tried again on the next route.
    detour_failed_.insert(id);
    return false;
  }
  setGoal(id);
  takeSearched(p);
  mode_ = "local";
  return true;
}

bool GoalPlanner::planLocal(const Eigen::Vector3d& p) {
  // Eq. (1) among the frontier nodes attached to the current coverage node; a candidate the
  // robot cannot reach from where it is now is set aside and the next best tried.
  for (int attempt = 0; attempt < 4; ++attempt) {
    const std::optional<FrontierChoice> choice =
        selectLocalFrontier(graph(), access_->currentNode(), p, heading_, params_.local);
    if (!choice) return false;
    if (flyable(search(p, viewpointOf(choice->node)), p)) {
      setGoal(choice->node);
      takeSearched(p);
      mode_ = "local";
      return true;
    }
    setAside(choice->node);
  }
  return false;
}

void GoalPlanner::setAside(int frontier_node) {
  // Unreachable from here and now: off the graph until its region changes or a new coverage
  // node links it again; given up for good after repeated failures.
  const int der = graph().node(frontier_node)->der_id;
  if (++failures_[der] >= params_.max_goal_failures) access_->giveUp(der);
  access_->removeNode(frontier_node);
}

bool GoalPlanner::planGlobal(const Eigen::Vector3d& p) {
  // Dead end: Eq. (2) picks the goal, Alg. 3 plans to it through uncertainty.
  for (int attempt = 0; attempt < 6; ++attempt) {
    const std::optional<FrontierChoice> choice = selectGlobalFrontierAlongGraph(graph(), p, access_->currentNode(), params_.global.gamma);
    if (!choice) return false;
    if (routeTo(p, choice->node)) return true;
    setAside(choice->node);
  }
  return false;
}

bool GoalPlanner::routeTo(const Eigen::Vector3d& p, int frontier_node) {
  for (int attempt = 0; attempt < 4; ++attempt) {
    GraphPath route =
        planThroughUncertainty(graph(), *map_, access_->currentNode(), frontier_node, params_.global);
    if (!route.found()) return false;
    // Join the robot to the route: straight onto the farthest of its first waypoints in plain
    // sight through known space, so a robot already past the first node does not fly back to
    // it; else by A* to the first node (within a coverage spacing or so of it).
    std::vector<Eigen::Vector3d> waypoints{p};
    std::size_t join = route.waypoints.size();
    for (std::size_t k = 0; k < route.waypoints.size(); ++k) {
      const Eigen::Vector3d& w = route.waypoints[k];
      if ((w - p).norm() > params_.goal_continuation_radius) break;
      if (legClear(p, w, p, /*unknown_is_free=*/false)) join = k;
    }
    if (join == route.waypoints.size()) {
      Path lead =
          cylinderAstar(*map_, p, graph().node(access_->currentNode())->position, params_.path);
      if (lead.found()) waypoints = std::move(lead.waypoints);
      join = 0;
    }
    for (std::size_t k = join; k < route.waypoints.size(); ++k) {
      const Eigen::Vector3d& w = route.waypoints[k];
      if ((w - waypoints.back()).norm() > 1e-6) waypoints.push_back(w);
    }
    waypoints = shortcut(std::move(waypoints), p);
    if (!polylineClear(waypoints, p)) {
      // An edge checked when it was made may have been closed off by what was seen since: such
      // edges leave the graph and the route is planned again. A route blocked elsewhere (the
      // lead-in, a fresh shortcut) is not retried.
      bool removed_edge = false;
      for (size_t k = 0; k + 1 < route.nodes.size(); ++k) {
        const std::optional<GraphEdge> e = graph().edge(route.nodes[k], route.nodes[k + 1]);
        if (e && !polylineClear(e->path, p)) {
          access_->removeEdge(route.nodes[k], route.nodes[k + 1]);
          removed_edge = true;
        }
      }
      if (removed_edge) continue;
      return false;
    }
    setGoal(frontier_node);
    adoptPath(std::move(waypoints), p);
    mode_ = route.shortcuts > 0 ? "global-uncertain" : "global";
    return true;
  }
  return false;
}

bool GoalPlanner::replanToGoal(const Eigen::Vector3d& p) {
  // The goal stands; only the way there is blocked. Keeping the goal is the point of the
  // method's high-level intents: no flip-flopping between goals as the robot moves.
  if (mode_ == "local") {
    if (!flyable(search(p, viewpointOf(goal_node_)), p)) return false;
    takeSearched(p);
    return true;
  }
  return access_->currentNode() >= 0 && routeTo(p, goal_node_);
}

}  // namespace topex
