#pragma once
// `topex sim`: one simulated exploration mission in lock-step, written to a run folder.

#include "topex/config/config.hpp"
#include "topex/sim/cave_generator.hpp"  // GeneratedWorld

#include <CLI/CLI.hpp>

#include <optional>
#include <string>

namespace topex {

struct SimOptions {
  std::string world = "cave";
  std::optional<uint64_t> seed;
  std::string planner = "topo";
  std::optional<double> time_limit;
  std::string out;
  std::string config;
  std::string start;
  std::string up_axis;
  std::string bounds;
  bool quiet = false;
  bool no_plots = false;
  // --serve: play the vehicle in real time over UDP for a daemon (hardware in the loop).
  bool serve = false;
  std::string mavlink_send = "127.0.0.1:14540";  // where the daemon's link listens
  std::string mavlink_bind = "127.0.0.1:14580";  // where its setpoints arrive
  std::string lidar_send = "127.0.0.1:2368";     // where its VLP-16 input listens
};

// What a simulated run is made of, from the options: the config and the world.
struct SimSetup {
  TopexConfig config;
  GeneratedWorld world;
  uint64_t seed = 0;  // of a procedural world; 0 for files
};

void addSimCommand(CLI::App& app, SimOptions& options);
// Loads the config and builds the world; nullopt (and a line on stderr naming `who`) on bad input.
std::optional<SimSetup> prepareSim(const SimOptions& options, const char* who);
// Runs the mission; returns the process exit code (0 ok, 2 bad input).
int runSim(const SimOptions& options);

// runs/<local timestamp>, the run folder when --out is not given.
std::string defaultRunFolder();

// Draws the plots of a run or benchmark folder with the script `tools/<script>`; false (and a
// line on stderr) when that fails.
bool drawPlots(const std::string& script, const std::string& folder);

}  // namespace topex
