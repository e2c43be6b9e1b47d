#pragma once
// The polyhedron-generation stage: a coverage polyhedron where the robot is, once it has moved
// a coverage spacing from the last one.

#include "topex/mapping/coverage_polyhedron.hpp"
#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <optional>

namespace topex {

class CoverageSampler {
 public:
  // `spacing`: m the robot moves between polyhedra. `reduced_rays` > 0: a second, cheaper ray
  // set for a stage that sheds work under overload.
  CoverageSampler(const CoverageParams& params, double spacing, int reduced_rays = 0);

  // A new polyhedron at p, or nullopt when the last one is closer than the spacing or the rays
  // from p span no volume (then the next call tries again). `reduced`: with the reduced ray set,
  // if there is one.
  std::optional<ConvexPolyhedron> sample(const OccupancyMap& map, const Eigen::Vector3d& p,
                                         bool reduced = false);

  bool hasSampled() const { return have_; }
  // Where the last polyhedron was made, if any; restore() takes it back (a checkpoint's).
  std::optional<Eigen::Vector3d> lastSample() const;
  void restore(const std::optional<Eigen::Vector3d>& last);

 private:
  CoveragePolyhedronBuilder builder_;
  std::optional<CoveragePolyhedronBuilder> reduced_;
  double spacing_;
  bool have_ = false;
  Eigen::Vector3d last_ = Eigen::Vector3d::Zero();
};

}  // namespace topex
