#pragma once
// Algorithm 2: keeps the topological map up to date from each new coverage polyhedron and the
// DERs that changed.

#include "topex/frontier/der_set.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/graph/cylinder_astar.hpp"
#include "topex/graph/topological_graph.hpp"
#include "topex/mapping/occupancy_map.hpp"

#include <Eigen/Core>

#include <utility>
#include <vector>

namespace topex {

struct GraphParams {
  double surrounding_radius = 20.0;     // m, SurroundingCoverageNodes Γ_c: node positions within this of p
  double max_frontier_link = 25.0;      // m, frontier nodes farther than this from a coverage node are not linked
  // m³, a region up to this big whose centroid is in unknown space is linked to the known free
  // place nearest it first, a bigger one to its centroid first
  double room_first_volume = 50.0;
  double max_target_pull = 3.0;         // m, a DER centroid in an obstacle or unknown space is moved this far at most
  // Cylinder-Astar-Path-Planning for N_c–N_f links and N_c–N_c paths. The goal path's work
  // bound: at 8000 a region round a tunnel's bend got no link, was given up, and exploration
  // was called complete at 21–32 % (tunnel seed 3, cave seed 5; bench/RESULTS.md).
  CylinderAstarParams astar{.max_expansions = 30000};
};

// Working memory of the graph updates, kept by a caller that updates the graph every period
// (STYLE.md rule 7): once grown, an update that adds no node and no edge, and re-links frontier
// nodes to the coverage nodes they had, allocates nothing. Its contents between calls mean
// nothing.
struct GraphScratch {
  CylinderAstarScratch astar;
  Path best, trial;                                   // the cheapest link so far, the one tried
  std::vector<std::pair<double, int>> surrounding;    // Γ_c: (squared distance, id), nearest first
  std::vector<std::pair<double, int>> candidates;     // (distance, id) of Γ_c within reach
  std::vector<int> ders;                              // the DERs to link, sorted, unique
  std::vector<int> frontier_nodes;
};

class TopologicalMapBuilder {
 public:
  explicit TopologicalMapBuilder(const GraphParams& params = {});

  struct Result {
    int coverage_node = -1;  // the node that now stands for p (new, or the one merged into)
    bool merged = false;
    std::vector<int> added_frontier_nodes;
    std::vector<int> removed_frontier_nodes;
  };

  // Algorithm 2 for a new coverage polyhedron coverage[coverage_index] made at p:
  // DeleteOverlapFrontierNodes; merge into a surrounding coverage node whose polyhedra contain the
  // new centroid, else add a node with edges to the nodes it spatially overlaps (each edge given a
  // collision-free path); then (re)link a frontier node for every DER in `changed_ders` to the
  // surrounding coverage node with the cheapest cylinder A* path, and drop the frontier nodes of
  // DERs that no longer exist.
  Result addCoverage(const Eigen::Vector3d& p, int coverage_index, const PolyhedronSet& coverage,
                     const DerSet& ders, const std::vector<int>& changed_ders,
                     const OccupancyMap& map, TopologicalGraph& graph);
  // The same on the caller's scratch, into `out` (contents replaced, capacities kept).
  void addCoverage(const Eigen::Vector3d& p, int coverage_index, const PolyhedronSet& coverage,
                   const DerSet& ders, const std::vector<int>& changed_ders,
                   const OccupancyMap& map, TopologicalGraph& graph, GraphScratch& scratch,
                   Result& out);

  // The frontier-node half of Algorithm 2 alone, for steps that made no coverage polyhedron:
  // links the changed DERs to the coverage nodes surrounding p, drops nodes of vanished DERs.
  Result updateFrontiers(const Eigen::Vector3d& p, const DerSet& ders,
                         const std::vector<int>& changed_ders, const OccupancyMap& map,
                         TopologicalGraph& graph);
  void updateFrontiers(const Eigen::Vector3d& p, const DerSet& ders,
                       const std::vector<int>& changed_ders, const OccupancyMap& map,
                       TopologicalGraph& graph, GraphScratch& scratch, Result& out);

  // An edge between coverage nodes a and b along the track the robot flew from a's region into
  // b's (track.front() where a became the current node, track.back() where b did), joined to
  // the node positions at both ends. Overlap edges (Alg. 2, line 16) are only tried when a node
  // is made and fail where the map was still unknown between the two; the robot's own flight is
  // proof of a way through. Returns false (and adds nothing) when an end cannot be joined.
  bool linkAlongTrack(int a, int b, const std::vector<Eigen::Vector3d>& track,
                      const OccupancyMap& map, TopologicalGraph& graph) const;

  const GraphParams& params() const { return params_; }

 private:
  GraphParams params_;
};

}  // namespace topex
