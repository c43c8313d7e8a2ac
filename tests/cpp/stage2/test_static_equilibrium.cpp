// Static equilibrium LP (Clp) on hand-computed cases.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/stage2/static_equilibrium.hpp>

#include <cmath>
#include <cstdio>
#include <limits>

using ikswitch::checkStaticEquilibrium;
using ikswitch::EquilibriumOptions;
using ikswitch::EquilibriumResult;
using ikswitch::GraspContactModel;
using ikswitch::Pose;
using ikswitch::SupportContact;
using Eigen::Vector3d;

namespace {

constexpr double kG = 9.81;

std::vector<SupportContact> square(const Vector3d& centre, const Vector3d& t, const Vector3d& b, const Vector3d& n,
                                   double half, double mu) {
  std::vector<SupportContact> c;
  for (double s : {-1.0, 1.0})
    for (double r : {-1.0, 1.0}) c.push_back({centre + half * (s * t + r * b), n, mu});
  return c;
}

/// A TCP at `p` approaching along -z (TCP z = world -z), fingers closing along world y.
Pose topDownTcp(const Vector3d& p) {
  Pose T = Pose::Identity();
  T.linear().col(1) = Vector3d::UnitY();
  T.linear().col(2) = -Vector3d::UnitZ();
  T.linear().col(0) = T.linear().col(1).cross(T.linear().col(2));
  T.translation() = p;
  return T;
}

Vector3d sum(const std::vector<Vector3d>& v) {
  Vector3d s = Vector3d::Zero();
  for (const auto& x : v) s += x;
  return s;
}

}  // namespace

// (a) A 1 kg box (0.2 m cube) resting on a face: 4 corners on z = 0, mu 0.4.
TEST(StaticEquilibrium, BoxOnFace) {
  const auto contacts = square(Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ(), 0.1, 0.4);
  const auto r = checkStaticEquilibrium(1.0, Vector3d(0, 0, 0.1), contacts, {});
  ASSERT_TRUE(r.feasible) << r.reason;
  ASSERT_EQ(r.support_forces.size(), 4u);
  EXPECT_TRUE(r.finger_forces.empty());
  EXPECT_TRUE(r.grip_forces.empty());
  EXPECT_NEAR(sum(r.support_forces).z(), kG, 1e-6);
  EXPECT_NEAR(sum(r.support_forces).head<2>().norm(), 0.0, 1e-6);
  // The centred COM and the least largest support load share the weight evenly.
  for (const auto& f : r.support_forces) EXPECT_NEAR(f.z(), kG / 4, 1e-6);
  EXPECT_LT(r.residual, 1e-8);

  // An offset COM (x = 0.05) is still supported; the normal forces' moment
  // about the y axis balances the weight's: sum x_i f_i = 0.05 m g.
  const auto off = checkStaticEquilibrium(1.0, Vector3d(0.05, 0, 0.1), contacts, {});
  ASSERT_TRUE(off.feasible) << off.reason;
  double moment = 0;
  for (size_t i = 0; i < 4; ++i) moment += contacts[i].point.x() * off.support_forces[i].z();
  EXPECT_NEAR(moment, 0.05 * kG, 1e-6);
  // Contacts at x = +-0.1 carry 3/4 and 1/4 of the weight in all.
  double right = 0;
  for (size_t i = 0; i < 4; ++i)
    if (contacts[i].point.x() > 0) right += off.support_forces[i].z();
  EXPECT_NEAR(right, 0.75 * kG, 1e-6);

  // A COM outside the support square tips the box over.
  EXPECT_FALSE(checkStaticEquilibrium(1.0, Vector3d(0.15, 0, 0.1), contacts, {}).feasible);
}

// (b) A 0.2 m cube of 1 kg balanced on an edge (the y axis), its faces at 30
// deg to the floor: the COM is a / sqrt 2 from the edge at 75 deg elevation,
// i.e. x_c = 0.1414 cos 75 = 0.0366 m, not above the edge.
TEST(StaticEquilibrium, BoxOnEdgeNeedsGrasp) {
  const double a = 0.2, dist = a / std::sqrt(2.0), elev = 75.0 * M_PI / 180.0;
  const Vector3d com(dist * std::cos(elev), 0, dist * std::sin(elev));
  const std::vector<SupportContact> edge{{Vector3d(0, -0.1, 0), Vector3d::UnitZ(), 0.5},
                                         {Vector3d(0, 0.1, 0), Vector3d::UnitZ(), 0.5}};
  const auto alone = checkStaticEquilibrium(1.0, com, edge, {});
  EXPECT_FALSE(alone.feasible);
  EXPECT_FALSE(alone.reason.empty());
  EXPECT_TRUE(alone.support_forces.empty());

  // A gripper holding the cube at its COM from above, squeezing its +-y faces.
  GraspContactModel g;
  g.tcp = topDownTcp(com);
  g.half_width = 0.1;
  g.pad_half_length = 0.01;
  g.friction = 0.5;
  g.max_grip_force = 100.0;
  const auto held = checkStaticEquilibrium(1.0, com, edge, {g});
  ASSERT_TRUE(held.feasible) << held.reason;
  ASSERT_EQ(held.finger_forces.size(), 4u);
  ASSERT_EQ(held.grip_forces.size(), 1u);

  // The edge forces have no moment about the edge line, so the fingers must
  // supply all of the weight's: (p x f)_y summed = -(x_c m g) about the y axis.
  const auto points = g.contactPoints();
  double grasp_moment = 0;
  for (int i = 0; i < 4; ++i) grasp_moment += points[i].cross(held.finger_forces[i]).y();
  EXPECT_NEAR(grasp_moment, -com.x() * kG, 1e-6);
  EXPECT_NEAR(com.x() * kG, 0.3590, 1e-3);
  // Total force balance and the finger normal forces (s/2 each, along +-y).
  EXPECT_NEAR((sum(held.support_forces) + sum(held.finger_forces) - Vector3d(0, 0, kG)).norm(), 0, 1e-6);
  const double s = held.grip_forces[0];
  const auto normals = g.contactNormals();
  for (int i = 0; i < 4; ++i) EXPECT_NEAR(held.finger_forces[i].dot(normals[i]), s / 2, 1e-6);
  // Each finger point's tangential force is at most mu s / 2 and lies at most
  // 0.1443 m from the edge line, so the moment needs s >= 0.359 / (2 * 0.25 * (0.1443 + 0.1392)).
  EXPECT_GE(s, 0.3590 / (0.5 * (0.1443 + 0.1392)) - 1e-3);
  EXPECT_LE(s, 100.0 + 1e-9);

  g.max_grip_force = 2.0;  // below that bound
  EXPECT_FALSE(checkStaticEquilibrium(1.0, com, edge, {g}).feasible);
}

// (c) A box on a 20 deg slope: tan 20 = 0.364 of friction is needed.
TEST(StaticEquilibrium, Slope) {
  const double th = 20.0 * M_PI / 180.0;
  const Vector3d n(std::sin(th), 0, std::cos(th)), t(std::cos(th), 0, -std::sin(th));
  const Vector3d com = 0.1 * n;
  auto on = [&](double mu) { return square(Vector3d::Zero(), t, Vector3d::UnitY(), n, 0.1, mu); };

  EXPECT_FALSE(checkStaticEquilibrium(1.0, com, on(0.0), {}).feasible);
  EXPECT_FALSE(checkStaticEquilibrium(1.0, com, on(0.3), {}).feasible);  // 0.3 < 0.364 even for the exact cone

  // mu 0.5: the 8-edge pyramid still allows 0.5 cos(22.5 deg) = 0.46 > 0.364.
  const auto r = checkStaticEquilibrium(1.0, com, on(0.5), {});
  ASSERT_TRUE(r.feasible) << r.reason;
  const Vector3d f = sum(r.support_forces);
  EXPECT_NEAR((f - Vector3d(0, 0, kG)).norm(), 0, 1e-6);
  EXPECT_NEAR(f.dot(n), kG * std::cos(th), 1e-6);
  EXPECT_NEAR(f.dot(t), -kG * std::sin(th), 1e-6);  // friction points up the slope
  for (const auto& fi : r.support_forces) {
    const double fn = fi.dot(n), ft = (fi - fn * n).norm();
    EXPECT_GE(fn, -1e-9);
    EXPECT_LE(ft, 0.5 * fn + 1e-9);  // inside the true cone
  }

  // Frictionless, but held from above by a gripper: feasible.
  GraspContactModel g;
  g.tcp = topDownTcp(com);
  g.half_width = 0.1;
  EXPECT_TRUE(checkStaticEquilibrium(1.0, com, on(0.0), {g}).feasible);
}

// (d) An object held by the gripper alone: vertical slip needs 2 mu s >= m g.
TEST(StaticEquilibrium, GripForceBound) {
  const double m = 2.0, mu = 0.5;
  const Vector3d com(0.3, -0.2, 0.5);
  GraspContactModel g;
  g.tcp = topDownTcp(com);
  g.half_width = 0.03;
  g.friction = mu;
  g.max_grip_force = 10.0;
  EXPECT_FALSE(checkStaticEquilibrium(m, com, {}, {g}).feasible);

  g.max_grip_force = 100.0;
  auto r = checkStaticEquilibrium(m, com, {}, {g});
  ASSERT_TRUE(r.feasible) << r.reason;
  const double s_min = m * kG / (2 * mu);  // 19.62 N
  // Within the linearisation: the polygon of each point reaches between mu cos(pi/8) and mu.
  EXPECT_GE(r.grip_forces[0], s_min - 1e-6);
  EXPECT_LE(r.grip_forces[0], s_min / std::cos(M_PI / 8) + 1e-6);
  // The vertical is the approach axis TCP z, a pyramid edge: the bound is exact.
  EXPECT_NEAR(r.grip_forces[0], s_min, 1e-6);
  EXPECT_NEAR((sum(r.finger_forces) - Vector3d(0, 0, m * kG)).norm(), 0, 1e-6);

  // Turn the gripper by pi/8 about its grip axis: the vertical now bisects two
  // pyramid edges, where the 8-gon reaches mu cos(pi/8).
  Pose turned = g.tcp;
  turned.linear() = g.tcp.linear() * Eigen::AngleAxisd(M_PI / 8, Vector3d::UnitY()).toRotationMatrix();
  g.tcp = turned;
  r = checkStaticEquilibrium(m, com, {}, {g});
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_NEAR(r.grip_forces[0], s_min / std::cos(M_PI / 8), 1e-6);

  // A COM 5 cm off the grasp along TCP x (horizontal): the pads' points at
  // +-0.01 m must hold the moment with vertical forces: A + B = m g and
  // 0.01 (A - B) = 0.05 m g, so A = 3 m g (2 points, each <= mu s / 2): s = 6 m g.
  g.tcp = topDownTcp(com + Vector3d(0.05, 0, 0));
  g.max_grip_force = 1000.0;
  r = checkStaticEquilibrium(m, com, {}, {g});
  ASSERT_TRUE(r.feasible) << r.reason;
  EXPECT_NEAR(r.grip_forces[0], 6 * m * kG, 1e-5);
  g.pad_half_length = 0.0;  // point fingers cannot resist torque about the grip axis
  EXPECT_FALSE(checkStaticEquilibrium(m, com, {}, {g}).feasible);
}

TEST(StaticEquilibrium, TwoGraspsShareTheLoad) {
  // Two grippers 0.4 m apart hold a 4 kg bar at its middle: by symmetry each
  // needs at least m g / 2 / (2 mu) = 19.62 N (exact along the pyramid edge).
  const Vector3d com(0, 0, 1);
  GraspContactModel a, b;
  a.tcp = topDownTcp(com + Vector3d(0.2, 0, 0));
  b.tcp = topDownTcp(com - Vector3d(0.2, 0, 0));
  a.half_width = b.half_width = 0.02;
  const auto r = checkStaticEquilibrium(4.0, com, {}, {a, b});
  ASSERT_TRUE(r.feasible) << r.reason;
  ASSERT_EQ(r.grip_forces.size(), 2u);
  EXPECT_NEAR(r.grip_forces[0] + r.grip_forces[1], 2 * 19.62, 1e-6);
  ASSERT_EQ(r.finger_forces.size(), 8u);
}

TEST(StaticEquilibrium, NoContacts) {
  EXPECT_FALSE(checkStaticEquilibrium(1.0, Vector3d::Zero(), {}, {}).feasible);
  EXPECT_TRUE(checkStaticEquilibrium(0.0, Vector3d::Zero(), {}, {}).feasible);
}

TEST(StaticEquilibrium, BadInput) {
  const std::vector<SupportContact> ok{{Vector3d::Zero(), Vector3d::UnitZ(), 0.4}};
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_THROW(checkStaticEquilibrium(-1.0, Vector3d::Zero(), ok, {}), ikswitch::InvalidInput);
  EXPECT_THROW(checkStaticEquilibrium(nan, Vector3d::Zero(), ok, {}), ikswitch::InvalidInput);
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d(nan, 0, 0), ok, {}), ikswitch::InvalidInput);
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {{Vector3d::Zero(), Vector3d(0, 0, 2), 0.4}}, {}),
               ikswitch::InvalidInput);
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {{Vector3d::Zero(), Vector3d::UnitZ(), -0.1}}, {}),
               ikswitch::InvalidInput);
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {{Vector3d(0, nan, 0), Vector3d::UnitZ(), 0.4}}, {}),
               ikswitch::InvalidInput);
  EquilibriumOptions o;
  o.cone_edges = 2;
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), ok, {}, o), ikswitch::InvalidInput);
  GraspContactModel g;
  g.half_width = 0;
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {}, {g}), ikswitch::InvalidInput);
  g = {};
  g.max_grip_force = -1;
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {}, {g}), ikswitch::InvalidInput);
  g = {};
  g.friction = nan;
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {}, {g}), ikswitch::InvalidInput);
  g = {};
  g.tcp.linear() *= 2.0;
  EXPECT_THROW(checkStaticEquilibrium(1.0, Vector3d::Zero(), {}, {g}), ikswitch::InvalidInput);
}

TEST(StaticEquilibrium, RepeatedSolvesGiveTheSameAnswer) {
  // The edge-balanced cube with a grasp: 2 supports + 1 grasp, 49 columns, 12 rows,
  // solved a thousand times (the LP keeps no state between solves). Its speed is a
  // benchmark figure (benchmarks/bench_kinematics: BM_StaticEquilibrium), not a test.
  const double dist = 0.2 / std::sqrt(2.0), elev = 75.0 * M_PI / 180.0;
  const Vector3d com(dist * std::cos(elev), 0, dist * std::sin(elev));
  const std::vector<SupportContact> edge{{Vector3d(0, -0.1, 0), Vector3d::UnitZ(), 0.5},
                                         {Vector3d(0, 0.1, 0), Vector3d::UnitZ(), 0.5}};
  GraspContactModel g;
  g.tcp = topDownTcp(com);
  g.half_width = 0.1;
  const auto box = square(Vector3d::Zero(), Vector3d::UnitX(), Vector3d::UnitY(), Vector3d::UnitZ(), 0.1, 0.4);
  int feasible = 0;
  for (int i = 0; i < 1000; ++i) feasible += checkStaticEquilibrium(1.0, com, edge, {g}).feasible;
  for (int i = 0; i < 1000; ++i) feasible += checkStaticEquilibrium(1.0, Vector3d(0, 0, 0.1), box, {}).feasible;
  EXPECT_EQ(feasible, 2000);
  // The solver is reused between calls: alternating problems (of different sizes,
  // feasible and not) must give exactly the forces of their first solves.
  const auto same = [](const EquilibriumResult& a, const EquilibriumResult& b) {
    return a.feasible == b.feasible && a.support_forces == b.support_forces && a.finger_forces == b.finger_forces &&
           a.grip_forces == b.grip_forces;
  };
  const auto r1 = checkStaticEquilibrium(1.0, com, edge, {g});
  const auto r2 = checkStaticEquilibrium(1.0, Vector3d(0, 0, 0.1), box, {});
  const auto r3 = checkStaticEquilibrium(1.0, Vector3d(0.3, 0, 0.1), box, {});  // COM outside: infeasible
  ASSERT_TRUE(r1.feasible && r2.feasible && !r3.feasible);
  for (int i = 0; i < 100; ++i) {
    EXPECT_TRUE(same(checkStaticEquilibrium(1.0, com, edge, {g}), r1));
    EXPECT_TRUE(same(checkStaticEquilibrium(1.0, Vector3d(0.3, 0, 0.1), box, {}), r3));
    EXPECT_TRUE(same(checkStaticEquilibrium(1.0, Vector3d(0, 0, 0.1), box, {}), r2));
  }
}
