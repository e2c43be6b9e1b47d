#pragma once
// Distinctive exploration regions (DERs) and Algorithm 1: frontier points clustered, hulled and
// merged into existing regions that they share mutual visibility with.

#include "topex/frontier/frontier_points.hpp"
#include "topex/geometry/convex_polyhedron.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <cstddef>
#include <cstdint>
#include <map>
#include <span>
#include <utility>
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
  // A region round the robot is split in two (DerSet::splitAround). Mine seed 8: the first
  // scans made one region of the hall round the start, its centroid 2 m from the robot; it was
  // reached, not covered, given up, and the run called complete at 3.8 % after 2 s.
  bool split_around_robot = true;
};

// One DER: its frontier points and their hull Λ_DER.
struct Der {
  int id = -1;
  std::vector<Eigen::Vector3d> points;
  ConvexPolyhedron polyhedron;
};

// Working storage of Alg. 1's Euclidean clustering: the points on a grid of cells about one
// tolerance wide, sorted by cell, and the breadth-first search's queue, which is left holding
// the clusters. Kept by its owner between calls, so that once it has held the largest input a
// call allocates nothing.
struct EuclideanClusterScratch {
  struct Entry {  // a point's grid cell and its index
    std::int64_t x = 0, y = 0, z = 0;
    int point = 0;
  };
  struct Cell {
    std::int64_t x = 0, y = 0, z = 0;
    int first = 0, last = 0;  // its points: entries[first, last)
  };
  std::vector<Eigen::Vector3f> cloud;  // the points in single precision, as PCL's k-d tree has them
  std::vector<Entry> entries;          // sorted by cell, then by point
  std::vector<Cell> cells;             // the occupied cells, sorted
  std::vector<int> cell_of_point;
  std::vector<int> neighbor_cells;     // occupied cells around cell c (c included):
  std::vector<int> neighbor_starts;    //   neighbor_cells[neighbor_starts[c], neighbor_starts[c + 1])
  std::vector<unsigned char> processed;
  // The result: cluster k is members[starts[k], starts[k + 1]).
  std::vector<int> members;
  std::vector<int> starts;

  std::size_t clusters() const { return starts.empty() ? 0 : starts.size() - 1; }
  std::span<const int> cluster(std::size_t k) const {
    return std::span<const int>(members).subspan(
        static_cast<std::size_t>(starts[k]), static_cast<std::size_t>(starts[k + 1] - starts[k]));
  }
};

// Working storage of DerSet::update, for the overload that allocates nothing once grown. Kept
// outside the DerSet, which is copied for other threads to read.
struct DerScratch {
  std::vector<Eigen::Vector3d> points;  // the finite frontier points
  EuclideanClusterScratch clustering;
  std::vector<Eigen::Vector3d> cluster_points;
  ConvexPolyhedron hull;                // the cluster's, Alg. 1 line 4
  std::vector<std::pair<double, int>> nearby;
  std::vector<int> touching;
  std::vector<Eigen::Vector3d> added;   // a merge's new points
  std::vector<Eigen::Vector3d> merged;  // a merge's union of points, then down-sampled
  std::vector<Eigen::Vector3d> reduced;
  ConvexPolyhedron merged_hull;
  VoxelDownsampleScratch voxel;
  HullScratch hull_scratch;  // the hulls' working memory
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
  // The same, bit for bit, with the working vectors taken from `scratch` and the ids written
  // into `touched` (its previous contents replaced). Once the scratch, `touched` and the
  // regions' own vectors have held a period this large, a period that creates no region
  // allocates nothing (a region absorbed by a merge is freed).
  void update(std::span<const Eigen::Vector3d> frontier_points, const OccupancyMap& map,
              const PolyhedronSet& coverage, DerScratch& scratch, std::vector<int>& touched);

  // Removes points that `coverage` now contains, or lie within `point_margin` outside it (the
  // margin a new frontier point is held to, FrontierParams::coverage_margin); drops regions
  // whose centroid it contains or that keep too few points, and re-hulls the rest. Returns
  // {removed ids, changed ids}.
  struct Pruned {
    std::vector<int> removed;
    std::vector<int> changed;
  };
  Pruned pruneCovered(const ConvexPolyhedron& coverage, double point_margin = 0.0);
  // The same, the hulls computed on `scratch` and the ids written into `out` (its previous
  // contents replaced): once both have grown, a pruning allocates nothing.
  void pruneCovered(const ConvexPolyhedron& coverage, double point_margin, HullScratch& scratch,
                    Pruned& out);

  // Splits each region whose hull contains `p` (the robot's place: a region round it, whose
  // centroid it stands at without seeing the region) in two, by the vertical plane through p
  // across the region's longest horizontal spread; each half keeps min_region_points or the
  // region stays whole. The new regions' ids are appended to `created`, the split ones' to
  // `removed`.
  void splitAround(const Eigen::Vector3d& p, HullScratch& scratch, std::vector<int>& created,
                   std::vector<int>& removed);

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
  // Becomes a copy of `other`, keeping this set's storage for the regions both have (their map
  // nodes and vectors), so refreshing a snapshot of an unchanged set of ids allocates nothing.
  void assign(const DerSet& other);

 private:
  DerParams params_;
  std::map<int, Der> regions_;
  int next_id_ = 0;
};

}  // namespace topex
