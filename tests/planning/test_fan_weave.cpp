#include "topex/planning/fan_weave.hpp"

#include "../mapping/synthetic_world.hpp"
#include "topex/geometry/fibonacci_sphere.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;

// A hall 40 m long, 12 m wide and 8 m high (floor z = 0) that opens at x = 40 into a corridor
// 3 m high, scanned along its axis at z = 3, as a robot that flew it at that height maps it.
struct Hall {
  test::SyntheticWorld world;
  OccupancyMap map;
  Hall() {
    world.interior = {V(-2, -6, 0), V(60, 6, 8)};
    // The corridor: solid above z = 3 and beside |y| > 2 beyond x = 40.
    world.solids.push_back({V(40, -6, 3), V(60, 6, 8)});
    world.solids.push_back({V(40, -6, 0), V(60, -2, 3)});
    world.solids.push_back({V(40, 2, 0), V(60, 6, 3)});
    const std::vector<V> dirs = fibonacciSphere(6000);
    for (double x = 0; x <= 38; x += 2) map.insertScan(world.scan(V(x, 0, 3), dirs), V(x, 0, 3));
    for (double x = 40; x <= 56; x += 2) {
      map.insertScan(world.scan(V(x, 0, 1.5), dirs), V(x, 0, 1.5));
    }
  }
};

FanWeaveParams weaving() {
  FanWeaveParams w;
  w.half_period = 6.0;
  w.clearance = 0.9;
  w.ramp = 2.0;
  return w;
}

auto alwaysClear = [](const V&, const V&) { return true; };

TEST(FanWeave, AlongATallHallThePathSweepsFromFloorToRoofAndKeepsItsGoal) {
  Hall h;
  const V p(0, 0, 3);
  const std::vector<V> path{V(36, 0, 3)};
  const std::vector<V> woven = weavePath(path, p, 0, h.map, weaving(), alwaysClear);
  ASSERT_GT(woven.size(), 30u);
  EXPECT_TRUE(woven.back().isApprox(path.back()));
  double lo = 1e9, hi = -1e9;
  for (const V& q : woven) {
    // Only the altitude changes: the path keeps the line A* chose.
    EXPECT_NEAR(q.y(), 0.0, 1e-9);
    lo = std::min(lo, q.z());
    hi = std::max(hi, q.z());
  }
  // The map cells are 0.2 m: floor and roof are found within a cell of z = 0 and z = 8.
  EXPECT_NEAR(lo, 0.9, 0.3);
  EXPECT_NEAR(hi, 8.0 - 0.9, 0.3);
  // From z = 3, nearer the floor, it goes up first (toward the farther bound).
  EXPECT_GT(woven[1].z(), p.z());
  // A full sweep every 2 · 6 m: more than one high and low turn over the 36 m.
  int turns = 0;
  for (std::size_t i = 1; i + 1 < woven.size(); ++i) {
    const double a = woven[i].z() - woven[i - 1].z(), b = woven[i + 1].z() - woven[i].z();
    if (a * b < 0.0) ++turns;
  }
  EXPECT_GE(turns, 4);
}

TEST(FanWeave, ItGoesOnTheWayTheRobotWasGoing) {
  Hall h;
  const V p(0, 0, 3);
  const std::vector<V> path{V(30, 0, 3)};
  EXPECT_LT(weavePath(path, p, -1, h.map, weaving(), alwaysClear)[1].z(), p.z());
  EXPECT_GT(weavePath(path, p, +1, h.map, weaving(), alwaysClear)[1].z(), p.z());
}

TEST(FanWeave, ALowCorridorAndAPathWithTheWeaveOffStayAsPlanned) {
  Hall h;
  const V p(42, 0, 1.5);
  const std::vector<V> corridor{V(48, 0, 1.5), V(55, 0, 1.5)};
  EXPECT_EQ(weavePath(corridor, p, 0, h.map, weaving(), alwaysClear), corridor);
  const std::vector<V> hall{V(36, 0, 3)};
  FanWeaveParams off = weaving();
  off.half_period = 0.0;
  EXPECT_EQ(weavePath(hall, V(0, 0, 3), 0, h.map, off, alwaysClear), hall);
}

TEST(FanWeave, ALegTheCheckRefusesKeepsItsPlannedAltitude) {
  Hall h;
  const V p(0, 0, 3);
  const std::vector<V> path{V(36, 0, 3)};
  // Nothing may end above z = 5 between x = 10 and x = 20 (say a beam seen there).
  auto belowBeam = [](const V&, const V& b) { return !(b.x() > 10 && b.x() < 20 && b.z() > 5); };
  const std::vector<V> woven = weavePath(path, p, 0, h.map, weaving(), belowBeam);
  bool high_elsewhere = false;
  for (const V& q : woven) {
    if (q.x() > 10 && q.x() < 20) {
      EXPECT_LE(q.z(), 5.0) << q.transpose();
    }
    if (q.x() > 22 && q.z() > 6.0) high_elsewhere = true;
  }
  // The weave still goes on beyond it.
  EXPECT_TRUE(high_elsewhere);
}

}  // namespace
}  // namespace topex
