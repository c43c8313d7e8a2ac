// followLeader on the L-shape held by the two VS060s: the followers hold the
// object where the leader's hand holds it, at every sample, and their velocities,
// accelerations and the object's velocity agree with finite differences of the
// positions (computed here, not by the library).
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/model/chain_motion.hpp>

#include <cmath>
#include <iostream>

#include "../robot_models.hpp"
#include "../test_common.hpp"

using ikswitch::Pose;

namespace {

Pose rz(double a) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

struct Chain {
  std::shared_ptr<ikswitch::ClosedChainSystem> system;
  Eigen::VectorXd qL0, qF0;
  Chain() {
    std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
    std::vector<Pose> grasps{test::translation(-0.16, 0.06, 0) * rz(M_PI / 2), test::translation(0.12, 0, 0)};
    system = std::make_shared<ikswitch::ClosedChainSystem>(
        arms, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")), grasps,
        std::vector<std::pair<ikswitch::RigidBody, Pose>>{});
    Pose T = Pose::Identity();
    T.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    T.translation() << 0.37, 0.005, 0.159;
    qL0 = best(system->arm(0), system->tcpTarget(0, T));
    qF0 = best(system->arm(1), system->tcpTarget(1, T));
  }
  static Eigen::VectorXd best(const ikswitch::Arm& a, const Pose& T) {
    auto sols = a.ik(T);
    EXPECT_FALSE(sols.empty());
    Eigen::VectorXd b = sols.front();
    for (const auto& s : sols)
      if (a.ikScore(s) > a.ikScore(b)) b = s;
    return b;
  }
};

// The leader's motion q_L(t) = q_L0 + A sin(w t) (all joints), sampled at t_j.
void leaderMotion(const Eigen::VectorXd& q0, const std::vector<double>& t, Eigen::MatrixXd& q, Eigen::MatrixXd& qd,
                  Eigen::MatrixXd& qdd) {
  const Eigen::VectorXd A = (Eigen::VectorXd(6) << 0.05, -0.04, 0.03, 0.06, -0.05, 0.08).finished();
  const double w = 2.0;
  const Eigen::Index k = static_cast<Eigen::Index>(t.size());
  q.resize(k, 6);
  qd.resize(k, 6);
  qdd.resize(k, 6);
  for (Eigen::Index j = 0; j < k; ++j) {
    q.row(j) = (q0 + A * std::sin(w * t[j])).transpose();
    qd.row(j) = (A * w * std::cos(w * t[j])).transpose();
    qdd.row(j) = (-A * w * w * std::sin(w * t[j])).transpose();
  }
}

}  // namespace

TEST(ChainMotion, FollowersHoldTheObjectWithConsistentDerivatives) {
  const Chain C;
  const auto& sys = *C.system;
  const double h = 1e-5;
  std::vector<double> t;
  for (int j = 0; j < 40; ++j) {
    const double tj = 0.05 * j;
    t.insert(t.end(), {tj - h, tj, tj + h});
  }
  Eigen::MatrixXd qL, qdL, qddL;
  leaderMotion(C.qL0, t, qL, qdL, qddL);
  Eigen::MatrixXd guess(static_cast<Eigen::Index>(t.size()), 6);
  for (Eigen::Index j = 0; j < guess.rows(); ++j) guess.row(j) = C.qF0.transpose();
  const auto m = ikswitch::followLeader(sys, 0, {qL, guess}, qdL, qddL);
  EXPECT_LT(m.residual, 1e-10);
  ASSERT_EQ(m.object.size(), t.size());
  double worst_v = 0, worst_a = 0, worst_obj = 0;
  for (size_t j = 0; j < t.size(); ++j) {
    // Both hands hold the object where the leader's hand puts it.
    const Pose TL = sys.arm(0).fk(qL.row(j).transpose()), TF = sys.arm(1).fk(m.q[1].row(j).transpose());
    EXPECT_LT((TL.matrix() - (m.object[j] * sys.grasp(0)).matrix()).cwiseAbs().maxCoeff(), 1e-12);
    EXPECT_LT((TF.matrix() - (m.object[j] * sys.grasp(1)).matrix()).cwiseAbs().maxCoeff(), 1e-10);
    EXPECT_TRUE(m.q[0].row(j) == qL.row(j));
  }
  for (size_t j = 1; j + 1 < t.size(); j += 3) {  // the centre of each triple
    const Eigen::VectorXd v_fd = (m.q[1].row(j + 1) - m.q[1].row(j - 1)).transpose() / (2 * h);
    const Eigen::VectorXd a_fd = (m.qd[1].row(j + 1) - m.qd[1].row(j - 1)).transpose() / (2 * h);
    worst_v = std::max(worst_v, (v_fd - m.qd[1].row(j).transpose()).cwiseAbs().maxCoeff());
    worst_a = std::max(worst_a, (a_fd - m.qdd[1].row(j).transpose()).cwiseAbs().maxCoeff());
    const Eigen::Vector3d dp = (m.object[j + 1].translation() - m.object[j - 1].translation()) / (2 * h);
    const Eigen::Vector3d w = ikswitch::logSO3(m.object[j + 1].linear() * m.object[j - 1].linear().transpose()) / (2 * h);
    worst_obj = std::max({worst_obj, (dp - m.object_velocity.row(j).head<3>().transpose()).cwiseAbs().maxCoeff(),
                          (w - m.object_velocity.row(j).tail<3>().transpose()).cwiseAbs().maxCoeff()});
  }
  EXPECT_LT(worst_v, 1e-5);
  EXPECT_LT(worst_a, 1e-3);
  EXPECT_LT(worst_obj, 1e-5);
  // The follower moves: this is not a trivial chain.
  EXPECT_GT((m.q[1].row(3) - m.q[1].row(0)).cwiseAbs().maxCoeff(), 0.005);
}

// A Panda (7 joints) follows a VS060. The follower's guesses lie on the chain and
// drift along the Panda's self-motion (as a planner's path of a redundant arm does:
// here the chain's own solution moved along the null space of its Jacobian, from an
// SVD pseudo-inverse computed here); given the guesses' velocity (finite
// differences), the returned velocities agree with finite differences of the
// returned positions, which follow the guesses in the null space.
TEST(ChainMotion, ARedundantFollowerKeepsThePathsSelfMotion) {
  if (!robots::available()) GTEST_SKIP() << "the PyPI robot descriptions were not found";
  const ikswitch::Arm leader = test::vs060(test::translation(0, -0.6, 0));
  const ikswitch::Arm follower = robots::panda(test::translation(0.1, 0.45, 0) * rz(-M_PI / 2));
  const Eigen::VectorXd qF0 = (Eigen::VectorXd(7) << 0.1, 0.3, -0.1, -1.9, 0.1, 2.1, 0.7).finished();
  const Eigen::VectorXd qL0 = (Eigen::VectorXd(6) << 0.2, 0.4, 1.4, 0.1, 0.9, 0.3).finished();
  // The grasps make both hands hold the object at these configurations.
  const Pose object = follower.fk(qF0);
  const std::vector<Pose> grasps{object.inverse() * leader.fk(qL0), Pose::Identity()};
  const ikswitch::ClosedChainSystem sys({leader, follower}, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")),
                                        grasps, {});
  const double h = 1e-5;
  std::vector<double> t;
  for (int j = 0; j < 10; ++j) {
    const double tj = 0.1 * j;
    t.insert(t.end(), {tj - h, tj, tj + h});
  }
  Eigen::MatrixXd qL, qdL, qddL;
  leaderMotion(qL0, t, qL, qdL, qddL);
  const Eigen::Index k = static_cast<Eigen::Index>(t.size());
  const Eigen::MatrixXd still = qF0.transpose().replicate(k, 1);
  const auto on_chain = ikswitch::followLeader(sys, 0, {qL, still}, qdL, qddL);
  const Eigen::VectorXd drift = (Eigen::VectorXd(7) << 0.05, 0.05, 0.1, 0.05, 0.05, 0.05, 0.05).finished();  // rad/s
  Eigen::MatrixXd guess(k, 7), guess_d = Eigen::MatrixXd::Zero(k, 7);
  for (Eigen::Index j = 0; j < k; ++j) {
    const Eigen::VectorXd q = on_chain.q[1].row(j).transpose();
    const Eigen::MatrixXd J = follower.jacobian(q);
    const Eigen::MatrixXd N = Eigen::MatrixXd::Identity(7, 7) - J.completeOrthogonalDecomposition().pseudoInverse() * J;
    guess.row(j) = (q + N * drift * t[j]).transpose();
  }
  for (Eigen::Index j = 1; j + 1 < k; j += 3) guess_d.row(j) = (guess.row(j + 1) - guess.row(j - 1)) / (2 * h);
  const std::vector<Eigen::MatrixXd> path_d{qdL, guess_d}, path_dd{qddL, Eigen::MatrixXd::Zero(k, 7)};
  const auto m = ikswitch::followLeader(sys, 0, {qL, guess}, qdL, qddL, &path_d, &path_dd);
  const auto plain = ikswitch::followLeader(sys, 0, {qL, guess}, qdL, qddL);
  EXPECT_LT(m.residual, 1e-10);
  double worst = 0, worst_plain = 0;
  for (Eigen::Index j = 1; j + 1 < k; j += 3) {
    const Eigen::VectorXd v_fd = (m.q[1].row(j + 1) - m.q[1].row(j - 1)).transpose() / (2 * h);
    worst = std::max(worst, (v_fd - m.qd[1].row(j).transpose()).cwiseAbs().maxCoeff());
    worst_plain = std::max(worst_plain, (v_fd - plain.qd[1].row(j).transpose()).cwiseAbs().maxCoeff());
    // Both hold the object where the leader's hand puts it.
    EXPECT_LT((sys.arm(1).fk(m.q[1].row(j).transpose()).matrix() - (m.object[j] * sys.grasp(1)).matrix())
                  .cwiseAbs().maxCoeff(), 1e-10);
  }
  std::cout << "self-motion kept: velocity error " << worst << " rad/s (minimum-norm velocities: " << worst_plain
            << ")\n";
  EXPECT_LT(worst, 1e-5);
  // Without the path's self-motion the velocities are the minimum-norm ones, which
  // disagree with the positions by a good part of the drift.
  EXPECT_GT(worst_plain, 0.01);
}

TEST(ChainMotion, BadInputThrows) {
  const Chain C;
  Eigen::MatrixXd q = C.qL0.transpose(), z = Eigen::MatrixXd::Zero(1, 6);
  EXPECT_THROW(ikswitch::followLeader(*C.system, 2, {q, q}, z, z), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::followLeader(*C.system, 0, {q}, z, z), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::followLeader(*C.system, 0, {q, Eigen::MatrixXd::Zero(2, 6)}, z, z), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::followLeader(*C.system, 0, {q, q}, Eigen::MatrixXd::Zero(1, 5), z), ikswitch::InvalidInput);
  Eigen::MatrixXd bad = z;
  bad(0, 2) = std::nan("");
  EXPECT_THROW(ikswitch::followLeader(*C.system, 0, {q, q}, bad, z), ikswitch::InvalidInput);
}
