// The explorer's checkpoint format: a state written and read back is the same state, an
// explorer restored from it plans exactly as the original goes on to, and input that is not a
// whole checkpoint of this version is refused with the reason.

#include "topex/planning/explorer_state.hpp"

#include "../support/test_worlds.hpp"
#include "topex/mission/lockstep_mission.hpp"
#include "topex/planning/explorer.hpp"
#include "topex/sim/lidar_simulator.hpp"

#include <gtest/gtest.h>

#include <algorithm>
#include <cstdio>
#include <cstring>
#include <limits>
#include <sstream>
#include <string>
#include <vector>

namespace topex {
namespace {

using V = Eigen::Vector3d;

// One 40 s lock-step mission in the T world, shared by the tests: enough for a graph with both
// kinds of node, regions, given-up ones perhaps, and a goal being flown to.
struct Mission {
  VoxelWorld world = test::tWorld();
  Explorer explorer;
  Pose pose;
  Mission() {
    MissionParams params;
    params.time_limit = 40.0;
    LockstepMission mission(world, V(4, 8, 2.5), 0.0, {}, {}, {}, params);
    const MissionResult run = mission.run(explorer);
    pose.position = run.trajectory.back().position;
    pose.yaw = run.trajectory.back().yaw;
  }
};

const Mission& mission() {
  static const Mission m;
  return m;
}

ExplorerState stateOf(const Explorer& explorer, const Pose& pose) {
  ExplorerState s = explorer.state();
  s.pose = pose;
  s.stamp = 40.0;
  return s;
}

std::string bytesOf(const ExplorerState& state, const StateMeta& meta = {1234567, "test:T"}) {
  std::ostringstream out;
  writeExplorerState(out, state, meta);
  return std::move(out).str();
}

StateFile read(const std::string& bytes, const ExplorerParams& params = {}) {
  std::istringstream in(bytes);
  return readExplorerState(in, params);
}

// The reason readExplorerState gives for `bytes`, or "" when it reads them.
std::string refusal(const std::string& bytes, const ExplorerParams& params = {}) {
  try {
    read(bytes, params);
  } catch (const StateError& e) {
    return e.what();
  }
  return "";
}

void expectSameMap(const OccupancyMap& a, const OccupancyMap& b) {
  std::ostringstream ca, cb;
  a.writeCells(ca);
  b.writeCells(cb);
  // Every cell with its log-odds, not only free or occupied.
  EXPECT_EQ(ca.str(), cb.str());
  EXPECT_DOUBLE_EQ(a.freeVolume(), b.freeVolume());
}

void expectSamePath(const std::vector<V>& a, const std::vector<V>& b, const std::string& what) {
  ASSERT_EQ(a.size(), b.size()) << what;
  for (std::size_t i = 0; i < a.size(); ++i) EXPECT_LT((a[i] - b[i]).norm(), 1e-12) << what << " " << i;
}

TEST(ExplorerState, TheMissionLeavesSomethingToKeep) {
  const Explorer& e = mission().explorer;
  ASSERT_GE(e.graph()->numNodes(NodeKind::Coverage), 3);
  ASSERT_GT(e.graph()->numNodes(NodeKind::Frontier), 0);
  ASSERT_GT(e.coverage().size(), 3);
  ASSERT_FALSE(e.ders().regions().empty());
  ASSERT_GT(e.map().freeVolume(), 100.0);
}

TEST(ExplorerState, RoundTripKeepsEveryPart) {
  ExplorerState s = stateOf(mission().explorer, mission().pose);
  // Detours found out of reach are rare in 40 s of the T world: two stand in for them.
  s.planner.detour_failed.insert({3, 17});
  s.planner.repair_declined_at = V(4.5, -2.0, 1.25);
  s.planner.goal_region_at = V(7.0, 1.5, -0.5);
  const StateFile f = read(bytesOf(s));
  const ExplorerState& r = f.state;
  EXPECT_EQ(f.meta.saved_unix_ms, 1234567);
  EXPECT_EQ(f.meta.label, "test:T");
  EXPECT_EQ(r.pose.position, s.pose.position);
  EXPECT_EQ(r.pose.yaw, s.pose.yaw);
  EXPECT_EQ(r.stamp, s.stamp);
  expectSameMap(*s.map, *r.map);

  ASSERT_EQ(r.coverage->size(), s.coverage->size());
  for (int i = 0; i < s.coverage->size(); ++i) {
    const ConvexPolyhedron& a = (*s.coverage)[i];
    const ConvexPolyhedron& b = (*r.coverage)[i];
    EXPECT_NEAR(a.volume(), b.volume(), 1e-9 * a.volume()) << "polyhedron " << i;
    EXPECT_LT((a.centroid() - b.centroid()).norm(), 1e-9) << "polyhedron " << i;
    // Read back as the hull of its vertices: qhull may drop a vertex that lies on a face,
    // never add one.
    EXPECT_LE(b.vertices().size(), a.vertices().size()) << "polyhedron " << i;
    for (const V& v : b.vertices()) {
      EXPECT_NE(std::find(a.vertices().begin(), a.vertices().end(), v), a.vertices().end());
    }
    // The dropped ones lie on the new hull's faces, to a micrometre (the hull's own margin
    // for robust interiors is ~1e-9 × the coordinates' scale).
    for (const V& v : a.vertices()) EXPECT_TRUE(b.contains(v, 1e-6)) << "polyhedron " << i;
  }

  EXPECT_EQ(r.ders->nextId(), s.ders->nextId());
  ASSERT_EQ(r.ders->regions().size(), s.ders->regions().size());
  for (const auto& [id, der] : s.ders->regions()) {
    const Der* back = r.ders->find(id);
    ASSERT_NE(back, nullptr) << "region " << id;
    expectSamePath(der.points, back->points, "region points");
    EXPECT_NEAR(der.polyhedron.volume(), back->polyhedron.volume(), 1e-9 * der.polyhedron.volume());
  }

  ASSERT_EQ(r.last_sample.has_value(), s.last_sample.has_value());
  if (s.last_sample) {
    EXPECT_EQ(*r.last_sample, *s.last_sample);
  }

  const TopologicalGraph& g = *s.graph.graph;
  const TopologicalGraph& h = *r.graph.graph;
  EXPECT_EQ(h.nextId(), g.nextId());
  ASSERT_EQ(h.nodes().size(), g.nodes().size());
  for (const auto& [id, n] : g.nodes()) {
    const GraphNode* m = h.node(id);
    ASSERT_NE(m, nullptr) << "node " << id;
    EXPECT_EQ(m->kind, n.kind);
    EXPECT_EQ(m->position, n.position);
    EXPECT_EQ(m->polyhedra, n.polyhedra);
    EXPECT_EQ(m->der_id, n.der_id);
    EXPECT_EQ(m->volume, n.volume);
    if (n.kind == NodeKind::Frontier) {
      EXPECT_EQ(h.frontierNodeOfDer(n.der_id), id);
    }
  }
  const std::vector<GraphEdge> ge = g.edges(), he = h.edges();
  ASSERT_EQ(he.size(), ge.size());
  for (std::size_t i = 0; i < ge.size(); ++i) {
    EXPECT_EQ(he[i].a, ge[i].a);
    EXPECT_EQ(he[i].b, ge[i].b);
    EXPECT_EQ(he[i].cost, ge[i].cost);
    expectSamePath(ge[i].path, he[i].path, "edge path");
    // And the way back, reversed as the graph keeps it.
    expectSamePath(g.edge(ge[i].b, ge[i].a)->path, h.edge(ge[i].b, ge[i].a)->path, "edge back");
  }
  EXPECT_EQ(r.graph.current_node, s.graph.current_node);
  expectSamePath(s.graph.track, r.graph.track, "track");
  EXPECT_EQ(r.graph.given_up, s.graph.given_up);

  const GoalPlanner::State& p = s.planner;
  const GoalPlanner::State& q = r.planner;
  EXPECT_EQ(q.heading, p.heading);
  EXPECT_EQ(q.heading_anchor, p.heading_anchor);
  EXPECT_EQ(q.have_anchor, p.have_anchor);
  EXPECT_EQ(q.goal_node, p.goal_node);
  EXPECT_EQ(q.goal_der, p.goal_der);
  EXPECT_EQ(q.mode, p.mode);
  expectSamePath(p.path, q.path, "planner path");
  EXPECT_EQ(q.failures, p.failures);
  EXPECT_EQ(q.detour_failed, p.detour_failed);
  EXPECT_EQ(q.repair_declined_at, p.repair_declined_at);
  EXPECT_EQ(q.goal_region_at, p.goal_region_at);
}

TEST(ExplorerState, ARestoredExplorerPlansAsTheOriginalGoesOn) {
  // The mission's own explorer flies on, and one restored from its checkpoint bytes beside it
  // is fed the same scans: every plan must agree, so nothing the planner needs is left out.
  Mission m;  // its own: the explorer goes on changing
  Explorer& original = m.explorer;
  const ExplorerState s = stateOf(original, m.pose);
  Explorer resumed;
  resumed.restore(read(bytesOf(s)).state);

  LidarSimulator lidar;
  Pose pose = m.pose;
  int plans_with_path = 0;
  for (int k = 0; k < 150; ++k) {
    const double t = 1000.0 + 0.1 * k;
    const Scan scan = lidar.scan(m.world, pose.position, pose.yaw, t);
    const PlanOutput a = original.step(scan, pose, t);
    const PlanOutput b = resumed.step(scan, pose, t);
    ASSERT_EQ(a.status, b.status) << "step " << k;
    ASSERT_EQ(a.mode, b.mode) << "step " << k;
    // The first output after a restore announces its path, nobody has had it yet, from where
    // the robot is on it: the vehicle is not sent back to the waypoint it had passed.
    if (k == 0) {
      EXPECT_TRUE(b.path_changed);
      std::vector<V> joined = a.path;
      startPathAt(joined, pose.position);
      expectSamePath(joined, b.path, "step 0");
      if (a.path.size() >= 2) {
        EXPECT_NE(a.path.front(), b.path.front());
      }
    } else {
      ASSERT_EQ(a.path_changed, b.path_changed) << "step " << k;
      expectSamePath(a.path, b.path, "step " + std::to_string(k));
    }
    if (::testing::Test::HasFailure()) return;
    // Fly the plan, 0.075 m a scan (the paper's 0.75 m/s at 10 Hz).
    if (a.path.size() >= 2) {
      ++plans_with_path;
      const V to = a.path[1] - pose.position;
      pose.position += to.norm() > 0.075 ? V(to.normalized() * 0.075) : to;
    }
  }
  EXPECT_GT(plans_with_path, 50) << "the continuation never flew: it tested nothing";
  EXPECT_EQ(original.graph()->nodes().size(), resumed.graph()->nodes().size());
  EXPECT_EQ(original.graph()->edges().size(), resumed.graph()->edges().size());
  EXPECT_EQ(original.coverage().size(), resumed.coverage().size());
  EXPECT_GT(original.coverage().size(), s.coverage->size()) << "no new coverage while flying on";
  expectSameMap(original.map(), resumed.map());
}

TEST(ExplorerState, ARestoredExplorerDoesNotRediscoverKnownSpace) {
  // The opposite check: an explorer given only the map (as a resume that forgot the rest would
  // be) makes regions inside space the mission had covered; the restored one makes none there.
  const Mission& m = mission();
  const ExplorerState s = stateOf(m.explorer, m.pose);
  Explorer resumed;
  resumed.restore(s);
  ExplorerState map_only;
  map_only.map = s.map;
  map_only.coverage = std::make_shared<const PolyhedronSet>();
  map_only.ders = std::make_shared<const DerSet>();
  map_only.graph.graph = std::make_shared<const TopologicalGraph>();
  Explorer forgetful;
  forgetful.restore(map_only);

  LidarSimulator lidar;
  // Regions made after the state, inside space the state's coverage polyhedra held.
  auto newRegionsInOldCoverage = [&](const Explorer& e, int first_new_id) {
    int inside = 0;
    for (const auto& [id, der] : e.ders().regions()) {
      if (id >= first_new_id && s.coverage->containsAny(der.polyhedron.centroid())) ++inside;
    }
    return inside;
  };
  for (int k = 0; k < 10; ++k) {
    const double t = 1000.0 + 0.1 * k;
    const Scan scan = lidar.scan(m.world, m.pose.position, m.pose.yaw, t);
    resumed.step(scan, m.pose, t);
    forgetful.step(scan, m.pose, t);
  }
  const int resumed_inside = newRegionsInOldCoverage(resumed, s.ders->nextId());
  const int forgetful_inside = newRegionsInOldCoverage(forgetful, 0);
  std::printf("new regions inside the old coverage: restored %d, map only %d\n", resumed_inside,
              forgetful_inside);
  EXPECT_EQ(resumed_inside, 0);
  EXPECT_GT(forgetful_inside, 0) << "the check above would not tell them apart";
}

TEST(ExplorerState, AnEmptyExplorerRoundTrips) {
  const Explorer fresh;
  const StateFile f = read(bytesOf(stateOf(fresh, Pose{})));
  EXPECT_EQ(f.state.map->freeVolume(), 0.0);
  EXPECT_EQ(f.state.coverage->size(), 0);
  EXPECT_TRUE(f.state.graph.graph->nodes().empty());
  EXPECT_EQ(f.state.graph.current_node, -1);
}

class CorruptState : public ::testing::Test {
 protected:
  static const std::string& good() {
    static const std::string bytes = bytesOf(stateOf(mission().explorer, mission().pose));
    return bytes;
  }
  // `bytes` with the header's CRC made to match the payload again: for damage a checksum
  // would not let through to the section checks.
  static std::string withCrcFixed(std::string bytes) {
    const std::uint32_t crc = crc32(bytes.data() + 32, bytes.size() - 32);
    std::memcpy(bytes.data() + 24, &crc, sizeof crc);
    return bytes;
  }
  // Offset of section `tag`'s length field in a valid payload.
  static std::size_t section(const std::string& bytes, const char* tag) {
    std::size_t pos = 32;
    while (pos + 12 <= bytes.size()) {
      std::uint64_t length = 0;
      std::memcpy(&length, bytes.data() + pos + 4, sizeof length);
      if (bytes.compare(pos, 4, tag) == 0) return pos + 4;
      pos += 12 + length;
    }
    ADD_FAILURE() << "no section " << tag;
    return 0;
  }
};

TEST_F(CorruptState, TheGoodOneReads) { EXPECT_EQ(refusal(good()), ""); }

TEST_F(CorruptState, TruncatedAnywhereIsRefused) {
  EXPECT_EQ(refusal(""), "empty file");
  EXPECT_NE(refusal(good().substr(0, 5)).find("not a topex checkpoint"), std::string::npos);
  EXPECT_NE(refusal(good().substr(0, 20)).find("shorter than the header"), std::string::npos);
  for (const std::size_t keep : {std::size_t{32}, std::size_t{33}, good().size() / 2, good().size() - 1}) {
    const std::string why = refusal(good().substr(0, keep));
    EXPECT_NE(why.find("truncated"), std::string::npos) << keep << ": " << why;
  }
}

TEST_F(CorruptState, AFlippedByteFailsTheChecksum) {
  for (const std::size_t at : {std::size_t{40}, good().size() / 3, good().size() - 1}) {
    std::string bad = good();
    bad[at] = static_cast<char>(bad[at] ^ 0x10);
    const std::string why = refusal(bad);
    EXPECT_NE(why.find("checksum mismatch"), std::string::npos) << at << ": " << why;
  }
}

TEST_F(CorruptState, OtherVersionsAndFilesAreRefused) {
  std::string v1 = good();
  const std::uint32_t one = 1;  // before the goal planner kept its failed detours
  std::memcpy(v1.data() + 8, &one, sizeof one);
  EXPECT_EQ(refusal(v1), "format version 1; this build reads version 3");

  std::string other = good();
  other[0] = 'X';
  EXPECT_NE(refusal(other).find("not a topex checkpoint"), std::string::npos);
  EXPECT_NE(refusal("# Octomap OcTree binary file\nid OcTree\n").find("not a topex checkpoint"),
            std::string::npos);
  EXPECT_NE(refusal(good() + "x").find("bytes after the announced payload"), std::string::npos);
}

TEST_F(CorruptState, AMapOfAnotherResolutionIsRefused) {
  ExplorerParams coarse;
  coarse.map.resolution = 0.4;
  EXPECT_NE(refusal(good(), coarse).find("resolution"), std::string::npos) << refusal(good(), coarse);
}

TEST_F(CorruptState, InconsistentSectionsAreRefusedWithTheirName) {
  // A coverage node pointing past the coverage set (damage the CRC would catch; here made
  // with a matching CRC, as a writer bug would make it).
  {
    std::string bad = good();
    const std::size_t at = section(bad, "GRPH") + 8;  // the graph's next id
    const std::int32_t zero = 0;
    std::memcpy(bad.data() + at, &zero, sizeof zero);  // every node id now out of range
    const std::string why = refusal(withCrcFixed(bad));
    EXPECT_NE(why.find("section 'GRPH'"), std::string::npos) << why;
    EXPECT_NE(why.find("outside"), std::string::npos) << why;
  }
  {
    std::string bad = good();
    const std::size_t at = section(bad, "OMAP") + 8;  // the root's log-odds
    const float nan = std::numeric_limits<float>::quiet_NaN();
    std::memcpy(bad.data() + at, &nan, sizeof nan);
    const std::string why = refusal(withCrcFixed(bad));
    EXPECT_NE(why.find("section 'OMAP': not an octree"), std::string::npos) << why;
  }
  {
    std::string bad = good();
    const std::size_t at = section(bad, "COVR") + 8;  // the polyhedron count
    const std::uint32_t huge = 0xFFFFFFF0u;
    std::memcpy(bad.data() + at, &huge, sizeof huge);
    const std::string why = refusal(withCrcFixed(bad));
    EXPECT_NE(why.find("section 'COVR'"), std::string::npos) << why;
    EXPECT_NE(why.find("larger than the section"), std::string::npos) << why;
  }
  {
    std::string bad = good();
    const std::size_t at = section(bad, "DERS") - 4;  // the tag
    bad[at] = 'X';
    const std::string why = refusal(withCrcFixed(bad));
    EXPECT_NE(why.find("expected section 'DERS', found 'XERS'"), std::string::npos) << why;
  }
}

TEST(OccupancyMapCells, GarbageIsRefusedAndLeavesTheMapAlone) {
  OccupancyMap map;
  map.markFree(V::Zero(), 1.0);
  const double before = map.freeVolume();
  ASSERT_GT(before, 0.0);
  std::ostringstream cells;
  map.writeCells(cells);
  const std::string good = cells.str();
  EXPECT_FALSE(map.readCells(good.substr(0, good.size() - 1)));
  EXPECT_FALSE(map.readCells(good + "x"));
  EXPECT_FALSE(map.readCells(std::string(1000, '\xff')));  // all children everywhere: too deep
  EXPECT_EQ(map.freeVolume(), before);
  OccupancyMap other;
  EXPECT_TRUE(other.readCells(good));
  EXPECT_EQ(other.freeVolume(), before);
  EXPECT_TRUE(other.readCells(""));
  EXPECT_EQ(other.freeVolume(), 0.0);
}

TEST(TopologicalGraphParts, BadPartsAreRefused) {
  GraphNode a{0, NodeKind::Coverage, V::Zero(), {0}, -1, 0.0};
  GraphNode b{1, NodeKind::Frontier, V(1, 0, 0), {}, 7, 2.0};
  const TopologicalGraph g = TopologicalGraph::fromParts({a, b}, {{0, 1, 1.0, {V::Zero(), V(1, 0, 0)}}}, 2);
  EXPECT_EQ(g.frontierNodeOfDer(7), 1);
  EXPECT_EQ(g.edge(1, 0)->path.front(), V(1, 0, 0));
  EXPECT_THROW(TopologicalGraph::fromParts({a, a}, {}, 2), std::invalid_argument);
  EXPECT_THROW(TopologicalGraph::fromParts({a, b}, {}, 1), std::invalid_argument);
  EXPECT_THROW(TopologicalGraph::fromParts({a}, {{0, 1, 1.0, {}}}, 2), std::invalid_argument);
  GraphNode c = b;
  c.id = 2;
  EXPECT_THROW(TopologicalGraph::fromParts({a, b, c}, {}, 3), std::invalid_argument);
}

TEST(Crc32, MatchesTheStandardCheckValue) {
  EXPECT_EQ(crc32("123456789", 9), 0xCBF43926u);  // the CRC-32/ISO-HDLC check value
}

}  // namespace
}  // namespace topex
