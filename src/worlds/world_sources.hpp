#pragma once
// Internal to topex_worlds: geometry read from a world file, in the file's own frame and units,
// and the voxelization of triangles and points into a VoxelWorld.

#include "topex/sim/voxel_world.hpp"
#include "topex/worlds/world_file.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace topex::worlds_detail {

// One OctoMap leaf: an axis-aligned cube.
struct MapLeaf {
  Eigen::Vector3d center;
  double size;
  bool occupied;
};

struct FileGeometry {
  std::vector<Eigen::Vector3d> triangles;  // three vertices per triangle
  std::vector<Eigen::Vector3d> points;
  std::vector<MapLeaf> leaves;  // only for OctoMap files
  bool is_map = false;
  size_t dropped_triangles = 0;
};

// "<path>: <reason>", thrown as WorldLoadError.
[[noreturn]] void fail(const std::string& path, const std::string& reason);

// Reads the file by its extension (.ply .obj .stl .dae through Assimp, .pcd through PCL, .bt
// through OctoMap); throws WorldLoadError when it cannot or when the file holds nothing.
FileGeometry readGeometry(const WorldFileSpec& spec);

// Check a PCD, PLY or COLLADA file before PCL or Assimp reads it; throw
// WorldLoadError naming what is wrong (file_headers.cpp).
void checkPcdHeader(const std::string& path);
void checkPlyHeader(const std::string& path);
// A COLLADA file's number lists (<p>, <vcount>, <v>, <float_array>, <int_array>) hold numbers.
void checkColladaLists(const std::string& path);

// Marks solid every cell whose centre lies within `radius` of the triangle (m, world frame).
void stampTriangle(VoxelWorld& world, const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                   const Eigen::Vector3d& c, double radius);
// Marks solid every cell whose centre lies within `radius` of the point.
void stampPoint(VoxelWorld& world, const Eigen::Vector3d& p, double radius);

}  // namespace topex::worlds_detail
