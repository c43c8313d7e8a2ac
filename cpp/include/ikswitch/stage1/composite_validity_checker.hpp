// CompositeValidityChecker: the OMPL StateValidityChecker of a composite state
// (Xian et al., RA-L 2017, section III-A): the closed-chain constraint (every
// arm's TCP at its grasp of the object, within a tolerance), the joint limits,
// and no collision with all arms holding the object.
#pragma once

#include <ompl/base/StateValidityChecker.h>

#include "ikswitch/stage1/composite_state_space.hpp"

namespace ikswitch {

/// Checks a composite state of the SpaceInformation: grasp residual within
/// tolerance, joint limits, no collision (all arms holding the object). The
/// state space must be a CompositeStateSpace. Thread safe.
class CompositeValidityChecker : public ompl::base::StateValidityChecker {
 public:
  CompositeValidityChecker(const ompl::base::SpaceInformationPtr& si, double position_tolerance = 1e-4,
                           double rotation_tolerance = 1e-3);
  bool isValid(const ompl::base::State* s) const override;

 private:
  const CompositeStateSpace* space_;
  double position_tolerance_, rotation_tolerance_;
};

}  // namespace ikswitch
