// The collision world on hand-built configurations of the two-arm workcell.
#include <gtest/gtest.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/core/error.hpp>

#include "../test_common.hpp"

using ikswitch::CollisionQuery;
using ikswitch::PairKind;
using ikswitch::Pose;

namespace {
constexpr double kDeg = 3.14159265358979323846 / 180.0;

ikswitch::CollisionWorld workcell(bool with_object, std::vector<std::pair<std::string, std::string>> allowed = {}) {
  std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
  std::optional<ikswitch::RigidBody> object;
  if (with_object) object = ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf"));
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env{{ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  opt.allowed_pairs = allowed;
  return ikswitch::CollisionWorld(arms, object, env, opt);
}

Eigen::VectorXd q6(double a, double b, double c, double d, double e, double f) {
  Eigen::VectorXd q(6);
  q << a, b, c, d, e, f;
  return q * kDeg;
}

bool hasKind(const std::vector<ikswitch::CollisionPairInfo>& c, PairKind k) {
  for (const auto& p : c)
    if (p.kind == k) return true;
  return false;
}
}  // namespace

TEST(Collision, UprightArmsAreFreeAndDistancesMatchTheGeometry) {
  const auto w = workcell(false);
  const std::vector<Eigen::VectorXd> q{q6(0, 0, 0, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)};
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_FALSE(w.inCollision(q, nullptr, {}, &contacts));
  EXPECT_TRUE(contacts.empty());
  // Closest pair: the forearm cylinder (top at 0.815 + 0.06 + 0.08 = 0.955) below
  // the flange disc (bottom at 1.020 - 0.010 = 1.010), two joints apart.
  const auto d = w.distance(q, nullptr);
  EXPECT_NEAR(d.distance, 0.055, 1e-6) << d.a << " - " << d.b;
  EXPECT_EQ(d.kind, PairKind::Self);
  // Without self pairs: link1's cylinder (from z = 0.182 + 0.07 - 0.10 = 0.152) above the support surface (z = 0).
  const auto w2 = workcell(false, {{"left", "left"}, {"right", "right"}});
  const auto d2 = w2.distance(q, nullptr);
  EXPECT_NEAR(d2.distance, 0.152, 1e-6) << d2.a << " - " << d2.b;
  EXPECT_EQ(d2.kind, PairKind::ArmEnvironment);
}

TEST(Collision, ArmReachingIntoTheFloor) {
  const auto w = workcell(false);
  const std::vector<Eigen::VectorXd> q{q6(0, 120, 0, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)};
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_TRUE(w.inCollision(q, nullptr, {}, &contacts));
  EXPECT_TRUE(hasKind(contacts, PairKind::ArmEnvironment));
  EXPECT_FALSE(hasKind(contacts, PairKind::ArmArm));
  for (const auto& c : contacts) EXPECT_EQ(c.a.rfind("left/", 0), 0u) << c.a;
  EXPECT_LT(w.distance(q, nullptr).distance, 0.0);
}

TEST(Collision, ArmsReachingIntoEachOther) {
  const auto w = workcell(false);
  const std::vector<Eigen::VectorXd> q{q6(90, 90, 0, 0, 0, 0), q6(-90, 90, 0, 0, 0, 0)};
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_TRUE(w.inCollision(q, nullptr, {}, &contacts));
  EXPECT_TRUE(hasKind(contacts, PairKind::ArmArm));
  // One arm alone in the same pose, the other upright: free.
  EXPECT_FALSE(w.inCollision({q6(90, 90, 0, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)}, nullptr));
}

TEST(Collision, SelfCollisionOfAFoldedArm) {
  const auto w = workcell(false);
  const std::vector<Eigen::VectorXd> q{q6(0, -30, 155, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)};
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_TRUE(w.inCollision(q, nullptr, {}, &contacts));
  EXPECT_TRUE(hasKind(contacts, PairKind::Self));
}

TEST(Collision, ObjectAgainstArmsAndEnvironment) {
  const auto w = workcell(true);
  const std::vector<Eigen::VectorXd> up{q6(0, 0, 0, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)};
  const Pose free_pose = test::translation(0.5, 0, 0.4);
  EXPECT_FALSE(w.inCollision(up, &free_pose));
  const Pose on_upper_arm = test::translation(0, -0.536, 0.5);
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_TRUE(w.inCollision(up, &on_upper_arm, {}, &contacts));
  EXPECT_TRUE(hasKind(contacts, PairKind::ArmObject));
  const Pose in_table = test::translation(0.5, 0, 0.0);
  EXPECT_TRUE(w.inCollision(up, &in_table));
  CollisionQuery resting;
  resting.object_environment = false;
  EXPECT_FALSE(w.inCollision(up, &in_table, resting));
  EXPECT_THROW(w.inCollision(up, nullptr), ikswitch::InvalidInput);
}

TEST(Collision, FingersMayTouchTheHeldObjectOnly) {
  const auto w = workcell(true);
  const std::vector<Eigen::VectorXd> q{q6(10, 40, 60, 0, 80, 0), q6(0, 0, 0, 0, 0, 0)};
  // Bar A of the L-shape between the left fingers, 30 mm off centre: it touches one finger.
  const Pose object = w.arms()[0].fk(q[0]) * test::translation(0, 0.03, 0);
  CollisionQuery holding;
  holding.holding = {true, false};
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_FALSE(w.inCollision(q, &object, holding, &contacts));
  CollisionQuery released;
  released.holding = {false, false};
  EXPECT_TRUE(w.inCollision(q, &object, released, &contacts));
  ASSERT_FALSE(contacts.empty());
  EXPECT_NE(contacts.front().a.find("finger"), std::string::npos) << contacts.front().a;
}

TEST(Collision, DistanceAgreesWithTheBooleanCheck) {
  const auto w = workcell(false);
  std::mt19937 rng(4);
  ikswitch::CollisionWorkspace ws(w);
  for (int k = 0; k < 300; ++k) {
    const std::vector<Eigen::VectorXd> q{test::randomQ(w.arms()[0], rng), test::randomQ(w.arms()[1], rng)};
    const bool hit = w.inCollision(ws, q, nullptr);
    const double d = w.distance(ws, q, nullptr).distance;
    if (hit) EXPECT_LE(d, 1e-6);
    else EXPECT_GT(d, -1e-6);
  }
}

TEST(Collision, DistanceAgreesWithTheBooleanCheckWithTheObject) {
  // The boolean check culls pairs by bounding spheres and world AABBs before FCL;
  // the distance query does not use the AABBs: both must agree on every sample.
  const auto w = workcell(true);
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ikswitch::CollisionWorkspace ws(w);
  int hits = 0;
  for (int k = 0; k < 400; ++k) {
    const std::vector<Eigen::VectorXd> q{test::randomQ(w.arms()[0], rng), test::randomQ(w.arms()[1], rng)};
    Pose object = test::translation(0.3 + 0.4 * u(rng), 0.6 * u(rng), 0.5 + 0.5 * u(rng));
    object.linear() = Eigen::AngleAxisd(3.14 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng) + 1e-3).normalized())
                          .toRotationMatrix();
    CollisionQuery released;
    released.holding = {false, false};
    const bool hit = w.inCollision(ws, q, &object, released);
    const double d = w.distance(ws, q, &object, released).distance;
    hits += hit;
    if (hit) EXPECT_LE(d, 1e-6) << k;
    else EXPECT_GT(d, -1e-6) << k;
  }
  EXPECT_GT(hits, 40);   // both outcomes are exercised
  EXPECT_LT(hits, 360);
}

TEST(Collision, PairsOfBodiesAtRestAreSkipped) {
  const auto w = workcell(false);
  // Left arm folded into itself, right arm reaching into the floor.
  const std::vector<Eigen::VectorXd> q{q6(0, -30, 155, 0, 0, 0), q6(0, 120, 0, 0, 0, 0)};
  std::vector<ikswitch::CollisionPairInfo> all, left, right, none;
  EXPECT_TRUE(w.inCollision(q, nullptr, {}, &all));
  CollisionQuery q_left, q_right, q_none;
  q_left.moving = {true, false};
  q_right.moving = {false, true};
  q_none.moving = {false, false};
  EXPECT_TRUE(w.inCollision(q, nullptr, q_left, &left));
  EXPECT_TRUE(w.inCollision(q, nullptr, q_right, &right));
  EXPECT_FALSE(w.inCollision(q, nullptr, q_none, &none));
  for (const auto& c : left) EXPECT_TRUE(c.a.rfind("left/", 0) == 0 || c.b.rfind("left/", 0) == 0) << c.a << " " << c.b;
  for (const auto& c : right) EXPECT_TRUE(c.a.rfind("right/", 0) == 0 || c.b.rfind("right/", 0) == 0) << c.a << " " << c.b;
  EXPECT_TRUE(hasKind(left, PairKind::Self));
  EXPECT_FALSE(hasKind(left, PairKind::ArmEnvironment));
  EXPECT_TRUE(hasKind(right, PairKind::ArmEnvironment));
  EXPECT_EQ(left.size() + right.size(), all.size());  // no arm-arm contact here
  // The checked-pair list follows the same rule.
  EXPECT_TRUE(w.checkedPairs(q_none).empty());
  EXPECT_LT(w.checkedPairs(q_left).size(), w.checkedPairs().size());
}
