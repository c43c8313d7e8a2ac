#include "ikswitch/stage2/switch_memory.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

// Max-norm joint distance between two composite configurations, over all arms
// (infinite when their shapes differ).
double jointDistance(const CompositeConfig& a, const CompositeConfig& b) {
  if (a.q.size() != b.q.size()) return std::numeric_limits<double>::infinity();
  double d = 0;
  for (size_t i = 0; i < a.q.size(); ++i) {
    if (a.q[i].size() != b.q[i].size()) return std::numeric_limits<double>::infinity();
    if (a.q[i].size() > 0) d = std::max(d, (a.q[i] - b.q[i]).cwiseAbs().maxCoeff());
  }
  return d;
}

std::vector<int> sortedArms(std::vector<int> arms) {
  std::sort(arms.begin(), arms.end());
  return arms;
}

}  // namespace

SwitchMemory::SwitchMemory(SwitchMemoryOptions options) : options_(options) {
  const auto& o = options_;
  if (o.family_failures < 0) throw InvalidInput("switch memory: family_failures must be >= 0");
  if (!(o.family_tolerance >= 0) || !std::isfinite(o.family_tolerance))
    throw InvalidInput("switch memory: family_tolerance must be finite and >= 0");
  if (!(o.placement_translation >= 0) || !std::isfinite(o.placement_translation) || !(o.placement_rotation >= 0) ||
      !std::isfinite(o.placement_rotation))
    throw InvalidInput("switch memory: the placement tolerances must be finite and >= 0");
}

void SwitchMemory::clear() {
  families_.clear();
  placements_.clear();
}

int SwitchMemory::familyOf(const SwitchRequest& r) const {
  const double tol = options_.family_tolerance;
  const std::vector<int> arms = sortedArms(r.arms);
  for (size_t k = 0; k < families_.size(); ++k) {
    const SwitchRequest& f = families_[k].first;
    if (sortedArms(f.arms) != arms) continue;
    // Either direction: `before` and `after` differ in the switching arms only.
    if ((jointDistance(r.before, f.before) <= tol && jointDistance(r.after, f.after) <= tol) ||
        (jointDistance(r.before, f.after) <= tol && jointDistance(r.after, f.before) <= tol))
      return static_cast<int>(k);
  }
  return -1;
}

int SwitchMemory::recordFailure(const SwitchRequest& r) {
  const int k = familyOf(r);
  if (k >= 0) return ++families_[k].failures;
  families_.push_back({r, 1});
  return 1;
}

int SwitchMemory::familyFailures(const SwitchRequest& r) const {
  const int k = familyOf(r);
  return k >= 0 ? families_[k].failures : 0;
}

bool SwitchMemory::refuses(const SwitchRequest& r) const {
  return options_.family_failures > 0 && familyFailures(r) >= options_.family_failures;
}

bool SwitchMemory::samePlacement(const Pose& a, const Pose& b) const {
  return (a.translation() - b.translation()).norm() <= options_.placement_translation &&
         rotationAngle(a.linear(), b.linear()) <= options_.placement_rotation;
}

void SwitchMemory::recordPlacement(const Pose& placement, PlacementFailure why, const CompositeConfig& from, int arm,
                                   const Eigen::VectorXd& to) {
  placements_.push_back({placement, why, from, arm, to});
}

bool SwitchMemory::knownDescentFailure(const Pose& placement, const CompositeConfig& from) const {
  for (const auto& p : placements_)
    if (p.why == PlacementFailure::Descent && samePlacement(p.pose, placement) &&
        jointDistance(p.from, from) <= options_.family_tolerance)
      return true;
  return false;
}

bool SwitchMemory::knownTransitFailure(const Pose& placement, const CompositeConfig& from, int arm,
                                       const Eigen::VectorXd& to) const {
  for (const auto& p : placements_)
    if (p.why == PlacementFailure::Transit && p.arm == arm && p.to.size() == to.size() &&
        samePlacement(p.pose, placement) && jointDistance(p.from, from) <= options_.family_tolerance &&
        (p.to - to).cwiseAbs().maxCoeff() <= options_.family_tolerance)
      return true;
  return false;
}

}  // namespace ikswitch
