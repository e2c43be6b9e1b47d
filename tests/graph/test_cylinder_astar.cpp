#include "topex/graph/cylinder_astar.hpp"

#include "../mapping/synthetic_world.hpp"
#include "hall_maps.hpp"

#include <gtest/gtest.h>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <memory>

namespace topex {
namespace {

using Eigen::Vector3d;
using test::Box;
using test::SyntheticWorld;


class CylinderAstarTest : public test::HallMapsTest {};

double length(const Path& p) {
  double l = 0.0;
  for (std::size_t i = 1; i < p.waypoints.size(); ++i) {
    l += (p.waypoints[i] - p.waypoints[i - 1]).norm();
  }
  return l;
}

void expectClear(const OccupancyMap& map, const Path& path, double robot_radius) {
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    EXPECT_TRUE(map.isSegmentFree(path.waypoints[i - 1], path.waypoints[i], true)) << i;
    const Vector3d& a = path.waypoints[i - 1];
    const Vector3d& b = path.waypoints[i];
    for (double t = 0.0; t <= 1.0; t += 0.02) {
      EXPECT_TRUE(map.isSphereClear(a + t * (b - a), robot_radius - 0.05, true))
          << "segment " << i << " t " << t;
    }
  }
}

TEST_F(CylinderAstarTest, StraightFreeHall) {
  const Vector3d start(0, 0, 0), goal(20, 0, 0);
  const Path path = cylinderAstar(*open_, start, goal, {});
  ASSERT_TRUE(path.found());
  EXPECT_TRUE(path.waypoints.front().isApprox(start));
  EXPECT_TRUE(path.waypoints.back().isApprox(goal));
  EXPECT_LE(path.waypoints.size(), 3u);
  EXPECT_NEAR(path.cost, 20.0, 0.2);
  EXPECT_NEAR(path.cost, length(path), 1e-9);  // all known free: no penalty
  for (const Vector3d& w : path.waypoints) EXPECT_LT(w.tail<2>().norm(), 0.6);
  CylinderAstarParams strict;
  strict.allow_unknown = false;
  EXPECT_TRUE(cylinderAstar(*open_, start, goal, strict).found());
}

TEST_F(CylinderAstarTest, FindsTheGapInsideTheCylinder) {
  const Vector3d start(0, 0, 0), goal(20, 0, 0);
  const CylinderAstarParams params;  // r = 0.5 · 20 m = 10 m
  const Path path = cylinderAstar(*gap_, start, goal, params);
  ASSERT_TRUE(path.found());
  EXPECT_TRUE(path.waypoints.back().isApprox(goal));
  EXPECT_GT(path.cost, 2.0 * std::sqrt(100.0 + 3.0 * 3.0));  // through (10, ≥3.0): clear of the edge
  EXPECT_LT(path.cost, 24.0);
  expectClear(*gap_, path, params.robot_radius);
  bool crossed = false;
  for (std::size_t i = 1; i < path.waypoints.size(); ++i) {
    const Vector3d& a = path.waypoints[i - 1];
    const Vector3d& b = path.waypoints[i];
    if ((a.x() - 10.0) * (b.x() - 10.0) <= 0.0 && a.x() != b.x()) {
      const double y = a.y() + (b.y() - a.y()) * (10.0 - a.x()) / (b.x() - a.x());
      EXPECT_GT(y, 2.6 + 0.4);
      EXPECT_LT(y, 4.6 - 0.4);
      crossed = true;
    }
  }
  EXPECT_TRUE(crossed);
  EXPECT_LE(path.waypoints.size(), 6u);
}

// The same wall, but the cylinder is too thin to reach the gap: no path. Widen it and the same
// query succeeds, so it is the cylinder that constrains the search.
TEST_F(CylinderAstarTest, GapOutsideTheCylinderIsNotUsed) {
  const Vector3d start(0, 0, 0), goal(20, 0, 0);
  CylinderAstarParams thin;
  thin.radius_factor = 0.05;
  thin.min_radius = 1.5;
  EXPECT_FALSE(cylinderAstar(*gap_, start, goal, thin).found());
  EXPECT_TRUE(std::isinf(cylinderAstar(*gap_, start, goal, thin).cost));
  CylinderAstarParams wide = thin;
  wide.min_radius = 5.0;
  const Path path = cylinderAstar(*gap_, start, goal, wide);
  ASSERT_TRUE(path.found());
  for (const Vector3d& w : path.waypoints) EXPECT_LE(w.tail<2>().norm(), 5.0 + 1e-9);
}

TEST_F(CylinderAstarTest, GoalInUnknownSpace) {
  const Vector3d start(0, 0, 0), goal(20, 0, 0);
  ASSERT_TRUE(partial_->isUnknown(goal));
  CylinderAstarParams params;
  const Path path = cylinderAstar(*partial_, start, goal, params);
  ASSERT_TRUE(path.found());
  EXPECT_LE((path.waypoints.back() - goal).norm(), params.goal_tolerance);
  // Roughly 10 of the 20 m lie in unknown space and cost 1.5× each.
  EXPECT_GT(path.cost, length(path) + 0.3 * 10.0);
  params.allow_unknown = false;
  EXPECT_FALSE(cylinderAstar(*partial_, start, goal, params).found());
}

TEST_F(CylinderAstarTest, MaxExpansionsBoundsTheSearch) {
  const Vector3d start(0, 0, 0), goal(20, 0, 0);
  CylinderAstarParams params;
  params.max_expansions = 40;  // the straight line alone needs 50 expansions
  EXPECT_FALSE(cylinderAstar(*open_, start, goal, params).found());
  params.max_expansions = 60;
  EXPECT_TRUE(cylinderAstar(*open_, start, goal, params).found());
  params.max_expansions = 200;  // the gap needs a detour far beyond 200 expansions
  EXPECT_FALSE(cylinderAstar(*gap_, start, goal, params).found());
}

TEST_F(CylinderAstarTest, StartNextToAWallAndGoalWithinTolerance) {
  const Vector3d near_wall(2, -5.7, 0);  // 0.3 m from the side wall: the start is always allowed
  const Path path = cylinderAstar(*open_, near_wall, Vector3d(10, -3, 0), {});
  ASSERT_TRUE(path.found());
  EXPECT_TRUE(path.waypoints.front().isApprox(near_wall));
  const Path tiny = cylinderAstar(*open_, Vector3d(1, 1, 0), Vector3d(1.3, 1, 0), {});
  ASSERT_EQ(tiny.waypoints.size(), 2u);
  EXPECT_NEAR(tiny.cost, 0.3, 1e-9);
}

TEST_F(CylinderAstarTest, Bench20m) {
  constexpr int kRuns = 10;
  const Vector3d start(0, 0, 0), goal(20, 0, 0);
  double open_ms = 0.0, gap_ms = 0.0;
  for (int i = 0; i < kRuns; ++i) {
    const auto t0 = std::chrono::steady_clock::now();
    ASSERT_TRUE(cylinderAstar(*open_, start, goal, {}).found());
    const auto t1 = std::chrono::steady_clock::now();
    ASSERT_TRUE(cylinderAstar(*gap_, start, goal, {}).found());
    const auto t2 = std::chrono::steady_clock::now();
    open_ms += std::chrono::duration<double, std::milli>(t1 - t0).count();
    gap_ms += std::chrono::duration<double, std::milli>(t2 - t1).count();
  }
  std::printf("[bench] 20 m cylinder A*: free hall %.2f ms, wall with side gap %.2f ms\n",
              open_ms / kRuns, gap_ms / kRuns);
}

}  // namespace
}  // namespace topex
