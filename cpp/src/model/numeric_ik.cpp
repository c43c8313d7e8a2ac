#include "model/numeric_ik.hpp"

#include <kdl/chainiksolverpos_lma.hpp>

#include <cmath>
#include <random>

namespace ikswitch::detail {
namespace {
constexpr double kPi = 3.14159265358979323846;

KDL::Frame toKdl(const Pose& T) {
  const auto& R = T.linear();
  return KDL::Frame(KDL::Rotation(R(0, 0), R(0, 1), R(0, 2), R(1, 0), R(1, 1), R(1, 2), R(2, 0), R(2, 1), R(2, 2)),
                    KDL::Vector(T.translation().x(), T.translation().y(), T.translation().z()));
}

Pose jointMotion(const ArmJoint& j, double q) {
  Pose M = Pose::Identity();
  if (j.prismatic)
    M.translation() = j.axis * q;
  else
    M.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  return M;
}
}  // namespace

NumericIk::NumericIk(const std::vector<ArmJoint>& joints, const Pose& tip_offset, int held, double value)
    : held_(held), value_(value) {
  for (int i = 0; i < static_cast<int>(joints.size()); ++i) {
    const auto& j = joints[i];
    if (i == held) {  // a rigid segment at the held value
      chain_.addSegment(KDL::Segment(j.name, KDL::Joint(KDL::Joint::None), toKdl(j.origin * jointMotion(j, value))));
      continue;
    }
    const KDL::Frame X = toKdl(j.origin);
    const KDL::Vector axis = X.M * KDL::Vector(j.axis.x(), j.axis.y(), j.axis.z());
    chain_.addSegment(KDL::Segment(j.name, KDL::Joint(j.name, X.p, axis, j.prismatic ? KDL::Joint::TransAxis : KDL::Joint::RotAxis), X));
  }
  chain_.addSegment(KDL::Segment("tip", KDL::Joint(KDL::Joint::None), toKdl(tip_offset)));
}

void appendShifted(const Eigen::VectorXd& q, const std::vector<ArmJoint>& joints, const Eigen::VectorXd& lower,
                   const Eigen::VectorXd& upper, std::vector<Eigen::VectorXd>& out, int keep) {
  const int n = static_cast<int>(q.size());
  std::vector<std::vector<double>> cand(n);
  for (int i = 0; i < n; ++i) {
    if (i == keep) {
      cand[i].push_back(q[i]);
    } else if (joints[i].prismatic || !std::isfinite(lower[i]) || !std::isfinite(upper[i])) {
      const double v = joints[i].prismatic ? q[i] : std::remainder(q[i], 2 * kPi);
      if (v >= lower[i] - 1e-10 && v <= upper[i] + 1e-10) cand[i].push_back(std::min(upper[i], std::max(lower[i], v)));
    } else {
      const double base = std::remainder(q[i], 2 * kPi);
      for (double k = std::ceil((lower[i] - 1e-10 - base) / (2 * kPi)); cand[i].size() < 8; k += 1) {
        const double v = base + 2 * kPi * k;
        if (v > upper[i] + 1e-10) break;
        cand[i].push_back(std::min(upper[i], std::max(lower[i], v)));
      }
    }
    if (cand[i].empty()) return;
  }
  std::vector<size_t> idx(n, 0);
  Eigen::VectorXd s(n);
  while (true) {
    for (int i = 0; i < n; ++i) s[i] = cand[i][idx[i]];
    bool dup = false;
    for (const auto& o : out)
      if ((o - s).cwiseAbs().maxCoeff() < 1e-9) { dup = true; break; }
    if (!dup) out.push_back(s);
    int i = 0;
    while (i < n && ++idx[i] == cand[i].size()) idx[i++] = 0;
    if (i == n) break;
  }
}

std::vector<Eigen::VectorXd> NumericIk::solve(const Arm& arm, const Pose& T, int restarts, unsigned seed) const {
  const int n = arm.dof();
  const int m = static_cast<int>(chain_.getNrOfJoints());
  // Local solver: KDL solvers keep internal scratch state, so each call owns one.
  KDL::ChainIkSolverPos_LMA lma(chain_, 1e-12, 300, 1e-15);
  std::mt19937 rng(seed);
  const KDL::Frame target = toKdl(T);
  const Arm local = arm.withBasePose(Pose::Identity());
  std::vector<Eigen::VectorXd> found, out;
  KDL::JntArray q0(m), q(m);
  auto full = [&](const Eigen::VectorXd& free) {  // the free joints with the held one inserted
    Eigen::VectorXd x(n);
    for (int i = 0, k = 0; i < n; ++i) x[i] = i == held_ ? value_ : free[k++];
    return x;
  };
  for (int r = 0; r < restarts; ++r) {
    for (int i = 0, k = 0; i < n; ++i) {
      if (i == held_) continue;
      const double lo = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -kPi;
      const double hi = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : kPi;
      q0(k++) = std::uniform_real_distribution<double>(lo, hi)(rng);
    }
    if (lma.CartToJnt(q0, target, q) < 0) continue;
    Eigen::VectorXd sol = full(q.data);
    // Polish with a few undamped Newton steps in our own kinematics (the held joint stays).
    for (int it = 0; it < 5; ++it) {
      const Vector6d e = poseError(local.fk(sol), T);
      if (e.squaredNorm() < 1e-26) break;
      Eigen::Matrix<double, 6, Eigen::Dynamic> J = local.jacobian(sol);
      if (held_ >= 0) J.col(held_).setZero();
      sol += J.completeOrthogonalDecomposition().solve(e);
    }
    if (poseError(local.fk(sol), T).norm() > 1e-10) continue;
    bool dup = false;
    for (const auto& f : found) {
      Eigen::VectorXd d = f - sol;
      for (int i = 0; i < n; ++i)
        if (!arm.joints()[i].prismatic) d[i] = std::remainder(d[i], 2 * kPi);
      if (d.cwiseAbs().maxCoeff() < 1e-6) { dup = true; break; }
    }
    if (dup) continue;
    found.push_back(sol);
    appendShifted(sol, arm.joints(), arm.lower(), arm.upper(), out, held_);
  }
  return out;
}

}  // namespace ikswitch::detail
