// followLeader on the L-shape held by the two VS060s: the followers hold the
// object where the leader's hand holds it, at every sample, and their velocities,
// accelerations and the object's velocity agree with finite differences of the
// positions (computed here, not by the library).
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/model/chain_motion.hpp>

#include <cmath>
#include <iostream>
#include <tuple>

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

// A Panda (7 joints) follows a VS060 holding the L-shape (the grasps make both hands
// hold it at qF0 and qL0), on a time grid of triples t - h, t, t + h (central
// differences at the middle ones), with the leader's motion and the follower's
// solution on the chain from qF0.
struct PandaFollowsVs060 {
  const double h = 1e-5;
  const ikswitch::Arm leader = test::vs060(test::translation(0, -0.6, 0));
  const ikswitch::Arm follower = robots::panda(test::translation(0.1, 0.45, 0) * rz(-M_PI / 2));
  const Eigen::VectorXd qF0 = (Eigen::VectorXd(7) << 0.1, 0.3, -0.1, -1.9, 0.1, 2.1, 0.7).finished();
  const Eigen::VectorXd qL0 = (Eigen::VectorXd(6) << 0.2, 0.4, 1.4, 0.1, 0.9, 0.3).finished();
  const ikswitch::ClosedChainSystem sys{{leader, follower},
                                        ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")),
                                        {follower.fk(qF0).inverse() * leader.fk(qL0), Pose::Identity()},
                                        {}};
  std::vector<double> t;
  Eigen::MatrixXd qL, qdL, qddL;
  Eigen::Index k = 0;

  PandaFollowsVs060() {
    for (int j = 0; j < 10; ++j) {
      const double tj = 0.1 * j;
      t.insert(t.end(), {tj - h, tj, tj + h});
    }
    leaderMotion(qL0, t, qL, qdL, qddL);
    k = static_cast<Eigen::Index>(t.size());
  }

  // The follower's solution on the chain moved along the null space of its Jacobian
  // (an SVD pseudo-inverse) at `drift` (rad/s), plus `stray` * sin(4 t) off the chain.
  Eigen::MatrixXd guesses(const Eigen::VectorXd& drift, const Eigen::VectorXd& stray) const {
    const auto on_chain = ikswitch::followLeader(sys, 0, {qL, qF0.transpose().replicate(k, 1)}, qdL, qddL);
    Eigen::MatrixXd guess(k, 7);
    for (Eigen::Index j = 0; j < k; ++j) {
      const Eigen::VectorXd q = on_chain.q[1].row(j).transpose();
      const Eigen::MatrixXd J = follower.jacobian(q);
      const Eigen::MatrixXd N =
          Eigen::MatrixXd::Identity(7, 7) - J.completeOrthogonalDecomposition().pseudoInverse() * J;
      guess.row(j) = (q + N * drift * t[j] + stray * std::sin(4 * t[j])).transpose();
    }
    return guess;
  }
};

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
  const PandaFollowsVs060 c;
  const auto& [h, sys, k, qL, qdL, qddL] = std::tie(c.h, c.sys, c.k, c.qL, c.qdL, c.qddL);
  const Eigen::VectorXd drift = (Eigen::VectorXd(7) << 0.05, 0.05, 0.1, 0.05, 0.05, 0.05, 0.05).finished();  // rad/s
  const Eigen::MatrixXd guess = c.guesses(drift, Eigen::VectorXd::Zero(7));
  Eigen::MatrixXd guess_d = Eigen::MatrixXd::Zero(k, 7);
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

// A Panda follower whose guesses (the timing's spline between the tracker's
// waypoints) stray from the chain by a few mrad while they drift in the null space:
// the positions are the guesses corrected by Newton, and their velocities and
// accelerations must be those of the positions (central differences of the
// positions, computed here), the correction's own motion included.
TEST(ChainMotion, ARedundantFollowerOffTheChainMovesAsItsPositions) {
  if (!robots::available()) GTEST_SKIP() << "the PyPI robot descriptions were not found";
  const PandaFollowsVs060 c;
  const auto& [h, sys, k, qL, qdL, qddL] = std::tie(c.h, c.sys, c.k, c.qL, c.qdL, c.qddL);
  const Eigen::VectorXd drift = (Eigen::VectorXd(7) << 0.05, 0.05, 0.1, 0.05, 0.05, 0.05, 0.05).finished();  // rad/s
  const Eigen::VectorXd stray = (Eigen::VectorXd(7) << 3e-3, -2e-3, 3e-3, 2e-3, -3e-3, 2e-3, 3e-3).finished();  // rad
  const Eigen::MatrixXd guess = c.guesses(drift, stray);
  Eigen::MatrixXd guess_d = Eigen::MatrixXd::Zero(k, 7), guess_dd = Eigen::MatrixXd::Zero(k, 7);
  for (Eigen::Index j = 1; j + 1 < k; j += 3) {
    guess_d.row(j) = (guess.row(j + 1) - guess.row(j - 1)) / (2 * h);
    guess_dd.row(j) = (guess.row(j + 1) - 2 * guess.row(j) + guess.row(j - 1)) / (h * h);
  }
  const std::vector<Eigen::MatrixXd> path_d{qdL, guess_d}, path_dd{qddL, guess_dd};
  const auto m = ikswitch::followLeader(sys, 0, {qL, guess}, qdL, qddL, &path_d, &path_dd);
  EXPECT_LT(m.residual, 1e-10);
  double worst_v = 0, worst_a = 0, correction = 0;
  for (Eigen::Index j = 1; j + 1 < k; j += 3) {
    const Eigen::VectorXd v_fd = (m.q[1].row(j + 1) - m.q[1].row(j - 1)).transpose() / (2 * h);
    const Eigen::VectorXd a_fd = (m.q[1].row(j + 1) - 2 * m.q[1].row(j) + m.q[1].row(j - 1)).transpose() / (h * h);
    worst_v = std::max(worst_v, (v_fd - m.qd[1].row(j).transpose()).cwiseAbs().maxCoeff());
    worst_a = std::max(worst_a, (a_fd - m.qdd[1].row(j).transpose()).cwiseAbs().maxCoeff());
    correction = std::max(correction, (m.q[1].row(j) - guess.row(j)).cwiseAbs().maxCoeff());
    EXPECT_LT((sys.arm(1).fk(m.q[1].row(j).transpose()).matrix() - (m.object[j] * sys.grasp(1)).matrix())
                  .cwiseAbs().maxCoeff(), 1e-10);
  }
  std::cout << "off the chain: Newton correction up to " << correction << " rad, velocity error " << worst_v
            << " rad/s, acceleration error " << worst_a << " rad/s^2\n";
  EXPECT_GT(correction, 1e-3);  // the guesses do stray
  EXPECT_LT(worst_v, 1e-5);
  EXPECT_LT(worst_a, 1e-2);
}

// A Panda follower whose planner's path holds its last joint at its upper limit
// (the tracking's clamp) while the other joints move; the object is where the hand
// would be with that joint 2e-4 rad past the limit (the small grasp error between a
// tracker's waypoints), and the guesses keep the joint 1e-4 rad inside (the timing's
// margin). The minimum-norm Newton correction took the joint past the limit; the
// follower must hold the object with every joint inside its limits, and its
// velocities must still agree with finite differences of its positions.
TEST(ChainMotion, ARedundantFollowerAtAJointLimitStaysInside) {
  if (!robots::available()) GTEST_SKIP() << "the PyPI robot descriptions were not found";
  const ikswitch::Arm leader = test::vs060(test::translation(0, -0.6, 0));
  const ikswitch::Arm follower = robots::panda(test::translation(0.1, 0.45, 0) * rz(-M_PI / 2));
  const double hi = follower.upper()[6];
  Eigen::VectorXd qF0 = (Eigen::VectorXd(7) << 0.1, 0.3, -0.1, -1.9, 0.1, 2.1, hi).finished();
  const Eigen::VectorXd qL0 = (Eigen::VectorXd(6) << 0.2, 0.4, 1.4, 0.1, 0.9, 0.3).finished();
  const Eigen::VectorXd dF = (Eigen::VectorXd(7) << 0.02, -0.02, 0.03, 0.02, -0.02, 0.02, 0.0).finished();  // rad/s
  const std::vector<Pose> grasps{follower.fk(qF0).inverse() * leader.fk(qL0), Pose::Identity()};
  const ikswitch::ClosedChainSystem sys({leader, follower}, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")),
                                        grasps, {});
  const double h = 1e-5, d = 1e-4;
  std::vector<double> t;
  for (int j = 0; j < 10; ++j) t.insert(t.end(), {0.05 * j - h, 0.05 * j, 0.05 * j + h});
  const Eigen::Index k = static_cast<Eigen::Index>(t.size());
  // the leader's joints by IK of the object (nearest to the last), its derivatives
  // by central differences over d
  Eigen::VectorXd last = qL0;
  auto leaderAt = [&](double tj) {
    Eigen::VectorXd q = qF0 + dF * tj;
    q[6] = hi + 2e-4;
    const auto sols = leader.ik(follower.fk(q) * grasps[1].inverse() * grasps[0]);
    EXPECT_FALSE(sols.empty());
    Eigen::VectorXd best = sols.front();
    for (const auto& s : sols)
      if ((s - last).norm() < (best - last).norm()) best = s;
    return best;
  };
  Eigen::MatrixXd qL(k, 6), qdL(k, 6), qddL(k, 6), guess(k, 7), guess_d(k, 7);
  for (Eigen::Index j = 0; j < k; ++j) {
    const Eigen::VectorXd q0 = leaderAt(t[j]);
    last = q0;
    const Eigen::VectorXd qp = leaderAt(t[j] + d), qm = leaderAt(t[j] - d);
    qL.row(j) = q0.transpose();
    qdL.row(j) = ((qp - qm) / (2 * d)).transpose();
    qddL.row(j) = ((qp - 2 * q0 + qm) / (d * d)).transpose();
    Eigen::VectorXd g = qF0 + dF * t[j];
    g[6] = hi - 1e-4;
    guess.row(j) = g.transpose();
    guess_d.row(j) = dF.transpose();
  }
  for (Eigen::Index j = 1; j < k; ++j)  // one IK branch throughout
    ASSERT_LT((qL.row(j) - qL.row(j - 1)).cwiseAbs().maxCoeff(), 0.2);
  const std::vector<Eigen::MatrixXd> path_d{qdL, guess_d}, path_dd{qddL, Eigen::MatrixXd::Zero(k, 7)};
  const auto m = ikswitch::followLeader(sys, 0, {qL, guess}, qdL, qddL, &path_d, &path_dd);
  EXPECT_LT(m.residual, 1e-10);
  double beyond = -1e9, worst = 0;
  for (Eigen::Index j = 0; j < k; ++j) {
    const Eigen::VectorXd q = m.q[1].row(j).transpose();
    beyond = std::max({beyond, (q - follower.upper()).maxCoeff(), (follower.lower() - q).maxCoeff()});
    EXPECT_LT((sys.arm(1).fk(q).matrix() - (m.object[j] * sys.grasp(1)).matrix()).cwiseAbs().maxCoeff(), 1e-10);
  }
  for (Eigen::Index j = 1; j + 1 < k; j += 3) {
    const Eigen::VectorXd v_fd = (m.q[1].row(j + 1) - m.q[1].row(j - 1)).transpose() / (2 * h);
    worst = std::max(worst, (v_fd - m.qd[1].row(j).transpose()).cwiseAbs().maxCoeff());
  }
  std::cout << "at a joint limit: nearest the limits " << -beyond << " rad inside, velocity error " << worst << "\n";
  EXPECT_LE(beyond, 0.0);
  EXPECT_LT(worst, 1e-5);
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
