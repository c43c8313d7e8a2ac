#include "ikswitch/timing/joint_path.hpp"

#include <algorithm>
#include <cmath>
#include <map>
#include <numeric>
#include <string>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;

// Solves the tridiagonal system (sub dl, diagonal d, super du; n >= 2) for every
// column of b, with partial pivoting (the algorithm of LAPACK's dgtsv): the not-a-knot
// rows of a spline are not diagonally dominant. Written out: the systems are small
// and Eigen has no banded solver.
void solveTridiagonal(std::vector<double> dl, std::vector<double> d, std::vector<double> du, RowMatrix& b) {
  const int n = static_cast<int>(d.size());
  for (int i = 0; i + 1 < n; ++i) {
    if (std::abs(d[i]) >= std::abs(dl[i])) {
      const double fact = dl[i] / d[i];
      d[i + 1] -= fact * du[i];
      b.row(i + 1) -= fact * b.row(i);
      dl[i] = 0.0;
    } else {  // interchange rows i and i + 1
      const double fact = d[i] / dl[i];
      d[i] = dl[i];
      const double temp = d[i + 1];
      d[i + 1] = du[i] - fact * temp;
      if (i + 2 < n) {
        dl[i] = du[i + 1];
        du[i + 1] = -fact * dl[i];
      }
      du[i] = temp;
      const Eigen::RowVectorXd bi = b.row(i);
      b.row(i) = b.row(i + 1);
      b.row(i + 1) = bi - fact * b.row(i + 1);
    }
  }
  b.row(n - 1) /= d[n - 1];
  b.row(n - 2) = (b.row(n - 2) - du[n - 2] * b.row(n - 1)) / d[n - 2];
  for (int i = n - 3; i >= 0; --i) b.row(i) = (b.row(i) - du[i] * b.row(i + 1) - dl[i] * b.row(i + 2)) / d[i];
}

// The cubic spline through (x, Y) (m >= 2 points; not-a-knot ends, a line through 2
// points, the parabola through 3): per interval the coefficients of (s - x_i)^3 .. ^0.
struct Spline {
  RowMatrix c3, c2, c1, c0;
};

Spline fitSpline(const std::vector<double>& x, const RowMatrix& Y) {
  const int m = static_cast<int>(x.size()), n = static_cast<int>(Y.cols());
  std::vector<double> dx(m - 1);
  for (int i = 0; i + 1 < m; ++i) dx[i] = x[i + 1] - x[i];
  RowMatrix slope(m - 1, n);
  for (int i = 0; i + 1 < m; ++i) slope.row(i) = (Y.row(i + 1) - Y.row(i)) / dx[i];
  RowMatrix d(m, n);
  if (m == 2) {
    d.row(0) = d.row(1) = slope.row(0);
  } else if (m == 3) {
    const Eigen::RowVectorXd a = (slope.row(1) - slope.row(0)) / (x[2] - x[0]);
    d.row(0) = slope.row(0) - a * dx[0];
    d.row(1) = slope.row(0) + a * dx[0];
    d.row(2) = slope.row(1) + a * dx[1];
  } else {
    std::vector<double> dl(m - 1), diag(m), du(m - 1);
    const double d0 = x[2] - x[0], d1 = x[m - 1] - x[m - 3];
    diag[0] = dx[1];
    du[0] = d0;
    d.row(0) = ((dx[0] + 2 * d0) * dx[1] * slope.row(0) + dx[0] * dx[0] * slope.row(1)) / d0;
    for (int i = 1; i + 1 < m; ++i) {
      dl[i - 1] = dx[i];
      diag[i] = 2 * (dx[i - 1] + dx[i]);
      du[i] = dx[i - 1];
      d.row(i) = 3 * (dx[i] * slope.row(i - 1) + dx[i - 1] * slope.row(i));
    }
    dl[m - 2] = d1;
    diag[m - 1] = dx[m - 3];
    d.row(m - 1) =
        (dx[m - 2] * dx[m - 2] * slope.row(m - 3) + (2 * d1 + dx[m - 2]) * dx[m - 3] * slope.row(m - 2)) / d1;
    solveTridiagonal(dl, diag, du, d);
  }
  Spline s{RowMatrix(m - 1, n), RowMatrix(m - 1, n), RowMatrix(m - 1, n), RowMatrix(m - 1, n)};
  for (int i = 0; i + 1 < m; ++i) {
    const Eigen::RowVectorXd t = (d.row(i) + d.row(i + 1) - 2 * slope.row(i)) / dx[i];
    s.c3.row(i) = t / dx[i];
    s.c2.row(i) = (slope.row(i) - d.row(i)) / dx[i] - t;
    s.c1.row(i) = d.row(i);
    s.c0.row(i) = Y.row(i);
  }
  return s;
}

// Value of the spline (breakpoints x) at s: the interval of s (the first or the
// last beyond the ends), evaluated by Horner's rule.
Eigen::RowVectorXd splineValue(const std::vector<double>& x, const Spline& sp, double s) {
  const int last = static_cast<int>(x.size()) - 2;
  const int i = std::clamp(static_cast<int>(std::upper_bound(x.begin(), x.end(), s) - x.begin()) - 1, 0, last);
  const double h = s - x[i];
  return ((sp.c3.row(i) * h + sp.c2.row(i)) * h + sp.c1.row(i)) * h + sp.c0.row(i);
}

// The turn at row k of P: the angle between the chords prev -> k and k -> next (0
// where either is empty).
template <class Rows>
double turnAt(const Rows& P, int prev, int k, int next) {
  const Eigen::RowVectorXd a = P.row(k) - P.row(prev), b = P.row(next) - P.row(k);
  const double norms = a.norm() * b.norm();
  return norms > 0 ? std::acos(std::clamp(a.dot(b) / norms, -1.0, 1.0)) : 0.0;
}

}  // namespace

struct JointPath::Fit {
  std::vector<double> x;  // breakpoints
  Spline spline;
};

JointPath::JointPath(const Eigen::MatrixXd& waypoints, const JointPathOptions& options, const Eigen::VectorXd& lower,
                     const Eigen::VectorXd& upper)
    : options_(options), lower_(lower), upper_(upper) {
  if (waypoints.rows() < 1 || waypoints.cols() < 1)
    throw InvalidInput("joint path: expected at least one waypoint of one joint");
  if (!waypoints.allFinite()) throw InvalidInput("joint path: the waypoints hold NaN or infinite values");
  const Eigen::Index n = waypoints.cols();
  if (lower.size() != upper.size() || (lower.size() != 0 && lower.size() != n))
    throw InvalidInput("joint path: expected no joint limits or a lower and an upper limit per joint (" +
                       std::to_string(n) + ")");
  if (lower.size() && !(lower.array() <= upper.array()).all())
    throw InvalidInput("joint path: every lower joint limit must be at most its upper limit (NaN is neither)");
  if (!(options.limit_margin >= 0)) throw InvalidInput("joint path: limit_margin must be >= 0");
  start_ = waypoints.row(0).transpose();
  stops_ = {0.0};
  Eigen::MatrixXd W = waypoints;
  if (lower.size())
    for (Eigen::Index j = 0; j < n; ++j) {
      // the margin, or the middle of a range narrower than twice the margin
      const double lo = std::min(lower[j] + options.limit_margin, 0.5 * (lower[j] + upper[j]));
      const double hi = std::max(upper[j] - options.limit_margin, 0.5 * (lower[j] + upper[j]));
      for (Eigen::Index r = 1; r + 1 < W.rows(); ++r) W(r, j) = std::clamp(W(r, j), lo, hi);
    }
  mergeWaypoints(W);
  if (P_.rows() < 2) return;
  measureTurns();
  storePieces(fitPieces(cornerStops()));
}

void JointPath::mergeWaypoints(const Eigen::MatrixXd& W) {
  std::vector<int> keep{0};
  for (int r = 1; r < W.rows(); ++r)
    if ((W.row(r) - W.row(r - 1)).norm() > 1e-12) keep.push_back(r);
  if (keep.size() < 2) return;
  const int m = static_cast<int>(keep.size());
  P_.resize(m, W.cols());
  for (int k = 0; k < m; ++k) P_.row(k) = W.row(keep[k]);
  c_.assign(m, 0.0);
  for (int k = 1; k < m; ++k) c_[k] = c_[k - 1] + (P_.row(k) - P_.row(k - 1)).norm();
}

void JointPath::measureTurns() {
  // The turn at each waypoint between the chord from the last waypoint at least a
  // window before it and the chord to the first one at least a window after it.
  const int m = static_cast<int>(P_.rows());
  const double window = options_.corner_window;
  ang_.assign(m, 0.0);
  for (int k = 0; k < m; ++k) {
    const int prev = static_cast<int>(std::upper_bound(c_.begin(), c_.end(), c_[k] - window) - c_.begin()) - 1;
    const int next = static_cast<int>(std::lower_bound(c_.begin(), c_.end(), c_[k] + window) - c_.begin());
    if (prev < 0 || next >= m || prev >= k || next <= k) continue;
    ang_[k] = turnAt(P_, prev, k, next);
  }
}

std::vector<int> JointPath::cornerStops() const {
  // Corners: the sharpest turns first, each at least a window from the ones taken.
  const int m = static_cast<int>(P_.rows());
  std::vector<int> order(m);
  std::iota(order.begin(), order.end(), 0);
  std::stable_sort(order.begin(), order.end(), [&](int a, int b) { return ang_[a] > ang_[b]; });
  // A turn within a window of a sharper one is the same corner, unless it is sharp
  // between its own neighbours too and at least min_spacing from every corner taken
  // (a shorter piece would be noise): two corners closer than a window (a lift from
  // a placement reverses straight up and turns into the tree's path a few
  // millimetres on; splined through, the second turn took the object 2 mm back
  // towards the support it had left, ur5_trio seed 11).
  auto local_turn = [&](int k) { return k > 0 && k + 1 < m ? turnAt(P_, k - 1, k, k + 1) : 0.0; };
  std::vector<int> corners;
  for (int j : order) {
    if (ang_[j] <= options_.corner_angle) break;
    bool apart = true, spaced = c_[j] >= options_.min_spacing && c_.back() - c_[j] >= options_.min_spacing;
    for (int i : corners) {
      apart = apart && std::abs(c_[j] - c_[i]) >= options_.corner_window;
      spaced = spaced && std::abs(c_[j] - c_[i]) >= options_.min_spacing;
    }
    if (apart || (spaced && local_turn(j) > options_.corner_angle)) corners.push_back(j);
  }
  std::vector<int> stops{0, m - 1};
  stops.insert(stops.end(), corners.begin(), corners.end());
  std::sort(stops.begin(), stops.end());
  stops.erase(std::unique(stops.begin(), stops.end()), stops.end());
  return stops;
}

JointPath::Fits JointPath::fitPieces(const std::vector<int>& stops) const {
  // A spline per piece; a piece that strays gets a stop at its sharpest waypoint,
  // and only its two halves are fitted again.
  Fits fitted;
  std::vector<std::pair<int, int>> todo;
  for (size_t k = 0; k + 1 < stops.size(); ++k) todo.emplace_back(stops[k], stops[k + 1]);
  while (!todo.empty()) {
    const auto [a, b] = todo.back();
    todo.pop_back();
    int split = -1;
    Fit fit = fitPiece(a, b, &split);
    if (split < 0) {
      fitted.emplace(a, std::make_pair(b, std::move(fit)));
    } else {
      todo.emplace_back(a, split);
      todo.emplace_back(split, b);
    }
  }
  return fitted;
}

void JointPath::storePieces(const Fits& fitted) {
  const int m = static_cast<int>(P_.rows()), n = static_cast<int>(P_.cols());
  int M = 0;
  for (const auto& [a, f] : fitted) M += static_cast<int>(f.second.x.size()) - 1;
  c3_.resize(M, n);
  c2_.resize(M, n);
  c1_.resize(M, n);
  c0_.resize(M, n);
  stops_.clear();
  int k = 0;
  for (const auto& [a, f] : fitted) {
    const auto& fit = f.second;
    const int cnt = static_cast<int>(fit.x.size()) - 1;
    first_.push_back(k);
    last_.push_back(k + cnt - 1);
    c3_.middleRows(k, cnt) = fit.spline.c3;
    c2_.middleRows(k, cnt) = fit.spline.c2;
    c1_.middleRows(k, cnt) = fit.spline.c1;
    c0_.middleRows(k, cnt) = fit.spline.c0;
    for (int i = 0; i < cnt; ++i) {
      x_.push_back(fit.x[i]);
      end_.push_back(fit.x[i + 1]);
    }
    stops_.push_back(c_[a]);
    k += cnt;
  }
  stops_.push_back(c_[m - 1]);
  length_ = c_[m - 1];
  // the last interval of each piece ends at its stop (exactly the next piece's origin)
  for (int p = 0; p < numPieces(); ++p) end_[last_[p]] = stops_[p + 1];
}

JointPath::Fit JointPath::fitPiece(int a, int b, int* split) const {
  const auto& c = c_;
  const double ms = options_.min_spacing;
  // the first waypoint of every min_spacing of arc length (and the piece's ends)
  std::vector<int> idx{a};
  double last_bin = -1;
  for (int i = a + 1; i < b; ++i) {
    if (c[i] - c[a] < ms || c[b] - c[i] < ms) continue;
    const double bin = std::floor((c[i] - c[a]) / ms);
    if (bin > last_bin) idx.push_back(i);
    last_bin = bin;
  }
  idx.push_back(b);
  Fit fit;
  for (int i : idx) fit.x.push_back(c[i]);
  RowMatrix Y(idx.size(), P_.cols());
  for (size_t r = 0; r < idx.size(); ++r) Y.row(r) = P_.row(idx[r]);
  fit.spline = fitSpline(fit.x, Y);
  *split = -1;
  if (idx.size() <= 2) return fit;
  // Strays: farther than max_deviation from a waypoint, or from a chord's midpoint by
  // more than the chord's own sagitta allows (the turns at its ends over 4 times its
  // length: twice the sagitta of the arc through them).
  bool ok = true;
  for (int j = a; j <= b && ok; ++j)
    ok = (splineValue(fit.x, fit.spline, c[j]) - P_.row(j)).cwiseAbs().maxCoeff() <= options_.max_deviation;
  for (int j = a; j < b && ok; ++j) {
    const double h = c[j + 1] - c[j];
    const Eigen::RowVectorXd mid = 0.5 * (P_.row(j) + P_.row(j + 1));
    const double dev = (splineValue(fit.x, fit.spline, 0.5 * (c[j] + c[j + 1])) - mid).cwiseAbs().maxCoeff();
    ok = dev <= options_.max_deviation + h * (ang_[j] + ang_[j + 1]) / 4;
  }
  if (ok) {
    // Inside the joint limits, or a stop at the waypoint nearest to the excursion
    // (an interior one).
    const double out = limitExcursion(fit);
    if (std::isnan(out)) return fit;
    int best = a + 1;
    for (int i = a + 1; i < b; ++i)
      if (std::abs(c[i] - out) < std::abs(c[best] - out)) best = i;
    *split = best;
    return fit;
  }
  std::vector<int> inner;
  for (int i = a + 1; i < b; ++i)
    if (c[i] - c[a] >= options_.corner_window / 2 && c[b] - c[i] >= options_.corner_window / 2) inner.push_back(i);
  if (inner.empty())
    for (int i = a + 1; i < b; ++i) inner.push_back(i);
  int best = inner.front();
  for (int i : inner)
    if (ang_[i] > ang_[best]) best = i;
  *split = best;
  return fit;
}

double JointPath::limitExcursion(const Fit& fit) const {
  if (lower_.size() == 0) return std::nan("");
  const auto& sp = fit.spline;
  double worst = 0.0, where = std::nan("");
  for (size_t i = 0; i + 1 < fit.x.size(); ++i) {
    const double dx = fit.x[i + 1] - fit.x[i];
    for (int j = 0; j < static_cast<int>(lower_.size()); ++j) {
      const double c3 = sp.c3(i, j), c2 = sp.c2(i, j), c1 = sp.c1(i, j), c0 = sp.c0(i, j);
      auto check = [&](double h) {
        if (!(h >= 0 && h <= dx)) return;
        const double q = ((c3 * h + c2) * h + c1) * h + c0;
        const double over = std::max(lower_[j] - q, q - upper_[j]);
        if (over > worst) {
          worst = over;
          where = fit.x[i] + h;
        }
      };
      check(0.0);
      check(dx);
      // the extrema inside: 3 c3 h^2 + 2 c2 h + c1 = 0 (stable roots; a line's root)
      const double A = 3 * c3, B = 2 * c2, C = c1, disc = B * B - 4 * A * C;
      if (A == 0) {
        if (B != 0) check(-C / B);
      } else if (disc >= 0) {
        const double r = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        if (r != 0) check(C / r);
        check(r / A);
      }
    }
  }
  return where;
}

int JointPath::interval(double s, int piece) const {
  piece = std::clamp(piece, 0, numPieces() - 1);
  const int i = static_cast<int>(std::upper_bound(x_.begin(), x_.end(), s) - x_.begin()) - 1;
  return std::clamp(i, first_[piece], last_[piece]);
}

void JointPath::evaluate(double s, int piece, double* q, double* dq, double* ddq) const {
  const int n = dof();
  if (numPieces() == 0) {
    for (int j = 0; j < n; ++j) {
      if (q) q[j] = start_[j];
      if (dq) dq[j] = 0.0;
      if (ddq) ddq[j] = 0.0;
    }
    return;
  }
  const int i = interval(s, piece);
  const double h = s - x_[i];
  const double *c3 = c3_.row(i).data(), *c2 = c2_.row(i).data(), *c1 = c1_.row(i).data(), *c0 = c0_.row(i).data();
  for (int j = 0; j < n; ++j) {
    if (q) q[j] = ((c3[j] * h + c2[j]) * h + c1[j]) * h + c0[j];
    if (dq) dq[j] = (3 * c3[j] * h + 2 * c2[j]) * h + c1[j];
    if (ddq) ddq[j] = 6 * c3[j] * h + 2 * c2[j];
  }
}

void JointPath::curvature(int k, bool at_end, double* ddq) const {
  const double h = at_end ? end_[k] - x_[k] : 0.0;
  for (int j = 0; j < dof(); ++j) ddq[j] = 6 * c3_(k, j) * h + 2 * c2_(k, j);
}

}  // namespace ikswitch
