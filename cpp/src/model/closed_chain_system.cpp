#include "ikswitch/model/closed_chain_system.hpp"

#include "ikswitch/core/error.hpp"

#include <algorithm>
#include <utility>

namespace ikswitch {

ClosedChainSystem::ClosedChainSystem(std::vector<Arm> arms, RigidBody object, std::vector<Pose> grasps,
                                     std::vector<std::pair<RigidBody, Pose>> environment,
                                     std::vector<SupportSurface> supports, CollisionWorldOptions options)
    : object_(object), grasps_(std::move(grasps)), supports_(std::move(supports)) {
  if (arms.empty()) throw InvalidInput("closed-chain system: no arms");
  if (grasps_.size() != arms.size())
    throw InvalidInput("closed-chain system: " + std::to_string(grasps_.size()) + " grasps for " +
                       std::to_string(arms.size()) + " arms (one grasp per arm)");
  for (const auto& g : grasps_)
    checkedPose(g.matrix(), "grasp");
  for (const auto& s : supports_) {
    checkedPose(s.pose.matrix(), "support surface '" + s.name + "' pose");
    if (!(s.half_extents.array() > 0).all() || !s.half_extents.allFinite())
      throw InvalidInput("support surface '" + s.name + "': extents must be positive");
    if (!(s.friction >= 0) || !std::isfinite(s.friction))
      throw InvalidInput("support surface '" + s.name + "': friction must be >= 0");
  }
  if (!(object_.mass > 0)) throw InvalidInput("object '" + object_.name + "': mass must be positive");
  for (const auto& a : arms) total_dof_ += a.dof();
  if (options.arm_names.empty())
    for (size_t i = 0; i < arms.size(); ++i) options.arm_names.push_back("arm" + std::to_string(i));
  arm_names_ = options.arm_names;
  world_ = std::make_shared<CollisionWorld>(std::move(arms), object_, std::move(environment), options);
  for (const auto& s : supports_) {
    support_bodies_.push_back(world_->bodiesOnPlane(s.pose, s.half_extents));
    if (support_bodies_.back().empty())
      throw InvalidInput("support surface '" + s.name + "': no environment body has its top in the surface's plane "
                         "within its extents (the surface must lie on a body of the environment)");
  }
}

ClosedChainSystem::Residual ClosedChainSystem::graspResidual(const CompositeConfig& c) const {
  Residual r;
  for (int i = 0; i < numArms(); ++i) {
    const Pose T = arm(i).fk(c.q[i]), target = tcpTarget(i, c.object);
    const double p = (T.translation() - target.translation()).norm();
    const double a = rotationAngle(T.linear(), target.linear());
    if (p > r.position || r.arm < 0) {
      r.position = p;
      r.arm = i;
    }
    r.rotation = std::max(r.rotation, a);
  }
  return r;
}

void ClosedChainSystem::checkConfig(const CompositeConfig& c, const std::string& what) const {
  if (static_cast<int>(c.q.size()) != numArms())
    throw InvalidInput(what + ": expected " + std::to_string(numArms()) + " joint vectors (one per arm), got " +
                       std::to_string(c.q.size()));
  for (int i = 0; i < numArms(); ++i) checkJointVector(c.q[i], arm(i).dof(), what + ", arm '" + arm_names_[i] + "'");
  checkedPose(c.object.matrix(), what + ", object pose");
}

bool ClosedChainSystem::isValid(CollisionWorkspace& ws, const CompositeConfig& c, const CollisionQuery& query) const {
  for (int i = 0; i < numArms(); ++i)
    if (!arm(i).withinLimits(c.q[i])) return false;
  return !world_->inCollision(ws, c.q, &c.object, query);
}

Eigen::VectorXd ClosedChainSystem::flatten(const std::vector<Eigen::VectorXd>& q) const {
  Eigen::VectorXd flat(total_dof_);
  int k = 0;
  for (int i = 0; i < numArms(); ++i) {
    flat.segment(k, arm(i).dof()) = q[i];
    k += arm(i).dof();
  }
  return flat;
}

std::vector<Eigen::VectorXd> ClosedChainSystem::split(const Eigen::VectorXd& flat) const {
  std::vector<Eigen::VectorXd> q;
  int k = 0;
  for (int i = 0; i < numArms(); ++i) {
    q.push_back(flat.segment(k, arm(i).dof()));
    k += arm(i).dof();
  }
  return q;
}

std::vector<CompositeConfig> ClosedChainSystem::ikCombinations(CollisionWorkspace& ws, const Pose& object_pose,
                                                               const std::vector<Eigen::VectorXd>& reference,
                                                               double limit_margin, std::string* why) const {
  if (static_cast<int>(reference.size()) != numArms())
    throw InvalidInput("ikCombinations: expected one reference joint vector per arm (" + std::to_string(numArms()) + ")");
  std::vector<std::vector<Eigen::VectorXd>> per_arm;
  for (int i = 0; i < numArms(); ++i) {
    if (reference[i].size() != arm(i).dof())
      throw InvalidInput("ikCombinations: reference joint vector " + std::to_string(i) + " has the wrong size");
    std::vector<Eigen::VectorXd> ok;
    for (const auto& s : arm(i).ik(tcpTarget(i, object_pose)))
      if (((s - arm(i).lower()).array() > limit_margin).all() && ((arm(i).upper() - s).array() > limit_margin).all())
        ok.push_back(s);
    if (ok.empty()) {
      if (why) *why = "arm '" + arm_names_[i] + "' has no IK solution within its limits";
      return {};
    }
    per_arm.push_back(std::move(ok));
  }
  std::vector<std::pair<double, CompositeConfig>> combos;
  std::vector<size_t> idx(per_arm.size(), 0);
  while (true) {  // every combination: an odometer over the arms' solutions
    CompositeConfig c;
    c.object = object_pose;
    double d = 0;
    for (size_t i = 0; i < per_arm.size(); ++i) {
      c.q.push_back(per_arm[i][idx[i]]);
      d += (c.q.back() - reference[i]).squaredNorm();
    }
    if (isValid(ws, c)) combos.emplace_back(d, std::move(c));
    size_t i = 0;
    while (i < idx.size() && ++idx[i] == per_arm[i].size()) idx[i++] = 0;
    if (i == idx.size()) break;
  }
  std::stable_sort(combos.begin(), combos.end(), [](const auto& a, const auto& b) { return a.first < b.first; });
  if (combos.empty() && why) *why = "no collision-free combination of IK solutions";
  std::vector<CompositeConfig> out;
  for (auto& c : combos) out.push_back(std::move(c.second));
  return out;
}

}  // namespace ikswitch
