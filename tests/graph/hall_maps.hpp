#pragma once
// The cylinder A* tests' maps: a hall along x, the same with a wall and a gap across it, each
// scanned from a row of poses, shared by the plain and the scratch tests so both search the same
// maps.

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "../mapping/synthetic_world.hpp"
#include "topex/mapping/occupancy_map.hpp"

namespace topex::test {

// A 26 m × 12 m × 3.2 m hall along x; the axis of every query is y = z = 0.
inline SyntheticWorld hall() {
  return {{Eigen::Vector3d(-3, -6, -1.6), Eigen::Vector3d(23, 6, 1.6)}, {}, true};
}

// The hall with a wall across it at x = 10 and a 2 m gap at y ∈ [2.6, 4.6] (a detour of
// thousands of expansions).
inline SyntheticWorld hallWithGap() {
  SyntheticWorld w = hall();
  w.solids.push_back({Eigen::Vector3d(9.8, -6, -1.6), Eigen::Vector3d(10.2, 2.6, 1.6)});
  w.solids.push_back({Eigen::Vector3d(9.8, 4.6, -1.6), Eigen::Vector3d(10.2, 6, 1.6)});
  return w;
}

// The world scanned from (x, y, 0.05) for every x in xs and y in {-3, 0, 3.6}.
inline std::unique_ptr<OccupancyMap> scanned(const SyntheticWorld& world,
                                             const std::vector<double>& xs,
                                             const MapParams& params = {}) {
  auto map = std::make_unique<OccupancyMap>(params);
  const auto dirs = sphereDirections(10000);
  for (double x : xs) {
    for (double y : {-3.0, 0.0, 3.6}) {
      const Eigen::Vector3d o(x, y, 0.05);
      map->insertScan(world.scan(o, dirs), o);
    }
  }
  return map;
}

// The three maps, built once per test suite: the open hall and the hall with the gap scanned
// along their length, and the open hall seen only from its start at 8 m detection range.
class HallMapsTest : public ::testing::Test {
 protected:
  static void SetUpTestSuite() {
    open_ = scanned(hall(), {0, 4, 8, 12, 16, 20});
    gap_ = scanned(hallWithGap(), {0, 4, 8, 12, 16, 20});
    MapParams short_range;
    short_range.detection_range = 8.0;
    partial_ = scanned(hall(), {0, 2}, short_range);
  }
  static void TearDownTestSuite() {
    open_.reset();
    gap_.reset();
    partial_.reset();
  }
  inline static std::unique_ptr<OccupancyMap> open_;
  inline static std::unique_ptr<OccupancyMap> gap_;
  inline static std::unique_ptr<OccupancyMap> partial_;
};

}  // namespace topex::test
