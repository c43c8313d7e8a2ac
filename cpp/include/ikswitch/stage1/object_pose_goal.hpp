// ObjectPoseGoal: the goal of a closed-chain query, an OMPL Goal satisfied by a
// composite state whose object is at a pose (Xian et al., RA-L 2017, section
// IV-A: the query is c_start and T_goal), optionally restricted to designated
// goal configurations (the paper's c_goal: "one goal configuration is selected
// for each task"). The IK-switch planner roots its goal tree in them.
#pragma once

#include <ompl/base/Goal.h>

#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"

namespace ikswitch {

/// The goal of a closed-chain query: the object at a pose. The SpaceInformation's
/// state space must be a CompositeStateSpace.
class ObjectPoseGoal : public ompl::base::Goal {
 public:
  ObjectPoseGoal(const ompl::base::SpaceInformationPtr& si, const Pose& pose, double tolerance = 1e-6);
  bool isSatisfied(const ompl::base::State* st) const override;
  bool isSatisfied(const ompl::base::State* st, double* distance) const override;
  const Pose& pose() const { return pose_; }

  /// Designated goal configurations (the paper's c_goal): when set, the goal is
  /// reached only in one of them (every joint within `joint_tolerance`), and the
  /// IK-switch planner roots its goal tree in them instead of the IK combinations
  /// of the pose. Each must hold the object at the goal pose (InvalidInput
  /// otherwise); empty (the default): any configuration at the pose.
  void setConfigurations(std::vector<CompositeConfig> configs, double joint_tolerance = 1e-6);
  const std::vector<CompositeConfig>& configurations() const { return configurations_; }

 private:
  Pose pose_;
  double tolerance_;
  std::vector<CompositeConfig> configurations_;
  double joint_tolerance_ = 1e-6;
};

}  // namespace ikswitch
