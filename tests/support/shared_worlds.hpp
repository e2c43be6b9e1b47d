#pragma once
// The worlds of ../shared/data/worlds through their YAML in config/worlds, for tests that fly
// them and skip where that folder is missing.

#include "topex/worlds/world_file.hpp"

#include <filesystem>
#include <optional>
#include <string>

namespace topex::test {

// The world config/worlds/<name>.yaml describes; nullopt, with `missing` set to the file
// looked for, when its source file is not there.
inline std::optional<GeneratedWorld> sharedWorld(const std::string& name, std::string& missing) {
  const std::filesystem::path yaml =
      std::filesystem::path(TOPEX_SOURCE_DIR) / "config" / "worlds" / (name + ".yaml");
  const WorldFileSpec spec = loadWorldSpec(yaml.string());
  if (!std::filesystem::exists(spec.source)) {
    missing = spec.source;
    return std::nullopt;
  }
  return loadWorldFile(spec);
}

}  // namespace topex::test
