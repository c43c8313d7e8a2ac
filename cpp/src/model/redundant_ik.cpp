#include "model/redundant_ik.hpp"

#include <cmath>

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
  // Refinement: at level L the centres of the 2^L sub-cells of each cell, odd
  // multiples of cell / 2^(L+1) from the cell's edge (never a centre of a coarser level).
  constexpr int kLevels = 4;
  std::string reason;
  for (int level = 1; level <= kLevels && cell_ > 0 && count == first; ++level) {
    const int parts = 1 << level;
    for (double centre : values_) {
      for (int k = 1; k < 2 * parts; k += 2) {
        const double v = centre - cell_ / 2 + k * cell_ / (2 * parts);
        auto s = makeAnalytic6(freezeJoint(geometry_, joint_, v), reason, false);
        if (!s) continue;
        raw.clear();
        s->solve(T, raw);
        expandBranches(raw, lo, hi, out, count, joint_, v);
      }
    }
  }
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
