#include "topex/planning/der_tracker.hpp"

#include <algorithm>
#include <utility>

namespace topex {

DerTracker::DerTracker(const FrontierParams& frontier, const DerParams& der)
    : frontier_params_(frontier), ders_(der) {}

void DerTracker::addScan(const Scan& scan) {
  // The scratch and `fresh_` keep their capacity: once they have held the largest scan, a scan
  // allocates nothing here (STYLE.md rule 7).
  extractFrontierPoints(scan.points, scan.origin, coverage_, frontier_params_, frontier_scratch_,
                        fresh_);
  buffer_.insert(buffer_.end(), fresh_.begin(), fresh_.end());
  robot_ = scan.origin;
}

DerUpdate DerTracker::update(std::optional<ConvexPolyhedron> polyhedron, const OccupancyMap& map) {
  DerUpdate out;
  update(std::move(polyhedron), map, out);
  return out;
}

void DerTracker::update(std::optional<ConvexPolyhedron> polyhedron, const OccupancyMap& map,
                        DerUpdate& out) {
  out.coverage_index = -1;
  out.changed.clear();
  if (polyhedron) {
    // Copied, not moved in: `out.changed` keeps its capacity for the periods after.
    ders_.pruneCovered(*polyhedron, frontier_params_.region_margin, der_scratch_.hull_scratch,
                       pruned_);
    out.changed.assign(pruned_.changed.begin(), pruned_.changed.end());
    out.coverage_index = coverage_.add(std::move(*polyhedron));
  }
  // Points gathered before the new polyhedron existed may now be covered.
  kept_.clear();
  for (const Eigen::Vector3d& q : buffer_) {
    if (!coverage_.containsAny(q, frontier_params_.coverage_margin)) kept_.push_back(q);
  }
  buffer_.clear();
  if (hasCoverage()) {
    // Alg. 1, on the tracker's scratch: a period that creates no region allocates nothing.
    ders_.update(kept_, map, coverage_, der_scratch_, updated_);
    out.changed.insert(out.changed.end(), updated_.begin(), updated_.end());
    if (robot_ && ders_.params().split_around_robot) {
      split_removed_.clear();
      ders_.splitAround(*robot_, der_scratch_.hull_scratch, out.changed, split_removed_);
      // A split region's id may be among the changed; it no longer exists.
      std::erase_if(out.changed, [&](int id) { return ders_.find(id) == nullptr; });
    }
  }
  std::sort(out.changed.begin(), out.changed.end());
  out.changed.erase(std::unique(out.changed.begin(), out.changed.end()), out.changed.end());
}

void DerTracker::restore(PolyhedronSet coverage, DerSet ders) {
  coverage_ = std::move(coverage);
  ders_ = std::move(ders);
  buffer_.clear();
}

}  // namespace topex
