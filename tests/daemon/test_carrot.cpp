// The setpoint ahead of the vehicle along the planner's path.

#include <gtest/gtest.h>

#include <cmath>
#include <numbers>

#include "topex/daemon/carrot.hpp"

namespace topex::daemon {
namespace {

using V = Eigen::Vector3d;

TEST(Carrot, EmptyPathHoldsAtThePosition) {
  const Carrot c = carrotAlong({}, V(1, 2, 3), 0.7, 1.5);
  EXPECT_TRUE(c.position.isApprox(V(1, 2, 3)));
  EXPECT_DOUBLE_EQ(c.yaw, 0.7);
}

TEST(Carrot, LeadsAlongTheSegmentAndFacesIt) {
  // Vehicle beside the start of an L-shaped path: the carrot is 1.5 m along from the closest
  // point, not the far goal, so the corner is not cut.
  const std::vector<V> path{V(0, 0, 1), V(4, 0, 1), V(4, 4, 1)};
  const Carrot c = carrotAlong(path, V(1, 0.2, 1), 0.0, 1.5);
  EXPECT_TRUE(c.position.isApprox(V(2.5, 0, 1), 1e-9)) << c.position.transpose();
  EXPECT_NEAR(c.yaw, std::atan2(-0.2, 1.5), 1e-9);
}

TEST(Carrot, StopsAtASharpCornerRatherThanCutIt) {
  const std::vector<V> path{V(0, 0, 1), V(4, 0, 1), V(4, 4, 1)};
  // From 0.5 m before a right-angle turn, the carrot 1.5 m on would put the chord 0.45 m inside
  // the corner: it waits at the corner instead.
  const Carrot corner = carrotAlong(path, V(3.5, 0, 1), 0.0, 1.5);
  EXPECT_TRUE(corner.position.isApprox(V(4, 0, 1), 1e-9)) << corner.position.transpose();
  // A gentle bend (the chord within 0.2 m of it) is taken in one go.
  const std::vector<V> bend{V(0, 0, 1), V(4, 0, 1), V(8, 0.3, 1)};
  const Carrot on = carrotAlong(bend, V(3.5, 0, 1), 0.0, 1.5);
  EXPECT_GT(on.position.x(), 4.5) << on.position.transpose();
}

TEST(Carrot, WrapsRoundCornersAndStopsAtTheEnd) {
  const std::vector<V> path{V(0, 0, 1), V(4, 0, 1), V(4, 4, 1)};
  const Carrot corner = carrotAlong(path, V(3.5, 0, 1), 0.0, 1.5, /*max_corner_cut=*/10.0);
  EXPECT_TRUE(corner.position.isApprox(V(4, 1, 1), 1e-9)) << corner.position.transpose();
  const Carrot end = carrotAlong(path, V(4, 3.5, 1), 0.0, 1.5);
  EXPECT_TRUE(end.position.isApprox(V(4, 4, 1), 1e-9));
  EXPECT_NEAR(end.yaw, std::numbers::pi / 2, 1e-9);
}

TEST(Carrot, AtTheGoalKeepsTheCurrentYaw) {
  const std::vector<V> path{V(0, 0, 1), V(2, 0, 1)};
  const Carrot c = carrotAlong(path, V(2, 0.05, 1), -1.0, 1.5);
  EXPECT_TRUE(c.position.isApprox(V(2, 0, 1)));
  EXPECT_DOUBLE_EQ(c.yaw, -1.0);
}

TEST(Carrot, SinglePointPath) {
  const Carrot c = carrotAlong({V(5, 5, 2)}, V(0, 0, 2), 0.0, 1.5);
  EXPECT_TRUE(c.position.isApprox(V(5, 5, 2)));
  EXPECT_NEAR(c.yaw, std::numbers::pi / 4, 1e-9);
}

}  // namespace
}  // namespace topex::daemon
