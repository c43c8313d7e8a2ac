#include "ikswitch/model/chain_motion.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <string>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

constexpr int kNewtonIterations = 6;
constexpr double kNewtonTolerance = 1e-12;  // m and rad of the hand's pose error
constexpr double kDifferenceStep = 1e-6;    // rad along qd, for dJ qd
constexpr double kDamping = 1e-9;

using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// x = J^T (J J^T + lambda^2 I)^-1 b: the damped least-squares solution.
Eigen::VectorXd solve(const Jacobian& J, const Vector6d& b) {
  Eigen::Matrix<double, 6, 6> A = J * J.transpose();
  A.diagonal().array() += kDamping * kDamping;
  return J.transpose() * A.ldlt().solve(b);
}

// (I - J^+ J) x: the part of x that moves no hand (zero for an arm of 6 joints
// away from singularities).
Eigen::VectorXd nullSpaceMotion(const Jacobian& J, const Eigen::VectorXd& x) {
  if (J.cols() <= 6) return Eigen::VectorXd::Zero(x.size());
  return x - solve(J, J * x);
}

// dJ/dt qd, for the arm at q moving with qd.
Vector6d jacobianRate(const Arm& arm, const Eigen::VectorXd& q, const Eigen::VectorXd& qd) {
  const double speed = qd.norm();
  if (speed == 0.0) return Vector6d::Zero();
  const double eps = kDifferenceStep / speed;
  return (arm.jacobian(q + eps * qd) - arm.jacobian(q - eps * qd)) * qd / (2 * eps);
}

// Throws InvalidInput unless the samples are finite and shaped as followLeader's
// documentation says.
void checkSamples(const ClosedChainSystem& sys, int leader, const std::vector<Eigen::MatrixXd>& q,
                  const Eigen::MatrixXd& qd_leader, const Eigen::MatrixXd& qdd_leader,
                  const std::vector<Eigen::MatrixXd>* qd_path, const std::vector<Eigen::MatrixXd>* qdd_path) {
  const int n = sys.numArms();
  if (leader < 0 || leader >= n) throw InvalidInput("followLeader: no arm " + std::to_string(leader));
  if (static_cast<int>(q.size()) != n) throw InvalidInput("followLeader: expected joint samples of every arm");
  const Eigen::Index k = q[leader].rows();
  for (int i = 0; i < n; ++i)
    if (q[i].rows() != k || q[i].cols() != sys.arm(i).dof())
      throw InvalidInput("followLeader: the joint samples of arm '" + sys.armNames()[i] + "' must be (" +
                         std::to_string(k) + ", " + std::to_string(sys.arm(i).dof()) + ")");
  const int nl = sys.arm(leader).dof();
  if (qd_leader.rows() != k || qd_leader.cols() != nl || qdd_leader.rows() != k || qdd_leader.cols() != nl)
    throw InvalidInput("followLeader: the leader's velocities and accelerations must be (k, n) like its positions");
  if (!qd_leader.allFinite() || !qdd_leader.allFinite())
    throw InvalidInput("followLeader: the leader's velocities and accelerations must be finite");
  for (const auto& m : q)
    if (!m.allFinite()) throw InvalidInput("followLeader: the joint samples must be finite");
  for (const auto* ref : {qd_path, qdd_path}) {
    if (!ref) continue;
    if (static_cast<int>(ref->size()) != n) throw InvalidInput("followLeader: the path's derivatives need every arm");
    for (int i = 0; i < n; ++i)
      if ((*ref)[i].rows() != k || (*ref)[i].cols() != sys.arm(i).dof() || !(*ref)[i].allFinite())
        throw InvalidInput("followLeader: the path's derivatives of arm '" + sys.armNames()[i] +
                           "' must be finite and shaped as its positions");
  }
}

// The leader's hand at one sample: its pose, twist V and twist rate A (world,
// linear parts of the hand's origin).
struct LeaderHand {
  Pose T;
  Vector6d V, A;
};

LeaderHand leaderHand(const Arm& L, const Eigen::VectorXd& qL, const Eigen::VectorXd& qdL,
                      const Eigen::VectorXd& qddL) {
  LeaderHand h;
  h.T = L.fk(qL);
  const Jacobian JL = L.jacobian(qL);
  h.V = JL * qdL;
  h.A = JL * qddL + jacobianRate(L, qL, qdL);
  return h;
}

// Follower f at sample j, holding the object at T_obj carried by the leader's hand:
// its joints by Newton from the guess in out.q, its velocities and accelerations
// those of a hand rigidly attached to the leader's (plus, for a redundant follower,
// the path's self-motion); the residual of its hand into out.residual.
void followSample(const ClosedChainSystem& sys, int f, Eigen::Index j, const LeaderHand& h, const Pose& T_obj,
                  const std::vector<Eigen::MatrixXd>* qd_path, const std::vector<Eigen::MatrixXd>* qdd_path,
                  ChainMotion& out) {
  const Arm& F = sys.arm(f);
  const Pose target = T_obj * sys.grasp(f);
  Eigen::VectorXd qf = out.q[f].row(j).transpose();
  Pose Tf = F.fk(qf);
  Vector6d e = poseError(Tf, target);
  for (int it = 0; it < kNewtonIterations && e.cwiseAbs().maxCoeff() >= kNewtonTolerance; ++it) {
    qf += solve(F.jacobian(qf), e);
    Tf = F.fk(qf);
    e = poseError(Tf, target);
  }
  out.residual = std::max(out.residual, e.cwiseAbs().maxCoeff());
  const Jacobian Jf = F.jacobian(qf);
  const Eigen::Vector3d w = h.V.tail<3>(), dw = h.A.tail<3>();
  const Eigen::Vector3d r = Tf.translation() - h.T.translation();
  Vector6d vf, af;
  vf << h.V.head<3>() + w.cross(r), w;
  // A redundant follower's self-motion: the path's, projected on J_f's null space
  // (the positions follow the path's guesses there; without it qd and qdd would
  // be the minimum-norm ones and disagree with the positions).
  Eigen::VectorXd qdf = solve(Jf, vf);
  if (qd_path) qdf += nullSpaceMotion(Jf, (*qd_path)[f].row(j).transpose());
  af << h.A.head<3>() + dw.cross(r) + w.cross(w.cross(r)), dw;
  Eigen::VectorXd qddf = solve(Jf, af - jacobianRate(F, qf, qdf));
  if (qdd_path) qddf += nullSpaceMotion(Jf, (*qdd_path)[f].row(j).transpose());
  out.q[f].row(j) = qf.transpose();
  out.qd[f].row(j) = qdf.transpose();
  out.qdd[f].row(j) = qddf.transpose();
}

}  // namespace

ChainMotion followLeader(const ClosedChainSystem& sys, int leader, const std::vector<Eigen::MatrixXd>& q,
                         const Eigen::MatrixXd& qd_leader, const Eigen::MatrixXd& qdd_leader,
                         const std::vector<Eigen::MatrixXd>* qd_path, const std::vector<Eigen::MatrixXd>* qdd_path) {
  checkSamples(sys, leader, q, qd_leader, qdd_leader, qd_path, qdd_path);
  const int n = sys.numArms();
  const Eigen::Index k = q[leader].rows();
  ChainMotion out;
  out.q = q;
  out.qd.resize(n);
  out.qdd.resize(n);
  for (int i = 0; i < n; ++i) {
    out.qd[i] = Eigen::MatrixXd::Zero(k, sys.arm(i).dof());
    out.qdd[i] = Eigen::MatrixXd::Zero(k, sys.arm(i).dof());
  }
  out.qd[leader] = qd_leader;
  out.qdd[leader] = qdd_leader;
  out.object.resize(k);
  out.object_velocity.resize(k, 6);
  const Pose GLinv = sys.grasp(leader).inverse();
  for (Eigen::Index j = 0; j < k; ++j) {
    const LeaderHand h = leaderHand(sys.arm(leader), q[leader].row(j).transpose(), qd_leader.row(j).transpose(),
                                    qdd_leader.row(j).transpose());
    const Pose T_obj = h.T * GLinv;
    out.object[j] = T_obj;
    const Eigen::Vector3d w = h.V.tail<3>();
    out.object_velocity.row(j).head<3>() = (h.V.head<3>() + w.cross(T_obj.translation() - h.T.translation())).transpose();
    out.object_velocity.row(j).tail<3>() = w.transpose();
    for (int f = 0; f < n; ++f)
      if (f != leader) followSample(sys, f, j, h, T_obj, qd_path, qdd_path, out);
  }
  return out;
}

}  // namespace ikswitch
