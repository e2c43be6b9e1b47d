#include "topex/planning/nearest_frontier.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <optional>

namespace topex {
namespace {

bool sameCells(std::vector<Eigen::Vector3d> a, std::vector<Eigen::Vector3d> b) {
  auto less = [](const Eigen::Vector3d& u, const Eigen::Vector3d& v) {
    return std::lexicographical_compare(u.data(), u.data() + 3, v.data(), v.data() + 3);
  };
  std::sort(a.begin(), a.end(), less);
  std::sort(b.begin(), b.end(), less);
  return a == b;
}

TEST(NearestFrontier, TheWholeMapFindsWhatTheSearchRoundTheRobotCannotReach) {
  // Two known balls 60 m apart (the search region round a point is 32 m across): a frontier
  // started on this map sees only the near ball round the robot, the whole-map pass both.
  OccupancyMap map;
  const Eigen::Vector3d near(0.1, 0.1, 1.1), far(60.1, 0.1, 9.1);
  map.markFree(near, 2.0);
  map.markFree(far, 2.0);
  NearestFrontier round_robot;
  round_robot.updateFrontier(map, near);
  ASSERT_EQ(round_robot.clusters().size(), 1u);
  NearestFrontier whole;
  whole.updateWholeMap(map);
  const std::vector<std::vector<Eigen::Vector3d>> clusters = whole.clusters();
  ASSERT_EQ(clusters.size(), 2u);
  // The near ball's cells are the same either way; the far ball's are round the far ball.
  std::vector<Eigen::Vector3d> at_near, at_far;
  for (const Eigen::Vector3d& x : whole.frontierCells()) {
    ((x - near).norm() < (x - far).norm() ? at_near : at_far).push_back(x);
  }
  EXPECT_TRUE(sameCells(at_near, round_robot.frontierCells()));
  ASSERT_GT(at_far.size(), 100u);
  for (const Eigen::Vector3d& x : at_far) EXPECT_NEAR((x - far).norm(), 2.0, 0.6);
}

TEST(NearestFrontier, AnEmptyMapHasNoFrontierAndIsComplete) {
  OccupancyMap map;
  NearestFrontier frontier;
  frontier.updateWholeMap(map);
  EXPECT_TRUE(frontier.frontierCells().empty());
  EXPECT_EQ(frontier.step(map, Eigen::Vector3d::Zero(), 0.0), PlannerStatus::Complete);
  EXPECT_FALSE(frontier.hasGoal());
}

TEST(NearestFrontier, GoalsThatAddNothingToTheMapEndTheExploration) {
  // A known ball whose shell is frontier all round, in a map that never grows: the robot is put
  // at each goal as soon as it has one, reaches it and sees nothing new there. With the stall
  // rule that is complete after stall_goals such goals; without it the shell is still flown to.
  const Eigen::Vector3d centre(0.1, 0.1, 1.1);
  auto fly = [&](int stall_goals, int steps, int& goals) {
    OccupancyMap map;
    map.markFree(centre, 6.0);  // room for many goals, each giving up 3 m round it
    NearestFrontierParams params;
    params.stall_goals = stall_goals;
    NearestFrontier frontier(params);
    Eigen::Vector3d p = centre;
    std::optional<Eigen::Vector3d> last;
    PlannerStatus status = PlannerStatus::Starting;
    goals = 0;
    for (int i = 0; i < steps && status != PlannerStatus::Complete; ++i) {
      status = frontier.step(map, p, static_cast<double>(i));
      if (frontier.hasGoal()) {
        if (!last || (*frontier.goal() - *last).norm() > 1e-9) ++goals;
        last = frontier.goal();
        p = frontier.path().back();
      }
    }
    EXPECT_EQ(frontier.hasGoal(), status != PlannerStatus::Complete);
    return status;
  };
  int stalled_goals = 0;
  EXPECT_EQ(fly(2, 10, stalled_goals), PlannerStatus::Complete);
  EXPECT_EQ(stalled_goals, 2);
  int patient_goals = 0;
  EXPECT_EQ(fly(0, 10, patient_goals), PlannerStatus::Exploring);
  EXPECT_GT(patient_goals, 2);
}

}  // namespace
}  // namespace topex
