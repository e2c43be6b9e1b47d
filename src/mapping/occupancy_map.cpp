#include "topex/mapping/occupancy_map.hpp"

#include "topex/mapping/cell_change_log.hpp"

#include <cassert>
#include <fstream>

#include <octomap/OcTree.h>

#include <algorithm>
#include <bit>
#include <cmath>
#include <cstdint>
#include <cstring>
#include <limits>
#include <sstream>
#include <vector>

namespace topex {
namespace {

constexpr int kTreeDepth = 16;
constexpr int kKeyOffset = 1 << (kTreeDepth - 1);  // OctoMap's tree_max_val

std::uint64_t compactBits(std::uint64_t v) {
  v &= 0x1249249249249249ULL;
  v = (v ^ (v >> 2)) & 0x10C30C30C30C30C3ULL;
  v = (v ^ (v >> 4)) & 0x100F00F00F00F00FULL;
  v = (v ^ (v >> 8)) & 0x001F0000FF0000FFULL;
  v = (v ^ (v >> 16)) & 0x001F00000000FFFFULL;
  v = (v ^ (v >> 32)) & 0x000000000000FFFFULL;
  return v;
}

std::uint64_t spread3(std::uint64_t v) {
  v &= 0xFFFF;
  v = (v | (v << 32)) & 0x001F00000000FFFFULL;
  v = (v | (v << 16)) & 0x001F0000FF0000FFULL;
  v = (v | (v << 8)) & 0x100F00F00F00F00FULL;
  v = (v | (v << 4)) & 0x10C30C30C30C30C3ULL;
  v = (v | (v << 2)) & 0x1249249249249249ULL;
  return v;
}

// Morton codes interleave key bits x, y, z from bit 0 up, so their 3-bit groups, most
// significant first, are OctoMap's child indices from the root down.
octomap::OcTreeKey fromMorton(std::uint64_t m) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(compactBits(m)),
                            static_cast<octomap::key_type>(compactBits(m >> 1)),
                            static_cast<octomap::key_type>(compactBits(m >> 2)));
}

constexpr std::uint64_t kMortonMask = (std::uint64_t{1} << (3 * kTreeDepth)) - 1;
constexpr std::uint64_t kHitFlag = std::uint64_t{1} << (3 * kTreeDepth);

std::uint64_t packKey(const octomap::OcTreeKey& k) {
  return std::uint64_t{k[0]} | (std::uint64_t{k[1]} << 16) | (std::uint64_t{k[2]} << 32);
}

octomap::OcTreeKey unpackKey(std::uint64_t p) {
  return octomap::OcTreeKey(static_cast<octomap::key_type>(p & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 16) & 0xFFFF),
                            static_cast<octomap::key_type>((p >> 32) & 0xFFFF));
}

octomap::point3d toPoint(const Eigen::Vector3d& v) {
  return {static_cast<float>(v.x()), static_cast<float>(v.y()), static_cast<float>(v.z())};
}

// What applyUpdates reports besides the tree: the cells it changed and the nodes it made.
struct UpdateTrack {
  CellChangeLog* log;     // nullptr: not recording
  std::uint64_t created;  // nodes created or expanded into (OctoMap allocates each)
};

// Applies the sorted (Morton order) updates in [first, last) below `node` in one descent, then
// refreshes inner occupancy (max of children) and prunes on the way back up — the inner-node
// work OctoMap's lazy_eval skips, done only for the touched subtrees instead of the whole tree.
void applyUpdates(octomap::OcTree& tree, octomap::OcTreeNode* node, bool created, int depth,
                  const std::uint64_t* first, const std::uint64_t* last, float hit, float miss,
                  UpdateTrack& track) {
  if (depth == kTreeDepth) {
    const float before = node->getLogOdds();
    tree.updateNodeLogOdds(node, (*first & kHitFlag) ? hit : miss);
    if (track.log != nullptr && (created || node->getLogOdds() != before)) {
      track.log->add(*first & kMortonMask);
    }
    return;
  }
  if (!created && !tree.nodeHasChildren(node)) {  // pruned leaf
    // Already clamped the way every update pushes it: nothing would change (OctoMap's early
    // abort in updateNode), and expanding then re-pruning would only churn memory.
    const float v = node->getLogOdds();
    const bool all_hits = std::all_of(first, last, [](std::uint64_t u) { return u & kHitFlag; });
    const bool all_misses =
        std::none_of(first, last, [](std::uint64_t u) { return u & kHitFlag; });
    if ((all_hits && v >= tree.getClampingThresMaxLog()) ||
        (all_misses && v <= tree.getClampingThresMinLog())) {
      return;
    }
    tree.expandNode(node);
    track.created += 8;
  }
  const int shift = 3 * (kTreeDepth - 1 - depth);
  const std::uint64_t* it = first;
  while (it != last) {
    const unsigned child = static_cast<unsigned>(((*it & kMortonMask) >> shift) & 7);
    const std::uint64_t* end = it;
    while (end != last && (((*end & kMortonMask) >> shift) & 7) == child) ++end;
    bool child_created = false;
    if (!tree.nodeChildExists(node, child)) {
      tree.createNodeChild(node, child);
      child_created = true;
      ++track.created;
    }
    applyUpdates(tree, tree.getNodeChild(node, child), child_created, depth + 1, it, end, hit,
                 miss, track);
    it = end;
  }
  if (!tree.pruneNode(node)) node->updateOccupancyChildren();
}

// The same descent as applyUpdates, setting each cell of the sorted codes [first, last) to its
// value in `values` instead of updating it: the cells end as they are in the map the values
// came from, and the pruning on the way up ends the nodes as they are there too.
void setCells(octomap::OcTree& tree, octomap::OcTreeNode* node, bool created, int depth,
              const std::uint64_t* first, const std::uint64_t* last, const float* values,
              std::uint64_t& nodes) {
  if (depth == kTreeDepth) {
    node->setLogOdds(*values);
    return;
  }
  if (!created && !tree.nodeHasChildren(node)) {  // pruned leaf
    const float v = node->getLogOdds();
    if (std::all_of(values, values + (last - first), [v](float x) { return x == v; })) return;
    tree.expandNode(node);
    nodes += 8;
  }
  const int shift = 3 * (kTreeDepth - 1 - depth);
  const std::uint64_t* it = first;
  while (it != last) {
    const unsigned child = static_cast<unsigned>((*it >> shift) & 7);
    const std::uint64_t* end = it;
    while (end != last && ((*end >> shift) & 7) == child) ++end;
    bool child_created = false;
    if (!tree.nodeChildExists(node, child)) {
      tree.createNodeChild(node, child);
      child_created = true;
      ++nodes;
    }
    setCells(tree, tree.getNodeChild(node, child), child_created, depth + 1, it, end,
             values + (it - first), nodes);
    it = end;
  }
  if (!tree.pruneNode(node)) node->updateOccupancyChildren();
}

std::uint64_t toMorton(const octomap::OcTreeKey& k) {
  return spread3(k[0]) | (spread3(k[1]) << 1) | (spread3(k[2]) << 2);
}

// OctoMap's computeRayKeys with the same arithmetic (so both free the same cells), calling
// visit(key) for every cell from origin's up to but excluding end's instead of filling a KeyRay.
template <class Visit>
void forRayKeys(const octomap::OcTree& tree, const octomap::point3d& origin,
                const octomap::point3d& end, Visit&& visit) {
  octomap::OcTreeKey key_origin, key_end;
  if (!tree.coordToKeyChecked(origin, key_origin) || !tree.coordToKeyChecked(end, key_end)) {
    return;
  }
  if (key_origin == key_end) return;
  visit(key_origin);
  octomap::point3d direction = end - origin;
  const float length = static_cast<float>(direction.norm());
  direction /= length;
  const double res = tree.getResolution();
  int step[3];
  double t_max[3], t_delta[3];
  octomap::OcTreeKey key = key_origin;
  for (unsigned i = 0; i < 3; ++i) {
    step[i] = direction(i) > 0.0 ? 1 : (direction(i) < 0.0 ? -1 : 0);
    if (step[i] != 0) {
      double border = tree.keyToCoord(key[i]);
      border += static_cast<float>(step[i] * res * 0.5);
      t_max[i] = (border - origin(i)) / direction(i);
      t_delta[i] = res / std::fabs(direction(i));
    } else {
      t_max[i] = std::numeric_limits<double>::max();
      t_delta[i] = std::numeric_limits<double>::max();
    }
  }
  // The loop of computeRayKeys with the key and t_max held in registers rather than indexed
  // arrays; the same comparisons and additions in the same order, so the same cells.
  octomap::key_type kx = key[0], ky = key[1], kz = key[2];
  const octomap::key_type ex = key_end[0], ey = key_end[1], ez = key_end[2];
  const octomap::key_type sx = static_cast<octomap::key_type>(step[0]),
                          sy = static_cast<octomap::key_type>(step[1]),
                          sz = static_cast<octomap::key_type>(step[2]);
  double tx = t_max[0], ty = t_max[1], tz = t_max[2];
  const double dx = t_delta[0], dy = t_delta[1], dz = t_delta[2];
  const double len = length;
  while (true) {
    if (tx < ty && tx < tz) {
      kx = static_cast<octomap::key_type>(kx + sx);
      tx += dx;
    } else if (!(tx < ty) && ty < tz) {
      ky = static_cast<octomap::key_type>(ky + sy);
      ty += dy;
    } else {
      kz = static_cast<octomap::key_type>(kz + sz);
      tz += dz;
    }
    if (kx == ex && ky == ey && kz == ez) return;
    if (std::min(std::min(tx, ty), tz) > len) return;
    visit(octomap::OcTreeKey(kx, ky, kz));
  }
}

// Voxel traversal (Amanatides & Woo) from a along unit dir for `length` metres. visit(key, t)
// gets each cell with the distance t at which the ray enters it and returns false to stop.
// Returns false when a visit stopped it or the ray left the key space.
template <class Visit>
bool traverse(const octomap::OcTree& tree, const Eigen::Vector3d& a, const Eigen::Vector3d& dir,
              double length, Visit&& visit) {
  const double res = tree.getResolution();
  octomap::OcTreeKey key;
  if (!tree.coordToKeyChecked(a.x(), a.y(), a.z(), key)) return false;
  int step[3];
  double t_max[3], t_delta[3];
  for (int i = 0; i < 3; ++i) {
    const double cell_lo = (static_cast<int>(key[i]) - kKeyOffset) * res;
    if (dir[i] > 0.0) {
      step[i] = 1;
      t_max[i] = (cell_lo + res - a[i]) / dir[i];
      t_delta[i] = res / dir[i];
    } else if (dir[i] < 0.0) {
      step[i] = -1;
      t_max[i] = (cell_lo - a[i]) / dir[i];
      t_delta[i] = -res / dir[i];
    } else {
      step[i] = 0;
      t_max[i] = std::numeric_limits<double>::infinity();
      t_delta[i] = std::numeric_limits<double>::infinity();
    }
    t_max[i] = std::max(t_max[i], 0.0);
  }
  double t = 0.0;
  while (true) {
    if (!visit(key, t)) return false;
    const int ax = (t_max[0] < t_max[1]) ? (t_max[0] < t_max[2] ? 0 : 2)
                                         : (t_max[1] < t_max[2] ? 1 : 2);
    t = t_max[ax];
    if (t > length) return true;
    const int next = static_cast<int>(key[ax]) + step[ax];
    if (next < 0 || next >= 2 * kKeyOffset) return false;
    key[ax] = static_cast<octomap::key_type>(next);
    t_max[ax] += t_delta[ax];
  }
}

struct SphereQuery {
  const octomap::OcTree* tree;
  double c[3];      // centre in key units (cell i spans [i, i+1))
  double r2;        // squared radius in key units
  float thres;
  bool unknown_is_free;
  unsigned kmin[3], kmax[3];  // keys of the sphere's bounding box

  bool touches(const unsigned base[3], unsigned size) const {
    for (int i = 0; i < 3; ++i) {
      if (base[i] > kmax[i] || base[i] + size <= kmin[i]) return false;
    }
    double d2 = 0.0;
    for (int i = 0; i < 3; ++i) {
      const double lo = base[i], hi = static_cast<double>(base[i]) + size;
      const double d = c[i] < lo ? lo - c[i] : (c[i] > hi ? c[i] - hi : 0.0);
      d2 += d * d;
    }
    return d2 <= r2;
  }

  // Inner nodes hold the max occupancy of their children (kept so by insertScan), so a subtree
  // whose node is below the threshold holds no occupied cell.
  bool clear(const octomap::OcTreeNode* node, int depth, const unsigned base[3]) const {
    if (!tree->nodeHasChildren(node)) return node->getLogOdds() < thres;
    if (unknown_is_free && node->getLogOdds() < thres) return true;
    const unsigned half = 1u << (kTreeDepth - 1 - depth);
    for (unsigned i = 0; i < 8; ++i) {
      const unsigned child_base[3] = {base[0] + ((i & 1) ? half : 0),
                                      base[1] + ((i & 2) ? half : 0),
                                      base[2] + ((i & 4) ? half : 0)};
      if (!touches(child_base, half)) continue;
      if (!tree->nodeChildExists(node, i)) {
        if (!unknown_is_free) return false;
        continue;
      }
      if (!clear(tree->getNodeChild(node, i), depth + 1, child_base)) return false;
    }
    return true;
  }
};

std::unique_ptr<octomap::OcTree> makeTree(const MapParams& params) {
  auto tree = std::make_unique<octomap::OcTree>(params.resolution);
  tree->setProbHit(params.prob_hit);
  tree->setProbMiss(params.prob_miss);
  tree->setClampingThresMin(params.clamp_min);
  tree->setClampingThresMax(params.clamp_max);
  tree->setOccupancyThres(params.occupancy_threshold);
  return tree;
}

// The length of the node written at `pos` (its log-odds, its child bits, then its children),
// or 0 when the bytes do not hold one: OctoMap's readData trusts its input and would read past
// the end (or recurse without bound) on anything else.
std::size_t validNodeBytes(std::string_view bytes, std::size_t pos, int depth) {
  constexpr std::size_t kNode = sizeof(float) + 1;
  if (depth > kTreeDepth || bytes.size() - pos < kNode) return 0;
  float value = 0.0f;
  std::memcpy(&value, bytes.data() + pos, sizeof value);
  if (!std::isfinite(value)) return 0;
  const auto children = static_cast<unsigned char>(bytes[pos + sizeof(float)]);
  if (children != 0 && depth == kTreeDepth) return 0;
  std::size_t length = kNode;
  for (int i = 0; i < 8; ++i) {
    if ((children & (1u << i)) == 0) continue;
    const std::size_t child = validNodeBytes(bytes, pos + length, depth + 1);
    if (child == 0) return 0;
    length += child;
  }
  return length;
}

}  // namespace

OccupancyMap::OccupancyMap(const MapParams& params) : params_(params), tree_(makeTree(params)) {}

// Free, hit and end bits of one scan's cells in 64³-key blocks aligned to octree nodes, each
// block in Morton order: walking the blocks in Morton order and their set bits in order yields
// the updates already sorted for applyUpdates, and every cell only once (a hit overrides misses
// of the same scan, as in OctoMap's computeUpdate). The end bits mark the cells whose ray has
// been cast, so that a scan's many points in one cell cast one ray (computeDiscreteUpdate)
// without sorting the points.
struct OccupancyMap::ScanScratch {
  static constexpr int kBlockBits = 6;
  static constexpr int kBlockSide = 1 << kBlockBits;
  static constexpr std::size_t kBlockWords = (std::size_t{1} << (3 * kBlockBits)) / 64;
  enum Kind : std::size_t { kFree = 0, kHit = 1, kEnd = 2 };  // word arrays of a block, in order

  explicit ScanScratch(int range_keys) {
    grid = ((2 * range_keys) >> kBlockBits) + 2;
    table.assign(static_cast<std::size_t>(grid * grid * grid), -1);
    for (int v = 0; v < kBlockSide; ++v) spread[v] = spread3(static_cast<std::uint64_t>(v));
  }

  void begin(const octomap::OcTreeKey& origin, int range_keys) {
    for (int b : used) {
      std::fill_n(bits.begin() + static_cast<std::ptrdiff_t>(blocks[b].offset), 3 * kBlockWords,
                  0);
      table[blocks[b].table_index] = -1;
    }
    used.clear();
    last[0] = last[1] = last[2] = -1;
    for (int i = 0; i < 3; ++i) lo[i] = (static_cast<int>(origin[i]) - range_keys) >> kBlockBits;
  }

  // The word of key k in the block's `kind` array and its bit, or nullptr outside the grid.
  std::uint64_t* bit(const octomap::OcTreeKey& k, Kind kind, std::uint64_t& mask) {
    const int bx = (k[0] >> kBlockBits) - lo[0], by = (k[1] >> kBlockBits) - lo[1],
              bz = (k[2] >> kBlockBits) - lo[2];
    if (bx != last[0] || by != last[1] || bz != last[2]) {
      if (!findBlock(k, bx, by, bz)) return nullptr;
    }
    const constexpr unsigned m = kBlockSide - 1;
    const std::uint64_t local =
        spread[k[0] & m] | (spread[k[1] & m] << 1) | (spread[k[2] & m] << 2);
    mask = std::uint64_t{1} << (local & 63);
    return bits.data() + last_offset + kind * kBlockWords + (local >> 6);
  }

  // Points `last` at the block of k (allocating it on first touch); false outside the grid.
  [[gnu::noinline]] bool findBlock(const octomap::OcTreeKey& k, int bx, int by, int bz) {
    if (bx < 0 || by < 0 || bz < 0 || bx >= grid || by >= grid || bz >= grid) return false;
    const std::size_t ti = static_cast<std::size_t>((bx * grid + by) * grid + bz);
    if (table[ti] < 0) {
      const int b = static_cast<int>(used.size());
      if (static_cast<std::size_t>(b) == blocks.size()) {
        blocks.push_back({bits.size(), 0, 0});
        bits.resize(bits.size() + 3 * kBlockWords, 0);
      }
      blocks[static_cast<std::size_t>(b)].table_index = ti;
      blocks[static_cast<std::size_t>(b)].morton =
          spread3(static_cast<std::uint64_t>(k[0] >> kBlockBits)) |
          (spread3(static_cast<std::uint64_t>(k[1] >> kBlockBits)) << 1) |
          (spread3(static_cast<std::uint64_t>(k[2] >> kBlockBits)) << 2);
      used.push_back(b);
      table[ti] = b;
    }
    last[0] = bx;
    last[1] = by;
    last[2] = bz;
    last_offset = blocks[static_cast<std::size_t>(table[ti])].offset;
    return true;
  }

  // Morton codes of all set free or hit cells, ascending, with kHitFlag on hits.
  void collect() {
    updates.clear();
    std::sort(used.begin(), used.end(), [&](int a, int b) {
      return blocks[static_cast<std::size_t>(a)].morton < blocks[static_cast<std::size_t>(b)].morton;
    });
    for (int b : used) {
      const Block& blk = blocks[static_cast<std::size_t>(b)];
      const std::uint64_t base = blk.morton << (3 * kBlockBits);
      const std::uint64_t* free_words = bits.data() + blk.offset + kFree * kBlockWords;
      const std::uint64_t* hit_words = bits.data() + blk.offset + kHit * kBlockWords;
      for (std::size_t w = 0; w < kBlockWords; ++w) {
        const std::uint64_t hits = hit_words[w];
        std::uint64_t any = free_words[w] | hits;
        while (any != 0) {
          const int i = std::countr_zero(any);
          any &= any - 1;
          const std::uint64_t code = base | (w << 6) | static_cast<std::uint64_t>(i);
          updates.push_back(((hits >> i) & 1) ? (code | kHitFlag) : code);
        }
      }
    }
  }

  struct Block {
    std::size_t offset;       // first word of its free, hit and end arrays in `bits`
    std::size_t table_index;  // slot in `table`
    std::uint64_t morton;     // Morton code of the block's coordinates (key >> kBlockBits)
  };
  int grid = 0;  // blocks per axis around the sensor
  int lo[3] = {0, 0, 0};
  int last[3] = {-1, -1, -1};    // grid coordinates of the block bit() used last
  std::size_t last_offset = 0;  // and its first word
  std::uint64_t spread[kBlockSide] = {};
  std::vector<int> table;  // grid³ slots → index into blocks, -1 when untouched
  std::vector<Block> blocks;
  std::vector<int> used;   // blocks touched by the current scan
  std::vector<std::uint64_t> bits;
  std::vector<std::uint64_t> ends;  // end cells outside the grid (packed keys)
  std::vector<std::uint64_t> updates;
};

OccupancyMap OccupancyMap::copy() const {
  OccupancyMap out(params_);
  out.tree_ = std::make_unique<octomap::OcTree>(*tree_);
  return out;
}

OccupancyMap::~OccupancyMap() = default;
OccupancyMap::OccupancyMap(OccupancyMap&&) noexcept = default;
OccupancyMap& OccupancyMap::operator=(OccupancyMap&&) noexcept = default;

void OccupancyMap::insertScan(std::span<const Eigen::Vector3d> points,
                              const Eigen::Vector3d& origin) {
  octomap::OcTree& tree = *tree_;
  const octomap::point3d o = toPoint(origin);
  octomap::OcTreeKey origin_key;
  if (!tree.coordToKeyChecked(o, origin_key)) return;
  const double range = params_.detection_range;
  const int range_keys = static_cast<int>(std::ceil(range / tree.getResolution())) + 2;
  if (!scratch_) scratch_ = std::make_unique<ScanScratch>(range_keys);
  ScanScratch& sc = *scratch_;
  sc.begin(origin_key, range_keys);

  // One ray per end cell (OctoMap's computeDiscreteUpdate), to the cell's centre; the same
  // arithmetic as OctoMap's computeUpdate, so both pick the same cells. The order in which the
  // rays are cast does not matter: they only set bits.
  std::uint64_t mask = 0;
  const auto cast = [&](const octomap::OcTreeKey& k) {
    const octomap::point3d p = tree.keyToCoord(k);
    const bool in_range = (p - o).norm() <= range;
    const octomap::point3d end =
        in_range ? p : o + (p - o).normalized() * static_cast<float>(range);
    forRayKeys(tree, o, end, [&](const octomap::OcTreeKey& rk) {
      if (std::uint64_t* w = sc.bit(rk, ScanScratch::kFree, mask)) *w |= mask;
    });
    if (in_range) {
      if (std::uint64_t* w = sc.bit(k, ScanScratch::kHit, mask)) *w |= mask;
    }
  };
  sc.ends.clear();
  for (const Eigen::Vector3d& p : points) {
    if (!p.allFinite()) continue;
    octomap::OcTreeKey k;
    if (!tree.coordToKeyChecked(toPoint(p), k)) continue;
    if (std::uint64_t* w = sc.bit(k, ScanScratch::kEnd, mask)) {
      if ((*w & mask) != 0) continue;  // this cell's ray is already cast
      *w |= mask;
      cast(k);
    } else {
      sc.ends.push_back(packKey(k));  // beyond the grid, so beyond range: few, sorted once
    }
  }
  std::sort(sc.ends.begin(), sc.ends.end());
  sc.ends.erase(std::unique(sc.ends.begin(), sc.ends.end()), sc.ends.end());
  for (std::uint64_t packed : sc.ends) cast(unpackKey(packed));
  sc.collect();
  if (sc.updates.empty()) return;

  if (tree.getRoot() == nullptr) {
    // The root is protected in OctoMap; a zero update creates it along the first key's path.
    tree.updateNode(fromMorton(sc.updates.front() & kMortonMask), 0.0f, true);
  }
  UpdateTrack track{changes_, 0};
  applyUpdates(tree, tree.getRoot(), false, 0, sc.updates.data(),
               sc.updates.data() + sc.updates.size(), tree.getProbHitLog(),
               tree.getProbMissLog(), track);
  nodes_created_ += track.created;
}

std::uint64_t OccupancyMap::copyCells(const OccupancyMap& from,
                                      std::span<const std::uint64_t> sorted_codes,
                                      std::span<float> values) {
  assert(values.size() >= sorted_codes.size());
  if (sorted_codes.empty()) return 0;
  const octomap::OcTree& src = *from.tree_;
  for (std::size_t i = 0; i < sorted_codes.size(); ++i) {
    const octomap::OcTreeNode* n = src.search(fromMorton(sorted_codes[i]));
    assert(n != nullptr && "copyCells: a code that is no cell of the source");
    values[i] = n != nullptr ? n->getLogOdds() : 0.0f;
  }
  octomap::OcTree& tree = *tree_;
  std::uint64_t nodes = 0;
  if (tree.getRoot() == nullptr) {
    // As in insertScan: the protected root comes with the first key's path.
    tree.updateNode(fromMorton(sorted_codes.front()), 0.0f, true);
    nodes += kTreeDepth + 1;
  }
  setCells(tree, tree.getRoot(), false, 0, sorted_codes.data(),
           sorted_codes.data() + sorted_codes.size(), values.data(), nodes);
  return nodes;
}

void OccupancyMap::markFree(const Eigen::Vector3d& center, double radius) {
  assert(center.allFinite() && radius >= 0.0);
  octomap::OcTree& tree = *tree_;
  const double res = tree.getResolution();
  const int n = static_cast<int>(std::ceil(radius / res));
  for (int i = -n; i <= n; ++i) {
    for (int j = -n; j <= n; ++j) {
      for (int k = -n; k <= n; ++k) {
        const Eigen::Vector3d q = center + res * Eigen::Vector3d(i, j, k);
        if ((q - center).norm() > radius) continue;
        octomap::OcTreeKey key;
        if (!tree.coordToKeyChecked(q.x(), q.y(), q.z(), key) || tree.search(key) != nullptr) continue;
        // Not lazy: parents must keep holding their children's maximum (isSphereClear uses it).
        tree.updateNode(key, false, false);
        ++nodes_created_;  // at least the leaf; its parents when the space was new too
        if (changes_ != nullptr) changes_->add(toMorton(key));
      }
    }
  }
}

CellState OccupancyMap::state(const Eigen::Vector3d& p) const {
  octomap::OcTreeKey key;
  if (!tree_->coordToKeyChecked(p.x(), p.y(), p.z(), key)) return CellState::Unknown;
  const octomap::OcTreeNode* node = tree_->search(key);
  if (node == nullptr) return CellState::Unknown;
  return tree_->isNodeOccupied(node) ? CellState::Occupied : CellState::Free;
}

RayResult OccupancyMap::castRay(const Eigen::Vector3d& origin, const Eigen::Vector3d& direction,
                                double max_range) const {
  RayResult result;
  const Eigen::Vector3d dir = direction.normalized();
  result.end = origin + max_range * dir;
  result.distance = max_range;
  const bool completed = traverse(*tree_, origin, dir, max_range,
                                  [&](const octomap::OcTreeKey& key, double t) {
    const octomap::OcTreeNode* node = tree_->search(key);
    if (node == nullptr) {
      result.outcome = RayOutcome::Unknown;
      result.end = origin + t * dir;
      result.distance = t;
      return false;
    }
    if (tree_->isNodeOccupied(node)) {
      const octomap::point3d c = tree_->keyToCoord(key);
      result.outcome = RayOutcome::Hit;
      result.end = Eigen::Vector3d(c.x(), c.y(), c.z());
      result.distance = (result.end - origin).norm();
      return false;
    }
    return true;
  });
  if (completed) result.outcome = RayOutcome::MaxRange;
  else if (result.outcome == RayOutcome::MaxRange) {  // left the key space: nothing known there
    result.outcome = RayOutcome::Unknown;
  }
  return result;
}

bool OccupancyMap::isSegmentFree(const Eigen::Vector3d& a, const Eigen::Vector3d& b,
                                 bool unknown_is_free) const {
  const Eigen::Vector3d d = b - a;
  const double length = d.norm();
  const Eigen::Vector3d dir = length > 0.0 ? Eigen::Vector3d(d / length) : Eigen::Vector3d::UnitX();
  return traverse(*tree_, a, dir, length, [&](const octomap::OcTreeKey& key, double) {
    const octomap::OcTreeNode* node = tree_->search(key);
    if (node == nullptr) return unknown_is_free;
    return !tree_->isNodeOccupied(node);
  });
}

bool OccupancyMap::isSphereClear(const Eigen::Vector3d& center, double radius,
                                 bool unknown_is_free) const {
  const octomap::OcTreeNode* root = tree_->getRoot();
  if (root == nullptr) return unknown_is_free;
  const double inv = 1.0 / tree_->getResolution();
  SphereQuery q{tree_.get(),
                {center.x() * inv + kKeyOffset, center.y() * inv + kKeyOffset,
                 center.z() * inv + kKeyOffset},
                radius * radius * inv * inv,
                tree_->getOccupancyThresLog(),
                unknown_is_free,
                {},
                {}};
  for (int i = 0; i < 3; ++i) {
    const double lo = q.c[i] - radius * inv, hi = q.c[i] + radius * inv;
    if (!(lo >= 0.0 && hi < 2.0 * kKeyOffset)) return false;  // leaves the map's key space
    q.kmin[i] = static_cast<unsigned>(lo);
    q.kmax[i] = static_cast<unsigned>(hi);
  }
  const unsigned base[3] = {0, 0, 0};
  return q.clear(root, 0, base);
}

std::optional<std::pair<Eigen::Vector3d, Eigen::Vector3d>> OccupancyMap::knownBounds() const {
  if (tree_->size() == 0) return std::nullopt;
  double x0, y0, z0, x1, y1, z1;
  tree_->getMetricMin(x0, y0, z0);
  tree_->getMetricMax(x1, y1, z1);
  return std::make_pair(Eigen::Vector3d(x0, y0, z0), Eigen::Vector3d(x1, y1, z1));
}

double OccupancyMap::resolution() const { return tree_->getResolution(); }

double OccupancyMap::freeVolume() const {
  double volume = 0.0;
  for (auto it = tree_->begin_leafs(), end = tree_->end_leafs(); it != end; ++it) {
    if (!tree_->isNodeOccupied(*it)) {
      const double s = it.getSize();
      volume += s * s * s;
    }
  }
  return volume;
}

bool OccupancyMap::writeBinary(const std::string& path) const {
  // OctoMap's own writers print progress on the console; this writes the same .bt layout (the
  // header AbstractOccupancyOcTree::readBinary expects, then the tree) without it.
  std::ofstream out(path, std::ios::binary);
  if (!out) return false;
  out << "# Octomap OcTree binary file\n"
      << "id " << tree_->getTreeType() << "\n"
      << "size " << tree_->size() << "\n"
      << "res " << tree_->getResolution() << "\n"
      << "data\n";
  tree_->writeBinaryData(out);
  return static_cast<bool>(out.flush());
}

void OccupancyMap::writeCells(std::ostream& out) const { tree_->writeData(out); }

bool OccupancyMap::readCells(std::string_view bytes) {
  std::unique_ptr<octomap::OcTree> tree = makeTree(params_);
  if (!bytes.empty()) {
    if (validNodeBytes(bytes, 0, 0) != bytes.size()) return false;
    std::istringstream in{std::string(bytes)};
    tree->readData(in);
    if (!in) return false;
  }
  tree_ = std::move(tree);
  return true;
}

const octomap::OcTree& OccupancyMap::octree() const { return *tree_; }

}  // namespace topex
