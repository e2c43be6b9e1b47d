// libFuzzer targets: arbitrary bytes as a world file through topex's loader (loadWorldFile:
// readGeometry's Assimp / PCL / OctoMap adapters, then voxelization and the start search). One
// source, three executables, chosen by TOPEX_FUZZ_WORLD_FORMAT:
//   fuzz_world_mesh     .obj .ply .stl .dae, the extension sniffed from the bytes, so a seed is
//                       a plain file ("ply", "solid" or 84 + 50 n bytes of binary STL, "<?xml")
//   fuzz_world_pcd      .pcd
//   fuzz_world_octomap  .bt
// The bytes go to a temporary file (the loader takes a path). The input's length modulo 4 picks
// a spec variant (units, up axis, a crop with a given start), and the grid is capped at
// kFuzzMaxCells so one input costs milliseconds. The loader's contract is a world or
// WorldLoadError; any other exception is a finding, as is anything the sanitizers see.

#include <cstddef>
#include <cstdint>
#include <cstdlib>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <string>
#include <string_view>

#include <unistd.h>

#include "topex/worlds/world_file.hpp"

namespace {

#ifndef TOPEX_FUZZ_WORLD_FORMAT
#error "define TOPEX_FUZZ_WORLD_FORMAT: 1 mesh, 2 pcd, 3 octomap"
#endif

constexpr std::size_t kFuzzMaxCells = 1u << 18;

std::string extensionFor(std::string_view bytes) {
  if (TOPEX_FUZZ_WORLD_FORMAT == 2) return ".pcd";
  if (TOPEX_FUZZ_WORLD_FORMAT == 3) return ".bt";
  if (bytes.starts_with("ply")) return ".ply";
  if (bytes.starts_with("solid")) return ".stl";
  if (bytes.size() >= 84 && (bytes.size() - 84) % 50 == 0) return ".stl";
  constexpr auto npos = std::string_view::npos;
  if (bytes.find("<?xml") != npos || bytes.find("<COLLADA") != npos) return ".dae";
  return ".obj";
}

std::filesystem::path scratchDir() {
  const std::filesystem::path shm("/dev/shm");
  std::error_code ec;
  const std::filesystem::path base =
      std::filesystem::is_directory(shm, ec) ? shm : std::filesystem::temp_directory_path();
  static const std::filesystem::path dir =
      base / ("topex_fuzz_world_" + std::to_string(::getpid()));
  std::filesystem::create_directories(dir);
  std::atexit([] {
    std::error_code ignored;
    std::filesystem::remove_all(dir, ignored);
  });
  return dir;
}

}  // namespace

extern "C" int LLVMFuzzerTestOneInput(const std::uint8_t* data, std::size_t size) {
  static const std::filesystem::path dir = scratchDir();
  const std::string_view bytes(reinterpret_cast<const char*>(data), size);
  const std::filesystem::path path = dir / ("input" + extensionFor(bytes));
  {
    std::ofstream out(path, std::ios::binary | std::ios::trunc);
    out.write(bytes.data(), static_cast<std::streamsize>(bytes.size()));
  }
  topex::WorldFileSpec spec;
  spec.name = "fuzz";
  spec.source = path.string();
  // Coarse cells: the automatic start's clearance search costs (2 m / resolution)³ per candidate.
  spec.resolution = 0.5;
  spec.wall_thickness = 0.5;
  spec.max_cells = kFuzzMaxCells;
  switch (size % 4) {
    case 0: break;
    case 1: spec.scale = 0.1; spec.resolution = 0.2; spec.wall_thickness = 0.2; break;  // dm
    case 2: spec.scale = 1.5; spec.up_axis = 'y'; break;
    case 3:
      spec.up_axis = 'x';
      spec.resolution = 0.25;
      spec.bounds = Eigen::AlignedBox3d(Eigen::Vector3d(-1, -1, -1), Eigen::Vector3d(3, 3, 2));
      spec.start = Eigen::Vector3d(1.5, 1.5, 1.0);
      break;
  }
  topex::WorldFileStats stats;
  try {
    (void)topex::loadWorldFile(spec, &stats);
  } catch (const topex::WorldLoadError&) {
  }
  std::filesystem::remove(path);
  return 0;
}
