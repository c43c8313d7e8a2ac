#include "ikswitch/model/arm.hpp"

#include <algorithm>
#include <array>
#include <cmath>
#include <cstring>
#include <filesystem>
#include <limits>

#include "ikswitch/core/error.hpp"
#include "model/analytic_ik.hpp"
#include "model/ik_geometry.hpp"
#include "model/numeric_ik.hpp"
#include "model/redundant_ik.hpp"
#include "model/urdf_loader.hpp"

namespace ikswitch {

using detail::NumericIk;
using detail::RedundantIk;

Arm::Arm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link, const Pose& base_pose,
         const ModelOptions& options)
    : Arm(build(detail::readFile(urdf_path, "URDF '" + urdf_path + "'"), "URDF '" + urdf_path + "'",
                std::filesystem::absolute(urdf_path).parent_path().string(), base_link, tip_link, base_pose, options)) {
  source_ = urdf_path;
}

Arm Arm::fromUrdfString(const std::string& xml, const std::string& base_link, const std::string& tip_link,
                        const Pose& base_pose, const ModelOptions& options) {
  return build(xml, "URDF", "", base_link, tip_link, base_pose, options);
}

Arm Arm::build(const std::string& xml, const std::string& what, const std::string& urdf_dir, const std::string& base_link,
               const std::string& tip_link, const Pose& base_pose, const ModelOptions& options) {
  if (options.density != 0.0)
    throw InvalidInput(what + ": density applies to objects (rigid bodies), not to arms");
  auto model = detail::parseUrdf(xml, what);
  const MeshCollision mode = options.mesh_collision;
  const detail::ShapeReader reader{urdf_dir, options, mode};
  auto d = detail::extractChain(*model, base_link, tip_link, what, reader);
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
  a.mesh_collision_ = mode;
  a.finalize();
  return a;
}

void Arm::finalize() { configureIk({}); }

namespace {
// The grid of a redundancy joint: the centres of `n` equal cells of its range.
std::vector<double> redundancyGrid(double lo, double hi, int n) {
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = -detail::kPi;
    hi = detail::kPi;
  }
  std::vector<double> v;
  for (int k = 0; k < n; ++k) v.push_back(lo + (k + 0.5) * (hi - lo) / n);
  return v;
}
}  // namespace

void Arm::configureIk(const IkOptions& options) {
  const int n = dof();
  const std::string what = "IK options of arm '" + name_ + "'";
  if (options.redundancy && n != 7)
    throw InvalidInput(what + ": 'redundancy' applies to arms with 7 joints; this chain has " + std::to_string(n));
  analytic6_.reset();
  redundant_.reset();
  analytic_reason_.clear();
  numeric_ = std::make_shared<NumericIk>(joints_, tip_offset_);
  ik_options_ = options;
  std::string prismatic;
  for (const auto& j : joints_)
    if (j.prismatic && prismatic.empty()) prismatic = j.name;
  if (n == 6) {
    if (!prismatic.empty())
      analytic_reason_ = "joint '" + prismatic + "' is prismatic";
    else
      analytic6_ = detail::makeAnalytic6(detail::toChain6(detail::chainGeometry(joints_, tip_offset_)), analytic_reason_);
    return;
  }
  if (n != 7) {
    analytic_reason_ = "the chain has " + std::to_string(n) + " joints (closed forms are for 6, or 7 with one held)";
    return;
  }

  RedundancyOptions r = options.redundancy.value_or(RedundancyOptions{});
  if (r.samples && !r.values.empty())
    throw InvalidInput(what + ": give the redundancy 'samples' or its 'values', not both");
  if (r.samples && (*r.samples < 1 || *r.samples > 10000))
    throw InvalidInput(what + ": redundancy 'samples' must be between 1 and 10000, got " + std::to_string(*r.samples));
  int joint = -1;
  if (!r.joint.empty()) {
    for (int i = 0; i < n; ++i)
      if (joints_[i].name == r.joint) joint = i;
    if (joint < 0) {
      std::string names;
      for (const auto& j : joints_) names += (names.empty() ? "" : ", ") + j.name;
      throw InvalidInput(what + ": redundancy joint '" + r.joint + "' is not a joint of the chain (joints: " + names + ")");
    }
  }
  const int samples = r.samples.value_or(kDefaultRedundancySamples);
  const auto g = detail::chainGeometry(joints_, tip_offset_);
  std::string first_reason;
  if (joint < 0 && prismatic.empty()) {
    for (int j : {2, 6, 0, 4, 1, 3, 5}) {
      std::string why;
      const auto values = r.values.empty() ? redundancyGrid(lower_[j], upper_[j], samples) : r.values;
      if (RedundantIk::closedFormWhenHeld(g, j, values, lower_[j], upper_[j], why)) {
        joint = j;
        break;
      }
      if (first_reason.empty()) first_reason = "joint '" + joints_[j].name + "' held: " + why;
    }
  }
  if (joint < 0) joint = 2;
  std::vector<double> values = r.values;
  for (double v : values)
    if (!std::isfinite(v) || v < lower_[joint] || v > upper_[joint])
      throw InvalidInput(what + ": redundancy value " + std::to_string(v) + " is outside the limits of joint '" +
                         joints_[joint].name + "' [" + std::to_string(lower_[joint]) + ", " +
                         std::to_string(upper_[joint]) + "] or not finite");
  double cell = 0.0;
  if (values.empty()) {
    values = redundancyGrid(lower_[joint], upper_[joint], samples);
    cell = (std::isfinite(lower_[joint]) && std::isfinite(upper_[joint]) ? upper_[joint] - lower_[joint] : 2 * detail::kPi) /
           samples;
  }
  redundant_ = std::make_shared<RedundantIk>(joints_, tip_offset_, joint, values, cell);
  if (!redundant_->analytic()) {
    analytic_reason_ = !prismatic.empty() ? "joint '" + prismatic + "' is prismatic"
                       : !first_reason.empty() ? "no joint whose holding leaves a closed form; " + first_reason
                                               : "joint '" + joints_[joint].name + "' held: " + redundant_->description();
  }
  RedundancyOptions resolved;
  resolved.joint = joints_[joint].name;
  if (r.values.empty()) resolved.samples = samples;
  resolved.values = values;
  ik_options_.redundancy = resolved;
}

Arm Arm::withIkOptions(const IkOptions& options) const {
  Arm a(*this);
  a.configureIk(options);
  return a;
}

bool Arm::hasAnalyticIk() const { return analytic6_ != nullptr || (redundant_ && redundant_->analytic()); }

int Arm::redundancyJoint() const { return redundant_ ? redundant_->joint() : -1; }

const std::vector<double>& Arm::redundancyValues() const {
  static const std::vector<double> none;
  return redundant_ ? redundant_->values() : none;
}

std::string Arm::ikMethod() const {
  if (analytic6_) return "closed form: " + analytic6_->family();
  if (redundant_) {
    const std::string held = "joint '" + joints_[redundant_->joint()].name + "' held at " +
                             std::to_string(redundant_->values().size()) + " values, the other six ";
    return redundant_->analytic() ? held + "in closed form: " + redundant_->description()
                                  : held + "numeric (KDL Levenberg-Marquardt, 64 starts per value)";
  }
  return "numeric (KDL Levenberg-Marquardt, 64 starts)";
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

Arm Arm::withMeshCollision(MeshCollision mode) const {
  Arm a(*this);
  a.mesh_collision_ = mode;
  for (auto& s : a.shapes_) s.placed.shape.mesh_collision = mode;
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
/// T = T * (the joint's motion by q): a rotation about its axis or a translation
/// along it. The motion's pose is not built: half the work of the product
/// T * M, and the same numbers (the part of T * M that M's zero translation or
/// identity rotation leaves unchanged is not computed). Forward kinematics runs
/// at every check point of every tracked path, for the collision check.
inline void moveJoint(Pose& T, const ArmJoint& j, double q) {
  if (j.prismatic) {
    T.translation() += T.linear() * (j.axis * q);
  } else {
    const Eigen::Matrix3d R = Eigen::AngleAxisd(q, j.axis).toRotationMatrix();
    T.linear() = T.linear() * R;
  }
}

/// The chain's data diffIk iterates on (views of an Arm's members).
struct ArmJointChain {
  const Pose& base;
  const std::vector<ArmJoint>& joints;
  const Pose& tip;
  const Eigen::VectorXd& lower;
  const Eigen::VectorXd& upper;
};
}  // namespace

Pose Arm::fk(const Eigen::VectorXd& q) const {
  checkJointVector(q, dof(), "fk");
  Pose T = base_pose_;
  for (int i = 0; i < dof(); ++i) {
    postMultiply(T, joints_[i].origin);
    moveJoint(T, joints_[i], q[i]);
  }
  postMultiply(T, tip_offset_);
  return T;
}

namespace {
/// The walk along the chain at q that the Jacobian and its rate need: each joint's
/// world axis z[i] and a point p[i] on it (before the joint moves), and the pose of
/// the last joint's frame, returned.
Pose jointAxes(const Pose& base, const std::vector<ArmJoint>& joints, const Eigen::VectorXd& q,
               std::vector<Eigen::Vector3d>& z, std::vector<Eigen::Vector3d>& p) {
  z.resize(joints.size());
  p.resize(joints.size());
  Pose T = base;
  for (size_t i = 0; i < joints.size(); ++i) {
    postMultiply(T, joints[i].origin);
    z[i] = T.linear() * joints[i].axis;
    p[i] = T.translation();
    moveJoint(T, joints[i], q[i]);
  }
  return T;
}
}  // namespace

void Arm::fkJacobian(const Eigen::VectorXd& q, Pose& T, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const {
  checkJointVector(q, dof(), "fkJacobian");
  J.resize(6, dof());
  std::vector<Eigen::Vector3d> z, p;
  T = jointAxes(base_pose_, joints_, q, z, p);
  const Eigen::Vector3d tip = (T * tip_offset_).translation();
  postMultiply(T, tip_offset_);
  for (int i = 0; i < dof(); ++i) {
    if (joints_[i].prismatic) {
      J.col(i) << z[i], Eigen::Vector3d::Zero();
    } else {
      J.col(i) << z[i].cross(tip - p[i]), z[i];
    }
  }
}

Eigen::Matrix<double, 6, 1> Arm::jacobianRate(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const {
  checkJointVector(q, dof(), "jacobianRate");
  checkJointVector(qd, dof(), "jacobianRate");
  // Joint i's axis z_i and point p_i are fixed in the link before it, which turns with
  // w_i = sum_{j<i} z_j qd_j (revolute j) and whose point x moves with w_i x x + s_i,
  // s_i = sum_{j<i} (-z_j qd_j x p_j) (revolute j) + z_j qd_j (prismatic j). So
  // z_i' = w_i x z_i, p_i' = w_i x p_i + s_i, and the tip's p' = w x tip + s (all
  // joints). A revolute column (z_i x (tip - p_i); z_i) changes at
  // (z_i' x (tip - p_i) + z_i x (p' - p_i'); z_i'), a prismatic one (z_i; 0) at (z_i'; 0).
  std::vector<Eigen::Vector3d> z, p;
  const Eigen::Vector3d tip = (jointAxes(base_pose_, joints_, q, z, p) * tip_offset_).translation();
  std::vector<Eigen::Vector3d> zd(dof()), pd(dof());
  Eigen::Vector3d w = Eigen::Vector3d::Zero(), s = Eigen::Vector3d::Zero();
  for (int i = 0; i < dof(); ++i) {
    zd[i] = w.cross(z[i]);
    pd[i] = w.cross(p[i]) + s;
    if (joints_[i].prismatic) {
      s += z[i] * qd[i];
    } else {
      w += z[i] * qd[i];
      s -= (z[i] * qd[i]).cross(p[i]);
    }
  }
  const Eigen::Vector3d tip_d = w.cross(tip) + s;
  Eigen::Matrix<double, 6, 1> a = Eigen::Matrix<double, 6, 1>::Zero();
  for (int i = 0; i < dof(); ++i) {
    if (joints_[i].prismatic) {
      a.head<3>() += zd[i] * qd[i];
    } else {
      a.head<3>() += (zd[i].cross(tip - p[i]) + z[i].cross(tip_d - pd[i])) * qd[i];
      a.tail<3>() += zd[i] * qd[i];
    }
  }
  return a;
}

void Arm::framePoses(const Eigen::VectorXd& q, std::vector<Pose>& out) const {
  checkJointVector(q, dof(), "framePoses");
  out.resize(dof() + 1);
  out[0] = base_pose_;
  for (int i = 0; i < dof(); ++i) {
    out[i + 1] = out[i];
    postMultiply(out[i + 1], joints_[i].origin);
    moveJoint(out[i + 1], joints_[i], q[i]);
  }
}

Eigen::Matrix<double, 6, Eigen::Dynamic> Arm::jacobian(const Eigen::VectorXd& q) const {
  checkJointVector(q, dof(), "jacobian");
  Pose T;
  Eigen::Matrix<double, 6, Eigen::Dynamic> J;
  fkJacobian(q, T, J);
  return J;
}

namespace {
void checkTarget(const Pose& T, const char* what) {
  if (!T.matrix().allFinite()) throw InvalidInput(std::string(what) + ": the pose has NaN or infinite entries");
}
}  // namespace

void Arm::analyticInto(const Pose& T, std::vector<Eigen::VectorXd>& out) const {
  const Pose local = base_pose_.inverse() * T;
  size_t count = 0;
  if (redundant_) {
    redundant_->solveAnalytic(local, lower_, upper_, out, count);
  } else {
    std::vector<detail::Solution6> raw;
    raw.reserve(16);
    analytic6_->solve(local, raw);
    detail::expandBranches(raw, lower_, upper_, out, count);
  }
  out.resize(count);
}

std::vector<Eigen::VectorXd> Arm::ikAnalytic(const Pose& T) const {
  checkTarget(T, "ikAnalytic");
  if (!hasAnalyticIk()) throw UnsupportedModel("analytic IK for '" + name_ + "': " + analytic_reason_);
  std::vector<Eigen::VectorXd> out;
  analyticInto(T, out);
  return out;
}

std::vector<Eigen::VectorXd> Arm::ikNumeric(const Pose& T, int restarts, unsigned seed) const {
  checkTarget(T, "ikNumeric");
  if (restarts <= 0) throw InvalidInput("ikNumeric: restarts must be positive");
  const Pose local = base_pose_.inverse() * T;
  if (redundant_) {
    std::vector<Eigen::VectorXd> out;
    redundant_->solveNumeric(*this, local, restarts, seed, out);
    return out;
  }
  return numeric_->solve(*this, local, restarts, seed);
}

std::vector<Eigen::VectorXd> Arm::ik(const Pose& T) const {
  std::vector<Eigen::VectorXd> out;
  ik(T, out);
  return out;
}

void Arm::ik(const Pose& T, std::vector<Eigen::VectorXd>& out) const {
  checkTarget(T, "ik");
  if (hasAnalyticIk())
    analyticInto(T, out);
  else
    out = ikNumeric(T);
}

std::optional<Eigen::VectorXd> Arm::ikNearest(const Pose& T, const Eigen::VectorXd& from) const {
  checkTarget(T, "ikNearest");
  if (from.size() != dof()) throw InvalidInput("ikNearest: 'from' has " + std::to_string(from.size()) + " joints, arm '" +
                                               name_ + "' has " + std::to_string(dof()));
  Eigen::VectorXd best;
  if (redundant_ && hasAnalyticIk()) {
    if (!redundant_->solveNearest(base_pose_.inverse() * T, lower_, upper_, from, best)) return std::nullopt;
    return best;
  }
  std::vector<Eigen::VectorXd> sols;
  ik(T, sols);
  double best_d = std::numeric_limits<double>::infinity();
  for (const auto& q : sols) {
    const double d = (q - from).cwiseAbs().maxCoeff();
    if (d < best_d) {
      best_d = d;
      best = q;
    }
  }
  if (sols.empty()) return std::nullopt;
  return best;
}

std::vector<Eigen::VectorXd> Arm::ikAt(const Pose& T, double value) const {
  checkTarget(T, "ikAt");
  if (!redundant_)
    throw InvalidInput("ikAt: arm '" + name_ + "' has " + std::to_string(dof()) +
                       " joints; a redundancy value applies to arms with 7");
  const int j = redundant_->joint();
  if (!std::isfinite(value) || value < lower_[j] || value > upper_[j])
    throw InvalidInput("ikAt: value " + std::to_string(value) + " is outside the limits of redundancy joint '" +
                       joints_[j].name + "' or not finite");
  std::vector<Eigen::VectorXd> out;
  redundant_->solveAt(*this, base_pose_.inverse() * T, value, 64, 1, out);
  return out;
}

namespace {
// Damped least-squares iterations of diffIk into `r`, with the Jacobian `J`
// (6 x n) and step `dq` (n) of the caller's storage: fixed-capacity matrices on the
// stack for the usual arm sizes (no heap allocation per call; diffIk runs for
// every arm at every check point of every tracked path), dynamic ones otherwise.
// `r.axes`, `r.origins`: n joint axes and origins; with `warm`, they and `r.tip`
// already hold the chain at r.q (the first iterate's walk is skipped).
template <class JacobianT, class StepT>
void diffIkIterations(const ArmJointChain& c, const Pose& target, const DiffIkOptions& o, JacobianT& J, StepT& dq,
                      bool warm, DiffIkResult& r) {
  const int n = static_cast<int>(c.joints.size());
  const Eigen::VectorXd &lower = c.lower, &upper = c.upper;
  Eigen::Vector3d* z = r.axes.data();
  Eigen::Vector3d* p = r.origins.data();
  r.limit_joint = -1;
  r.chain_at_q = false;
  for (r.iterations = 0;; ++r.iterations) {
    Pose& tip = r.tip;
    if (!(warm && r.iterations == 0)) {
      Pose T = c.base;
      for (int i = 0; i < n; ++i) {
        postMultiply(T, c.joints[i].origin);
        z[i] = T.linear() * c.joints[i].axis;
        p[i] = T.translation();
        moveJoint(T, c.joints[i], r.q[i]);
      }
      tip = T;
      postMultiply(tip, c.tip);
    }
    const Vector6d e = poseError(tip, target);
    r.error_sq = e.squaredNorm();
    if (r.error_sq < o.tolerance_sq) {
      r.status = DiffIkResult::Status::Converged;
      r.chain_at_q = true;
      return;
    }
    if (r.iterations == o.max_iterations) break;
    const Eigen::Vector3d t = tip.translation();
    for (int i = 0; i < n; ++i) {
      if (c.joints[i].prismatic)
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
      if (next < lower[i] || next > upper[i]) {
        r.q[i] = std::min(upper[i], std::max(lower[i], next));
        r.limit_joint = i;
      } else {
        r.q[i] = next;
      }
    }
  }
  r.status = r.limit_joint >= 0 ? DiffIkResult::Status::JointLimit : DiffIkResult::Status::NotConverged;
}
}  // namespace

DiffIkResult Arm::diffIk(const Pose& target, const Eigen::VectorXd& q0, const DiffIkOptions& o) const {
  DiffIkResult r;
  diffIk(target, q0, o, r);
  return r;
}

void Arm::diffIk(const Pose& target, const Eigen::VectorXd& q0, const DiffIkOptions& o, DiffIkResult& r) const {
  checkJointVector(q0, dof(), "diffIk start");
  const int n = dof();
  // Every iteration needs the tip pose and, unless it has converged, the Jacobian:
  // one walk down the chain gives both (fk() and jacobian() would walk it twice).
  // The chain of the start is r's when r converged at exactly (bit for bit) this q.
  const auto start = q0.cwiseMax(lower_).cwiseMin(upper_);
  const bool warm = r.chain_at_q && r.q.size() == n && static_cast<int>(r.axes.size()) == n &&
                    [&] {
                      for (int i = 0; i < n; ++i) {
                        const double v = start.coeff(i);
                        if (std::memcmp(&v, &r.q.coeffRef(i), sizeof v) != 0) return false;
                      }
                      return true;
                    }();
  r.q = start;  // reuses r.q's storage when it has n entries
  r.axes.resize(n);
  r.origins.resize(n);
  const ArmJointChain chain{base_pose_, joints_, tip_offset_, lower_, upper_};
  constexpr int kStackJoints = 16;
  if (n <= kStackJoints) {
    Eigen::Matrix<double, 6, Eigen::Dynamic, 0, 6, kStackJoints> J(6, n);
    Eigen::Matrix<double, Eigen::Dynamic, 1, 0, kStackJoints, 1> dq(n);
    diffIkIterations(chain, target, o, J, dq, warm, r);
  } else {
    Eigen::Matrix<double, 6, Eigen::Dynamic> J(6, n);
    Eigen::VectorXd dq(n);
    diffIkIterations(chain, target, o, J, dq, warm, r);
  }
}

double Arm::ikScore(const Eigen::VectorXd& q) const {
  checkJointVector(q, dof(), "ikScore");
  double s = 0;
  for (int i = 0; i < dof(); ++i)
    if (std::isfinite(lower_[i]) && std::isfinite(upper_[i])) s += (upper_[i] - q[i]) * (q[i] - lower_[i]);
  return s;
}

}  // namespace ikswitch
