// Internal: numeric inverse kinematics for any chain, with KDL's
// Levenberg-Marquardt solver started from many seeded random configurations;
// converged results are polished, moved into the limits by 2*pi shifts,
// expanded to every shifted copy inside the limits and deduplicated.
#pragma once

#include <kdl/chain.hpp>

#include <Eigen/Core>
#include <vector>

#include "ikswitch/model/arm.hpp"

namespace ikswitch::detail {

class NumericIk {
 public:
  NumericIk(const std::vector<ArmJoint>& joints, const Pose& tip_offset);
  const KDL::Chain& chain() const { return chain_; }
  /// `arm` gives limits and forward kinematics; `T` is in the arm base frame.
  std::vector<Eigen::VectorXd> solve(const Arm& arm, const Pose& T, int restarts, unsigned seed) const;

 private:
  KDL::Chain chain_;
};

/// Expands one solution into all 2*pi-shifted copies of its revolute joints inside
/// [lower, upper] and appends those not already in `out` (|dq|_inf > 1e-9).
void appendShifted(const Eigen::VectorXd& q, const std::vector<ArmJoint>& joints, const Eigen::VectorXd& lower,
                   const Eigen::VectorXd& upper, std::vector<Eigen::VectorXd>& out);

}  // namespace ikswitch::detail
