// Internal: numeric inverse kinematics for any chain, with KDL's
// Levenberg-Marquardt solver started from many seeded random configurations;
// converged results are polished, moved into the limits by 2*pi shifts,
// expanded to every shifted copy inside the limits and deduplicated.
// One joint may be held at a value (the redundancy of a 7-DOF arm): the solver
// then works on the other joints.
#pragma once

#include <kdl/chain.hpp>

#include <Eigen/Core>
#include <vector>

#include "ikswitch/model/arm.hpp"

namespace ikswitch::detail {

class NumericIk {
 public:
  /// `held` >= 0: that joint is fixed at `value` and not solved for.
  NumericIk(const std::vector<ArmJoint>& joints, const Pose& tip_offset, int held = -1, double value = 0.0);
  const KDL::Chain& chain() const { return chain_; }
  /// `arm` gives limits and forward kinematics; `T` is in the arm base frame.
  /// Returns full joint vectors (the held joint at its value).
  std::vector<Eigen::VectorXd> solve(const Arm& arm, const Pose& T, int restarts, unsigned seed) const;

 private:
  KDL::Chain chain_;
  int held_ = -1;
  double value_ = 0.0;
};

/// Expands one solution into all 2*pi-shifted copies of its revolute joints inside
/// [lower, upper] (except joint `keep`, left as it is) and appends those not
/// already in `out` (|dq|_inf > 1e-9).
void appendShifted(const Eigen::VectorXd& q, const std::vector<ArmJoint>& joints, const Eigen::VectorXd& lower,
                   const Eigen::VectorXd& upper, std::vector<Eigen::VectorXd>& out, int keep = -1);

}  // namespace ikswitch::detail
