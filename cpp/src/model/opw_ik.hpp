// Internal: closed-form inverse kinematics of 6R arms with an ortho-parallel
// basis and a spherical wrist (the class of Brandstoetter, Angerer and Hofbaur,
// "An analytical solution of the inverse kinematics problem of industrial
// serial manipulators with an ortho-parallel basis and a spherical wrist",
// ARW 2014), written in product-of-exponentials form so that every parameter
// is read off the URDF chain at q = 0 and no DH convention, joint offset or
// axis sign has to be supplied by hand.
//
//   position:    the wrist centre fixes q1 (two branches, shoulder front/back)
//                and q2, q3 (two branches, elbow up/down): planar geometry.
//   orientation: q4, q5 from Paden-Kahan subproblem 2, q6 from subproblem 1
//                (two branches, wrist flip).
// Up to 8 branches; each joint then gets its 2*pi-shifted copies inside the limits.
#pragma once

#include <Eigen/Core>
#include <array>
#include <memory>
#include <string>
#include <vector>

#include "ikswitch/model/arm.hpp"

namespace ikswitch::detail {

using Solution6 = std::array<double, 6>;

class OpwIk {
 public:
  /// Derives the solver from the chain at q = 0 (joint axes and points in the arm
  /// base frame). Returns null and sets `reason` when the chain is not of the class.
  static std::shared_ptr<const OpwIk> fromChain(const std::vector<ArmJoint>& joints, const Pose& tip_offset,
                                                const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                                std::string& reason);

  /// Appends every solution of the tip pose `T` (in the arm base frame) that lies
  /// within the limits, 2*pi shifts included, without duplicates.
  void solve(const Pose& T, std::vector<Solution6>& out) const;

 private:
  OpwIk() = default;
  std::array<Eigen::Vector3d, 6> w_;  // joint axes at q = 0, base frame
  Eigen::Vector3d p1_;                // a point on axis 1
  Eigen::Matrix3d canon_;             // rows: x, y = w2, z = w1 of the canonical frame
  double b_ = 0;                      // lateral offset of the wrist centre (canonical y)
  Eigen::Vector2d p2_, p3_, pw_;      // (x, z) of axis 2, axis 3 and the wrist centre, canonical frame
  double s3_ = 1;                     // w3 = s3 * w2
  Eigen::Vector3d d0_;                // wrist centre -> tip at q = 0
  Eigen::Matrix3d R0_;                // tip rotation at q = 0
  Eigen::Vector3d v6_;                // a unit vector normal to w6 (for q6)
  std::array<double, 6> lo_, hi_;
};

}  // namespace ikswitch::detail
