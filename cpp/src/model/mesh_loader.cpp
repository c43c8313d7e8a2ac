#include "model/mesh_loader.hpp"

#include <assimp/Importer.hpp>
#include <assimp/postprocess.h>
#include <assimp/scene.h>

#include <filesystem>
#include <map>
#include <mutex>
#include <tuple>

#include "ikswitch/core/error.hpp"

namespace ikswitch::detail {

namespace {

struct RawMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
};

void collect(const aiScene& scene, const aiNode& node, const aiMatrix4x4& parent, RawMesh& out) {
  const aiMatrix4x4 T = parent * node.mTransformation;
  for (unsigned k = 0; k < node.mNumMeshes; ++k) {
    const aiMesh& m = *scene.mMeshes[node.mMeshes[k]];
    const int offset = static_cast<int>(out.vertices.size());
    for (unsigned v = 0; v < m.mNumVertices; ++v) {
      const aiVector3D p = T * m.mVertices[v];
      out.vertices.emplace_back(p.x, p.y, p.z);
    }
    for (unsigned f = 0; f < m.mNumFaces; ++f) {
      const aiFace& face = m.mFaces[f];
      if (face.mNumIndices != 3) continue;  // points and lines (triangulation made the rest triangles)
      out.triangles.emplace_back(offset + static_cast<int>(face.mIndices[0]), offset + static_cast<int>(face.mIndices[1]),
                                 offset + static_cast<int>(face.mIndices[2]));
    }
  }
  for (unsigned c = 0; c < node.mNumChildren; ++c) collect(scene, *node.mChildren[c], T, out);
}

std::unique_ptr<RawMesh> readRaw(const std::string& path, const std::string& what) {
  Assimp::Importer importer;
  // URDF meshes are z-up as authored: keep Collada files in their own axes (assimp
  // would turn them y-up), as ROS's mesh loaders do; the unit is applied.
  importer.SetPropertyBool(AI_CONFIG_IMPORT_COLLADA_IGNORE_UP_DIRECTION, true);
  // Only positions matter: dropping normals and texture coordinates lets the
  // vertices of adjacent facets (STL) be joined.
  importer.SetPropertyInteger(AI_CONFIG_PP_RVC_FLAGS, aiComponent_NORMALS | aiComponent_TANGENTS_AND_BITANGENTS |
                                                          aiComponent_COLORS | aiComponent_TEXCOORDS |
                                                          aiComponent_BONEWEIGHTS | aiComponent_ANIMATIONS |
                                                          aiComponent_TEXTURES | aiComponent_LIGHTS |
                                                          aiComponent_CAMERAS | aiComponent_MATERIALS);
  const aiScene* scene =
      importer.ReadFile(path, aiProcess_RemoveComponent | aiProcess_Triangulate | aiProcess_JoinIdenticalVertices);
  if (!scene || !scene->mRootNode || (scene->mFlags & AI_SCENE_FLAGS_INCOMPLETE)) {
    const std::string why = importer.GetErrorString();
    throw InvalidInput(what + ": cannot read mesh file '" + path + "' (" +
                       (why.empty() ? std::string("not a mesh file assimp reads, or corrupt") : why) + ")");
  }
  auto raw = std::make_unique<RawMesh>();
  collect(*scene, *scene->mRootNode, aiMatrix4x4(), *raw);
  if (raw->triangles.empty())
    throw InvalidInput(what + ": mesh file '" + path + "' has no triangles (an empty mesh)");
  for (const auto& v : raw->vertices)
    if (!v.allFinite()) throw InvalidInput(what + ": mesh file '" + path + "' has NaN or infinite vertex coordinates");
  return raw;
}

}  // namespace

std::shared_ptr<const TriangleMesh> loadMesh(const std::string& path, const Eigen::Vector3d& scale,
                                             const std::string& what) {
  if (!scale.allFinite() || (scale.array() == 0).any())
    throw InvalidInput(what + ": mesh '" + path + "' has a zero or non-finite scale (" + std::to_string(scale.x()) +
                       " " + std::to_string(scale.y()) + " " + std::to_string(scale.z()) + ")");
  // Robot descriptions name the same file many times (two arms of one model, a
  // world rebuilt per task): read each once. Keyed by size and modification time
  // too, so that a file rewritten in place is read again.
  static std::mutex mutex;
  static std::map<std::tuple<std::string, std::uintmax_t, long long, double, double, double>,
                  std::shared_ptr<const TriangleMesh>>
      cache;
  std::error_code ec;
  const auto size = std::filesystem::file_size(path, ec);
  const auto mtime = ec ? 0 : std::filesystem::last_write_time(path, ec).time_since_epoch().count();
  const auto key = std::make_tuple(path, ec ? 0 : size, static_cast<long long>(mtime), scale.x(), scale.y(), scale.z());
  {
    std::lock_guard<std::mutex> lock(mutex);
    auto it = cache.find(key);
    if (it != cache.end()) return it->second;
  }
  const auto raw = readRaw(path, what);
  std::vector<Eigen::Vector3d> vertices(raw->vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) vertices[i] = raw->vertices[i].cwiseProduct(scale);
  std::vector<Eigen::Vector3i> triangles = raw->triangles;
  if (scale.prod() < 0)  // a mirror image: keep the triangles counter-clockwise seen from outside
    for (auto& t : triangles) std::swap(t[1], t[2]);
  auto mesh = std::make_shared<TriangleMesh>(TriangleMesh::fromTriangles(vertices, triangles, what + ": mesh '" + path + "'"));
  mesh->file = path;
  std::lock_guard<std::mutex> lock(mutex);
  cache[key] = mesh;
  return mesh;
}

}  // namespace ikswitch::detail
