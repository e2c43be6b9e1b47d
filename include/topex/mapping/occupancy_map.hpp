#pragma once
// The planner's occupancy map: OctoMap with scan insertion and ray/collision queries that tell
// occupied, free and unknown space apart.

#include "topex/mapping/map_params.hpp"

#include <Eigen/Core>

#include <optional>
#include <utility>

#include <iosfwd>
#include <cstdint>
#include <memory>
#include <span>
#include <string>
#include <string_view>

namespace octomap {
class OcTree;
}

namespace topex {

class CellChangeLog;

enum class CellState { Unknown, Free, Occupied };

enum class RayOutcome {
  Hit,       // stopped at an occupied cell; `end` is that cell's centre
  Unknown,   // stopped entering an unknown cell; `end` is the last free point before it
  MaxRange,  // travelled max_range through free space; `end` is origin + max_range · dir
};

struct RayResult {
  RayOutcome outcome = RayOutcome::MaxRange;
  Eigen::Vector3d end = Eigen::Vector3d::Zero();
  double distance = 0.0;  // from origin to end, m
};

class OccupancyMap {
 public:
  explicit OccupancyMap(const MapParams& params = {});
  ~OccupancyMap();
  OccupancyMap(OccupancyMap&&) noexcept;
  OccupancyMap& operator=(OccupancyMap&&) noexcept;
  OccupancyMap(const OccupancyMap&) = delete;
  OccupancyMap& operator=(const OccupancyMap&) = delete;
  // A deep copy of the cells (not of the insertion scratch): the daemon publishes these as
  // immutable snapshots for the stages that read the map while the ingest stage writes it.
  OccupancyMap copy() const;

  // From now on insertScan and markFree append the Morton code of every leaf cell whose value
  // they change (or create) to `log`; nullptr stops it. A copy() starts without; a move takes
  // the source's along. The caller keeps `log` alive while attached.
  void recordChanges(CellChangeLog* log) noexcept { changes_ = log; }
  // Makes the cells of `sorted_codes` (ascending Morton codes of leaf keys, each once) hold
  // `from`'s values, pruning and refreshing inner nodes as insertScan does, so that a map that
  // held `from`'s cells before `from` changed exactly those cells holds them all again, node
  // for node. Every code must be a cell of `from`. `values` is scratch of at least as many
  // entries. Returns the octree nodes it had to create or expand (OctoMap allocates those).
  std::uint64_t copyCells(const OccupancyMap& from, std::span<const std::uint64_t> sorted_codes,
                          std::span<float> values);
  // Octree nodes insertScan and markFree created or expanded since construction (each is an
  // allocation inside OctoMap); none when the map no longer grows.
  std::uint64_t nodesCreated() const noexcept { return nodes_created_; }

  // Integrates one scan of world-frame hit points seen from `origin`: cells along each ray are
  // free, end cells occupied; rays longer than params.detection_range are cut there and leave
  // no occupied cell. Non-finite points are skipped (precondition: origin finite).
  void insertScan(std::span<const Eigen::Vector3d> points, const Eigen::Vector3d& origin);

  // Marks the unknown cells within `radius` of `center` free (known cells keep their state):
  // for space known free without having been seen, such as where the vehicle stands.
  void markFree(const Eigen::Vector3d& center, double radius);

  CellState state(const Eigen::Vector3d& p) const;
  bool isOccupied(const Eigen::Vector3d& p) const { return state(p) == CellState::Occupied; }
  bool isFree(const Eigen::Vector3d& p) const { return state(p) == CellState::Free; }
  bool isUnknown(const Eigen::Vector3d& p) const { return state(p) == CellState::Unknown; }

  // Walks from origin along unit `direction` and stops at the first occupied or unknown cell,
  // or at max_range.
  RayResult castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                    double max_range) const;

  // True when no cell along the segment is occupied (nor unknown, unless unknown_is_free).
  bool isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                     bool unknown_is_free) const;
  // True when no occupied cell (nor unknown, unless unknown_is_free) lies within `radius`
  // of `center`. Conservative: may say false near a wall that is slightly farther than radius.
  bool isSphereClear(const Eigen::Vector3d& center, double radius, bool unknown_is_free) const;

  double resolution() const;
  // The box of every cell the map knows (free or occupied), m; nullopt while it knows none.
  std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> knownBounds() const;
  // Volume of the known free cells, m³ (the planner's own view, not ground truth).
  double freeVolume() const;
  // Writes the map as OctoMap binary (.bt, opens in octovis). False with no exception on I/O error.
  bool writeBinary(const std::string& path) const;
  // The cells with their log-odds, in OctoMap's node layout (an .ot file's data after its
  // header): unlike the .bt layout, which keeps only free or occupied, a map read back from it
  // goes on updating exactly as the one written would have. For checkpoints; host byte order.
  void writeCells(std::ostream& out) const;
  // Replaces the cells with what writeCells wrote. False, and the map unchanged, when `bytes`
  // is not such a tree: a wrong length, a non-finite log-odds, or deeper than the tree.
  bool readCells(std::string_view bytes);

  const octomap::OcTree& octree() const;
  const MapParams& params() const { return params_; }

 private:
  struct ScanScratch;  // per-scan working memory, kept between scans so insertion allocates nothing

  MapParams params_;
  std::unique_ptr<octomap::OcTree> tree_;
  std::unique_ptr<ScanScratch> scratch_;
  CellChangeLog* changes_ = nullptr;
  std::uint64_t nodes_created_ = 0;
};

}  // namespace topex
