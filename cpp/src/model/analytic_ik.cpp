#include "model/analytic_ik.hpp"

#include <random>

#include "model/opw_ik.hpp"
#include "model/pieper_ik.hpp"
#include "model/ur_ik.hpp"

namespace ikswitch::detail {
namespace {

// A solver of the reversed chain, answering for the chain itself.
class ReversedIk : public Analytic6 {
 public:
  explicit ReversedIk(std::shared_ptr<const Analytic6> inner) : inner_(std::move(inner)) {}
  void solve(const Pose& T, std::vector<Solution6>& out) const override {
    std::vector<Solution6> r;
    inner_->solve(T.inverse(), r);
    for (const auto& s : r) out.push_back({s[5], s[4], s[3], s[2], s[1], s[0]});
  }
  std::string family() const override { return inner_->family() + ", joint order reversed"; }

 private:
  std::shared_ptr<const Analytic6> inner_;
};

std::shared_ptr<const Analytic6> tryAll(const Chain6& c, std::string reasons[3]) {
  if (auto s = OpwIk::fromChain(c, reasons[0])) return s;
  if (auto s = UrIk::fromChain(c, reasons[1])) return s;
  if (auto s = PieperIk::fromChain(c, reasons[2])) return s;
  return nullptr;
}

// Does the solver re-find configurations of the chain? (FK of random angles, then IK.)
bool selfCheck(const Analytic6& s, const Chain6& c) {
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> u(-kPi, kPi);
  std::vector<Solution6> sols;
  for (int k = 0; k < 4; ++k) {
    Solution6 q;
    for (auto& v : q) v = u(rng);
    const Pose T = chainFk(c, q);
    sols.clear();
    s.solve(T, sols);
    bool found = false;
    for (const auto& x : sols) {
      double d = 0;
      for (int i = 0; i < 6; ++i) d = std::max(d, std::abs(wrapPi(x[i] - q[i])));
      found = found || d < 1e-6;
    }
    if (!found) return false;
  }
  return true;
}

}  // namespace

Pose chainFk(const Chain6& c, const Solution6& q) {
  Pose T = Pose::Identity();
  for (int i = 0; i < 6; ++i) T = T * screwMotion(c.w[i], c.p[i], q[i]);
  return T * c.M;
}

std::shared_ptr<const Analytic6> makeAnalytic6(const Chain6& chain, std::string& reason, bool self_check) {
  std::string direct[3], reversed[3];
  std::shared_ptr<const Analytic6> s = tryAll(chain, direct);
  if (!s) {
    const Chain6 rev = reverseChain(chain);
    if (auto r = tryAll(rev, reversed)) s = std::make_shared<ReversedIk>(r);
  }
  if (s && self_check && !selfCheck(*s, chain)) {
    reason = "the closed form of class '" + s->family() + "' failed its self-check on this chain";
    return nullptr;
  }
  if (s) {
    reason.clear();
    return s;
  }
  reason = "no closed form applies: not an ortho-parallel arm with a spherical wrist (" + direct[0] +
           "); not three parallel axes of the UR type (" + direct[1] +
           "); not a spherical wrist with two intersecting axes (" + direct[2] +
           "); nor any of these with the joint order reversed";
  return nullptr;
}

}  // namespace ikswitch::detail
