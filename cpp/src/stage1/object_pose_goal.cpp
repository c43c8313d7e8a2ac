#include "ikswitch/stage1/object_pose_goal.hpp"

#include <ompl/base/SpaceInformation.h>

#include <string>

#include "ikswitch/core/error.hpp"
#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/stage1/composite_state_space.hpp"

namespace ikswitch {

namespace ob = ompl::base;

ObjectPoseGoal::ObjectPoseGoal(const ob::SpaceInformationPtr& si, const Pose& pose, double tolerance)
    : ob::Goal(si), pose_(checkedPose(pose.matrix(), "goal pose")), tolerance_(tolerance) {}

bool ObjectPoseGoal::isSatisfied(const ob::State* st) const { return isSatisfied(st, nullptr); }

bool ObjectPoseGoal::isSatisfied(const ob::State* st, double* distance) const {
  const auto* space = si_->getStateSpace()->as<CompositeStateSpace>();
  const CompositeConfig c = space->fromState(st);
  const double d = se3Distance(c.object, pose_, space->rotationWeight());
  if (distance) *distance = d;
  if (d > tolerance_) return false;
  if (configurations_.empty()) return true;
  for (const auto& g : configurations_) {
    bool same = g.q.size() == c.q.size();
    for (size_t i = 0; same && i < g.q.size(); ++i)
      same = g.q[i].size() == c.q[i].size() && (g.q[i] - c.q[i]).cwiseAbs().maxCoeff() <= joint_tolerance_;
    if (same) return true;
  }
  return false;
}

void ObjectPoseGoal::setConfigurations(std::vector<CompositeConfig> configs, double joint_tolerance) {
  const auto* space = si_->getStateSpace()->as<CompositeStateSpace>();
  const ClosedChainSystem& sys = space->system();
  for (size_t k = 0; k < configs.size(); ++k) {
    const std::string what = "goal configuration " + std::to_string(k);
    sys.checkConfig(configs[k], what);
    if (se3Distance(configs[k].object, pose_, space->rotationWeight()) > tolerance_)
      throw InvalidInput(what + ": its object pose is not the goal pose");
    const auto r = sys.graspResidual(configs[k]);
    if (r.position > 1e-4 || r.rotation > 1e-3)
      throw InvalidInput(what + ": the arms do not hold the object at the goal pose (grasp residual " +
                         std::to_string(r.position) + " m, " + std::to_string(r.rotation) + " rad)");
  }
  configurations_ = std::move(configs);
  joint_tolerance_ = joint_tolerance;
}

}  // namespace ikswitch
