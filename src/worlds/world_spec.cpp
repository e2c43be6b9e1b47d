// World descriptions in YAML: the one place their keys are read and checked.

#include "topex/worlds/world_file.hpp"

#include <yaml-cpp/yaml.h>

#include <cmath>
#include <filesystem>
#include <set>

namespace topex {

namespace {

[[noreturn]] void fail(const std::string& file, const std::string& key, const std::string& why) {
  throw WorldLoadError(file + ": key '" + key + "': " + why);
}

double number(const YAML::Node& node, const std::string& file, const std::string& key) {
  try {
    const double v = node.as<double>();
    if (!std::isfinite(v)) fail(file, key, "must be a finite number");
    return v;
  } catch (const YAML::Exception&) {
    fail(file, key, "must be a number");
  }
}

double positive(const YAML::Node& node, const std::string& file, const std::string& key) {
  const double v = number(node, file, key);
  if (!(v > 0.0)) fail(file, key, "must be > 0");
  return v;
}

std::string text(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node.IsScalar()) fail(file, key, "must be a string");
  return node.as<std::string>();
}

Eigen::Vector3d vector3(const YAML::Node& node, const std::string& file, const std::string& key) {
  if (!node.IsSequence() || node.size() != 3) fail(file, key, "must be a list [x, y, z]");
  Eigen::Vector3d v;
  for (int i = 0; i < 3; ++i) v[i] = number(node[i], file, key);
  return v;
}

}  // namespace

WorldFileSpec loadWorldSpec(const std::string& yaml_path) {
  YAML::Node root;
  try {
    root = YAML::LoadFile(yaml_path);
  } catch (const YAML::BadFile&) {
    throw WorldLoadError(yaml_path + ": cannot read world description");
  } catch (const YAML::Exception& e) {
    throw WorldLoadError(yaml_path + ": not valid YAML: " + e.what());
  }
  if (!root.IsMap()) throw WorldLoadError(yaml_path + ": a world description must be a mapping");
  static const std::set<std::string> kKeys = {"name",   "source",      "scale",      "up_axis",
                                              "drop_meshes", "bounds", "start", "start_yaw",
                                              "resolution",  "wall_thickness", "seal_unreachable"};
  WorldFileSpec spec;
  spec.name = std::filesystem::path(yaml_path).stem().string();
  for (const auto& entry : root) {
    const std::string key = entry.first.as<std::string>();
    const YAML::Node& value = entry.second;
    if (kKeys.count(key) == 0) fail(yaml_path, key, "unknown key");
    if (key == "name") {
      spec.name = text(value, yaml_path, key);
    } else if (key == "source") {
      spec.source = text(value, yaml_path, key);
    } else if (key == "scale") {
      spec.scale = positive(value, yaml_path, key);
    } else if (key == "up_axis") {
      const std::string axis = text(value, yaml_path, key);
      if (axis != "x" && axis != "y" && axis != "z") fail(yaml_path, key, "must be x, y or z");
      spec.up_axis = axis[0];
    } else if (key == "drop_meshes") {
      if (!value.IsSequence()) fail(yaml_path, key, "must be a list of mesh names");
      for (const auto& item : value) spec.drop_meshes.push_back(text(item, yaml_path, key));
    } else if (key == "bounds") {
      if (!value.IsMap() || value.size() != 2 || !value["min"] || !value["max"]) {
        fail(yaml_path, key, "must be {min: [x, y, z], max: [x, y, z]}");
      }
      const Eigen::Vector3d lo = vector3(value["min"], yaml_path, "bounds.min");
      const Eigen::Vector3d hi = vector3(value["max"], yaml_path, "bounds.max");
      if (!(lo.array() < hi.array()).all()) fail(yaml_path, key, "min must be below max on every axis");
      spec.bounds = Eigen::AlignedBox3d(lo, hi);
    } else if (key == "start") {
      spec.start = vector3(value, yaml_path, key);
    } else if (key == "start_yaw") {
      spec.start_yaw = number(value, yaml_path, key);
    } else if (key == "resolution") {
      spec.resolution = positive(value, yaml_path, key);
    } else if (key == "wall_thickness") {
      spec.wall_thickness = positive(value, yaml_path, key);
    } else if (key == "seal_unreachable") {
      try {
        spec.seal_unreachable = value.as<bool>();
      } catch (const YAML::Exception&) {
        fail(yaml_path, key, "must be true or false");
      }
    }
  }
  if (spec.source.empty()) fail(yaml_path, "source", "missing (the world file to load)");
  const std::filesystem::path source(spec.source);
  if (source.is_relative()) {
    spec.source = (std::filesystem::path(yaml_path).parent_path() / source).lexically_normal().string();
  }
  return spec;
}

}  // namespace topex
