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
// Up to 8 branches (ik_geometry.hpp expands them into 2*pi-shifted copies).
#pragma once

#include <memory>
#include <string>

#include "model/ik_geometry.hpp"

namespace ikswitch::detail {

class OpwIk : public Analytic6 {
 public:
  /// Derives the solver from the chain at q = 0. Returns null and sets `reason`
  /// when the chain is not of the class.
  static std::shared_ptr<const OpwIk> fromChain(const Chain6& chain, std::string& reason);
  void solve(const Pose& T, std::vector<Solution6>& out) const override;
  std::string family() const override { return "ortho-parallel basis, spherical wrist (OPW)"; }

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
};

}  // namespace ikswitch::detail
