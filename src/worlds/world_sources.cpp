// Readers for world files: the thin adapters over Assimp, PCL and OctoMap.

#include "world_sources.hpp"

#include <assimp/Importer.hpp>
#include <assimp/config.h>
#include <assimp/scene.h>
#include <octomap/OcTree.h>
#include <pcl/PCLPointCloud2.h>
#include <pcl/io/pcd_io.h>

#include <algorithm>
#include <cstdint>
#include <cctype>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <fstream>
#include <memory>
#include <set>
#include <string>

namespace topex::worlds_detail {

void fail(const std::string& path, const std::string& reason) {
  throw WorldLoadError(path + ": " + reason);
}

namespace {

std::string lowerExtension(const std::string& path) {
  std::string ext = std::filesystem::path(path).extension().string();
  std::transform(ext.begin(), ext.end(), ext.begin(),
                 [](unsigned char ch) { return static_cast<char>(std::tolower(ch)); });
  return ext;
}

Eigen::Vector3d toEigen(const aiVector3D& v) { return {v.x, v.y, v.z}; }

// Walks the node hierarchy so every mesh lands in the scene's root frame with its node's
// accumulated transform; a mesh referenced by several nodes is instanced several times.
void collectNode(const std::string& path, const aiScene& scene, const aiNode& node,
                 const aiMatrix4x4& parent, const std::set<std::string>& drop,
                 std::set<std::string>& dropped_seen, FileGeometry& out) {
  const aiMatrix4x4 transform = parent * node.mTransformation;
  for (unsigned m = 0; m < node.mNumMeshes; ++m) {
    // Indices are checked here as well as by Assimp's validation: the loader's bounds must not
    // rest on a third-party step.
    if (node.mMeshes[m] >= scene.mNumMeshes || scene.mMeshes[node.mMeshes[m]] == nullptr) {
      fail(path, "node '" + std::string(node.mName.C_Str()) + "' names a mesh the file does not have");
    }
    const aiMesh& mesh = *scene.mMeshes[node.mMeshes[m]];
    const std::string name = mesh.mName.C_Str();
    if (drop.count(name) != 0) {
      dropped_seen.insert(name);
      for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
        if (mesh.mFaces[f].mNumIndices >= 3) out.dropped_triangles += mesh.mFaces[f].mNumIndices - 2;
      }
      continue;
    }
    // A NaN or infinite vertex (an OBJ "v nan 0 0", a PLY float, a node matrix) would poison
    // the grid's extent and every cell index computed from it.
    const auto vertex = [&](unsigned v) {
      if (v >= mesh.mNumVertices || mesh.mVertices == nullptr) {
        fail(path, "mesh '" + name + "': a face names vertex " + std::to_string(v) + " of " +
                       std::to_string(mesh.mNumVertices));
      }
      const Eigen::Vector3d p = toEigen(transform * mesh.mVertices[v]);
      if (!p.allFinite()) {
        fail(path, "mesh '" + name + "': vertex " + std::to_string(v) +
                       " is not a finite number (in the file or after its node's transform)");
      }
      return p;
    };
    if (mesh.mNumFaces == 0) {  // a bare vertex list: a point cloud
      for (unsigned v = 0; v < mesh.mNumVertices; ++v) out.points.push_back(vertex(v));
      continue;
    }
    for (unsigned f = 0; f < mesh.mNumFaces; ++f) {
      const aiFace& face = mesh.mFaces[f];
      if (face.mNumIndices == 3) {
        for (unsigned k = 0; k < 3; ++k) out.triangles.push_back(vertex(face.mIndices[k]));
      } else if (face.mNumIndices == 2) {  // a line: a degenerate triangle
        const Eigen::Vector3d a = vertex(face.mIndices[0]);
        const Eigen::Vector3d b = vertex(face.mIndices[1]);
        out.triangles.insert(out.triangles.end(), {a, b, b});
      } else if (face.mNumIndices == 1) {
        out.points.push_back(vertex(face.mIndices[0]));
      } else if (face.mNumIndices > 3) {  // a polygon: a fan, exact for convex ones (scanned
        const Eigen::Vector3d a = vertex(face.mIndices[0]);  // meshes are triangles anyway)
        for (unsigned k = 1; k + 1 < face.mNumIndices; ++k) {
          out.triangles.insert(out.triangles.end(),
                               {a, vertex(face.mIndices[k]), vertex(face.mIndices[k + 1])});
        }
      }
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) {
    if (node.mChildren[c] == nullptr) continue;
    collectNode(path, scene, *node.mChildren[c], transform, drop, dropped_seen, out);
  }
}

FileGeometry readMesh(const WorldFileSpec& spec) {
  Assimp::Importer importer;
  if (lowerExtension(spec.source) == ".ply") checkPlyHeader(spec.source);
  if (lowerExtension(spec.source) == ".dae") checkColladaLists(spec.source);
  // The file's own frame: the up axis is the spec's business, not the COLLADA header's
  // (the shared mines' headers are wrong about it).
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // No post-processing: collectNode splits polygons itself. Assimp's triangulation step trips
  // an ai_assert on some malformed PLY face lists, which aborts the process in Debian's build
  // (fuzzing finding, fuzz/findings/README.md).
  const aiScene* scene = importer.ReadFile(spec.source, 0);
  if (scene == nullptr || scene->mRootNode == nullptr) {
    fail(spec.source, std::string("cannot read mesh: ") + importer.GetErrorString());
  }
  FileGeometry out;
  const std::set<std::string> drop(spec.drop_meshes.begin(), spec.drop_meshes.end());
  std::set<std::string> dropped_seen;
  collectNode(spec.source, *scene, *scene->mRootNode, aiMatrix4x4(), drop, dropped_seen, out);
  for (const std::string& name : drop) {
    if (dropped_seen.count(name) == 0) fail(spec.source, "drop_meshes: no mesh named '" + name + "'");
  }
  return out;
}

FileGeometry readPcd(const WorldFileSpec& spec) {
  checkPcdHeader(spec.source);
  // Into PCL's untyped cloud, then to points here: PCL's typed conversion trusts that the data
  // holds width x height points, which a malformed ASCII body breaks (a heap overflow in
  // fromPCLPointCloud2), and given none it takes the address of the empty cloud's first point.
  pcl::PCDReader reader;
  pcl::PCLPointCloud2 blob;
  if (reader.read(spec.source, blob) != 0) fail(spec.source, "cannot read PCD point cloud");
  const std::size_t n = static_cast<std::size_t>(blob.width) * blob.height;
  if (blob.point_step == 0 || blob.data.size() / blob.point_step < n) {
    fail(spec.source, "PCD data holds fewer points than its header says");
  }
  std::size_t offset[3] = {0, 0, 0};
  std::uint8_t type[3] = {0, 0, 0};
  for (int a = 0; a < 3; ++a) {
    const char* axis[3] = {"x", "y", "z"};
    const auto field = std::find_if(blob.fields.begin(), blob.fields.end(),
                                    [&](const pcl::PCLPointField& f) { return f.name == axis[a]; });
    if (field == blob.fields.end()) fail(spec.source, std::string("PCD has no field ") + axis[a]);
    type[a] = field->datatype;
    offset[a] = field->offset;
    const std::size_t size = type[a] == pcl::PCLPointField::FLOAT64 ? 8 : 4;
    if ((type[a] != pcl::PCLPointField::FLOAT32 && type[a] != pcl::PCLPointField::FLOAT64) ||
        offset[a] + size > blob.point_step) {
      fail(spec.source, std::string("PCD field ") + axis[a] + " must be a float (TYPE F)");
    }
  }
  FileGeometry out;
  out.points.reserve(n);
  for (std::size_t i = 0; i < n; ++i) {
    const std::uint8_t* point = blob.data.data() + i * blob.point_step;
    Eigen::Vector3d p;
    for (int a = 0; a < 3; ++a) {
      if (type[a] == pcl::PCLPointField::FLOAT64) {
        std::memcpy(&p[a], point + offset[a], sizeof(double));
      } else {
        float v = 0.0f;
        std::memcpy(&v, point + offset[a], sizeof(float));
        p[a] = v;
      }
    }
    if (p.allFinite()) out.points.push_back(p);
  }
  return out;
}

FileGeometry readOctomap(const WorldFileSpec& spec) {
  auto tree = std::make_unique<octomap::OcTree>(0.1);
  if (!tree->readBinary(spec.source)) fail(spec.source, "cannot read OctoMap binary tree");
  const double res = tree->getResolution();
  if (!(res > 0.0) || !std::isfinite(res)) fail(spec.source, "OctoMap resolution must be > 0");
  FileGeometry out;
  out.is_map = true;
  for (auto it = tree->begin_leafs(), end = tree->end_leafs(); it != end; ++it) {
    out.leaves.push_back({Eigen::Vector3d(it.getX(), it.getY(), it.getZ()), it.getSize(),
                          tree->isNodeOccupied(*it)});
  }
  return out;
}

}  // namespace

FileGeometry readGeometry(const WorldFileSpec& spec) {
  const std::string& path = spec.source;
  std::error_code ec;
  if (!std::filesystem::is_regular_file(path, ec)) fail(path, "no such file");
  if (!std::ifstream(path).good()) fail(path, "file is not readable");
  const std::string ext = lowerExtension(path);
  FileGeometry out;
  if (ext == ".ply" || ext == ".obj" || ext == ".stl" || ext == ".dae") {
    out = readMesh(spec);
  } else if (ext == ".pcd") {
    out = readPcd(spec);
  } else if (ext == ".bt") {
    out = readOctomap(spec);
  } else {
    fail(path, "unknown extension '" + ext + "' (expected .ply, .obj, .stl, .dae, .pcd or .bt)");
  }
  if (out.triangles.empty() && out.points.empty() && out.leaves.empty()) {
    fail(path, "file holds no triangles, points or map leaves");
  }
  return out;
}

}  // namespace topex::worlds_detail
