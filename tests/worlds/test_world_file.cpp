// World files to voxel worlds: small files written here with known answers, then the shared
// real-world files through their YAML descriptions.

#include "topex/sim/ground_truth.hpp"
#include "topex/worlds/world_file.hpp"

#include <gtest/gtest.h>
#include <octomap/OcTree.h>

#include <chrono>
#include <cstdio>
#include <filesystem>
#include <fstream>
#include <string>
#include <unistd.h>

namespace fs = std::filesystem;
using topex::WorldFileSpec;
using topex::WorldLoadError;

namespace {

class WorldFiles : public ::testing::Test {
 protected:
  void SetUp() override {
    dir_ = fs::temp_directory_path() / ("topex_worlds_" + std::to_string(::getpid()));
    fs::create_directories(dir_);
  }
  void TearDown() override { fs::remove_all(dir_); }
  std::string write(const std::string& name, const std::string& text) {
    const fs::path p = dir_ / name;
    std::ofstream(p) << text;
    return p.string();
  }
  fs::path dir_;
};

using Vec = Eigen::Vector3d;

// The 12 triangles of an axis-aligned box, as OBJ faces on vertices base+1 … base+8; `skip_x`
// leaves out the two faces normal to x (an open-ended tube along x).
std::string objBox(const Vec& lo, const Vec& hi, int base = 0, bool skip_x = false) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    s += "v " + std::to_string((i & 1) ? hi.x() : lo.x()) + " " +
         std::to_string((i & 2) ? hi.y() : lo.y()) + " " + std::to_string((i & 4) ? hi.z() : lo.z()) +
         "\n";
  }
  const int quads[6][4] = {{0, 2, 6, 4}, {1, 5, 7, 3}, {0, 4, 5, 1},
                           {2, 3, 7, 6}, {0, 1, 3, 2}, {4, 6, 7, 5}};
  for (int q = skip_x ? 2 : 0; q < 6; ++q) {
    auto f = [&](int a, int b, int c) {
      s += "f " + std::to_string(base + quads[q][a] + 1) + " " + std::to_string(base + quads[q][b] + 1) +
           " " + std::to_string(base + quads[q][c] + 1) + "\n";
    };
    f(0, 1, 2);
    f(0, 2, 3);
  }
  return s;
}

// Free cells whose centre lies inside the box, m³.
double freeVolumeInside(const topex::VoxelWorld& w, const Eigen::AlignedBox3d& box) {
  size_t n = 0;
  for (size_t i = 0; i < w.cellCount(); ++i) {
    if (!w.isSolidIndex(i) && box.contains(w.centerOf(w.cellAt(i)))) ++n;
  }
  return static_cast<double>(n) * w.cellVolume();
}

WorldFileSpec specFor(const std::string& path) {
  WorldFileSpec spec;
  spec.name = "test";
  spec.source = path;
  return spec;
}

const Eigen::AlignedBox3d kRoom(Vec(0, 0, 0), Vec(4, 3, 2.4));
const double kRoomFree = (4 - 0.4) * (3 - 0.4) * (2.4 - 0.4);  // walls thickened by 0.2 inward

}  // namespace

TEST_F(WorldFiles, ObjBoxRoomHasTheAnalyticInteriorAndAnAutomaticStart) {
  const auto world = topex::loadWorldFile(specFor(write("room.obj", objBox(kRoom.min(), kRoom.max()))));
  const topex::VoxelWorld& w = world.world;
  EXPECT_NEAR(freeVolumeInside(w, kRoom), kRoomFree, 0.03 * kRoomFree);
  EXPECT_FALSE(w.isSolid(Vec(2, 1.5, 1.2)));
  EXPECT_TRUE(w.isSolid(Vec(0.05, 1.5, 1.2)));   // in the wall's band
  EXPECT_TRUE(w.isSolid(Vec(2, 1.5, 2.35)));     // ceiling
  EXPECT_FALSE(w.isSolid(Vec(-0.35, 1.5, 1.2)));  // the free margin outside
  EXPECT_TRUE(w.isSolidCell({0, 5, 5}));          // boundary layer
  // The automatic start: inside the room (not the outside margin), with room around it.
  EXPECT_TRUE(kRoom.contains(world.start));
  EXPECT_FALSE(w.sphereCollides(world.start, 0.5));
  EXPECT_NE(world.name.find("chosen automatically"), std::string::npos);
  const topex::GroundTruth gt(w, world.start);
  EXPECT_GT(gt.reachableVolume(), 0.5 * kRoomFree);
  EXPECT_LE(gt.reachableVolume(), kRoomFree * 1.03);
}

TEST_F(WorldFiles, StlGivesTheSameWorldAsObj) {
  std::string stl = "solid room\n";
  const Vec lo = kRoom.min(), hi = kRoom.max();
  auto corner = [&](int i) { return Vec((i & 1) ? hi.x() : lo.x(), (i & 2) ? hi.y() : lo.y(), (i & 4) ? hi.z() : lo.z()); };
  const int tris[12][3] = {{0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}, {0, 4, 5}, {0, 5, 1},
                           {2, 3, 7}, {2, 7, 6}, {0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}};
  for (const auto& t : tris) {
    stl += "facet normal 0 0 0\nouter loop\n";
    for (int k : t) {
      const Vec v = corner(k);
      stl += "vertex " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
    }
    stl += "endloop\nendfacet\n";
  }
  stl += "endsolid room\n";
  WorldFileSpec obj = specFor(write("room.obj", objBox(lo, hi)));
  WorldFileSpec st = specFor(write("room.stl", stl));
  obj.start = st.start = Vec(2, 1.5, 1.2);
  topex::WorldFileStats stats;
  const auto a = topex::loadWorldFile(obj);
  const auto b = topex::loadWorldFile(st, &stats);
  EXPECT_EQ(stats.triangles, 12u);
  EXPECT_TRUE(a.world == b.world);
}

TEST_F(WorldFiles, ScaleAppliesBeforeVoxelizing) {
  WorldFileSpec spec = specFor(write("room.obj", objBox(kRoom.min(), kRoom.max())));
  spec.scale = 2.0;
  spec.start = Vec(4, 3, 2.4);
  const auto world = topex::loadWorldFile(spec);
  const Eigen::AlignedBox3d big(Vec::Zero(), 2.0 * kRoom.max());
  const double expected = (8 - 0.4) * (6 - 0.4) * (4.8 - 0.4);
  EXPECT_NEAR(freeVolumeInside(world.world, big), expected, 0.03 * expected);
}

TEST_F(WorldFiles, UpAxisIsARightHandedRotationToZ) {
  WorldFileSpec spec = specFor(write("tall.obj", objBox(Vec(0, 0, 0), Vec(2, 6, 3))));
  spec.up_axis = 'y';  // file (x, y, z) -> world (x, -z, y)
  auto stats = topex::inspectWorldFile(spec);
  EXPECT_TRUE(stats.world_bounds.min().isApprox(Vec(0, -3, 0)));
  EXPECT_TRUE(stats.world_bounds.max().isApprox(Vec(2, 0, 6)));
  spec.up_axis = 'x';  // file (x, y, z) -> world (-z, y, x)
  stats = topex::inspectWorldFile(spec);
  EXPECT_TRUE(stats.world_bounds.min().isApprox(Vec(-3, 0, 0)));
  EXPECT_TRUE(stats.world_bounds.max().isApprox(Vec(0, 6, 2)));
  EXPECT_TRUE(stats.source_bounds.max().isApprox(Vec(2, 6, 3)));
  spec.up_axis = 'y';
  spec.start = Vec(1, -1.5, 3);
  const auto world = topex::loadWorldFile(spec);
  EXPECT_FALSE(world.world.isSolid(Vec(1, -1.5, 5.5)));  // tall along world z now
  EXPECT_TRUE(world.world.isSolid(Vec(1, -1.5, 5.95)));
  spec.up_axis = 'w';
  EXPECT_THROW(topex::loadWorldFile(spec), WorldLoadError);
}

TEST_F(WorldFiles, DropMeshesSkipsNamedMeshes) {
  const std::string obj = "o room\n" + objBox(kRoom.min(), kRoom.max()) + "o cube\n" +
                          objBox(Vec(2.5, 1, 0.8), Vec(3.2, 2, 1.6), 8);
  WorldFileSpec spec = specFor(write("two.obj", obj));
  spec.start = Vec(1.2, 1.5, 1.2);
  EXPECT_TRUE(topex::loadWorldFile(spec).world.isSolid(Vec(2.55, 1.5, 1.2)));  // cube wall
  spec.drop_meshes = {"cube"};
  topex::WorldFileStats stats;
  const auto world = topex::loadWorldFile(spec, &stats);
  EXPECT_FALSE(world.world.isSolid(Vec(2.55, 1.5, 1.2)));
  EXPECT_EQ(stats.triangles, 12u);
  EXPECT_EQ(stats.dropped_triangles, 12u);
  EXPECT_NEAR(freeVolumeInside(world.world, kRoom), kRoomFree, 0.03 * kRoomFree);
  spec.drop_meshes = {"no_such_mesh"};
  try {
    topex::loadWorldFile(spec);
    FAIL() << "expected WorldLoadError";
  } catch (const WorldLoadError& e) {
    EXPECT_NE(std::string(e.what()).find("no_such_mesh"), std::string::npos);
  }
}

TEST_F(WorldFiles, BoundsCropClosesAnOpenTube) {
  // A tube along x, open at both ends: its inside joins the outside until the bounds cut it.
  WorldFileSpec spec = specFor(write("tube.obj", objBox(Vec(0, 0, 0), Vec(10, 3, 3), 0, true)));
  spec.start = Vec(5, 1.5, 1.5);
  spec.bounds = Eigen::AlignedBox3d(Vec(-3, -3, -3), Vec(13, 6, 6));  // room round the tube
  const auto open = topex::loadWorldFile(spec);
  const double tube = 10 * (3 - 0.4) * (3 - 0.4);
  EXPECT_GT(topex::GroundTruth(open.world, *spec.start).reachableVolume(), 1.2 * tube);
  spec.bounds = Eigen::AlignedBox3d(Vec(1, -1, -1), Vec(9, 4, 4));
  const auto closed = topex::loadWorldFile(spec);
  EXPECT_TRUE(closed.world.bounds().isApprox(*spec.bounds));
  const double inside = (8 - 0.4) * (3 - 0.4) * (3 - 0.4);  // boundary layers 0.2 thick
  EXPECT_NEAR(freeVolumeInside(closed.world, Eigen::AlignedBox3d(Vec(1, 0, 0), Vec(9, 3, 3))), inside,
              0.03 * inside);
  const topex::GroundTruth gt(closed.world, *spec.start);
  EXPECT_GT(gt.reachableVolume(), 0.5 * inside);
  EXPECT_LT(gt.reachableVolume(), 1.03 * inside);
}

TEST_F(WorldFiles, PcdWallPointsMakeARoom) {
  std::string body;
  size_t n = 0;
  const double step = 0.1;
  for (double x = 0; x <= 4 + 1e-9; x += step)
    for (double y = 0; y <= 3 + 1e-9; y += step)
      for (double z = 0; z <= 2.4 + 1e-9; z += step) {
        const bool on_wall = x < 1e-9 || x > 4 - 1e-9 || y < 1e-9 || y > 3 - 1e-9 || z < 1e-9 ||
                             z > 2.4 - 1e-9;
        if (!on_wall) continue;
        body += std::to_string(x) + " " + std::to_string(y) + " " + std::to_string(z) + "\n";
        ++n;
      }
  const std::string header = "# .PCD v0.7\nVERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\nWIDTH " +
                             std::to_string(n) + "\nHEIGHT 1\nVIEWPOINT 0 0 0 1 0 0 0\nPOINTS " +
                             std::to_string(n) + "\nDATA ascii\n";
  topex::WorldFileStats stats;
  const auto world = topex::loadWorldFile(specFor(write("room.pcd", header + body)), &stats);
  EXPECT_EQ(stats.points, n);
  EXPECT_NEAR(freeVolumeInside(world.world, kRoom), kRoomFree, 0.05 * kRoomFree);
  EXPECT_TRUE(kRoom.contains(world.start));
}

TEST_F(WorldFiles, OctomapUnknownIsSolid) {
  // Free inside x, y in [0, 3], z in [0, 2]; occupied walls at x = -0.1 and x = 3.1; the rest of
  // the shell is left unknown.
  octomap::OcTree tree(0.1);
  for (double x = 0.05; x < 3; x += 0.1)
    for (double y = 0.05; y < 3; y += 0.1)
      for (double z = 0.05; z < 2; z += 0.1) tree.updateNode(x, y, z, false);
  for (double y = 0.05; y < 3; y += 0.1)
    for (double z = 0.05; z < 2; z += 0.1) {
      tree.updateNode(-0.05, y, z, true);
      tree.updateNode(3.05, y, z, true);
    }
  const std::string path = (dir_ / "room.bt").string();
  ASSERT_TRUE(tree.writeBinary(path));
  WorldFileSpec spec = specFor(path);
  spec.bounds = Eigen::AlignedBox3d(Vec(-1, -1, -1), Vec(4, 4, 3));
  spec.start = Vec(1.5, 1.5, 1.0);
  const auto world = topex::loadWorldFile(spec);
  const topex::VoxelWorld& w = world.world;
  EXPECT_FALSE(w.isSolid(Vec(1.5, 1.5, 1.0)));
  EXPECT_TRUE(w.isSolid(Vec(-0.1, 1.5, 1.0)));  // occupied
  EXPECT_TRUE(w.isSolid(Vec(1.5, -0.5, 1.0)));  // unknown
  EXPECT_TRUE(w.isSolid(Vec(1.5, 1.5, 2.5)));   // unknown
  const double expected = 3.0 * 3.0 * 2.0;
  EXPECT_NEAR(freeVolumeInside(w, Eigen::AlignedBox3d(Vec(-0.5, -0.5, -0.5), Vec(3.5, 3.5, 2.5))),
              expected, 0.1 * expected);
}

TEST_F(WorldFiles, ErrorsNameTheFileAndTheReason) {
  auto message = [](const WorldFileSpec& spec) {
    try {
      topex::loadWorldFile(spec);
    } catch (const WorldLoadError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string missing = (dir_ / "missing.obj").string();
  EXPECT_NE(message(specFor(missing)).find(missing), std::string::npos);
  EXPECT_NE(message(specFor(missing)).find("no such file"), std::string::npos);
  const std::string xyz = write("cloud.xyz", "1 2 3\n");
  EXPECT_NE(message(specFor(xyz)).find("unknown extension"), std::string::npos);
  const std::string empty = write("empty.obj", "# nothing\n");
  EXPECT_NE(message(specFor(empty)).find(empty), std::string::npos);
  WorldFileSpec bad_start = specFor(write("room.obj", objBox(kRoom.min(), kRoom.max())));
  bad_start.start = Vec(0.3, 1.5, 1.2);  // 0.1 m from the thickened wall
  const std::string m = message(bad_start);
  EXPECT_NE(m.find("clearance"), std::string::npos) << m;
  EXPECT_NE(m.find("(0.300, 1.500, 1.200)"), std::string::npos) << m;
}

// ---- Inputs found by fuzzing (fuzz/corpus/fuzz_world_*/regression_*): each is a clear
// WorldLoadError or a bounded load, where it used to be undefined behaviour, a crash inside PCL
// or minutes of work.

namespace {

std::string loadError(const WorldFileSpec& spec) {
  try {
    topex::loadWorldFile(spec);
  } catch (const WorldLoadError& e) {
    return e.what();
  }
  return "no error";
}

}  // namespace

TEST_F(WorldFiles, NonFiniteVerticesAreRejected) {
  const std::string nan = write("nan.obj", "v 0 0 0\nv nan 0 0\nv 0 1 0\nf 1 2 3\n");
  const std::string m = loadError(specFor(nan));
  EXPECT_NE(m.find("vertex 1 is not a finite number"), std::string::npos) << m;
  const std::string inf = write("inf.ply",
                                "ply\nformat ascii 1.0\nelement vertex 2\nproperty float x\n"
                                "property float y\nproperty float z\nend_header\n0 0 0\ninf 1 1\n");
  EXPECT_NE(loadError(specFor(inf)).find("not a finite number"), std::string::npos);
}

TEST_F(WorldFiles, AHugeExtentIsAClearErrorBeforeAnyAllocation) {
  // Three vertices 10^30 m apart: the cell count overflowed an int before the size check.
  const std::string far = write("far.obj", "v 0 0 0\nv 1e30 0 0\nv 0 1e30 1e30\nf 1 2 3\n");
  const std::string m = loadError(specFor(far));
  EXPECT_NE(m.find("is too large"), std::string::npos) << m;
  // A 60-byte file spanning 100 m asks for 125 M cells at 0.2 m; a spec's cell limit refuses it.
  WorldFileSpec big = specFor(write("big.obj", "v 0 0 0\nv 100 0 0\nv 0 100 100\nf 1 2 3\n"));
  big.max_cells = 1'000'000;
  EXPECT_NE(loadError(big).find("the limit is 1 M"), std::string::npos) << loadError(big);
  // Geometry far outside given bounds is cropped, not converted to out-of-range cell indices.
  WorldFileSpec cropped = specFor(write("room_far.obj", objBox(kRoom.min(), kRoom.max()) +
                                                            "v 1e12 1e12 1e12\np 9\n"));
  cropped.bounds = Eigen::AlignedBox3d(Vec(-1, -1, -1), Vec(5, 4, 3.4));
  EXPECT_GT(freeVolumeInside(topex::loadWorldFile(cropped).world, kRoom), 0.9 * kRoomFree);
}

TEST_F(WorldFiles, PcdHeadersAreCheckedBeforePclReadsThem) {
  // An empty .pcd crashed PCL's reader (a null dereference in PCDReader::read).
  EXPECT_NE(loadError(specFor(write("empty.pcd", ""))).find("PCD header"), std::string::npos);
  const std::string head = "VERSION 0.7\nFIELDS x y z\nSIZE 4 4 4\nTYPE F F F\nCOUNT 1 1 1\n";
  // POINTS far beyond the data: PCL would allocate for the count.
  const std::string many = write("many.pcd", head + "WIDTH 1000000000\nHEIGHT 1\nPOINTS 1000000000\n"
                                                    "DATA binary\n0123456789ab");
  EXPECT_NE(loadError(specFor(many)).find("cannot hold 1000000000 points"), std::string::npos);
  const std::string no_z = write("noz.pcd", "VERSION 0.7\nFIELDS x y\nSIZE 4 4\nTYPE F F\n"
                                            "WIDTH 1\nPOINTS 1\nDATA ascii\n1 2\n");
  EXPECT_NE(loadError(specFor(no_z)).find("no field z"), std::string::npos);
  const std::string mismatch = write("mismatch.pcd", head + "WIDTH 2\nHEIGHT 1\nPOINTS 3\n"
                                                            "DATA ascii\n1 2 3\n4 5 6\n7 8 9\n");
  EXPECT_NE(loadError(specFor(mismatch)).find("POINTS is not WIDTH x HEIGHT"), std::string::npos);
}

TEST_F(WorldFiles, AMalformedPcdBodyIsReadWithinItsData) {
  // Lines with too few and too many values: PCL's typed conversion read past its data (a heap
  // overflow under ASan); the points now come from PCL's untyped cloud, checked against its size.
  const std::string path = write("short.pcd",
                                 "VERSION 0.7\nFIELDS x y z intensity\nSIZE 4 4 4 4\nTYPE F F F F\n"
                                 "COUNT 1 1 1 1\nWIDTH 5\nHEIGHT 1\nPOINTS 5\nDATA ascii\n"
                                 "# VERSION 0.7\nFIELDS x y z i\n0 0 0 1\n4 3 2.4 1\n1 1\n2 2 2 2 2 2\n");
  WorldFileSpec spec = specFor(path);
  spec.resolution = 0.5;
  topex::WorldFileStats stats;
  try {
    topex::loadWorldFile(spec, &stats);
    EXPECT_LE(stats.points, 5u);
  } catch (const WorldLoadError& e) {
    EXPECT_NE(std::string(e.what()).find(path), std::string::npos) << e.what();
  }
}

TEST_F(WorldFiles, PlyHeadersAreCheckedBeforeAssimpReadsThem) {
  // No end_header: Assimp's PLY reader looped, growing without bound (540 MB after 60 s).
  const std::string open = write("open.ply", "ply\nformat binary_little_endian 1.0\nelement vertex 64\n"
                                             "property float x\nproperty float y\np roperty float z\n");
  EXPECT_NE(loadError(specFor(open)).find("PLY header"), std::string::npos) << loadError(specFor(open));
  const std::string unended = write("unended.ply", "ply\nformat ascii 1.0\nelement vertex 1\n"
                                                   "property float x\n0\n");
  EXPECT_NE(loadError(specFor(unended)).find("unknown line"), std::string::npos);
  const std::string many = write("many.ply", "ply\nformat binary_little_endian 1.0\n"
                                             "element vertex 1000000000\nproperty float x\n"
                                             "property float y\nproperty float z\nend_header\n0123");
  EXPECT_NE(loadError(specFor(many)).find("too short"), std::string::npos) << loadError(specFor(many));
  // A property type Assimp does not know, a garbled vertex, a face naming vertex 8 of 8: the
  // scene Assimp returned had a face index past its vertices, and collectNode read beyond them
  // (a heap overflow under ASan). The header check rejects the type; collectNode checks indices.
  const std::string bad_type = write(
      "bad_type.ply",
      std::string("ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty flo\xe1"
                  "t y\nproperty float z\nelement face 12\nproperty list uchar int vertex_indices\n"
                  "end_header\n1 0 0\n4 0 0\n0 3 0\n4 3 0\n0 0 2.4\n4 0 2.4\n0 3 2.4\n4\xce"
                  " 3 2.4\n3 0 2 6\n3 0 6 4\n3 1 5 7\n3 1 7 3\n3 0 4 5\n3 0 5 1\n3 2 3 7\n3 2 7 6\n"
                  "3 0 1 3\n3 0 3 2\n3 4 6 7\n3 4 7 8\n"));
  EXPECT_NE(loadError(specFor(bad_type)).find("unknown property type"), std::string::npos)
      << loadError(specFor(bad_type));
}

TEST_F(WorldFiles, PolygonsAreSplitHereNotByAssimp) {
  // A quad is two triangles, the way Assimp's triangulation made them.
  topex::WorldFileStats stats;
  topex::WorldFileSpec quad = specFor(write("quad.obj", objBox(kRoom.min(), kRoom.max()) +
                                                        "v 1 1 1\nv 2 1 1\nv 2 2 1\nv 1 2 1\n"
                                                        "f 9 10 11 12\n"));
  topex::loadWorldFile(quad, &stats);
  EXPECT_EQ(stats.triangles, 14u);
  // Two face lists per face and a garbled tail: Assimp's triangulation step hit an ai_assert
  // (numOut != mNumFaces) and aborted the process.
  const std::string path = write("two_lists.ply", std::string(
      "ply\nformat ascii 1.0\nelement vertex 8\nproperty float x\nproperty float y\n"
      "property float z\nelement face 12\nproperty list uchar int vertex_i2\n"
      "property list uchar int vertex_indices\nend_header\n0 0 0\n4 0 0\n0 3 0\n4 3 0\n"
      "0 0 2.4\n4 0 2.4\n0 3 2.4\n4 3 2.4\n3 0 2 6\n3 0 6 4\n3 1 5 7\n3 1 7 3\n"
      "3 0 4 5\n3 0 5 1\n3 2 3 7\n3 2 7 6\n3 0 7 3\n3 0 3 2\n3 4 6 7\n"
      "3\x01""\x00"" 7 ndices\nend_header\n0 0 0\n4 0 0\n0 3 0\n4 3 0\n0 0 2.4\n"
      "4 0 2.4\n0 3 2.4\n4 3 2.4\n3 0 2 6\n3 0 6 4\n3 1 5 7\n3 1 7 3\n3 0 4 5\n"
      "3 0 5 1\n3 2 3 7\n3 2 7 6\n3 0 7 3\n3 0 3 2\n3 4 6 7\n3\x01""\x00"" 7 5\n", 509));
  WorldFileSpec spec = specFor(path);
  spec.resolution = 0.5;
  const std::string m = loadError(spec);
  EXPECT_TRUE(m == "no error" || m.find(path) != std::string::npos) << m;
}

TEST_F(WorldFiles, ColladaNumberListsAreCheckedBeforeAssimpReadsThem) {
  // A '%' among a <p> list's indices made Assimp's COLLADA reader ask for 2.4 GB.
  const std::string dae = write("stray.dae",
      "<?xml version=\"1.0\"?>\n<COLLADA version=\"1.4.1\"><library_geometries>"
      "<geometry id=\"g\"><mesh><source id=\"s\"><float_array id=\"a\" count=\"9\">"
      "0 0 0 1 0 0 0 1 0</float_array></source><vertices id=\"v\"><input semantic=\"POSITION\" "
      "source=\"#s\"/></vertices><triangles count=\"1\"><input semantic=\"VERTEX\" "
      "source=\"#v\" offset=\"0\"/><p>0 % 2</p></triangles></mesh></geometry>"
      "</library_geometries></COLLADA>\n");
  EXPECT_NE(loadError(specFor(dae)).find("COLLADA: <p> holds a character"), std::string::npos)
      << loadError(specFor(dae));
}

TEST_F(WorldFiles, TheStartSearchCostsTheGridNotTheSearchCube) {
  // A 4 cm room at 1 cm cells: every candidate's 1 m clearance search used to visit 200³ cells,
  // mostly outside the 30³ grid (hours under ASan); now only the grid's cells count.
  WorldFileSpec tiny = specFor(write("tiny.obj", objBox(Vec(0, 0, 0), Vec(0.04, 0.03, 0.024))));
  tiny.resolution = 0.01;
  tiny.wall_thickness = 0.01;
  const auto t0 = std::chrono::steady_clock::now();
  EXPECT_NE(loadError(tiny).find("no free cell with 0.5 m clearance"), std::string::npos);
  EXPECT_LT(std::chrono::steady_clock::now() - t0, std::chrono::seconds(20));
}

TEST_F(WorldFiles, YamlSpecResolvesSourceAndRejectsBadKeys) {
  write("room.obj", objBox(kRoom.min(), kRoom.max()));
  fs::create_directories(dir_ / "cfg");
  const std::string yaml = write("cfg/room.yaml",
                                 "name: room\nsource: ../room.obj\nscale: 1.0\nup_axis: z\n"
                                 "drop_meshes: []\nbounds: {min: [-1, -1, -1], max: [5, 4, 3.4]}\n"
                                 "start: [2, 1.5, 1.2]\nstart_yaw: 0.5\nresolution: 0.2\n"
                                 "wall_thickness: 0.4\n");
  const WorldFileSpec spec = topex::loadWorldSpec(yaml);
  EXPECT_EQ(spec.name, "room");
  EXPECT_TRUE(fs::equivalent(spec.source, dir_ / "room.obj"));
  EXPECT_DOUBLE_EQ(spec.start_yaw, 0.5);
  ASSERT_TRUE(spec.bounds.has_value());
  EXPECT_TRUE(spec.bounds->max().isApprox(Vec(5, 4, 3.4)));
  const auto world = topex::loadWorldFile(spec);
  EXPECT_EQ(world.name, "room");
  EXPECT_DOUBLE_EQ(world.start_yaw, 0.5);

  auto message = [](const std::string& path) {
    try {
      topex::loadWorldSpec(path);
    } catch (const WorldLoadError& e) {
      return std::string(e.what());
    }
    return std::string("no error");
  };
  const std::string unknown = write("cfg/bad.yaml", "source: ../room.obj\nwall_thicknes: 0.4\n");
  EXPECT_NE(message(unknown).find(unknown), std::string::npos);
  EXPECT_NE(message(unknown).find("wall_thicknes"), std::string::npos);
  const std::string axis = write("cfg/axis.yaml", "source: ../room.obj\nup_axis: w\n");
  EXPECT_NE(message(axis).find("up_axis"), std::string::npos);
  const std::string res = write("cfg/res.yaml", "source: ../room.obj\nresolution: -1\n");
  EXPECT_NE(message(res).find("resolution"), std::string::npos);
  const std::string start = write("cfg/start.yaml", "source: ../room.obj\nstart: [1, 2]\n");
  EXPECT_NE(message(start).find("start"), std::string::npos);
  EXPECT_NE(message(write("cfg/nosrc.yaml", "name: x\n")).find("source"), std::string::npos);
  EXPECT_FALSE(spec.seal_unreachable);
  const std::string sealed = write("cfg/sealed.yaml", "source: ../room.obj\nseal_unreachable: true\n");
  EXPECT_TRUE(topex::loadWorldSpec(sealed).seal_unreachable);
  const std::string bad_seal = write("cfg/badseal.yaml", "source: ../room.obj\nseal_unreachable: maybe\n");
  EXPECT_NE(message(bad_seal).find("seal_unreachable"), std::string::npos);
}

// ---- The shared real-world files, through config/worlds/*.yaml.

namespace {

struct SharedWorld {
  const char* yaml;
  size_t triangles;     // from MANIFEST.md (kept + dropped)
  Vec extent;           // m, after the up-axis mapping (MANIFEST's file-frame extent permuted)
};

const fs::path kShared = fs::path(TOPEX_SOURCE_DIR) / ".." / "shared" / "data" / "worlds";

class SharedWorlds : public ::testing::TestWithParam<SharedWorld> {};

}  // namespace

TEST_P(SharedWorlds, LoadThroughYaml) {
  if (!fs::exists(kShared)) GTEST_SKIP() << "shared worlds not found at " << kShared.string();
  const SharedWorld& expect = GetParam();
  const WorldFileSpec spec =
      topex::loadWorldSpec((fs::path(TOPEX_SOURCE_DIR) / "config" / "worlds" / expect.yaml).string());
  WorldFileSpec whole = spec;  // the whole file, nothing dropped
  whole.drop_meshes.clear();
  const topex::WorldFileStats all = topex::inspectWorldFile(whole);
  if (expect.triangles > 0) {
    EXPECT_EQ(all.triangles, expect.triangles);
  } else {
    EXPECT_GT(all.points, 0u);
  }
  const Vec size = all.world_bounds.sizes();
  EXPECT_NEAR(size.x(), expect.extent.x(), 1.0);
  EXPECT_NEAR(size.y(), expect.extent.y(), 1.0);
  EXPECT_NEAR(size.z(), expect.extent.z(), 1.0);

  const auto t0 = std::chrono::steady_clock::now();
  topex::WorldFileStats stats;
  const auto world = topex::loadWorldFile(spec, &stats);
  const double ms = std::chrono::duration<double, std::milli>(std::chrono::steady_clock::now() - t0).count();
  EXPECT_FALSE(world.world.isSolid(world.start));
  EXPECT_FALSE(world.world.sphereCollides(world.start, 1.0));
  EXPECT_LT(world.world.cellCount(), 150'000'000u);
  const topex::GroundTruth gt(world.world, world.start);
  EXPECT_GT(gt.reachableVolume(), 30.0);
  std::printf("[ world    ] %s: load %.0f ms, %zu cells (%d x %d x %d), reachable %.0f m^3, start (%.2f, %.2f, %.2f)\n",
              world.name.c_str(), ms, world.world.cellCount(), world.world.dims().x(),
              world.world.dims().y(), world.world.dims().z(), gt.reachableVolume(), world.start.x(),
              world.start.y(), world.start.z());
  if (std::string(expect.yaml) == "edgar_mine.yaml") {  // without the stray cube
    EXPECT_EQ(stats.dropped_triangles, 12u);
    EXPECT_NEAR(stats.source_bounds.min().norm(), 0.0, 0.1);
    EXPECT_NEAR(stats.source_bounds.max().x(), 287, 1.0);
    EXPECT_NEAR(stats.source_bounds.max().y(), 5.6, 0.1);
    EXPECT_NEAR(stats.source_bounds.max().z(), 506, 1.0);
    EXPECT_GT(gt.reachableVolume(), 20000.0);
  }
}

INSTANTIATE_TEST_SUITE_P(
    Manifest, SharedWorlds,
    ::testing::Values(SharedWorld{"edgar_mine.yaml", 22557, Vec(287, 507, 6.6)},
                      SharedWorld{"pittsburgh_mine.yaml", 13834, Vec(252, 327, 2.75)},
                      SharedWorld{"subt_cave_vertical_shaft.yaml", 17528, Vec(107, 93, 108)},
                      SharedWorld{"geb079.yaml", 0, Vec(39, 15, 3.1)}),
    [](const ::testing::TestParamInfo<SharedWorld>& param_info) {
      std::string name = param_info.param.yaml;
      return name.substr(0, name.find('.'));
    });
