#include "topex/frontier/der_set.hpp"

#include "topex/common/map_assign.hpp"

#include <Eigen/Eigenvalues>

#include <algorithm>
#include <cassert>
#include <stdexcept>
#include <string>
#include <utility>

#include "point_cloud_ops.hpp"

namespace topex {
namespace {

// Capacity for `n`, at least doubled when it grows, so that a region gaining a few points every
// period reallocates only now and then.
template <typename T>
void reserveGrowing(std::vector<T>& v, std::size_t n) {
  if (v.capacity() < n) v.reserve(std::max(n, 2 * v.capacity()));
}

// Lexicographic, for sorting points to drop exact copies.
bool lexicographicLess(const Eigen::Vector3d& a, const Eigen::Vector3d& b) {
  return std::lexicographical_compare(a.data(), a.data() + 3, b.data(), b.data() + 3);
}

// Union of two regions' points, down-sampled (MergeRegions), left in `scratch.reduced` and its
// hull in `scratch.merged_hull`; returns false when neither hull exists.
//
// Down-sampling a region a voxel or two across leaves fewer than four points, too few for a
// hull. The region is then kept as the corners of the raw union's hull: its own frontier points,
// all the hull needs, and a checkpoint re-hulls a region from its points. Exact copies among
// them are dropped, except that a region of copies of one point keeps four (qhull's joggle makes
// the same tiny hull of them as it made of the cluster). So the region's points stay within the
// distinct points it was ever given and stop growing when they recur: keeping the raw union, as
// before, let a region the hovering vehicle saw again each period gain the same points each
// period, without limit.
bool mergedPoints(const std::vector<Eigen::Vector3d>& existing,
                  const std::vector<Eigen::Vector3d>& added, double leaf, DerScratch& scratch) {
  constexpr std::size_t kHullPoints = 4;
  std::vector<Eigen::Vector3d>& all = scratch.merged;
  all.clear();
  all.insert(all.end(), existing.begin(), existing.end());
  all.insert(all.end(), added.begin(), added.end());
  detail::voxelDownsample(all, leaf, scratch.voxel, scratch.reduced);
  if (ConvexPolyhedron::fromPoints(scratch.reduced, scratch.hull_scratch, scratch.merged_hull)) {
    return true;
  }
  if (!ConvexPolyhedron::fromPoints(all, scratch.hull_scratch, scratch.merged_hull)) {
    return false;
  }
  std::vector<Eigen::Vector3d>& corners = scratch.reduced;
  const std::vector<Eigen::Vector3d>& vertices = scratch.merged_hull.vertices();
  reserveGrowing(corners, std::max(vertices.size(), kHullPoints));
  corners.assign(vertices.begin(), vertices.end());
  std::sort(corners.begin(), corners.end(), lexicographicLess);
  corners.erase(std::unique(corners.begin(), corners.end()), corners.end());
  for (std::size_t k = 0; corners.size() < kHullPoints; ++k) corners.push_back(corners[k]);
  // The hull of the points kept, which is the hull a checkpoint makes of them.
  if (ConvexPolyhedron::fromPoints(corners, scratch.hull_scratch, scratch.merged_hull)) return true;
  // qhull refusing a subset of points it has just hulled would leave the merge without a hull;
  // the raw union then, as before, rather than a merge that fails.
  reserveGrowing(corners, all.size());
  corners = all;
  return ConvexPolyhedron::fromPoints(corners, scratch.hull_scratch, scratch.merged_hull);
}

// A merge's result into `region`. Copies, not moves: the region's vectors keep their capacity,
// the hull's reserved for the largest hull of as many points, so that the next period's merge
// into it needs no memory unless the region gains points.
void takeMerged(Der& region, const DerScratch& scratch) {
  reserveGrowing(region.points, scratch.reduced.size());
  region.points = scratch.reduced;
  region.polyhedron.reserve(region.points.size());
  region.polyhedron = scratch.merged_hull;
}

// True when some point of `a` lies within `tolerance` of some point of `b`.
bool contiguous(const std::vector<Eigen::Vector3d>& a, const Eigen::AlignedBox3d& a_box,
                const std::vector<Eigen::Vector3d>& b, const Eigen::AlignedBox3d& b_box,
                double tolerance) {
  Eigen::AlignedBox3d grown = a_box;
  grown.min().array() -= tolerance;
  grown.max().array() += tolerance;
  if (!grown.intersects(b_box)) return false;
  const double tol_sq = tolerance * tolerance;
  for (const Eigen::Vector3d& p : b) {
    if (!grown.contains(p)) continue;
    for (const Eigen::Vector3d& q : a) {
      if ((p - q).squaredNorm() <= tol_sq) return true;
    }
  }
  return false;
}

}  // namespace

DerSet::DerSet(const DerParams& params) : params_(params) {}

std::vector<int> DerSet::update(std::span<const Eigen::Vector3d> frontier_points,
                                const OccupancyMap& map, const PolyhedronSet& coverage) {
  DerScratch scratch;
  std::vector<int> touched;
  update(frontier_points, map, coverage, scratch, touched);
  return touched;
}

void DerSet::update(std::span<const Eigen::Vector3d> frontier_points, const OccupancyMap& map,
                    const PolyhedronSet& coverage, DerScratch& scratch,
                    std::vector<int>& touched) {
  std::vector<Eigen::Vector3d>& points = scratch.points;
  points.clear();
  for (const Eigen::Vector3d& p : frontier_points) {
    if (p.allFinite()) {
      points.push_back(p);
    }
  }

  touched.clear();
  // Alg. 1, line 1.
  EuclideanClusterScratch& clustering = scratch.clustering;
  detail::euclideanClusters(points, params_.cluster_tolerance, params_.min_cluster_size,
                            clustering);
  for (std::size_t c = 0; c < clustering.clusters(); ++c) {
    // Line 4: GenerateDistinctiveRegion.
    std::vector<Eigen::Vector3d>& cluster_points = scratch.cluster_points;
    cluster_points.clear();
    for (int i : clustering.cluster(c)) {
      cluster_points.push_back(points[static_cast<std::size_t>(i)]);
    }
    ConvexPolyhedron& hull = scratch.hull;
    if (!ConvexPolyhedron::fromPoints(cluster_points, scratch.hull_scratch, hull)) {
      continue;
    }

    // Line 5: NearbyExistDistinctiveRegions, nearest centroid first (ties by id). Regions added
    // earlier in this same call count as existing, as V_E grows inside the loop of Alg. 1.
    std::vector<std::pair<double, int>>& nearby = scratch.nearby;
    nearby.clear();
    const double radius_sq = params_.merge_search_radius * params_.merge_search_radius;
    for (const auto& [id, region] : regions_) {
      const double d_sq = (region.polyhedron.centroid() - hull.centroid()).squaredNorm();
      if (d_sq <= radius_sq) {
        nearby.emplace_back(d_sq, id);
      }
    }
    std::sort(nearby.begin(), nearby.end());

    // Same cluster of F, split only by time: merge into every region it touches.
    bool merged = false;
    if (params_.merge_contiguous) {
      std::vector<int>& touching = scratch.touching;
      touching.clear();
      for (const auto& [id, region] : regions_) {
        if (contiguous(cluster_points, hull.boundingBox(), region.points,
                       region.polyhedron.boundingBox(), params_.cluster_tolerance)) {
          touching.push_back(id);
        }
      }
      if (!touching.empty()) {
        Der& keep = regions_.at(touching.front());
        std::vector<Eigen::Vector3d>& added = scratch.added;
        reserveGrowing(added, cluster_points.size());
        added = cluster_points;
        for (std::size_t k = 1; k < touching.size(); ++k) {
          const Der& other = regions_.at(touching[k]);
          added.insert(added.end(), other.points.begin(), other.points.end());
        }
        if (mergedPoints(keep.points, added, params_.point_leaf, scratch)) {
          takeMerged(keep, scratch);
          touched.push_back(keep.id);
          for (std::size_t k = 1; k < touching.size(); ++k) regions_.erase(touching[k]);
          merged = true;
        }
      }
    }

    // Lines 8-14: merge into the first nearby region with mutual visibility.
    for (const auto& [d_sq, id] : nearby) {
      if (merged) break;
      auto found = regions_.find(id);
      if (found == regions_.end()) continue;
      Der& region = found->second;
      if (!mutuallyVisible(hull, region.polyhedron, map, coverage)) {
        continue;
      }
      if (!mergedPoints(region.points, cluster_points, params_.point_leaf, scratch)) {
        continue;
      }
      takeMerged(region, scratch);
      touched.push_back(id);
      merged = true;
      break;
    }

    // Lines 15-17.
    if (!merged) {
      const int id = next_id_++;
      regions_.emplace(id, Der{id, cluster_points, hull});
      touched.push_back(id);
    }
  }

  std::sort(touched.begin(), touched.end());
  touched.erase(std::unique(touched.begin(), touched.end()), touched.end());
  std::erase_if(touched, [&](int id) { return regions_.count(id) == 0; });
}

void DerSet::splitAround(const Eigen::Vector3d& p, HullScratch& scratch, std::vector<int>& created,
                         std::vector<int>& removed) {
  std::vector<int> around;
  for (const auto& [id, region] : regions_) {
    if (region.polyhedron.contains(p)) around.push_back(id);
  }
  for (int id : around) {
    const Der& region = regions_.at(id);
    Eigen::Vector2d mean = Eigen::Vector2d::Zero();
    for (const Eigen::Vector3d& q : region.points) mean += q.head<2>();
    mean /= static_cast<double>(region.points.size());
    Eigen::Matrix2d cov = Eigen::Matrix2d::Zero();
    for (const Eigen::Vector3d& q : region.points) {
      const Eigen::Vector2d d = q.head<2>() - mean;
      cov += d * d.transpose();
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix2d> eig(cov);
    const Eigen::Vector2d axis = eig.eigenvectors().col(1);  // the larger eigenvalue's
    std::vector<Eigen::Vector3d> halves[2];
    for (const Eigen::Vector3d& q : region.points) {
      halves[(q.head<2>() - p.head<2>()).dot(axis) >= 0.0 ? 1 : 0].push_back(q);
    }
    const auto min_points = static_cast<std::size_t>(params_.min_region_points);
    if (halves[0].size() < min_points || halves[1].size() < min_points) continue;
    ConvexPolyhedron hulls[2];
    if (!ConvexPolyhedron::fromPoints(halves[0], scratch, hulls[0]) ||
        !ConvexPolyhedron::fromPoints(halves[1], scratch, hulls[1])) {
      continue;
    }
    regions_.erase(id);
    removed.push_back(id);
    for (int k = 0; k < 2; ++k) {
      const int new_id = next_id_++;
      regions_.emplace(new_id, Der{new_id, std::move(halves[k]), std::move(hulls[k])});
      created.push_back(new_id);
    }
  }
}

DerSet::Pruned DerSet::pruneCovered(const ConvexPolyhedron& coverage, double point_margin) {
  Pruned result;
  HullScratch scratch;
  pruneCovered(coverage, point_margin, scratch, result);
  return result;
}

void DerSet::pruneCovered(const ConvexPolyhedron& coverage, double point_margin,
                          HullScratch& scratch, Pruned& out) {
  assert(point_margin >= 0.0);
  out.removed.clear();
  out.changed.clear();
  Eigen::AlignedBox3d reach = coverage.boundingBox();
  reach.min().array() -= point_margin;
  reach.max().array() += point_margin;
  for (auto it = regions_.begin(); it != regions_.end();) {
    Der& region = it->second;
    if (!reach.intersects(region.polyhedron.boundingBox())) {
      ++it;
      continue;
    }
    // §IV-B: a frontier node whose centroid a new coverage polyhedron contains is deleted.
    bool drop = coverage.contains(region.polyhedron.centroid());
    if (!drop) {
      const std::size_t before = region.points.size();
      // With the margin, a region of wall points just beyond the rays' ends (where a ray
      // stops, short of the occupied cell its hit lies in) goes as a new point there would not
      // have become frontier.
      std::erase_if(region.points,
                    [&](const Eigen::Vector3d& p) { return coverage.contains(p, point_margin); });
      if (region.points.size() == before) {
        ++it;
        continue;
      }
      // Re-hulled in place, in the region's own storage; a region that fails is dropped, so
      // what a failed build leaves in it does not matter.
      if (static_cast<int>(region.points.size()) >= params_.min_region_points &&
          ConvexPolyhedron::fromPoints(region.points, scratch, region.polyhedron)) {
        out.changed.push_back(it->first);
      } else {
        drop = true;
      }
    }
    if (drop) {
      out.removed.push_back(it->first);
      it = regions_.erase(it);
    } else {
      ++it;
    }
  }
}

bool DerSet::mutuallyVisible(const ConvexPolyhedron& a, const ConvexPolyhedron& b,
                             const OccupancyMap& map, const PolyhedronSet& coverage) const {
  // A centroid inside (or on) a coverage polyhedron is known space. By Fig. 3 every line of
  // sight to it is "interrupted by the coverage region", so such a pair never merges; the region
  // itself goes once pruneCovered meets a coverage polyhedron holding its centroid (Alg. 2's
  // frontier-node deletion). Tested up front, so a centroid on a facet, which the segments would
  // only graze, is treated the same way.
  if (coverage.containsAny(a.centroid()) || coverage.containsAny(b.centroid())) {
    return false;
  }
  // A hull of points scanned on one surface has its centroid on (in) that surface, i.e. in an
  // occupied cell; a segment ending there would always count as blocked. Such an end is pulled
  // back by the margin, like the vertex end. A centroid buried deeper than the margin inside an
  // obstacle stays blocked: nothing can see it.
  const double margin = params_.visibility_margin;
  const auto sees = [&](const Eigen::Vector3d& vertex, const Eigen::Vector3d& target,
                        bool target_occupied) {
    const Eigen::Vector3d d = target - vertex;
    const double length = d.norm();
    const double end_cut = target_occupied ? margin : 0.0;
    if (length <= margin + end_cut) {
      return true;
    }
    const Eigen::Vector3d dir = d / length;
    // Vertices are frontier points, i.e. scan hits lying in occupied cells: skip the margin.
    const Eigen::Vector3d from = vertex + margin * dir;
    const Eigen::Vector3d to = target - end_cut * dir;
    return !coverage.cutsSegment(from, to) && map.isSegmentFree(from, to, /*unknown_is_free=*/true);
  };
  const bool a_occupied = map.isOccupied(a.centroid());
  const bool b_occupied = map.isOccupied(b.centroid());
  for (const Eigen::Vector3d& v : a.vertices()) {
    if (!sees(v, b.centroid(), b_occupied)) {
      return false;
    }
  }
  for (const Eigen::Vector3d& v : b.vertices()) {
    if (!sees(v, a.centroid(), a_occupied)) {
      return false;
    }
  }
  return true;
}

const Der* DerSet::find(int id) const {
  const auto it = regions_.find(id);
  return it == regions_.end() ? nullptr : &it->second;
}

void DerSet::restore(std::vector<Der> regions, int next_id) {
  std::map<int, Der> restored;
  for (Der& region : regions) {
    const int id = region.id;
    if (id < 0 || id >= next_id) {
      throw std::invalid_argument("region id " + std::to_string(id) + " outside [0, " +
                                  std::to_string(next_id) + ")");
    }
    if (!restored.emplace(id, std::move(region)).second) {
      throw std::invalid_argument("region id " + std::to_string(id) + " twice");
    }
  }
  regions_ = std::move(restored);
  next_id_ = next_id;
}

void DerSet::assign(const DerSet& other) {
  params_ = other.params_;
  next_id_ = other.next_id_;
  assignKeepingNodes(regions_, other.regions_, [](Der& to, const Der& from) { to = from; });
}

}  // namespace topex
