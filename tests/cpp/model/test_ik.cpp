// All-solutions inverse kinematics: every solution reproduces the pose by FK,
// lies within the limits, the generating configuration is among them, the
// analytic and numeric solvers agree, and unreachable poses give nothing.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>

#include "../test_common.hpp"

using ikswitch::Pose;

namespace {
bool contains(const std::vector<Eigen::VectorXd>& sols, const Eigen::VectorXd& q, double tol) {
  for (const auto& s : sols)
    if ((s - q).cwiseAbs().maxCoeff() < tol) return true;
  return false;
}
void expectSolves(const ikswitch::Arm& arm, const Pose& T, const std::vector<Eigen::VectorXd>& sols) {
  for (const auto& s : sols) {
    const Pose F = arm.fk(s);
    EXPECT_LT((F.translation() - T.translation()).norm(), 1e-9);
    EXPECT_LT(ikswitch::rotationAngle(F.linear(), T.linear()), 1e-9);
    EXPECT_TRUE(arm.withinLimits(s));
  }
}
}  // namespace

TEST(Ik, VS060IsAnalytic) {
  const auto arm = test::vs060();
  EXPECT_TRUE(arm.hasAnalyticIk()) << arm.analyticIkReason();
}

TEST(Ik, EverySolutionIsValidAndTheOriginalIsAmongThem) {
  Pose base = test::translation(0, -0.536, 0);
  const auto arm = test::vs060(base);
  std::mt19937 rng(42);
  size_t total = 0, most = 0;
  for (int k = 0; k < 2000; ++k) {
    const Eigen::VectorXd q = test::randomQ(arm, rng);
    const Pose T = arm.fk(q);
    const auto sols = arm.ik(T);
    expectSolves(arm, T, sols);
    EXPECT_TRUE(contains(sols, q, 1e-7)) << "q = " << q.transpose();
    total += sols.size();
    most = std::max(most, sols.size());
  }
  EXPECT_GT(total, 2000u * 4);  // most poses have several branches
  EXPECT_GT(most, 8u);          // J4 and J6 span more than 2*pi: shifted copies appear
}

TEST(Ik, AnalyticAgreesWithNumeric) {
  const auto arm = test::vs060();
  std::mt19937 rng(3);
  for (int k = 0; k < 15; ++k) {
    const Eigen::VectorXd q = test::randomQ(arm, rng, 0.05);
    const Pose T = arm.fk(q);
    const auto analytic = arm.ikAnalytic(T);
    const auto numeric = arm.ikNumeric(T, 150, k + 1);
    expectSolves(arm, T, numeric);
    ASSERT_FALSE(numeric.empty());
    for (const auto& s : numeric) EXPECT_TRUE(contains(analytic, s, 1e-6)) << "numeric solution not in the analytic set";
    // The multi-start solver finds most branches: at least half of the analytic set.
    EXPECT_GE(2 * numeric.size(), analytic.size());
  }
}

TEST(Ik, UnreachablePoseGivesNoSolution) {
  const auto arm = test::vs060();
  EXPECT_TRUE(arm.ik(test::translation(2.0, 0, 0.5)).empty());
  EXPECT_TRUE(arm.ik(test::translation(0, 0, 3.0)).empty());
  EXPECT_TRUE(arm.ikNumeric(test::translation(2.0, 0, 0.5), 10).empty());
}

TEST(Ik, NonOrthoParallelArmFallsBackToNumeric) {
  // A 6R chain whose wrist axes do not meet: the analytic solver refuses it
  // with a reason, and ik() uses the numeric solver.
  const std::string xml = R"(<robot name="offset_wrist">
    <link name="b"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/><link name="l6"/>
    <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
    <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/><limit lower="-2.5" upper="2.5" effort="1" velocity="1"/></joint>
    <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="0 0 0.3"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
    <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0.05 0.1"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
    <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0.04 0 0.1"/><axis xyz="0 0 1"/><limit lower="-3" upper="3" effort="1" velocity="1"/></joint>
  </robot>)";
  const auto arm = ikswitch::Arm::fromUrdfString(xml, "b", "l6");
  EXPECT_FALSE(arm.hasAnalyticIk());
  EXPECT_NE(arm.analyticIkReason().find("do not meet"), std::string::npos) << arm.analyticIkReason();
  EXPECT_THROW(arm.ikAnalytic(Pose::Identity()), ikswitch::UnsupportedModel);
  Eigen::VectorXd q(6);
  q << 0.3, -0.4, 0.9, 0.2, 0.7, -0.5;
  const Pose T = arm.fk(q);
  const auto sols = arm.ik(T);
  expectSolves(arm, T, sols);
  EXPECT_FALSE(sols.empty());
}

TEST(Ik, SolverParametersComeFromTheUrdf) {
  // The same arm with the base rotated inside the URDF (a fixed joint before
  // joint 1) and joint 2 flipped (axis -y, limits mirrored): still analytic.
  const std::string xml = R"(<robot name="rotated">
    <link name="world"/><link name="b"/><link name="l1"/><link name="l2"/><link name="l3"/><link name="l4"/><link name="l5"/><link name="l6"/>
    <joint name="mount" type="fixed"><parent link="world"/><child link="b"/><origin xyz="0.1 0.2 0.3" rpy="0.3 -0.2 1.0"/></joint>
    <joint name="j1" type="revolute"><parent link="b"/><child link="l1"/><origin xyz="0 0 0.182"/><axis xyz="0 0 1"/><limit lower="-2.9" upper="2.9" effort="1" velocity="1"/></joint>
    <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0.05 0.02 0.163"/><axis xyz="0 -1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
    <joint name="j3" type="revolute"><parent link="l2"/><child link="l3"/><origin xyz="0 0 0.305" rpy="0 0.4 0"/><axis xyz="0 1 0"/><limit lower="-2.1" upper="2.6" effort="1" velocity="1"/></joint>
    <joint name="j4" type="revolute"><parent link="l3"/><child link="l4"/><origin xyz="-0.010 0 0.165"/><axis xyz="0 0 1"/><limit lower="-4.7" upper="4.7" effort="1" velocity="1"/></joint>
    <joint name="j5" type="revolute"><parent link="l4"/><child link="l5"/><origin xyz="0 0 0.135"/><axis xyz="0 1 0"/><limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
    <joint name="j6" type="revolute"><parent link="l5"/><child link="l6"/><origin xyz="0 0 0.07" rpy="0 0 0.5"/><axis xyz="0 0 1"/><limit lower="-3.2" upper="3.2" effort="1" velocity="1"/></joint>
  </robot>)";
  const auto arm = ikswitch::Arm::fromUrdfString(xml, "world", "l6");
  ASSERT_TRUE(arm.hasAnalyticIk()) << arm.analyticIkReason();
  std::mt19937 rng(8);
  for (int k = 0; k < 300; ++k) {
    const Eigen::VectorXd q = test::randomQ(arm, rng);
    const Pose T = arm.fk(q);
    const auto sols = arm.ik(T);
    expectSolves(arm, T, sols);
    EXPECT_TRUE(contains(sols, q, 1e-7));
  }
}
