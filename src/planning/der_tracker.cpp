#include "topex/planning/der_tracker.hpp"

#include <algorithm>

namespace topex {

DerTracker::DerTracker(const FrontierParams& frontier, const DerParams& der)
    : frontier_params_(frontier), ders_(der) {}

void DerTracker::addScan(const Scan& scan) {
  // The scratch and `fresh_` keep their capacity: once they have held the largest scan, a scan
  // allocates nothing here (STYLE.md rule 7).
  extractFrontierPoints(scan.points, scan.origin, coverage_, frontier_params_, frontier_scratch_,
                        fresh_);
  buffer_.insert(buffer_.end(), fresh_.begin(), fresh_.end());
}

DerUpdate DerTracker::update(std::optional<ConvexPolyhedron> polyhedron, const OccupancyMap& map) {
  DerUpdate out;
  if (polyhedron) {
    out.changed = ders_.pruneCovered(*polyhedron).changed;
    out.coverage_index = coverage_.add(std::move(*polyhedron));
  }
  // Points gathered before the new polyhedron existed may now be covered.
  kept_.clear();
  for (const Eigen::Vector3d& q : buffer_) {
    if (!coverage_.containsAny(q, frontier_params_.coverage_margin)) kept_.push_back(q);
  }
  buffer_.clear();
  if (hasCoverage()) {
    const std::vector<int> updated = ders_.update(kept_, map, coverage_);  // Alg. 1
    out.changed.insert(out.changed.end(), updated.begin(), updated.end());
  }
  std::sort(out.changed.begin(), out.changed.end());
  out.changed.erase(std::unique(out.changed.begin(), out.changed.end()), out.changed.end());
  return out;
}

void DerTracker::restore(PolyhedronSet coverage, DerSet ders) {
  coverage_ = std::move(coverage);
  ders_ = std::move(ders);
  buffer_.clear();
}

}  // namespace topex
