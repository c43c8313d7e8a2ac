#include "model/redundant_ik.hpp"

#include <algorithm>
#include <cmath>
#include <limits>

#include "model/analytic_ik.hpp"

namespace ikswitch::detail {

bool RedundantIk::closedFormWhenHeld(const ChainGeometry& g, int joint, const std::vector<double>& values, double lo,
                                     double hi, std::string& why) {
  std::vector<double> probe = values;
  if (!std::isfinite(lo) || !std::isfinite(hi)) {
    lo = -kPi;
    hi = kPi;
  }
  probe.push_back(lo + 0.3137 * (hi - lo));  // two values off any grid
  probe.push_back(lo + 0.7071 * (hi - lo));
  std::string family;
  for (double v : probe) {
    std::string reason;
    auto s = makeAnalytic6(freezeJoint(g, joint, v), reason);
    if (!s) {
      why = reason;
      return false;
    }
    if (family.empty()) family = s->family();
  }
  why = family;
  return true;
}

RedundantIk::RedundantIk(const std::vector<ArmJoint>& joints, const Pose& tip_offset, int joint,
                         std::vector<double> values, double cell)
    : joints_(joints), tip_offset_(tip_offset), joint_(joint), values_(std::move(values)), cell_(cell) {
  geometry_ = chainGeometry(joints, tip_offset);
  bool prismatic = false;
  for (const auto& j : joints) prismatic = prismatic || j.prismatic;
  analytic_ = !prismatic;
  std::string family;
  for (double v : values_) {
    numeric_.push_back(std::make_shared<NumericIk>(joints, tip_offset, joint, v));
    std::string reason;
    std::shared_ptr<const Analytic6> s = prismatic ? nullptr : makeAnalytic6(freezeJoint(geometry_, joint, v), reason);
    if (!s && analytic_) {
      analytic_ = false;
      description_ = reason;
    }
    if (s && family.empty()) family = s->family();
    solvers_.push_back(std::move(s));
  }
  if (prismatic) description_ = "the chain has a prismatic joint";
  if (analytic_) description_ = family;
  // Refinement: at level L the centres of the 2^L sub-cells of each cell, odd
  // multiples of cell / 2^(L+1) from the cell's edge (never a centre of a coarser level).
  constexpr int kLevels = 4;
  for (int level = 1; level <= kLevels && cell_ > 0 && analytic_; ++level) {
    const int parts = 1 << level;
    refined_.emplace_back();
    for (double centre : values_) {
      for (int k = 1; k < 2 * parts; k += 2) {
        const double v = centre - cell_ / 2 + k * cell_ / (2 * parts);
        std::string reason;
        if (auto s = makeAnalytic6(freezeJoint(geometry_, joint_, v), reason, false))
          refined_.back().push_back({v, std::move(s)});
      }
    }
  }
}

void RedundantIk::solveAnalytic(const Pose& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                                std::vector<Eigen::VectorXd>& out, size_t& count) const {
  std::vector<Solution6> raw;
  raw.reserve(16);
  const size_t first = count;
  for (size_t k = 0; k < values_.size(); ++k) {
    raw.clear();
    solvers_[k]->solve(T, raw);
    expandBranches(raw, lo, hi, out, count, joint_, values_[k]);
  }
  if (count == first) solveRefined(T, lo, hi, out, count);
}

void RedundantIk::solveRefined(const Pose& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                               std::vector<Eigen::VectorXd>& out, size_t& count) const {
  // The refinement (built in the constructor), level by level until one gives a solution.
  const size_t first = count;
  std::vector<Solution6> raw;
  raw.reserve(16);
  for (size_t level = 0; level < refined_.size() && count == first; ++level) {
    for (const Refined& r : refined_[level]) {
      raw.clear();
      r.solver->solve(T, raw);
      expandBranches(raw, lo, hi, out, count, joint_, r.value);
    }
  }
}

bool RedundantIk::solveNearest(const Pose& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                               const Eigen::VectorXd& from, Eigen::VectorXd& best) const {
  const double f = from[joint_];
  std::vector<size_t> order(values_.size());
  for (size_t k = 0; k < order.size(); ++k) order[k] = k;
  std::stable_sort(order.begin(), order.end(),
                   [&](size_t a, size_t b) { return std::abs(values_[a] - f) < std::abs(values_[b] - f); });
  // (distance, value index, position in its list): the least is what a scan of the
  // whole list in its order (values in order, each value's branches in order) keeps.
  double best_d = std::numeric_limits<double>::infinity();
  size_t best_k = 0, best_i = 0;
  bool found = false;
  std::vector<Solution6> raw;
  raw.reserve(16);
  std::vector<Eigen::VectorXd> sols;
  for (size_t k : order) {
    if (std::abs(values_[k] - f) > best_d) break;  // every later value is farther still
    raw.clear();
    solvers_[k]->solve(T, raw);
    size_t count = 0;
    expandBranches(raw, lo, hi, sols, count, joint_, values_[k]);
    for (size_t i = 0; i < count; ++i) {
      const double d = (sols[i] - from).cwiseAbs().maxCoeff();
      if (d < best_d || (d == best_d && (k < best_k || (k == best_k && i < best_i)))) {
        best_d = d;
        best_k = k;
        best_i = i;
        best = sols[i];
        found = true;
      }
    }
  }
  if (found) return true;
  // No value has a solution (each was solved above): solveAnalytic's refinement, in its order.
  size_t count = 0;
  solveRefined(T, lo, hi, sols, count);
  for (size_t i = 0; i < count; ++i) {
    const double d = (sols[i] - from).cwiseAbs().maxCoeff();
    if (d < best_d) {
      best_d = d;
      best = sols[i];
      found = true;
    }
  }
  return found;
}

void RedundantIk::solveAt(const Arm& arm, const Pose& T, double value, int restarts, unsigned seed,
                          std::vector<Eigen::VectorXd>& out) const {
  std::string reason;
  std::shared_ptr<const Analytic6> s = analytic_ ? makeAnalytic6(freezeJoint(geometry_, joint_, value), reason) : nullptr;
  if (s) {
    std::vector<Solution6> raw;
    s->solve(T, raw);
    size_t count = out.size();
    expandBranches(raw, arm.lower(), arm.upper(), out, count, joint_, value);
    return;
  }
  const NumericIk numeric(joints_, tip_offset_, joint_, value);
  auto sols = numeric.solve(arm, T, restarts, seed);
  out.insert(out.end(), sols.begin(), sols.end());
}

void RedundantIk::solveNumeric(const Arm& arm, const Pose& T, int restarts, unsigned seed,
                               std::vector<Eigen::VectorXd>& out) const {
  for (size_t k = 0; k < values_.size(); ++k) {
    auto sols = numeric_[k]->solve(arm, T, restarts, seed + static_cast<unsigned>(k));
    out.insert(out.end(), sols.begin(), sols.end());
  }
}

}  // namespace ikswitch::detail
