#include "model/ik_geometry.hpp"

#include <algorithm>
#include <cmath>

namespace ikswitch::detail {

ChainGeometry chainGeometry(const std::vector<ArmJoint>& joints, const Pose& tip_offset) {
  ChainGeometry g;
  Pose T = Pose::Identity();
  for (const auto& j : joints) {
    T = T * j.origin;  // the joint's own motion is the identity at q = 0
    g.w.push_back((T.linear() * j.axis).normalized());
    g.p.push_back(T.translation());
  }
  g.M = T * tip_offset;
  return g;
}

Pose screwMotion(const Eigen::Vector3d& w, const Eigen::Vector3d& p, double q) {
  Pose G = Pose::Identity();
  G.linear() = rot(w, q);
  G.translation() = p - G.linear() * p;
  return G;
}

Chain6 toChain6(const ChainGeometry& g) {
  Chain6 c;
  for (int i = 0; i < 6; ++i) {
    c.w[i] = g.w[i];
    c.p[i] = g.p[i];
  }
  c.M = g.M;
  return c;
}

Chain6 freezeJoint(const ChainGeometry& g, int frozen, double value) {
  const Pose G = screwMotion(g.w[frozen], g.p[frozen], value);
  Chain6 c;
  int k = 0;
  for (int i = 0; i < static_cast<int>(g.w.size()); ++i) {
    if (i == frozen) continue;
    c.w[k] = i > frozen ? Eigen::Vector3d(G.linear() * g.w[i]) : g.w[i];
    c.p[k] = i > frozen ? Eigen::Vector3d(G * g.p[i]) : g.p[i];
    ++k;
  }
  c.M = G * g.M;
  return c;
}

Chain6 reverseChain(const Chain6& c) {
  Chain6 r;
  const Pose Mi = c.M.inverse();
  for (int k = 0; k < 6; ++k) {
    r.w[k] = -(Mi.linear() * c.w[5 - k]);
    r.p[k] = Mi * c.p[5 - k];
  }
  r.M = Mi;
  return r;
}

double lineDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& u, const Eigen::Vector3d& b,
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

bool subproblem1(const Eigen::Vector3d& w, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double& t) {
  const Eigen::Vector3d up = u - w * w.dot(u), vp = v - w * w.dot(v);
  if (up.squaredNorm() < 1e-20 || vp.squaredNorm() < 1e-20) return false;
  t = std::atan2(w.dot(up.cross(vp)), up.dot(vp));
  return true;
}

int subproblem2(const Eigen::Vector3d& w1, const Eigen::Vector3d& w2, const Eigen::Vector3d& u,
                const Eigen::Vector3d& v, std::array<double, 2>& t1, std::array<double, 2>& t2, double tol) {
  const double c = w1.dot(w2), den = 1 - c * c;
  const double alpha = (w1.dot(v) - c * w2.dot(u)) / den;
  const double beta = (w2.dot(u) - c * w1.dot(v)) / den;
  const Eigen::Vector3d n = w1.cross(w2);
  const double g2 = (u.squaredNorm() - alpha * alpha - beta * beta - 2 * alpha * beta * c) / n.squaredNorm();
  if (g2 < -tol * std::max(1.0, u.squaredNorm())) return 0;
  const double g = std::sqrt(std::max(0.0, g2));
  int m = 0;
  for (int k = 0; k < 2; ++k) {
    if (k == 1 && g == 0) break;
    const Eigen::Vector3d z = alpha * w1 + beta * w2 + (k == 0 ? g : -g) * n;
    double a = 0, b = 0;
    if (!subproblem1(w2, u, z, b)) b = 0;  // u on axis 2: t2 is free
    if (!subproblem1(w1, z, v, a)) a = 0;  // z on axis 1: t1 is free
    t1[m] = a;
    t2[m] = b;
    ++m;
  }
  return m;
}

int subproblem3(const Eigen::Vector3d& w, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double delta,
                std::array<double, 2>& t) {
  const Eigen::Vector3d up = u - w * w.dot(u), vp = v - w * w.dot(v);
  const double nu = up.norm(), nv = vp.norm();
  if (nu < 1e-12 || nv < 1e-12) return -1;
  const double dw = w.dot(u - v);
  const double d2 = delta * delta - dw * dw;
  const double theta0 = std::atan2(w.dot(up.cross(vp)), up.dot(vp));
  const double k = (nu * nu + nv * nv - d2) / (2 * nu * nv);
  if (std::abs(k) > 1 + 1e-12) return 0;
  const double phi = std::acos(std::max(-1.0, std::min(1.0, k)));
  t[0] = theta0 - phi;
  if (phi == 0) return 1;
  t[1] = theta0 + phi;
  return 2;
}

int solveTrig(double a, double b, double c, std::array<double, 2>& t) {
  const double rho = std::hypot(a, b);
  if (rho < 1e-12) return -1;
  const double k = c / rho;
  if (std::abs(k) > 1 + 1e-12) return 0;
  const double phi = std::atan2(b, a), d = std::acos(std::max(-1.0, std::min(1.0, k)));
  t[0] = phi + d;
  if (d == 0) return 1;
  t[1] = phi - d;
  return 2;
}

void appendBranch(const Solution6& s, std::vector<Solution6>& out, double tol) {
  for (const auto& o : out) {
    double d = 0;
    for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(wrapPi(o[i] - s[i])));
    if (d < tol) return;
  }
  out.push_back(s);
}

void expandBranches(const std::vector<Solution6>& raw, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                    std::vector<Eigen::VectorXd>& out, size_t& count_out, int fixed_index, double fixed_value) {
  constexpr double tol = 1e-10;
  constexpr int kMaxCopies = 8;  // a joint spanning more than 14*pi is not a robot
  const int n = fixed_index >= 0 ? 7 : 6;
  std::array<std::array<double, kMaxCopies>, 7> cand;
  std::array<int, 7> count{};
  for (const auto& b : raw) {
    bool any = true;
    for (int i = 0, k = 0; i < n && any; ++i) {
      count[i] = 0;
      if (i == fixed_index) {
        cand[i][count[i]++] = fixed_value;
        continue;
      }
      const double base = wrapPi(b[k++]);
      if (!std::isfinite(lo[i]) || !std::isfinite(hi[i])) {  // continuous joint: one angle
        if (base >= lo[i] - tol && base <= hi[i] + tol) cand[i][count[i]++] = base;
      } else {
        for (double s = std::ceil((lo[i] - tol - base) / (2 * kPi)); count[i] < kMaxCopies; s += 1) {
          const double v = base + 2 * kPi * s;
          if (v > hi[i] + tol) break;
          cand[i][count[i]++] = std::min(hi[i], std::max(lo[i], v));
        }
      }
      any = count[i] > 0;
    }
    if (!any) continue;
    std::array<int, 7> idx{};
    size_t copies = 1;
    for (int i = 0; i < n; ++i) copies *= count[i];
    if (out.size() < count_out + copies) out.reserve(std::max(2 * out.size(), count_out + copies));
    while (true) {  // an odometer over the copies of each joint
      if (count_out == out.size()) out.emplace_back(n);
      Eigen::VectorXd& q = out[count_out++];
      q.resize(n);  // no allocation when the vector is reused at its size
      for (int i = 0; i < n; ++i) q[i] = cand[i][idx[i]];
      int i = 0;
      while (i < n && ++idx[i] == count[i]) idx[i++] = 0;
      if (i == n) break;
    }
  }
}

}  // namespace ikswitch::detail
