#include "ikswitch/baseline/closed_chain_constraint.hpp"

#include <Eigen/Cholesky>
#include <Eigen/SVD>

#include <cmath>
#include <string>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d K;
  K << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return K;
}

/// Inverse of the left Jacobian of SO(3) at phi: d log(exp(e) exp(phi)) / de at e = 0.
Eigen::Matrix3d leftJacobianInverse(const Eigen::Vector3d& phi) {
  const double th2 = phi.squaredNorm();
  double c;  // 1/th^2 - (1 + cos th) / (2 th sin th)
  if (th2 < 1e-8) {
    c = 1.0 / 12.0 + th2 / 720.0;
  } else {
    const double th = std::sqrt(th2);
    const double s = std::sin(th);
    // Near pi the coefficient is unbounded: the log itself is not differentiable there.
    c = std::abs(s) < 1e-9 ? 1.0 / th2 : 1.0 / th2 - (1.0 + std::cos(th)) / (2.0 * th * s);
  }
  const Eigen::Matrix3d K = skew(phi);
  return Eigen::Matrix3d::Identity() - 0.5 * K + c * K * K;
}

const ClosedChainSystem& checkedSystem(const std::shared_ptr<const ClosedChainSystem>& s) {
  if (!s) throw InvalidInput("closed-chain constraint: the system is null");
  if (s->numArms() < 2)
    throw InvalidInput("closed-chain constraint: needs at least two arms (a single arm closes no chain)");
  if (s->totalDof() <= 6 * (s->numArms() - 1))
    throw InvalidInput("closed-chain constraint: " + std::to_string(s->totalDof()) + " joints cannot satisfy " +
                       std::to_string(6 * (s->numArms() - 1)) + " grasp equations with a motion left");
  return *s;
}

}  // namespace

// ----------------------------------------------------------------------------
// ClosedChainConstraint

ClosedChainConstraint::ClosedChainConstraint(std::shared_ptr<const ClosedChainSystem> system, double tolerance,
                                             unsigned int max_iterations)
    : ompl::base::Constraint(checkedSystem(system).totalDof(), 6 * (checkedSystem(system).numArms() - 1), tolerance),
      system_(std::move(system)) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw InvalidInput("closed-chain constraint: the tolerance must be positive");
  if (max_iterations == 0) throw InvalidInput("closed-chain constraint: needs at least one projection iteration");
  setMaxIterations(max_iterations);
  const Pose g0_inv = system_->grasp(0).inverse();
  relation_.resize(system_->numArms(), Pose::Identity());
  offset_.resize(system_->numArms(), 0);
  int k = 0;
  for (int i = 0; i < system_->numArms(); ++i) {
    relation_[i] = g0_inv * system_->grasp(i);
    offset_[i] = k;
    k += system_->arm(i).dof();
  }
}

void ClosedChainConstraint::function(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> out) const {
  evaluate(x, out, nullptr);
}

void ClosedChainConstraint::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::MatrixXd> out) const {
  Eigen::VectorXd f(getCoDimension());
  Eigen::MatrixXd J(getCoDimension(), getAmbientDimension());
  evaluate(x, f, &J);
  out = J;
}

// e_i = (p_i - p*_i, log(E)), E = R_i R*_i^T, T*_i = T_0 M_i (M_i = G_0^{-1} G_i).
// With r = p*_i - p_0 and omega_j = Jw_j dq_j:
//   d(p_i - p*_i) = Jv_i dq_i - (Jv_0 dq_0 + omega_0 x r) = Jv_i dq_i + (-Jv_0 + [r]x Jw_0) dq_0
//   E has the world-frame rate dE E^T = [omega_i - E omega_0]x, so
//   d log(E) = Jl^{-1}(log E) (Jw_i dq_i - E Jw_0 dq_0)   (Jl^{-1} = I and E = I on the manifold).
void ClosedChainConstraint::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f,
                                     Eigen::MatrixXd* jac) const {
  const Arm& arm0 = system_->arm(0);
  const Eigen::VectorXd q0 = x.segment(0, arm0.dof());
  const Pose T0 = arm0.fk(q0);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J0;
  if (jac) {
    jac->setZero(getCoDimension(), getAmbientDimension());
    J0 = arm0.jacobian(q0);
  }
  for (int i = 1; i < system_->numArms(); ++i) {
    const Arm& arm = system_->arm(i);
    const Eigen::VectorXd qi = x.segment(offset_[i], arm.dof());
    const Pose Ti = arm.fk(qi);
    const Pose target = T0 * relation_[i];
    const Eigen::Matrix3d E = Ti.linear() * target.linear().transpose();
    const Eigen::Vector3d phi = logSO3(E);
    const int row = 6 * (i - 1);
    f.segment<3>(row) = Ti.translation() - target.translation();
    f.segment<3>(row + 3) = phi;
    if (!jac) continue;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> Ji = arm.jacobian(qi);
    const Eigen::Vector3d r = target.translation() - T0.translation();
    const Eigen::Matrix3d Jinv = leftJacobianInverse(phi);
    jac->block(row, 0, 3, arm0.dof()) = -J0.topRows<3>() + skew(r) * J0.bottomRows<3>();
    jac->block(row, offset_[i], 3, arm.dof()) = Ji.topRows<3>();
    jac->block(row + 3, 0, 3, arm0.dof()) = -Jinv * E * J0.bottomRows<3>();
    jac->block(row + 3, offset_[i], 3, arm.dof()) = Jinv * Ji.bottomRows<3>();
  }
}

bool ClosedChainConstraint::project(Eigen::Ref<Eigen::VectorXd> x) const {
  const int m = static_cast<int>(getCoDimension());
  Eigen::VectorXd f(m);
  Eigen::MatrixXd J(m, static_cast<int>(getAmbientDimension()));
  const double tol2 = tolerance_ * tolerance_;
  evaluate(x, f, &J);
  for (unsigned int it = 0; f.squaredNorm() >= tol2 && it < maxIterations_; ++it) {
    // Minimum-norm solution of J dx = f: dx = J^T (J J^T)^{-1} f, as J^+ f.
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(J * J.transpose());
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.rcond() > 1e-10)
      x -= J.transpose() * ldlt.solve(f);
    else
      x -= J.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(f);
    if (!x.allFinite()) return false;
    evaluate(x, f, &J);
  }
  return f.squaredNorm() < tol2;
}

Pose ClosedChainConstraint::objectPose(const Eigen::VectorXd& flat) const {
  checkJointVector(flat, system_->totalDof(), "closed-chain constraint, joint vector");
  return system_->arm(0).fk(flat.head(system_->arm(0).dof())) * system_->grasp(0).inverse();
}

CompositeConfig ClosedChainConstraint::toConfig(const Eigen::VectorXd& flat) const {
  CompositeConfig c;
  c.object = objectPose(flat);
  c.q = system_->split(flat);
  return c;
}

}  // namespace ikswitch
