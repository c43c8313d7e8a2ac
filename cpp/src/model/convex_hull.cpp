#include "ikswitch/model/convex_hull.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <cmath>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "ikswitch/core/error.hpp"

// Qhull's reentrant C API (headers carry their own extern "C").
#include <libqhull_r/libqhull_r.h>
#include <libqhull_r/poly_r.h>

namespace ikswitch {

namespace {

constexpr double kNormalMergeTol = 1e-9;  // triangles whose outward normals differ by less form one face

// ---------------------------------------------------------------- Qhull

/// Outward normal and input point ids of each (triangulated) Qhull facet.
struct Facet {
  Eigen::Vector3d normal;
  std::vector<int> points;
};

std::vector<Facet> qhullFacets(const std::vector<Eigen::Vector3d>& points) {
  std::vector<coordT> coords(3 * points.size());
  for (size_t i = 0; i < points.size(); ++i)
    for (int k = 0; k < 3; ++k) coords[3 * i + k] = points[i][k];

  // Qhull's messages go to a memory stream, for the exception text.
  char* err_buf = nullptr;
  size_t err_len = 0;
  FILE* err = open_memstream(&err_buf, &err_len);
  qhT qh_qh;
  qhT* qh = &qh_qh;
  qh_zero(qh, err);
  char flags[] = "qhull Qt";  // triangulated output; coplanar triangles are merged into faces below
  const int code = qh_new_qhull(qh, 3, static_cast<int>(points.size()), coords.data(), False, flags, nullptr, err);
  std::vector<Facet> facets;
  if (code == 0) {
    facetT* facet;
    vertexT *vertex, **vertexp;
    FORALLfacets {
      Facet f;
      f.normal = Eigen::Vector3d(facet->normal[0], facet->normal[1], facet->normal[2]);
      FOREACHvertex_(facet->vertices) f.points.push_back(qh_pointid(qh, vertex->point));
      facets.push_back(std::move(f));
    }
  }
  qh_freeqhull(qh, !qh_ALL);
  int curlong, totlong;
  qh_memfreeshort(qh, &curlong, &totlong);
  std::string message;
  if (err) {
    std::fclose(err);
    if (err_buf) message.assign(err_buf, err_len);
  }
  std::free(err_buf);

  if (code != 0) {
    message = message.substr(0, message.find('\n'));
    throw InvalidInput("convex hull: Qhull failed (exit code " + std::to_string(code) +
                       "), e.g. the points are flat: " + message);
  }
  return facets;
}

/// Points of the 2D convex hull of `pts` (indices into it), counter-clockwise,
/// collinear points dropped (Andrew's monotone chain).
std::vector<int> convexPolygon(const std::vector<Eigen::Vector2d>& pts, double eps) {
  std::vector<int> order(pts.size());
  for (size_t i = 0; i < pts.size(); ++i) order[i] = static_cast<int>(i);
  std::sort(order.begin(), order.end(), [&](int a, int b) {
    return pts[a].x() < pts[b].x() || (pts[a].x() == pts[b].x() && pts[a].y() < pts[b].y());
  });
  auto cross = [&](int o, int a, int b) {
    const Eigen::Vector2d p = pts[a] - pts[o], q = pts[b] - pts[o];
    return p.x() * q.y() - p.y() * q.x();
  };
  std::vector<int> hull(2 * order.size());
  size_t k = 0;
  for (int i : order) {  // lower chain
    while (k >= 2 && cross(hull[k - 2], hull[k - 1], i) <= eps) --k;
    hull[k++] = i;
  }
  for (size_t j = order.size() - 1, t = k + 1; j-- > 0;) {  // upper chain
    const int i = order[j];
    while (k >= t && cross(hull[k - 2], hull[k - 1], i) <= eps) --k;
    hull[k++] = i;
  }
  hull.resize(k > 1 ? k - 1 : k);
  return hull;
}

// ---------------------------------------------------------------- shapes

/// Unit vectors of a once-subdivided icosahedron (42 points) and the distance
/// from the origin to the nearest face of their hull.
const std::pair<std::vector<Eigen::Vector3d>, double>& geodesicSphere() {
  static const std::pair<std::vector<Eigen::Vector3d>, double> sphere = [] {
    const double phi = 0.5 * (1.0 + std::sqrt(5.0));
    std::vector<Eigen::Vector3d> ico;
    for (double a : {-1.0, 1.0})
      for (double b : {-phi, phi}) {
        ico.emplace_back(0, a, b);
        ico.emplace_back(a, b, 0);
        ico.emplace_back(b, 0, a);
      }
    std::vector<Eigen::Vector3d> pts;
    for (const auto& v : ico) pts.push_back(v.normalized());
    for (size_t i = 0; i < ico.size(); ++i)
      for (size_t j = i + 1; j < ico.size(); ++j)
        if (std::abs((ico[i] - ico[j]).squaredNorm() - 4.0) < 1e-9) pts.push_back((ico[i] + ico[j]).normalized());
    const ConvexHull h = computeConvexHull(pts);
    double inradius = 1.0;
    for (const auto& f : h.faces) inradius = std::min(inradius, f.normal.dot(h.vertices[f.vertices[0]]));
    return std::make_pair(pts, inradius);
  }();
  return sphere;
}

}  // namespace

void appendShapePoints(const PlacedShape& s, std::vector<Eigen::Vector3d>& out) {
  const Eigen::Vector3d& d = s.shape.size;
  switch (s.shape.type) {
    case Shape::Type::Box:
      for (int i = 0; i < 8; ++i)
        out.push_back(s.local * Eigen::Vector3d((i & 1 ? 0.5 : -0.5) * d.x(), (i & 2 ? 0.5 : -0.5) * d.y(),
                                                (i & 4 ? 0.5 : -0.5) * d.z()));
      break;
    case Shape::Type::Cylinder: {
      constexpr int n = 16;
      const double r = d.x() / std::cos(M_PI / n);  // circumscribed 16-gon
      for (int i = 0; i < n; ++i) {
        const double a = 2.0 * M_PI * i / n;
        for (double z : {-0.5 * d.y(), 0.5 * d.y()})
          out.push_back(s.local * Eigen::Vector3d(r * std::cos(a), r * std::sin(a), z));
      }
      break;
    }
    case Shape::Type::Sphere: {
      const auto& [unit, inradius] = geodesicSphere();
      for (const auto& u : unit) out.push_back(s.local * Eigen::Vector3d(d.x() / inradius * u));
      break;
    }
    case Shape::Type::Mesh:
      for (const auto& v : s.shape.mesh->vertices) out.push_back(s.local * v);
      break;
  }
}

// ---------------------------------------------------------------- hull

ConvexHull computeConvexHull(const std::vector<Eigen::Vector3d>& points) {
  if (points.size() < 4) throw InvalidInput("convex hull: needs at least 4 points");
  for (const auto& p : points)
    if (!p.allFinite()) throw InvalidInput("convex hull: a point has NaN or infinite entries");
  const std::vector<Facet> facets = qhullFacets(points);

  Eigen::Vector3d lo = points[0], hi = points[0];
  for (const auto& p : points) {
    lo = lo.cwiseMin(p);
    hi = hi.cwiseMax(p);
  }
  const double size = std::max((hi - lo).norm(), 1e-300);

  // Group the triangles by outward normal: on a convex polytope one normal is one face.
  struct Group {
    Eigen::Vector3d normal;
    std::vector<int> points;
  };
  std::vector<Group> groups;
  for (const auto& f : facets) {
    auto it = std::find_if(groups.begin(), groups.end(),
                           [&](const Group& g) { return (g.normal - f.normal).norm() < kNormalMergeTol; });
    if (it == groups.end()) {
      groups.push_back({f.normal, {}});
      it = groups.end() - 1;
    }
    it->points.insert(it->points.end(), f.points.begin(), f.points.end());
  }

  ConvexHull hull;
  std::map<int, int> vertex_of;  // input point id -> hull vertex
  std::map<std::pair<int, int>, bool> edge_seen;
  for (auto& g : groups) {
    std::sort(g.points.begin(), g.points.end());
    g.points.erase(std::unique(g.points.begin(), g.points.end()), g.points.end());
    const Eigen::Vector3d n = g.normal.normalized();
    Eigen::Index k;
    n.cwiseAbs().minCoeff(&k);
    const Eigen::Vector3d e1 = n.cross(Eigen::Vector3d::Unit(k)).normalized(), e2 = n.cross(e1);  // e1 x e2 = n
    std::vector<Eigen::Vector2d> flat;
    for (int id : g.points) flat.emplace_back(e1.dot(points[id]), e2.dot(points[id]));
    const std::vector<int> poly = convexPolygon(flat, 1e-12 * size * size);
    if (poly.size() < 3) continue;  // a sliver of zero area
    ConvexHull::Face face;
    face.normal = n;
    for (int j : poly) {
      const int id = g.points[j];
      auto [it, fresh] = vertex_of.emplace(id, static_cast<int>(hull.vertices.size()));
      if (fresh) hull.vertices.push_back(points[id]);
      face.vertices.push_back(it->second);
    }
    for (size_t i = 0; i < face.vertices.size(); ++i) {
      const int a = face.vertices[i], b = face.vertices[(i + 1) % face.vertices.size()];
      if (!edge_seen.emplace(std::make_pair(std::min(a, b), std::max(a, b)), true).second) continue;
      hull.edges.emplace_back(std::min(a, b), std::max(a, b));
    }
    hull.faces.push_back(std::move(face));
  }
  const long euler = static_cast<long>(hull.vertices.size()) - static_cast<long>(hull.edges.size()) +
                     static_cast<long>(hull.faces.size());
  if (euler != 2 || hull.faces.size() < 4)
    throw InvalidInput("convex hull: degenerate result (V - E + F = " + std::to_string(euler) + ")");
  return hull;
}

ConvexHull computeConvexHull(const RigidBody& body) {
  if (body.shapes.empty()) throw InvalidInput("convex hull: body '" + body.name + "' has no collision shape");
  std::vector<Eigen::Vector3d> points;
  for (const auto& s : body.shapes) {
    if (!s.shape.size.allFinite() || (s.shape.type != Shape::Type::Mesh && (s.shape.size.array() < 0).any()))
      throw InvalidInput("convex hull: shape '" + s.name + "' has a negative or non-finite size");
    appendShapePoints(s, points);
  }
  return computeConvexHull(points);
}

}  // namespace ikswitch
