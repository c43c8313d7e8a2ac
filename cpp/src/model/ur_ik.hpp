// Internal: closed-form inverse kinematics of 6R arms with three consecutive
// parallel axes, the class of the Universal Robots arms (UR3/UR5/UR10 and
// their e-Series, Unitree Z1, ...): axes 2, 3 and 4 parallel, axes 5 and 6
// meeting in a point; shoulder, elbow and wrist offsets are whatever the URDF
// says. The structure is the one of Hawkins, "Analytic Inverse Kinematics for
// the Universal Robots UR-5/UR-10 Arms" (2013), written here in
// product-of-exponentials form: every quantity is read off the URDF chain at
// q = 0 (no DH table, no offsets given by hand).
//
// With y = R1 w2 the common direction of axes 2-4 after joint 1, C the point
// where axes 5 and 6 meet and T M^-1 the chain's motion:
//   q1  keeps C' = T M^-1 C at its fixed distance along y (two branches),
//   q5  gives axis 6 its fixed angle to y (two branches),
//   q6  from subproblem 1 (y seen from the tip),
//   q2, q3 a planar two-link problem in the plane normal to y (two branches),
//   q4  the rest of the summed angle q2 + q3 + q4.
// Up to 8 branches.
#pragma once

#include <memory>
#include <string>

#include "model/ik_geometry.hpp"

namespace ikswitch::detail {

class UrIk : public Analytic6 {
 public:
  static std::shared_ptr<const UrIk> fromChain(const Chain6& chain, std::string& reason);
  void solve(const Pose& T, std::vector<Solution6>& out) const override;
  std::string family() const override { return "three parallel axes (UR type)"; }

 private:
  UrIk() = default;
  std::array<Eigen::Vector3d, 6> w_, p_;
  Pose Minv_ = Pose::Identity();
  Eigen::Vector3d C_;          // axes 5 and 6 meet here (q = 0)
  double h_ = 0;               // w2 . (C - p1)
  double c12_ = 0;             // w1 . w2
  Eigen::Vector3d ea_, eb_;    // R1 w2 = c12 w1 + cos q1 ea + sin q1 eb
  double A5_ = 0, B5_ = 0, C5_ = 0;  // w2 . R5 w6 = A5 cos q5 + B5 sin q5 + C5
  double s3_ = 1, s4_ = 1;     // w3 = s3 w2, w4 = s4 w2
  Eigen::Vector3d e1_, e2_;    // the plane normal to w2
  Eigen::Vector2d a_, b_;      // axis 2 -> axis 3 and axis 3 -> axis 4 in that plane
};

}  // namespace ikswitch::detail
