#include "ikswitch/stage1/global_path.hpp"

#include <algorithm>

namespace ikswitch {

PathPiece transferPiece(const CompositeConfig& from, const std::vector<CompositeConfig>& waypoints,
                        const std::vector<double>& times) {
  PathPiece m;
  m.configs.push_back(from);
  m.times.push_back(0.0);
  m.configs.insert(m.configs.end(), waypoints.begin(), waypoints.end());
  m.times.insert(m.times.end(), times.begin(), times.end());
  return m;
}

PathPiece switchPiece(const CompositeConfig& before, const CompositeConfig& after, const std::vector<int>& arms) {
  PathPiece m;
  m.is_switch = true;
  m.configs = {before, after};
  m.arms = arms;
  return m;
}

PathPiece reversed(const PathPiece& m) {
  PathPiece r = m;
  std::reverse(r.configs.begin(), r.configs.end());
  if (!m.is_switch) {
    const double T = m.times.back();
    for (size_t i = 0; i < m.times.size(); ++i) r.times[i] = T - m.times[m.times.size() - 1 - i];
  }
  return r;
}

std::vector<PathPiece> reversed(const std::vector<PathPiece>& pieces) {
  std::vector<PathPiece> out;
  out.reserve(pieces.size());
  for (auto it = pieces.rbegin(); it != pieces.rend(); ++it) out.push_back(reversed(*it));
  return out;
}

int countSwitches(const std::vector<PathPiece>& pieces) {
  int n = 0;
  for (const auto& m : pieces) n += m.is_switch;
  return n;
}

std::vector<int> differingArms(const CompositeConfig& a, const CompositeConfig& b, double tol) {
  std::vector<int> arms;
  for (size_t i = 0; i < a.q.size(); ++i)
    if ((a.q[i] - b.q[i]).cwiseAbs().maxCoeff() > tol) arms.push_back(static_cast<int>(i));
  return arms;
}

GlobalPath assembleGlobalPath(const std::vector<PathPiece>& pieces, const CompositeConfig& start) {
  GlobalPath g;
  g.transfers.push_back({start});
  g.times.push_back({0.0});
  for (const auto& m : pieces) {
    if (m.is_switch) {
      g.switches.push_back(SwitchRequest{m.arms, m.configs[0], m.configs[1]});
      g.transfers.push_back({m.configs[1]});
      g.times.push_back({0.0});
    } else {
      auto& t = g.transfers.back();
      auto& tt = g.times.back();
      const double t0 = tt.back();
      for (size_t i = 1; i < m.configs.size(); ++i) {  // configs[0] is where the last transfer ends
        t.push_back(m.configs[i]);
        tt.push_back(t0 + m.times[i]);
      }
    }
  }
  return g;
}

}  // namespace ikswitch
