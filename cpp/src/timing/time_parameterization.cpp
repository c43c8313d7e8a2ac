#include "ikswitch/timing/time_parameterization.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <memory>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

constexpr double kZeroLength = 1e-12;        // shorter segments are duplicates
constexpr int kSingleSegmentIntervals = 100; // grid of a path with one segment
const double kInf = std::numeric_limits<double>::infinity();

/// Arc length at each waypoint; degenerate segments add nothing.
std::vector<double> cumulativeLength(const Eigen::MatrixXd& W) {
  std::vector<double> cum(static_cast<size_t>(W.rows()), 0.0);
  for (Eigen::Index k = 0; k + 1 < W.rows(); ++k) {
    const double L = (W.row(k + 1) - W.row(k)).norm();
    cum[k + 1] = cum[k] + (L > kZeroLength ? L : 0.0);
  }
  return cum;
}

struct Affine {
  double offset, slope;  // offset + slope * x
  double at(double x) const { return offset + slope * x; }
};

/// The TOPP-RA steps as two-variable LPs in (x_i, u_i): constraints
/// lo <= a u + b x <= hi with lo <= 0 <= hi (so (0, 0) is feasible) and
/// 0 <= x <= xcap, kept as lower and upper bounds on u affine in x. All of a
/// step's constraints are fixed before the passes except the upper bound of
/// the transition, x + 2 u ds <= max K_{i+1}, which the calls pass as `extra`.
class Steps {
 public:
  /// Room for `steps` steps of at most `per_step` bounds on each side.
  Steps(size_t steps, size_t per_step) : lo_(new Affine[steps * per_step]), hi_(new Affine[steps * per_step]) {
    lo_start_.reserve(steps + 1);
    hi_start_.reserve(steps + 1);
    xcap_.reserve(steps + 1);
  }

  void begin(double xcap) {
    lo_start_.push_back(nlo_);
    hi_start_.push_back(nhi_);
    xcap_.push_back(xcap);
  }

  void add(double a, double b, double lo, double hi) {
    if (a == 0.0) {  // a bound on x alone
      double& cap = xcap_.back();
      if (b > 0.0 && hi < kInf) cap = std::min(cap, hi / b);
      if (b < 0.0 && lo > -kInf) cap = std::min(cap, lo / b);
      return;
    }
    const double inv = 1.0 / a, slope = -b * inv;
    const double from_lo = lo * inv, from_hi = hi * inv;
    if (a > 0.0) {
      if (lo > -kInf) lo_[nlo_++] = {from_lo, slope};
      if (hi < kInf) hi_[nhi_++] = {from_hi, slope};
    } else {
      if (hi < kInf) lo_[nlo_++] = {from_hi, slope};
      if (lo > -kInf) hi_[nhi_++] = {from_lo, slope};
    }
  }

  void finish() { begin(kInf); }

  /// Largest feasible x of step i. Eliminating u (Fourier-Motzkin) leaves
  /// "every lower bound below every upper bound": the largest x <= xcap with
  /// f(x) = max_p l_p(x) - min_q h_q(x) <= 0. f is convex piecewise linear and
  /// f(0) <= 0, so Newton's method from the right (x = xcap, or the crossing
  /// of the asymptotically steepest pair) reaches that root exactly in a few
  /// O(P + Q) iterations; the O(P Q) enumeration of pairs is the fallback.
  double maxX(size_t i, const Affine* extra) const {
    const Affine *l0 = lo_.get() + lo_start_[i], *l1 = lo_.get() + lo_start_[i + 1];
    const Affine *h0 = hi_.get() + hi_start_[i], *h1 = hi_.get() + hi_start_[i + 1];
    if (l0 == l1 || (h0 == h1 && !extra)) return std::max(xcap_[i], 0.0);
    double x = xcap_[i];
    if (!(x < kInf)) {  // start at the crossing of the asymptotically active pair
      const Affine* l = l0;
      for (const Affine* a = l0; a != l1; ++a)
        if (a->slope > l->slope) l = a;
      const Affine* h = extra ? extra : h0;
      for (const Affine* a = h0; a != h1; ++a)
        if (a->slope < h->slope) h = a;
      const double c = l->slope - h->slope;
      if (!(c > 0.0)) return kInf;  // f never grows: no bound
      x = (h->offset - l->offset) / c;
    }
    for (int iter = 0; iter < 64; ++iter) {
      double L = -kInf, H = kInf, gl = 0.0, gh = 0.0;
      for (const Affine* a = l0; a != l1; ++a) {
        const double v = a->at(x);
        if (v > L || (v == L && a->slope < gl)) L = v, gl = a->slope;
      }
      for (const Affine* a = h0; a != h1; ++a) {
        const double v = a->at(x);
        if (v < H || (v == H && a->slope > gh)) H = v, gh = a->slope;
      }
      if (extra) {
        const double v = extra->at(x);
        if (v < H || (v == H && extra->slope > gh)) H = v, gh = extra->slope;
      }
      const double f = L - H;
      if (f <= 1e-13 * (std::abs(L) + std::abs(H))) return std::max(x, 0.0);
      const double g = gl - gh;  // left derivative of f, > 0 right of the root
      if (!(g > 0.0)) break;
      x -= f / g;
    }
    x = xcap_[i];
    for (const Affine* l = l0; l != l1; ++l) {
      auto cut = [&](const Affine& h) {
        const double c = l->slope - h.slope;
        if (c > 0.0) x = std::min(x, (h.offset - l->offset) / c);
      };
      for (const Affine* h = h0; h != h1; ++h) cut(*h);
      if (extra) cut(*extra);
    }
    return std::max(x, 0.0);
  }

  /// Largest feasible u of step i at x (x in the controllable set).
  double maxU(size_t i, double x, const Affine* extra) const {
    double u = extra ? extra->at(x) : kInf;
    for (const Affine *a = hi_.get() + hi_start_[i], *h1 = hi_.get() + hi_start_[i + 1]; a != h1; ++a)
      u = std::min(u, a->at(x));
    return u;
  }

 private:
  std::unique_ptr<Affine[]> lo_, hi_;  // uninitialised storage
  size_t nlo_ = 0, nhi_ = 0;
  std::vector<size_t> lo_start_, hi_start_;
  std::vector<double> xcap_;
};

void checkLimits(const Eigen::VectorXd& lim, Eigen::Index n, const char* name) {
  if (lim.size() != n)
    throw InvalidInput(std::string("parameterizeTime: ") + name + " has " + std::to_string(lim.size()) +
                       " entries, the waypoints have " + std::to_string(n) + " columns");
  for (Eigen::Index j = 0; j < n; ++j)
    if (std::isnan(lim[j]) || lim[j] <= 0.0)
      throw InvalidInput(std::string("parameterizeTime: ") + name + "[" + std::to_string(j) +
                         "] must be > 0 (or +inf), got " + std::to_string(lim[j]));
}

void checkScale(double v, const char* name) {
  if (!std::isfinite(v) || v <= 0.0)
    throw InvalidInput(std::string("parameterizeTime: ") + name + " must be finite and > 0");
}

}  // namespace

// long: the TOPP-RA passes in one piece, kept whole until the timing stage (ikswitch.timing) replaces this file.
TimedPath parameterizeTime(const Eigen::MatrixXd& W, const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                           const TimeParameterizationOptions& opt) {
  const Eigen::Index m = W.rows(), n = W.cols();
  if (m < 1) throw InvalidInput("parameterizeTime: need at least one waypoint");
  if (!W.allFinite()) throw InvalidInput("parameterizeTime: waypoints must be finite");
  checkLimits(vmax, n, "vmax");
  checkLimits(amax, n, "amax");
  checkScale(opt.velocity_scale, "velocity_scale");
  checkScale(opt.acceleration_scale, "acceleration_scale");
  if (opt.grid_points_per_segment < 0 || opt.grid_points_per_segment > 100000)
    throw InvalidInput("parameterizeTime: grid_points_per_segment must be in [0, 100000]");
  const Eigen::VectorXd V = vmax * opt.velocity_scale, A = amax * opt.acceleration_scale;

  // Segments: unit tangents, velocity bound on x and acceleration bound on u.
  const std::vector<double> cum = cumulativeLength(W);
  std::vector<int> moving;  // non-degenerate segments
  for (Eigen::Index k = 0; k + 1 < m; ++k)
    if (cum[k + 1] > cum[k]) moving.push_back(static_cast<int>(k));
  const int segs = static_cast<int>(std::max<Eigen::Index>(m - 1, 0));
  Eigen::MatrixXd tangent = Eigen::MatrixXd::Zero(n, std::max(segs, 1));
  std::vector<double> seg_x(segs, kInf), seg_u(segs, kInf);
  for (int k : moving) {
    tangent.col(k) = (W.row(k + 1) - W.row(k)).transpose() / (cum[k + 1] - cum[k]);
    for (Eigen::Index j = 0; j < n; ++j) {
      const double t = std::abs(tangent(j, k));
      if (t == 0.0) continue;
      if (V[j] < kInf) seg_x[k] = std::min(seg_x[k], (V[j] / t) * (V[j] / t));
      if (A[j] < kInf) seg_u[k] = std::min(seg_u[k], A[j] / t);
    }
  }

  // Grid: per interval its segment and length; per waypoint its grid point.
  const int per_seg = (opt.grid_points_per_segment == 0 && moving.size() == 1) ? kSingleSegmentIntervals
                                                                                : opt.grid_points_per_segment + 1;
  std::vector<int> iseg;
  std::vector<double> ids, grid_s{0.0};
  std::vector<size_t> wp_grid(static_cast<size_t>(m), 0);
  for (Eigen::Index k = 0; k + 1 < m; ++k) {
    wp_grid[k + 1] = wp_grid[k];
    if (!(cum[k + 1] > cum[k])) continue;
    const double L = cum[k + 1] - cum[k];
    for (int r = 0; r < per_seg; ++r) {
      iseg.push_back(static_cast<int>(k));
      ids.push_back(L / per_seg);
      grid_s.push_back(r + 1 == per_seg ? cum[k + 1] : cum[k] + L * (r + 1) / per_seg);
    }
    wp_grid[k + 1] += per_seg;
  }
  const size_t N = ids.size();  // intervals; grid points 0..N

  TimedPath out;
  out.times.assign(static_cast<size_t>(m), 0.0);
  out.grid_s = grid_s;
  out.grid_sdot.assign(N + 1, 0.0);
  out.grid_times.assign(N + 1, 0.0);
  if (N == 0) {
    out.ok = true;
    return out;
  }

  // Velocity bound per grid point (both adjacent segments) and the discrete
  // curvature at corners.
  std::vector<double> xbar(N + 1, kInf);
  for (size_t i = 0; i <= N; ++i) {
    if (i > 0) xbar[i] = std::min(xbar[i], seg_x[iseg[i - 1]]);
    if (i < N) xbar[i] = std::min(xbar[i], seg_x[iseg[i]]);
  }
  Eigen::MatrixXd kappa = Eigen::MatrixXd::Zero(n, static_cast<Eigen::Index>(N + 1));
  std::vector<char> corner(N + 1, 0);
  if (opt.corner_acceleration) {
    for (size_t i = 1; i < N; ++i) {
      const int kin = iseg[i - 1], kout = iseg[i];
      if (kin == kout) continue;
      const double mean_len = 0.5 * ((cum[kin + 1] - cum[kin]) + (cum[kout + 1] - cum[kout]));
      kappa.col(i) = (tangent.col(kout) - tangent.col(kin)) / mean_len;
    }
    // Inside segments (refined grids) the curvature is interpolated between
    // the waypoints, as on the smooth path that the waypoints sample.
    for (size_t g0 = 0; g0 < N; g0 += per_seg) {
      const size_t g1 = g0 + per_seg;
      for (int r = 1; r < per_seg; ++r)
        kappa.col(g0 + r) = (1.0 - double(r) / per_seg) * kappa.col(g0) + (double(r) / per_seg) * kappa.col(g1);
    }
    for (size_t i = 0; i <= N; ++i) corner[i] = kappa.col(i).cwiseAbs().maxCoeff() > 0.0;
  }

  // The steps' constraints: the velocity bound at grid point i, u in
  // [-umax, umax], x_{i+1} = x + 2 u ds >= 0, and the corner terms at both ends.
  Steps steps(N, 2 + (opt.corner_acceleration ? 2 * static_cast<size_t>(n) : 0));
  for (size_t i = 0; i < N; ++i) {
    const double ds = ids[i];
    const int k = iseg[i];
    steps.begin(xbar[i]);
    if (seg_u[k] < kInf) steps.add(1.0, 0.0, -seg_u[k], seg_u[k]);
    steps.add(2.0 * ds, 1.0, 0.0, kInf);
    for (size_t e = i; e <= i + 1; ++e) {
      if (!corner[e]) continue;
      // At the start point: q'_j u + kappa_j x; at the end point: q'_j u + kappa_j (x + 2 u ds).
      // A joint's constraint is redundant if |q'_j| umax + |kappa_j| xbar_e <= amax_j
      // (|u| <= umax, and x at that point is within its velocity bound).
      const double shift = e == i ? 0.0 : 2.0 * ds;
      for (Eigen::Index j = 0; j < n; ++j) {
        const double t = tangent(j, k), c = kappa(j, e);
        if (!(A[j] < kInf) || std::abs(t) * seg_u[k] + std::abs(c) * xbar[e] <= A[j]) continue;
        steps.add(t + shift * c, c, -A[j], A[j]);
      }
    }
  }
  steps.finish();
  // The transition's upper bound u <= (max K_{i+1} - x) / (2 ds), if finite.
  auto transition = [&](size_t i, double k_next, Affine& a) -> const Affine* {
    if (!(k_next < kInf)) return nullptr;
    a = {k_next / (2.0 * ids[i]), -1.0 / (2.0 * ids[i])};
    return &a;
  };

  // Backward pass: controllable sets K_i = [0, kmax_i], K_N = {0}.
  std::vector<double> kmax(N + 1, 0.0);
  Affine tr;
  for (size_t i = N; i-- > 0;) kmax[i] = std::min(xbar[i], steps.maxX(i, transition(i, kmax[i + 1], tr)));

  // Forward pass from rest: greedy largest u keeping x_{i+1} in K_{i+1}.
  std::vector<double> x(N + 1, 0.0);
  for (size_t i = 0; i < N; ++i) {
    const double u = steps.maxU(i, x[i], transition(i, kmax[i + 1], tr));
    double next = u < kInf ? x[i] + 2.0 * ids[i] * u : kInf;
    if (std::isnan(next)) next = kmax[i + 1];
    x[i + 1] = std::clamp(next, 0.0, kmax[i + 1]);
  }
  x[N] = 0.0;

  for (size_t i = 0; i <= N; ++i) out.grid_sdot[i] = std::sqrt(x[i]);
  for (size_t i = 0; i < N; ++i) {
    const double speed = out.grid_sdot[i] + out.grid_sdot[i + 1];
    // An interval whose ends are (almost) at rest, e.g. two sharp corners in a
    // row, takes at most the rest-to-rest bang-bang time 2 sqrt(ds / u_max) with
    // the interval's tangent: without this cap dt = 2 ds / speed blows up.
    size_t k = 0;
    while (k + 1 < static_cast<size_t>(m) && wp_grid[k + 1] <= i) ++k;
    const Eigen::VectorXd t = (W.row(std::min<Eigen::Index>(k + 1, m - 1)) - W.row(k)).transpose();
    const double len = t.norm();
    double umax = std::numeric_limits<double>::infinity();
    for (Eigen::Index j = 0; j < t.size() && len > 0; ++j)
      if (std::abs(t[j]) > 1e-15 && std::isfinite(A[j])) umax = std::min(umax, A[j] * len / std::abs(t[j]));
    const double bang = umax < std::numeric_limits<double>::infinity() ? 2.0 * std::sqrt(ids[i] / umax)
                                                                      : std::numeric_limits<double>::infinity();
    const double dt = speed > 0.0 ? std::min(2.0 * ids[i] / speed, bang) : bang;
    if (!std::isfinite(dt)) {
      out.reason = "parameterizeTime: zero path speed on grid interval " + std::to_string(i);
      return out;
    }
    out.grid_times[i + 1] = out.grid_times[i] + dt;
  }
  for (Eigen::Index k = 0; k < m; ++k) out.times[k] = out.grid_times[wp_grid[k]];
  if (!std::isfinite(out.grid_times[N])) {
    out.reason = "parameterizeTime: non-finite duration";
    return out;
  }
  out.ok = true;
  return out;
}

TimedTrajectory::TimedTrajectory(const Eigen::MatrixXd& waypoints, const TimedPath& path)
    : waypoints_(waypoints), cum_(cumulativeLength(waypoints)) {
  const Eigen::Index m = waypoints.rows();
  if (m < 1) throw InvalidInput("TimedTrajectory: need at least one waypoint");
  if (!waypoints.allFinite()) throw InvalidInput("TimedTrajectory: waypoints must be finite");
  if (!path.ok) throw InvalidInput("TimedTrajectory: the timed path is not ok: " + path.reason);
  if (path.times.size() != static_cast<size_t>(m))
    throw InvalidInput("TimedTrajectory: " + std::to_string(path.times.size()) + " times for " + std::to_string(m) +
                       " waypoints");
  if (!path.grid_s.empty()) {
    if (path.grid_sdot.size() != path.grid_s.size() || path.grid_times.size() != path.grid_s.size())
      throw InvalidInput("TimedTrajectory: grid_s, grid_sdot and grid_times differ in size");
    s_ = path.grid_s;
    v_ = path.grid_sdot;
    t_ = path.grid_times;
  } else {  // one constant-acceleration piece per segment, from the times
    s_.push_back(cum_[0]);
    t_.push_back(path.times[0]);
    v_.push_back(0.0);
    for (Eigen::Index k = 0; k + 1 < m; ++k) {
      if (!(cum_[k + 1] > cum_[k])) continue;
      const double dt = path.times[k + 1] - path.times[k];
      if (!(dt > 0.0)) throw InvalidInput("TimedTrajectory: times must increase along moving segments");
      s_.push_back(cum_[k + 1]);
      t_.push_back(path.times[k + 1]);
      v_.push_back(std::max(0.0, 2.0 * (cum_[k + 1] - cum_[k]) / dt - v_.back()));
    }
  }
  const double total = cum_.back();
  if (std::abs(s_.back() - total) > 1e-9 * (1.0 + total) || std::abs(s_.front()) > 1e-9 * (1.0 + total))
    throw InvalidInput("TimedTrajectory: the timed path does not belong to these waypoints (arc length differs)");
  for (size_t i = 0; i + 1 < s_.size(); ++i) {
    const double dt = t_[i + 1] - t_[i];
    if (!(dt >= 0.0) || !(s_[i + 1] >= s_[i]))
      throw InvalidInput("TimedTrajectory: grid times and path parameter must be non-decreasing");
    a_.push_back(dt > 0.0 ? (v_[i + 1] - v_[i]) / dt : 0.0);
    const double mid = 0.5 * (s_[i] + s_[i + 1]);
    const long k = static_cast<long>(std::upper_bound(cum_.begin(), cum_.end(), mid) - cum_.begin()) - 1;
    seg_.push_back(static_cast<int>(std::clamp<long>(k, 0, std::max<long>(0, static_cast<long>(m) - 2))));
  }
}

double TimedTrajectory::duration() const { return t_.back() - t_.front(); }

TrajectorySample TimedTrajectory::sample(double t) const {
  if (std::isnan(t)) throw InvalidInput("TimedTrajectory::sample: t is NaN");
  const Eigen::Index n = waypoints_.cols();
  TrajectorySample out{waypoints_.row(waypoints_.rows() - 1).transpose(), Eigen::VectorXd::Zero(n),
                       Eigen::VectorXd::Zero(n)};
  if (!(duration() > 0.0)) return out;  // no motion (or instantaneous): the final waypoint at rest
  t = std::clamp(t + t_.front(), t_.front(), t_.back());
  // The interval with t_i <= t < t_{i+1} (zero-duration intervals never match),
  // at the end the last one with positive duration.
  long i = static_cast<long>(std::upper_bound(t_.begin(), t_.end(), t) - t_.begin()) - 1;
  i = std::min<long>(i, static_cast<long>(a_.size()) - 1);
  while (i > 0 && !(t_[i + 1] > t_[i])) --i;
  const double tau = t - t_[i];
  const double ds = std::clamp(v_[i] * tau + 0.5 * a_[i] * tau * tau, 0.0, s_[i + 1] - s_[i]);
  const double sd = std::max(0.0, v_[i] + a_[i] * tau);
  const int k = seg_[i];
  const double L = cum_[k + 1] - cum_[k];
  const Eigen::VectorXd dq = (waypoints_.row(k + 1) - waypoints_.row(k)).transpose();
  const double frac = L > 0.0 ? std::clamp((s_[i] + ds - cum_[k]) / L, 0.0, 1.0) : 1.0;
  out.q = waypoints_.row(k).transpose() + frac * dq;
  if (L > 0.0) {
    out.qd = dq * (sd / L);
    out.qdd = dq * (a_[i] / L);
  }
  return out;
}

double finiteDifferenceAccelerationRatio(const Eigen::MatrixXd& W, const std::vector<double>& t,
                                         const Eigen::VectorXd& amax) {
  if (static_cast<Eigen::Index>(t.size()) != W.rows() || amax.size() != W.cols())
    throw InvalidInput("finiteDifferenceAccelerationRatio: sizes of waypoints, times and limits differ");
  // Distinct times only: duplicate waypoints share their time.
  std::vector<int> keep;
  for (int k = 0; k < static_cast<int>(t.size()); ++k)
    if (keep.empty() || t[k] > t[keep.back()]) keep.push_back(k);
  double ratio = 0.0;
  for (size_t j = 1; j + 1 < keep.size(); ++j) {
    const int a = keep[j - 1], b = keep[j], c = keep[j + 1];
    const Eigen::VectorXd v0 = (W.row(b) - W.row(a)).transpose() / (t[b] - t[a]);
    const Eigen::VectorXd v1 = (W.row(c) - W.row(b)).transpose() / (t[c] - t[b]);
    const Eigen::VectorXd acc = (v1 - v0) / (0.5 * (t[c] - t[a]));
    for (Eigen::Index i = 0; i < acc.size(); ++i)
      if (std::isfinite(amax[i])) ratio = std::max(ratio, std::abs(acc[i]) / amax[i]);
  }
  return ratio;
}

TimedPath parameterizeTimeForWaypoints(const Eigen::MatrixXd& W, const Eigen::VectorXd& vmax,
                                       const Eigen::VectorXd& amax, const TimeParameterizationOptions& options) {
  TimeParameterizationOptions o = options;
  TimedPath p = parameterizeTime(W, vmax, amax, o);
  const double target = options.acceleration_scale;
  for (int round = 0; round < 4 && p.ok; ++round) {
    const double r = finiteDifferenceAccelerationRatio(W, p.times, amax) / target;
    if (r <= 1.0) return p;
    o.acceleration_scale *= 0.99 / r;  // accelerations scale about linearly with it
    p = parameterizeTime(W, vmax, amax, o);
  }
  if (!p.ok) return p;
  const double r = finiteDifferenceAccelerationRatio(W, p.times, amax) / target;
  if (r > 1.0) {  // uniform stretch by c: velocities / c, accelerations / c^2
    const double c = std::sqrt(r) * 1.001;
    for (double& x : p.times) x *= c;
    for (double& x : p.grid_times) x *= c;
    for (double& x : p.grid_sdot) x /= c;
  }
  return p;
}

}  // namespace ikswitch
