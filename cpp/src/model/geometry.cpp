#include "ikswitch/model/geometry.hpp"

#include <urdf_model/model.h>

#include <Eigen/Geometry>
#include <cmath>
#include <filesystem>
#include <functional>
#include <map>
#include <unordered_map>

#include "ikswitch/core/error.hpp"
#include "model/urdf_loader.hpp"

namespace ikswitch {

// ---------------------------------------------------------------- meshes

TriangleMesh TriangleMesh::fromTriangles(const std::vector<Eigen::Vector3d>& vertices,
                                         const std::vector<Eigen::Vector3i>& triangles, const std::string& what) {
  TriangleMesh m;
  // Weld vertices at the same position (files repeat them per facet or per part).
  struct Key {
    double x, y, z;
    bool operator<(const Key& o) const { return x < o.x || (x == o.x && (y < o.y || (y == o.y && z < o.z))); }
  };
  std::map<Key, int> index;
  std::vector<int> remap(vertices.size());
  for (size_t i = 0; i < vertices.size(); ++i) {
    const auto& v = vertices[i];
    auto [it, fresh] = index.emplace(Key{v.x(), v.y(), v.z()}, static_cast<int>(m.vertices.size()));
    if (fresh) m.vertices.push_back(v);
    remap[i] = it->second;
  }
  const int nv_in = static_cast<int>(vertices.size());
  for (const auto& t : triangles) {
    if ((t.array() < 0).any() || (t.array() >= nv_in).any())
      throw InvalidInput(what + ": a triangle has a vertex index out of range");
    const Eigen::Vector3i w(remap[t[0]], remap[t[1]], remap[t[2]]);
    if (w[0] == w[1] || w[1] == w[2] || w[0] == w[2]) continue;
    const Eigen::Vector3d& a = m.vertices[w[0]];
    if ((m.vertices[w[1]] - a).cross(m.vertices[w[2]] - a).squaredNorm() == 0.0) continue;  // zero area
    m.triangles.push_back(w);
  }
  if (m.triangles.empty()) throw InvalidInput(what + " has no triangles of non-zero area (an empty mesh)");
  // Unused vertices (points, lines, degenerate triangles) are dropped.
  std::vector<int> used(m.vertices.size(), -1);
  std::vector<Eigen::Vector3d> kept;
  for (auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) {
      if (used[t[k]] < 0) {
        used[t[k]] = static_cast<int>(kept.size());
        kept.push_back(m.vertices[t[k]]);
      }
      t[k] = used[t[k]];
    }
  m.vertices = std::move(kept);
  // Edge use: a closed, consistently oriented surface uses every edge twice,
  // once in each direction.
  std::unordered_map<long long, int> directed;
  const long long n = static_cast<long long>(m.vertices.size());
  for (const auto& t : m.triangles)
    for (int k = 0; k < 3; ++k) ++directed[t[k] * n + t[(k + 1) % 3]];
  std::map<std::pair<int, int>, std::pair<int, int>> undirected;  // (a < b) -> uses a->b, b->a
  for (const auto& [key, count] : directed) {
    const int a = static_cast<int>(key / n), b = static_cast<int>(key % n);
    auto& use = undirected[{std::min(a, b), std::max(a, b)}];
    (a < b ? use.first : use.second) += count;
  }
  for (const auto& [edge, use] : undirected) {
    const int count = use.first + use.second;
    if (count == 1) ++m.open_edges;
    else if (count > 2) ++m.nonmanifold_edges;
    else if (use.first != 1) m.consistent_ = false;  // two triangles traverse it the same way
  }
  return m;
}

TriangleMesh::Solid TriangleMesh::solid(const std::string& what) const {
  if (!closed())
    throw InvalidInput(what + ": mesh '" + file + "' is not a closed surface (" + std::to_string(open_edges) +
                       (open_edges == 1 ? " open edge, " : " open edges, ") + std::to_string(nonmanifold_edges) +
                       (nonmanifold_edges == 1 ? " non-manifold edge" : " non-manifold edges") +
                       (consistent_ ? "" : ", inconsistently oriented triangles") +
                       "), so it has no volume; give the link an <inertial>, or close the mesh");
  // Volume integrals over the tetrahedra (origin, a, b, c) of the triangles:
  // signed volume, first and second moments (the covariance of a tetrahedron
  // with a vertex at the origin: det/120 (sum over i,j of v_i v_j^T (1 + delta_ij))).
  double V = 0;
  Eigen::Vector3d first = Eigen::Vector3d::Zero();
  Eigen::Matrix3d C = Eigen::Matrix3d::Zero();  // integral of x x^T
  for (const auto& t : triangles) {
    const Eigen::Vector3d &a = vertices[t[0]], &b = vertices[t[1]], &c = vertices[t[2]];
    const double det = a.dot(b.cross(c));
    V += det / 6.0;
    first += det / 24.0 * (a + b + c);
    const Eigen::Vector3d s = a + b + c;
    C += det / 120.0 * (a * a.transpose() + b * b.transpose() + c * c.transpose() + s * s.transpose());
  }
  if (V < 0) {  // the triangles face inwards: the same solid
    V = -V;
    first = -first;
    C = -C;
  }
  if (!(V > 0)) throw InvalidInput(what + ": mesh '" + file + "' encloses no volume");
  Solid s;
  s.volume = V;
  s.centroid = first / V;
  const Eigen::Matrix3d Cc = C - V * s.centroid * s.centroid.transpose();  // about the centroid
  s.inertia = Cc.trace() * Eigen::Matrix3d::Identity() - Cc;
  return s;
}

const char* meshCollisionName(MeshCollision m) { return m == MeshCollision::Bvh ? "bvh" : "convex"; }

MeshCollision parseMeshCollision(const std::string& name, const std::string& what) {
  if (name == "bvh") return MeshCollision::Bvh;
  if (name == "convex") return MeshCollision::Convex;
  throw InvalidInput(what + ": '" + name + "' is not a mesh collision mode (\"bvh\": the mesh as given, "
                     "\"convex\": its convex hull)");
}

// ---------------------------------------------------------------- shapes

Eigen::Vector3d Shape::boundingCenter() const {
  if (type != Type::Mesh || !mesh) return Eigen::Vector3d::Zero();
  Eigen::Vector3d lo = mesh->vertices.front(), hi = lo;
  for (const auto& v : mesh->vertices) {
    lo = lo.cwiseMin(v);
    hi = hi.cwiseMax(v);
  }
  return 0.5 * (lo + hi);
}

double Shape::boundingRadius() const {
  switch (type) {
    case Type::Box: return 0.5 * size.norm();
    case Type::Cylinder: return std::hypot(size.x(), 0.5 * size.y());
    case Type::Sphere: return size.x();
    case Type::Mesh: {
      if (!mesh) return 0.0;
      const Eigen::Vector3d c = boundingCenter();
      double r2 = 0;
      for (const auto& v : mesh->vertices) r2 = std::max(r2, (v - c).squaredNorm());
      return std::sqrt(r2);
    }
  }
  return 0.0;
}

// ---------------------------------------------------------------- rigid bodies

RigidBody RigidBody::fromUrdfFile(const std::string& path, const ModelOptions& options) {
  const std::string what = "URDF '" + path + "'";
  return detail::rigidBodyFromUrdf(detail::readFile(path, what), what,
                                   std::filesystem::absolute(path).parent_path().string(), options);
}

RigidBody RigidBody::fromUrdfString(const std::string& xml, const std::string& what, const ModelOptions& options) {
  return detail::rigidBodyFromUrdf(xml, what, "", options);
}

namespace detail {

namespace {
/// Mass properties of a closed shape at unit density, in the shape's frame.
TriangleMesh::Solid shapeSolid(const PlacedShape& s) {
  TriangleMesh::Solid out;
  const Eigen::Vector3d& d = s.shape.size;
  switch (s.shape.type) {
    case Shape::Type::Box:
      out.volume = d.prod();
      out.inertia = out.volume / 12.0 *
                    Eigen::Vector3d(d.y() * d.y() + d.z() * d.z(), d.x() * d.x() + d.z() * d.z(),
                                    d.x() * d.x() + d.y() * d.y()).asDiagonal();
      break;
    case Shape::Type::Cylinder: {
      const double r = d.x(), h = d.y();
      out.volume = M_PI * r * r * h;
      const double ixx = out.volume * (3 * r * r + h * h) / 12.0;
      out.inertia = Eigen::Vector3d(ixx, ixx, 0.5 * out.volume * r * r).asDiagonal();
      break;
    }
    case Shape::Type::Sphere: {
      const double r = d.x();
      out.volume = 4.0 / 3.0 * M_PI * r * r * r;
      out.inertia = (0.4 * out.volume * r * r) * Eigen::Matrix3d::Identity();
      break;
    }
    case Shape::Type::Mesh: out = s.shape.mesh->solid("link '" + s.link + "'"); break;
  }
  return out;
}
}  // namespace

RigidBody rigidBodyFromUrdf(const std::string& xml, const std::string& what, const std::string& urdf_dir,
                            const ModelOptions& options) {
  if (!std::isfinite(options.density) || options.density < 0)
    throw InvalidInput(what + ": density must be a finite number >= 0 (kg/m^3), got " + std::to_string(options.density));
  auto model = parseUrdf(xml, what);
  RigidBody body;
  body.name = model->getName();
  if (!options.joint_positions.empty())
    throw InvalidInput(what + ": joint_positions apply to arms; a rigid body has no movable joint");
  body.mesh_collision = options.mesh_collision;
  auto root = model->getRoot();
  if (!root) throw InvalidInput(what + ": the URDF has no root link");
  body.root_link = root->name;
  const ShapeReader reader{urdf_dir, options, body.mesh_collision};

  struct Mass { double m; Eigen::Vector3d c; Eigen::Matrix3d I; };  // I about c, root axes
  std::vector<Mass> masses;
  std::function<void(const urdf::Link&, const Pose&)> visit = [&](const urdf::Link& link, const Pose& X) {
    const auto shapes = reader.linkShapes(link);
    for (auto s : shapes) {
      s.local = X * s.local;
      body.shapes.push_back(s);
    }
    if (link.inertial && link.inertial->mass > 0) {
      const auto& in = *link.inertial;
      const Pose Xi = X * toPose(in.origin);
      Eigen::Matrix3d I;
      I << in.ixx, in.ixy, in.ixz, in.ixy, in.iyy, in.iyz, in.ixz, in.iyz, in.izz;
      masses.push_back({in.mass, Xi.translation(), Xi.linear() * I * Xi.linear().transpose()});
    } else if (options.density > 0) {
      // No <inertial>: the link's collision geometry at the given density.
      for (const auto& s : shapes) {
        const auto solid = shapeSolid(s);
        const Pose Xs = X * s.local;
        const double m = options.density * solid.volume;
        masses.push_back({m, Xs * solid.centroid,
                          options.density * Xs.linear() * solid.inertia * Xs.linear().transpose()});
      }
    }
    for (const auto& child : link.child_links) {
      const auto& j = *child->parent_joint;
      if (j.type != urdf::Joint::FIXED)
        throw InvalidInput(what + ": joint '" + j.name + "' is movable; a rigid body may only have fixed joints");
      visit(*child, X * toPose(j.parent_to_joint_origin_transform));
    }
  };
  visit(*root, Pose::Identity());

  for (const auto& m : masses) {
    body.mass += m.m;
    body.com += m.m * m.c;
  }
  if (body.mass > 0) {
    body.com /= body.mass;
    for (const auto& m : masses) {  // parallel-axis theorem
      const Eigen::Vector3d d = m.c - body.com;
      body.inertia += m.I + m.m * (d.squaredNorm() * Eigen::Matrix3d::Identity() - d * d.transpose());
    }
  }
  return body;
}

}  // namespace detail

}  // namespace ikswitch
