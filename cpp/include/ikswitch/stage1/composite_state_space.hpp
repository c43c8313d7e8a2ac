// An OMPL state space of composite configurations of a closed-chain system:
// the joint vectors of all arms (one RealVectorStateSpace, bounded by the joint
// limits) and the object pose (SE3StateSpace, translation bounded by the
// sampling box).
//
// The distance is the paper's object-space metric, sqrt(c theta^2 + |dp|^2),
// theta the geodesic rotation angle: trees are grown in object SE(3) space and
// the arms follow. Interpolation is linear in the joints and geodesic for the
// object; sampling is uniform in the joint bounds, in the box and in SO(3).
#pragma once

#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/SE3StateSpace.h>

#include <memory>

#include "ikswitch/model/closed_chain_system.hpp"

namespace ikswitch {

/// Axis-aligned box of object positions (world frame).
struct SamplingBox {
  Eigen::Vector3d lower{-1, -1, -1}, upper{1, 1, 1};
};

class CompositeStateSpace : public ompl::base::CompoundStateSpace {
 public:
  CompositeStateSpace(std::shared_ptr<const ClosedChainSystem> system, const SamplingBox& box,
                      double rotation_weight = 1.0 / 3.14159265358979323846);

  const ClosedChainSystem& system() const { return *system_; }
  const std::shared_ptr<const ClosedChainSystem>& systemPtr() const { return system_; }
  const SamplingBox& box() const { return box_; }
  double rotationWeight() const { return rotation_weight_; }

  /// The paper's SE(3) distance between the object poses of two states.
  double distance(const ompl::base::State* a, const ompl::base::State* b) const override;

  void toState(const CompositeConfig& c, ompl::base::State* s) const;
  CompositeConfig fromState(const ompl::base::State* s) const;

 private:
  std::shared_ptr<const ClosedChainSystem> system_;
  SamplingBox box_;
  double rotation_weight_;
};

}  // namespace ikswitch
