#include "ikswitch/timing/time_law.hpp"

#include <algorithm>
#include <cmath>

namespace ikswitch {

PieceLaw::PieceLaw(std::vector<double> t, std::vector<double> s, std::vector<double> sd, double window)
    : t_(std::move(t)), s_(std::move(s)), sd_(std::move(sd)), window_(window) {
  const size_t n = t_.size();
  u_.resize(n - 1);
  S_.assign(n, 0.0);
  for (size_t i = 0; i + 1 < n; ++i) {
    const double dt = t_[i + 1] - t_[i];
    u_[i] = (sd_[i + 1] - sd_[i]) / (dt > 0 ? dt : 1.0);  // constant s'' on each interval
    S_[i + 1] = S_[i] + s_[i] * dt + sd_[i] * dt * dt / 2 + u_[i] * dt * dt * dt / 6;  // integral of s
  }
  s0_ = s_.front();
  s1_ = s_.back();
  T_ = t_.back();
}

void PieceLaw::raw(double t, double& s, double& sd, double& S) const {
  if (t < 0) {  // at rest before the piece
    s = s0_;
    sd = 0.0;
    S = s0_ * t;
    return;
  }
  if (t > T_) {  // and after it
    s = s1_;
    sd = 0.0;
    S = S_.back() + s1_ * (t - T_);
    return;
  }
  const int last = static_cast<int>(t_.size()) - 2;
  const int j = std::clamp(static_cast<int>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1, 0, last);
  const double tau = t - t_[j];
  s = s_[j] + sd_[j] * tau + 0.5 * u_[j] * tau * tau;
  sd = sd_[j] + u_[j] * tau;
  S = S_[j] + s_[j] * tau + sd_[j] * tau * tau / 2 + u_[j] * tau * tau * tau / 6;
}

void PieceLaw::operator()(double t, double& s, double& sd, double& sdd) const {
  const double k = stretch, w = window_;
  const double tl = std::clamp(t / k, 0.0, T_ + w);
  double sa, sda, Sa, sb, sdb, Sb;
  raw(tl, sa, sda, Sa);
  raw(tl - w, sb, sdb, Sb);
  s = std::clamp((Sa - Sb) / w, s0_, s1_);
  sd = (sa - sb) / (w * k);
  sdd = (sda - sdb) / (w * k * k);
}

std::vector<double> toppGrid(const JointPath& path, const TimeLawOptions& o, std::vector<int>& interval_piece) {
  const int M = path.numIntervals(), n = path.dof();
  std::vector<double> density(M);
  std::vector<double> q2s(n), q2e(n);
  for (int k = 0; k < M; ++k) {
    path.curvature(k, false, q2s.data());
    path.curvature(k, true, q2e.data());
    double bend = 0.0;
    for (int j = 0; j < n; ++j) bend = std::max({bend, std::abs(q2s[j]), std::abs(q2e[j])});
    density[k] = std::max(1.0 / o.grid_step, bend / o.curve_turn);  // grid intervals per unit of s
  }
  const auto& stops = path.stops();
  std::vector<double> grid{stops.front()};
  interval_piece.clear();
  for (int p = 0; p < path.numPieces(); ++p) {
    const double a = stops[p], b = stops[p + 1];
    std::vector<double> x{a}, units{0.0};
    for (int k = path.firstInterval(p); k <= path.lastInterval(p); ++k) {
      x.push_back(path.intervalEnd(k));
      units.push_back(units.back() + density[k] * (path.intervalEnd(k) - path.origin(k)));
    }
    const double U = units.back();
    const int m = std::clamp(static_cast<int>(std::ceil(U)), o.min_intervals, o.max_intervals);
    // m equal steps of `units`, mapped back to s (linear between the breakpoints)
    size_t seg = 0;
    for (int i = 1; i <= m; ++i) {
      double s;
      if (i == m) {
        s = b;
      } else {
        const double u = U * i / m;
        while (seg + 2 < units.size() && units[seg + 1] < u) ++seg;
        const double du = units[seg + 1] - units[seg];
        s = du > 0 ? x[seg] + (u - units[seg]) / du * (x[seg + 1] - x[seg]) : x[seg + 1];
      }
      grid.push_back(s);
      interval_piece.push_back(p);
    }
  }
  return grid;
}

}  // namespace ikswitch
