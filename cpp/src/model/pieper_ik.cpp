#include "model/pieper_ik.hpp"

#include <cmath>

namespace ikswitch::detail {

std::shared_ptr<const PieperIk> PieperIk::fromChain(const Chain6& c, std::string& reason) {
  auto fail = [&](const std::string& r) {
    reason = r;
    return std::shared_ptr<const PieperIk>();
  };
  const auto& w = c.w;
  const auto& p = c.p;
  if (parallel(w[3], w[4]) || parallel(w[4], w[5])) return fail("consecutive wrist axes are parallel");
  Eigen::Vector3d c45, c56;
  if (lineDistance(p[3], w[3], p[4], w[4], c45) > kPointTol || lineDistance(p[4], w[4], p[5], w[5], c56) > kPointTol ||
      (c45 - c56).norm() > kPointTol)
    return fail("axes 4, 5 and 6 do not meet in one point");
  std::shared_ptr<PieperIk> s(new PieperIk());
  s->w_ = w;
  s->p_ = p;
  s->Minv_ = c.M.inverse();
  s->W_ = 0.5 * (c45 + c56);
  s->v6_ = w[5].cross(w[4]).normalized();
  auto offAxis = [&](const Eigen::Vector3d& x, int axis) {
    const Eigen::Vector3d r = x - p[axis];
    return (r - w[axis] * w[axis].dot(r)).norm() > kPointTol;
  };
  Eigen::Vector3d S;
  if (!parallel(w[0], w[1]) && lineDistance(p[0], w[0], p[1], w[1], S) <= kPointTol) {
    // q3 from the distance |W' - S|: W must move with joint 3, S must not sit on axis 3.
    if (offAxis(s->W_, 2) && offAxis(S, 2)) {
      s->S_ = S;
      s->first_pair_ = true;
      reason.clear();
      return s;
    }
  }
  if (!parallel(w[1], w[2]) && lineDistance(p[1], w[1], p[2], w[2], S) <= kPointTol) {
    if (offAxis(S, 0) && offAxis(s->W_, 0)) {
      s->S_ = S;
      s->first_pair_ = false;
      reason.clear();
      return s;
    }
  }
  return fail("neither axes 1, 2 nor axes 2, 3 meet in a point off the third axis");
}

void PieperIk::wrist(const Eigen::Matrix3d& Rt, double q1, double q2, double q3, std::vector<Solution6>& out) const {
  const Eigen::Matrix3d R456 = (rot(w_[0], q1) * rot(w_[1], q2) * rot(w_[2], q3)).transpose() * Rt;
  std::array<double, 2> q4s{}, q5s{};
  const int n = subproblem2(w_[3], w_[4], w_[5], R456 * w_[5], q4s, q5s);
  for (int k = 0; k < n; ++k) {
    const Eigen::Matrix3d R45 = rot(w_[3], q4s[k]) * rot(w_[4], q5s[k]);
    double q6 = 0;
    subproblem1(w_[5], v6_, R45.transpose() * (R456 * v6_), q6);
    appendBranch({q1, q2, q3, q4s[k], q5s[k], q6}, out);
  }
}

void PieperIk::solve(const Pose& T, std::vector<Solution6>& out) const {
  const Pose G = T * Minv_;
  const Eigen::Matrix3d& Rt = G.linear();
  const Eigen::Vector3d Wp = G * W_;
  std::array<double, 2> a{}, t1{}, t2{};
  if (first_pair_) {
    const int n3 = subproblem3(w_[2], W_ - p_[2], S_ - p_[2], (Wp - S_).norm(), a);
    for (int i = 0; i < n3; ++i) {
      const Eigen::Vector3d X = p_[2] + rot(w_[2], a[i]) * (W_ - p_[2]);
      const int n = subproblem2(w_[0], w_[1], X - S_, Wp - S_, t1, t2);
      for (int k = 0; k < n; ++k) wrist(Rt, t1[k], t2[k], a[i], out);
    }
  } else {
    const int n1 = subproblem3(w_[0], S_ - p_[0], Wp - p_[0], (W_ - S_).norm(), a);
    for (int i = 0; i < n1; ++i) {
      const Eigen::Vector3d Y = p_[0] + rot(w_[0], a[i]).transpose() * (Wp - p_[0]);
      const int n = subproblem2(w_[1], w_[2], W_ - S_, Y - S_, t1, t2);
      for (int k = 0; k < n; ++k) wrist(Rt, a[i], t1[k], t2[k], out);
    }
  }
}

}  // namespace ikswitch::detail
