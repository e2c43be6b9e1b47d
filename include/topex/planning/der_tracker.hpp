#pragma once
// The DER-clustering stage: frontier points gathered from every scan, and at the planning rate
// the coverage set and the distinctive exploration regions (Alg. 1) brought up to date.

#include "topex/frontier/der_set.hpp"
#include "topex/frontier/frontier_points.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/mapping/scan.hpp"

#include <Eigen/Core>

#include <optional>
#include <vector>

namespace topex {

// What one planning period changed, for the graph stage.
struct DerUpdate {
  int coverage_index = -1;   // index of the polyhedron added to the coverage set, -1 = none
  std::vector<int> changed;  // DERs created or changed (sorted, unique)
};

class DerTracker {
 public:
  DerTracker(const FrontierParams& frontier, const DerParams& der);

  // §IV-A.2: the scan's frontier points (outside the coverage so far) wait for the next update.
  void addScan(const Scan& scan);

  // Adds `polyhedron` (if any) to the coverage set, prunes what it covers, and clusters the
  // waiting frontier points into the regions.
  DerUpdate update(std::optional<ConvexPolyhedron> polyhedron, const OccupancyMap& map);
  // The same, written into `out` (its previous contents replaced), so that a caller that keeps
  // `out` keeps the capacity of its list of changed regions.
  void update(std::optional<ConvexPolyhedron> polyhedron, const OccupancyMap& map,
              DerUpdate& out);

  const PolyhedronSet& coverage() const { return coverage_; }
  const DerSet& ders() const { return ders_; }
  bool hasCoverage() const { return coverage_.size() > 0; }
  std::size_t waitingPoints() const { return buffer_.size(); }
  // Continues from a checkpoint's coverage set and regions. The waiting frontier points are
  // dropped, not restored: they are under one planning period's worth, and the next scans of
  // the same space give them again.
  void restore(PolyhedronSet coverage, DerSet ders);

 private:
  FrontierParams frontier_params_;
  PolyhedronSet coverage_;
  DerSet ders_;
  std::vector<Eigen::Vector3d> buffer_;  // frontier points gathered since the last update
  std::vector<Eigen::Vector3d> kept_;    // scratch: the buffer's points still uncovered
  FrontierScratch frontier_scratch_;     // addScan's working vectors, kept between scans
  std::vector<Eigen::Vector3d> fresh_;   // scratch: one scan's frontier points
  DerScratch der_scratch_;               // update's working vectors, kept between periods
  std::vector<int> updated_;             // scratch: the regions Alg. 1 created or changed
  DerSet::Pruned pruned_;                // scratch: what a new coverage polyhedron pruned
  std::optional<Eigen::Vector3d> robot_;  // the last scan's origin
  std::vector<int> split_removed_;        // scratch: regions split round the robot
};

}  // namespace topex
