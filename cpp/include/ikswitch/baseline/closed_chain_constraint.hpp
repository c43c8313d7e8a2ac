// The closed-chain grasp constraint as an OMPL constraint.
//
// OMPL's constrained planning framework is described in
//   Z. Kingston, M. Moll, L. E. Kavraki, "Exploring Implicit Spaces for
//   Constrained Sampling-Based Planning", IJRR 38(10-11), 2019.
// A constraint F(x) = 0 over an ambient space defines an implicit manifold;
// ProjectedStateSpace samples and interpolates in the ambient space and
// projects onto the manifold with Newton's method (J^+ F steps).
//
// Here the ambient space is the joint vectors of all k arms concatenated (in
// the order of ClosedChainSystem::flatten) and the manifold is the set of
// closed-chain configurations: with the object -> TCP grasps G_i fixed, every
// arm i >= 1 must see its TCP at the pose G_0^{-1} G_i relative to arm 0's TCP.
// The object pose is implied by arm 0: fk_0(q_0) G_0^{-1}. The co-dimension
// is 6 (k - 1), so the manifold has dimension totalDof - 6 (k - 1).
//
// ClosedChainConstraint is usable on its own with any OMPL constrained state
// space (projected, atlas or tangent bundle) and planner; planConstrained()
// (baseline/constrained_planner.hpp) is the project's OMPL peer against
// IKSwitchPlanner.
#pragma once

#include <ompl/base/Constraint.h>

#include <memory>
#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"

namespace ikswitch {

/// F(x) = (e_1, ..., e_{k-1}), one 6-vector per arm i >= 1, for x the joints of all
/// arms concatenated. With T_j = fk_j(q_j) and the target of arm i
/// T*_i = T_0 G_0^{-1} G_i (its TCP pose as the grasp relation to arm 0 requires):
///   e_i = ( p_i - p*_i ,  log(R_i R*_i^T) )        (metres; radians, world frame),
/// i.e. current minus target, in the sign convention of poseError() reversed.
/// The Jacobian is analytic (from Arm::jacobian), exact everywhere the rotation
/// error is below pi (it includes the inverse left Jacobian of SO(3)).
///
/// Immutable after construction apart from OMPL's tolerance and iteration
/// settings; function(), jacobian() and project() keep no state, so one
/// constraint can serve planners in several threads.
class ClosedChainConstraint : public ompl::base::Constraint {
 public:
  static constexpr double kDefaultTolerance = 1e-5;
  static constexpr unsigned int kDefaultMaxIterations = 50;

  /// Throws InvalidInput for a null system, a system of fewer than two arms, or
  /// one with too few joints to leave a manifold of positive dimension.
  explicit ClosedChainConstraint(std::shared_ptr<const ClosedChainSystem> system,
                                 double tolerance = kDefaultTolerance,
                                 unsigned int max_iterations = kDefaultMaxIterations);

  using ompl::base::Constraint::function;
  using ompl::base::Constraint::jacobian;
  using ompl::base::Constraint::project;
  using ompl::base::Constraint::distance;
  using ompl::base::Constraint::isSatisfied;

  /// `out` has 6 (k - 1) rows: arm 1's position then rotation error, then arm 2's...
  void function(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const override;
  /// `out` is 6 (k - 1) x totalDof.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const override;
  /// Newton's method as OMPL's Constraint::project (at most getMaxIterations() steps
  /// x -= J^+ F(x), converged when |F| < getTolerance()), with the minimum-norm step
  /// computed from the 6(k-1) x 6(k-1) system J J^T (SVD only when it is
  /// ill-conditioned) and F and J evaluated together: the same iterates, several
  /// times faster. Returns false if it did not converge (x is modified anyway).
  bool project(Eigen::Ref<Eigen::VectorXd> x) const override;

  /// The object pose a joint vector implies: fk_0(q_0) G_0^{-1}.
  Pose objectPose(const Eigen::VectorXd& flat) const;
  /// The joint vector split per arm, with the implied object pose.
  CompositeConfig toConfig(const Eigen::VectorXd& flat) const;
  /// The joints of a composite configuration concatenated (the object pose is ignored).
  Eigen::VectorXd flatten(const CompositeConfig& c) const { return system_->flatten(c.q); }

  /// F(x) and, when `jac` is not null, its Jacobian, sharing the forward kinematics.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f,
                Eigen::MatrixXd* jac) const;

  const ClosedChainSystem& system() const { return *system_; }
  const std::shared_ptr<const ClosedChainSystem>& systemPtr() const { return system_; }

 private:
  std::shared_ptr<const ClosedChainSystem> system_;
  std::vector<Pose> relation_;  ///< G_0^{-1} G_i per arm (index 0 unused)
  std::vector<int> offset_;     ///< first column of each arm in x
};

}  // namespace ikswitch
