// Forward kinematics against the two independent descriptions of the VS060 in
// the reference data (the DH table and the joint origins at q = 0), the
// Jacobian against finite differences, and the damped least-squares tracker.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>

#include <cmath>

#include "../test_common.hpp"

using ikswitch::Pose;

namespace {
constexpr double kPi = 3.14159265358979323846;
constexpr double kDeg = kPi / 180.0;

Pose dh(double theta, double d, double a, double alpha) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(theta, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  T = T * test::translation(0, 0, d) * test::translation(a, 0, 0);
  T.linear() = T.linear() * Eigen::AngleAxisd(alpha, Eigen::Vector3d::UnitX()).toRotationMatrix();
  return T;
}

// The reference DH table (theta = q + offset): flange pose in the base frame.
Pose dhFlange(const Eigen::VectorXd& q) {
  const double off[6] = {0, -90 * kDeg, 90 * kDeg, 0, 0, 0};
  const double d[6] = {0.345, 0, 0, 0.300, 0, 0.070};
  const double a[6] = {0, 0.305, -0.010, 0, 0, 0};
  const double al[6] = {-90 * kDeg, 0, 90 * kDeg, -90 * kDeg, 90 * kDeg, 0};
  Pose T = Pose::Identity();
  for (int i = 0; i < 6; ++i) T = T * dh(q[i] + off[i], d[i], a[i], al[i]);
  return T;
}

// Flange -> TCP of the reference tool: +90 deg about z, then 0.2017 m along z.
Pose tool() {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(kPi / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T * test::translation(0, 0, 0.2017);
}

// The joint-origin description as a product of exponentials: joint points and
// axes at q = 0, the flange at (-0.010, 0, 1.020) with the base orientation.
Pose poeFlange(const Eigen::VectorXd& q) {
  const Eigen::Vector3d pts[6] = {{0, 0, 0.182}, {0, 0, 0.345}, {0, 0, 0.650}, {-0.010, 0, 0.815}, {-0.010, 0, 0.950}, {-0.010, 0, 1.020}};
  const Eigen::Vector3d ax[6] = {Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitY(),
                                 Eigen::Vector3d::UnitZ(), Eigen::Vector3d::UnitY(), Eigen::Vector3d::UnitZ()};
  Pose T = Pose::Identity();
  for (int i = 0; i < 6; ++i) {
    Pose E = Pose::Identity();  // rotation by q_i about the line through pts[i] along ax[i]
    E.linear() = Eigen::AngleAxisd(q[i], ax[i]).toRotationMatrix();
    E.translation() = pts[i] - E.linear() * pts[i];
    T = T * E;
  }
  return T * test::translation(-0.010, 0, 1.020);
}

double maxDiff(const Pose& A, const Pose& B) { return (A.matrix() - B.matrix()).cwiseAbs().maxCoeff(); }
}  // namespace

TEST(Kinematics, ModelMatchesReferenceLimits) {
  const auto arm = test::vs060();
  ASSERT_EQ(arm.dof(), 6);
  const double lo[6] = {-170, -120, -125, -270, -95, -185}, hi[6] = {170, 120, 155, 270, 95, 185};
  for (int i = 0; i < 6; ++i) {
    EXPECT_NEAR(arm.lower()[i], lo[i] * kDeg, 1e-9);
    EXPECT_NEAR(arm.upper()[i], hi[i] * kDeg, 1e-9);
  }
  EXPECT_NEAR(arm.velocityLimits()[5], 6.283185, 1e-6);
}

TEST(Kinematics, FkMatchesDhTableAndJointOrigins) {
  const auto flange = test::vs060(Pose::Identity(), "link6");
  const auto tcp = test::vs060();
  std::mt19937 rng(7);
  for (int k = 0; k < 500; ++k) {
    const Eigen::VectorXd q = test::randomQ(tcp, rng);
    EXPECT_LT(maxDiff(flange.fk(q), dhFlange(q)), 1e-9);
    EXPECT_LT(maxDiff(flange.fk(q), poeFlange(q)), 1e-9);
    EXPECT_LT(maxDiff(tcp.fk(q), dhFlange(q) * tool()), 1e-9);
  }
}

TEST(Kinematics, BasePoseMovesTheArm) {
  Pose base = test::translation(0, 0.536, 0);
  base.linear() = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  const auto arm = test::vs060(base);
  const auto local = test::vs060();
  std::mt19937 rng(3);
  const Eigen::VectorXd q = test::randomQ(arm, rng);
  EXPECT_LT(maxDiff(arm.fk(q), base * local.fk(q)), 1e-12);
}

TEST(Kinematics, JacobianMatchesFiniteDifferences) {
  const auto arm = test::vs060(test::translation(0.1, -0.5, 0.0));
  std::mt19937 rng(11);
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd q = test::randomQ(arm, rng, 0.01);
    const auto J = arm.jacobian(q);
    const double h = 1e-6;
    for (int i = 0; i < 6; ++i) {
      Eigen::VectorXd qp = q, qm = q;
      qp[i] += h;
      qm[i] -= h;
      const Pose Tp = arm.fk(qp), Tm = arm.fk(qm);
      const Eigen::Vector3d v = (Tp.translation() - Tm.translation()) / (2 * h);
      const Eigen::Vector3d w = ikswitch::logSO3(Tp.linear() * Tm.linear().transpose()) / (2 * h);
      EXPECT_LT((J.col(i).head<3>() - v).norm(), 1e-7);
      EXPECT_LT((J.col(i).tail<3>() - w).norm(), 1e-7);
    }
  }
}

TEST(Kinematics, FkJacobianAndJacobianRate) {
  // fkJacobian gives fk's and jacobian's numbers; jacobianRate is the tip's
  // acceleration on q(t) = q + t qd: linear by second differences of fk, angular by
  // central differences of the angular velocity J(q(t)) qd.
  const auto arm = test::vs060(test::translation(0.1, -0.5, 0.0));
  std::mt19937 rng(13);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  for (int k = 0; k < 50; ++k) {
    const Eigen::VectorXd q = test::randomQ(arm, rng, 0.01);
    Eigen::VectorXd qd(6);
    for (int i = 0; i < 6; ++i) qd[i] = 2.0 * u(rng);
    Pose T;
    Eigen::Matrix<double, 6, Eigen::Dynamic> J;
    arm.fkJacobian(q, T, J);
    EXPECT_EQ(T.matrix(), arm.fk(q).matrix());
    EXPECT_EQ(J, arm.jacobian(q));
    const Eigen::Matrix<double, 6, 1> a = arm.jacobianRate(q, qd);
    const double h = 1e-4;
    const Eigen::Vector3d lin = (arm.fk(q + h * qd).translation() - 2 * T.translation() +
                                 arm.fk(q - h * qd).translation()) / (h * h);
    const Eigen::Vector3d ang = ((arm.jacobian(q + h * qd) - arm.jacobian(q - h * qd)) * qd).tail<3>() / (2 * h);
    EXPECT_LT((a.head<3>() - lin).norm(), 1e-5 * (1 + lin.norm())) << k;
    EXPECT_LT((a.tail<3>() - ang).norm(), 1e-6 * (1 + ang.norm())) << k;
  }
  EXPECT_TRUE(arm.jacobianRate(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)).isZero(0));
  EXPECT_THROW(arm.jacobianRate(Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(5)), ikswitch::InvalidInput);
}

TEST(Kinematics, DiffIkTracksSmallMotions) {
  const auto arm = test::vs060();
  std::mt19937 rng(5);
  int converged = 0;
  for (int k = 0; k < 100; ++k) {
    const Eigen::VectorXd q = test::randomQ(arm, rng, 0.3);
    Eigen::VectorXd q2 = q;
    q2 += Eigen::VectorXd::Constant(6, 0.01);
    const Pose target = arm.fk(q2);
    const auto r = arm.diffIk(target, q);
    if (r.status == ikswitch::DiffIkResult::Status::Converged) {
      ++converged;
      EXPECT_LT(ikswitch::poseError(arm.fk(r.q), target).squaredNorm(), 1e-7);
    }
  }
  EXPECT_GE(converged, 95);
}

// A tracker chains diffIk calls into one result: each call starts where the last
// converged and reuses its chain. The results must be those of fresh calls, bit
// for bit, and the kept chain that of forward kinematics at the converged q.
TEST(Kinematics, DiffIkIntoAReusedResultEqualsFreshCalls) {
  const auto arm = test::vs060();
  std::mt19937 rng(11);
  ikswitch::DiffIkResult kept;
  int warm = 0;
  for (int path = 0; path < 10; ++path) {
    Eigen::VectorXd q = test::randomQ(arm, rng, 0.3);
    const Eigen::VectorXd step = Eigen::VectorXd::LinSpaced(6, 0.004, 0.009);
    for (int k = 1; k <= 20; ++k) {
      const Pose target = arm.fk(q + k * step);
      const Eigen::VectorXd from = k == 1 ? q : kept.q;  // from where the last call converged
      warm += kept.chain_at_q && kept.q == from;
      const auto fresh = arm.diffIk(target, from);
      arm.diffIk(target, from, {}, kept);
      ASSERT_EQ(kept.status, fresh.status);
      ASSERT_EQ(kept.iterations, fresh.iterations);
      ASSERT_EQ(kept.error_sq, fresh.error_sq);
      ASSERT_EQ(kept.limit_joint, fresh.limit_joint);
      ASSERT_TRUE(kept.q == fresh.q) << "path " << path << " step " << k;
      if (fresh.status != ikswitch::DiffIkResult::Status::Converged) break;
      ASSERT_TRUE(kept.chain_at_q);
      EXPECT_LT(maxDiff(kept.tip, arm.fk(kept.q)), 1e-12);
      EXPECT_LT((arm.jacobian(kept.q).bottomRows(3).col(5) - kept.axes[5]).norm(), 1e-12);
    }
  }
  EXPECT_GE(warm, 150);  // most calls reused the chain
}

TEST(Kinematics, DiffIkReportsTheJointAtItsLimit) {
  const auto arm = test::vs060();
  Eigen::VectorXd q(6);
  q << 0.3, 0.2, 0.8, 0.1, 0.6, arm.upper()[5] - 0.001;
  Eigen::VectorXd beyond = q;
  beyond[5] += 0.2;  // the target needs joint 6 past its upper limit
  const auto r = arm.diffIk(arm.fk(beyond), q);
  EXPECT_EQ(r.status, ikswitch::DiffIkResult::Status::JointLimit);
  EXPECT_EQ(r.limit_joint, 5);
  EXPECT_TRUE(arm.withinLimits(r.q));
}

TEST(Kinematics, IkScoreIsThePapersQuadratic) {
  const auto arm = test::vs060();
  std::mt19937 rng(9);
  const Eigen::VectorXd q = test::randomQ(arm, rng);
  double expected = 0;
  for (int i = 0; i < 6; ++i) expected += (arm.upper()[i] - q[i]) * (q[i] - arm.lower()[i]);
  EXPECT_NEAR(arm.ikScore(q), expected, 1e-12);
  EXPECT_NEAR(arm.ikScore(arm.lower()), 0.0, 1e-12);
}
