// ClosedChainConstraint (the grasp constraint as an OMPL constraint) on the
// two-arm VS060 workcell holding the L-shape from above, and with a third arm.
#include <gtest/gtest.h>

#include <ikswitch/baseline/closed_chain_constraint.hpp>
#include <ikswitch/core/error.hpp>

#include "closed_chain_fixture.hpp"

using ikswitch::ClosedChainConstraint;
using ikswitch::ClosedChainSystem;
using ikswitch::CompositeConfig;
using ikswitch::Pose;
using test::startObject;
using test::workcell;

namespace {
Eigen::MatrixXd centralDifferences(const ClosedChainConstraint& c, const Eigen::VectorXd& x, double h = 1e-6) {
  Eigen::MatrixXd J(c.getCoDimension(), x.size());
  Eigen::VectorXd fp(c.getCoDimension()), fm(c.getCoDimension());
  for (int j = 0; j < x.size(); ++j) {
    Eigen::VectorXd xp = x, xm = x;
    xp[j] += h;
    xm[j] -= h;
    c.function(xp, fp);
    c.function(xm, fm);
    J.col(j) = (fp - fm) / (2 * h);
  }
  return J;
}

Eigen::VectorXd randomOffset(int n, double size, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> u(-size, size);
  Eigen::VectorXd d(n);
  for (int i = 0; i < n; ++i) d[i] = u(rng);
  return d;
}
}  // namespace

TEST(ClosedChainConstraint, DimensionsAndZeroOnTheManifold) {
  const auto& w = workcell();
  ASSERT_EQ(w.start.q.size(), 2u);
  const ClosedChainConstraint c(w.system);
  EXPECT_EQ(c.getAmbientDimension(), 12u);
  EXPECT_EQ(c.getCoDimension(), 6u);
  EXPECT_EQ(c.getManifoldDimension(), 6u);
  EXPECT_DOUBLE_EQ(c.getTolerance(), 1e-5);
  EXPECT_EQ(c.getMaxIterations(), 50u);
  const Eigen::VectorXd x = c.flatten(w.start);
  Eigen::VectorXd f(6);
  c.function(x, f);
  EXPECT_LT(f.norm(), 1e-9) << f.transpose();
  EXPECT_TRUE(c.isSatisfied(x));
  // The implied object pose is the one the start was built for.
  const Pose P = c.objectPose(x);
  EXPECT_LT((P.translation() - startObject().translation()).norm(), 1e-9);
  EXPECT_LT((P.linear() - startObject().linear()).norm(), 1e-9);
  EXPECT_LT(w.system->graspResidual(c.toConfig(x)).position, 1e-9);
}

TEST(ClosedChainConstraint, AnalyticJacobianMatchesFiniteDifferences) {
  const auto& w = workcell();
  const ClosedChainConstraint c(w.system);
  const Eigen::VectorXd x0 = c.flatten(w.start);
  Eigen::MatrixXd J(6, 12);
  // On the manifold.
  c.jacobian(x0, J);
  EXPECT_LT((J - centralDifferences(c, x0)).cwiseAbs().maxCoeff(), 1e-6);
  // OMPL's own numerical Jacobian (seven-point stencil) agrees too.
  Eigen::MatrixXd Jo(6, 12);
  c.ompl::base::Constraint::jacobian(x0, Jo);
  EXPECT_LT((J - Jo).cwiseAbs().maxCoeff(), 1e-6);
  // Off the manifold: 1e-3 rad and 0.1 rad away (the Jacobian is exact there too).
  for (double size : {1e-3, 0.1}) {
    const Eigen::VectorXd x = x0 + randomOffset(12, size, 7);
    Eigen::VectorXd f(6);
    c.function(x, f);
    EXPECT_GT(f.norm(), size * 1e-2);
    c.jacobian(x, J);
    EXPECT_LT((J - centralDifferences(c, x)).cwiseAbs().maxCoeff(), 1e-6) << "offset " << size;
  }
}

TEST(ClosedChainConstraint, ProjectionReturnsToTheManifold) {
  const auto& w = workcell();
  const ClosedChainConstraint c(w.system);
  for (unsigned seed = 1; seed <= 5; ++seed) {
    Eigen::VectorXd x = c.flatten(w.start) + randomOffset(12, 0.05, seed);
    ASSERT_FALSE(c.isSatisfied(x));
    ASSERT_TRUE(c.project(x));
    EXPECT_LT(c.distance(x), c.getTolerance());
    const auto r = w.system->graspResidual(c.toConfig(x));
    EXPECT_LT(r.position, 1e-5);
    EXPECT_LT(r.rotation, 1e-5);
  }
}

TEST(ClosedChainConstraint, RejectsSystemsWithoutAClosedChain) {
  EXPECT_THROW(ClosedChainConstraint(nullptr), ikswitch::InvalidInput);
  const auto& w = workcell();
  EXPECT_THROW(ClosedChainConstraint(w.system, 0.0), ikswitch::InvalidInput);
  auto single = std::make_shared<const ClosedChainSystem>(
      std::vector<ikswitch::Arm>{test::vs060()}, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")),
      std::vector<Pose>{Pose::Identity()}, std::vector<std::pair<ikswitch::RigidBody, Pose>>{});
  EXPECT_THROW(ClosedChainConstraint{single}, ikswitch::InvalidInput);
}


// Three arms: two relations to arm 0, twelve equations on eighteen joints.
TEST(ClosedChainConstraint, ThreeArms) {
  const auto& w = test::workcell3();
  ASSERT_EQ(w.start.q.size(), 3u);
  const ClosedChainConstraint c(w.system);
  EXPECT_EQ(c.getAmbientDimension(), 18u);
  EXPECT_EQ(c.getCoDimension(), 12u);
  EXPECT_EQ(c.getManifoldDimension(), 6u);
  const Eigen::VectorXd x0 = c.flatten(w.start);
  Eigen::VectorXd f(12);
  c.function(x0, f);
  EXPECT_LT(f.norm(), 1e-9) << f.transpose();
  Eigen::MatrixXd J(12, 18);
  for (double size : {0.0, 1e-3, 0.1}) {
    const Eigen::VectorXd x = x0 + randomOffset(18, size, 11);
    c.jacobian(x, J);
    EXPECT_LT((J - centralDifferences(c, x)).cwiseAbs().maxCoeff(), 1e-6) << "offset " << size;
  }
  for (unsigned seed = 1; seed <= 3; ++seed) {
    Eigen::VectorXd x = x0 + randomOffset(18, 0.05, seed);
    ASSERT_TRUE(c.project(x));
    const auto r = w.system->graspResidual(c.toConfig(x));
    EXPECT_LT(r.position, 1e-5);
    EXPECT_LT(r.rotation, 1e-5);
  }
}
