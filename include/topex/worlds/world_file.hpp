#pragma once
// Ground-truth worlds from files: meshes (PLY, OBJ, STL, COLLADA), point clouds (PCD, PLY) and
// OctoMap maps (.bt) voxelized into a VoxelWorld, described by a small YAML file.

#include "topex/sim/cave_generator.hpp"

#include <Eigen/Core>
#include <Eigen/Geometry>

#include <cstddef>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

namespace topex {

struct WorldFileSpec {
  std::string name;
  std::string source;  // file path
  double scale = 1.0;  // applied first, file units to m
  char up_axis = 'z';  // which file axis is up: x|y|z, mapped to +z by a right-handed rotation
  std::vector<std::string> drop_meshes;  // mesh names to skip (Assimp aiMesh::mName)
  std::optional<Eigen::AlignedBox3d> bounds;  // crop, world frame after scale/up-axis, m
  std::optional<Eigen::Vector3d> start;       // m, world frame; chosen automatically if absent
  double start_yaw = 0.0;                     // rad
  double resolution = 0.2;                    // m, cell edge
  // Free space the vehicle cannot reach from the start is made solid (sealUnreachable) by the
  // apps that load the world: for a mesh whose shell has holes, through which scans would find
  // frontier outside it.
  bool seal_unreachable = false;
  double wall_thickness = 0.4;  // m, surfaces are thickened to this so rays cannot slip through
  // The grid's cell limit, checked before anything is allocated: loading takes about 6 bytes a
  // cell (the grid and the start search's labels), so the default is about 2.4 GB.
  size_t max_cells = 400'000'000;
};

// Any failure to turn a file into a world; the message names the file and the reason.
class WorldLoadError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

struct WorldFileStats {
  size_t triangles = 0;          // kept (not dropped) triangles of a mesh file
  size_t dropped_triangles = 0;  // triangles of meshes named in drop_meshes
  size_t points = 0;             // point-cloud points, or OctoMap leaves (occupied + free)
  Eigen::AlignedBox3d source_bounds;  // kept geometry, the file's own frame and units
  Eigen::AlignedBox3d world_bounds;   // the same after scale and up-axis, m
};

// Reads the file named by spec.source and reports what it holds, without voxelizing.
WorldFileStats inspectWorldFile(const WorldFileSpec& spec);

// Loads and voxelizes the file. Mesh surfaces and cloud points make every cell whose centre is
// within wall_thickness / 2 solid; in an OctoMap, occupied and unknown space is solid. The grid
// spans spec.bounds (or the geometry's box plus a margin) and its boundary layer is solid, so
// openings cut by the bounds are closed. The start must be free with ≥ 0.5 m clearance; without
// one it is chosen (see the source) and the world's name says so.
GeneratedWorld loadWorldFile(const WorldFileSpec& spec, WorldFileStats* stats = nullptr);

// Reads a world description (keys: name, source, scale, up_axis, drop_meshes,
// bounds {min, max}, start, start_yaw, resolution, wall_thickness). A relative source is
// resolved against the YAML file's own directory. Unknown keys and bad values throw
// WorldLoadError naming the file and the key.
WorldFileSpec loadWorldSpec(const std::string& yaml_path);

}  // namespace topex
