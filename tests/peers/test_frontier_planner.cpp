#include "topex/peers/frontier_planner.hpp"

#include <gtest/gtest.h>

#include <cmath>

namespace topex {
namespace {

bool bordersUnknown(const OccupancyMap& map, const Eigen::Vector3d& x, double stride) {
  for (int axis = 0; axis < 3; ++axis) {
    for (double sign : {-1.0, 1.0}) {
      Eigen::Vector3d n = x;
      n[axis] += sign * stride;
      if (map.isUnknown(n)) return true;
    }
  }
  return false;
}

TEST(FrontierPlanner, FrontierCellsAreTheFreeShellOfAKnownBall) {
  FrontierPlanner planner;
  const Eigen::Vector3d c(0.1, -0.1, 1.1);  // a cell centre: markFree fills whole cells
  planner.mutableMap().markFree(c, 3.0);  // free ball in unknown space
  planner.updateFrontier(c);
  const std::vector<Eigen::Vector3d> cells = planner.frontierCells();
  // The shell of a 3 m ball on a 0.4 m lattice: several hundred cells.
  ASSERT_GT(cells.size(), 300u);
  const double stride = planner.params().frontier_stride;
  for (const Eigen::Vector3d& x : cells) {
    EXPECT_TRUE(planner.map().isFree(x));
    EXPECT_TRUE(bordersUnknown(planner.map(), x, stride));
    EXPECT_GT((x - c).norm(), 3.0 - 2.0 * stride);  // only the boundary, never the inside
    EXPECT_LE((x - c).norm(), 3.0 + 0.2);
  }
  // One connected shell: one cluster.
  EXPECT_EQ(planner.clusters().size(), 1u);
}

TEST(FrontierPlanner, TwoSeparateBallsGiveTwoClustersAndKnownSpaceNone) {
  FrontierPlanner planner;
  planner.mutableMap().markFree({0.1, 0.1, 0.1}, 2.0);
  planner.mutableMap().markFree({8.1, 0.1, 0.1}, 2.0);
  planner.updateFrontier({4, 0, 0});
  EXPECT_EQ(planner.clusters().size(), 2u);
  // Cells deep inside a ball are known free without unknown neighbours: never frontier.
  for (const Eigen::Vector3d& x : planner.frontierCells()) {
    EXPECT_GT(std::min((x - Eigen::Vector3d(0.1, 0.1, 0.1)).norm(), (x - Eigen::Vector3d(8.1, 0.1, 0.1)).norm()),
              1.0);
  }
}

TEST(FrontierPlanner, WallGapsAreNotFrontiers) {
  // A seen wall has unknown cells between its hits; free cells against it are not frontier.
  FrontierPlanner planner;
  OccupancyMap& map = planner.mutableMap();
  const Eigen::Vector3d origin(0, 0, 0);
  std::vector<Eigen::Vector3d> wall;
  for (double y = -3.0; y <= 3.0; y += 0.5) {  // sparse: gaps between the hits
    for (double z = -1.0; z <= 1.0; z += 0.5) wall.emplace_back(4.0, y, z);
  }
  map.insertScan(wall, origin);
  planner.updateFrontier(origin);
  for (const Eigen::Vector3d& x : planner.frontierCells()) {
    EXPECT_TRUE(map.isSphereClear(x, planner.params().wall_clearance, true)) << x.transpose();
  }
}


TEST(FrontierPlanner, AnUnreachableFrontierIsNotGivenUpWithinSeconds) {
  // The robot is shut in a closed 2.5 m sphere; the only frontier is a free ball outside it.
  // Every period's A* to it fails the same way on the same map: the failures count once per
  // failure_period, so the planner does not blacklist the frontier and report Complete after
  // max_goal_failures periods (the cave seed 1 run completed at 26 % coverage this way).
  FrontierPlanner planner;
  OccupancyMap& map = planner.mutableMap();
  const Eigen::Vector3d p(0.1, 0.1, 0.1);
  std::vector<Eigen::Vector3d> shell;
  for (double theta = 0.0; theta <= M_PI; theta += 0.02) {
    const int n = std::max(1, static_cast<int>(std::ceil(2.0 * M_PI * 2.5 * std::sin(theta) / 0.05)));
    for (int i = 0; i < n; ++i) {
      const double phi = 2.0 * M_PI * i / n;
      shell.push_back(p + 2.5 * Eigen::Vector3d(std::sin(theta) * std::cos(phi),
                                                std::sin(theta) * std::sin(phi), std::cos(theta)));
    }
  }
  map.insertScan(shell, p);
  map.markFree({9.1, 0.1, 0.1}, 2.0);
  Pose pose;
  pose.position = p;
  const Scan scan;  // nothing new is seen
  const double limit = planner.params().failure_period * planner.params().max_goal_failures;
  double completed_at = -1.0;
  for (int t = 0; t <= 40; ++t) {
    const PlanOutput out = planner.step(scan, pose, t);
    EXPECT_TRUE(out.path.empty()) << "t " << t;
    if (out.status == PlannerStatus::Complete) {
      completed_at = t;
      break;
    }
  }
  // Given up, but only after the failures were counted max_goal_failures times, failure_period apart.
  // (the ball's far side, more than blacklist_radius away, is a second cluster given up later).
  EXPECT_GE(completed_at, limit - planner.params().failure_period);
}

TEST(FrontierPlanner, AnOpeningNextToAnUnobservableFrontierIsStillTaken) {
  // The robot hovers at the centre of a known ball; nothing it scans clears the ball's shell, so
  // the shell is reached and not cleared: unobservable. Then a way on shows 2 m away on the
  // failed target's side, inside blacklist_radius of it. The planner must take it, not report
  // Complete (the 3 m blacklist of every lattice cell round a failed target shut such openings
  // for good; cave seed 1 stopped at 26 % that way).
  FrontierPlannerParams params;
  params.goal_reached_distance = 1.5;  // the shell's target is about 1 m from the robot
  FrontierPlanner planner(params);
  const Eigen::Vector3d p(0.1, 0.1, 0.1);
  planner.mutableMap().markFree(p, 1.0);
  Pose pose;
  pose.position = p;
  const Scan scan;  // nothing new is seen
  PlanOutput out = planner.step(scan, pose, 0.0);
  ASSERT_TRUE(out.goal.has_value());
  const Eigen::Vector3d failed = *out.goal;
  ASSERT_LE((failed - p).norm(), params.goal_reached_distance);
  out = planner.step(scan, pose, 1.0);  // reached, still a frontier: given up
  Eigen::Vector3d side = failed - p;
  side.z() = 0.0;  // a way on at the robot's height, beside the failed target
  side = side.norm() > 1e-6 ? side.normalized() : Eigen::Vector3d::UnitX();
  const Eigen::Vector3d opening = p + 2.0 * side;
  planner.mutableMap().markFree(opening, 1.2);  // the robot's side of it is known free
  int near_failed = 0;
  for (int t = 2; t <= 4; ++t) out = planner.step(scan, pose, t);
  for (const Eigen::Vector3d& x : planner.frontierCells()) {
    if ((x - failed).norm() <= params.blacklist_radius) ++near_failed;
  }
  EXPECT_GT(near_failed, params.min_cluster_cells);
  EXPECT_EQ(out.status, PlannerStatus::Exploring);
  ASSERT_TRUE(out.goal.has_value());
  EXPECT_GT((*out.goal - p).dot(side), 1.0) << "goal " << out.goal->transpose();
}

}  // namespace
}  // namespace topex
