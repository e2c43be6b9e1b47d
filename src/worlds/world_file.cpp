// World files to ground-truth VoxelWorlds: frame mapping, grid bounds, voxelization, start.

#include "topex/worlds/world_file.hpp"

#include "world_sources.hpp"

#include <algorithm>
#include <cmath>
#include <cstdint>
#include <limits>
#include <queue>
#include <sstream>
#include <utility>

namespace topex {

using worlds_detail::fail;
using worlds_detail::FileGeometry;

namespace {

constexpr double kMinStartClearance = 0.5;   // m, a given start must have this much room
constexpr double kAutoStartClearance = 1.0;  // m, what an automatic start looks for
constexpr double kMapFreeFraction = 0.5;  // of a cell's volume known free, for it to be free

// File frame to world frame: scale first, then the right-handed rotation that takes the file's
// up axis to +z ('y': a +90° roll about x; 'x': a -90° pitch about y).
Eigen::Matrix3d upRotation(const WorldFileSpec& spec) {
  Eigen::Matrix3d r;
  switch (spec.up_axis) {
    case 'z': r.setIdentity(); break;
    case 'y': r << 1, 0, 0, 0, 0, -1, 0, 1, 0; break;
    case 'x': r << 0, 0, -1, 0, 1, 0, 1, 0, 0; break;
    default: fail(spec.source, std::string("up_axis must be x, y or z, not '") + spec.up_axis + "'");
  }
  return r;
}

void checkSpec(const WorldFileSpec& spec) {
  upRotation(spec);
  if (!(spec.scale > 0.0) || !std::isfinite(spec.scale)) fail(spec.source, "scale must be > 0");
  if (!(spec.resolution > 0.0) || !std::isfinite(spec.resolution)) {
    fail(spec.source, "resolution must be > 0");
  }
  if (!(spec.wall_thickness > 0.0) || !std::isfinite(spec.wall_thickness)) {
    fail(spec.source, "wall_thickness must be > 0");
  }
  if (spec.bounds && !(spec.bounds->min().array() < spec.bounds->max().array()).all()) {
    fail(spec.source, "bounds: min must be below max on every axis");
  }
}

std::string format(const Eigen::Vector3d& p) {
  std::ostringstream s;
  s.precision(3);
  s << std::fixed << '(' << p.x() << ", " << p.y() << ", " << p.z() << ')';
  return s.str();
}

WorldFileStats statsOf(const WorldFileSpec& spec, const FileGeometry& geo) {
  WorldFileStats stats;
  stats.triangles = geo.triangles.size() / 3;
  stats.dropped_triangles = geo.dropped_triangles;
  stats.points = geo.is_map ? geo.leaves.size() : geo.points.size();
  for (const Eigen::Vector3d& v : geo.triangles) stats.source_bounds.extend(v);
  for (const Eigen::Vector3d& v : geo.points) stats.source_bounds.extend(v);
  for (const worlds_detail::MapLeaf& leaf : geo.leaves) {
    const Eigen::Vector3d half = Eigen::Vector3d::Constant(leaf.size / 2);
    stats.source_bounds.extend(leaf.center - half);
    stats.source_bounds.extend(leaf.center + half);
  }
  const Eigen::Matrix3d r = upRotation(spec);
  for (int corner = 0; corner < 8; ++corner) {
    const auto c = static_cast<Eigen::AlignedBox3d::CornerType>(corner);
    stats.world_bounds.extend(r * (spec.scale * stats.source_bounds.corner(c)));
  }
  return stats;
}

// A grid over `box`, every cell free (or solid), its boundary layer solid.
// The cell count is checked in double before any conversion to int, so a file whose extent
// overflows an int (or is not finite) is an error, not undefined behaviour.
VoxelWorld makeGrid(const WorldFileSpec& spec, const Eigen::AlignedBox3d& box, bool solid) {
  if (!box.min().allFinite() || !box.max().allFinite()) {
    fail(spec.source, "the geometry's extent is not finite");
  }
  Eigen::Vector3d dims_d;
  for (int a = 0; a < 3; ++a) {
    dims_d[a] = std::max(3.0, std::ceil(box.sizes()[a] / spec.resolution - 1e-9));
  }
  const double cells = dims_d.prod();
  if (!(cells <= static_cast<double>(spec.max_cells))) {
    std::ostringstream s;
    s << "grid of " << dims_d.x() << " x " << dims_d.y() << " x " << dims_d.z() << " cells ("
      << cells / 1e6 << " M, the limit is " << static_cast<double>(spec.max_cells) / 1e6
      << " M) is too large: give bounds or a coarser resolution";
    fail(spec.source, s.str());
  }
  return VoxelWorld(box.min(), dims_d.cast<int>(), spec.resolution, solid);
}

// The boundary layer counts as solid, so tunnels cut open by the bounds are closed.
void closeBoundary(VoxelWorld& world) {
  const Eigen::Vector3i d = world.dims();
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x) {
        if (x == 0 || y == 0 || z == 0 || x == d.x() - 1 || y == d.y() - 1 || z == d.z() - 1) {
          world.setSolidCell({x, y, z});
        }
      }
}

VoxelWorld voxelizeSurfaces(const WorldFileSpec& spec, const FileGeometry& geo) {
  const Eigen::Matrix3d r = upRotation(spec);
  std::vector<Eigen::Vector3d> tris(geo.triangles.size()), points(geo.points.size());
  Eigen::AlignedBox3d box;
  for (size_t i = 0; i < tris.size(); ++i) box.extend(tris[i] = r * (spec.scale * geo.triangles[i]));
  for (size_t i = 0; i < points.size(); ++i) box.extend(points[i] = r * (spec.scale * geo.points[i]));
  const double radius = spec.wall_thickness / 2;
  if (spec.bounds) {
    box = *spec.bounds;
  } else {  // a margin of free cells outside the thickened surface, then the boundary layer
    const double margin = radius + 2 * spec.resolution;
    box = Eigen::AlignedBox3d(box.min().array() - margin, box.max().array() + margin);
  }
  VoxelWorld world = makeGrid(spec, box, false);
  for (size_t i = 0; i + 2 < tris.size(); i += 3) {
    worlds_detail::stampTriangle(world, tris[i], tris[i + 1], tris[i + 2], radius);
  }
  for (const Eigen::Vector3d& p : points) worlds_detail::stampPoint(world, p, radius);
  closeBoundary(world);
  return world;
}

// OctoMap leaves resampled to our resolution: a cell is free when known-free leaves cover at
// least half its volume and no occupied leaf's centre lies in it; otherwise (occupied or
// mostly unknown) it is solid — unknown space beyond walls is not free space.
VoxelWorld rasterizeMap(const WorldFileSpec& spec, const FileGeometry& geo) {
  const Eigen::Matrix3d r = upRotation(spec);
  struct Box {
    Eigen::Vector3d lo, hi, center;
    bool occupied;
  };
  std::vector<Box> boxes;
  boxes.reserve(geo.leaves.size());
  Eigen::AlignedBox3d extent;
  for (const worlds_detail::MapLeaf& leaf : geo.leaves) {
    const Eigen::Vector3d c = r * (spec.scale * leaf.center);
    const double h = spec.scale * leaf.size / 2;
    boxes.push_back({c.array() - h, c.array() + h, c, leaf.occupied});
    extent.extend(boxes.back().lo);
    extent.extend(boxes.back().hi);
  }
  const Eigen::AlignedBox3d box =
      spec.bounds ? *spec.bounds
                  : Eigen::AlignedBox3d(extent.min().array() - spec.resolution,
                                        extent.max().array() + spec.resolution);
  VoxelWorld world = makeGrid(spec, box, true);
  const Eigen::AlignedBox3d grid = world.bounds();
  std::vector<float> free_volume(world.cellCount(), 0.0f);
  std::vector<uint8_t> occupied(world.cellCount(), 0);
  const double res = spec.resolution;
  for (const Box& b : boxes) {
    if (b.occupied && grid.contains(b.center)) {
      const Eigen::Vector3i cell = world.cellOf(b.center);
      if (world.inBounds(cell)) occupied[world.index(cell)] = 1;
    }
    // Leaves outside given bounds are skipped before their corners meet an int conversion.
    if (!grid.intersects(Eigen::AlignedBox3d(b.lo, b.hi))) continue;
    const Eigen::Vector3i lo = world.cellOf(b.lo.cwiseMax(grid.min())).cwiseMax(0);
    const Eigen::Vector3i hi = world.cellOf(b.hi.cwiseMin(grid.max()))
                                   .cwiseMin(world.dims() - Eigen::Vector3i::Ones());
    for (int z = lo.z(); z <= hi.z(); ++z)
      for (int y = lo.y(); y <= hi.y(); ++y)
        for (int x = lo.x(); x <= hi.x(); ++x) {
          const Eigen::Vector3i cell(x, y, z);
          const Eigen::Vector3d cmin = world.origin() + cell.cast<double>() * res;
          const Eigen::Vector3d overlap =
              (b.hi.cwiseMin(cmin + Eigen::Vector3d::Constant(res)) - b.lo.cwiseMax(cmin))
                  .cwiseMax(0.0);
          const double volume = overlap.prod();
          if (volume <= 0.0) continue;
          const size_t idx = world.index(cell);
          if (!b.occupied) {
            free_volume[idx] += static_cast<float>(volume);
          } else {  // a pruned occupied block larger than a cell fills the cells it centres
            const Eigen::Vector3d center = world.centerOf(cell);
            if ((center.array() >= b.lo.array()).all() && (center.array() < b.hi.array()).all()) {
              occupied[idx] = 1;
            }
          }
        }
  }
  const float enough = static_cast<float>(kMapFreeFraction * world.cellVolume());
  for (size_t i = 0; i < world.cellCount(); ++i) {
    if (occupied[i] == 0 && free_volume[i] >= enough) world.setSolidIndex(i, false);
  }
  closeBoundary(world);
  return world;
}

// Distance from p to the nearest solid cell (out of bounds counts as solid), capped at `cap`.
// The space outside the grid is one solid block, so only cells inside are visited: a grid
// smaller than the search cube (fine cells, a small world) costs its own size, not the cube's.
double clearanceAt(const VoxelWorld& world, const Eigen::Vector3d& p, double cap) {
  const Eigen::AlignedBox3d grid = world.bounds();
  if (!grid.contains(p)) return 0.0;
  const Eigen::Vector3d to_edge = (p - grid.min()).cwiseMin(grid.max() - p);
  double best_sq = std::min(cap, to_edge.minCoeff());
  best_sq *= best_sq;
  const Eigen::Vector3i lo = world.cellOf(p.array() - cap).cwiseMax(0);
  const Eigen::Vector3i hi =
      world.cellOf(p.array() + cap).cwiseMin(world.dims() - Eigen::Vector3i::Ones());
  const double h = world.resolution() / 2;
  for (int z = lo.z(); z <= hi.z(); ++z)
    for (int y = lo.y(); y <= hi.y(); ++y)
      for (int x = lo.x(); x <= hi.x(); ++x) {
        const Eigen::Vector3i cell(x, y, z);
        if (!world.isSolidCell(cell)) continue;
        const Eigen::Vector3d d =
            ((world.centerOf(cell) - p).cwiseAbs().array() - h).max(0.0).matrix();
        best_sq = std::min(best_sq, d.squaredNorm());
      }
  return std::sqrt(best_sq);
}

// The automatic start. 6-connected free components are labelled; the largest one that does not
// touch the grid's edge wins (for a closed mesh the free space outside it, round the margin, is
// one big component touching the edge — rock, not tunnel), or the largest of all when every
// component touches it. Its free-space centroid may lie in rock (a U-shaped network), so the
// start is the component cell nearest the centroid whose clearance reaches 1 m, or the cell of
// largest clearance among the 4096 nearest. Everything is in index order, so it is
// deterministic.
Eigen::Vector3d chooseStart(const VoxelWorld& world, const std::string& source) {
  // Two-pass labelling with union-find: sequential passes, where a flood fill's scattered
  // reads would be memory-bound on a 100 M-cell mine.
  const size_t n = world.cellCount();
  const Eigen::Vector3i d = world.dims();
  const size_t sx = 1, sy = static_cast<size_t>(d.x()), sz = sy * static_cast<size_t>(d.y());
  std::vector<uint32_t> label(n, 0);
  std::vector<uint32_t> parent(1, 0);
  auto find = [&parent](uint32_t a) {
    while (parent[a] != a) a = parent[a] = parent[parent[a]];
    return a;
  };
  size_t i = 0;
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x, ++i) {
        if (world.isSolidIndex(i)) continue;
        uint32_t roots[3];
        int count = 0;
        if (x > 0 && label[i - sx] != 0) roots[count++] = find(label[i - sx]);
        if (y > 0 && label[i - sy] != 0) roots[count++] = find(label[i - sy]);
        if (z > 0 && label[i - sz] != 0) roots[count++] = find(label[i - sz]);
        if (count == 0) {
          label[i] = static_cast<uint32_t>(parent.size());
          parent.push_back(label[i]);
          continue;
        }
        const uint32_t root = *std::min_element(roots, roots + count);
        for (int k = 0; k < count; ++k) parent[roots[k]] = root;
        label[i] = root;
      }
  struct Component {
    size_t cells = 0;
    bool touches_edge = false;
    Eigen::Vector3d sum = Eigen::Vector3d::Zero();
  };
  std::vector<Component> comps(parent.size());
  i = 0;
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x, ++i) {
        if (label[i] == 0) continue;
        label[i] = find(label[i]);
        Component& comp = comps[label[i]];
        ++comp.cells;
        comp.sum += world.centerOf({x, y, z});
        if (x <= 1 || y <= 1 || z <= 1 || x >= d.x() - 2 || y >= d.y() - 2 || z >= d.z() - 2) {
          comp.touches_edge = true;
        }
      }
  if (comps.size() == 1) fail(source, "the world has no free cell to start in");
  uint32_t best = 0;
  for (int pass = 0; pass < 2 && best == 0; ++pass) {
    for (uint32_t id = 1; id < comps.size(); ++id) {
      if (comps[id].cells == 0 || (pass == 0 && comps[id].touches_edge)) continue;
      if (best == 0 || comps[id].cells > comps[best].cells) best = id;
    }
  }
  const Eigen::Vector3d centroid = comps[best].sum / static_cast<double>(comps[best].cells);
  constexpr size_t kNearest = 4096;
  std::priority_queue<std::pair<double, size_t>> nearest;  // max-heap on distance²
  i = 0;
  for (int z = 0; z < d.z(); ++z)
    for (int y = 0; y < d.y(); ++y)
      for (int x = 0; x < d.x(); ++x, ++i) {
        if (label[i] != best) continue;
        const double dist_sq = (world.centerOf({x, y, z}) - centroid).squaredNorm();
        if (nearest.size() < kNearest) {
          nearest.emplace(dist_sq, i);
        } else if (std::make_pair(dist_sq, i) < nearest.top()) {
          nearest.pop();
          nearest.emplace(dist_sq, i);
        }
      }
  std::vector<std::pair<double, size_t>> order;
  while (!nearest.empty()) {
    order.push_back(nearest.top());
    nearest.pop();
  }
  std::reverse(order.begin(), order.end());
  Eigen::Vector3d pick = world.centerOf(world.cellAt(order.front().second));
  double pick_clearance = -1.0;
  for (const auto& [dist_sq, cell] : order) {
    const Eigen::Vector3d p = world.centerOf(world.cellAt(cell));
    const double clearance = clearanceAt(world, p, kAutoStartClearance);
    if (clearance > pick_clearance) {
      pick = p;
      pick_clearance = clearance;
    }
    if (clearance >= kAutoStartClearance) break;
  }
  if (pick_clearance < kMinStartClearance) {
    fail(source, "no free cell with " + std::to_string(kMinStartClearance).substr(0, 3) +
                     " m clearance near the free space's centroid " + format(centroid) +
                     "; give a start");
  }
  return pick;
}

void checkStart(const VoxelWorld& world, const WorldFileSpec& spec, const Eigen::Vector3d& start) {
  if (!start.allFinite() || !world.bounds().contains(start) || !world.inBounds(world.cellOf(start))) {
    fail(spec.source, "start " + format(start) + " is outside the world's bounds");
  }
  if (world.isSolid(start)) fail(spec.source, "start " + format(start) + " is inside solid");
  const double clearance = clearanceAt(world, start, kMinStartClearance);
  if (clearance < kMinStartClearance) {
    std::ostringstream s;
    s.precision(2);
    s << std::fixed << "start " << format(start) << " has only " << clearance
      << " m clearance (needs " << kMinStartClearance << " m)";
    fail(spec.source, s.str());
  }
}

}  // namespace

WorldFileStats inspectWorldFile(const WorldFileSpec& spec) {
  checkSpec(spec);
  return statsOf(spec, worlds_detail::readGeometry(spec));
}

GeneratedWorld loadWorldFile(const WorldFileSpec& spec, WorldFileStats* stats) {
  checkSpec(spec);
  const FileGeometry geo = worlds_detail::readGeometry(spec);
  if (stats != nullptr) *stats = statsOf(spec, geo);
  GeneratedWorld out;
  out.name = spec.name;
  out.world = geo.is_map ? rasterizeMap(spec, geo) : voxelizeSurfaces(spec, geo);
  if (spec.start) {
    checkStart(out.world, spec, *spec.start);
    out.start = *spec.start;
    out.start_yaw = spec.start_yaw;
  } else {
    out.start = chooseStart(out.world, spec.source);
    out.start_yaw = spec.start_yaw;
    out.name += " (start chosen automatically at " + format(out.start) + ")";
  }
  return out;
}

}  // namespace topex
