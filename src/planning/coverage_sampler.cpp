#include "topex/planning/coverage_sampler.hpp"

namespace topex {

namespace {

CoverageParams withRays(CoverageParams params, int rays) {
  params.num_rays = rays;
  return params;
}

}  // namespace

CoverageSampler::CoverageSampler(const CoverageParams& params, double spacing, int reduced_rays)
    : builder_(params), spacing_(spacing) {
  if (reduced_rays > 0) reduced_.emplace(withRays(params, reduced_rays));
}

std::optional<ConvexPolyhedron> CoverageSampler::sample(const OccupancyMap& map,
                                                        const Eigen::Vector3d& p, bool reduced) {
  if (have_ && (p - last_).norm() < spacing_) return std::nullopt;
  const CoveragePolyhedronBuilder& builder = reduced && reduced_ ? *reduced_ : builder_;
  std::optional<ConvexPolyhedron> polyhedron = builder.build(map, p);
  if (polyhedron) {
    have_ = true;
    last_ = p;
  }
  return polyhedron;
}

std::optional<Eigen::Vector3d> CoverageSampler::lastSample() const {
  if (!have_) return std::nullopt;
  return last_;
}

void CoverageSampler::restore(const std::optional<Eigen::Vector3d>& last) {
  have_ = last.has_value();
  last_ = last.value_or(Eigen::Vector3d::Zero());
}

}  // namespace topex
