#include "model/ur_ik.hpp"

#include <cmath>

namespace ikswitch::detail {

std::shared_ptr<const UrIk> UrIk::fromChain(const Chain6& c, std::string& reason) {
  auto fail = [&](const std::string& r) {
    reason = r;
    return std::shared_ptr<const UrIk>();
  };
  const auto& w = c.w;
  const auto& p = c.p;
  if (parallel(w[0], w[1])) return fail("axes 1 and 2 are parallel");
  if (!parallel(w[1], w[2]) || !parallel(w[1], w[3])) return fail("axes 2, 3 and 4 are not parallel");
  if (parallel(w[4], w[1])) return fail("axis 5 is parallel to axes 2-4");
  if (parallel(w[4], w[5])) return fail("axes 5 and 6 are parallel");
  Eigen::Vector3d C;
  if (lineDistance(p[4], w[4], p[5], w[5], C) > kPointTol) return fail("axes 5 and 6 do not meet");

  std::shared_ptr<UrIk> s(new UrIk());
  s->w_ = w;
  s->p_ = p;
  s->Minv_ = c.M.inverse();
  s->C_ = C;
  s->h_ = w[1].dot(C - p[0]);
  s->c12_ = w[0].dot(w[1]);
  s->ea_ = w[1] - s->c12_ * w[0];
  s->eb_ = w[0].cross(w[1]);
  const double c56 = w[4].dot(w[5]);
  s->A5_ = w[1].dot(w[5] - c56 * w[4]);
  s->B5_ = w[1].dot(w[4].cross(w[5]));
  s->C5_ = c56 * w[1].dot(w[4]);
  s->s3_ = w[2].dot(w[1]) > 0 ? 1.0 : -1.0;
  s->s4_ = w[3].dot(w[1]) > 0 ? 1.0 : -1.0;
  // Any unit vector normal to w2 starts the plane's basis.
  const Eigen::Vector3d any = std::abs(w[1].x()) < 0.9 ? Eigen::Vector3d::UnitX() : Eigen::Vector3d::UnitY();
  s->e1_ = w[1].cross(any).normalized();
  s->e2_ = w[1].cross(s->e1_);
  auto plane = [&](const Eigen::Vector3d& v) { return Eigen::Vector2d(s->e1_.dot(v), s->e2_.dot(v)); };
  s->a_ = plane(p[2] - p[1]);
  s->b_ = plane(p[3] - p[2]);
  if (s->a_.norm() < kPointTol || s->b_.norm() < kPointTol)
    return fail("the upper arm or the forearm has zero length");
  reason.clear();
  return s;
}

void UrIk::solve(const Pose& T, std::vector<Solution6>& out) const {
  const Pose G = T * Minv_;  // = e^{xi1 q1} ... e^{xi6 q6}
  const Eigen::Matrix3d& Rt = G.linear();
  const Eigen::Vector3d Cp = G * C_;
  const Eigen::Vector3d d = Cp - p_[0];
  std::array<double, 2> q1s{};
  int n1 = solveTrig(ea_.dot(d), eb_.dot(d), h_ - c12_ * w_[0].dot(d), q1s);
  if (n1 < 0) {  // C' on axis 1 (shoulder singularity): any q1 will do when the distance matches
    if (std::abs(h_ - c12_ * w_[0].dot(d)) > 1e-9) return;
    q1s[0] = 0;
    n1 = 1;
  }
  const Eigen::Vector3d w6t = Rt * w_[5];
  const double na = a_.norm(), nb = b_.norm();
  const double ang_ab = std::atan2(b_.y(), b_.x()) - std::atan2(a_.y(), a_.x());
  for (int i1 = 0; i1 < n1; ++i1) {
    const double q1 = q1s[i1];
    const Eigen::Matrix3d R1 = rot(w_[0], q1);
    const Eigen::Vector3d y = R1 * w_[1];
    std::array<double, 2> q5s{};
    const int n5 = solveTrig(A5_, B5_, y.dot(w6t) - C5_, q5s);
    const Eigen::Vector3d u = Rt.transpose() * y;
    for (int i5 = 0; i5 < n5; ++i5) {
      const double q5 = q5s[i5];
      const Eigen::Matrix3d R5 = rot(w_[4], q5);
      double q6 = 0;
      if (!subproblem1(w_[5], u, R5.transpose() * w_[1], q6)) q6 = 0;  // wrist singularity: q6 is free
      const Eigen::Matrix3d R234 = R1.transpose() * Rt * rot(w_[5], q6).transpose() * R5.transpose();
      double theta = 0;
      subproblem1(w_[1], e1_, R234 * e1_, theta);
      // A point on axis 4 after joints 1-3, then in the frame after joint 1.
      const Eigen::Vector3d P = Cp - R1 * (R234 * (C_ - p_[3]));
      const Eigen::Vector3d Q = p_[0] + R1.transpose() * (P - p_[0]) - p_[1];
      const Eigen::Vector2d t(e1_.dot(Q), e2_.dot(Q));
      const double K = (t.squaredNorm() - na * na - nb * nb) / (2 * na * nb);
      if (std::abs(K) > 1 + 1e-12) continue;
      const double psi = std::acos(std::max(-1.0, std::min(1.0, K)));
      for (int elbow = 0; elbow < 2; ++elbow) {
        if (elbow == 1 && psi == 0) break;
        const double phi3 = (elbow == 0 ? psi : -psi) - ang_ab;  // rotation of joint 3 about w2
        const double c3 = std::cos(phi3), s3 = std::sin(phi3);
        const Eigen::Vector2d reach = a_ + Eigen::Vector2d(c3 * b_.x() - s3 * b_.y(), s3 * b_.x() + c3 * b_.y());
        const double phi2 = std::atan2(t.y(), t.x()) - std::atan2(reach.y(), reach.x());
        const double q4 = s4_ * (theta - phi2 - phi3);
        appendBranch({q1, phi2, s3_ * phi3, q4, q5, q6}, out);
      }
    }
  }
}

}  // namespace ikswitch::detail
