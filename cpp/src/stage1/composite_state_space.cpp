#include "ikswitch/stage1/composite_state_space.hpp"

#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace ob = ompl::base;

CompositeStateSpace::CompositeStateSpace(std::shared_ptr<const ClosedChainSystem> system, const SamplingBox& box,
                                         double rotation_weight)
    : system_(std::move(system)), box_(box), rotation_weight_(rotation_weight) {
  if (!box.lower.allFinite() || !box.upper.allFinite() || !(box.lower.array() < box.upper.array()).all())
    throw InvalidInput("sampling box: every lower bound must be below its upper bound");
  if (!(rotation_weight >= 0)) throw InvalidInput("rotation weight must be >= 0");
  setName("Composite" + getName());
  auto joints = std::make_shared<ob::RealVectorStateSpace>(system_->totalDof());
  ob::RealVectorBounds jb(system_->totalDof());
  int k = 0;
  for (const auto& arm : system_->arms())
    for (int i = 0; i < arm.dof(); ++i, ++k) {
      jb.low[k] = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -M_PI;
      jb.high[k] = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : M_PI;
    }
  joints->setBounds(jb);
  auto se3 = std::make_shared<ob::SE3StateSpace>();
  ob::RealVectorBounds pb(3);
  for (int i = 0; i < 3; ++i) {
    pb.low[i] = box.lower[i];
    pb.high[i] = box.upper[i];
  }
  se3->setBounds(pb);
  addSubspace(joints, 1.0);
  addSubspace(se3, 1.0);
  lock();
}

double CompositeStateSpace::distance(const ob::State* a, const ob::State* b) const {
  const auto* pa = a->as<StateType>()->as<ob::SE3StateSpace::StateType>(1);
  const auto* pb = b->as<StateType>()->as<ob::SE3StateSpace::StateType>(1);
  const auto& ra = pa->rotation();
  const auto& rb = pb->rotation();
  const double dot = std::min(1.0, std::abs(ra.x * rb.x + ra.y * rb.y + ra.z * rb.z + ra.w * rb.w));
  const double th = 2.0 * std::acos(dot);
  const double dx = pa->getX() - pb->getX(), dy = pa->getY() - pb->getY(), dz = pa->getZ() - pb->getZ();
  return std::sqrt(rotation_weight_ * th * th + dx * dx + dy * dy + dz * dz);
}

void CompositeStateSpace::toState(const CompositeConfig& c, ob::State* s) const {
  auto* cs = s->as<StateType>();
  const Eigen::VectorXd flat = system_->flatten(c.q);
  auto* j = cs->as<ob::RealVectorStateSpace::StateType>(0);
  for (int i = 0; i < flat.size(); ++i) j->values[i] = flat[i];
  auto* p = cs->as<ob::SE3StateSpace::StateType>(1);
  p->setXYZ(c.object.translation().x(), c.object.translation().y(), c.object.translation().z());
  const Eigen::Quaterniond q(c.object.linear());
  p->rotation().x = q.x();
  p->rotation().y = q.y();
  p->rotation().z = q.z();
  p->rotation().w = q.w();
}

CompositeConfig CompositeStateSpace::fromState(const ob::State* s) const {
  const auto* cs = s->as<StateType>();
  const auto* j = cs->as<ob::RealVectorStateSpace::StateType>(0);
  CompositeConfig c;
  c.q = system_->split(Eigen::Map<const Eigen::VectorXd>(j->values, system_->totalDof()));
  const auto* p = cs->as<ob::SE3StateSpace::StateType>(1);
  c.object = Pose::Identity();
  c.object.translation() << p->getX(), p->getY(), p->getZ();
  c.object.linear() =
      Eigen::Quaterniond(p->rotation().w, p->rotation().x, p->rotation().y, p->rotation().z).normalized().toRotationMatrix();
  return c;
}

}  // namespace ikswitch
