#include "ikswitch/model/chain_motion.hpp"

#include <Eigen/Dense>

#include <algorithm>
#include <cmath>
#include <limits>
#include <string>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

constexpr int kNewtonIterations = 6;
constexpr double kNewtonTolerance = 1e-12;  // m and rad of the hand's pose error
constexpr double kDamping = 1e-9;
// Near a singularity of a follower (a UR5's wrist at q5 = 0, which a closed-chain
// path may cross) the exact J^-1 grows like 1 / sigma along the singular direction
// and amplifies the small error of a spline's derivative into hundreds of rad/s
// (on ur5_bar the exact chain crossed the wrist singularity of the follower at
// sigma = 3e-4 and asked 6000 times its velocity limit), and Newton's steps from
// the path's guesses jump toward the wrist's other branch. The hand's errors are
// weighed as a grasp's tolerances are (1e-4 m as 1e-3 rad: angular rows times
// kRotationLength), and a direction of singular value below kSingular is damped by
// lambda_i^2 = kSingularDamping^2 (1 - (sigma_i / kSingular)^2) (Chiaverini's
// selective damping, "Singularity-robust task-priority redundancy resolution for
// real-time kinematic control of robot manipulators", IEEE T-RA 13(3), 1997, his
// 0.04 rad for a wrist's rotation, times kRotationLength), toward the reference
// motion: the path's own there, or no step for Newton. The hand's error this
// leaves is the guess's along the damped direction only (some 1e-4 rad, 1e-5 m).
constexpr double kRotationLength = 0.1;    // m
constexpr double kSingular = 0.004;        // m (weighted singular value)
constexpr double kSingularDamping = 0.004;  // m
constexpr double kSingularStep = 1e-4;     // rad: the finite differences' step there (see followSample)

using Jacobian = Eigen::Matrix<double, 6, Eigen::Dynamic>;

// The damped least-squares inverse of one Jacobian, with W = diag(1, 1, 1, L, L, L)
// (L = kRotationLength) and (W J)(W J)^T = U diag(sigma^2) U^T:
// x = x_ref + (W J)^T U diag(1 / (sigma_i^2 + lambda_i^2)) U^T W (b - J x_ref), the x
// that minimises |W (J x - b)|^2 + sum_i lambda_i^2 |v_i . (x - x_ref)|^2. Away from
// singularities (lambda = kDamping) it is J^+ b + (I - J^+ J) x_ref: the exact
// solution, plus for a redundant arm the reference's motion in J's null space.
class DampedInverse {
 public:
  /// `joint_scale` (optional, per joint, > 0): the square roots of the inverse joint
  /// weights (weighted least norm: a joint of weight w moves 1 / w as much).
  explicit DampedInverse(const Jacobian& J, const Eigen::VectorXd& joint_scale = {})
      : J_(J), Jw_(weigh(J)), scale_(joint_scale) {
    if (scale_.size()) Jw_ = Jw_ * scale_.asDiagonal();
    const Eigen::Matrix<double, 6, 6> A = Jw_ * Jw_.transpose();
    const double e2 = kSingular * kSingular;
    // Every singular value above kSingular (A - e2 I positive definite: an exact test,
    // by Cholesky) leaves nothing damped but kDamping, and x = Jw^T (A + kDamping^2 I)^-1 b
    // by a second Cholesky, some ten times cheaper than the eigendecomposition that the
    // selective damping needs (most samples of a path are far from any singularity).
    if (Eigen::LLT<Eigen::Matrix<double, 6, 6>>(A - e2 * Eigen::Matrix<double, 6, 6>::Identity()).info() ==
        Eigen::Success) {
      llt_.compute(A + kDamping * kDamping * Eigen::Matrix<double, 6, 6>::Identity());
      if (llt_.info() == Eigen::Success) {
        regular_ = true;
        return;
      }
    }
    const Eigen::SelfAdjointEigenSolver<Eigen::Matrix<double, 6, 6>> eig(A);
    U_ = eig.eigenvectors();
    for (int i = 0; i < 6; ++i) {
      const double s2 = std::max(eig.eigenvalues()[i], 0.0);
      double l2 = kDamping * kDamping;
      if (s2 < e2) l2 += kSingularDamping * kSingularDamping * (1 - s2 / e2);
      damped_ = damped_ || s2 < e2;
      weight_[i] = 1.0 / (s2 + l2);
    }
  }
  /// Whether a direction is damped (a singular value below kSingular).
  bool damped() const { return damped_; }
  Eigen::VectorXd solve(const Vector6d& b) const {
    Eigen::VectorXd x = regular_ ? Eigen::VectorXd(Jw_.transpose() * llt_.solve(weigh(b)))
                                 : Eigen::VectorXd(Jw_.transpose() * (U_ * weight_.cwiseProduct(U_.transpose() * weigh(b))));
    if (scale_.size()) x = x.cwiseProduct(scale_);
    return x;
  }
  Eigen::VectorXd solve(const Vector6d& b, const Eigen::VectorXd& x_ref) const { return x_ref + solve(b - J_ * x_ref); }

 private:
  // the angular rows times kRotationLength
  template <class M>
  static M weigh(M m) {
    m.template bottomRows<3>() *= kRotationLength;
    return m;
  }
  const Jacobian& J_;
  Jacobian Jw_;
  Eigen::VectorXd scale_;
  Eigen::LLT<Eigen::Matrix<double, 6, 6>> llt_;  // of A + kDamping^2 I, when regular_
  bool regular_ = false;                          // no singular value below kSingular
  Eigen::Matrix<double, 6, 6> U_;
  Vector6d weight_;
  bool damped_ = false;
};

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
  Jacobian JL;
  L.fkJacobian(qL, h.T, JL);
  h.V = JL * qdL;
  h.A = JL * qddL + L.jacobianRate(qL, qdL);
  return h;
}

// The inputs of followLeader, per sample.
struct ChainSample {
  const std::vector<Eigen::MatrixXd>& q;
  const Eigen::MatrixXd &qd, &qdd;  // the leader's
  const std::vector<Eigen::MatrixXd>*qd_path, *qdd_path;
};

// A redundant follower's joints near their limits, weighted (Chan and Dubey's
// weighted least norm, "A weighted least-norm solution based scheme for avoiding
// joint limits for redundant joint manipulators", IEEE T-RA 11(2), 1995): the
// planner's tracking holds a joint at its limit and moves the others, and the
// minimum-norm correction of the small grasp error between waypoints would take
// that joint past it. Weight 1 + kLimitWeight (1 - d / kLimitZone)^2 at d rad from
// the nearer limit (d < kLimitZone), 1 elsewhere: C1 in q. Empty when no joint is
// weighted (and for an arm of 6 joints, whose solution is unique).
constexpr double kLimitZone = 0.01;   // rad
constexpr double kLimitWeight = 1e4;
Eigen::VectorXd limitScale(const Arm& F, const Eigen::VectorXd& q) {
  if (F.dof() <= 6) return {};
  Eigen::VectorXd scale = Eigen::VectorXd::Ones(F.dof());
  bool any = false;
  for (int j = 0; j < F.dof(); ++j) {
    const double d = std::min(q[j] - F.lower()[j], F.upper()[j] - q[j]);
    if (!(d < kLimitZone)) continue;
    const double x = 1 - d / kLimitZone;
    scale[j] = 1 / std::sqrt(1 + kLimitWeight * x * x);
    any = true;
  }
  return any ? scale : Eigen::VectorXd();
}

// Newton steps from q toward the follower's hand pose `target`: until the error is
// below kNewtonTolerance or, with `all`, every one of kNewtonIterations (a map of
// the guess and the target as smooth as the steps, for finite differences).
Eigen::VectorXd newton(const Arm& F, const Pose& target, Eigen::VectorXd q, bool all, double& residual) {
  Pose T;
  Jacobian J;
  F.fkJacobian(q, T, J);
  Vector6d e = poseError(T, target);
  for (int it = 0; it < kNewtonIterations && (all || e.cwiseAbs().maxCoeff() >= kNewtonTolerance); ++it) {
    q += DampedInverse(J, limitScale(F, q)).solve(e);
    F.fkJacobian(q, T, J);
    e = poseError(T, target);
  }
  residual = e.cwiseAbs().maxCoeff();
  return q;
}

// Follower f at sample j, holding the object at T_obj carried by the leader's hand:
// its joints by Newton from the guess in out.q, its velocities and accelerations
// those of a hand rigidly attached to the leader's (plus, for a redundant follower,
// the path's self-motion); the residual of its hand into out.residual. Near a
// singularity (a damped direction) the Newton steps leave part of the guess's error
// along it, an amount that changes with the distance to the singularity, and near a
// joint limit (weighted joints) they share it out by weights that change. A
// redundant follower's positions are the guess plus the Newton correction, and that
// correction moves in J_f's null space too as J_f turns (the guesses, a spline
// between the tracker's waypoints, stray from the chain by up to 4e-3 rad there):
// J^+ v + N qd_path holds the guess's self-motion, not the positions' (on
// panda_rod the quintic through the knots then asked 1.8 times a follower joint's
// acceleration limit, an error of the positions against the derivatives at the
// knots that stretching the time law shrinks only like 1 / stretch, the knot period
// fixed). In these cases the derivatives are those of the positions themselves:
// central differences of the Newton map (every step taken) along the leader's and
// the guesses' motion (second order Taylor steps of tau = kSingularStep rad of the
// faster joint).
void followSample(const ClosedChainSystem& sys, int leader, int f, Eigen::Index j, const LeaderHand& h,
                  const Pose& T_obj, const ChainSample& in, ChainMotion& out) {
  const Arm& F = sys.arm(f);
  const Pose GLf = sys.grasp(leader).inverse() * sys.grasp(f);
  const Eigen::VectorXd guess = out.q[f].row(j).transpose();
  double residual = 0.0;
  Eigen::VectorXd qf = newton(F, T_obj * sys.grasp(f), guess, false, residual);
  Pose Tf;
  Jacobian Jf;
  F.fkJacobian(qf, Tf, Jf);
  const Eigen::VectorXd scale = limitScale(F, qf);
  const DampedInverse inverse(Jf, scale);
  const Eigen::Vector3d w = h.V.tail<3>(), dw = h.A.tail<3>();
  const Eigen::Vector3d r = Tf.translation() - h.T.translation();
  Vector6d vf, af;
  vf << h.V.head<3>() + w.cross(r), w;
  // Toward the path's own motion: a redundant follower's self-motion (the positions
  // follow the path's guesses in J_f's null space; without it qd and qdd would be
  // the minimum-norm ones and disagree with the positions).
  const Eigen::VectorXd qd_ref = in.qd_path ? Eigen::VectorXd((*in.qd_path)[f].row(j).transpose())
                                            : Eigen::VectorXd::Zero(F.dof());
  const Eigen::VectorXd qdd_ref = in.qdd_path ? Eigen::VectorXd((*in.qdd_path)[f].row(j).transpose())
                                              : Eigen::VectorXd::Zero(F.dof());
  Eigen::VectorXd qdf = inverse.solve(vf, qd_ref);
  af << h.A.head<3>() + dw.cross(r) + w.cross(w.cross(r)), dw;
  Eigen::VectorXd qddf = inverse.solve(af - F.jacobianRate(qf, qdf), qdd_ref);
  if (inverse.damped() || F.dof() > 6) {  // limitScale weighs redundant followers only
    const Arm& L = sys.arm(leader);
    const Eigen::VectorXd qL = in.q[leader].row(j).transpose(), qdL = in.qd.row(j).transpose(),
                          qddL = in.qdd.row(j).transpose();
    // the guesses move as the path does (without a path: as the damped solution)
    const Eigen::VectorXd gd = in.qd_path ? qd_ref : qdf, gdd = in.qdd_path ? qdd_ref : qddf;
    const double speed = std::max(qdL.cwiseAbs().maxCoeff(), gd.cwiseAbs().maxCoeff());
    const double accel = std::max(qddL.cwiseAbs().maxCoeff(), gdd.cwiseAbs().maxCoeff());
    double tau = std::numeric_limits<double>::infinity();
    if (speed > 0) tau = kSingularStep / speed;
    if (accel > 0) tau = std::min(tau, std::sqrt(2 * kSingularStep / accel));
    qf = newton(F, T_obj * sys.grasp(f), guess, true, residual);
    if (std::isfinite(tau)) {
      double unused = 0.0;
      auto at = [&](double dt) {
        const Eigen::VectorXd ql = qL + dt * qdL + 0.5 * dt * dt * qddL;
        return newton(F, L.fk(ql) * GLf, guess + dt * gd + 0.5 * dt * dt * gdd, true, unused);
      };
      const Eigen::VectorXd plus = at(tau), minus = at(-tau);
      qdf = (plus - minus) / (2 * tau);
      qddf = (plus - 2 * qf + minus) / (tau * tau);
    } else {  // at rest
      qdf.setZero();
      qddf.setZero();
    }
  }
  out.residual = std::max(out.residual, residual);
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
  const ChainSample in{q, qd_leader, qdd_leader, qd_path, qdd_path};
  for (Eigen::Index j = 0; j < k; ++j) {
    const LeaderHand h = leaderHand(sys.arm(leader), q[leader].row(j).transpose(), qd_leader.row(j).transpose(),
                                    qdd_leader.row(j).transpose());
    const Pose T_obj = h.T * GLinv;
    out.object[j] = T_obj;
    const Eigen::Vector3d w = h.V.tail<3>();
    out.object_velocity.row(j).head<3>() = (h.V.head<3>() + w.cross(T_obj.translation() - h.T.translation())).transpose();
    out.object_velocity.row(j).tail<3>() = w.transpose();
    for (int f = 0; f < n; ++f)
      if (f != leader) followSample(sys, leader, f, j, h, T_obj, in, out);
  }
  return out;
}

}  // namespace ikswitch
