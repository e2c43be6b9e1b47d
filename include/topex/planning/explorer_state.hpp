#pragma once
// Everything the topological explorer needs to go on with a mission where it stopped, and its
// checkpoint format: plain functions over streams, versioned and checksummed
// (docs/checkpoint.md). The daemon writes these periodically and resumes from the last one.
//
// Stored, not rebuilt at load: the coverage polyhedra and the DERs. Rebuilding coverage from
// the map would cast the rays through the map as it is now, which has grown since each
// polyhedron was made, and claim as covered space that no polyhedron ever held; the DERs come
// from raw scans (§IV-A.2), which the map no longer has. Both are small beside the map, and
// the graph's node and region ids only mean something with the very sets they were made from.

#include "topex/frontier/der_set.hpp"
#include "topex/geometry/polyhedron_set.hpp"
#include "topex/mapping/occupancy_map.hpp"
#include "topex/planning/exploration_planner.hpp"
#include "topex/planning/explorer_params.hpp"
#include "topex/planning/goal_planner.hpp"
#include "topex/planning/graph_maintainer.hpp"

#include <Eigen/Core>

#include <cstdint>
#include <iosfwd>
#include <memory>
#include <optional>
#include <stdexcept>
#include <string>

namespace topex {

// The explorer's state at one planning period. The big parts are shared and immutable, so a
// pipeline can hand the copies it already publishes to a checkpoint writer without another.
struct ExplorerState {
  std::shared_ptr<const OccupancyMap> map;
  std::shared_ptr<const PolyhedronSet> coverage;  // the set the graph's node indices refer to
  std::shared_ptr<const DerSet> ders;
  std::optional<Eigen::Vector3d> last_sample;     // CoverageSampler: the last polyhedron's p
  GraphMaintainer::State graph;
  GoalPlanner::State planner;
  Pose pose;           // the vehicle's, as of the state
  double stamp = 0.0;  // s, the sensor time of that pose (in the run that took it)
};

// What a checkpoint file says about itself, beside the state.
struct StateMeta {
  std::int64_t saved_unix_ms = 0;  // wall clock at writing (the writer's; the core has none)
  std::string label;               // what wrote it, e.g. "sim:cave"; checked at resume
};

struct StateFile {
  ExplorerState state;
  StateMeta meta;
};

// Input that is not a checkpoint this build can read; what() says why (truncated, checksum,
// version, which section is inconsistent).
class StateError : public std::runtime_error {
 public:
  using std::runtime_error::runtime_error;
};

inline constexpr std::uint32_t kStateFormatVersion = 3;

// Writes the checkpoint: a header (magic, version, payload length, CRC-32 of the payload) and
// the payload. Throws StateError when a part is missing or the stream fails.
void writeExplorerState(std::ostream& out, const ExplorerState& state, const StateMeta& meta);

// Reads one back. The map and regions take `params`' map and DER parameters (the config's);
// a map resolution other than the config's is refused. Throws StateError.
StateFile readExplorerState(std::istream& in, const ExplorerParams& params);

// CRC-32 (IEEE 802.3, as zlib's crc32), over `size` bytes, continuing from `crc`.
std::uint32_t crc32(const void* data, std::size_t size, std::uint32_t crc = 0);

}  // namespace topex
