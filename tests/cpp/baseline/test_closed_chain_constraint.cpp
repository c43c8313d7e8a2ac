// ClosedChainConstraint (the grasp constraint as an OMPL constraint) and the
// projection baseline planner planProjected() on the two-arm VS060 workcell
// holding the L-shape from above.
#include <gtest/gtest.h>

#include <ikswitch/baseline/closed_chain_constraint.hpp>
#include <ikswitch/stage1/closed_chain_path.hpp>
#include <ikswitch/core/error.hpp>

#include <chrono>
#include <iostream>

#include "../test_common.hpp"

using ikswitch::ClosedChainConstraint;
using ikswitch::ClosedChainSystem;
using ikswitch::CompositeConfig;
using ikswitch::Pose;

namespace {
constexpr double kPi = 3.14159265358979323846;

Pose rotZ(double a) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// The object above the table, z down; left arm on bar B, right arm on bar A, TCP z = object z
/// (approach from above). (0.45, 0, 0.25) is out of the left arm's reach with this grasp.
Pose startObject() {
  Pose P = test::translation(0.30, 0.0, 0.15);
  P.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return P;
}

std::shared_ptr<const ClosedChainSystem> makeSystem() {
  std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)),
                                  test::vs060(test::translation(0, 0.536, 0))};
  std::vector<Pose> grasps{test::translation(-0.16, 0.15, 0) * rotZ(kPi / 2), test::translation(0.12, 0, 0)};
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env{
      {ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  return std::make_shared<const ClosedChainSystem>(arms, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")),
                                                   grasps, env, std::vector<ikswitch::SupportSurface>{}, opt);
}

/// The valid combination of IK solutions with the largest summed IK score.
CompositeConfig bestConfig(const ClosedChainSystem& sys, const Pose& object) {
  const auto left = sys.arm(0).ik(sys.tcpTarget(0, object));
  const auto right = sys.arm(1).ik(sys.tcpTarget(1, object));
  EXPECT_FALSE(left.empty());
  EXPECT_FALSE(right.empty());
  ikswitch::CollisionWorkspace ws(sys.world());
  CompositeConfig best;
  double best_score = -1e300;
  for (const auto& a : left)
    for (const auto& b : right) {
      CompositeConfig c{{a, b}, object};
      if (!sys.isValid(ws, c)) continue;
      const double s = sys.arm(0).ikScore(a) + sys.arm(1).ikScore(b);
      if (s > best_score) {
        best_score = s;
        best = c;
      }
    }
  EXPECT_FALSE(best.q.empty()) << "no collision-free IK combination";
  return best;
}

struct Workcell {
  std::shared_ptr<const ClosedChainSystem> system = makeSystem();
  CompositeConfig start = bestConfig(*system, startObject());
};

const Workcell& workcell() {
  static const Workcell w;
  return w;
}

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

namespace {
/// The goal: the object moved 10 cm back and 10 cm up, tracked from the start with
/// differential IK, so it is certainly in the start's component.
CompositeConfig trackedGoal() {
  const auto& w = workcell();
  const Pose target = test::translation(-0.10, 0.0, 0.10) * startObject();
  const ikswitch::ClosedChainTracker tracker(w.system);
  ikswitch::TrackerWorkspace tws(*w.system);
  const auto tr = tracker.track(tws, w.start, target, false);
  EXPECT_EQ(tr.status, ikswitch::TrackStatus::Reached) << tr.reason;
  return tr.waypoints.empty() ? w.start : tr.waypoints.back();
}

void expectValidPath(const ikswitch::ProjectedPlanResult& res, const CompositeConfig& goal, double resolution) {
  const auto& w = workcell();
  const ClosedChainSystem& sys = *w.system;
  ASSERT_TRUE(res.success) << res.status;
  EXPECT_EQ(res.status, "solved");
  EXPECT_EQ(res.rejected_interpolated, 0u);
  ASSERT_GE(res.path.size(), 2u);
  EXPECT_LT((sys.flatten(res.path.front().q) - sys.flatten(w.start.q)).cwiseAbs().maxCoeff(), 1e-3);
  EXPECT_LT((sys.flatten(res.path.back().q) - sys.flatten(goal.q)).cwiseAbs().maxCoeff(), 1e-3);
  ikswitch::CollisionWorkspace ws(sys.world());
  for (std::size_t k = 0; k < res.path.size(); ++k) {
    const auto& s = res.path[k];
    const auto r = sys.graspResidual(s);
    ASSERT_LE(r.position, 1e-4) << "state " << k;
    ASSERT_LE(r.rotation, 1e-3) << "state " << k;
    for (int i = 0; i < 2; ++i) ASSERT_TRUE(sys.arm(i).withinLimits(s.q[i])) << "state " << k;
    ASSERT_FALSE(sys.world().inCollision(ws, s.q, &s.object)) << "state " << k;
    if (k > 0) {
      const double step = (sys.flatten(s.q) - sys.flatten(res.path[k - 1].q)).cwiseAbs().maxCoeff();
      ASSERT_LE(step, resolution + 1e-6) << "state " << k;
    }
  }
}

void report(const char* what, const ikswitch::ProjectedPlanResult& res) {
  std::cout << "[planProjected " << what << "] " << res.status << " in " << res.time << " s: " << res.raw_states
            << " raw states, " << res.path.size() << " returned, " << res.iterations_or_states << " tree states\n";
}
}  // namespace

// OMPL's ProjectedStateSpace as shipped. Its interpolation walks the manifold all the
// way to each random sample (most walks fail), and with OMPL's default range (20% of
// the 12-D joint box, ~4.2 rad) extensions almost never pass: this query times out.
// A 0.3 rad range solves it in about a second (Release). The sanitizer build runs
// the same search about 17 times slower (same seed, same states), so it gets a
// budget to match: with 20 s it timed out before its first extension.
TEST(ConstraintPlanProjected, StockOmplConnectsTwoConfigurationsOfOneComponent) {
  const CompositeConfig goal = trackedGoal();
  ikswitch::ProjectedPlanOptions opt;
#if defined(__SANITIZE_ADDRESS__)
  opt.timeout = 120;
#else
  opt.timeout = 20;
#endif
  opt.range = 0.3;
  const auto res = ikswitch::planProjected(workcell().system, workcell().start, goal, opt);
  report("stock, range 0.3", res);
  expectValidPath(res, goal, opt.validity_resolution);
}

TEST(ConstraintPlanProjected, PartialExtensionConnectsTwoConfigurationsOfOneComponent) {
  const CompositeConfig goal = trackedGoal();
  ikswitch::ProjectedPlanOptions opt;
  opt.timeout = 20;
  opt.partial_extension = true;  // OMPL's default range
  const auto res = ikswitch::planProjected(workcell().system, workcell().start, goal, opt);
  report("partial extension", res);
  expectValidPath(res, goal, opt.validity_resolution);
}

TEST(ConstraintPlanProjected, OneSeedGivesOnePath) {
  const CompositeConfig goal = trackedGoal();
  ikswitch::ProjectedPlanOptions opt;
  opt.partial_extension = true;
  opt.seed = 7;
  const auto a = ikswitch::planProjected(workcell().system, workcell().start, goal, opt);
  const auto b = ikswitch::planProjected(workcell().system, workcell().start, goal, opt);
  ASSERT_TRUE(a.success && b.success) << a.status << " / " << b.status;
  ASSERT_EQ(a.path.size(), b.path.size());
  for (std::size_t k = 0; k < a.path.size(); ++k)
    for (int i = 0; i < 2; ++i) ASSERT_EQ(a.path[k].q[i], b.path[k].q[i]) << "state " << k;
}

TEST(ConstraintPlanProjected, StopsWhenAsked) {
  const auto& w = workcell();
  const CompositeConfig goal = trackedGoal();
  const auto t0 = std::chrono::steady_clock::now();
  const auto res = ikswitch::planProjected(w.system, w.start, goal, {}, [] { return true; });
  EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0);
  EXPECT_FALSE(res.success);
  EXPECT_EQ(res.status, "stopped");
  EXPECT_TRUE(res.path.empty());
}

TEST(ConstraintPlanProjected, RejectsInvalidQueries) {
  const auto& w = workcell();
  // The right arm off its grasp.
  CompositeConfig bad = w.start;
  bad.q[1][0] += 0.2;
  EXPECT_THROW(ikswitch::planProjected(w.system, bad, w.start), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::planProjected(w.system, w.start, bad), ikswitch::InvalidInput);
  // The object pose not the one the arms hold.
  CompositeConfig moved = w.start;
  moved.object = test::translation(0.01, 0, 0) * moved.object;
  EXPECT_THROW(ikswitch::planProjected(w.system, moved, w.start), ikswitch::InvalidInput);
  // Wrong shape, null system, bad options.
  CompositeConfig one_arm = w.start;
  one_arm.q.pop_back();
  EXPECT_THROW(ikswitch::planProjected(w.system, one_arm, w.start), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::planProjected(nullptr, w.start, w.start), ikswitch::InvalidInput);
  ikswitch::ProjectedPlanOptions opt;
  opt.lambda = 1.0;
  EXPECT_THROW(ikswitch::planProjected(w.system, w.start, w.start, opt), ikswitch::InvalidInput);
  // A start holding the object inside the table.
  Pose low = startObject();
  low.translation().z() = 0.005;
  const auto l = w.system->arm(0).ik(w.system->tcpTarget(0, low));
  const auto r = w.system->arm(1).ik(w.system->tcpTarget(1, low));
  ASSERT_FALSE(l.empty() || r.empty());
  const CompositeConfig in_table{{l.front(), r.front()}, low};
  try {
    ikswitch::planProjected(w.system, in_table, w.start);
    ADD_FAILURE() << "a start in collision was accepted";
  } catch (const ikswitch::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("collision"), std::string::npos) << e.what();
  }
  try {
    ikswitch::planProjected(w.system, bad, w.start);
    ADD_FAILURE() << "a start off the grasps was accepted";
  } catch (const ikswitch::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("start"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("grasp"), std::string::npos) << e.what();
  }
}
