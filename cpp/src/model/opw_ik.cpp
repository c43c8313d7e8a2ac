#include "model/opw_ik.hpp"

#include <cmath>

namespace ikswitch::detail {
namespace {

inline double angleXZ(const Eigen::Vector2d& v) { return std::atan2(v.x(), v.y()); }  // from z towards x
inline Eigen::Vector2d rotXZ(const Eigen::Vector2d& v, double t) {  // rotation about +y
  const double c = std::cos(t), s = std::sin(t);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y()};
}

}  // namespace

std::shared_ptr<const OpwIk> OpwIk::fromChain(const Chain6& chain, std::string& reason) {
  auto fail = [&](const std::string& r) {
    reason = r;
    return std::shared_ptr<const OpwIk>();
  };
  std::shared_ptr<OpwIk> s(new OpwIk());
  s->w_ = chain.w;
  const auto& p = chain.p;
  const Pose& tip0 = chain.M;
  const auto& w = s->w_;
  if (std::abs(w[0].dot(w[1])) > kAxisTol) return fail("axes 1 and 2 are not perpendicular");
  if (w[1].cross(w[2]).norm() > kAxisTol) return fail("axes 2 and 3 are not parallel");
  if (w[3].cross(w[4]).norm() < 1e-3 || w[4].cross(w[5]).norm() < 1e-3)
    return fail("consecutive wrist axes are parallel");
  Eigen::Vector3d c45, c56;
  if (lineDistance(p[3], w[3], p[4], w[4], c45) > kPointTol ||
      lineDistance(p[4], w[4], p[5], w[5], c56) > kPointTol || (c45 - c56).norm() > kPointTol)
    return fail("axes 4, 5 and 6 do not meet in one point");
  const Eigen::Vector3d pw = 0.5 * (c45 + c56);

  s->p1_ = p[0];
  const Eigen::Vector3d z = w[0], y = w[1], x = y.cross(z);
  s->canon_.row(0) = x;
  s->canon_.row(1) = y;
  s->canon_.row(2) = z;
  auto canon = [&](const Eigen::Vector3d& v) { return Eigen::Vector3d(s->canon_ * (v - p[0])); };
  const Eigen::Vector3d c2 = canon(p[1]), c3 = canon(p[2]), cw = canon(pw);
  s->p2_ = {c2.x(), c2.z()};
  s->p3_ = {c3.x(), c3.z()};
  s->pw_ = {cw.x(), cw.z()};
  s->b_ = cw.y();
  s->s3_ = w[2].dot(w[1]) > 0 ? 1.0 : -1.0;
  if ((s->p3_ - s->p2_).norm() < kPointTol || (s->pw_ - s->p3_).norm() < kPointTol)
    return fail("the upper arm or the forearm has zero length");
  s->d0_ = tip0.translation() - pw;
  s->R0_ = tip0.linear();
  s->v6_ = w[5].cross(w[4]).normalized();
  reason.clear();
  return s;
}

void OpwIk::solve(const Pose& T, std::vector<Solution6>& out) const {
  const Eigen::Matrix3d Rt = T.linear() * R0_.transpose();  // = R1 R2 R3 R4 R5 R6
  const Eigen::Vector3d c = canon_ * (T.translation() - Rt * d0_ - p1_);  // wrist centre, canonical
  const double r2 = c.x() * c.x() + c.y() * c.y() - b_ * b_;
  if (r2 < 0) return;

  const Eigen::Vector2d u = pw_ - p3_, v = p3_ - p2_;
  const double nu = u.norm(), nv = v.norm(), au = angleXZ(u), av = angleXZ(v);

  for (int shoulder = 0; shoulder < 2; ++shoulder) {
    const double r = shoulder == 0 ? std::sqrt(r2) : -std::sqrt(r2);
    if (shoulder == 1 && r2 == 0) break;
    const double q1 = std::atan2(c.y(), c.x()) - std::atan2(b_, r);
    const Eigen::Matrix3d R1 = rot(w_[0], q1);
    const Eigen::Vector2d t = Eigen::Vector2d(r, c.z()) - p2_;
    const double K = (t.squaredNorm() - nu * nu - nv * nv) / (2 * nu * nv);
    if (std::abs(K) > 1 + 1e-12) continue;
    const double phi = std::acos(std::max(-1.0, std::min(1.0, K)));
    for (int elbow = 0; elbow < 2; ++elbow) {
      if (elbow == 1 && phi == 0) break;
      const double rel = av - au + (elbow == 0 ? phi : -phi);  // = s3 * q3
      const double q3 = s3_ * rel;
      const Eigen::Vector2d wv = rotXZ(u, rel) + v;
      const double q2 = angleXZ(t) - angleXZ(wv);

      // Axes 2 and 3 are parallel (w3 = s3 w2): their rotations compose into one.
      const Eigen::Matrix3d R123 = R1 * rot(w_[1], q2 + rel);
      const Eigen::Matrix3d M = R123.transpose() * Rt;  // = R4 R5 R6
      // Subproblem 2: R4 R5 w6 = M w6.
      const Eigen::Vector3d &wa = w_[3], &wb = w_[4], &pp = w_[5];
      const Eigen::Vector3d qq = M * pp;
      const double ab = wa.dot(wb), den = 1 - ab * ab;
      const double alpha = (wa.dot(qq) - ab * wb.dot(pp)) / den;
      const double beta = (wb.dot(pp) - ab * wa.dot(qq)) / den;
      const Eigen::Vector3d axb = wa.cross(wb);
      double g2 = (1.0 - alpha * alpha - beta * beta - 2 * alpha * beta * ab) / axb.squaredNorm();
      if (g2 < -1e-9) continue;
      const double g = std::sqrt(std::max(0.0, g2));
      for (int flip = 0; flip < 2; ++flip) {
        if (flip == 1 && g == 0) break;
        const Eigen::Vector3d zz = alpha * wa + beta * wb + (flip == 0 ? g : -g) * axb;
        double q4 = 0, q5 = 0, q6 = 0;
        subproblem1(wb, pp, zz, q5);
        if (!subproblem1(wa, zz, qq, q4)) q4 = 0;  // wrist singularity: q4 is free, q6 absorbs it
        const Eigen::Matrix3d R45 = rot(wa, q4) * rot(wb, q5);
        subproblem1(pp, v6_, R45.transpose() * (M * v6_), q6);

        appendBranch({q1, q2, q3, q4, q5, q6}, out);
      }
    }
  }
}

}  // namespace ikswitch::detail
