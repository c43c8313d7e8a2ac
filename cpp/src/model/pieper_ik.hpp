// Internal: closed-form inverse kinematics of 6R arms with a spherical wrist
// (axes 4, 5 and 6 meet in one point W) whose first three joints include two
// intersecting axes, the cases of Pieper's solution ("The kinematics of
// manipulators under computer control", 1968) that reduce to the Paden-Kahan
// subproblems (Murray, Li and Sastry 1994, 3.3):
//
//   axes 1 and 2 meet in S:  |W' - S| fixes q3 (subproblem 3, two branches),
//                            then q1, q2 from subproblem 2 (two branches);
//   axes 2 and 3 meet in S:  the same with q1 first.
//   wrist:                   q4, q5 from subproblem 2, q6 from subproblem 1 (two branches).
//
// Up to 8 branches. With the joint order reversed (analytic_ik.hpp) it also
// solves arms whose first three axes meet (a spherical shoulder), such as a
// 7-DOF Panda with joint 7 held, and with one joint held it solves the other
// six of a 7-DOF SRS arm (KUKA iiwa with joint 3 held).
#pragma once

#include <memory>
#include <string>

#include "model/ik_geometry.hpp"

namespace ikswitch::detail {

class PieperIk : public Analytic6 {
 public:
  static std::shared_ptr<const PieperIk> fromChain(const Chain6& chain, std::string& reason);
  void solve(const Pose& T, std::vector<Solution6>& out) const override;
  std::string family() const override { return "spherical wrist, two intersecting axes (Pieper)"; }

 private:
  PieperIk() = default;
  void wrist(const Eigen::Matrix3d& Rt, double q1, double q2, double q3, std::vector<Solution6>& out) const;
  std::array<Eigen::Vector3d, 6> w_, p_;
  Pose Minv_ = Pose::Identity();
  Eigen::Vector3d W_, S_;   // wrist centre and the meeting point of the intersecting pair (q = 0)
  bool first_pair_ = true;  // axes 1, 2 meet (else axes 2, 3)
  Eigen::Vector3d v6_;      // a unit vector normal to w6
};

}  // namespace ikswitch::detail
