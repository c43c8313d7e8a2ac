#include "ikswitch/stage2/placement.hpp"

#include <Eigen/Geometry>

#include <algorithm>
#include <array>
#include <cstdio>
#include <cstdlib>
#include <map>
#include <string>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

// ---------------------------------------------------------------- placement helpers

double clampUnit(double c) { return std::max(-1.0, std::min(1.0, c)); }
double angleBetween(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return std::acos(clampUnit(a.dot(b))); }

struct Topology {
  std::vector<std::array<int, 2>> edge_faces;
  std::vector<std::vector<int>> neighbours;      // per vertex
  std::vector<std::vector<int>> vertex_faces;    // per vertex
};

Topology topology(const ConvexHull& h) {
  const int nv = static_cast<int>(h.vertices.size());
  if (nv < 4 || h.faces.size() < 4 || h.edges.size() < 6)
    throw InvalidInput("placement: the convex hull needs >= 4 vertices, 6 edges and 4 faces");
  for (const auto& v : h.vertices)
    if (!v.allFinite()) throw InvalidInput("placement: a hull vertex has NaN or infinite entries");
  Topology t;
  t.edge_faces.assign(h.edges.size(), {-1, -1});
  t.neighbours.resize(nv);
  t.vertex_faces.resize(nv);
  std::map<std::pair<int, int>, int> edge_of;
  for (size_t e = 0; e < h.edges.size(); ++e) {
    auto [a, b] = h.edges[e];
    if (a < 0 || b < 0 || a >= nv || b >= nv || a == b) throw InvalidInput("placement: a hull edge has a bad vertex index");
    edge_of[{std::min(a, b), std::max(a, b)}] = static_cast<int>(e);
    t.neighbours[a].push_back(b);
    t.neighbours[b].push_back(a);
  }
  for (size_t f = 0; f < h.faces.size(); ++f) {
    const auto& face = h.faces[f];
    if (face.vertices.size() < 3) throw InvalidInput("placement: a hull face has fewer than 3 vertices");
    if (!face.normal.allFinite() || std::abs(face.normal.norm() - 1.0) > 1e-6)
      throw InvalidInput("placement: a hull face normal is not a unit vector");
    for (size_t i = 0; i < face.vertices.size(); ++i) {
      const int a = face.vertices[i], b = face.vertices[(i + 1) % face.vertices.size()];
      if (a < 0 || a >= nv || b < 0 || b >= nv) throw InvalidInput("placement: a hull face has a bad vertex index");
      t.vertex_faces[a].push_back(static_cast<int>(f));
      auto it = edge_of.find({std::min(a, b), std::max(a, b)});
      if (it == edge_of.end()) throw InvalidInput("placement: a hull face side is not in the edge list");
      auto& ef = t.edge_faces[it->second];
      if (ef[0] < 0)
        ef[0] = static_cast<int>(f);
      else if (ef[1] < 0)
        ef[1] = static_cast<int>(f);
      else
        throw InvalidInput("placement: a hull edge is shared by more than two faces");
    }
  }
  for (const auto& ef : t.edge_faces)
    if (ef[1] < 0) throw InvalidInput("placement: a hull edge is not shared by two faces");
  return t;
}

/// A feature chosen for one contact type: its target downward direction in the
/// object frame (the object is turned so that it points along -n), vertices and centre.
struct Feature {
  int index = -1;
  Eigen::Vector3d target;
  std::vector<int> vertices;
  Eigen::Vector3d centre;
  double angle = 0.0;
};

/// The `count` features of `all` that need the least rotation, in that order
/// (stable: ties keep their order).
std::vector<Feature> leastRotation(std::vector<Feature> all, int count) {
  std::stable_sort(all.begin(), all.end(), [](const Feature& a, const Feature& b) { return a.angle < b.angle; });
  if (static_cast<int>(all.size()) > count) all.resize(count);
  return all;
}

/// The faces whose outward normals are closest to the downward direction u, the
/// closest first (`count` of them at most).
std::vector<Feature> faceFeatures(const ConvexHull& h, const Eigen::Vector3d& u, int count) {
  std::vector<Feature> all;
  for (size_t f = 0; f < h.faces.size(); ++f) {
    const auto& face = h.faces[f];
    Feature x;
    x.index = static_cast<int>(f);
    x.target = face.normal;
    x.vertices = face.vertices;
    x.centre.setZero();
    for (int v : face.vertices) x.centre += h.vertices[v];
    x.centre /= static_cast<double>(face.vertices.size());
    x.angle = angleBetween(u, x.target);
    all.push_back(std::move(x));
  }
  return leastRotation(std::move(all), count);
}

/// The `count` features of `all` needing the least rotation: first `all[best]` (the
/// paper's choice for the contact type), then the others by rotation.
std::vector<Feature> bestThenLeastRotation(std::vector<Feature> all, int best, int count) {
  if (best < 0) return {};
  std::vector<Feature> out{all[best]};
  all.erase(all.begin() + best);
  for (auto& f : leastRotation(std::move(all), count - 1)) out.push_back(std::move(f));
  return out;
}

/// The edges reached by the least rotation of u into the (margin-shrunk) arc of
/// the normals of their two faces (each edge then touches alone, parallel to the
/// plane): first the paper's one (least rotation, the lowest among ties), then the
/// others by rotation, `count` in all.
std::vector<Feature> edgeFeatures(const ConvexHull& h, const Topology& t, const Eigen::Vector3d& u, double margin,
                                  int count) {
  std::vector<Feature> all;
  int best = -1;
  double best_low = -1e300, best_angle = 1e300;
  for (size_t e = 0; e < h.edges.size(); ++e) {
    const auto [a, b] = h.edges[e];
    const Eigen::Vector3d d = (h.vertices[b] - h.vertices[a]).normalized();
    Eigen::Vector3d n1 = h.faces[t.edge_faces[e][0]].normal, n2 = h.faces[t.edge_faces[e][1]].normal;
    n1 = (n1 - n1.dot(d) * d).normalized();
    n2 = (n2 - n2.dot(d) * d).normalized();
    const Eigen::Vector3d w = (n2 - n2.dot(n1) * n1).normalized();
    const double arc = std::atan2(n2.dot(w), n2.dot(n1));  // in (0, pi)
    const double lo = arc > 2 * margin ? margin : 0.5 * arc, hi = arc > 2 * margin ? arc - margin : 0.5 * arc;
    const double ua = u.dot(n1), ub = u.dot(w);
    double phi;
    if (std::hypot(ua, ub) < 1e-12) {
      phi = 0.5 * arc;  // u along the edge: every direction of the arc is as far
    } else {
      const double pu = std::atan2(ub, ua);
      if (pu >= lo && pu <= hi) {
        phi = pu;
      } else {
        auto circ = [](double x) { return std::abs(std::remainder(x, 2 * M_PI)); };
        phi = circ(pu - lo) <= circ(pu - hi) ? lo : hi;
      }
    }
    Feature f;
    f.index = static_cast<int>(e);
    f.target = std::cos(phi) * n1 + std::sin(phi) * w;
    f.vertices = {a, b};
    f.centre = 0.5 * (h.vertices[a] + h.vertices[b]);
    f.angle = angleBetween(u, f.target);
    const double low = u.dot(f.centre);  // larger = lower
    if (f.angle < best_angle - 1e-12 || (f.angle < best_angle + 1e-12 && low > best_low)) {
      best = static_cast<int>(e);
      best_angle = f.angle;
      best_low = low;
    }
    all.push_back(std::move(f));
  }
  return bestThenLeastRotation(std::move(all), best, count);
}

/// The vertices made to touch alone by the least rotation: u is turned, if needed,
/// along the geodesic towards the centre of a vertex's normal cone until it lies
/// `margin` inside the cone (every neighbour w: x . (v - w)/|v - w| >= sin margin).
/// First the paper's one (the lowest vertex, the least rotation among ties), then
/// the others by rotation, `count` in all.
std::vector<Feature> vertexFeatures(const ConvexHull& h, const Topology& t, const Eigen::Vector3d& u, double margin,
                                    double tie, int count) {
  double top = -1e300;
  for (const auto& v : h.vertices) top = std::max(top, u.dot(v));
  std::vector<Feature> all;
  int best = -1;
  double best_angle = 1e300;
  const double s = std::sin(margin);
  for (size_t i = 0; i < h.vertices.size(); ++i) {
    const Eigen::Vector3d& v = h.vertices[i];
    const bool lowest = u.dot(v) >= top - tie;
    if (!lowest && count <= 1) continue;
    std::vector<Eigen::Vector3d> dirs;
    for (int w : t.neighbours[i]) dirs.push_back((v - h.vertices[w]).normalized());
    auto inside = [&](const Eigen::Vector3d& x) {
      for (const auto& e : dirs)
        if (x.dot(e) < s) return false;
      return true;
    };
    Eigen::Vector3d target = u;
    if (!inside(u)) {
      Eigen::Vector3d c = Eigen::Vector3d::Zero();
      for (int f : t.vertex_faces[i]) c += h.faces[f].normal;
      c.normalize();
      target = c;
      if (inside(c)) {  // the feasible part of the geodesic u -> c is [tau*, 1]: bisect tau*
        const double omega = angleBetween(u, c);
        Eigen::Vector3d perp = c - c.dot(u) * u;
        if (omega > 1e-12 && perp.norm() > 1e-12) {
          perp.normalize();
          double lo = 0.0, hi = 1.0;
          for (int it = 0; it < 50; ++it) {
            const double mid = 0.5 * (lo + hi);
            const Eigen::Vector3d x = std::cos(mid * omega) * u + std::sin(mid * omega) * perp;
            (inside(x) ? hi : lo) = mid;
          }
          target = std::cos(hi * omega) * u + std::sin(hi * omega) * perp;
        }
      }
    }
    Feature f;
    f.index = static_cast<int>(i);
    f.target = target;
    f.vertices = {static_cast<int>(i)};
    f.centre = v;
    f.angle = angleBetween(u, target);
    if (lowest && f.angle < best_angle) {
      best = static_cast<int>(all.size());
      best_angle = f.angle;
    }
    all.push_back(std::move(f));
  }
  return bestThenLeastRotation(std::move(all), best, count);
}

/// Throws InvalidInput naming the first placement option out of its range.
void checkOptions(const PlacementOptions& o) {
  if (o.features_per_type < 1) throw InvalidInput("placement: features_per_type must be >= 1");
  if (o.lateral_samples < 1) throw InvalidInput("placement: lateral_samples must be >= 1");
  if (!std::isfinite(o.lateral_perturbation) || o.lateral_perturbation < 0)
    throw InvalidInput("placement: lateral_perturbation must be finite and >= 0");
  if (!(o.max_rotation >= 0 && o.max_rotation <= M_PI)) throw InvalidInput("placement: max_rotation must be in [0, pi]");
  if (!std::isfinite(o.max_drop) || o.max_drop < 0) throw InvalidInput("placement: max_drop must be finite and >= 0");
  if (!(o.feature_margin >= 0 && o.feature_margin < M_PI / 4))
    throw InvalidInput("placement: feature_margin must be in [0, pi/4)");
}

/// The tolerance within which two hull vertices are equally low: 1e-9 of the hull's
/// radius about its vertex centroid (at least 1e-9).
double tieTolerance(const ConvexHull& hull) {
  Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
  for (const auto& v : hull.vertices) centroid += v;
  centroid /= static_cast<double>(hull.vertices.size());
  double radius = 0;
  for (const auto& v : hull.vertices) radius = std::max(radius, (v - centroid).norm());
  return 1e-9 * std::max(radius, 1.0);
}

/// A support surface's plane: its pose, normal n and origin, with the height of a
/// point above it and whether a point lies within its (grown) extents.
struct SupportPlane {
  const SupportSurface& s;
  Pose S, S_inv;
  Eigen::Vector3d n, o_s;

  double height(const Pose& P, const Eigen::Vector3d& v) const { return n.dot(P * v - o_s); }
  bool inExtents(const Eigen::Vector3d& world, double grow) const {
    const Eigen::Vector3d q = S_inv * world;
    return std::abs(q.x()) <= s.half_extents.x() + grow && std::abs(q.y()) <= s.half_extents.y() + grow;
  }
};

/// The plane of support `s`, after checking its fields (the error names the support and the field).
SupportPlane supportPlane(const SupportSurface& s) {
  const std::string what = "placement: support '" + s.name + "'";
  const Pose S = checkedPose(s.pose.matrix(), what + " pose");
  if (!s.half_extents.allFinite() || (s.half_extents.array() < 0).any())
    throw InvalidInput(what + ": half_extents must be finite and >= 0");
  if (!std::isfinite(s.friction) || s.friction < 0) throw InvalidInput(what + ": friction must be finite and >= 0");
  return {s, S, S.inverse(), S.linear().col(2), S.translation()};
}

/// Whether the object at X is above the plane: its lowest hull vertex on it or at most
/// max_drop above it, within the extents grown by the lateral perturbation.
bool isAbove(const ConvexHull& hull, const Pose& X, const SupportPlane& plane, const PlacementOptions& o) {
  int lowest = 0;
  double h_min = 1e300;
  for (size_t i = 0; i < hull.vertices.size(); ++i) {
    const double h = plane.height(X, hull.vertices[i]);
    if (h < h_min) {
      h_min = h;
      lowest = static_cast<int>(i);
    }
  }
  if (h_min < -1e-6 || h_min > o.max_drop) return false;
  return plane.inExtents(X * hull.vertices[lowest], o.lateral_perturbation + 1e-12);
}

/// The hull's features of one contact type for the downward direction u (object
/// frame), at most `features_per_type`; none when that type is switched off.
std::vector<Feature> contactFeatures(Placement::Contact type, const ConvexHull& hull, const Topology& topo,
                                     const Eigen::Vector3d& u, const PlacementOptions& o, double tie) {
  const int k = o.features_per_type;
  if (type == Placement::Contact::Face) return o.face ? faceFeatures(hull, u, k) : std::vector<Feature>{};
  if (type == Placement::Contact::Edge)
    return o.edge ? edgeFeatures(hull, topo, u, o.feature_margin, k) : std::vector<Feature>{};
  return o.vertex ? vertexFeatures(hull, topo, u, o.feature_margin, tie, k) : std::vector<Feature>{};
}

/// The object at X turned about the feature's centre so that the feature's target
/// direction points along -n, then moved along -n until the feature is on the plane.
Pose restingPose(const ConvexHull& hull, const Pose& X, const Feature& f, const SupportPlane& plane) {
  const Eigen::Vector3d& n = plane.n;
  const Eigen::Matrix3d W =
      Eigen::Quaterniond::FromTwoVectors(X.linear() * f.target, -n).normalized().toRotationMatrix();
  const Eigen::Vector3d c = X * f.centre;
  Pose P = Pose::Identity();
  P.linear() = W * X.linear();
  P.translation() = c + W * (X.translation() - c);
  double low = 1e300;
  for (const auto& v : hull.vertices) low = std::min(low, plane.height(P, v));
  P.translation() -= low * n;
  return P;
}

/// Appends the resting pose P and lateral_samples - 1 random shifts of it (uniform over a
/// disc of radius lateral_perturbation in the plane), each whose contacts all lie on the support.
void appendShifted(std::vector<Placement>& out, const ConvexHull& hull, const Pose& P, const Feature& f,
                   Placement::Contact type, int support, const SupportPlane& plane, const PlacementOptions& o,
                   std::mt19937_64& rng) {
  std::uniform_real_distribution<double> unit(0.0, 1.0);
  const Pose& S = plane.S;
  for (int k = 0; k < o.lateral_samples; ++k) {
    Eigen::Vector3d shift = Eigen::Vector3d::Zero();
    if (k > 0) {
      const double r = o.lateral_perturbation * std::sqrt(unit(rng)), a = 2.0 * M_PI * unit(rng);
      shift = r * (std::cos(a) * S.linear().col(0) + std::sin(a) * S.linear().col(1));
    }
    Placement pl;
    pl.pose = P;
    pl.pose.translation() += shift;
    pl.type = type;
    pl.support = support;
    pl.feature = f.index;
    pl.rotation = f.angle;
    bool inside = true;
    for (int v : f.vertices) {
      Eigen::Vector3d p = pl.pose * hull.vertices[v];
      p -= plane.height(pl.pose, hull.vertices[v]) * plane.n;  // exactly on the plane (removes rounding)
      if (!plane.inExtents(p, 1e-12)) {
        inside = false;
        break;
      }
      pl.contacts.push_back({p, plane.n, plane.s.friction});
    }
    if (inside) out.push_back(std::move(pl));
  }
}

}  // namespace

// ---------------------------------------------------------------- placement

std::vector<Placement> placementCandidates(const ConvexHull& hull, const Pose& object_pose,
                                           const std::vector<SupportSurface>& supports, std::mt19937_64& rng,
                                           const PlacementOptions& o) {
  const Pose X = checkedPose(object_pose.matrix(), "placement: object pose");
  checkOptions(o);
  const Topology topo = topology(hull);
  const double tie = tieTolerance(hull);

  std::vector<Placement> out;
  for (size_t si = 0; si < supports.size(); ++si) {
    const SupportPlane plane = supportPlane(supports[si]);
    if (!isAbove(hull, X, plane, o)) continue;
    const Eigen::Vector3d u = X.linear().transpose() * (-plane.n);  // downward direction, object frame
    for (Placement::Contact type : {Placement::Contact::Face, Placement::Contact::Edge, Placement::Contact::Vertex}) {
      for (const Feature& f : contactFeatures(type, hull, topo, u, o, tie)) {
        if (f.index < 0 || f.angle > o.max_rotation + 1e-12) continue;
        const Pose P = restingPose(hull, X, f, plane);
        // A feature that its turn did not bring down to the plane (a vertex whose normal
        // cone the bisection could not enter) touches nowhere: no placement.
        bool on_plane = true;
        for (int v : f.vertices) on_plane = on_plane && plane.height(P, hull.vertices[v]) <= 1e-9;
        if (!on_plane) continue;
        appendShifted(out, hull, P, f, type, static_cast<int>(si), plane, o, rng);
      }
    }
  }
  return out;
}

}  // namespace ikswitch
