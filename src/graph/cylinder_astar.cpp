#include "topex/graph/cylinder_astar.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <functional>
#include <limits>
#include <utility>

namespace topex {
namespace {

// Lattice coordinates (relative to the start state) packed into one 63-bit key.
constexpr int kCoordBits = 21;
constexpr std::int64_t kCoordOffset = std::int64_t{1} << (kCoordBits - 1);

std::uint64_t packCoords(int i, int j, int k) {
  return static_cast<std::uint64_t>(i + kCoordOffset) |
         (static_cast<std::uint64_t>(j + kCoordOffset) << kCoordBits) |
         (static_cast<std::uint64_t>(k + kCoordOffset) << (2 * kCoordBits));
}

using Node = CylinderAstarScratch::Node;

constexpr std::size_t kInitialSlots = 1024;

std::size_t hashKey(std::uint64_t k) {
  k ^= k >> 33;
  k *= 0xff51afd7ed558ccdULL;
  k ^= k >> 33;
  return static_cast<std::size_t>(k);
}

// Open-addressing map lattice key → node index over the scratch's vectors. Every query starts
// from kInitialSlots slots, so the probe sequences (and the work) do not depend on how large an
// earlier query left the scratch; shrinking a vector keeps its capacity.
class NodeTable {
 public:
  NodeTable(std::vector<int>& slots, std::vector<Node>& nodes) : slots_(slots), nodes_(nodes) {
    slots_.assign(kInitialSlots, -1);
    nodes_.clear();
  }
  // Index of the node for key, or -1 with `slot` set to where a new one goes.
  int find(std::uint64_t key, std::size_t& slot) const {
    const std::size_t mask = slots_.size() - 1;
    slot = hashKey(key) & mask;
    while (slots_[slot] >= 0) {
      if (nodes_[static_cast<std::size_t>(slots_[slot])].key == key) return slots_[slot];
      slot = (slot + 1) & mask;
    }
    return -1;
  }
  int insert(const Node& node, std::size_t slot) {
    const int idx = static_cast<int>(nodes_.size());
    nodes_.push_back(node);
    slots_[slot] = idx;
    if (2 * nodes_.size() > slots_.size()) grow();
    return idx;
  }

 private:
  void grow() {
    slots_.assign(slots_.size() * 2, -1);
    const std::size_t mask = slots_.size() - 1;
    for (std::size_t n = 0; n < nodes_.size(); ++n) {
      std::size_t s = hashKey(nodes_[n].key) & mask;
      while (slots_[s] >= 0) s = (s + 1) & mask;
      slots_[s] = static_cast<int>(n);
    }
  }
  std::vector<int>& slots_;
  std::vector<Node>& nodes_;
};

struct Search {
  const OccupancyMap& map;
  const CylinderAstarParams& p;
  Eigen::Vector3d start, goal, axis;  // axis: unit start→goal (zero when they coincide)
  double length = 0.0, radius = 0.0;
  bool steep_moves_limited = false;  // the slope limit excludes every lattice move with dk ≠ 0

  Eigen::Vector3d position(int i, int j, int k) const {
    return start + p.step * Eigen::Vector3d(i, j, k);
  }
  // §IV-B: states outside the cylinder around start→goal are not expanded. The end caps are
  // pushed out by the radius so a state may back off from a wall in front of the start.
  bool inCylinder(const Eigen::Vector3d& x) const {
    const Eigen::Vector3d d = x - start;
    if (length <= 0.0) return d.squaredNorm() <= radius * radius;
    const double t = d.dot(axis);
    if (t < -radius || t > length + radius) return false;
    return d.squaredNorm() - t * t <= radius * radius;
  }
  // Conservative sweep test of a straight move (shortcuts and the final step onto the goal):
  // every cell on the segment free, and the robot sphere clear at samples between the ends.
  bool segmentClear(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    if (!map.isSegmentFree(a, b, p.allow_unknown)) return false;
    if (p.allow_unknown &&
        steepThroughUnknown(map, a, b, p.unknown_max_slope_deg, p.body_radius, start,
                            p.body_range)) {
      return false;
    }
    const double len = (b - a).norm();
    const double h = 0.5 * std::min(p.step, p.robot_radius);
    const int n = static_cast<int>(std::ceil(len / h));
    for (int s = 1; s < n; ++s) {
      const Eigen::Vector3d x = a + (b - a) * (static_cast<double>(s) / n);
      if (!map.isSphereClear(x, p.robot_radius, p.allow_unknown)) {
        return false;
      }
    }
    return true;
  }
  // Length of a straight move with the unknown-space penalty applied per sample interval.
  double segmentCost(const Eigen::Vector3d& a, const Eigen::Vector3d& b) const {
    const double len = (b - a).norm();
    const double h = 0.5 * p.step;
    const int n = std::max(1, static_cast<int>(std::ceil(len / h)));
    double cost = 0.0;
    for (int s = 1; s <= n; ++s) {
      const bool unknown = map.isUnknown(a + (b - a) * (static_cast<double>(s) / n));
      cost += (len / n) * (unknown ? p.unknown_penalty : 1.0);
    }
    return cost;
  }
};

}  // namespace

bool steepThroughUnknown(const OccupancyMap& map, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, double max_slope_deg, double body_radius,
                         const Eigen::Vector3d& near, double range) {
  if (body_radius <= 0.0) return false;
  const Eigen::Vector3d d = b - a;
  const double horizontal = d.head<2>().norm();
  const double slope_deg = std::atan2(std::abs(d.z()), horizontal) * 180.0 / M_PI;
  if (slope_deg <= max_slope_deg) return false;
  const double len = d.norm();
  const int n = std::max(1, static_cast<int>(std::ceil(len / map.resolution())));
  for (int s = 1; s <= n; ++s) {
    const Eigen::Vector3d x = a + d * (static_cast<double>(s) / n);
    if ((x - near).norm() <= range && !map.isSphereClear(x, body_radius, false)) return true;
  }
  return false;
}

Path cylinderAstar(const OccupancyMap& map, const Eigen::Vector3d& start,
                   const Eigen::Vector3d& goal, const CylinderAstarParams& params) {
  CylinderAstarScratch scratch;
  scratch.nodes.reserve(4096);
  scratch.open.reserve(4096);
  Path path;
  cylinderAstar(map, start, goal, params, scratch, path);
  return path;
}

bool cylinderAstar(const OccupancyMap& map, const Eigen::Vector3d& start,
                   const Eigen::Vector3d& goal, const CylinderAstarParams& params,
                   CylinderAstarScratch& scratch, Path& out) {
  const auto none = [&out] {
    out.waypoints.clear();
    out.cost = std::numeric_limits<double>::infinity();
    return false;
  };
  if (!start.allFinite() || !goal.allFinite() || !(params.step > 0.0)) return none();
  Search s{map, params, start, goal, Eigen::Vector3d::Zero()};
  s.length = (goal - start).norm();
  if (s.length > 0.0) s.axis = (goal - start) / s.length;
  s.radius = std::max(params.min_radius, params.radius_factor * s.length);
  s.steep_moves_limited =
      params.allow_unknown && params.body_radius > 0.0 && params.unknown_max_slope_deg < 35.0;
  // A wall thinner than the gap between neighbouring robot spheres could be stepped over.
  const bool check_edges = params.robot_radius < 0.5 * std::sqrt(3.0) * params.step;

  NodeTable table(scratch.slots, scratch.nodes);
  std::vector<Node>& nodes = scratch.nodes;
  std::size_t slot = 0;
  {
    Node root;
    root.key = packCoords(0, 0, 0);
    root.valid = true;  // the start state is always allowed
    root.unknown = map.isUnknown(start);
    table.find(root.key, slot);
    table.insert(root, slot);
  }
  // Among equal f, prefer states nearer the goal (fewer expansions in open space; at most 0.1 %
  // above the optimal lattice cost).
  constexpr double kTieBreak = 1.001;
  // std::priority_queue's operations, on a vector that outlives the query.
  using Entry = std::pair<double, int>;  // (f, node index)
  std::vector<Entry>& open = scratch.open;
  const std::greater<> later;
  open.clear();
  const auto push = [&](const Entry& e) {
    open.push_back(e);
    std::push_heap(open.begin(), open.end(), later);
  };
  push({s.length, 0});

  int reached = -1;
  int expansions = 0;
  while (!open.empty()) {
    const int cur = open.front().second;
    std::pop_heap(open.begin(), open.end(), later);
    open.pop_back();
    if (nodes[static_cast<std::size_t>(cur)].closed) continue;
    const Node c = nodes[static_cast<std::size_t>(cur)];
    const Eigen::Vector3d cp = s.position(c.i, c.j, c.k);
    if ((cp - goal).norm() <= params.goal_tolerance) {
      reached = cur;
      break;
    }
    if (expansions >= params.max_expansions) return none();
    ++expansions;
    nodes[static_cast<std::size_t>(cur)].closed = true;
    for (int di = -1; di <= 1; ++di) {
      for (int dj = -1; dj <= 1; ++dj) {
        for (int dk = -1; dk <= 1; ++dk) {
          if (di == 0 && dj == 0 && dk == 0) continue;
          const int ni = c.i + di, nj = c.j + dj, nk = c.k + dk;
          const std::uint64_t key = packCoords(ni, nj, nk);
          const Eigen::Vector3d np = s.position(ni, nj, nk);
          int idx = table.find(key, slot);
          if (idx < 0) {
            Node n;
            n.key = key;
            n.i = ni;
            n.j = nj;
            n.k = nk;
            n.g = std::numeric_limits<double>::infinity();
            n.valid = s.inCylinder(np) &&
                      map.isSphereClear(np, params.robot_radius, params.allow_unknown);
            n.unknown = n.valid && map.isUnknown(np);
            idx = table.insert(n, slot);
          }
          Node& n = nodes[static_cast<std::size_t>(idx)];
          if (!n.valid || n.closed) continue;
          // Lattice moves with a vertical part are at least 35° steep: they need known space
          // round the body at the state (cached) and along the move, sampled exactly as
          // steepThroughUnknown samples a straight segment, so that the path's own check agrees.
          if (dk != 0 && s.steep_moves_limited && (np - start).norm() <= params.body_range) {
            if (n.body_known < 0) {
              n.body_known = map.isSphereClear(np, params.body_radius, false) ? 1 : 0;
            }
            if (n.body_known == 0) continue;
            if (steepThroughUnknown(map, cp, np, params.unknown_max_slope_deg, params.body_radius,
                                    start, params.body_range)) {
              continue;
            }
          }
          if (check_edges && !map.isSegmentFree(cp, np, params.allow_unknown)) continue;
          const double step_len = params.step * std::sqrt(double(di * di + dj * dj + dk * dk));
          const double g = c.g + step_len * (n.unknown ? params.unknown_penalty : 1.0);
          if (g < n.g) {
            n.g = g;
            n.parent = cur;
            push({g + kTieBreak * (np - goal).norm(), idx});
          }
        }
      }
    }
  }
  if (reached < 0) return none();

  std::vector<Eigen::Vector3d>& raw = scratch.raw;
  raw.clear();
  for (int n = reached; n >= 0; n = nodes[static_cast<std::size_t>(n)].parent) {
    const Node& node = nodes[static_cast<std::size_t>(n)];
    raw.push_back(s.position(node.i, node.j, node.k));
  }
  std::reverse(raw.begin(), raw.end());
  raw.front() = start;
  if ((raw.back() - goal).norm() > 1e-9 && s.segmentClear(raw.back(), goal)) raw.push_back(goal);

  // Line-of-sight shortcutting: from each kept waypoint, jump straight to the end when that is
  // clear, otherwise keep the last lattice state still in sight. Consecutive lattice moves were
  // already accepted by the search.
  std::vector<Eigen::Vector3d>& waypoints = out.waypoints;
  waypoints.clear();
  waypoints.push_back(raw.front());
  std::size_t anchor = 0;
  while (anchor + 1 < raw.size()) {
    std::size_t next = raw.size() - 1;
    if (next > anchor + 1 && !s.segmentClear(raw[anchor], raw[next])) {
      next = anchor + 1;
      while (next + 1 < raw.size() - 1 && s.segmentClear(raw[anchor], raw[next + 1])) ++next;
    }
    waypoints.push_back(raw[next]);
    anchor = next;
  }
  out.cost = 0.0;
  for (std::size_t w = 1; w < waypoints.size(); ++w) {
    out.cost += s.segmentCost(waypoints[w - 1], waypoints[w]);
  }
  return true;
}

}  // namespace topex
