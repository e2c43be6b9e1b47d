#pragma once
// Peer planner for the exploration benchmark, after GBPlanner (T. Dang, F. Mascarich, S. Khattak,
// C. Papachristos, K. Alexis, "Graph-based path planning for autonomous robotic exploration in
// subterranean environments", IROS 2019; ntnu-arl/gbplanner_ros). A local random graph (RRG) is
// grown in a box round the robot through known free space; each vertex's volumetric gain is the
// unknown volume it would see; the branch with the highest distance-discounted gain sum is flown
// a few metres at a time and re-planned. Vertices that had gain are remembered in a sparse global
// graph, together with the track flown; at a local dead end the robot is re-positioned along the
// global graph to the remembered frontier with the best gain for its distance. Where each
// parameter comes from is in docs/gbplanner.md.

#include "topex/graph/cylinder_astar.hpp"
#include "topex/mapping/map_params.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/exploration_planner.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <optional>
#include <random>
#include <string>
#include <utility>
#include <vector>

namespace topex {

// Volumetric gain by a sparse ray model of the sensor (GBPlanner's
// use_ray_model_for_volumetric_gain): rays over the LiDAR's field of view, each walked up to
// `range` and stopped by an occupied cell; every unknown sample adds the volume of its shell
// element, r²·Δr·Δazimuth·Δelevation·cos(elevation), so the gain is in m³. A ray that enters
// unknown space through a gap in a seen wall is stopped there.
struct VolumetricGainParams {
  double range = 10.0;              // m, ζ_coverage: what counts as explored
  double azimuth_step_deg = 10.0;   // deg over the full 360° (GBPlanner cave config: 10°)
  double min_elevation_deg = -15.0; // deg, the LiDAR's ±15°
  double max_elevation_deg = 15.0;
  int elevation_rays = 5;           // rays across the vertical field of view
  double step = 0.2;                // m between samples along a ray (one map cell: walls are one
                                    // cell thick and must not be stepped over)
  double wall_gap_radius = 0.8;     // m, a ray entering unknown space this close to an occupied
                                    // cell is stopped (a gap between hits on a seen wall: the
                                    // LiDAR's rings, 2° apart, leave unhit stripes up to about a
                                    // metre wide on walls seen from afar, which GBPlanner's TSDF
                                    // map closes; the rock behind them is no gain)
};

struct GbPlannerParams {
  MapParams map;
  // Joins to the global graph are planned with Explorer's A* rules (extra clearance for corner
  // cutting; climbs and descents close ahead need known space round the body); the same body rule
  // applies to every edge of both graphs.
  CylinderAstarParams path{.robot_radius = 0.6, .body_radius = 0.45};
  std::uint64_t seed = 1;           // sampler seed; runs are deterministic for a seed
  double start_free_radius = 1.0;   // m, assumed free round the first pose
  // Local graph (GBPlanner BoundedSpaceParams/Local, PlanningParams).
  Eigen::Vector3d local_half_extent{15.0, 15.0, 5.0};  // m, box 30 × 30 × 10 round the robot
  int num_vertices_max = 200;       // GBPlanner cave config: 400; see docs/gbplanner.md
  int num_loops_max = 2000;         // sampling attempts per graph (GBPlanner num_loops_cutoff)
  double edge_length_min = 0.2;     // m (GBPlanner edge_length_min)
  double edge_length_max = 4.0;     // m, samples are steered to at most this from their nearest
  double nearest_range = 4.0;       // m, a new vertex connects to vertices this close...
  int max_neighbours = 8;           // ...up to this many, nearest first
  double robot_radius = 0.6;        // m, vertex and edge clearance from occupied space
  double vertex_known_radius = 0.4; // m, round a vertex all is known (the vehicle's radius)
  VolumetricGainParams gain;
  // A frontier vertex has this share of its rays reaching unknown space (GBPlanner
  // frontier_percentage_threshold: 0.1 for a VLP-16, 0.03 in the cave config; the cave value, as
  // an unseen 3.5 m tunnel ahead takes only 0.06 of the rays) and this much gain.
  double frontier_ray_fraction = 0.03;
  double frontier_gain_min = 3.0;   // m³
  double path_length_penalty = 0.02;    // λ, 1/m: gain·exp(−λ·distance) (GBPlanner m100 config)
  double path_direction_penalty = 0.3;  // 1/rad: branch gain · exp(−λ_dir·angle to heading)
  double traverse_length_max = 5.0;     // m, the part of the best branch flown before re-planning
  double replan_period = 2.0;       // s, the local graph is rebuilt at this rate...
  double replan_remaining = 1.0;    // m, ...or when this little of the branch is left
  // Global graph.
  double global_graph_odom_dist = 1.0;  // m, spacing of the track vertices (GBPlanner cave config)
  double frontier_merge_radius = 3.0;   // m, a new frontier this close to a remembered one is not kept
  int max_new_frontiers = 5;            // frontier vertices remembered per local plan
  double global_distance_penalty = 0.02;  // γ, 1/m: gain·exp(−γ·route length)
  double global_reached_distance = 1.0;   // m, re-positioning ends this close to the frontier
  double path_check_radius = 0.5;   // m, clearance the remaining path keeps as the map grows
                                    // (the vehicle cuts corners by up to 0.1 m)
  // At a dead end with remembered frontiers but no route to any: tries, failure_period apart,
  // before they are forgotten and the exploration is complete.
  int max_global_failures = 3;
  double failure_period = 5.0;      // s
  // Local planning that explores nothing is a dead end too (ours): when the map's known free
  // volume grew by less than stall_volume over stall_window of local flight, the robot is
  // re-positioned as at a dead end. A vertex beside an unseen patch of wall keeps the gain of the
  // rock behind it, the truncated branches never reach the pose that would see the patch, and
  // the robot would shuttle between two such vertices with the rest of the network unexplored.
  double stall_window = 30.0;       // s
  double stall_volume = 20.0;       // m³, about a tenth of a tunnel's exploration rate
};

struct VertexGain {
  double volume = 0.0;         // m³ of unknown space the rays sample
  double open_fraction = 0.0;  // share of the rays that reach unknown space
};
VertexGain vertexGain(const OccupancyMap& map, const Eigen::Vector3d& position,
                      const VolumetricGainParams& params);
double volumetricGain(const OccupancyMap& map, const Eigen::Vector3d& position,
                      const VolumetricGainParams& params);

// An undirected graph of positions with Euclidean edge lengths; an edge may carry the polyline
// it stands for (global graph edges made from local branches).
struct RoadGraph {
  struct Edge {
    int to = -1;
    double length = 0.0;
    std::vector<Eigen::Vector3d> via;  // interior points from this vertex toward `to`
  };
  std::vector<Eigen::Vector3d> vertices;
  std::vector<std::vector<Edge>> edges;

  int addVertex(const Eigen::Vector3d& p);
  // `via`: interior points from a toward b (empty for a straight edge).
  void addEdge(int a, int b, std::vector<Eigen::Vector3d> via = {});
  void removeEdge(int a, int b);
  int size() const { return static_cast<int>(vertices.size()); }
};

struct ShortestPaths {
  std::vector<double> distance;  // ∞ where unreachable
  std::vector<int> parent;       // -1 at the source and where unreachable
};
ShortestPaths dijkstra(const RoadGraph& graph, int source);
// Vertices source … v along the shortest-path tree (empty when v is unreachable).
std::vector<int> treePath(const ShortestPaths& paths, int v);
// The polyline of a vertex sequence, edge interiors included.
std::vector<Eigen::Vector3d> polylineOf(const RoadGraph& graph, const std::vector<int>& vertices);

struct BranchChoice {
  int vertex = -1;    // end of the best branch
  double gain = 0.0;  // its exploration gain
};
// GBPlanner's local path selection: the exploration gain of the branch root → v is
// Σ_u gain(u)·exp(−λ·d(u)) over the vertices u on it, d the shortest distance from the root,
// times exp(−λ_dir·angle(v − root, heading)) when `heading` is non-zero. Empty when no vertex but
// the root is reachable or every branch has zero gain.
std::optional<BranchChoice> bestBranch(const RoadGraph& graph, const ShortestPaths& paths,
                                       const std::vector<double>& gains, double lambda,
                                       const Eigen::Vector3d& heading = Eigen::Vector3d::Zero(),
                                       double direction_penalty = 0.0);

class GbPlanner final : public ExplorationPlanner {
 public:
  explicit GbPlanner(const GbPlannerParams& params = {});

  std::string name() const override { return "gbplanner"; }
  PlanOutput step(const Scan& scan, const Pose& pose, double time) override;
  const OccupancyMap& map() const override { return map_; }

  const RoadGraph& localGraph() const { return local_; }
  const std::vector<double>& localGains() const { return local_gains_; }
  const RoadGraph& globalGraph() const { return global_; }
  // Remembered frontier vertices of the global graph (indices into globalGraph()).
  std::vector<int> globalFrontiers() const;
  int globalRepositionings() const { return repositionings_; }
  const GbPlannerParams& params() const { return params_; }

 private:
  double uniform();  // [0, 1) from the seeded generator, the same on every standard library
  void buildLocalGraph(const Eigen::Vector3d& p);
  bool vertexValid(const Eigen::Vector3d& x) const;
  bool edgeValid(const Eigen::Vector3d& a, const Eigen::Vector3d& b, const Eigen::Vector3d& p) const;
  void recordTrack(const Eigen::Vector3d& p);
  void connectGlobal(int id, int linked);
  void rememberFrontiers(const Eigen::Vector3d& p, const ShortestPaths& paths);
  void refreshFrontiers(const Eigen::Vector3d& p, bool everywhere);
  bool planLocal(const Eigen::Vector3d& p);
  bool planGlobal(const Eigen::Vector3d& p);
  int joinGlobal(const Eigen::Vector3d& p, std::vector<Eigen::Vector3d>& lead);
  void setPath(std::vector<Eigen::Vector3d> path, const std::string& mode);
  // True when the last stall_window of local planning explored less than stall_volume; starts
  // the next window.
  bool stalled(double time);

  GbPlannerParams params_;
  OccupancyMap map_;
  std::mt19937_64 rng_;
  RoadGraph local_;
  std::vector<double> local_gains_;
  RoadGraph global_;
  std::vector<double> global_gain_;    // per global vertex; > 0 marks a remembered frontier
  std::vector<int> global_blocked_;    // per global vertex: routes to it found blocked
  int last_track_vertex_ = -1;
  std::vector<Eigen::Vector3d> path_;
  std::string mode_;
  int global_target_ = -1;
  Eigen::Vector3d heading_ = Eigen::Vector3d::Zero();
  double last_plan_time_ = -1e9;
  bool path_changed_ = false;
  bool last_plan_failed_ = false;
  int repositionings_ = 0;
  int global_failures_ = 0;            // dead ends in a row with no route to a frontier
  double last_global_failure_ = -1e9;
  double progress_time_ = 0.0;         // start of the current stall window, s
  double progress_volume_ = 0.0;       // the map's known free volume then, m³
  PlannerStatus status_ = PlannerStatus::Starting;
  bool started_ = false;
};

}  // namespace topex
