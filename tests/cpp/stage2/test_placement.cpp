// Convex hulls (Qhull) and placement candidates (SamplePlacementConfig).
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/stage2/placement.hpp>
#include <ikswitch/stage2/static_equilibrium.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>

#include "../test_common.hpp"

using ikswitch::computeConvexHull;
using ikswitch::ConvexHull;
using ikswitch::Placement;
using ikswitch::PlacementOptions;
using ikswitch::placementCandidates;
using ikswitch::Pose;
using ikswitch::RigidBody;
using ikswitch::Shape;
using ikswitch::SupportSurface;
using Eigen::Vector3d;

namespace {

RigidBody body(const Shape& shape, const Pose& local = Pose::Identity()) {
  RigidBody b;
  b.name = "body";
  b.root_link = "root";
  b.shapes.push_back({"root", "shape", local, shape});
  b.mass = 1.0;
  return b;
}

SupportSurface floorSurface(double half = 1.0, double mu = 0.4) {
  SupportSurface s;
  s.name = "floor";
  s.half_extents = {half, half};
  s.friction = mu;
  return s;
}

Pose tilted(double angle, const Vector3d& axis, const Vector3d& p) {
  Pose X = Pose::Identity();
  X.linear() = Eigen::AngleAxisd(angle, axis.normalized()).toRotationMatrix();
  X.translation() = p;
  return X;
}

/// One contact type, and of it the paper's feature only (the least rotation).
PlacementOptions only(Placement::Contact type, int samples = 1) {
  PlacementOptions o;
  o.features_per_type = 1;
  o.vertex = type == Placement::Contact::Vertex;
  o.edge = type == Placement::Contact::Edge;
  o.face = type == Placement::Contact::Face;
  o.lateral_samples = samples;
  return o;
}

/// Heights of the hull's vertices above the plane z = z0 at pose P.
std::vector<double> heights(const ConvexHull& h, const Pose& P, double z0 = 0.0) {
  std::vector<double> z;
  for (const auto& v : h.vertices) z.push_back((P * v).z() - z0);
  return z;
}

int countNear(const std::vector<double>& z, double tol = 1e-9) {
  int n = 0;
  for (double x : z) n += std::abs(x) < tol;
  return n;
}

double minOf(const std::vector<double>& z) { return *std::min_element(z.begin(), z.end()); }

}  // namespace

TEST(Placement, BoxHull) {
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  EXPECT_EQ(h.vertices.size(), 8u);
  EXPECT_EQ(h.edges.size(), 12u);
  ASSERT_EQ(h.faces.size(), 6u);
  for (const auto& f : h.faces) {
    EXPECT_EQ(f.vertices.size(), 4u);
    EXPECT_NEAR(f.normal.norm(), 1.0, 1e-12);
    EXPECT_NEAR(f.normal.cwiseAbs().maxCoeff(), 1.0, 1e-12);  // axis aligned
    // every vertex of the face on its plane, the rest of the hull behind it
    const double d = f.normal.dot(h.vertices[f.vertices[0]]);
    for (int v : f.vertices) EXPECT_NEAR(f.normal.dot(h.vertices[v]), d, 1e-12);
    for (const auto& v : h.vertices) EXPECT_LE(f.normal.dot(v), d + 1e-12);
    // counter-clockwise seen from outside
    const Vector3d a = h.vertices[f.vertices[0]], b = h.vertices[f.vertices[1]], c = h.vertices[f.vertices[2]];
    EXPECT_GT((b - a).cross(c - b).dot(f.normal), 0);
  }
  for (const auto& v : h.vertices) EXPECT_NEAR(v.cwiseAbs().cwiseQuotient(Vector3d(0.1, 0.15, 0.05)).sum(), 3, 1e-12);
}

TEST(Placement, CylinderAndSphereHullsContainTheShape) {
  const ConvexHull c = computeConvexHull(body(Shape::cylinder(0.05, 0.2)));
  EXPECT_EQ(c.vertices.size(), 32u);
  EXPECT_EQ(c.edges.size(), 48u);
  EXPECT_EQ(c.faces.size(), 18u);
  for (const auto& f : c.faces) {
    const double d = f.normal.dot(c.vertices[f.vertices[0]]);
    EXPECT_GE(d, (std::abs(f.normal.z()) > 0.5 ? 0.1 : 0.05) - 1e-12);  // caps at 0.1, sides tangent at r
    EXPECT_LE(d, (std::abs(f.normal.z()) > 0.5 ? 0.1 : 0.05) + 1e-12);
  }
  const ConvexHull s = computeConvexHull(body(Shape::sphere(0.1), test::translation(1, 2, 3)));
  EXPECT_EQ(s.vertices.size(), 42u);
  EXPECT_EQ(s.edges.size(), 120u);
  EXPECT_EQ(s.faces.size(), 80u);
  double nearest = 1e9;
  for (const auto& f : s.faces) nearest = std::min(nearest, f.normal.dot(s.vertices[f.vertices[0]] - Vector3d(1, 2, 3)));
  EXPECT_NEAR(nearest, 0.1, 1e-12);  // circumscribed: the nearest face is tangent to the sphere
}

TEST(Placement, FaceDownRemovesTheTilt) {
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  const double tilt = 0.1;
  const Pose X = tilted(tilt, Vector3d(1, 2, 0), Vector3d(0.1, -0.05, 0.2));
  std::mt19937_64 rng(1);
  const auto ps = placementCandidates(h, X, {floorSurface()}, rng, only(Placement::Contact::Face));
  ASSERT_EQ(ps.size(), 1u);
  const Placement& p = ps[0];
  EXPECT_EQ(p.type, Placement::Contact::Face);
  EXPECT_EQ(p.support, 0);
  ASSERT_EQ(p.contacts.size(), 4u);
  for (const auto& c : p.contacts) {
    EXPECT_NEAR(c.point.z(), 0.0, 1e-12);
    EXPECT_EQ(c.normal, Vector3d::UnitZ());
    EXPECT_DOUBLE_EQ(c.friction, 0.4);
  }
  // Lands flat: the box's z axis vertical, its centre at half its height, the tilt undone.
  EXPECT_NEAR(p.pose.linear().col(2).z(), 1.0, 1e-12);
  EXPECT_NEAR(p.pose.translation().z(), 0.05, 1e-12);
  EXPECT_NEAR(ikswitch::rotationAngle(p.pose.linear(), X.linear()), tilt, 1e-9);
  EXPECT_NEAR(p.rotation, tilt, 1e-9);
  const auto z = heights(h, p.pose);
  EXPECT_EQ(countNear(z), 4);
  EXPECT_GE(minOf(z), -1e-12);
  // Turned about the bottom face's centre: its horizontal position is kept.
  const Vector3d centre(0, 0, -0.05);
  EXPECT_NEAR(((p.pose * centre) - (X * centre)).head<2>().norm(), 0.0, 1e-12);

  // The placed 1 kg box stands by itself (part 1).
  const auto eq = ikswitch::checkStaticEquilibrium(1.0, p.pose * Vector3d::Zero(), p.contacts, {});
  EXPECT_TRUE(eq.feasible) << eq.reason;
  EXPECT_NEAR(eq.support_forces[0].z() + eq.support_forces[1].z() + eq.support_forces[2].z() + eq.support_forces[3].z(),
              9.81, 1e-6);
}

TEST(Placement, EdgeAndVertexContacts) {
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  const Pose X = tilted(0.1, Vector3d(1, 2, 0), Vector3d(0.1, -0.05, 0.2));
  std::mt19937_64 rng(2);

  const auto edge = placementCandidates(h, X, {floorSurface()}, rng, only(Placement::Contact::Edge));
  ASSERT_EQ(edge.size(), 1u);
  EXPECT_EQ(edge[0].type, Placement::Contact::Edge);
  ASSERT_EQ(edge[0].contacts.size(), 2u);
  for (const auto& c : edge[0].contacts) EXPECT_NEAR(c.point.z(), 0.0, 1e-12);
  auto z = heights(h, edge[0].pose);
  EXPECT_GE(minOf(z), -1e-9);
  EXPECT_EQ(countNear(z, 1e-6), 2);  // the edge alone touches
  // The downward direction in the box frame is u = (2, -1, 0) sin(0.1) / sqrt 5 - cos(0.1) z: the
  // 0.3 m bottom edge along y on the +x side is the one tilted least, by asin(|u_y|).
  EXPECT_NEAR(edge[0].rotation, std::asin(std::sin(0.1) / std::sqrt(5.0)), 1e-9);
  EXPECT_NEAR((edge[0].contacts[0].point - edge[0].contacts[1].point).norm(), 0.3, 1e-12);
  for (const auto& c : edge[0].contacts) EXPECT_NEAR((edge[0].pose.inverse() * c.point).x(), 0.1, 1e-12);

  const auto vertex = placementCandidates(h, X, {floorSurface()}, rng, only(Placement::Contact::Vertex));
  ASSERT_EQ(vertex.size(), 1u);
  ASSERT_EQ(vertex[0].contacts.size(), 1u);
  EXPECT_NEAR(vertex[0].contacts[0].point.z(), 0.0, 1e-12);
  z = heights(h, vertex[0].pose);
  EXPECT_GE(minOf(z), -1e-9);
  EXPECT_EQ(countNear(z, 1e-6), 1);
  EXPECT_LT(vertex[0].rotation, 0.1);

  // A box lying flat: edge and vertex placements tilt it by the feature margin.
  const Pose flat = test::translation(0, 0, 0.3);
  const auto tipped = placementCandidates(h, flat, {floorSurface()}, rng, only(Placement::Contact::Edge));
  ASSERT_EQ(tipped.size(), 1u);
  EXPECT_NEAR(tipped[0].rotation, PlacementOptions{}.feature_margin, 1e-9);
  EXPECT_EQ(countNear(heights(h, tipped[0].pose), 1e-6), 2);
  const auto corner = placementCandidates(h, flat, {floorSurface()}, rng, only(Placement::Contact::Vertex));
  ASSERT_EQ(corner.size(), 1u);
  EXPECT_EQ(countNear(heights(h, corner[0].pose), 1e-6), 1);
  EXPECT_LE(corner[0].rotation, PlacementOptions{}.max_rotation);

  // A 1 kg box on an edge with its COM off the edge: not in equilibrium alone.
  const auto& e = tipped[0];
  EXPECT_FALSE(ikswitch::checkStaticEquilibrium(1.0, e.pose * Vector3d::Zero(), e.contacts, {}).feasible);

  // All three types by default, face first.
  const auto all = placementCandidates(h, X, {floorSurface()}, rng, [] {
    PlacementOptions o;
    o.lateral_samples = 1;
    o.features_per_type = 1;
    return o;
  }());
  ASSERT_EQ(all.size(), 3u);
  EXPECT_EQ(all[0].type, Placement::Contact::Face);
  EXPECT_EQ(all[1].type, Placement::Contact::Edge);
  EXPECT_EQ(all[2].type, Placement::Contact::Vertex);

  // Too much tilt needed: nothing.
  PlacementOptions o = only(Placement::Contact::Face);
  o.max_rotation = 0.05;
  EXPECT_TRUE(placementCandidates(h, X, {floorSurface()}, rng, o).empty());
}

// features_per_type > 1: the paper's feature first, then the other features of its
// type by rotation, each a placement of its own kind (a face flat, an edge or a vertex
// touching alone, the rest of the hull above the plane).
TEST(Placement, SeveralFeaturesPerType) {
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  const Pose X = tilted(0.1, Vector3d(1, 2, 0), Vector3d(0.1, -0.05, 0.2));
  for (auto type : {Placement::Contact::Face, Placement::Contact::Edge, Placement::Contact::Vertex}) {
    std::mt19937_64 rng(3), rng1(3);
    PlacementOptions o = only(type);
    o.max_rotation = M_PI;
    const auto first = placementCandidates(h, X, {floorSurface()}, rng1, o);
    o.features_per_type = 3;
    const auto ps = placementCandidates(h, X, {floorSurface()}, rng, o);
    ASSERT_EQ(first.size(), 1u);
    ASSERT_EQ(ps.size(), 3u);
    EXPECT_EQ(ps[0].feature, first[0].feature);
    EXPECT_TRUE(ps[0].pose.isApprox(first[0].pose, 1e-12));
    const size_t touching = type == Placement::Contact::Face ? 4 : type == Placement::Contact::Edge ? 2 : 1;
    for (size_t k = 0; k < ps.size(); ++k) {
      EXPECT_EQ(ps[k].type, type);
      EXPECT_EQ(ps[k].contacts.size(), touching);
      const auto z = heights(h, ps[k].pose);
      EXPECT_GE(minOf(z), -1e-9);
      EXPECT_EQ(countNear(z, 1e-6), static_cast<int>(touching));
      // The rotation is the one the placement applies.
      EXPECT_NEAR(ikswitch::rotationAngle(ps[k].pose.linear(), X.linear()), ps[k].rotation, 1e-9);
      for (size_t j = 0; j < k; ++j) EXPECT_NE(ps[j].feature, ps[k].feature);
      if (k > 0) EXPECT_GE(ps[k].rotation, ps[0].rotation - 1e-12);
      if (k > 1) EXPECT_GE(ps[k].rotation, ps[k - 1].rotation - 1e-12);
    }
  }
  // The box's faces by rotation: the bottom (0.1 rad), then two sides (about pi/2).
  std::mt19937_64 rng(4);
  PlacementOptions o = only(Placement::Contact::Face);
  o.features_per_type = 3;
  o.max_rotation = M_PI;
  const auto faces = placementCandidates(h, X, {floorSurface()}, rng, o);
  ASSERT_EQ(faces.size(), 3u);
  EXPECT_NEAR(faces[0].rotation, 0.1, 1e-9);
  EXPECT_GT(faces[1].rotation, 1.3);
  // Past max_rotation (pi/3 by default) only the bottom face is left.
  o.max_rotation = M_PI / 3;
  EXPECT_EQ(placementCandidates(h, X, {floorSurface()}, rng, o).size(), 1u);
  o.features_per_type = 0;
  EXPECT_THROW(placementCandidates(h, X, {floorSurface()}, rng, o), ikswitch::InvalidInput);
}

TEST(Placement, LateralPerturbations) {
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  const Pose X = tilted(0.1, Vector3d(1, 2, 0), Vector3d(0.1, -0.05, 0.2));
  std::mt19937_64 rng(3);
  PlacementOptions o = only(Placement::Contact::Face, 50);
  o.lateral_perturbation = 0.03;
  const auto ps = placementCandidates(h, X, {floorSurface()}, rng, o);
  ASSERT_EQ(ps.size(), 50u);
  double largest = 0;
  for (const auto& p : ps) {
    const Vector3d d = p.pose.translation() - ps[0].pose.translation();
    EXPECT_NEAR(d.z(), 0.0, 1e-12);
    EXPECT_LE(d.head<2>().norm(), 0.03 + 1e-12);
    EXPECT_TRUE(p.pose.linear().isApprox(ps[0].pose.linear(), 1e-12));
    largest = std::max(largest, d.norm());
    ASSERT_EQ(p.contacts.size(), 4u);
    for (const auto& c : p.contacts) EXPECT_NEAR(c.point.z(), 0.0, 1e-12);
    EXPECT_GE(minOf(heights(h, p.pose)), -1e-12);
  }
  EXPECT_GT(largest, 0.01);  // the copies do move
}

TEST(Placement, RaisedSurfaceExtents) {
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  SupportSurface table;
  table.name = "table";
  table.pose = test::translation(1.0, 1.0, 0.3);
  table.half_extents = {0.2, 0.2};
  table.friction = 0.6;
  PlacementOptions o = only(Placement::Contact::Face, 5);
  o.lateral_perturbation = 0.02;
  std::mt19937_64 rng(4);

  // Above the table's middle: the 0.2 x 0.3 footprint fits (|y| <= 0.15 + 0.02 < 0.2).
  const Pose above = tilted(0.05, Vector3d(1, 0, 0), Vector3d(1.0, 1.0, 0.45));
  auto ps = placementCandidates(h, above, {table}, rng, o);
  ASSERT_EQ(ps.size(), 5u);
  for (const auto& p : ps) {
    EXPECT_EQ(p.support, 0);
    EXPECT_NEAR(p.pose.translation().z(), 0.35, 1e-12);
    for (const auto& c : p.contacts) {
      EXPECT_NEAR(c.point.z(), 0.3, 1e-12);
      EXPECT_DOUBLE_EQ(c.friction, 0.6);
    }
  }

  // Small extents: the footprint does not fit, every candidate is rejected ...
  table.half_extents = {0.05, 0.05};
  EXPECT_TRUE(placementCandidates(h, above, {table}, rng, o).empty());
  // ... but a single corner does, within the 0.05 x 0.05 top.
  // (tilted about (1, -1, 0), the corner (-0.1, -0.15, -0.05) is the lowest, near (0.98, 0.98)).
  const Pose corner_above = tilted(0.05, Vector3d(1, -1, 0), Vector3d(1.0 + 0.08, 1.0 + 0.13, 0.45));
  PlacementOptions ov = only(Placement::Contact::Vertex, 5);
  ov.lateral_perturbation = 0.0;
  const auto pv = placementCandidates(h, corner_above, {table}, rng, ov);
  ASSERT_EQ(pv.size(), 5u);
  for (const auto& p : pv) {
    ASSERT_EQ(p.contacts.size(), 1u);
    EXPECT_NEAR(p.contacts[0].point.z(), 0.3, 1e-12);
    EXPECT_LE((p.contacts[0].point - Vector3d(1, 1, 0.3)).head<2>().cwiseAbs().maxCoeff(), 0.05);
    EXPECT_GE(minOf(heights(h, p.pose, 0.3)), -1e-9);
  }
  // The face placement of the same pose does not fit.
  EXPECT_TRUE(placementCandidates(h, corner_above, {table}, rng, o).empty());
  // Off to the side of the table: not above it.
  EXPECT_TRUE(placementCandidates(h, tilted(0.05, Vector3d(1, 0, 0), Vector3d(2.0, 1.0, 0.45)), {table}, rng, o).empty());
  // Below the table top: not above it either.
  table.half_extents = {0.5, 0.5};
  EXPECT_TRUE(placementCandidates(h, tilted(0.05, Vector3d(1, 0, 0), Vector3d(1.0, 1.0, 0.1)), {table}, rng, o).empty());

  // Floor and table: the object above the table within max_drop of both.
  o.lateral_samples = 1;
  ps = placementCandidates(h, above, {floorSurface(3.0), table}, rng, o);
  ASSERT_EQ(ps.size(), 2u);
  EXPECT_EQ(ps[0].support, 0);
  EXPECT_NEAR(ps[0].contacts[0].point.z(), 0.0, 1e-12);
  EXPECT_EQ(ps[1].support, 1);
  EXPECT_NEAR(ps[1].contacts[0].point.z(), 0.3, 1e-12);
  o.max_drop = 0.2;  // the floor is 0.39 m below the object
  ps = placementCandidates(h, above, {floorSurface(3.0), table}, rng, o);
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_EQ(ps[0].support, 1);

  // A tilted support (a 20 deg ramp): the face lands on it with the ramp's normal.
  SupportSurface ramp = floorSurface();
  ramp.pose = tilted(20 * M_PI / 180, Vector3d::UnitY(), Vector3d::Zero());
  const Vector3d n = ramp.pose.linear().col(2);
  ps = placementCandidates(h, test::translation(0, 0, 0.3), {ramp}, rng, only(Placement::Contact::Face));
  ASSERT_EQ(ps.size(), 1u);
  EXPECT_NEAR(ps[0].rotation, 20 * M_PI / 180, 1e-9);
  for (const auto& c : ps[0].contacts) {
    EXPECT_NEAR(c.point.dot(n), 0.0, 1e-12);
    EXPECT_TRUE(c.normal.isApprox(n, 1e-12));
  }
}

TEST(Placement, LShape) {
  const RigidBody l = RigidBody::fromUrdfFile(test::urdf("lshape.urdf"));
  const ConvexHull h = computeConvexHull(l);
  // The hull is a prism over the pentagon (-0.18,-0.02) (0.18,-0.02) (0.18,0.02) (-0.14,0.22) (-0.18,0.22).
  EXPECT_EQ(h.vertices.size(), 10u);
  EXPECT_EQ(h.edges.size(), 15u);
  EXPECT_EQ(h.faces.size(), 7u);
  for (const auto& v : h.vertices) EXPECT_NEAR(std::abs(v.z()), 0.017, 1e-12);

  Pose X = Pose::Identity();
  X.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  X.translation() << 0.37, 0.005, 0.159;
  std::mt19937_64 rng(5);
  const auto ps = placementCandidates(h, X, {floorSurface()}, rng, only(Placement::Contact::Face, 3));
  ASSERT_EQ(ps.size(), 3u);
  const Placement& p = ps[0];
  EXPECT_NEAR(p.pose.translation().z(), 0.017, 1e-12);  // half the 0.034 thickness
  EXPECT_NEAR((p.pose.translation() - X.translation()).head<2>().norm(), 0.0, 1e-12);
  EXPECT_NEAR(ikswitch::rotationAngle(p.pose.linear(), X.linear()), 0.0, 1e-12);
  EXPECT_EQ(p.contacts.size(), 5u);
  for (const auto& c : p.contacts) EXPECT_NEAR(c.point.z(), 0.0, 1e-12);
  // The L stands on its face by itself; and on an edge of it with a gripper it can be held.
  EXPECT_TRUE(ikswitch::checkStaticEquilibrium(l.mass, p.pose * l.com, p.contacts, {}).feasible);

  const auto pe = placementCandidates(h, X, {floorSurface()}, rng, only(Placement::Contact::Edge));
  ASSERT_EQ(pe.size(), 1u);
  EXPECT_EQ(pe[0].contacts.size(), 2u);
  EXPECT_GE(minOf(heights(h, pe[0].pose)), -1e-9);
  EXPECT_EQ(countNear(heights(h, pe[0].pose), 1e-6), 2);
}

TEST(Placement, BadInput) {
  RigidBody empty;
  EXPECT_THROW(computeConvexHull(empty), ikswitch::InvalidInput);
  try {
    computeConvexHull(body(Shape::box(0.2, 0.3, 0.0)));  // flat
    ADD_FAILURE() << "a flat body has no 3D hull";
  } catch (const ikswitch::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("Qhull"), std::string::npos) << e.what();
  }
  EXPECT_THROW(computeConvexHull(std::vector<Vector3d>{Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY()}),
               ikswitch::InvalidInput);
  const ConvexHull h = computeConvexHull(body(Shape::box(0.2, 0.3, 0.1)));
  std::mt19937_64 rng(6);
  PlacementOptions o;
  o.lateral_samples = 0;
  EXPECT_THROW(placementCandidates(h, Pose::Identity(), {floorSurface()}, rng, o), ikswitch::InvalidInput);
  o = {};
  o.max_rotation = -1;
  EXPECT_THROW(placementCandidates(h, Pose::Identity(), {floorSurface()}, rng, o), ikswitch::InvalidInput);
  Pose bad = Pose::Identity();
  bad.linear() *= 2;
  EXPECT_THROW(placementCandidates(h, bad, {floorSurface()}, rng), ikswitch::InvalidInput);
  ConvexHull broken = h;
  broken.faces.pop_back();
  EXPECT_THROW(placementCandidates(broken, Pose::Identity(), {floorSurface()}, rng),
               ikswitch::InvalidInput);
  SupportSurface s = floorSurface();
  s.friction = -0.1;
  EXPECT_THROW(placementCandidates(h, test::translation(0, 0, 0.2), {s}, rng), ikswitch::InvalidInput);
}

TEST(Placement, Timing) {
  const RigidBody l = RigidBody::fromUrdfFile(test::urdf("lshape.urdf"));
  auto t0 = std::chrono::steady_clock::now();
  ConvexHull h;
  for (int i = 0; i < 100; ++i) h = computeConvexHull(l);
  auto t1 = std::chrono::steady_clock::now();
  Pose X = tilted(0.2, Vector3d(1, 2, 3), Vector3d(0.3, 0, 0.2));
  std::mt19937_64 rng(7);
  size_t n = 0;
  for (int i = 0; i < 1000; ++i) n += placementCandidates(h, X, {floorSurface()}, rng).size();
  auto t2 = std::chrono::steady_clock::now();
  EXPECT_GT(n, 0u);
  std::printf("[ timing ] L-shape hull: %.1f us, placementCandidates (3 types x 4 copies): %.1f us\n",
              std::chrono::duration<double, std::micro>(t1 - t0).count() / 100,
              std::chrono::duration<double, std::micro>(t2 - t1).count() / 1000);
}
