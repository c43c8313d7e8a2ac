// The time law s(t) of a JointPath: the TOPP-RA problem on a grid of the path
// parameter, and the law made C2 by a moving average.
//
// 1. TOPP-RA (H. Pham, Q.-C. Pham, "A New Approach to Time-Optimal Path
//    Parameterization Based on Reachability Analysis", IEEE T-RO 34(3), 2018):
//    the time-optimal rest-to-rest parameterisation of a whole segment, under
//    the joint velocity limits and an optional extra bound per grid point (the
//    object's speed: bounds on x = s'^2) and the joint acceleration limits
//    (q' s'' + q'' s'^2 within the bounds at both ends of every grid interval,
//    for every q'' the spline has inside the interval). Every stop of the path
//    gets s' = 0. ToppProblem is that problem in TOPP-RA's canonical linear form;
//    the solver is not here: the Python pipeline hands it to the `toppra`
//    library (ikswitch.timing), a kept implementation of the method.
// 2. Smoothing (PieceLaw): TOPP-RA's law has a piecewise-constant s''
//    (bang-bang), so the joint accelerations jump. Each rest-to-rest piece's law
//    is averaged over a moving window of T = smoothing_time:
//    s_f(t) = (1/T) int_{t-T}^{t} s(u) du (s held at its end values outside the
//    piece). Then s_f' and s_f'' are the window differences of s and s' over T:
//    s_f is C2 (its jerk is bounded by twice the largest |s''| over T), starts
//    and ends at rest with zero acceleration, never leaves the piece and never
//    goes back; the piece lasts T longer. A stretch k >= 1 slows it uniformly
//    (velocities scale by 1/k, accelerations by 1/k^2).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ikswitch/timing/joint_path.hpp"

namespace ikswitch {

struct TimeLawOptions {
  /// rad of path parameter: the TOPP-RA grid spacing on straight stretches; each
  /// piece gets between min_intervals and max_intervals grid intervals.
  double grid_step = 0.3;
  int min_intervals = 4;
  int max_intervals = 20;
  /// rad: where the path bends the grid is finer, q' turns by at most this per
  /// interval (the acceleration bounds hold for the whole range of q'' inside each
  /// interval, so a coarse grid only costs a little speed).
  double curve_turn = 0.1;
  double smoothing_time = 0.1;  ///< s: the moving average's window
};

/// TOPP-RA's problem in its canonical linear form on the grid s_0 .. s_N, for
/// x_i = s'^2 and u_i = s'' at grid point i:
///   0 <= x_i <= x_upper[i],   F (a.row(i) u_i + b.row(i) x_i) <= h,
/// F = diag(I, -I, I, -I) (n = dof joints each): q' u + q'' x within +-amax at the
/// interval's start, and (q'_end + 2 ds q'') u + q'' x at its end (x_{i+1} = x_i +
/// 2 ds u_i), q'' over its range [lo, hi] inside the interval.
struct ToppProblem {
  Eigen::VectorXd grid;                  ///< N + 1 path parameters, increasing, from 0 to the length
  Eigen::MatrixXd a, b;                  ///< (N + 1, 4 dof)
  Eigen::VectorXd h;                     ///< 4 dof
  Eigen::VectorXd x_upper;               ///< N + 1 (1e-12 at the stops: s' = 0)
  int dof = 0;
};

/// The smoothed law of one rest-to-rest piece from TOPP-RA's profile at the piece's
/// grid points: times t (first 0), path parameters s and speeds s' (0 at both ends),
/// s'' constant between them. duration() = stretch (T + window), T = t.back().
class PieceLaw {
 public:
  PieceLaw(std::vector<double> t, std::vector<double> s, std::vector<double> sd, double window);
  double duration() const { return stretch * (T_ + window_); }
  /// s, ds/dt, d2s/dt2 at t seconds from the piece's start (clamped to [0, duration]).
  void operator()(double t, double& s, double& sd, double& sdd) const;
  double stretch = 1.0;

 private:
  void raw(double t, double& s, double& sd, double& S) const;
  std::vector<double> t_, s_, sd_, u_, S_;
  double s0_ = 0, s1_ = 0, T_ = 0, window_ = 0;
};

/// The TOPP-RA grid of `path`: per piece between min_intervals and max_intervals
/// intervals, grid_step apart on straight stretches and denser where the path bends
/// (q' turns by at most curve_turn per interval), from the splines' curvature at
/// their breakpoints. `interval_piece` receives the piece of every interval.
std::vector<double> toppGrid(const JointPath& path, const TimeLawOptions& options, std::vector<int>& interval_piece);

}  // namespace ikswitch
