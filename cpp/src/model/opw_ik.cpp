#include "model/opw_ik.hpp"

#include <cmath>
#include <sstream>

namespace ikswitch::detail {
namespace {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAxisTol = 1e-7;   // on unit-vector products
constexpr double kPointTol = 1e-7;  // metres

// Rotation about the unit axis w by angle t (Rodrigues).
inline Eigen::Matrix3d rot(const Eigen::Vector3d& w, double t) {
  return Eigen::AngleAxisd(t, w).toRotationMatrix();
}

// Paden-Kahan subproblem 1: the angle of the rotation about unit w that takes u to v
// (their components normal to w). Returns false when u is on the axis.
inline bool subproblem1(const Eigen::Vector3d& w, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double& t) {
  const Eigen::Vector3d up = u - w * w.dot(u), vp = v - w * w.dot(v);
  if (up.squaredNorm() < 1e-20 || vp.squaredNorm() < 1e-20) return false;
  t = std::atan2(w.dot(up.cross(vp)), up.dot(vp));
  return true;
}

// Closest points of two lines; returns the distance between them.
double lineLineDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& u, const Eigen::Vector3d& b,
                        const Eigen::Vector3d& v, Eigen::Vector3d& mid) {
  const Eigen::Vector3d r = a - b;
  const double uv = u.dot(v), den = 1 - uv * uv;
  if (den < 1e-12) {
    mid = a;
    return (r - v * v.dot(r)).norm();
  }
  const double s = (uv * v.dot(r) - u.dot(r)) / den, t = (v.dot(r) - uv * u.dot(r)) / den;
  const Eigen::Vector3d pa = a + s * u, pb = b + t * v;
  mid = 0.5 * (pa + pb);
  return (pa - pb).norm();
}

inline double angleXZ(const Eigen::Vector2d& v) { return std::atan2(v.x(), v.y()); }  // from z towards x
inline Eigen::Vector2d rotXZ(const Eigen::Vector2d& v, double t) {  // rotation about +y
  const double c = std::cos(t), s = std::sin(t);
  return {c * v.x() + s * v.y(), -s * v.x() + c * v.y()};
}
// Into (-pi, pi]; the inputs are sums of a few atan2 results, so a loop of
// conditional steps is cheaper than std::remainder.
inline double wrapPi(double t) {
  while (t > kPi) t -= 2 * kPi;
  while (t <= -kPi) t += 2 * kPi;
  return t;
}

}  // namespace

std::shared_ptr<const OpwIk> OpwIk::fromChain(const std::vector<ArmJoint>& joints, const Pose& tip_offset,
                                              const Eigen::VectorXd& lower, const Eigen::VectorXd& upper,
                                              std::string& reason) {
  auto fail = [&](const std::string& r) {
    reason = "not an ortho-parallel arm with a spherical wrist: " + r;
    return std::shared_ptr<const OpwIk>();
  };
  if (joints.size() != 6) return fail("it has " + std::to_string(joints.size()) + " joints, not 6");
  for (const auto& j : joints)
    if (j.prismatic) return fail("joint '" + j.name + "' is prismatic");

  std::shared_ptr<OpwIk> s(new OpwIk());
  std::array<Eigen::Vector3d, 6> p;
  Pose T = Pose::Identity();
  for (int i = 0; i < 6; ++i) {
    T = T * joints[i].origin;
    s->w_[i] = (T.linear() * joints[i].axis).normalized();
    p[i] = T.translation();
    s->lo_[i] = lower[i];
    s->hi_[i] = upper[i];
  }
  const Pose tip0 = T * tip_offset;
  const auto& w = s->w_;
  if (std::abs(w[0].dot(w[1])) > kAxisTol) return fail("axes 1 and 2 are not perpendicular");
  if (w[1].cross(w[2]).norm() > kAxisTol) return fail("axes 2 and 3 are not parallel");
  if (w[3].cross(w[4]).norm() < 1e-3 || w[4].cross(w[5]).norm() < 1e-3)
    return fail("consecutive wrist axes are parallel");
  Eigen::Vector3d c45, c56;
  if (lineLineDistance(p[3], w[3], p[4], w[4], c45) > kPointTol ||
      lineLineDistance(p[4], w[4], p[5], w[5], c56) > kPointTol || (c45 - c56).norm() > kPointTol)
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
  const size_t first = out.size();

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

        // Every combination of 2*pi shifts inside the limits.
        const std::array<double, 6> base{wrapPi(q1), wrapPi(q2), wrapPi(q3), wrapPi(q4), wrapPi(q5), wrapPi(q6)};
        std::array<std::array<double, 4>, 6> cand;
        std::array<int, 6> n{};
        bool any = true;
        for (int i = 0; i < 6 && any; ++i) {
          constexpr double tol = 1e-10;
          for (double k = std::ceil((lo_[i] - tol - base[i]) / (2 * kPi)); n[i] < 4; k += 1) {
            double val = base[i] + 2 * kPi * k;
            if (val > hi_[i] + tol) break;
            cand[i][n[i]++] = std::min(hi_[i], std::max(lo_[i], val));
          }
          any = n[i] > 0;
        }
        if (!any) continue;
        std::array<int, 6> idx{};
        while (true) {
          Solution6 sol;
          for (int i = 0; i < 6; ++i) sol[i] = cand[i][idx[i]];
          bool dup = false;
          for (size_t k = first; k < out.size() && !dup; ++k) {
            double d = 0;
            for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(out[k][i] - sol[i]));
            dup = d < 1e-9;
          }
          if (!dup) out.push_back(sol);
          int i = 0;
          while (i < 6 && ++idx[i] == n[i]) idx[i++] = 0;
          if (i == 6) break;
        }
      }
    }
  }
}

}  // namespace ikswitch::detail
