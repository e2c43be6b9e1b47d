#pragma once
// Small helpers shared by the daemon's end-to-end tests: a temporary path per test process,
// the time since a start, and a counter read out of the stats JSON.

#include <unistd.h>

#include <chrono>
#include <cstdint>
#include <filesystem>
#include <nlohmann/json.hpp>
#include <string>

namespace topex::daemon::test {

// `prefix`-PID-`name` in the temporary folder, so that tests run side by side never collide.
inline std::string tempPath(const std::string& prefix, const std::string& name) {
  return (std::filesystem::temp_directory_path() /
          (prefix + "-" + std::to_string(getpid()) + "-" + name))
      .string();
}

inline double since(std::chrono::steady_clock::time_point begin) {
  return std::chrono::duration<double>(std::chrono::steady_clock::now() - begin).count();
}

// A counter of the stats JSON; 0 where the key is missing or not a number.
inline std::uint64_t count(const nlohmann::json& j) {
  return j.is_number() ? j.get<std::uint64_t>() : 0;
}

}  // namespace topex::daemon::test
