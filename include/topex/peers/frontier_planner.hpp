#pragma once
// Peer planner for the exploration benchmark: classic nearest-frontier exploration (B. Yamauchi,
// "A frontier-based approach for autonomous exploration", CIRA 1997) in 3D on the occupancy map.
// Frontier cells are known free cells with an unknown 6-neighbour; they are clustered, and the
// robot flies to the nearest reachable cluster (path cost by A*), re-planning when it gets there,
// when the cluster has been seen, or when the path is blocked (NearestFrontier, on its own map).

#include "topex/mapping/map_params.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex/planning/nearest_frontier.hpp"

#include <Eigen/Core>

#include <string>
#include <vector>

namespace topex {

struct FrontierPlannerParams : NearestFrontierParams {
  MapParams map;
  double start_free_radius = 1.0;   // m, assumed free round the first pose (the vehicle is there)
};

class FrontierPlanner final : public ExplorationPlanner {
 public:
  explicit FrontierPlanner(const FrontierPlannerParams& params = {});

  std::string name() const override { return "frontier"; }
  PlanOutput step(const Scan& scan, const Pose& pose, double time) override;
  const OccupancyMap& map() const override { return map_; }

  // The frontier cells found so far (lattice points, world frame), and their clusters.
  std::vector<Eigen::Vector3d> frontierCells() const { return frontier_.frontierCells(); }
  std::vector<std::vector<Eigen::Vector3d>> clusters() const { return frontier_.clusters(); }
  // Re-detects the frontier cells in the search region round `center` (done by step() at the
  // planning rate; public for tests that build the map by hand).
  void updateFrontier(const Eigen::Vector3d& center) { frontier_.updateFrontier(map_, center); }
  OccupancyMap& mutableMap() { return map_; }
  const FrontierPlannerParams& params() const { return params_; }

 private:
  FrontierPlannerParams params_;
  OccupancyMap map_;
  NearestFrontier frontier_;
  bool started_ = false;
};

}  // namespace topex
