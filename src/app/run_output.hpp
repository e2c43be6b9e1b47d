#pragma once
// Writes a simulated run's folder: summary.json, timeline.csv, trajectory.csv, map.bt, and for
// the plots the ground-truth footprint and the planner's topological graph.

#include "topex/mission/lockstep_mission.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex/sim/ground_truth.hpp"

#include <cstdint>
#include <string>

namespace topex {

struct RunInfo {
  std::string world;
  std::string planner;
  uint64_t seed = 0;
};

// summary.json text with the keys DESIGN.md and the README list, in that order.
std::string summaryJson(const RunInfo& info, const MissionResult& result);

// Writes what the simulator knows of a run into `dir` (created if missing): summary.json,
// timeline.csv, trajectory.csv, collisions.csv and footprint.csv. Throws std::runtime_error
// naming the file that could not be written.
void writeRunRecord(const std::string& dir, const RunInfo& info, const MissionResult& result,
                    const GroundTruth& truth);

// Writes every file of the run into `dir` (created if missing). Throws std::runtime_error naming
// the file that could not be written.
void writeRunFolder(const std::string& dir, const RunInfo& info, const MissionResult& result,
                    const ExplorationPlanner& planner, const GroundTruth& truth);

}  // namespace topex
