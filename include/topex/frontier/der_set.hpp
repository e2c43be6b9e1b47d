#pragma once
// Distinctive exploration regions (DERs) and Algorithm 1: frontier points clustered, hulled and
// merged into existing regions that they share mutual visibility with.

#include "topex/geometry/convex_polyhedron.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <map>
#include <span>
#include <vector>

namespace topex {

struct DerParams {
  double cluster_tolerance = 1.0;     // m, Euclidean clustering distance
  int min_cluster_size = 4;           // points; smaller clusters are noise
  double merge_search_radius = 15.0;  // m, NearbyExistDistinctiveRegions: centroid distance
  double point_leaf = 0.5;            // m, down-sampling of a region's points after a merge
  double visibility_margin = 0.3;     // m, segment ends skipped when testing line of sight
  int min_region_points = 4;          // a region left with fewer points is dropped
  // A new cluster with a point within cluster_tolerance of a region's point is part of the same
  // Euclidean cluster of the accumulated frontier F and merges without the visibility test (the
  // paper clusters F; we cluster it incrementally, one planning period at a time).
  bool merge_contiguous = true;
};

// One DER: its frontier points and their hull Λ_DER.
struct Der {
  int id = -1;
  std::vector<Eigen::Vector3d> points;
  ConvexPolyhedron polyhedron;
};

class DerSet {
 public:
  explicit DerSet(const DerParams& params = {});

  // Algorithm 1. Clusters the frontier points, hulls each cluster and merges it into the regions
  // it touches (see merge_contiguous), else into the first nearby region it has mutual
  // visibility with, else adds it. Regions absorbed by a merge vanish. Returns the ids of the
  // regions created or changed.
  std::vector<int> update(std::span<const Eigen::Vector3d> frontier_points,
                          const OccupancyMap& map, const PolyhedronSet& coverage);

  // Removes points that `coverage` now contains; drops regions whose centroid it contains or
  // that keep too few points, and re-hulls the rest. Returns {removed ids, changed ids}.
  struct Pruned {
    std::vector<int> removed;
    std::vector<int> changed;
  };
  Pruned pruneCovered(const ConvexPolyhedron& coverage);

  // HasMutualVisibility: every vertex of each polyhedron sees the other's centroid without an
  // occupied cell or a coverage polyhedron in between.
  bool mutuallyVisible(const ConvexPolyhedron& a, const ConvexPolyhedron& b,
                       const OccupancyMap& map, const PolyhedronSet& coverage) const;

  const Der* find(int id) const;
  const std::map<int, Der>& regions() const { return regions_; }
  const DerParams& params() const { return params_; }
  // The id the next new region gets.
  int nextId() const { return next_id_; }
  // Replaces the regions with `regions` (a checkpoint's, ids as they were) and the next id with
  // `next_id`. Throws std::invalid_argument on a duplicate id or one not below next_id.
  void restore(std::vector<Der> regions, int next_id);

 private:
  DerParams params_;
  std::map<int, Der> regions_;
  int next_id_ = 0;
};

}  // namespace topex
