#include "ikswitch/stage1/composite_validity_checker.hpp"

#include <ompl/base/SpaceInformation.h>

namespace ikswitch {

namespace ob = ompl::base;

CompositeValidityChecker::CompositeValidityChecker(const ob::SpaceInformationPtr& si, double position_tolerance,
                                                   double rotation_tolerance)
    : ob::StateValidityChecker(si),
      space_(si->getStateSpace()->as<CompositeStateSpace>()),
      position_tolerance_(position_tolerance),
      rotation_tolerance_(rotation_tolerance) {}

bool CompositeValidityChecker::isValid(const ob::State* s) const {
  const CompositeConfig c = space_->fromState(s);
  const auto& sys = space_->system();
  const auto r = sys.graspResidual(c);
  if (r.position > position_tolerance_ || r.rotation > rotation_tolerance_) return false;
  // A checker may be called from several threads: one workspace per call.
  CollisionWorkspace ws(sys.world());
  return sys.isValid(ws, c);
}

}  // namespace ikswitch
