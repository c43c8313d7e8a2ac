#include "ikswitch/collision/collision_world.hpp"

#include <fcl/geometry/bvh/BVH_model.h>
#include <fcl/geometry/shape/box.h>
#include <fcl/geometry/shape/convex.h>
#include <fcl/geometry/shape/cylinder.h>
#include <fcl/geometry/shape/sphere.h>
#include <fcl/narrowphase/collision.h>
#include <fcl/narrowphase/distance.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <map>

#include "ikswitch/core/error.hpp"
#include "ikswitch/model/convex_hull.hpp"
#include "motion_bounds.hpp"

namespace ikswitch {

namespace {
constexpr int kObject = -1;
constexpr int kEnvironment = -2;
static_assert(kObject == detail::MotionBounds::kObject && kEnvironment == detail::MotionBounds::kEnvironment);

using GeometryPtr = std::shared_ptr<fcl::CollisionGeometryd>;

/// The mesh as given: a bounding-volume hierarchy of OBB/RSS nodes (FCL's
/// fastest for both collision and distance) over its triangles.
GeometryPtr meshBvh(const TriangleMesh& m) {
  auto model = std::make_shared<fcl::BVHModel<fcl::OBBRSSd>>();
  std::vector<fcl::Triangle> tris;
  tris.reserve(m.triangles.size());
  for (const auto& t : m.triangles) tris.emplace_back(t[0], t[1], t[2]);
  model->beginModel(static_cast<int>(tris.size()), static_cast<int>(m.vertices.size()));
  model->addSubModel(m.vertices, tris);
  model->endModel();
  return model;
}

/// A convex hull (Qhull) as an fcl::Convex.
GeometryPtr toFclConvex(const ConvexHull& hull) {
  auto vertices = std::make_shared<std::vector<fcl::Vector3d>>(hull.vertices.begin(), hull.vertices.end());
  auto faces = std::make_shared<std::vector<int>>();
  for (const auto& f : hull.faces) {  // FCL's layout: n, i_1, ..., i_n per face, counter-clockwise from outside
    faces->push_back(static_cast<int>(f.vertices.size()));
    faces->insert(faces->end(), f.vertices.begin(), f.vertices.end());
  }
  // throw_if_invalid: FCL checks the polytope once and then finds support
  // points by walking its edges instead of scanning every vertex.
  GeometryPtr g;
  try {
    g = std::make_shared<fcl::Convexd>(vertices, static_cast<int>(hull.faces.size()), faces, true);
  } catch (const std::exception&) {
    g = std::make_shared<fcl::Convexd>(vertices, static_cast<int>(hull.faces.size()), faces, false);
  }
  g->computeLocalAABB();
  return g;
}

/// The mesh's convex hull as an fcl::Convex; null when the mesh is flat.
GeometryPtr meshConvex(const TriangleMesh& m) {
  try {
    return toFclConvex(computeConvexHull(m.vertices));
  } catch (const InvalidInput&) {
    return nullptr;  // flat: no hull; the caller checks the mesh as given
  }
}

/// Lloyd's k-means of the triangles' centroids (area-weighted, farthest-point
/// seeds, deterministic): a label per triangle. Written here because the
/// dependencies offer no clustering of mesh faces, and any partition serves
/// (see meshPieces).
std::vector<int> clusterTriangles(const TriangleMesh& m, int k) {
  const size_t n = m.triangles.size();
  std::vector<Eigen::Vector3d> c(n);
  std::vector<double> w(n);
  for (size_t t = 0; t < n; ++t) {
    const auto &a = m.vertices[m.triangles[t][0]], &b = m.vertices[m.triangles[t][1]], &d = m.vertices[m.triangles[t][2]];
    c[t] = (a + b + d) / 3.0;
    w[t] = 0.5 * (b - a).cross(d - a).norm() + 1e-12;
  }
  std::vector<Eigen::Vector3d> seeds{c[0]};
  std::vector<double> nearest(n, std::numeric_limits<double>::infinity());
  while (static_cast<int>(seeds.size()) < k) {
    size_t far = 0;
    for (size_t t = 0; t < n; ++t) {
      nearest[t] = std::min(nearest[t], (c[t] - seeds.back()).squaredNorm());
      if (nearest[t] > nearest[far]) far = t;
    }
    seeds.push_back(c[far]);
  }
  std::vector<int> label(n, 0);
  for (int iteration = 0; iteration < 30; ++iteration) {
    for (size_t t = 0; t < n; ++t)
      for (int j = 1; j < k; ++j)
        if ((c[t] - seeds[j]).squaredNorm() < (c[t] - seeds[label[t]]).squaredNorm()) label[t] = j;
    std::vector<Eigen::Vector3d> sum(k, Eigen::Vector3d::Zero());
    std::vector<double> weight(k, 0.0);
    for (size_t t = 0; t < n; ++t) sum[label[t]] += w[t] * c[t], weight[label[t]] += w[t];
    for (int j = 0; j < k; ++j)
      if (weight[j] > 0) seeds[j] = sum[j] / weight[j];
  }
  return label;
}

/// A convex piece of a mesh: the hull of some of its triangles, and that hull's box.
struct MeshPiece {
  GeometryPtr hull;
  fcl::AABBd box;
};

bool insideHull(const ConvexHull& h, const Eigen::Vector3d& p) {
  for (const auto& f : h.faces)
    if (f.normal.dot(p - h.vertices[f.vertices[0]]) > 0) return false;
  return true;
}

/// The share of the hull `whole` that the union of `parts` fills: the points of a
/// 16^3 grid over its box inside any part, of those inside it.
double unionShare(const ConvexHull& whole, const std::vector<ConvexHull>& parts) {
  Eigen::Vector3d lo = whole.vertices[0], hi = lo;
  for (const auto& v : whole.vertices) lo = lo.cwiseMin(v), hi = hi.cwiseMax(v);
  constexpr int kGrid = 16;
  int in_whole = 0, in_parts = 0;
  for (int i = 0; i < kGrid; ++i)
    for (int j = 0; j < kGrid; ++j)
      for (int k = 0; k < kGrid; ++k) {
        const Eigen::Vector3d t((i + 0.5) / kGrid, (j + 0.5) / kGrid, (k + 0.5) / kGrid);
        const Eigen::Vector3d p = lo + (hi - lo).cwiseProduct(t);
        if (!insideHull(whole, p)) continue;
        ++in_whole;
        in_parts += std::any_of(parts.begin(), parts.end(), [&](const ConvexHull& h) { return insideHull(h, p); });
      }
  return in_whole ? static_cast<double>(in_parts) / in_whole : 1.0;
}

/// The mesh as the convex hulls of a partition of its triangles: every triangle
/// lies in its piece's hull, so pieces of two meshes pairwise apart (by a
/// distance) mean no two triangles touch (nor come closer), which is what FCL's
/// BVH test decides. A conservative filter: the union of the pieces lies within
/// the mesh's hull and is much tighter for links that are not convex (a UR's
/// links: a tube between two crossed cylinders: the pieces fill 40-70% of the
/// hull). None for small meshes, when a piece is flat, or when the pieces fill
/// more than kPiecesShare of the hull (a Panda's links: the hull is about as
/// tight, and one GJK test cheaper than several).
constexpr int kMeshPieces = 4;
constexpr double kPiecesShare = 0.75;
std::vector<MeshPiece> meshPieces(const TriangleMesh& m) {
  if (m.triangles.size() < 32) return {};
  const std::vector<int> label = clusterTriangles(m, kMeshPieces);
  std::vector<std::vector<Eigen::Vector3d>> points(kMeshPieces);
  for (size_t t = 0; t < m.triangles.size(); ++t)
    for (int v = 0; v < 3; ++v) points[label[t]].push_back(m.vertices[m.triangles[t][v]]);
  std::vector<ConvexHull> hulls;
  ConvexHull whole;
  try {
    whole = computeConvexHull(m.vertices);
    for (const auto& p : points)
      if (!p.empty()) hulls.push_back(computeConvexHull(p));
  } catch (const InvalidInput&) {
    return {};  // flat
  }
  if (unionShare(whole, hulls) > kPiecesShare) return {};
  std::vector<MeshPiece> pieces;
  for (const auto& h : hulls) {
    pieces.push_back({toFclConvex(h), {}});
    pieces.back().box = pieces.back().hull->aabb_local;
  }
  return pieces;
}

/// FCL geometry of a shape, and for a mesh checked as given the convex hull
/// that filters its narrow phase (`hull`; null otherwise): the mesh lies inside
/// its hull, so hulls apart mean meshes apart, and only pairs whose hulls touch
/// pay for the BVH traversal (the answer is the BVH's either way). `meshes`
/// shares the geometry of a mesh used by several bodies (two arms of one
/// model) within a world.
struct MeshGeometry {
  GeometryPtr geometry, hull;
  std::shared_ptr<const std::vector<MeshPiece>> pieces;  // of a mesh checked as given (or null)
};
MeshGeometry makeGeometry(const Shape& s, std::map<std::pair<const TriangleMesh*, MeshCollision>, MeshGeometry>& meshes) {
  GeometryPtr g;
  switch (s.type) {
    case Shape::Type::Box: g = std::make_shared<fcl::Boxd>(s.size.x(), s.size.y(), s.size.z()); break;
    case Shape::Type::Cylinder: g = std::make_shared<fcl::Cylinderd>(s.size.x(), s.size.y()); break;
    case Shape::Type::Sphere: g = std::make_shared<fcl::Sphered>(s.size.x()); break;
    case Shape::Type::Mesh: {
      auto& cached = meshes[{s.mesh.get(), s.mesh_collision}];
      if (!cached.geometry) {
        GeometryPtr hull = meshConvex(*s.mesh);  // null for a flat mesh
        if (s.mesh_collision == MeshCollision::Convex && hull) {
          cached.geometry = hull;
        } else {
          cached.geometry = meshBvh(*s.mesh);
          cached.geometry->computeLocalAABB();
          cached.hull = hull;
          auto pieces = meshPieces(*s.mesh);
          if (!pieces.empty()) cached.pieces = std::make_shared<const std::vector<MeshPiece>>(std::move(pieces));
        }
      }
      return cached;
    }
  }
  g->computeLocalAABB();
  return {g, nullptr, nullptr};
}
/// Whether two oriented boxes (the shapes' local AABBs under their poses) are
/// apart by more than `margin`: the separating-axis test over the 15 axes of two
/// boxes (Gottschalk et al., "OBBTree", SIGGRAPH 1996), each projection widened by
/// the margin (for the 9 edge-edge axes, not unit vectors, that is conservative).
/// Much tighter than world AABBs for long mesh links at an angle, and far cheaper
/// than GJK on a hull of a hundred vertices.
bool obbApart(const fcl::AABBd& la, const Pose& Ta, const fcl::AABBd& lb, const Pose& Tb, double margin) {
  const Eigen::Matrix3d& Ra = Ta.linear();
  const Eigen::Vector3d ea = 0.5 * (la.max_ - la.min_), eb = 0.5 * (lb.max_ - lb.min_);
  const Eigen::Matrix3d R = Ra.transpose() * Tb.linear();  // b's axes in a's frame
  const Eigen::Vector3d t = Ra.transpose() * (Tb * lb.center() - Ta * la.center());
  const Eigen::Matrix3d A = R.cwiseAbs().array() + 1e-12;
  for (int i = 0; i < 3; ++i)
    if (std::abs(t[i]) > ea[i] + A.row(i).dot(eb) + margin) return true;
  for (int j = 0; j < 3; ++j)
    if (std::abs(t.dot(R.col(j))) > A.col(j).dot(ea) + eb[j] + margin) return true;
  for (int i = 0; i < 3; ++i) {
    const int i1 = (i + 1) % 3, i2 = (i + 2) % 3;
    for (int j = 0; j < 3; ++j) {
      const int j1 = (j + 1) % 3, j2 = (j + 2) % 3;
      const double ra = ea[i1] * A(i2, j) + ea[i2] * A(i1, j);
      const double rb = eb[j1] * A(i, j2) + eb[j2] * A(i, j1);
      if (std::abs(t[i2] * R(i1, j) - t[i1] * R(i2, j)) > ra + rb + margin) return true;
    }
  }
  return false;
}

/// A body's shape as a support mapping (the largest n . x over its points, in
/// its own frame), for separating-plane certificates: the vertices of a convex
/// hull or a box, or a sphere or cylinder in closed form. For a mesh checked as
/// given its hull serves (the mesh lies inside). `radius` bounds |x - center|.
struct SupportShape {
  enum class Kind { Points, Sphere, Cylinder } kind = Kind::Points;
  std::vector<Eigen::Vector3d> points;
  double radius = 0, half_length = 0;  // a sphere's or cylinder's radius; a cylinder's half length (z)
  Eigen::Vector3d center = Eigen::Vector3d::Zero();
  double bound = 0;  // max |x - center|
};

double supportValue(const SupportShape& s, const Eigen::Vector3d& n) {
  switch (s.kind) {
    case SupportShape::Kind::Sphere: return s.radius * n.norm();
    case SupportShape::Kind::Cylinder: return std::abs(n.z()) * s.half_length + s.radius * n.head<2>().norm();
    case SupportShape::Kind::Points: break;
  }
  double best = -std::numeric_limits<double>::infinity();
  for (const auto& p : s.points) best = std::max(best, n.dot(p));
  return best;
}

/// The support shape of an FCL geometry (a BVH mesh: of its hull), or null.
std::shared_ptr<const SupportShape> supportShape(const fcl::CollisionGeometryd& g) {
  auto s = std::make_shared<SupportShape>();
  if (const auto* c = dynamic_cast<const fcl::Convexd*>(&g)) {
    s->points = c->getVertices();
  } else if (const auto* b = dynamic_cast<const fcl::Boxd*>(&g)) {
    for (int k = 0; k < 8; ++k)
      s->points.emplace_back((k & 1 ? 0.5 : -0.5) * b->side.x(), (k & 2 ? 0.5 : -0.5) * b->side.y(),
                             (k & 4 ? 0.5 : -0.5) * b->side.z());
  } else if (const auto* sp = dynamic_cast<const fcl::Sphered*>(&g)) {
    s->kind = SupportShape::Kind::Sphere;
    s->radius = s->bound = sp->radius;
    return s;
  } else if (const auto* cy = dynamic_cast<const fcl::Cylinderd*>(&g)) {
    s->kind = SupportShape::Kind::Cylinder;
    s->radius = cy->radius;
    s->half_length = 0.5 * cy->lz;
    s->bound = std::hypot(s->radius, s->half_length);
    return s;
  } else {
    return nullptr;
  }
  if (s->points.empty()) return nullptr;
  for (const auto& p : s->points) s->center += p / static_cast<double>(s->points.size());
  for (const auto& p : s->points) s->bound = std::max(s->bound, (p - s->center).norm());
  return s;
}

/// A separating plane of a pair of bodies a, b, kept from one query to the next
/// (temporal coherence: tracking moves the bodies little between check points).
/// In a's frame, every point x of a has axis . x <= a_support, and every point y
/// of b, at b's pose `rel` in a's frame, has axis . y >= a_support + gap: the
/// bodies are at least `gap` apart. It proves nothing by itself being cached:
/// each query re-derives a lower bound of the distance from it (see
/// certifiedApart), and only a bound beyond the clearance by kCertificateSlack
/// skips FCL, where FCL's answer could not be "closer than the clearance".
struct SeparationCertificate {
  bool valid = false;
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  // unit
  double a_support = 0, gap = 0;
  Pose rel = Pose::Identity();
};
constexpr double kCertificateSlack = 1e-4;  // m: far above FCL's GJK/MPR tolerances (1e-6)

/// b's gap beyond the certificate's plane at b's pose `rel` in a's frame.
double slabGap(const SupportShape& b, const SeparationCertificate& c, const Pose& rel) {
  const Eigen::Vector3d n_b = rel.linear().transpose() * c.axis;  // the axis in b's frame
  return c.axis.dot(rel.translation()) - supportValue(b, -n_b) - c.a_support;
}

/// Whether a valid certificate proves a and b at least m + kCertificateSlack
/// apart with b at `rel` in a's frame without looking at b's points: no point of
/// b moved further than |center shift| + bound * |R - R_0|_F (the Frobenius norm
/// bounds the spectral one) since the gap was measured.
bool certificateHolds(const SupportShape& b, const SeparationCertificate& c, const Pose& rel, double m) {
  const double moved = (rel * b.center - c.rel * b.center).norm() + b.bound * (rel.linear() - c.rel.linear()).norm();
  return c.gap - moved >= m + kCertificateSlack;
}

/// The same by b's support along the axis (refreshing the certificate's gap).
bool certificateRescanned(const SupportShape& b, SeparationCertificate& c, const Pose& rel, double m) {
  const double gap = slabGap(b, c, rel);
  if (gap < m + kCertificateSlack) return false;
  c.gap = gap;
  c.rel = rel;
  return true;
}

/// A certificate from the nearest points pa, pb (world) of two bodies apart
/// (FCL's distance), at a's pose Ta and b's pose in a's frame `rel`; invalid
/// unless the plane between them really separates the support shapes.
void certify(const SupportShape& a, const SupportShape& b, const Pose& Ta, const Pose& rel, const Eigen::Vector3d& pa,
             const Eigen::Vector3d& pb, SeparationCertificate& c) {
  c.valid = false;
  const Eigen::Vector3d d = Ta.linear().transpose() * (pb - pa);
  if (!(d.norm() > 1e-9)) return;
  c.axis = d.normalized();
  c.a_support = supportValue(a, c.axis);
  c.gap = slabGap(b, c, rel);
  c.rel = rel;
  c.valid = c.gap > 0;
}

}  // namespace

struct CollisionWorld::Impl {
  struct Body {
    std::string name, owner_name;
    int owner = kEnvironment;  // arm index, kObject or kEnvironment
    int frame = 0;             // arm frame index (arms only)
    bool grasp_link = false;
    bool mesh = false;  // a mesh shape (as hull or BVH): worth an oriented-box test before FCL
    bool bvh = false;   // a mesh checked as given
    Pose local = Pose::Identity();  // in the owner's frame (world for the environment)
    std::shared_ptr<fcl::CollisionGeometryd> geometry;
    std::shared_ptr<fcl::CollisionGeometryd> hull;  // a BVH mesh's convex hull, the narrow phase's filter (or null)
    std::shared_ptr<const std::vector<MeshPiece>> pieces;  // a BVH mesh's convex pieces, the second filter (or null)
    std::shared_ptr<const SupportShape> support;  // for separation certificates (null: none)
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  // of the bounding sphere, in the body frame
    double radius = 0;
    Eigen::Vector3d aabb_min, aabb_max;  // static bodies: world AABB
  };
  struct Pair {
    int a, b;
    PairKind kind;
    // What inCollision's cheap rejections read, kept with the pair so that the
    // loop over hundreds of pairs per query touches no Body (see culling()):
    int groups = -1;       // index into groups_apart of two different moving groups, else -1
    double radius = 0;     // a's bounding radius, plus b's unless b is static
    bool b_static = false;  // b is an environment body (a sphere-box test)
    bool obb = false;       // a mesh: worth the oriented-box test
    bool filters = false;   // a mesh checked as given: its convex filters first
  };
  std::vector<Body> bodies;
  std::vector<Pair> pairs;
  std::vector<std::pair<std::string, std::string>> reference_contacts;
  detail::MotionBounds motion;  // of the pairs, for motionInCollision
  double clearance = 0.0, self_clearance = 0.0;
  fcl::CollisionRequestd request;
  // unsigned: for meshes checked as given, and for the clearance of pairs that do not penetrate
  fcl::DistanceRequestd distance_request, unsigned_distance_request;

  /// Moving group of a body: its arm's index, numArms for the object, -1 for the environment.
  int group(const Body& b, int num_arms) const {
    return b.owner >= 0 ? b.owner : (b.owner == kObject ? num_arms : -1);
  }

  bool moves(const Body& b, const CollisionQuery& q) const {
    if (b.owner == kEnvironment) return false;
    if (b.owner == kObject) return q.object_moving;
    return q.moving.empty() || (b.owner < static_cast<int>(q.moving.size()) && q.moving[b.owner]);
  }

  bool pairActive(const Pair& p, const CollisionQuery& q) const {
    if (!moves(bodies[p.a], q) && !moves(bodies[p.b], q)) return false;
    if (p.kind == PairKind::ObjectEnvironment)
      return q.object_environment && std::find(q.resting_on.begin(), q.resting_on.end(), p.b) == q.resting_on.end();
    if (p.kind == PairKind::ArmObject) {
      const Body& arm_body = bodies[p.a].owner >= 0 ? bodies[p.a] : bodies[p.b];
      if (!arm_body.grasp_link) return true;
      const bool holds = q.holding.empty() || (arm_body.owner < static_cast<int>(q.holding.size()) && q.holding[arm_body.owner]);
      return !holds;
    }
    return true;
  }

  /// Whether two convex bodies are apart by `m` or more (FCL's GJK).
  bool convexApart(const fcl::CollisionGeometryd* ga, const Pose& Ta, const fcl::CollisionGeometryd* gb, const Pose& Tb,
                   double m) const {
    fcl::CollisionResultd r;
    if (fcl::collide(ga, Ta, gb, Tb, request, r) > 0) return false;
    if (m <= 0) return true;
    fcl::DistanceResultd dr;
    fcl::distance(ga, Ta, gb, Tb, unsigned_distance_request, dr);
    return dr.min_distance >= m;
  }

  /// For a pair with a mesh checked as given: whether the convex filters prove
  /// the bodies apart by `m`, so that the BVH test can be skipped (its answer
  /// would be "apart"). First the hulls, then, where a mesh has them, the convex
  /// pieces pairwise (meshPieces; a body without pieces is one piece, its hull or
  /// primitive), each pair of pieces by its oriented boxes and then by GJK.
  bool convexFiltersApart(const Body& a, const Pose& Ta, const Body& b, const Pose& Tb, double m) const {
    const fcl::CollisionGeometryd* ha = (a.hull ? a.hull : a.geometry).get();
    const fcl::CollisionGeometryd* hb = (b.hull ? b.hull : b.geometry).get();
    if (!a.pieces && !b.pieces) return convexApart(ha, Ta, hb, Tb, m);
    const MeshPiece whole_a{a.hull ? a.hull : a.geometry, ha->aabb_local};
    const MeshPiece whole_b{b.hull ? b.hull : b.geometry, hb->aabb_local};
    const MeshPiece* pa = a.pieces ? a.pieces->data() : &whole_a;
    const MeshPiece* pb = b.pieces ? b.pieces->data() : &whole_b;
    const size_t na = a.pieces ? a.pieces->size() : 1, nb = b.pieces ? b.pieces->size() : 1;
    for (size_t i = 0; i < na; ++i)
      for (size_t j = 0; j < nb; ++j)
        if (!obbApart(pa[i].box, Ta, pb[j].box, Tb, m) && !convexApart(pa[i].hull.get(), Ta, pb[j].hull.get(), Tb, m))
          return false;
    return true;
  }

  /// convexFiltersApart for two bodies without pieces (their hulls or
  /// primitives apart by m: FCL's GJK), which with a certificate to refresh asks
  /// FCL's distance also for m = 0, for the nearest points.
  bool hullsApart(const Body& a, const Pose& Ta, const Body& b, const Pose& Tb, double m,
                  SeparationCertificate* certificate, const Pose& rel) const {
    const fcl::CollisionGeometryd* ha = (a.hull ? a.hull : a.geometry).get();
    const fcl::CollisionGeometryd* hb = (b.hull ? b.hull : b.geometry).get();
    if (!certificate) return convexApart(ha, Ta, hb, Tb, m);
    fcl::CollisionResultd r;
    if (fcl::collide(ha, Ta, hb, Tb, request, r) > 0) return false;
    fcl::DistanceResultd dr;
    fcl::distance(ha, Ta, hb, Tb, unsigned_distance_request, dr);
    if (m > 0 && !(dr.min_distance >= m)) return false;
    certify(*a.support, *b.support, Ta, rel, dr.nearest_points[0], dr.nearest_points[1], *certificate);
    return true;
  }

  /// Whether two bodies that no bounding volume proves apart collide or come
  /// closer than `m` (then `gap` is their distance, 0 in contact): FCL's answer,
  /// unless the pair's separation certificate or the convex filters prove them
  /// apart by more. Refreshes the certificate from FCL's nearest points.
  bool narrowPhase(const Body& a, const Pose& Ta, const Body& b, const Pose& Tb, double m,
                   SeparationCertificate& certificate, double& gap) const {
    // A kept plane first where it holds without a look at b's points, then the
    // meshes' oriented boxes, then the plane by b's points.
    const bool certifiable = a.support && b.support, certified = certifiable && certificate.valid;
    Pose rel = certified ? Pose(Ta.inverse() * Tb) : Pose::Identity();
    if (certified && certificateHolds(*b.support, certificate, rel, m)) return false;
    if ((a.mesh || b.mesh) && obbApart(a.geometry->aabb_local, Ta, b.geometry->aabb_local, Tb, m)) return false;
    if (certified && certificateRescanned(*b.support, certificate, rel, m)) return false;
    // Meshes as given: their convex filters apart (by the clearance), the meshes are apart.
    if ((a.hull || b.hull) && !a.pieces && !b.pieces) {
      if (!certified) rel = Ta.inverse() * Tb;
      if (hullsApart(a, Ta, b, Tb, m, certifiable ? &certificate : nullptr, rel)) return false;
    } else if ((a.hull || b.hull) && convexFiltersApart(a, Ta, b, Tb, m)) {
      return false;
    }
    fcl::CollisionResultd result;
    certificate.valid = false;
    if (fcl::collide(a.geometry.get(), Ta, b.geometry.get(), Tb, request, result) > 0) return true;
    if (m <= 0 && !certifiable) return false;
    // Apart: closer than the clearance? And the nearest points, for a certificate
    // (links of one arm, checked for contact only, pay this for the certificate).
    fcl::DistanceResultd dr;
    fcl::distance(a.geometry.get(), Ta, b.geometry.get(), Tb, unsigned_distance_request, dr);
    if (m > 0 && dr.min_distance < m) {
      gap = dr.min_distance;
      return true;
    }
    if (!certifiable) return false;
    if (!certified) rel = Ta.inverse() * Tb;
    certify(*a.support, *b.support, Ta, rel, dr.nearest_points[0], dr.nearest_points[1], certificate);
    return false;
  }

  /// The bodies: each shape of each arm's links, of the object and of the environment
  /// (environment bodies with their world AABB).
  void addBodies(const std::vector<Arm>& arms, const std::optional<RigidBody>& object,
                 const std::vector<std::pair<RigidBody, Pose>>& environment, const std::vector<std::string>& arm_names,
                 const std::vector<std::string>& grasp_links) {
    auto& B = bodies;
    std::map<std::pair<const TriangleMesh*, MeshCollision>, MeshGeometry> meshes;
    auto add = [&](int owner, const std::string& owner_name, int frame, const PlacedShape& s) {
      Body b;
      b.owner = owner;
      b.owner_name = owner_name;
      b.name = owner_name + "/" + s.name;
      b.frame = frame;
      b.local = s.local;
      const MeshGeometry g = makeGeometry(s.shape, meshes);
      b.geometry = g.geometry;
      b.hull = g.hull;
      b.pieces = g.pieces;
      b.support = supportShape(*(g.hull ? g.hull : g.geometry));
      b.mesh = s.shape.type == Shape::Type::Mesh;
      b.bvh = b.mesh && g.geometry->getObjectType() == fcl::OT_BVH;
      b.center = s.shape.boundingCenter();
      b.radius = s.shape.boundingRadius();
      b.grasp_link = owner >= 0 && std::find(grasp_links.begin(), grasp_links.end(), s.link) != grasp_links.end();
      B.push_back(b);
    };
    for (size_t i = 0; i < arms.size(); ++i)
      for (const auto& ls : arms[i].linkShapes()) add(static_cast<int>(i), arm_names[i], ls.frame, ls.placed);
    if (object)
      for (const auto& s : object->shapes) add(kObject, "object", 0, s);
    for (const auto& [body, pose] : environment) {
      for (const auto& s : body.shapes) {
        PlacedShape w = s;
        w.local = pose * s.local;
        add(kEnvironment, "env", 0, w);
        auto& b = B.back();
        // World AABB of the local AABB under the body's rigid placement.
        const auto& box = b.geometry->aabb_local;
        const Eigen::Vector3d c = b.local * box.center(), h = b.local.linear().cwiseAbs() * (0.5 * (box.max_ - box.min_));
        b.aabb_min = c - h;
        b.aabb_max = c + h;
      }
    }
  }

  /// Unique names: a URDF may repeat collision names; suffix the repeats.
  void makeNamesUnique() {
    auto& B = bodies;
    for (size_t i = 0; i < B.size(); ++i) {
      int k = 1;
      for (size_t j = i + 1; j < B.size(); ++j)
        if (B[j].name == B[i].name) B[j].name += "#" + std::to_string(k++);
    }
  }

  /// The pairs to check: of two arms, of links of one arm two frames apart or more,
  /// of an arm and the object, of an arm (past its base) and the environment, of the
  /// object and the environment; less the allowed pairs.
  void listPairs(const std::vector<std::pair<std::string, std::string>>& allowed_pairs) {
    const auto& B = bodies;
    auto matches = [](const Body& b, const std::string& pattern) { return b.name == pattern || b.owner_name == pattern; };
    auto allowed = [&](const Body& a, const Body& b) {
      for (const auto& [x, y] : allowed_pairs)
        if ((matches(a, x) && matches(b, y)) || (matches(a, y) && matches(b, x))) return true;
      return false;
    };
    for (int i = 0; i < static_cast<int>(B.size()); ++i) {
      for (int j = i + 1; j < static_cast<int>(B.size()); ++j) {
        const auto &a = B[i], &b = B[j];
        std::optional<PairKind> kind;
        if (a.owner >= 0 && b.owner >= 0) {
          if (a.owner != b.owner) kind = PairKind::ArmArm;
          else if (std::abs(a.frame - b.frame) >= 2) kind = PairKind::Self;
        } else if (a.owner >= 0 && b.owner == kObject) {
          kind = PairKind::ArmObject;
        } else if (a.owner >= 0 && b.owner == kEnvironment) {
          if (a.frame > 0) kind = PairKind::ArmEnvironment;
        } else if (a.owner == kObject && b.owner == kEnvironment) {
          kind = PairKind::ObjectEnvironment;
        }
        if (kind && !allowed(a, b)) pairs.push_back({i, j, *kind});
      }
    }
  }

  /// Each pair's culling data (Pair::groups and after), from its bodies.
  void culling(int num_arms) {
    const int G = num_arms + 1;
    for (auto& p : pairs) {
      const Body &a = bodies[p.a], &b = bodies[p.b];
      const int ga = group(a, num_arms), gb = group(b, num_arms);
      p.groups = ga >= 0 && gb >= 0 && ga != gb ? ga * G + gb : -1;
      p.b_static = b.owner == kEnvironment;
      p.radius = p.b_static ? a.radius : a.radius + b.radius;
      p.obb = a.mesh || b.mesh;
      p.filters = a.hull || b.hull;
    }
  }

  /// FCL's collision and distance requests.
  void configureRequests() {
    request.num_max_contacts = 1;
    // libccd's boolean test stops at overlap; FCL's own GJK solver always runs EPA
    // for the penetration depth after an overlap, which doubles the cost.
    request.gjk_solver_type = fcl::GST_LIBCCD;
    distance_request.enable_signed_distance = true;
    distance_request.gjk_solver_type = fcl::GST_LIBCCD;
    unsigned_distance_request.gjk_solver_type = fcl::GST_LIBCCD;
    unsigned_distance_request.enable_nearest_points = true;  // for the separation certificates
  }

  /// The pairs' motion bounds (motionInCollision), from the bodies' bounding spheres.
  void motionBounds(const std::vector<Arm>& arms) {
    std::vector<detail::MotionBounds::Body> mb;
    for (const Body& b : bodies) {
      const Eigen::Vector3d c = b.mesh ? Eigen::Vector3d(b.local * b.center) : Eigen::Vector3d(b.local.translation());
      mb.push_back({b.owner, b.frame, c, b.radius});
    }
    std::vector<detail::MotionBounds::Pair> mp;
    for (const Pair& p : pairs) mp.push_back({p.a, p.b});
    motion = detail::MotionBounds(arms, std::move(mb), std::move(mp));
  }

  /// Drops the self pairs in contact at the reference configuration (each joint at 0
  /// clamped into its limits): they touch by design of the meshes.
  void dropReferenceContacts(const std::vector<Arm>& arms) {
    const auto& B = bodies;
    std::vector<std::vector<Pose>> frames(arms.size());
    for (size_t i = 0; i < arms.size(); ++i) {
      const Arm& a = arms[i];
      Eigen::VectorXd q = Eigen::VectorXd::Zero(a.dof()).cwiseMax(a.lower()).cwiseMin(a.upper());
      a.framePoses(q, frames[i]);
    }
    std::vector<Pair> kept;
    for (const auto& p : pairs) {
      if (p.kind == PairKind::Self) {
        const auto &a = B[p.a], &b = B[p.b];
        fcl::CollisionResultd r;
        if (fcl::collide(a.geometry.get(), frames[a.owner][a.frame] * a.local, b.geometry.get(),
                         frames[b.owner][b.frame] * b.local, request, r) > 0) {
          reference_contacts.emplace_back(a.name, b.name);
          continue;
        }
      }
      kept.push_back(p);
    }
    pairs = std::move(kept);
  }
};

struct CollisionWorkspace::Data {
  std::vector<std::vector<Pose>> frames;  // per arm
  // The joint vectors and the object pose the frames and poses were computed for:
  // a body that has not moved since the last query keeps its pose (one arm's
  // transit leaves the other arms and the object where they are).
  std::vector<Eigen::VectorXd> frames_q;
  std::optional<Pose> object_at;
  std::vector<char> moved;  // per arm, in the last updatePoses
  std::vector<Pose> poses;                 // per body, world
  std::vector<Eigen::Vector3d> aabb_min, aabb_max;  // per body, world (static bodies: fixed)
  std::vector<Eigen::Vector3d> centers;             // per body, world centre of its bounding sphere
  // The pairs a query checks depend on the query only: kept for the last query seen
  // (a planner asks the same kind of query many times in a row).
  CollisionQuery last_query;
  bool has_last_query = false;
  std::vector<int> active;  // indices into Impl::pairs, for last_query
  std::vector<int> active_self, active_apart;  // the same: of links of one arm; of bodies of different groups
  // The same pairs in the order a first-hit query visits them: a pair found
  // colliding moves a quarter of the way to the front, so that the pairs that
  // collide most often in this workspace's queries are tried first (the answer
  // does not depend on the order; its cost does, when most queries collide).
  std::vector<int> order;
  // Per moving group (arm i, then the object): world AABB of all its bodies, and
  // for each pair of groups (row-major) whether their boxes are apart.
  std::vector<Eigen::Vector3d> group_min, group_max;
  std::vector<char> groups_apart;
  std::vector<SeparationCertificate> certificates;  // per pair (Impl::pairs)
  // motionInCollision: per pair its motion bound, the bounds' scratch, the state
  // at a midpoint and the intervals still to check.
  std::vector<double> widen;
  std::vector<Eigen::Vector3d> last_origins;  // per arm, at the motion's end
  detail::MotionBounds::Scratch motion_scratch;
  std::vector<Eigen::VectorXd> mid_q;
  std::vector<std::pair<double, double>> intervals;
  std::vector<int> hits, near;  // pairs not clear at a midpoint; those the bisection checks
};

CollisionWorkspace::CollisionWorkspace(const CollisionWorld& world) : data(std::make_unique<Data>()) {
  const auto& B = world.impl_->bodies;
  data->frames.resize(world.arms().size());
  data->poses.resize(B.size());
  data->aabb_min.resize(B.size());
  data->aabb_max.resize(B.size());
  data->centers.resize(B.size());
  const size_t groups = world.arms().size() + 1;
  data->group_min.resize(groups);
  data->group_max.resize(groups);
  data->groups_apart.assign(groups * groups, 0);
  data->certificates.resize(world.impl_->pairs.size());
  for (size_t i = 0; i < B.size(); ++i) {
    data->poses[i] = B[i].local;
    data->aabb_min[i] = B[i].aabb_min;
    data->centers[i] = B[i].local * B[i].center;
    data->aabb_max[i] = B[i].aabb_max;
  }
}
CollisionWorkspace::~CollisionWorkspace() = default;
CollisionWorkspace::CollisionWorkspace(CollisionWorkspace&&) noexcept = default;

CollisionWorld::~CollisionWorld() = default;

CollisionWorld::CollisionWorld(std::vector<Arm> arms, std::optional<RigidBody> object,
                               std::vector<std::pair<RigidBody, Pose>> environment, CollisionWorldOptions options)
    : arms_(std::move(arms)), has_object_(object.has_value()), impl_(std::make_unique<Impl>()) {
  if (options.arm_names.empty())
    for (size_t i = 0; i < arms_.size(); ++i) options.arm_names.push_back("arm" + std::to_string(i));
  if (options.arm_names.size() != arms_.size())
    throw InvalidInput("collision world: " + std::to_string(options.arm_names.size()) + " arm names for " +
                       std::to_string(arms_.size()) + " arms");
  if (!(options.clearance >= 0) || !std::isfinite(options.clearance))
    throw InvalidInput("collision world: clearance must be a finite distance >= 0 (m), got " +
                       std::to_string(options.clearance));
  impl_->clearance = options.clearance;
  if (!(options.self_clearance >= 0) || !std::isfinite(options.self_clearance))
    throw InvalidInput("collision world: self_clearance must be a finite distance >= 0 (m), got " +
                       std::to_string(options.self_clearance));
  impl_->self_clearance = options.self_clearance;
  impl_->addBodies(arms_, object, environment, options.arm_names, options.grasp_links);
  impl_->makeNamesUnique();
  impl_->listPairs(options.allowed_pairs);
  impl_->configureRequests();
  if (options.skip_reference_contacts) impl_->dropReferenceContacts(arms_);
  impl_->culling(static_cast<int>(arms_.size()));
  impl_->motionBounds(arms_);
}

std::vector<std::pair<std::string, std::string>> CollisionWorld::referenceContacts() const {
  return impl_->reference_contacts;
}

double CollisionWorld::clearance() const { return impl_->clearance; }

std::vector<int> CollisionWorld::bodiesOnPlane(const Pose& plane, const Eigen::Vector2d& half_extents,
                                               double tolerance) const {
  const Pose inv = plane.inverse();
  std::vector<int> out;
  for (int k = 0; k < static_cast<int>(impl_->bodies.size()); ++k) {
    const auto& b = impl_->bodies[k];
    if (b.owner != kEnvironment) continue;
    const auto& box = b.geometry->aabb_local;
    Eigen::Vector3d lo = Eigen::Vector3d::Constant(std::numeric_limits<double>::infinity()), hi = -lo;
    for (int c = 0; c < 8; ++c) {
      const Eigen::Vector3d corner((c & 1) ? box.max_[0] : box.min_[0], (c & 2) ? box.max_[1] : box.min_[1],
                                   (c & 4) ? box.max_[2] : box.min_[2]);
      const Eigen::Vector3d p = inv * (b.local * corner);
      lo = lo.cwiseMin(p);
      hi = hi.cwiseMax(p);
    }
    if (std::abs(hi.z()) > tolerance) continue;
    if (lo.x() > half_extents.x() || hi.x() < -half_extents.x() || lo.y() > half_extents.y() || hi.y() < -half_extents.y())
      continue;
    out.push_back(k);
  }
  return out;
}

std::vector<std::string> CollisionWorld::bodyNames() const {
  std::vector<std::string> n;
  for (const auto& b : impl_->bodies) n.push_back(b.name);
  return n;
}

std::vector<CollisionPairInfo> CollisionWorld::checkedPairs(const CollisionQuery& query) const {
  std::vector<CollisionPairInfo> out;
  for (const auto& p : impl_->pairs)
    if (impl_->pairActive(p, query)) out.push_back({impl_->bodies[p.a].name, impl_->bodies[p.b].name, p.kind, 0.0});
  return out;
}

namespace {
void updatePoses(const CollisionWorld& w, const CollisionWorld::Impl& impl, CollisionWorkspace::Data& d,
                 const std::vector<Eigen::VectorXd>& q, const Pose* object_pose) {
  if (q.size() != w.arms().size())
    throw InvalidInput("collision query: expected " + std::to_string(w.arms().size()) + " joint vectors, got " +
                       std::to_string(q.size()));
  if (w.hasObject() && !object_pose) throw InvalidInput("collision query: the world has an object but no object pose was given");
  if (object_pose && !object_pose->matrix().allFinite()) throw InvalidInput("collision query: the object pose has NaN entries");
  // Which bodies moved since the last query of this workspace (exact comparison:
  // an unchanged input gives the same poses, so they are not recomputed).
  d.frames_q.resize(q.size());
  std::vector<char>& moved = d.moved;
  moved.assign(q.size(), 0);
  for (size_t i = 0; i < q.size(); ++i) {
    if (d.frames_q[i].size() == q[i].size() && d.frames_q[i] == q[i] && !d.frames[i].empty()) continue;
    w.arms()[i].framePoses(q[i], d.frames[i]);
    d.frames_q[i] = q[i];
    moved[i] = 1;
  }
  const bool object_moved = object_pose && !(d.object_at && d.object_at->matrix() == object_pose->matrix());
  if (object_moved) d.object_at = *object_pose;
  for (size_t k = 0; k < impl.bodies.size(); ++k) {
    const auto& b = impl.bodies[k];
    if (b.owner >= 0 && moved[b.owner]) d.poses[k] = d.frames[b.owner][b.frame];
    else if (b.owner == kObject && object_moved) d.poses[k] = *object_pose;
    else continue;
    postMultiply(d.poses[k], b.local);
    // World AABB of the shape's local AABB under its pose.
    const auto& box = b.geometry->aabb_local;
    const Pose& T = d.poses[k];
    const Eigen::Vector3d c = T * box.center(), h = T.linear().cwiseAbs() * (0.5 * (box.max_ - box.min_));
    d.aabb_min[k] = c - h;
    d.centers[k] = b.mesh ? T * b.center : T.translation();  // primitives are centred at their origin
    d.aabb_max[k] = c + h;
  }
}
}  // namespace

namespace {
// The active pair list of a query, recomputed only when the query differs from the
// last one seen by this workspace (comparing two queries allocates nothing).
const std::vector<int>& activePairs(const CollisionWorld::Impl& impl, CollisionWorkspace::Data& d,
                                    const CollisionQuery& query) {
  const CollisionQuery& last = d.last_query;
  if (!d.has_last_query || query.holding != last.holding || query.moving != last.moving ||
      query.object_environment != last.object_environment || query.object_moving != last.object_moving ||
      query.resting_on != last.resting_on) {
    d.active.clear();
    d.order.clear();
    d.active_self.clear();
    d.active_apart.clear();
    for (int k = 0; k < static_cast<int>(impl.pairs.size()); ++k) {
      if (!impl.pairActive(impl.pairs[k], query)) continue;
      d.active.push_back(k);
      (impl.pairs[k].kind == PairKind::Self ? d.active_self : d.active_apart).push_back(k);
    }
    d.order = d.active;
    d.last_query = query;
    d.has_last_query = true;
  }
  return d.active;
}

// World AABB of each moving group (arm, object): one box test rejects every pair
// between two groups that are apart (most arm-arm and arm-object pairs).
void updateGroups(const CollisionWorld::Impl& impl, CollisionWorkspace::Data& d, int num_arms, double clearance) {
  const double inf = std::numeric_limits<double>::infinity();
  for (auto& v : d.group_min) v.setConstant(inf);
  for (auto& v : d.group_max) v.setConstant(-inf);
  for (size_t k = 0; k < impl.bodies.size(); ++k) {
    const int g = impl.group(impl.bodies[k], num_arms);
    if (g < 0) continue;
    d.group_min[g] = d.group_min[g].cwiseMin(d.aabb_min[k]);
    d.group_max[g] = d.group_max[g].cwiseMax(d.aabb_max[k]);
  }
  const int G = num_arms + 1;
  for (int i = 0; i < G; ++i)
    for (int j = i + 1; j < G; ++j)
      d.groups_apart[i * G + j] = d.groups_apart[j * G + i] =
          (d.group_min[i].array() > d.group_max[j].array() + clearance).any() ||
          (d.group_min[j].array() > d.group_max[i].array() + clearance).any();
}
}  // namespace

namespace {
// How motionInCollision widens the clearance of a check: pair k's by scale * bound[k].
struct Widening {
  const double* bound = nullptr;
  double scale = 0.0, widest = 0.0;  // widest: the largest bound of the pairs checked
};

// inCollision's test of every active pair at the poses of the last updatePoses:
// the first hit, or with `contacts` every one. motionInCollision's: widened, and
// with `hits` the indices of every pair hit; with `only` those pairs alone.
bool checkPairs(const CollisionWorld::Impl& impl, CollisionWorkspace::Data& d, int num_arms, const CollisionQuery& query,
                double clearance, std::vector<CollisionPairInfo>* contacts, const Widening& widening = {},
                std::vector<int>* hits = nullptr, const std::vector<int>* only = nullptr) {
  updateGroups(impl, d, num_arms, clearance + widening.scale * widening.widest);
  const auto& B = impl.bodies;
  bool hit = false;
  const std::vector<int>& active = activePairs(impl, d, query);
  // contacts: in the pairs' own order; a first hit: the workspace's order
  const std::vector<int>& visit = only ? *only : contacts || hits ? active : d.order;
  const int* const order = visit.data();
  const size_t n = visit.size();
  for (size_t i = 0; i < n; ++i) {
    const int k = order[i];
    const auto& p = impl.pairs[k];
    if (p.groups >= 0 && d.groups_apart[p.groups]) continue;
    const double m = (p.kind == PairKind::Self ? impl.self_clearance : clearance) +
                     (widening.bound ? widening.scale * widening.bound[k] : 0.0);
    const Eigen::Vector3d &ca = d.centers[p.a], &cb = d.centers[p.b];
    // Cheap rejection: bounding spheres (or a sphere against a static AABB), then
    // world-aligned bounding boxes, which are much tighter for long links and bars;
    // all widened by the clearance.
    if (p.b_static) {
      const Eigen::Vector3d nearest = ca.cwiseMax(d.aabb_min[p.b]).cwiseMin(d.aabb_max[p.b]);
      if ((nearest - ca).squaredNorm() > (p.radius + m) * (p.radius + m)) continue;
    } else {
      const double r = p.radius + m;
      if ((ca - cb).squaredNorm() > r * r) continue;
    }
    if ((d.aabb_min[p.a].array() > d.aabb_max[p.b].array() + m).any() ||
        (d.aabb_min[p.b].array() > d.aabb_max[p.a].array() + m).any())
      continue;
    const auto &a = B[p.a], &b = B[p.b];
    double gap = 0.0;
    if (impl.narrowPhase(a, d.poses[p.a], b, d.poses[p.b], m, d.certificates[k], gap)) {
      hit = true;
      if (hits) {
        hits->push_back(k);
      } else if (!contacts) {
        std::rotate(d.order.begin() + static_cast<long>(i - (i + 3) / 4), d.order.begin() + static_cast<long>(i),
                    d.order.begin() + static_cast<long>(i + 1));
        return true;
      }
      if (contacts) contacts->push_back({a.name, b.name, p.kind, gap});
    }
  }
  return hit;
}

double queryClearance(const CollisionWorld::Impl& impl, const CollisionQuery& query) {
  const double clearance = query.clearance >= 0 ? query.clearance : impl.clearance;
  if (!std::isfinite(clearance)) throw InvalidInput("collision query: the clearance must be finite");
  return clearance;
}
}  // namespace

bool CollisionWorld::inCollision(CollisionWorkspace& ws, const std::vector<Eigen::VectorXd>& q, const Pose* object_pose,
                                 const CollisionQuery& query, std::vector<CollisionPairInfo>* contacts) const {
  auto& d = *ws.data;
  updatePoses(*this, *impl_, d, q, object_pose);
  return checkPairs(*impl_, d, static_cast<int>(arms_.size()), query, queryClearance(*impl_, query), contacts);
}

bool CollisionWorld::motionInCollision(CollisionWorkspace& ws, const std::vector<Eigen::VectorXd>& qa,
                                       const Pose* object_a, const std::vector<Eigen::VectorXd>& qb,
                                       const Pose* object_b, const CollisionQuery& query) const {
  auto& d = *ws.data;
  const int num_arms = static_cast<int>(arms_.size());
  const double clearance = queryClearance(*impl_, query);
  if (qa.size() != arms_.size() || qb.size() != arms_.size())
    throw InvalidInput("motion query: expected " + std::to_string(arms_.size()) + " joint vectors at each end");
  for (size_t i = 0; i < qa.size(); ++i)
    if (qa[i].size() != arms_[i].dof() || qb[i].size() != arms_[i].dof() || !qa[i].allFinite() || !qb[i].allFinite())
      throw InvalidInput("motion query: arm " + std::to_string(i) + "'s joints have the wrong size or are not finite");
  if (has_object_ && (!object_a || !object_b))
    throw InvalidInput("motion query: the world has an object but a state has no object pose");
  const Pose* Ta = has_object_ ? object_a : nullptr;
  Pose mid_pose = Pose::Identity();
  const Eigen::Vector3d turn = Ta ? logSO3(Ta->linear().transpose() * object_b->linear()) : Eigen::Vector3d::Zero();
  d.mid_q = qa;
  auto place = [&](double s) {  // the bodies at the motion's state s
    for (size_t i = 0; i < qa.size(); ++i) d.mid_q[i] = qa[i] + s * (qb[i] - qa[i]);
    if (Ta) {
      mid_pose.linear() = Ta->linear() * expSO3(s * turn);
      mid_pose.translation() = Ta->translation() + s * (object_b->translation() - Ta->translation());
    }
    updatePoses(*this, *impl_, d, d.mid_q, Ta ? &mid_pose : nullptr);
  };
  place(0.5);
  const std::vector<int>& active = activePairs(*impl_, d, query);
  d.last_origins.resize(arms_.size());
  for (size_t i = 0; i < arms_.size(); ++i) d.last_origins[i] = d.frames[i].back().translation();
  d.widen.resize(impl_->pairs.size());
  impl_->motion.pairBounds(qa, Ta, qb, Ta ? object_b : nullptr, query.holding, d.last_origins, d.centers, active,
                           d.motion_scratch, d.widen);
  double widest = 0.0;
  for (const int k : active) widest = std::max(widest, d.widen[k]);
  // A pair hit where its widening is within the resolution is hit on the motion.
  auto touches = [&](double h) {
    for (const int k : d.hits)
      if (d.widen[k] * h <= kMotionResolution) return true;
    return false;
  };
  // The pairs of different groups at the midpoint: one clear by half its bound is
  // clear on the whole motion. The links of one arm (contact only) at the end.
  d.hits.clear();
  checkPairs(*impl_, d, num_arms, query, clearance, nullptr, {d.widen.data(), 0.5, widest}, &d.hits, &d.active_apart);
  if (touches(0.5)) return true;
  updatePoses(*this, *impl_, d, qb, object_b);
  d.near.clear();
  if (checkPairs(*impl_, d, num_arms, query, clearance, nullptr, {}, &d.near, &d.active_self)) return true;
  if (d.hits.empty()) return false;
  // The end for the pairs not clear: a motion into a collision mostly ends in it.
  if (checkPairs(*impl_, d, num_arms, query, clearance, nullptr, {}, &d.near, &d.hits)) return true;
  // Bisection for the pairs that were not clear: each half is clear for them when its
  // midpoint is, by half the half's bound.
  d.near.swap(d.hits);
  double near_widest = 0.0;
  for (const int k : d.near) near_widest = std::max(near_widest, d.widen[k]);
  d.intervals.assign({{0.5, 1.0}, {0.0, 0.5}});
  for (int checks = 1; !d.intervals.empty(); ++checks) {
    const auto [s0, s1] = d.intervals.back();
    d.intervals.pop_back();
    const double h = 0.5 * (s1 - s0), s = s0 + h;
    place(s);
    d.hits.clear();
    if (!checkPairs(*impl_, d, num_arms, query, clearance, nullptr, {d.widen.data(), h, near_widest}, &d.hits, &d.near))
      continue;
    if (touches(h) || checks >= kMaxMotionChecks) return true;
    d.intervals.emplace_back(s, s1);
    d.intervals.emplace_back(s0, s);
  }
  return false;
}

bool CollisionWorld::inCollision(const std::vector<Eigen::VectorXd>& q, const Pose* object_pose,
                                 const CollisionQuery& query, std::vector<CollisionPairInfo>* contacts) const {
  CollisionWorkspace ws(*this);
  return inCollision(ws, q, object_pose, query, contacts);
}

CollisionPairInfo CollisionWorld::distance(CollisionWorkspace& ws, const std::vector<Eigen::VectorXd>& q,
                                           const Pose* object_pose, const CollisionQuery& query) const {
  auto& d = *ws.data;
  updatePoses(*this, *impl_, d, q, object_pose);
  const auto& B = impl_->bodies;
  CollisionPairInfo best;
  best.distance = std::numeric_limits<double>::infinity();
  for (const auto& p : impl_->pairs) {
    if (!impl_->pairActive(p, query)) continue;
    const auto &a = B[p.a], &b = B[p.b];
    // Lower bound from the bounding spheres (AABB for static bodies): skip pairs that cannot beat the best.
    double bound;
    const Eigen::Vector3d& ca = d.centers[p.a];
    if (b.owner == kEnvironment)
      bound = (ca.cwiseMax(b.aabb_min).cwiseMin(b.aabb_max) - ca).norm() - a.radius;
    else
      bound = (ca - d.centers[p.b]).norm() - a.radius - b.radius;
    if (bound >= best.distance) continue;
    double hull_distance = -1e-9;
    if (a.hull || b.hull) {  // the hulls' distance is a lower bound of the meshes'
      fcl::DistanceResultd hull_result;
      fcl::distance((a.hull ? a.hull : a.geometry).get(), d.poses[p.a], (b.hull ? b.hull : b.geometry).get(), d.poses[p.b],
                    impl_->distance_request, hull_result);
      if (hull_result.min_distance >= best.distance) continue;
      hull_distance = std::min(hull_distance, hull_result.min_distance);
    }
    fcl::DistanceResultd result;
    if (a.bvh || b.bvh) {
      // FCL has no penetration depth for a mesh checked as given (its signed
      // distance of an intersecting BVH fails an assertion): the unsigned distance,
      // and in contact the hulls' penetration (an estimate; negative either way).
      fcl::distance(a.geometry.get(), d.poses[p.a], b.geometry.get(), d.poses[p.b], impl_->unsigned_distance_request,
                    result);
      if (result.min_distance < 1e-9) {  // in contact (FCL may return a denormal for an intersecting BVH)
        fcl::CollisionResultd c;
        result.min_distance =
            fcl::collide(a.geometry.get(), d.poses[p.a], b.geometry.get(), d.poses[p.b], impl_->request, c) > 0
                ? hull_distance
                : 0.0;
      }
    } else {
      fcl::distance(a.geometry.get(), d.poses[p.a], b.geometry.get(), d.poses[p.b], impl_->distance_request, result);
    }
    if (result.min_distance < best.distance) best = {a.name, b.name, p.kind, result.min_distance};
  }
  return best;
}

CollisionPairInfo CollisionWorld::distance(const std::vector<Eigen::VectorXd>& q, const Pose* object_pose,
                                           const CollisionQuery& query) const {
  CollisionWorkspace ws(*this);
  return distance(ws, q, object_pose, query);
}

}  // namespace ikswitch
