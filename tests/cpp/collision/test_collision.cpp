// The collision world on hand-built configurations of the two-arm workcell.
#include <gtest/gtest.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/core/error.hpp>

#include <algorithm>
#include <cmath>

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

// The clearance: a pair of bodies of different groups closer than it collides.
// Without self pairs (excluded here), a world with clearance c must report a
// collision exactly when the closest pair (FCL's distance, no culling) is nearer than c.
TEST(Collision, ClearanceAgreesWithTheDistance) {
  auto w0 = workcell(true, {{"left", "left"}, {"right", "right"}});
  std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env{{ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  opt.allowed_pairs = {{"left", "left"}, {"right", "right"}};
  opt.clearance = 0.02;
  const ikswitch::CollisionWorld w(arms, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")), env, opt);
  EXPECT_EQ(w.clearance(), 0.02);
  std::mt19937 rng(11);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  ikswitch::CollisionWorkspace ws(w), ws0(w0);
  int near = 0, far = 0, hits = 0;
  for (int k = 0; k < 600; ++k) {
    const std::vector<Eigen::VectorXd> q{test::randomQ(w.arms()[0], rng), test::randomQ(w.arms()[1], rng)};
    Pose object = test::translation(0.3 + 0.4 * u(rng), 0.6 * u(rng), 0.5 + 0.5 * u(rng));
    object.linear() = Eigen::AngleAxisd(3.14 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng) + 1e-3).normalized())
                          .toRotationMatrix();
    CollisionQuery released;
    released.holding = {false, false};
    const double d = w0.distance(ws0, q, &object, released).distance;
    if (std::abs(d - 0.02) < 1e-6) continue;  // too close to call
    const bool hit = w.inCollision(ws, q, &object, released);
    EXPECT_EQ(hit, d < 0.02) << k << ": closest pair at " << d;
    // A query may ask for another clearance; 0 is the contact test of a world without clearance.
    released.clearance = 0.0;
    EXPECT_EQ(w.inCollision(ws, q, &object, released), w0.inCollision(ws0, q, &object, released)) << k;
    hits += hit;
    near += d > 0 && d < 0.02;
    far += d > 0.02;
  }
  EXPECT_GT(near, 10);  // near misses: collisions only because of the clearance
  EXPECT_GT(far, 50);
  EXPECT_GT(hits, near);
  EXPECT_THROW(ikswitch::CollisionWorld(arms, std::nullopt, env, [] {
                 ikswitch::CollisionWorldOptions o;
                 o.clearance = -0.001;
                 return o;
               }()),
               ikswitch::InvalidInput);
}

// Links of one arm only in contact: the upright arm's forearm is 55 mm below its
// flange (two joints apart), which a 60 mm clearance does not count; its link1 is
// 152 mm above the support surface, which a 200 mm clearance does.
TEST(Collision, ClearanceIsNotAppliedWithinAnArm) {
  std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env{{ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  const ikswitch::CollisionWorld w(arms, std::nullopt, env, opt);
  const std::vector<Eigen::VectorXd> q{q6(0, 0, 0, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)};
  CollisionQuery c;
  c.clearance = 0.06;
  EXPECT_FALSE(w.inCollision(q, nullptr, c));
  c.clearance = 0.2;
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_TRUE(w.inCollision(q, nullptr, c, &contacts));
  EXPECT_TRUE(hasKind(contacts, PairKind::ArmEnvironment));
  EXPECT_FALSE(hasKind(contacts, PairKind::Self));
  for (const auto& p : contacts) EXPECT_LT(p.distance, 0.2);
}

// An object resting on the support surface touches the bodies of that surface
// (the board and the pedestals, whose tops are in its plane), and only those are
// exempt; the clearance to the rest of the environment is kept.
TEST(Collision, AnObjectRestsOnTheBodiesOfItsSupportOnly) {
  std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env{{ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  opt.clearance = 0.003;
  const ikswitch::CollisionWorld w(arms, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")), env, opt);
  const auto names = w.bodyNames();
  std::vector<std::string> on;
  const auto board = w.bodiesOnPlane(test::translation(0.1, 0, 0), Eigen::Vector2d(0.85, 1.0));
  for (int b : board) on.push_back(names[b]);
  std::sort(on.begin(), on.end());
  EXPECT_EQ(on, (std::vector<std::string>{"env/pedestal_left", "env/pedestal_right", "env/support_surface"}));
  EXPECT_TRUE(w.bodiesOnPlane(test::translation(0.1, 0, 0.05), Eigen::Vector2d(0.85, 1.0)).empty());  // 5 cm above
  EXPECT_TRUE(w.bodiesOnPlane(test::translation(5.0, 0, 0), Eigen::Vector2d(0.5, 0.5)).empty());      // beside it
  const std::vector<Eigen::VectorXd> up{q6(0, 0, 0, 0, 0, 0), q6(0, 0, 0, 0, 0, 0)};
  for (double gap : {0.0, 0.002}) {  // lying on the board (bars 34 mm thick), or 2 mm above it
    const Pose lying = test::translation(0.5, 0, 0.017 + gap);
    CollisionQuery q;
    q.holding = {false, false};
    std::vector<ikswitch::CollisionPairInfo> contacts;
    EXPECT_TRUE(w.inCollision(up, &lying, q, &contacts)) << gap;
    ASSERT_FALSE(contacts.empty());
    EXPECT_EQ(contacts.front().b, "env/support_surface");
    q.resting_on = board;
    EXPECT_FALSE(w.inCollision(up, &lying, q)) << gap;
    // Resting on a pedestal alone does not exempt the board.
    const int pedestal = static_cast<int>(std::find(names.begin(), names.end(), "env/pedestal_left") - names.begin());
    q.resting_on = {pedestal};
    EXPECT_TRUE(w.inCollision(up, &lying, q)) << gap;
  }
  // Resting on the board exempts the board, not an arm: the object lying 2 mm from
  // the left arm's base (a cylinder of radius 0.08 m; bar A is 0.04 m wide) is too close to it.
  const Pose by_the_arm = test::translation(0.0, -0.536 + 0.08 + 0.002 + 0.02, 0.017);
  CollisionQuery q;
  q.holding = {false, false};
  q.resting_on = board;
  std::vector<ikswitch::CollisionPairInfo> contacts;
  EXPECT_TRUE(w.inCollision(up, &by_the_arm, q, &contacts));
  for (const auto& c : contacts) EXPECT_NE(c.kind, PairKind::ObjectEnvironment) << c.a << " - " << c.b;
}
