#include "topex/peers/gb_planner.hpp"

#include "topex/planning/path_safety.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <limits>
#include <numeric>
#include <queue>

namespace topex {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();
constexpr double kDeg = M_PI / 180.0;

double polylineLength(const Eigen::Vector3d& a, const std::vector<Eigen::Vector3d>& via,
                      const Eigen::Vector3d& b) {
  double length = 0.0;
  Eigen::Vector3d from = a;
  for (const Eigen::Vector3d& w : via) {
    length += (w - from).norm();
    from = w;
  }
  return length + (b - from).norm();
}

// The first `length` metres of a polyline.
std::vector<Eigen::Vector3d> truncate(const std::vector<Eigen::Vector3d>& path, double length) {
  std::vector<Eigen::Vector3d> out;
  if (path.empty()) return out;
  out.push_back(path.front());
  double left = length;
  for (size_t i = 1; i < path.size(); ++i) {
    const double d = (path[i] - path[i - 1]).norm();
    if (d >= left) {
      if (d > 1e-9) out.push_back(path[i - 1] + (path[i] - path[i - 1]) * (left / d));
      return out;
    }
    left -= d;
    out.push_back(path[i]);
  }
  return out;
}

}  // namespace

// ---- graph helpers ---------------------------------------------------------------------------

int RoadGraph::addVertex(const Eigen::Vector3d& p) {
  vertices.push_back(p);
  edges.emplace_back();
  return size() - 1;
}

void RoadGraph::addEdge(int a, int b, std::vector<Eigen::Vector3d> via) {
  const double length = polylineLength(vertices[static_cast<size_t>(a)], via,
                                       vertices[static_cast<size_t>(b)]);
  std::vector<Eigen::Vector3d> back(via.rbegin(), via.rend());
  edges[static_cast<size_t>(a)].push_back({b, length, std::move(via)});
  edges[static_cast<size_t>(b)].push_back({a, length, std::move(back)});
}

void RoadGraph::removeEdge(int a, int b) {
  std::erase_if(edges[static_cast<size_t>(a)], [&](const Edge& e) { return e.to == b; });
  std::erase_if(edges[static_cast<size_t>(b)], [&](const Edge& e) { return e.to == a; });
}

ShortestPaths dijkstra(const RoadGraph& graph, int source) {
  const size_t n = graph.vertices.size();
  ShortestPaths out{std::vector<double>(n, kInf), std::vector<int>(n, -1)};
  if (source < 0 || static_cast<size_t>(source) >= n) return out;
  using Entry = std::pair<double, int>;
  std::priority_queue<Entry, std::vector<Entry>, std::greater<>> open;
  out.distance[static_cast<size_t>(source)] = 0.0;
  open.push({0.0, source});
  while (!open.empty()) {
    const auto [d, v] = open.top();
    open.pop();
    if (d > out.distance[static_cast<size_t>(v)]) continue;
    for (const RoadGraph::Edge& e : graph.edges[static_cast<size_t>(v)]) {
      const double nd = d + e.length;
      if (nd < out.distance[static_cast<size_t>(e.to)]) {
        out.distance[static_cast<size_t>(e.to)] = nd;
        out.parent[static_cast<size_t>(e.to)] = v;
        open.push({nd, e.to});
      }
    }
  }
  return out;
}

std::vector<int> treePath(const ShortestPaths& paths, int v) {
  std::vector<int> out;
  if (v < 0 || static_cast<size_t>(v) >= paths.distance.size() ||
      !std::isfinite(paths.distance[static_cast<size_t>(v)])) {
    return out;
  }
  for (int u = v; u >= 0; u = paths.parent[static_cast<size_t>(u)]) out.push_back(u);
  std::reverse(out.begin(), out.end());
  return out;
}

std::vector<Eigen::Vector3d> polylineOf(const RoadGraph& graph, const std::vector<int>& vertices) {
  std::vector<Eigen::Vector3d> out;
  for (size_t i = 0; i < vertices.size(); ++i) {
    if (i > 0) {
      for (const RoadGraph::Edge& e : graph.edges[static_cast<size_t>(vertices[i - 1])]) {
        if (e.to == vertices[i]) {
          out.insert(out.end(), e.via.begin(), e.via.end());
          break;
        }
      }
    }
    out.push_back(graph.vertices[static_cast<size_t>(vertices[i])]);
  }
  return out;
}

std::optional<BranchChoice> bestBranch(const RoadGraph& graph, const ShortestPaths& paths,
                                       const std::vector<double>& gains, double lambda,
                                       const Eigen::Vector3d& heading, double direction_penalty) {
  // The branch sums are accumulated down the shortest-path tree, parents before children.
  const size_t n = graph.vertices.size();
  std::vector<int> order(n);
  std::iota(order.begin(), order.end(), 0);
  std::sort(order.begin(), order.end(),
            [&](int a, int b) { return paths.distance[static_cast<size_t>(a)] < paths.distance[static_cast<size_t>(b)]; });
  std::vector<double> sum(n, 0.0);
  std::optional<BranchChoice> best;
  for (int v : order) {
    const size_t i = static_cast<size_t>(v);
    if (!std::isfinite(paths.distance[i])) break;
    const int parent = paths.parent[i];
    sum[i] = (parent >= 0 ? sum[static_cast<size_t>(parent)] : 0.0) +
             gains[i] * std::exp(-lambda * paths.distance[i]);
    if (parent < 0) continue;  // the root is no branch
    double score = sum[i];
    const Eigen::Vector3d root = graph.vertices[static_cast<size_t>(treePath(paths, v).front())];
    const Eigen::Vector3d d = graph.vertices[i] - root;
    if (direction_penalty > 0.0 && heading.norm() > 1e-9 && d.norm() > 1e-9) {
      const double c = std::clamp(d.normalized().dot(heading.normalized()), -1.0, 1.0);
      score *= std::exp(-direction_penalty * std::acos(c));
    }
    if (score > 0.0 && (!best || score > best->gain)) best = BranchChoice{v, score};
  }
  return best;
}

double volumetricGain(const OccupancyMap& map, const Eigen::Vector3d& position,
                      const VolumetricGainParams& params) {
  return vertexGain(map, position, params).volume;
}

VertexGain vertexGain(const OccupancyMap& map, const Eigen::Vector3d& position,
                      const VolumetricGainParams& params) {
  const int azimuths = std::max(1, static_cast<int>(std::lround(360.0 / params.azimuth_step_deg)));
  const int rings = std::max(1, params.elevation_rays);
  const double d_az = 2.0 * M_PI / azimuths;
  const double span = (params.max_elevation_deg - params.min_elevation_deg) * kDeg;
  const double d_el = rings > 1 ? span / (rings - 1) : std::max(span, 1e-3);
  double gain = 0.0;
  int open_rays = 0;
  for (int r = 0; r < rings; ++r) {
    const double el = rings > 1 ? params.min_elevation_deg * kDeg + r * d_el
                                : 0.5 * (params.min_elevation_deg + params.max_elevation_deg) * kDeg;
    // Each ring stands for an equal slice of the field of view, so the rays' solid angles add
    // up to the sensor's.
    const double solid_angle = d_az * (span > 0.0 ? span / rings : d_el) * std::cos(el);
    for (int a = 0; a < azimuths; ++a) {
      const double az = a * d_az;
      const Eigen::Vector3d dir(std::cos(el) * std::cos(az), std::cos(el) * std::sin(az),
                                std::sin(el));
      bool in_unknown = false;
      for (double t = params.step; t <= params.range + 1e-9; t += params.step) {
        const Eigen::Vector3d x = position + t * dir;
        const CellState s = map.state(x);
        if (s == CellState::Occupied) break;
        if (s == CellState::Unknown) {
          // Entering unknown space next to an occupied cell is passing a gap between LiDAR hits
          // on a wall that was seen: the rock behind it is no gain.
          if (!in_unknown && !map.isSphereClear(x, params.wall_gap_radius, true)) break;
          if (!in_unknown) ++open_rays;
          gain += solid_angle * t * t * params.step;
        }
        in_unknown = s == CellState::Unknown;
      }
    }
  }
  return {gain, static_cast<double>(open_rays) / (rings * azimuths)};
}

// ---- planner ---------------------------------------------------------------------------------

GbPlanner::GbPlanner(const GbPlannerParams& params)
    : params_(params), map_(params.map), rng_(params.seed) {}

double GbPlanner::uniform() {
  return static_cast<double>(rng_() >> 11) * (1.0 / 9007199254740992.0);  // 53 bits / 2^53
}

bool GbPlanner::vertexValid(const Eigen::Vector3d& x) const {
  // Vertices lie in known free space with room for the robot (GBPlanner's collision check).
  // Round the vertex itself the space must be known: below a ±15° LiDAR the floor under the
  // track is often unseen, and a vertex "clear" of unknown floor lay 0.1 m above it.
  return map_.isFree(x) && map_.isSphereClear(x, params_.robot_radius, /*unknown_is_free=*/true) &&
         map_.isSphereClear(x, params_.vertex_known_radius, /*unknown_is_free=*/false);
}

bool GbPlanner::edgeValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                          const Eigen::Vector3d& p) const {
  return map_.isSegmentFree(a, b, /*unknown_is_free=*/false) &&
         path_safety::segmentSafe(map_, a, b, p, params_.robot_radius, params_.path);
}

void GbPlanner::buildLocalGraph(const Eigen::Vector3d& p) {
  // RRG (GBPlanner §III-A): sample the local box uniformly, steer from the nearest vertex by at
  // most edge_length_max, keep the vertex if it and the edge are collision free, and connect it
  // to its neighbours within nearest_range.
  local_ = RoadGraph{};
  local_.addVertex(p);
  const Eigen::Vector3d& h = params_.local_half_extent;
  std::vector<std::pair<double, int>> near;
  for (int loop = 0; loop < params_.num_loops_max && local_.size() < params_.num_vertices_max;
       ++loop) {
    Eigen::Vector3d x = p + Eigen::Vector3d((2.0 * uniform() - 1.0) * h.x(),
                                            (2.0 * uniform() - 1.0) * h.y(),
                                            (2.0 * uniform() - 1.0) * h.z());
    int nearest = 0;
    double nearest_d = kInf;
    for (int v = 0; v < local_.size(); ++v) {
      const double d = (local_.vertices[static_cast<size_t>(v)] - x).norm();
      if (d < nearest_d) {
        nearest_d = d;
        nearest = v;
      }
    }
    if (nearest_d < params_.edge_length_min) continue;
    const Eigen::Vector3d from = local_.vertices[static_cast<size_t>(nearest)];
    if (nearest_d > params_.edge_length_max) {
      x = from + (x - from) * (params_.edge_length_max / nearest_d);
    }
    if (!vertexValid(x) || !edgeValid(from, x, p)) continue;
    const int id = local_.addVertex(x);
    local_.addEdge(nearest, id);
    near.clear();
    for (int v = 0; v + 1 < local_.size(); ++v) {
      if (v == nearest) continue;
      const double d = (local_.vertices[static_cast<size_t>(v)] - x).norm();
      if (d <= params_.nearest_range && d >= params_.edge_length_min) near.push_back({d, v});
    }
    std::sort(near.begin(), near.end());
    for (size_t k = 0; k < near.size() && static_cast<int>(k) + 1 < params_.max_neighbours; ++k) {
      if (edgeValid(local_.vertices[static_cast<size_t>(near[k].second)], x, p)) {
        local_.addEdge(near[k].second, id);
      }
    }
  }
  local_gains_.assign(local_.vertices.size(), 0.0);
  for (size_t v = 0; v < local_.vertices.size(); ++v) {
    // GBPlanner's frontier test: enough of the sensor's rays reach unknown space; a vertex that
    // is no frontier keeps no gain (its unknown is a few gaps in seen surfaces).
    const VertexGain g = vertexGain(map_, local_.vertices[v], params_.gain);
    local_gains_[v] = g.open_fraction >= params_.frontier_ray_fraction ? g.volume : 0.0;
  }
}

void GbPlanner::recordTrack(const Eigen::Vector3d& p) {
  // The track flown joins the global graph every global_graph_odom_dist: the robot was there, so
  // it is a way back.
  if (last_track_vertex_ >= 0 &&
      (global_.vertices[static_cast<size_t>(last_track_vertex_)] - p).norm() <
          params_.global_graph_odom_dist) {
    return;
  }
  const int id = global_.addVertex(p);
  global_gain_.push_back(0.0);
  global_blocked_.push_back(0);
  if (last_track_vertex_ >= 0) global_.addEdge(last_track_vertex_, id);
  connectGlobal(id, last_track_vertex_);
  last_track_vertex_ = id;
}

void GbPlanner::connectGlobal(int id, int linked) {
  // GBPlanner's expandGraphEdges: a vertex added to the global graph is joined to the global
  // vertices round it by collision-free edges, so that routes along the graph are near-shortest
  // instead of retracing every loop of the track.
  const Eigen::Vector3d x = global_.vertices[static_cast<size_t>(id)];
  std::vector<std::pair<double, int>> near;
  for (int v = 0; v < id; ++v) {
    if (v == linked) continue;
    const double d = (global_.vertices[static_cast<size_t>(v)] - x).norm();
    if (d <= params_.nearest_range && d >= params_.edge_length_min) near.push_back({d, v});
  }
  std::sort(near.begin(), near.end());
  int added = 0;
  for (const auto& [d, v] : near) {
    if (added >= params_.max_neighbours) break;
    if (edgeValid(x, global_.vertices[static_cast<size_t>(v)], x)) {
      global_.addEdge(id, v);
      ++added;
    }
  }
}

std::vector<int> GbPlanner::globalFrontiers() const {
  std::vector<int> out;
  for (int v = 0; v < global_.size(); ++v) {
    if (global_gain_[static_cast<size_t>(v)] > 0.0) out.push_back(v);
  }
  return out;
}

void GbPlanner::refreshFrontiers(const Eigen::Vector3d& p, bool everywhere) {
  // Remembered frontiers lose their gain as the sensor sees round them; the map only changes
  // near the robot, so between dead ends only those in the local box are re-evaluated.
  const Eigen::Vector3d& h = params_.local_half_extent;
  for (int v : globalFrontiers()) {
    const Eigen::Vector3d& x = global_.vertices[static_cast<size_t>(v)];
    if (!everywhere && ((x - p).cwiseAbs().array() > h.array()).any()) continue;
    // A frontier the map now shows too close to a wall is no place to fly to (GBPlanner's
    // vertices are collision free); the local graph there remembers a valid one.
    if (!vertexValid(x)) {
      global_gain_[static_cast<size_t>(v)] = 0.0;
      continue;
    }
    const VertexGain g = vertexGain(map_, x, params_.gain);
    global_gain_[static_cast<size_t>(v)] =
        g.open_fraction >= params_.frontier_ray_fraction && g.volume >= params_.frontier_gain_min
            ? g.volume
            : 0.0;
  }
}

void GbPlanner::rememberFrontiers(const Eigen::Vector3d& p, const ShortestPaths& paths) {
  // GBPlanner adds the local graph's frontier vertices, with their paths from the root, to the
  // global graph; here the best few, not within frontier_merge_radius of one already kept.
  std::vector<int> candidates;
  for (int v = 1; v < local_.size(); ++v) {
    if (local_gains_[static_cast<size_t>(v)] >= params_.frontier_gain_min &&
        std::isfinite(paths.distance[static_cast<size_t>(v)])) {
      candidates.push_back(v);
    }
  }
  std::sort(candidates.begin(), candidates.end(), [&](int a, int b) {
    return local_gains_[static_cast<size_t>(a)] > local_gains_[static_cast<size_t>(b)];
  });
  const std::vector<int> kept = globalFrontiers();
  std::vector<Eigen::Vector3d> taken;
  for (int v : kept) taken.push_back(global_.vertices[static_cast<size_t>(v)]);
  int added = 0;
  for (int v : candidates) {
    if (added >= params_.max_new_frontiers) break;
    const Eigen::Vector3d& x = local_.vertices[static_cast<size_t>(v)];
    const bool close = std::any_of(taken.begin(), taken.end(), [&](const Eigen::Vector3d& t) {
      return (t - x).norm() < params_.frontier_merge_radius;
    });
    if (close) continue;
    // Track vertex → robot → local branch → frontier.
    std::vector<Eigen::Vector3d> via{p};
    const std::vector<Eigen::Vector3d> branch = polylineOf(local_, treePath(paths, v));
    via.insert(via.end(), branch.begin() + 1, branch.end() - 1);
    const int id = global_.addVertex(x);
    global_gain_.push_back(local_gains_[static_cast<size_t>(v)]);
    global_blocked_.push_back(0);
    global_.addEdge(last_track_vertex_, id, std::move(via));
    connectGlobal(id, last_track_vertex_);
    taken.push_back(x);
    ++added;
  }
}

void GbPlanner::setPath(std::vector<Eigen::Vector3d> path, const std::string& mode) {
  path_ = std::move(path);
  mode_ = mode;
  path_changed_ = true;
}

bool GbPlanner::planLocal(const Eigen::Vector3d& p) {
  buildLocalGraph(p);
  const ShortestPaths paths = dijkstra(local_, 0);
  refreshFrontiers(p, /*everywhere=*/false);
  rememberFrontiers(p, paths);
  // Local dead end: no vertex of the local graph sees enough unknown space.
  const bool dead_end = std::none_of(local_gains_.begin(), local_gains_.end(),
                                     [&](double g) { return g >= params_.frontier_gain_min; });
  if (dead_end) return false;
  const std::optional<BranchChoice> best =
      bestBranch(local_, paths, local_gains_, params_.path_length_penalty, heading_,
                 params_.path_direction_penalty);
  if (!best) return false;
  std::vector<Eigen::Vector3d> branch = polylineOf(local_, treePath(paths, best->vertex));
  branch = truncate(branch, params_.traverse_length_max);
  branch.erase(branch.begin());  // the root is where the robot is
  if (branch.empty()) return false;
  heading_ = (branch.back() - p).normalized();
  setPath(std::move(branch), "local");
  return true;
}

int GbPlanner::joinGlobal(const Eigen::Vector3d& p, std::vector<Eigen::Vector3d>& lead) {
  // The nearest global vertices the robot can fly straight to, else by A*.
  std::vector<std::pair<double, int>> order;
  for (int v = 0; v < global_.size(); ++v) {
    order.push_back({(global_.vertices[static_cast<size_t>(v)] - p).norm(), v});
  }
  std::sort(order.begin(), order.end());
  for (size_t k = 0; k < order.size() && k < 6; ++k) {
    const Eigen::Vector3d& x = global_.vertices[static_cast<size_t>(order[k].second)];
    if (path_safety::segmentSafe(map_, p, x, p, params_.path_check_radius, params_.path)) {
      lead.clear();
      return order[k].second;
    }
  }
  for (size_t k = 0; k < order.size() && k < 3; ++k) {
    const Eigen::Vector3d& x = global_.vertices[static_cast<size_t>(order[k].second)];
    Path path = cylinderAstar(map_, p, x, params_.path);
    if (path.found() && (path.waypoints.back() - x).norm() < 1e-6) {
      lead.assign(path.waypoints.begin() + 1, path.waypoints.end() - 1);
      return order[k].second;
    }
  }
  return -1;
}

bool GbPlanner::planGlobal(const Eigen::Vector3d& p) {
  // Dead end (GBPlanner §III-B): re-position along the global graph to the remembered frontier
  // with the best gain·exp(−γ·route length). Frontiers that turn out unreachable are dropped.
  refreshFrontiers(p, /*everywhere=*/true);
  for (int attempt = 0; attempt < 12; ++attempt) {
    if (globalFrontiers().empty()) return false;
    std::vector<Eigen::Vector3d> lead;
    const int start = joinGlobal(p, lead);
    if (start < 0) return false;
    const ShortestPaths paths = dijkstra(global_, start);
    int best = -1;
    double best_score = 0.0;
    for (int v : globalFrontiers()) {
      const double d = paths.distance[static_cast<size_t>(v)];
      if (!std::isfinite(d)) {
        global_gain_[static_cast<size_t>(v)] = 0.0;
        continue;
      }
      const double score = global_gain_[static_cast<size_t>(v)] *
                           std::exp(-params_.global_distance_penalty * d);
      if (score > best_score) {
        best_score = score;
        best = v;
      }
    }
    if (best < 0) continue;
    const std::vector<int> route = treePath(paths, best);
    std::vector<Eigen::Vector3d> path = lead;
    const std::vector<Eigen::Vector3d> along = polylineOf(global_, route);
    path.insert(path.end(), along.begin(), along.end());
    if (path_safety::pathSafe(map_, path, p, params_.path_check_radius, params_.path)) {
      global_target_ = best;
      ++repositionings_;
      setPath(std::move(path), "global");
      return true;
    }
    // Something was seen in the way since an edge was made: drop the blocked edges and route
    // again; a frontier whose route is blocked elsewhere is dropped.
    bool removed = false;
    for (size_t k = 0; k + 1 < route.size(); ++k) {
      const std::vector<Eigen::Vector3d> edge = polylineOf(global_, {route[k], route[k + 1]});
      // Checked as the whole route was, from the robot: the route check waives the clearance
      // only right round the robot, so an edge checked from its own first vertex can pass where
      // the route failed, and the frontier would be dropped with the blocked edge kept.
      bool safe = true;
      for (size_t i = 0; safe && i + 1 < edge.size(); ++i) {
        safe = path_safety::segmentSafe(map_, edge[i], edge[i + 1], p, params_.path_check_radius,
                                  params_.path);
      }
      if (!safe) {
        global_.removeEdge(route[k], route[k + 1]);
        removed = true;
      }
    }
    if (!removed) global_gain_[static_cast<size_t>(best)] = 0.0;
  }
  return false;
}

bool GbPlanner::stalled(double time) {
  if (time - progress_time_ < params_.stall_window) return false;
  const double volume = map_.freeVolume();
  const bool stall = volume - progress_volume_ < params_.stall_volume;
  progress_time_ = time;
  progress_volume_ = volume;
  return stall;
}

PlanOutput GbPlanner::step(const Scan& scan, const Pose& pose, double time) {
  const Eigen::Vector3d& p = pose.position;
  assert(p.allFinite());
  if (!started_) {
    map_.markFree(p, params_.start_free_radius);
    heading_ = Eigen::Vector3d(std::cos(pose.yaw), std::sin(pose.yaw), 0.0);
    started_ = true;
  }
  map_.insertScan(scan.points, scan.origin);
  recordTrack(p);
  path_safety::trimPassed(path_, p);

  const bool blocked =
      !path_.empty() && !path_safety::pathSafe(map_, path_, p, params_.path_check_radius, params_.path);
  const double remaining = path_.empty() ? 0.0 : (path_.front() - p).norm() + path_safety::pathLength(path_);
  bool plan = false;
  if (mode_ == "global") {
    const Eigen::Vector3d& target = global_.vertices[static_cast<size_t>(global_target_)];
    if ((target - p).norm() <= params_.global_reached_distance || remaining < 0.3) {
      // Arrived: the frontier's gain is now for the local planner to take.
      // Remembered frontiers round it are now in view as well.
      const Eigen::Vector3d reached = global_.vertices[static_cast<size_t>(global_target_)];
      for (int v : globalFrontiers()) {
        if ((global_.vertices[static_cast<size_t>(v)] - reached).norm() <= params_.frontier_merge_radius) {
          global_gain_[static_cast<size_t>(v)] = 0.0;
        }
      }
      global_target_ = -1;
      mode_.clear();
      plan = true;
      progress_time_ = time;
      progress_volume_ = map_.freeVolume();
    } else if (blocked) {
      // The route to the frontier was blocked by what has been seen since. Planning starts over
      // with the local planner: a route is blocked where the map grew, and what grew may be gain
      // right here. After max_global_failures blocked routes the frontier is given up as
      // unreachable.
      if (++global_blocked_[static_cast<size_t>(global_target_)] >= params_.max_global_failures) {
        global_gain_[static_cast<size_t>(global_target_)] = 0.0;
      }
      global_target_ = -1;
      mode_.clear();
      plan = true;
    }
  } else {
    // After a failed plan the robot holds; it retries at the planning rate, not every scan.
    const bool retry = !last_plan_failed_ || time - last_plan_time_ >= 0.5;
    plan = blocked || time - last_plan_time_ >= params_.replan_period ||
           ((path_.empty() || remaining <= params_.replan_remaining) && retry);
  }
  if (plan) {
    last_plan_time_ = time;
    last_plan_failed_ = false;
    if (stalled(time) && planGlobal(p)) {
      status_ = PlannerStatus::Exploring;
      global_failures_ = 0;
    } else if (planLocal(p)) {
      status_ = PlannerStatus::Exploring;
    } else if (planGlobal(p)) {
      status_ = PlannerStatus::Exploring;
      global_failures_ = 0;
    } else {
      last_plan_failed_ = true;
      setPath({}, "");
      // Remembered frontiers are left but no route to any of them: tried again as the map
      // grows, and given up after max_global_failures tries failure_period apart (GBPlanner's
      // global planner stops when no frontier vertex it can reach is left).
      if (!globalFrontiers().empty() && time - last_global_failure_ >= params_.failure_period) {
        last_global_failure_ = time;
        if (++global_failures_ >= params_.max_global_failures) {
          std::fill(global_gain_.begin(), global_gain_.end(), 0.0);
        }
      }
      // Neither local nor remembered gain is left.
      status_ = globalFrontiers().empty() ? PlannerStatus::Complete : PlannerStatus::Exploring;
    }
  }
  PlanOutput out;
  out.status = status_;
  out.path = path_;
  out.path_changed = path_changed_;
  path_changed_ = false;
  if (!path_.empty()) out.goal = path_.back();
  out.mode = mode_;
  return out;
}

}  // namespace topex
