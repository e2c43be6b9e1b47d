#pragma once
// Cylinder-constrained A* (paper §IV-B): grid A* through the occupancy map whose states may not
// leave a cylinder around the start–goal segment, with radius proportional to its length.

#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <limits>
#include <utility>
#include <vector>

namespace topex {

struct CylinderAstarParams {
  double step = 0.4;               // m, lattice spacing of A* states (26-connected)
  double radius_factor = 0.5;      // cylinder radius r = radius_factor · |goal − start|
  double min_radius = 1.5;         // m, floor on r so short links can still bend round a corner
  double robot_radius = 0.5;       // m, clearance a state needs from occupied cells
  bool allow_unknown = true;       // unknown cells are traversable (optimistic planning)
  double unknown_penalty = 1.5;    // cost multiplier for a step ending in unknown space
  double unknown_max_slope_deg = 15.0;  // deg, see body_radius
  // Within body_range of the start, a climb or descent steeper than unknown_max_slope_deg also
  // needs every cell within body_radius known free: unknown space beside it is often a floor or
  // ceiling the ±15° LiDAR never saw. Level moves may pass unknown space, which the sensor sees
  // ahead of them; farther states are replanned before they are reached. 0 turns it off.
  double body_radius = 0.0;        // m
  double body_range = 3.0;         // m
  double goal_tolerance = 0.6;     // m, ε: a state this close to the goal ends the search
  int max_expansions = 30000;      // hard bound on work per query
};

struct Path {
  std::vector<Eigen::Vector3d> waypoints;  // start … goal; empty when none found
  double cost = std::numeric_limits<double>::infinity();
  bool found() const { return !waypoints.empty(); }
};

// The search's working memory, kept by a caller that searches every period (STYLE.md rule 7):
// once it has held the largest search, a query allocates nothing. Its contents between calls
// mean nothing.
struct CylinderAstarScratch {
  struct Node {
    std::uint64_t key = 0;  // lattice coordinates relative to the start state, packed
    int i = 0, j = 0, k = 0;
    double g = 0.0;
    int parent = -1;
    bool valid = false;    // inside the cylinder and clear of obstacles
    bool unknown = false;  // its cell is unknown space
    bool closed = false;
    signed char body_known = -1;  // all known free within body_radius: 1, not: 0, not asked: -1
  };
  std::vector<int> slots;                    // open addressing: lattice key → index into nodes
  std::vector<Node> nodes;
  std::vector<std::pair<double, int>> open;  // binary heap of (f, node index), least f on top
  std::vector<Eigen::Vector3d> raw;          // the lattice path before shortcutting
};

// A path from start to goal, or an empty Path (cost ∞) when every route leaves the cylinder,
// collides, or exceeds max_expansions. The goal itself need not be collision free (it may be a
// frontier centroid inside unknown space); the search stops within goal_tolerance of it.
Path cylinderAstar(const OccupancyMap& map, const Eigen::Vector3d& start,
                   const Eigen::Vector3d& goal, const CylinderAstarParams& params);

// The same search on the caller's scratch, written into `out` (its previous waypoints replaced,
// their capacity kept): the same path and cost. Returns out.found().
bool cylinderAstar(const OccupancyMap& map, const Eigen::Vector3d& start,
                   const Eigen::Vector3d& goal, const CylinderAstarParams& params,
                   CylinderAstarScratch& scratch, Path& out);

// True when the segment is steeper than max_slope_deg and some point along it within `range`
// of `near` has unknown space within body_radius: CylinderAstarParams::body_radius's rule for a
// straight move.
bool steepThroughUnknown(const OccupancyMap& map, const Eigen::Vector3d& a,
                         const Eigen::Vector3d& b, double max_slope_deg, double body_radius,
                         const Eigen::Vector3d& near, double range);

}  // namespace topex
