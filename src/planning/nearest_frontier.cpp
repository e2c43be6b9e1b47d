#include "topex/planning/nearest_frontier.hpp"

#include "topex/planning/path_safety.hpp"

#include <algorithm>
#include <cassert>
#include <cmath>
#include <deque>
#include <limits>

namespace topex {

namespace {

constexpr int kCoordBits = 21;
constexpr std::int64_t kCoordOffset = std::int64_t{1} << (kCoordBits - 1);
constexpr std::uint64_t kCoordMask = (std::uint64_t{1} << kCoordBits) - 1;

}  // namespace

NearestFrontier::NearestFrontier(const NearestFrontierParams& params) : params_(params) {}

void NearestFrontier::bind(const OccupancyMap& map) {
  map_ = &map;
  half_cell_ = 0.5 * map.resolution();
}

NearestFrontier::Key NearestFrontier::keyOf(const Eigen::Vector3i& c) const {
  return static_cast<Key>(c.x() + kCoordOffset) |
         (static_cast<Key>(c.y() + kCoordOffset) << kCoordBits) |
         (static_cast<Key>(c.z() + kCoordOffset) << (2 * kCoordBits));
}

Eigen::Vector3i NearestFrontier::cellOf(Key key) const {
  return {static_cast<int>(static_cast<std::int64_t>(key & kCoordMask) - kCoordOffset),
          static_cast<int>(static_cast<std::int64_t>((key >> kCoordBits) & kCoordMask) - kCoordOffset),
          static_cast<int>(static_cast<std::int64_t>((key >> (2 * kCoordBits)) & kCoordMask) -
                           kCoordOffset)};
}

Eigen::Vector3d NearestFrontier::pointOf(const Eigen::Vector3i& c) const {
  // The centre of the map cell at the lattice cell's lower corner: one map cell per lattice cell,
  // so the lattice is an exact sub-sample of the map.
  return c.cast<double>() * params_.frontier_stride +
         Eigen::Vector3d::Constant(half_cell_);
}

void NearestFrontier::blacklistFrontier(const Eigen::Vector3d& x) {
  // The failed frontier itself: the frontier cells within goal_seen_radius of x and those joined
  // to them (26-adjacency) within blacklist_radius. Cells that are no frontier now (space not
  // yet seen, another opening not joined to this one) are left alone, so a way on that shows
  // later is still taken.
  const double s = params_.frontier_stride;
  const int r = static_cast<int>(std::ceil(params_.goal_seen_radius / s));
  const Eigen::Vector3i c = (x / s).array().floor().cast<int>();
  std::deque<Key> queue;
  std::unordered_set<Key> seen;
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
        const Key k = keyOf(n);
        if (frontier_.count(k) && (pointOf(n) - x).norm() <= params_.goal_seen_radius) {
          seen.insert(k);
          queue.push_back(k);
        }
      }
  while (!queue.empty()) {
    const Key k = queue.front();
    queue.pop_front();
    const Eigen::Vector3i ck = cellOf(k);
    for (int dz = -1; dz <= 1; ++dz)
      for (int dy = -1; dy <= 1; ++dy)
        for (int dx = -1; dx <= 1; ++dx) {
          const Eigen::Vector3i n = ck + Eigen::Vector3i(dx, dy, dz);
          const Key nk = keyOf(n);
          if (frontier_.count(nk) && (pointOf(n) - x).norm() <= params_.blacklist_radius &&
              seen.insert(nk).second) {
            queue.push_back(nk);
          }
        }
  }
  for (Key k : seen) {
    blocked_.insert(k);
    frontier_.erase(k);
  }
}

bool NearestFrontier::nearUnobservable(const Eigen::Vector3d& x) const {
  for (const Eigen::Vector3d& u : unobservable_) {
    if ((u - x).norm() <= params_.blacklist_radius) return true;
  }
  return false;
}

void NearestFrontier::updateFrontier(const OccupancyMap& map, const Eigen::Vector3d& center) {
  bind(map);
  const double s = params_.frontier_stride;
  const Eigen::Vector3d half(params_.search_half_xy, params_.search_half_xy, params_.search_half_z);
  detectIn(((center - half) / s).array().floor().cast<int>(),
           ((center + half) / s).array().floor().cast<int>());
}

void NearestFrontier::updateWholeMap(const OccupancyMap& map) {
  bind(map);
  const auto bounds = map.knownBounds();
  if (!bounds) return;
  const double s = params_.frontier_stride;
  const Eigen::Vector3i lo = (bounds->first / s).array().floor().cast<int>();
  const Eigen::Vector3i hi = (bounds->second / s).array().floor().cast<int>();
  // Tiles of the search region's size bound the working array.
  const Eigen::Vector3i tile =
      (Eigen::Vector3d(params_.search_half_xy, params_.search_half_xy, params_.search_half_z) *
       (2.0 / s)).array().ceil().cast<int>();
  for (int z = lo.z(); z <= hi.z(); z += tile.z())
    for (int y = lo.y(); y <= hi.y(); y += tile.y())
      for (int x = lo.x(); x <= hi.x(); x += tile.x()) {
        const Eigen::Vector3i a(x, y, z);
        detectIn(a, (a + tile - Eigen::Vector3i::Ones()).cwiseMin(hi));
      }
}

void NearestFrontier::detectIn(const Eigen::Vector3i& lo, const Eigen::Vector3i& hi) {
  auto inside = [&](const Eigen::Vector3i& c) {
    return (c.array() >= lo.array()).all() && (c.array() <= hi.array()).all();
  };
  // Cells in the region are detected afresh; the rest keep their cached state.
  for (auto it = frontier_.begin(); it != frontier_.end();) {
    it = inside(cellOf(*it)) ? frontier_.erase(it) : std::next(it);
  }
  // States of the region and a one-cell margin, so neighbour tests read the array.
  const Eigen::Vector3i dims = (hi - lo).array() + 3;
  std::vector<CellState> states(static_cast<size_t>(dims.prod()));
  auto index = [&](int x, int y, int z) {
    return static_cast<size_t>(x) +
           static_cast<size_t>(dims.x()) * (static_cast<size_t>(y) + static_cast<size_t>(dims.y()) * static_cast<size_t>(z));
  };
  for (int z = 0; z < dims.z(); ++z)
    for (int y = 0; y < dims.y(); ++y)
      for (int x = 0; x < dims.x(); ++x) {
        states[index(x, y, z)] = map_->state(pointOf(lo + Eigen::Vector3i(x - 1, y - 1, z - 1)));
      }
  static constexpr int kNeighbours[6][3] = {{1, 0, 0}, {-1, 0, 0}, {0, 1, 0},
                                            {0, -1, 0}, {0, 0, 1}, {0, 0, -1}};
  for (int z = 1; z + 1 < dims.z(); ++z)
    for (int y = 1; y + 1 < dims.y(); ++y)
      for (int x = 1; x + 1 < dims.x(); ++x) {
        if (states[index(x, y, z)] != CellState::Free) continue;
        bool borders_unknown = false;
        bool sideways = false;  // an unknown neighbour beside it, not only above or below
        for (int i = 0; i < 6; ++i) {
          const auto& d = kNeighbours[i];
          if (states[index(x + d[0], y + d[1], z + d[2])] == CellState::Unknown) {
            borders_unknown = true;
            sideways = sideways || i < 4;
          }
        }
        if (!borders_unknown) continue;
        const Eigen::Vector3i c = lo + Eigen::Vector3i(x - 1, y - 1, z - 1);
        const Key k = keyOf(c);
        if (blacklisted(k)) continue;
        if (!sideways && nearUnobservable(pointOf(c))) continue;
        const double clearance = sideways ? params_.wall_clearance : params_.floor_gap_clearance;
        if (!map_->isSphereClear(pointOf(c), clearance, /*unknown_is_free=*/true)) continue;
        frontier_.insert(k);
      }
}

std::vector<std::vector<NearestFrontier::Key>> NearestFrontier::clusterKeys() const {
  // Connected components under 26-adjacency, visited in key order so runs are reproducible.
  std::vector<Key> keys(frontier_.begin(), frontier_.end());
  std::sort(keys.begin(), keys.end());
  std::unordered_set<Key> seen;
  std::vector<std::vector<Key>> out;
  for (Key start : keys) {
    if (seen.count(start)) continue;
    std::vector<Key> cluster;
    std::deque<Key> queue{start};
    seen.insert(start);
    while (!queue.empty()) {
      const Key k = queue.front();
      queue.pop_front();
      cluster.push_back(k);
      const Eigen::Vector3i c = cellOf(k);
      for (int dz = -1; dz <= 1; ++dz)
        for (int dy = -1; dy <= 1; ++dy)
          for (int dx = -1; dx <= 1; ++dx) {
            const Key n = keyOf(c + Eigen::Vector3i(dx, dy, dz));
            if (frontier_.count(n) && seen.insert(n).second) queue.push_back(n);
          }
    }
    out.push_back(std::move(cluster));
  }
  return out;
}

std::vector<Eigen::Vector3d> NearestFrontier::frontierCells() const {
  std::vector<Key> keys(frontier_.begin(), frontier_.end());
  std::sort(keys.begin(), keys.end());
  std::vector<Eigen::Vector3d> out;
  out.reserve(keys.size());
  for (Key k : keys) out.push_back(pointOf(cellOf(k)));
  return out;
}

std::vector<std::vector<Eigen::Vector3d>> NearestFrontier::clusters() const {
  std::vector<std::vector<Eigen::Vector3d>> out;
  for (const std::vector<Key>& keys : clusterKeys()) {
    if (static_cast<int>(keys.size()) < params_.min_cluster_cells) continue;
    std::vector<Eigen::Vector3d>& cluster = out.emplace_back();
    for (Key k : keys) cluster.push_back(pointOf(cellOf(k)));
  }
  return out;
}

bool NearestFrontier::frontierNear(const Eigen::Vector3d& x, double radius) const {
  const double s = params_.frontier_stride;
  const int r = static_cast<int>(std::ceil(radius / s));
  const Eigen::Vector3i c = (x / s).array().floor().cast<int>();
  for (int dz = -r; dz <= r; ++dz)
    for (int dy = -r; dy <= r; ++dy)
      for (int dx = -r; dx <= r; ++dx) {
        const Eigen::Vector3i n = c + Eigen::Vector3i(dx, dy, dz);
        if (frontier_.count(keyOf(n)) && (pointOf(n) - x).norm() <= radius) return true;
      }
  return false;
}

void NearestFrontier::clearEnd(std::vector<Eigen::Vector3d>& path) const {
  // A* treats unknown space as free and may end the path on the frontier cell itself, next to
  // the unknown space it borders: that may be a floor or a wall the sensor has not seen. The
  // path ends instead at the last point within goal_backoff of its end that keeps
  // goal_clearance from everything not known free; with none, it is kept as it is (the sensor
  // sees the space ahead as the robot flies and the path check stops it short).
  constexpr double kStep = 0.1;  // m
  double walked = 0.0;
  for (size_t i = path.size(); i-- > 1;) {
    const Eigen::Vector3d a = path[i - 1], b = path[i];
    const double length = (b - a).norm();
    const int n = std::max(1, static_cast<int>(std::ceil(length / kStep)));
    for (int k = n; k >= 0; --k) {
      const double back = walked + length * (1.0 - static_cast<double>(k) / n);
      if (back > params_.goal_backoff) return;
      const Eigen::Vector3d q = a + (b - a) * (static_cast<double>(k) / n);
      if (map_->isSphereClear(q, params_.goal_clearance, /*unknown_is_free=*/false)) {
        path.resize(i + 1);
        path[i] = q;
        if (k == 0) path.pop_back();
        return;
      }
    }
    walked += length;
  }
}

bool NearestFrontier::chooseGoal(const Eigen::Vector3d& p) {
  struct Candidate {
    double distance;
    Key key;
    Eigen::Vector3d target;
  };
  std::vector<Candidate> candidates;
  for (const std::vector<Key>& keys : clusterKeys()) {
    if (static_cast<int>(keys.size()) < params_.min_cluster_cells) continue;
    // The cluster's cell nearest its centroid: the centroid of a curved frontier may be in rock.
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    for (Key k : keys) centroid += pointOf(cellOf(k));
    centroid /= static_cast<double>(keys.size());
    Key best = keys.front();
    double best_d = std::numeric_limits<double>::infinity();
    for (Key k : keys) {
      const double d = (pointOf(cellOf(k)) - centroid).squaredNorm();
      if (d < best_d) {
        best_d = d;
        best = k;
      }
    }
    const Eigen::Vector3d target = pointOf(cellOf(best));
    candidates.push_back({(target - p).norm(), best, target});
  }
  std::sort(candidates.begin(), candidates.end(),
            [](const Candidate& a, const Candidate& b) { return a.distance < b.distance; });
  // Nearest by path cost: the straight-line distance bounds the A* cost from below, so the
  // search stops once the next candidate cannot beat the best path found.
  Path best_path;
  Eigen::Vector3d best_target = Eigen::Vector3d::Zero();
  int tried = 0;
  for (const Candidate& c : candidates) {
    if (tried >= params_.max_astar_candidates || c.distance >= best_path.cost) break;
    ++tried;
    Path path = cylinderAstar(*map_, p, c.target, params_.path);
    if (!path.found()) {
      // Through unknown space the search may run out of expansions on a long way round; the
      // frontier cell is known free, and so is the way the robot came: search known space.
      path = cylinderAstar(*map_, p, c.target, params_.known_path);
    }
    // A failure counts once per failure_period: chooseGoal runs every period while no goal is
    // found, and the same search on the same map fails the same way.
    auto fail = [&] {
      auto [it, fresh] = failures_.try_emplace(c.key, Failures{0, -1e9});
      if (now_ - it->second.last_time >= params_.failure_period) {
        it->second.last_time = now_;
        if (++it->second.count >= params_.max_goal_failures) blacklistFrontier(c.target);
      }
    };
    if (!path.found()) {
      fail();
      continue;
    }
    // A path A* just found but the path check rejects (its radius and body rule differ slightly
    // from the search's) fails the target too: the robot holds while no goal is found, so the
    // map does not change and the check fails the same way every time (the vertical shaft's
    // last cluster held the frontier peer for 180 s, until the bench's plateau rule ended it).
    if (!path_safety::pathSafe(*map_, path.waypoints, p, params_.path_check_radius, params_.path)) {
      fail();
      continue;
    }
    if (path.cost < best_path.cost) {
      best_path = std::move(path);
      best_target = c.target;
    }
  }
  if (!best_path.found()) return false;
  clearEnd(best_path.waypoints);
  if ((best_target - progress_target_).norm() > params_.progress_radius) {
    progress_target_ = best_target;
    progress_best_ = (best_target - p).norm();
    progress_time_ = now_;
  }
  path_ = std::move(best_path.waypoints);
  target_ = best_target;
  have_goal_ = true;
  if (params_.stall_goals > 0 && !measuring_) {
    measuring_ = true;
    goal_volume_ = map_->freeVolume();
  }
  path_changed_ = true;
  return true;
}

PlannerStatus NearestFrontier::step(const OccupancyMap& map, const Eigen::Vector3d& p,
                                    double time) {
  bind(map);
  now_ = time;
  if (exhausted_) return status_ = PlannerStatus::Complete;
  path_safety::trimPassed(path_, p);

  const bool blocked =
      have_goal_ && !path_safety::pathSafe(*map_, path_, p, params_.path_check_radius, params_.path);
  if (blocked || time - last_plan_time_ >= params_.planning_period) {
    last_plan_time_ = time;
    updateFrontier(map, p);
    if (have_goal_) {
      const bool reached = (target_ - p).norm() <= params_.goal_reached_distance ||
                           path_.empty() || (path_.back() - p).norm() <= 0.3;
      const bool seen = !frontierNear(target_, params_.goal_seen_radius);
      if (reached && !seen) {
        // There, and it is still unknown: unobservable from here.
        blacklistFrontier(target_);
        unobservable_.push_back(target_);
      }
      // Yamauchi's rule: a destination the robot makes no progress toward for a while is
      // inaccessible. The record is kept across re-plans to the same place (a path that is
      // blocked again and again is no progress).
      const double d = (target_ - p).norm();
      if (d < progress_best_ - params_.progress_step) {
        progress_best_ = d;
        progress_time_ = now_;
      }
      bool stuck = !reached && !seen && now_ - progress_time_ > params_.progress_timeout;
      if (blocked && !reached && !seen) {
        // A path blocked as the map grows counts as a failure of where it went, once per
        // failure_period, as an A* failure does.
        const Eigen::Vector3i region =
            (target_ / params_.progress_radius).array().floor().cast<int>();
        auto [it, fresh] = blocked_failures_.try_emplace(keyOf(region), Failures{0, -1e9});
        if (now_ - it->second.last_time >= params_.failure_period) {
          it->second.last_time = now_;
          stuck = stuck || ++it->second.count >= params_.max_goal_failures;
        }
      }
      if (stuck) blacklistFrontier(target_);
      if (measuring_ && (reached || seen || stuck)) {
        measuring_ = false;
        const bool low = map.freeVolume() - goal_volume_ < params_.stall_min_gain;
        low_gain_goals_ = low ? low_gain_goals_ + 1 : 0;
        if (low_gain_goals_ >= params_.stall_goals) {
          exhausted_ = true;
          clearGoal();
          return status_ = PlannerStatus::Complete;
        }
      }
      if (reached || seen || blocked || stuck) {
        have_goal_ = false;
        path_.clear();
        path_changed_ = true;
      }
    }
    if (!have_goal_ && !chooseGoal(p)) {
      // No reachable cluster now: complete when none is left at all, else hold and retry.
      bool any = false;
      for (const std::vector<Key>& keys : clusterKeys()) {
        any = any || static_cast<int>(keys.size()) >= params_.min_cluster_cells;
      }
      status_ = any ? PlannerStatus::Exploring : PlannerStatus::Complete;
    } else {
      status_ = PlannerStatus::Exploring;
    }
  }
  return status_;
}

std::optional<Eigen::Vector3d> NearestFrontier::goal() const {
  if (!have_goal_) return std::nullopt;
  return target_;
}

void NearestFrontier::clearGoal() {
  if (have_goal_ || !path_.empty()) path_changed_ = true;
  have_goal_ = false;
  path_.clear();
}

bool NearestFrontier::takePathChanged() {
  const bool changed = path_changed_;
  path_changed_ = false;
  return changed;
}

}  // namespace topex
