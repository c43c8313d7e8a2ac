// Inverse kinematics of other arm families, read from their own URDFs
// (tests/cpp/robot_models.hpp): UR3/UR5/UR10 and Unitree Z1 in the closed form of
// three parallel axes, the 7-DOF Franka Panda and KUKA iiwa with one joint held
// on a grid, the numeric solver where no closed form applies. Every solution is
// re-checked by forward kinematics (an independent computation: the chain of
// URDF joint transforms, not the product of exponentials the solvers use).
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/model/closed_chain_system.hpp>
#include <ikswitch/stage1/closed_chain_path.hpp>

#include <algorithm>
#include <cmath>
#include <iostream>
#include <set>

#include <Eigen/SVD>

#include "../robot_models.hpp"

using ikswitch::Arm;
using ikswitch::Pose;

namespace {

constexpr double kPi = 3.14159265358979323846;

// Equal up to 2*pi on revolute joints.
double shiftDistance(const Eigen::VectorXd& a, const Eigen::VectorXd& b) {
  double d = 0;
  for (int i = 0; i < a.size(); ++i) d = std::max(d, std::abs(std::remainder(a[i] - b[i], 2 * kPi)));
  return d;
}
bool containsUpToShifts(const std::vector<Eigen::VectorXd>& sols, const Eigen::VectorXd& q, double tol) {
  for (const auto& s : sols)
    if (shiftDistance(s, q) < tol) return true;
  return false;
}
double nearest(const std::vector<Eigen::VectorXd>& sols, const Eigen::VectorXd& q) {
  double d = INFINITY;
  for (const auto& s : sols) d = std::min(d, (s - q).cwiseAbs().maxCoeff());
  return d;
}
bool containsExactly(const std::vector<Eigen::VectorXd>& sols, const Eigen::VectorXd& q, double tol) {
  return nearest(sols, q) < tol;
}

void expectSolves(const Arm& arm, const Pose& T, const std::vector<Eigen::VectorXd>& sols) {
  for (const auto& s : sols) {
    const Pose F = arm.fk(s);
    EXPECT_LT((F.translation() - T.translation()).norm(), 1e-9) << arm.name() << " q = " << s.transpose();
    EXPECT_LT(ikswitch::rotationAngle(F.linear(), T.linear()), 1e-9) << arm.name();
    EXPECT_TRUE(arm.withinLimits(s)) << arm.name() << " q = " << s.transpose();
  }
}

// Every solution reaches its pose, and the configuration that made the pose is
// among the solutions (exactly, or up to 2*pi for joints without finite limits).
void checkRoundTrip(const Arm& arm, int samples, unsigned seed) {
  std::mt19937 rng(seed);
  for (int k = 0; k < samples; ++k) {
    const Eigen::VectorXd q = robots::randomQ(arm, rng);
    const Pose T = arm.fk(q);
    const auto sols = arm.ik(T);
    expectSolves(arm, T, sols);
    EXPECT_TRUE(containsUpToShifts(sols, q, 1e-7)) << arm.name() << ": q = " << q.transpose() << " not among "
                                                   << sols.size() << " solutions";
    if (arm.lower().allFinite() && arm.upper().allFinite())
      EXPECT_TRUE(containsExactly(sols, q, 1e-7)) << arm.name() << ": a 2*pi-shifted copy is missing";
  }
}

// The smallest singular value of the Jacobian of the six joints other than `held`.
// Near a singularity of that chain (two of its axes in line) a pose fixes the joint
// angles only to the square root of its error: a solution 1e-12 m off the pose
// may be 1e-6 rad from the configuration that made it.
double heldChainSigmaMin(const Arm& arm, const Eigen::VectorXd& q, int held) {
  const auto J = arm.jacobian(q);
  Eigen::Matrix<double, 6, 6> J6;
  for (int i = 0, k = 0; i < 7; ++i)
    if (i != held) J6.col(k++) = J.col(i);
  return Eigen::JacobiSVD<Eigen::Matrix<double, 6, 6>>(J6).singularValues()[5];
}

// 7 joints: configurations with the redundancy joint at a grid value are among
// the solutions of their pose, and every solution's redundancy value is on the grid
// (within 1e-7 rad; within 1e-4 rad near a singularity of the six solved joints,
// sigma_min < 1e-3, where the pose fixes the angles to the square root of its error).
void checkGridRoundTrip(const Arm& arm, int samples, unsigned seed) {
  const int r = arm.redundancyJoint();
  const auto& values = arm.redundancyValues();
  std::mt19937 rng(seed);
  int near_singular = 0;
  for (int k = 0; k < samples; ++k) {
    Eigen::VectorXd q = robots::randomQ(arm, rng);
    q[r] = values[std::uniform_int_distribution<size_t>(0, values.size() - 1)(rng)];
    const Pose T = arm.fk(q);
    const auto sols = arm.ik(T);
    expectSolves(arm, T, sols);
    if (heldChainSigmaMin(arm, q, r) < 1e-3) {
      ++near_singular;
      EXPECT_LT(nearest(sols, q), 1e-4);
      continue;
    }
    EXPECT_TRUE(containsExactly(sols, q, 1e-7)) << arm.name() << ": q = " << q.transpose() << ", nearest solution "
                                                << nearest(sols, q) << " away";
    for (const auto& s : sols)
      EXPECT_NE(std::find(values.begin(), values.end(), s[r]), values.end()) << "redundancy value off the grid";
  }
  std::cout << arm.name() << ": " << near_singular << " of " << samples
            << " samples within 1e-3 of a singularity of the six solved joints\n";
}

}  // namespace

TEST(IkFamilies, ClosedFormsAreFoundFromTheUrdf) {
  REQUIRE_ROBOT_DATA();
  for (const std::string m : {"ur3", "ur5", "ur10", "ur5_joint_limited"}) {
    const Arm arm = robots::ur(m);
    ASSERT_TRUE(arm.hasAnalyticIk()) << m << ": " << arm.analyticIkReason();
    EXPECT_NE(arm.ikMethod().find("three parallel axes"), std::string::npos) << arm.ikMethod();
  }
  const Arm z1 = robots::z1();
  EXPECT_TRUE(z1.hasAnalyticIk()) << z1.analyticIkReason();
  EXPECT_NE(z1.ikMethod().find("three parallel axes"), std::string::npos) << z1.ikMethod();
  // xArm6: an offset wrist (axes 5 and 6 do not meet) and no three parallel axes.
  const Arm xarm = robots::xarm6();
  EXPECT_FALSE(xarm.hasAnalyticIk());
  EXPECT_NE(xarm.analyticIkReason().find("no closed form applies"), std::string::npos) << xarm.analyticIkReason();
  EXPECT_NE(xarm.ikMethod().find("numeric"), std::string::npos);

  const Arm panda = robots::panda(), iiwa = robots::iiwa();
  ASSERT_EQ(panda.dof(), 7);
  ASSERT_EQ(iiwa.dof(), 7);
  EXPECT_TRUE(panda.hasAnalyticIk()) << panda.analyticIkReason();
  EXPECT_TRUE(iiwa.hasAnalyticIk()) << iiwa.analyticIkReason();
  EXPECT_EQ(panda.jointNames()[panda.redundancyJoint()], "panda_joint7");
  EXPECT_EQ(iiwa.jointNames()[iiwa.redundancyJoint()], "lbr_iiwa_joint_3");
  EXPECT_EQ(panda.redundancyValues().size(), static_cast<size_t>(ikswitch::kDefaultRedundancySamples));
}

TEST(IkFamilies, ClosedFormSolutionsReachThePoseAndIncludeTheOriginal) {
  REQUIRE_ROBOT_DATA();
  for (const std::string m : {"ur3", "ur5", "ur10", "ur5_joint_limited"}) checkRoundTrip(robots::ur(m), 300, 11);
  checkRoundTrip(robots::z1(), 300, 12);
  // Kinova Jaco 2 (6 DOF, spherical wrist, continuous joints 1, 4, 6): OPW with a lateral offset.
  const Arm jaco = robots::jaco();
  ASSERT_TRUE(jaco.hasAnalyticIk()) << jaco.analyticIkReason();
  EXPECT_NE(jaco.ikMethod().find("OPW"), std::string::npos) << jaco.ikMethod();
  checkRoundTrip(jaco, 300, 14);
}

TEST(IkFamilies, UrBaseFrameAndUnreachablePoses) {
  REQUIRE_ROBOT_DATA();
  Pose base = Pose::Identity();
  base.linear() = Eigen::AngleAxisd(0.7, Eigen::Vector3d(1, 2, 3).normalized()).toRotationMatrix();
  base.translation() << 0.3, -0.5, 0.8;
  const Arm ur5 = robots::ur("ur5").withBasePose(base);
  checkRoundTrip(ur5, 100, 13);
  Pose far = base;
  far.translation() += Eigen::Vector3d(2.0, 0, 0);
  EXPECT_TRUE(ur5.ik(far).empty());
}

TEST(IkFamilies, UrAnalyticAgreesWithNumeric) {
  REQUIRE_ROBOT_DATA();
  const Arm arm = robots::ur("ur5_joint_limited");
  std::mt19937 rng(5);
  size_t analytic_total = 0, numeric_total = 0;
  for (int k = 0; k < 10; ++k) {
    const Eigen::VectorXd q = robots::randomQ(arm, rng, 0.05);
    const Pose T = arm.fk(q);
    const auto analytic = arm.ikAnalytic(T);
    const auto numeric = arm.ikNumeric(T, 150, k + 1);
    expectSolves(arm, T, numeric);
    ASSERT_FALSE(numeric.empty());
    for (const auto& s : numeric) EXPECT_TRUE(containsExactly(analytic, s, 1e-6)) << "numeric solution not in the analytic set";
    analytic_total += analytic.size();
    numeric_total += numeric.size();
  }
  // The multi-start solver finds most of them.
  EXPECT_GE(2 * numeric_total, analytic_total);
}

TEST(IkFamilies, NumericFallbackSolvesAnOffsetWrist) {
  REQUIRE_ROBOT_DATA();
  const Arm arm = robots::xarm6();
  std::mt19937 rng(9);
  for (int k = 0; k < 5; ++k) {
    const Eigen::VectorXd q = robots::randomQ(arm, rng, 0.1);
    const Pose T = arm.fk(q);
    const auto sols = arm.ik(T);
    ASSERT_FALSE(sols.empty());
    expectSolves(arm, T, sols);
  }
}

// 7 DOF: at every grid value of the redundancy joint every branch of the others.
TEST(IkFamilies, SevenDofOriginalIsAmongTheSolutionsAtGridValues) {
  REQUIRE_ROBOT_DATA();
  checkGridRoundTrip(robots::panda(), 300, 21);
  checkGridRoundTrip(robots::iiwa(), 300, 22);
}

TEST(IkFamilies, SevenDofIkAtAnyRedundancyValue) {
  REQUIRE_ROBOT_DATA();
  for (const Arm& arm : {robots::panda(), robots::iiwa()}) {
    const int r = arm.redundancyJoint();
    std::mt19937 rng(22);
    for (int k = 0; k < 200; ++k) {
      const Eigen::VectorXd q = robots::randomQ(arm, rng);
      const Pose T = arm.fk(q);
      const auto sols = arm.ikAt(T, q[r]);
      expectSolves(arm, T, sols);
      EXPECT_LT(nearest(sols, q), heldChainSigmaMin(arm, q, r) < 1e-3 ? 1e-4 : 1e-7) << arm.name();
      for (const auto& s : sols) EXPECT_EQ(s[r], q[r]);
    }
  }
}

// "Well spread": the solution set of a pose is finite; its redundancy values are
// the grid (the centres of equal cells of the joint's range) and, over poses,
// every grid value is used; the solutions are distinct. A reachable pose whose
// self-motion passes between the grid values gets the values of a finer grid
// instead (never both), so that it is not reported unreachable.
TEST(IkFamilies, SevenDofSolutionSetsAreFiniteAndSpread) {
  REQUIRE_ROBOT_DATA();
  for (const Arm& arm : {robots::panda(), robots::iiwa()}) {
    const int r = arm.redundancyJoint();
    const auto& values = arm.redundancyValues();
    const int n = static_cast<int>(values.size());
    const double lo = arm.lower()[r], hi = arm.upper()[r], cell = (hi - lo) / n;
    EXPECT_NEAR(values.front(), lo + cell / 2, 1e-12);
    EXPECT_NEAR(values.back(), hi - cell / 2, 1e-12);
    for (int k = 1; k < n; ++k) EXPECT_NEAR(values[k] - values[k - 1], cell, 1e-12);
    std::set<double> used;
    std::mt19937 rng(23);
    size_t total = 0, refined = 0;
    const int poses = 300;
    for (int k = 0; k < poses; ++k) {
      const Pose T = arm.fk(robots::randomQ(arm, rng));
      const auto sols = arm.ik(T);
      EXPECT_FALSE(sols.empty()) << arm.name() << ": a reachable pose without solution";
      total += sols.size();
      bool on_grid = false, off_grid = false;
      for (size_t a = 0; a < sols.size(); ++a) {
        const bool grid = std::find(values.begin(), values.end(), sols[a][r]) != values.end();
        on_grid = on_grid || grid;
        off_grid = off_grid || !grid;
        if (grid) used.insert(sols[a][r]);
        for (size_t b = a + 1; b < sols.size(); ++b)
          EXPECT_GT((sols[a] - sols[b]).cwiseAbs().maxCoeff(), 1e-6) << arm.name() << ": duplicate solutions";
      }
      EXPECT_FALSE(on_grid && off_grid) << arm.name() << ": refined values although the grid had solutions";
      refined += off_grid ? 1 : 0;
      // At most 8 branches per value; no joint of these arms spans 4 pi, so at most 2 copies per branch.
      std::set<double> per_value;
      for (const auto& s : sols) per_value.insert(s[r]);
      EXPECT_LE(sols.size(), per_value.size() * 8 * 2);
    }
    EXPECT_EQ(used.size(), values.size()) << arm.name() << ": some grid values never give a solution";
    EXPECT_LT(refined, poses / 5u) << arm.name() << ": the grid misses too many poses";
    std::cout << arm.name() << ": " << static_cast<double>(total) / poses << " solutions per pose, " << refined << " of "
              << poses << " poses on a refined grid\n";
  }
}

TEST(IkFamilies, SevenDofRedundancyOptions) {
  REQUIRE_ROBOT_DATA();
  const Arm panda = robots::panda();
  ikswitch::IkOptions o;
  o.redundancy = ikswitch::RedundancyOptions{};
  o.redundancy->samples = 3;
  const Arm three = panda.withIkOptions(o);
  EXPECT_EQ(three.redundancyValues().size(), 3u);
  EXPECT_EQ(three.ikOptions().redundancy->joint, "panda_joint7");
  EXPECT_EQ(*three.ikOptions().redundancy->samples, 3);

  o.redundancy->samples.reset();
  o.redundancy->values = {-1.0, 0.25};
  const Arm two = panda.withIkOptions(o);
  EXPECT_EQ(two.redundancyValues(), (std::vector<double>{-1.0, 0.25}));
  EXPECT_FALSE(two.ikOptions().redundancy->samples.has_value());

  // Another joint: the Panda with joint 1 held has no closed form; the numeric
  // solver takes over at each value and its solutions still reach the pose.
  ikswitch::IkOptions j1;
  j1.redundancy = ikswitch::RedundancyOptions{"panda_joint1", 2, {}};
  const Arm held1 = panda.withIkOptions(j1);
  EXPECT_FALSE(held1.hasAnalyticIk());
  EXPECT_NE(held1.analyticIkReason().find("panda_joint1"), std::string::npos) << held1.analyticIkReason();
  std::mt19937 rng(3);
  Eigen::VectorXd q = robots::randomQ(panda, rng, 0.2);
  q[0] = held1.redundancyValues()[1];
  const Pose T = panda.fk(q);
  const auto sols = held1.ik(T);
  ASSERT_FALSE(sols.empty());
  expectSolves(held1, T, sols);
  for (const auto& s : sols) EXPECT_TRUE(s[0] == held1.redundancyValues()[0] || s[0] == held1.redundancyValues()[1]);

  // iiwa with joint 7 held instead of joint 3: a spherical shoulder, closed form too.
  ikswitch::IkOptions j7;
  j7.redundancy = ikswitch::RedundancyOptions{"lbr_iiwa_joint_7", std::nullopt, {}};
  const Arm iiwa7 = robots::iiwa().withIkOptions(j7);
  EXPECT_TRUE(iiwa7.hasAnalyticIk()) << iiwa7.analyticIkReason();
  checkGridRoundTrip(iiwa7, 100, 24);
}

TEST(IkFamilies, BadIkInput) {
  REQUIRE_ROBOT_DATA();
  const Arm panda = robots::panda();
  auto error = [](auto f) {
    try {
      f();
    } catch (const ikswitch::InvalidInput& e) {
      return std::string(e.what());
    }
    return std::string();
  };
  Pose nan_pose = Pose::Identity();
  nan_pose.translation().x() = std::nan("");
  EXPECT_NE(error([&] { panda.ik(nan_pose); }).find("NaN"), std::string::npos);
  EXPECT_NE(error([&] { panda.ikAt(nan_pose, 0.0); }).find("NaN"), std::string::npos);
  EXPECT_NE(error([&] { robots::ur("ur5").ik(nan_pose); }).find("NaN"), std::string::npos);
  EXPECT_NE(error([&] { panda.ikAt(Pose::Identity(), 10.0); }).find("outside the limits"), std::string::npos);
  EXPECT_NE(error([&] { robots::ur("ur5").ikAt(Pose::Identity(), 0.0); }).find("7"), std::string::npos);

  ikswitch::IkOptions o;
  o.redundancy = ikswitch::RedundancyOptions{};
  o.redundancy->samples = 0;
  EXPECT_NE(error([&] { panda.withIkOptions(o); }).find("samples"), std::string::npos);
  o.redundancy->samples = 4;
  o.redundancy->values = {0.1};
  EXPECT_NE(error([&] { panda.withIkOptions(o); }).find("not both"), std::string::npos);
  o.redundancy->samples.reset();
  o.redundancy->values = {0.1, 5.0};
  EXPECT_NE(error([&] { panda.withIkOptions(o); }).find("outside the limits"), std::string::npos);
  o.redundancy->values = {0.1, std::nan("")};
  EXPECT_NE(error([&] { panda.withIkOptions(o); }).find("not finite"), std::string::npos);
  o.redundancy->values.clear();
  o.redundancy->joint = "elbow";
  const std::string e = error([&] { panda.withIkOptions(o); });
  EXPECT_NE(e.find("'elbow' is not a joint"), std::string::npos) << e;
  EXPECT_NE(e.find("panda_joint4"), std::string::npos) << e;
  // A parameter that would do nothing: redundancy of a 6-joint arm.
  ikswitch::IkOptions r6;
  r6.redundancy = ikswitch::RedundancyOptions{};
  EXPECT_NE(error([&] { robots::ur("ur5").withIkOptions(r6); }).find("7 joints"), std::string::npos);
}

// Tracking stays damped least squares: the 6 x 7 Jacobian is the derivative of
// FK, and diffIk follows a path of small steps.
TEST(IkFamilies, SevenDofDiffIkTracks) {
  REQUIRE_ROBOT_DATA();
  for (const Arm& arm : {robots::panda(), robots::iiwa()}) {
    std::mt19937 rng(31);
    auto sigmaMin = [&](const Eigen::VectorXd& x) {
      return Eigen::JacobiSVD<Eigen::MatrixXd>(arm.jacobian(x)).singularValues()[5];
    };
    for (int k = 0; k < 20; ++k) {
      const double sign = k % 2 ? 1 : -1;
      Eigen::VectorXd q = robots::randomQ(arm, rng, 0.3);
      // Away from singularities at both ends of the path (damped least squares slows down near them).
      while (sigmaMin(q) < 0.05 || sigmaMin(q + Eigen::VectorXd::Constant(7, 0.2 * sign)) < 0.05)
        q = robots::randomQ(arm, rng, 0.3);
      const auto J = arm.jacobian(q);
      ASSERT_EQ(J.cols(), 7);
      for (int i = 0; i < 7; ++i) {
        Eigen::VectorXd dq = Eigen::VectorXd::Zero(7);
        dq[i] = 1e-6;
        const Pose A = arm.fk(q + dq), B = arm.fk(q - dq);
        const Eigen::Vector3d v = (A.translation() - B.translation()) / 2e-6;
        EXPECT_LT((v - J.col(i).head<3>()).norm(), 1e-6);
      }
      // A path: 20 steps of 0.01 rad on every joint, tracked from q with the planner's options.
      Eigen::VectorXd cur = q;
      for (int s = 1; s <= 20; ++s) {
        const Pose target = arm.fk(q + Eigen::VectorXd::Constant(7, 0.01 * s * sign));
        const auto r = arm.diffIk(target, cur, ikswitch::TrackingOptions{}.diff_ik);
        ASSERT_EQ(r.status, ikswitch::DiffIkResult::Status::Converged) << arm.name() << " step " << s;
        cur = r.q;
      }
    }
  }
}

// An IK switch of a 7-DOF arm: the tracker's switchSolution picks another
// solution of the same grasp among ik() (a finite set), not the current one.
TEST(IkFamilies, SevenDofIkSwitchPicksAnotherSolution) {
  REQUIRE_ROBOT_DATA();
  Pose left = Pose::Identity(), right = Pose::Identity();
  left.translation() << 0, -0.45, 0;
  right.translation() << 0, 0.45, 0;
  std::vector<Arm> arms{robots::panda(left), robots::panda(right)};
  const auto object = ikswitch::RigidBody::fromUrdfString(R"(<robot name="bar"><link name="bar">
      <inertial><mass value="1"/><inertia ixx="0.01" iyy="0.01" izz="0.01" ixy="0" ixz="0" iyz="0"/></inertial>
      <collision><geometry><box size="0.04 0.5 0.04"/></geometry></collision></link></robot>)");
  // Grasps at the ends of the bar, gripper z pointing down.
  Pose g0 = Pose::Identity(), g1 = Pose::Identity();
  g0.linear() = Eigen::AngleAxisd(kPi, Eigen::Vector3d::UnitX()).toRotationMatrix();
  g1.linear() = g0.linear();
  g0.translation() << 0, -0.2, 0;
  g1.translation() << 0, 0.2, 0;
  ikswitch::CollisionWorldOptions copt;
  copt.arm_names = {"left", "right"};
  copt.grasp_links = {"panda_hand", "panda_leftfinger", "panda_rightfinger"};  // they hold the bar
  auto sys = std::make_shared<ikswitch::ClosedChainSystem>(arms, object, std::vector<Pose>{g0, g1},
                                                          std::vector<std::pair<ikswitch::RigidBody, Pose>>{},
                                                          std::vector<ikswitch::SupportSurface>{}, copt);
  Pose obj = Pose::Identity();
  obj.translation() << 0.45, 0, 0.35;
  ikswitch::CollisionWorkspace cws(sys->world());
  const auto combos = sys->ikCombinations(cws, obj, {Eigen::VectorXd::Zero(7), Eigen::VectorXd::Zero(7)}, 1e-3);
  ASSERT_FALSE(combos.empty());
  const ikswitch::ClosedChainTracker tracker(sys);
  ikswitch::TrackerWorkspace ws(*sys);
  const auto& c = combos.front();
  Pose next = obj;
  next.translation().z() += 0.01;
  const auto s = tracker.switchSolution(ws, c, 0, next);
  ASSERT_TRUE(s.has_value());
  EXPECT_GT((*s - c.q[0]).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_TRUE(containsExactly(arms[0].ik(sys->tcpTarget(0, obj)), *s, 1e-12));
  const Pose F = arms[0].fk(*s), G = sys->tcpTarget(0, obj);
  EXPECT_LT((F.translation() - G.translation()).norm(), 1e-9);

  // Tracking the bar through large rotations: where an arm ends at a joint limit,
  // the switch request moves it to another solution of the same grasp.
  int switches = 0;
  for (double angle : {-2.5, -2.0, -1.5, 1.5, 2.0, 2.5})
    for (int axis = 0; axis < 3; ++axis) {
      Pose target = obj;
      target.linear() = Eigen::AngleAxisd(angle, Eigen::Vector3d::Unit(axis)).toRotationMatrix();
      const auto r = tracker.track(ws, c, target, true);
      if (r.status != ikswitch::TrackStatus::NeedSwitch) continue;
      ++switches;
      const int i = r.switch_request->arms.at(0);
      const auto& before = r.switch_request->before;
      const auto& after = r.switch_request->after;
      EXPECT_GT((after.q[i] - before.q[i]).cwiseAbs().maxCoeff(), 1e-3);
      EXPECT_TRUE(containsExactly(arms[i].ik(sys->tcpTarget(i, before.object)), after.q[i], 1e-12));
      EXPECT_TRUE(sys->isValid(ws.collision, after));
    }
  EXPECT_GE(switches, 1) << "no rotation drove an arm into a joint limit";
}

// ikNearest is the scan of ik() it replaces: the solution with the least largest
// joint difference from `from`, the first of ik()'s order among equals, for 7-joint
// arms (whose closed form it solves at fewer redundancy values) and 6-joint ones,
// from configurations near a solution and far from every one, and none when ik()
// has none.
TEST(IkFamilies, IkNearestIsTheNearestOfAllSolutions) {
  REQUIRE_ROBOT_DATA();
  std::mt19937 rng(11);
  for (const Arm& arm : {robots::panda(), robots::iiwa(), robots::ur("ur5")}) {
    int solved = 0;
    for (int trial = 0; trial < 200; ++trial) {
      const Pose T = arm.fk(robots::randomQ(arm, rng));
      Eigen::VectorXd from = robots::randomQ(arm, rng);
      const auto all = arm.ik(T);
      if (trial % 2 && !all.empty())  // near a solution: its redundancy value's neighbours decide
        from = all[trial % all.size()] + 0.05 * Eigen::VectorXd::Random(arm.dof());
      const Eigen::VectorXd* expected = nullptr;
      for (const auto& q : all)
        if (!expected || (q - from).cwiseAbs().maxCoeff() < (*expected - from).cwiseAbs().maxCoeff()) expected = &q;
      const auto got = arm.ikNearest(T, from);
      ASSERT_EQ(got.has_value(), expected != nullptr) << arm.name() << " trial " << trial;
      if (got) {
        EXPECT_EQ(*got, *expected) << arm.name() << " trial " << trial;
        ++solved;
      }
    }
    EXPECT_GT(solved, 150) << arm.name();
    Pose far = Pose::Identity();
    far.translation() << 5, 0, 0;
    EXPECT_FALSE(arm.ikNearest(far, Eigen::VectorXd::Zero(arm.dof())).has_value()) << arm.name();
    EXPECT_THROW(arm.ikNearest(far, Eigen::VectorXd::Zero(arm.dof() + 1)), ikswitch::InvalidInput) << arm.name();
  }
}
