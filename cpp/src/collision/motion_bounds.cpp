#include "motion_bounds.hpp"

#include <cmath>
#include <utility>

namespace ikswitch::detail {

MotionBounds::MotionBounds(const std::vector<Arm>& arms, std::vector<Body> bodies, std::vector<Pair> pairs)
    : bodies_(std::move(bodies)) {
  for (const Arm& arm : arms) {
    ArmChain c;
    const auto& joints = arm.joints();
    c.offset_sum.assign(joints.size() + 1, 0.0);
    for (size_t j = 0; j < joints.size(); ++j) {
      c.offset_sum[j + 1] = c.offset_sum[j] + joints[j].origin.translation().norm();
      c.prismatic.push_back(joints[j].prismatic);
    }
    chains_.push_back(std::move(c));
  }
  std::vector<int> object_index(bodies_.size(), -1);
  for (size_t k = 0; k < bodies_.size(); ++k) {
    reach_.push_back(bodies_[k].center.norm() + bodies_[k].radius);
    if (bodies_[k].owner == kObject) {
      object_index[k] = static_cast<int>(object_bodies_.size());
      object_bodies_.push_back(static_cast<int>(k));
    }
  }
  for (const Pair& p : pairs) {
    Recipe r;
    r.a = p.a;
    r.b = p.b;
    const Body *A = &bodies_[p.a], *B = &bodies_[p.b];
    if (A->owner >= 0 && A->owner == B->owner) {
      r.kind = Recipe::Kind::Self;
    } else if ((A->owner >= 0 && B->owner == kObject) || (B->owner >= 0 && A->owner == kObject)) {
      const bool arm_first = A->owner >= 0;
      if (!arm_first) std::swap(A, B);
      r.kind = Recipe::Kind::ArmObject;
      r.arm = A->owner;
      r.from = A->frame;
      r.to = static_cast<int>(chains_[r.arm].prismatic.size());
      r.lever = chains_[r.arm].offset_sum[r.to];
      r.object_body = object_index[arm_first ? p.b : p.a];
    }
    recipes_.push_back(r);
  }
}

void MotionBounds::pairBounds(const std::vector<Eigen::VectorXd>& qa, const Pose* Ta, const std::vector<Eigen::VectorXd>& qb,
                              const Pose* Tb, const std::vector<bool>& holding,
                              const std::vector<Eigen::Vector3d>& last_origins,
                              const std::vector<Eigen::Vector3d>& centers, const std::vector<int>& pairs, Scratch& s,
                              std::vector<double>& out) const {
  const size_t n_arms = chains_.size();
  s.turn.resize(n_arms);
  s.turn_offset.resize(n_arms);
  s.slide.resize(n_arms);
  for (size_t i = 0; i < n_arms; ++i) {
    const ArmChain& c = chains_[i];
    const size_t dof = c.prismatic.size();
    auto &turn = s.turn[i], &turn_offset = s.turn_offset[i], &slide = s.slide[i];
    turn.resize(dof + 1);
    turn_offset.resize(dof + 1);
    slide.resize(dof + 1);
    turn[0] = turn_offset[0] = slide[0] = 0.0;
    for (size_t j = 0; j < dof; ++j) {
      const auto jj = static_cast<Eigen::Index>(j);
      const double d = std::abs(qb[i][jj] - qa[i][jj]);
      const bool p = c.prismatic[j];
      turn[j + 1] = turn[j] + (p ? 0.0 : d);
      turn_offset[j + 1] = turn_offset[j] + (p ? 0.0 : d * c.offset_sum[j + 1]);
      slide[j + 1] = slide[j] + (p ? d : 0.0);
    }
  }
  // The joints from <= j < to of arm i moving a point whose lever from joint j is lever - offset_sum[j + 1].
  auto along = [&](int i, int from, int to, double lever) {
    return lever * (s.turn[i][to] - s.turn[i][from]) - (s.turn_offset[i][to] - s.turn_offset[i][from]) +
           (s.slide[i][to] - s.slide[i][from]);
  };
  double dp = 0, angle = 0;
  if (Ta && Tb) {
    dp = (Tb->translation() - Ta->translation()).norm();
    angle = rotationAngle(Ta->linear(), Tb->linear());
  }
  s.motion.resize(bodies_.size());
  for (size_t k = 0; k < bodies_.size(); ++k) {
    const Body& b = bodies_[k];
    if (b.owner >= 0) s.motion[k] = along(b.owner, 0, b.frame, chains_[b.owner].offset_sum[b.frame] + reach_[k]);
    else s.motion[k] = b.owner == kObject ? dp + angle * reach_[k] : 0.0;
  }
  const size_t n_obj = object_bodies_.size();
  s.object_reach.resize(n_arms * n_obj);
  for (size_t i = 0; i < n_arms && Ta; ++i)
    for (size_t o = 0; o < n_obj; ++o)
      s.object_reach[i * n_obj + o] = (centers[object_bodies_[o]] - last_origins[i]).norm() + bodies_[object_bodies_[o]].radius;
  auto holds = [&](int i) { return holding.empty() || (i < static_cast<int>(holding.size()) && holding[i]); };
  for (const int k : pairs) {
    const Recipe& r = recipes_[k];
    if (r.kind == Recipe::Kind::Self)
      out[k] = 0.0;
    else if (r.kind == Recipe::Kind::ArmObject && Ta && holds(r.arm))
      out[k] = along(r.arm, r.from, r.to, r.lever + s.object_reach[r.arm * n_obj + r.object_body]);
    else
      out[k] = s.motion[r.a] + s.motion[r.b];
  }
}

}  // namespace ikswitch::detail
