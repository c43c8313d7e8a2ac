#include "ikswitch/model/arm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <limits>

#include "ikswitch/core/error.hpp"
#include "model/numeric_ik.hpp"
#include "model/opw_ik.hpp"
#include "model/urdf_loader.hpp"

namespace ikswitch {

using detail::NumericIk;
using detail::OpwIk;

Arm::Arm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link, const Pose& base_pose)
    : Arm(fromUrdfString(detail::readFile(urdf_path, "URDF '" + urdf_path + "'"), base_link, tip_link, base_pose)) {
  source_ = urdf_path;
}

Arm Arm::fromUrdfString(const std::string& xml, const std::string& base_link, const std::string& tip_link,
                        const Pose& base_pose) {
  const std::string what = "URDF";
  auto model = detail::parseUrdf(xml, what);
  auto d = detail::extractChain(*model, base_link, tip_link, what);
  Arm a;
  a.name_ = d.robot_name;
  a.base_link_ = base_link;
  a.tip_link_ = tip_link;
  a.base_pose_ = base_pose;
  a.joints_ = d.joints;
  a.tip_offset_ = d.tip_offset;
  const int n = static_cast<int>(d.joints.size());
  a.lower_ = Eigen::Map<Eigen::VectorXd>(d.lower.data(), n);
  a.upper_ = Eigen::Map<Eigen::VectorXd>(d.upper.data(), n);
  a.velocity_ = Eigen::Map<Eigen::VectorXd>(d.velocity.data(), n);
  a.acceleration_ = Eigen::VectorXd::Constant(n, std::numeric_limits<double>::infinity());
  a.shapes_ = d.shapes;
  a.finalize();
  return a;
}

void Arm::finalize() {
  opw_ = OpwIk::fromChain(joints_, tip_offset_, lower_, upper_, opw_reason_);
  numeric_ = std::make_shared<NumericIk>(joints_, tip_offset_);
}

Arm::~Arm() = default;
Arm::Arm(const Arm&) = default;
Arm& Arm::operator=(const Arm&) = default;
Arm::Arm(Arm&&) noexcept = default;
Arm& Arm::operator=(Arm&&) noexcept = default;

Arm Arm::withBasePose(const Pose& base_pose) const {
  Arm a(*this);
  a.base_pose_ = base_pose;
  return a;
}

Arm Arm::withAccelerationLimits(const Eigen::VectorXd& acceleration) const {
  if (acceleration.size() != dof()) throw InvalidInput("acceleration limits: expected " + std::to_string(dof()) + " values");
  if (!(acceleration.array() > 0).all()) throw InvalidInput("acceleration limits must be positive");
  Arm a(*this);
  a.acceleration_ = acceleration;
  return a;
}

std::vector<std::string> Arm::jointNames() const {
  std::vector<std::string> names;
  for (const auto& j : joints_) names.push_back(j.name);
  return names;
}

bool Arm::withinLimits(const Eigen::VectorXd& q, double tol) const {
  return q.size() == dof() && (q.array() >= lower_.array() - tol).all() && (q.array() <= upper_.array() + tol).all();
}

namespace {
inline Pose jointMotion(const ArmJoint& j, double q) {
  Pose M = Pose::Identity();
  if (j.prismatic)
    M.translation() = j.axis * q;
  else
    M.linear() = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
  return M;
}
}  // namespace

Pose Arm::fk(const Eigen::VectorXd& q) const {
  checkJointVector(q, dof(), "fk");
  Pose T = base_pose_;
  for (int i = 0; i < dof(); ++i) T = T * joints_[i].origin * jointMotion(joints_[i], q[i]);
  return T * tip_offset_;
}

void Arm::framePoses(const Eigen::VectorXd& q, std::vector<Pose>& out) const {
  checkJointVector(q, dof(), "framePoses");
  out.resize(dof() + 1);
  out[0] = base_pose_;
  for (int i = 0; i < dof(); ++i) out[i + 1] = out[i] * joints_[i].origin * jointMotion(joints_[i], q[i]);
}

Eigen::Matrix<double, 6, Eigen::Dynamic> Arm::jacobian(const Eigen::VectorXd& q) const {
  checkJointVector(q, dof(), "jacobian");
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, dof());
  std::vector<Eigen::Vector3d> z(dof()), p(dof());
  Pose T = base_pose_;
  for (int i = 0; i < dof(); ++i) {
    T = T * joints_[i].origin;
    z[i] = T.linear() * joints_[i].axis;
    p[i] = T.translation();
    T = T * jointMotion(joints_[i], q[i]);
  }
  const Eigen::Vector3d tip = (T * tip_offset_).translation();
  for (int i = 0; i < dof(); ++i) {
    if (joints_[i].prismatic) {
      J.col(i) << z[i], Eigen::Vector3d::Zero();
    } else {
      J.col(i) << z[i].cross(tip - p[i]), z[i];
    }
  }
  return J;
}

std::vector<Eigen::VectorXd> Arm::ikAnalytic(const Pose& T) const {
  if (!opw_) throw UnsupportedModel("analytic IK for '" + name_ + "': " + opw_reason_);
  std::vector<detail::Solution6> raw;
  raw.reserve(16);
  opw_->solve(base_pose_.inverse() * T, raw);
  std::vector<Eigen::VectorXd> out;
  out.reserve(raw.size());
  for (const auto& s : raw) out.emplace_back(Eigen::Map<const Eigen::VectorXd>(s.data(), 6));
  return out;
}

std::vector<Eigen::VectorXd> Arm::ikNumeric(const Pose& T, int restarts, unsigned seed) const {
  if (restarts <= 0) throw InvalidInput("ikNumeric: restarts must be positive");
  return numeric_->solve(*this, base_pose_.inverse() * T, restarts, seed);
}

std::vector<Eigen::VectorXd> Arm::ik(const Pose& T) const {
  if (!T.matrix().allFinite()) throw InvalidInput("ik: the pose has NaN or infinite entries");
  return opw_ ? ikAnalytic(T) : ikNumeric(T);
}

DiffIkResult Arm::diffIk(const Pose& target, const Eigen::VectorXd& q0, const DiffIkOptions& o) const {
  checkJointVector(q0, dof(), "diffIk start");
  const int n = dof();
  // Every iteration needs the tip pose and, unless it has converged, the Jacobian:
  // one walk down the chain gives both (fk() and jacobian() would walk it twice).
  // Joint axes and origins live on the stack for the usual arm sizes.
  constexpr int kStackJoints = 16;
  std::array<Eigen::Vector3d, kStackJoints> z_stack, p_stack;
  std::vector<Eigen::Vector3d> z_heap, p_heap;
  Eigen::Vector3d* z = z_stack.data();
  Eigen::Vector3d* p = p_stack.data();
  if (n > kStackJoints) {
    z_heap.resize(n);
    p_heap.resize(n);
    z = z_heap.data();
    p = p_heap.data();
  }
  Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
  Eigen::VectorXd dq(n);
  DiffIkResult r;
  r.q = q0.cwiseMax(lower_).cwiseMin(upper_);
  for (r.iterations = 0;; ++r.iterations) {
    Pose T = base_pose_;
    for (int i = 0; i < n; ++i) {
      T = T * joints_[i].origin;
      z[i] = T.linear() * joints_[i].axis;
      p[i] = T.translation();
      T = T * jointMotion(joints_[i], r.q[i]);
    }
    const Pose tip = T * tip_offset_;
    const Vector6d e = poseError(tip, target);
    r.error_sq = e.squaredNorm();
    if (r.error_sq < o.tolerance_sq) {
      r.status = DiffIkResult::Status::Converged;
      return r;
    }
    if (r.iterations == o.max_iterations) break;
    const Eigen::Vector3d t = tip.translation();
    for (int i = 0; i < n; ++i) {
      if (joints_[i].prismatic)
        J.col(i) << z[i], Eigen::Vector3d::Zero();
      else
        J.col(i) << z[i].cross(t - p[i]), z[i];
    }
    const Eigen::Matrix<double, 6, 6> A =
        J * J.transpose() + o.damping * o.damping * Eigen::Matrix<double, 6, 6>::Identity();
    dq.noalias() = J.transpose() * A.ldlt().solve(e);
    const double m = dq.cwiseAbs().maxCoeff();
    if (m > o.max_step) dq *= o.max_step / m;
    r.limit_joint = -1;
    for (int i = 0; i < n; ++i) {
      const double next = r.q[i] + dq[i];
      if (next < lower_[i] || next > upper_[i]) {
        r.q[i] = std::min(upper_[i], std::max(lower_[i], next));
        r.limit_joint = i;
      } else {
        r.q[i] = next;
      }
    }
  }
  r.status = r.limit_joint >= 0 ? DiffIkResult::Status::JointLimit : DiffIkResult::Status::NotConverged;
  return r;
}

double Arm::ikScore(const Eigen::VectorXd& q) const {
  checkJointVector(q, dof(), "ikScore");
  double s = 0;
  for (int i = 0; i < dof(); ++i)
    if (std::isfinite(lower_[i]) && std::isfinite(upper_[i])) s += (upper_[i] - q[i]) * (q[i] - lower_[i]);
  return s;
}

}  // namespace ikswitch
