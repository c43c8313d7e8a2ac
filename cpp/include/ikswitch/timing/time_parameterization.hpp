// Time-optimal time parameterisation of a joint-space path under joint
// velocity and acceleration limits: TOPP-RA (H. Pham, Q.-C. Pham, "A New
// Approach to Time-Optimal Path Parameterization Based on Reachability
// Analysis", IEEE T-RO 34(3), 2018), written out for box constraints so that
// it needs no LP solver.
//
// Path. The geometric path is the piecewise-linear interpolation of the
// waypoints (m rows, n columns: all arms' joints concatenated, so one time law
// drives all arms of a closed-chain segment). The path parameter s is the
// cumulative joint-space (Euclidean) arc length, so q'(s) is the unit direction
// of the current segment and x = sdot^2 is a squared joint-space speed.
// Duplicate waypoints (segments shorter than 1e-12) are collapsed: they get the
// same time.
//
// Grid. The TOPP-RA grid is the waypoints themselves (grid_points_per_segment
// = 0), or each segment split into grid_points_per_segment + 1 equal intervals.
// (A path with a single non-degenerate segment, e.g. m = 2, cannot go from
// rest to rest on a grid without interior points; it is split into 100.)
// On grid interval i (length ds_i, inside one segment) the path acceleration
// u_i is constant, so x is linear in s: x_{i+1} = x_i + 2 u_i ds_i, and
// dt_i = 2 ds_i / (sqrt(x_i) + sqrt(x_{i+1})).
//
// Constraints (the "piecewise" model; q''(s) = 0 inside segments):
//  * velocity, at every grid point, for both adjacent segments' q'(s) (a
//    waypoint is shared by two): x_i <= min_j (vmax_j / |q'_j|)^2;
//  * acceleration, on every interval with that interval's q'(s):
//    |q'_j u_i| <= amax_j, i.e. u_i in [-umax_i, umax_i],
//    umax_i = min_j amax_j / |q'_j|.
// (Limits are multiplied by velocity_scale / acceleration_scale; infinite
// limits and joints with q'_j = 0 impose nothing.)
// With these constraints alone every TOPP-RA step is an intersection of
// intervals in closed form: the backward pass gives the controllable sets
// K_N = {0} (rest at the end), K_i = [0, min(xbar_i, max K_{i+1} + 2 umax_i ds_i)],
// and the forward pass from x_0 = 0 takes the greedy largest u_i keeping
// x_{i+1} in K_{i+1}: x_{i+1} = min(x_i + 2 umax_i ds_i, max K_{i+1}).
//
// Corners (corner_acceleration, on by default). The tangent of a
// piecewise-linear path jumps at a waypoint; exact TOPP would have to stop
// there. Here the speed sdot is continuous but the joint velocity q' sdot jumps
// by (q'_out - q'_in) sdot: the finite-difference velocities between
// consecutive waypoints respect vmax exactly, but the finite-difference
// accelerations contain the direction-change term (q'_out - q'_in) sdot^2 /
// ds, which on a dense sampling of a smooth curve converges to the centripetal
// term q''(s) sdot^2 of the smooth path, not to zero (a unit-radius joint-space
// circle at 4 rad/s needs 16 rad/s^2 of it; on random smooth 12-joint paths
// the model without it gives finite-difference accelerations of 3 to 17 times
// amax). corner_acceleration adds that term: at each waypoint the discrete
// curvature kappa = (q'_out - q'_in) / ((L_in + L_out) / 2) (L = adjacent
// segment lengths; on refined grids interpolated linearly in s between
// waypoints, 0 at both ends), imposed as the TOPP-RA constraints
// |q'_j u_i + kappa_ij x_i| <= amax_j at the start of each step and
// |q'_j u_i + kappa_i+1,j x_i+1| <= amax_j at its end (x_{i+1} = x_i + 2 u_i ds_i,
// so in the step's own variables), with q' the step's segment direction.
// Each step is then a two-variable LP in (x_i, u_i), still solved in closed
// form: eliminating u (Fourier-Motzkin) leaves "every lower bound on u below
// every upper bound", a convex piecewise-linear condition on x whose largest
// root is found exactly by a few Newton steps (pairwise enumeration as the
// fallback), and the forward step is again an interval intersection; joints
// whose term cannot bind (|q'_j| umax + |kappa_j| xbar <= amax_j) are dropped.
// No LP solver. Results: within segments the sampled accelerations q' u
// respect amax exactly (the per-interval box is kept); the finite-difference
// accelerations of the waypoint times respect it up to the discretisation
// error of kappa (measured on random smooth 12-joint paths: at most 1.6% over
// with 50 waypoints, 0.6% with 100, 0.03% with 400; 3.2%, 1.3% and 0.3% with
// grid_points_per_segment = 4); a sharp corner is taken
// at (near) zero speed, as in exact TOPP. With corner_acceleration = false the
// steps are the pure interval intersections above and bends are taken as fast
// as the velocity limits allow, whatever the centripetal acceleration.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ikswitch {

struct TimeParameterizationOptions {
  /// 0: the waypoints themselves are the grid; g > 0: g extra grid points
  /// inside every segment (g + 1 equal intervals); at most 100000.
  int grid_points_per_segment = 0;
  double velocity_scale = 1.0;      ///< multiplies vmax; finite, > 0
  double acceleration_scale = 1.0;  ///< multiplies amax; finite, > 0
  /// Also bound the direction-change (curvature) acceleration at waypoints;
  /// see the header comment.
  bool corner_acceleration = true;
};

struct TimedPath {
  std::vector<double> times;  ///< one per input waypoint, first 0, non-decreasing
  bool ok = false;
  std::string reason;  ///< why not ok
  /// The solved profile on the TOPP-RA grid (every waypoint with a distinct
  /// position is a grid point); TimedTrajectory follows it. If left empty,
  /// TimedTrajectory rebuilds the speeds at the waypoints from `times`
  /// assuming one constant-acceleration piece per segment (exact for results
  /// of parameterizeTime with the waypoint grid).
  std::vector<double> grid_s;      ///< path parameter (cumulative joint-space arc length), increasing
  std::vector<double> grid_sdot;   ///< ds/dt, 0 at both ends
  std::vector<double> grid_times;  ///< time at each grid point
};

/// Rest-to-rest time-optimal parameterisation of the piecewise-linear path
/// through `waypoints` (m >= 1 rows, n columns) within
/// |qdot_j| <= vmax_j * velocity_scale and |qddot_j| <= amax_j *
/// acceleration_scale (in the model of the header comment). Limits may be
/// +infinity (no limit); zero, negative or NaN limits, NaN / infinite
/// waypoints, size mismatches and bad options throw ikswitch::InvalidInput.
TimedPath parameterizeTime(const Eigen::MatrixXd& waypoints, const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax,
                           const TimeParameterizationOptions& options = {});

/// Largest |finite-difference acceleration| / amax over the joints and the
/// interior waypoints of `waypoints` timed by `times`: velocities between
/// consecutive waypoints, accelerations between consecutive velocities divided
/// by the mean of the two intervals (waypoints with equal times are merged).
double finiteDifferenceAccelerationRatio(const Eigen::MatrixXd& waypoints, const std::vector<double>& times,
                                         const Eigen::VectorXd& amax);

/// parameterizeTime, then slowed where needed so that the timed waypoints
/// themselves (what a joint-position controller that interpolates them
/// follows) respect the limits: while the finite-difference accelerations
/// exceed amax * acceleration_scale (at sharp corners the corner model's
/// discretisation error can reach ~40%), the acceleration scale is lowered by
/// that ratio and the path re-timed (a few rounds); if still above, the times
/// are stretched uniformly, which divides accelerations by the square of the
/// stretch. Velocities stay within the limits throughout.
TimedPath parameterizeTimeForWaypoints(const Eigen::MatrixXd& waypoints, const Eigen::VectorXd& vmax,
                                       const Eigen::VectorXd& amax, const TimeParameterizationOptions& options = {});

struct TrajectorySample {
  Eigen::VectorXd q, qd, qdd;
};

/// The timed path as a function of time: on each grid interval s(t) has the
/// constant acceleration of the TOPP profile (sdot^2 linear in s), and q(s) is
/// the piecewise-linear path, so qd = q'(s) sdot and qdd = q'(s) sdd (the
/// velocity jumps at waypoints by the direction change; at a waypoint the
/// sample takes the segment after it, at the end the one before).
class TimedTrajectory {
 public:
  /// Throws InvalidInput if `path` is not ok or does not fit `waypoints`.
  TimedTrajectory(const Eigen::MatrixXd& waypoints, const TimedPath& path);
  double duration() const;
  /// t is clamped to [0, duration()]; NaN throws InvalidInput.
  TrajectorySample sample(double t) const;

 private:
  Eigen::MatrixXd waypoints_;
  std::vector<double> cum_;            // arc length at each waypoint
  std::vector<double> t_, s_, v_;      // per grid point
  std::vector<double> a_;              // per grid interval: sddot
  std::vector<int> seg_;               // per grid interval: its segment [k, k+1]
};

}  // namespace ikswitch
