#pragma once
// Immutable snapshots of a live occupancy map for the threads that read it while one thread
// writes it, from a small fixed set of map buffers instead of a deep copy per snapshot.
//
// The writer's map records every leaf cell it changes (CellChangeLog). Each buffer remembers
// how far into that log it is up to date. publish() takes a buffer no reader holds any more,
// copies into it only the values of the cells changed since it was last brought up to date
// (OccupancyMap::copyCells, which ends it node for node as the live map is), and hands it out as
// shared_ptr<const OccupancyMap>. Readers never see a buffer change: the writer touches a buffer
// only while the pool's own reference is the only one.
//
// When no buffer is free (every one still held by a reader: the chain fell more than `buffers`
// periods behind, or a checkpoint is being written from it) publish() makes a deep copy as
// before, outside the pool, and counts it (`copies_no_buffer`). When the change log fills
// (a buffer held for very long while the map grew) the buffers behind it are brought up to date
// by a deep copy the next time they are taken (`full_resyncs`). Both allocate the whole tree.
// Cells new to the map are new octree nodes in each buffer too: OctoMap allocates those
// (`nodes_created`); when the map no longer grows there are none and publish() allocates nothing.

#include "topex/mapping/cell_change_log.hpp"
#include "topex/mapping/map_params.hpp"
#include "topex/mapping/occupancy_map.hpp"

#include <atomic>
#include <cstddef>
#include <cstdint>
#include <memory>
#include <vector>

namespace topex {

struct MapSnapshotParams {
  // Buffers besides the live map: one in flight down the chain, one a checkpoint may hold, one
  // to publish into.
  int buffers = 3;
  // Changed-cell codes kept (8 bytes each): several planning periods of a growing flight's
  // changes (up to ~100 k cells per scan with a 15 m sensor in new space).
  std::size_t change_log_cells = std::size_t{1} << 21;
};

struct MapSnapshotStats {
  std::uint64_t published = 0;
  std::uint64_t cells_copied = 0;      // distinct cells replayed into buffers
  std::uint64_t nodes_created = 0;     // octree nodes created or expanded in buffers
  std::uint64_t copies_no_buffer = 0;  // publishes with every buffer held: a deep copy
  std::uint64_t full_resyncs = 0;      // buffers brought up to date by a deep copy
  std::uint64_t log_overflows = 0;     // the change log filled
  std::uint64_t catch_ups = 0;         // buffers brought up to date by catchUp()
};

class MapSnapshots {
 public:
  explicit MapSnapshots(const MapParams& map, const MapSnapshotParams& params = {});
  ~MapSnapshots();  // detaches the live map
  MapSnapshots(const MapSnapshots&) = delete;
  MapSnapshots& operator=(const MapSnapshots&) = delete;

  // The writer's thread. `live` records its changes here from now on; every buffer is
  // brought up to date by a deep copy when next taken (call it again after replacing the live
  // map's contents, e.g. a restore). `live` must outlive this or be detached (attach another).
  void attach(OccupancyMap& live);

  // The writer's thread, with the map attached: a snapshot holding exactly `live`'s cells now,
  // in the free buffer with the least to catch up on.
  std::shared_ptr<const OccupancyMap> publish(const OccupancyMap& live);
  // The writer's thread, after handing the snapshot on: brings the free buffer furthest behind
  // up to date, so that every buffer follows the map closely (the map's growth is then created
  // in each buffer a period or so after it happened, never all at once when a reader happens to
  // hold the freshest buffer), and a buffer held back does not keep the log from shrinking.
  void catchUp(const OccupancyMap& live);

  // Any thread.
  MapSnapshotStats stats() const;

 private:
  struct Buffer {
    std::shared_ptr<OccupancyMap> map;
    std::size_t synced = 0;  // log position it is up to date with
    bool valid = true;       // false: needs a deep copy
  };

  bool isFree(Buffer& b) const;
  void bringUpToDate(Buffer& b, const OccupancyMap& live);
  void compact();

  MapSnapshotParams params_;
  std::vector<Buffer> buffers_;
  CellChangeLog log_;
  std::vector<std::uint64_t> codes_;  // scratch: one buffer's codes, sorted, each once
  std::vector<float> values_;         // scratch: their values in the live map
  OccupancyMap* live_ = nullptr;

  std::atomic<std::uint64_t> published_{0};
  std::atomic<std::uint64_t> cells_copied_{0};
  std::atomic<std::uint64_t> nodes_created_{0};
  std::atomic<std::uint64_t> copies_no_buffer_{0};
  std::atomic<std::uint64_t> full_resyncs_{0};
  std::atomic<std::uint64_t> log_overflows_{0};
  std::atomic<std::uint64_t> catch_ups_{0};
};

}  // namespace topex
