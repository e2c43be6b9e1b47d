#include "world_catalog.hpp"

#include "topex/sim/ground_truth.hpp"
#include "topex/sim/mine_generator.hpp"
#include "topex/sim/tunnel_generator.hpp"
#include "topex/worlds/world_file.hpp"

#include <algorithm>
#include <cstdlib>
#include <filesystem>

namespace topex {

namespace {

const std::vector<std::string>& proceduralNames() {
  static const std::vector<std::string> names{"cave", "mine", "tunnel"};
  return names;
}

}  // namespace

std::string worldConfigDir() {
  if (const char* dir = std::getenv("TOPEX_CONFIG_DIR")) return std::string(dir) + "/worlds";
  return std::string(TOPEX_CONFIG_DIR) + "/worlds";
}

std::vector<std::string> worldNames() {
  std::vector<std::string> names = proceduralNames();
  std::vector<std::string> files;
  std::error_code ec;
  for (const auto& entry : std::filesystem::directory_iterator(worldConfigDir(), ec)) {
    if (entry.path().extension() == ".yaml") files.push_back(entry.path().stem().string());
  }
  std::sort(files.begin(), files.end());
  names.insert(names.end(), files.begin(), files.end());
  return names;
}

bool isProcedural(const std::string& name) {
  const auto& p = proceduralNames();
  return std::find(p.begin(), p.end(), name) != p.end();
}

GeneratedWorld makeWorld(const WorldRequest& request, const TopexConfig& config) {
  GeneratedWorld world;
  bool seal = false;
  if (request.name == "cave") {
    CaveParams params = config.cave;
    params.seed = request.seed;
    world = generateCave(params);
  } else if (request.name == "mine") {
    MineParams params;
    params.seed = request.seed;
    world = generateMine(params);
  } else if (request.name == "tunnel") {
    TunnelParams params;
    params.seed = request.seed;
    world = generateTunnels(params);
  } else {
    // A world YAML by name, a world YAML by path, or a mesh/cloud/map file given directly.
    const std::string yaml = worldConfigDir() + "/" + request.name + ".yaml";
    WorldFileSpec spec;
    try {
      if (std::filesystem::exists(yaml)) {
        spec = loadWorldSpec(yaml);
      } else if (std::filesystem::path(request.name).extension() == ".yaml") {
        spec = loadWorldSpec(request.name);
      } else if (std::filesystem::exists(request.name)) {
        spec.source = request.name;
        spec.name = std::filesystem::path(request.name).stem().string();
      } else {
        std::string available;
        for (const std::string& n : worldNames()) available += (available.empty() ? "" : ", ") + n;
        throw WorldError("unknown world '" + request.name + "' (available: " + available +
                         ", or a mesh, point cloud, .bt or world YAML file)");
      }
      if (request.up_axis) spec.up_axis = *request.up_axis;
      if (request.bounds) spec.bounds = request.bounds;
      // A start the user gives is checked below against the vehicle's radius.
      if (request.start) spec.start.reset();
      world = loadWorldFile(spec);
      seal = spec.seal_unreachable;
    } catch (const WorldLoadError& e) {
      throw WorldError(e.what());
    }
  }
  if (request.start) {
    if (world.world.sphereCollides(*request.start, config.vehicle.collision_radius)) {
      throw WorldError("start " + std::to_string(request.start->x()) + "," +
                       std::to_string(request.start->y()) + "," +
                       std::to_string(request.start->z()) + ": not in free space of world '" +
                       request.name + "'");
    }
    world.start = *request.start;
  }
  if (seal) sealUnreachable(world.world, world.start, config.truth);
  return world;
}

}  // namespace topex
