// The geometric path of a moving segment, for its time parameterisation: cubic
// splines through the planner's waypoints, with a stop wherever the waypoints
// turn a corner.
//
// The waypoints are collision-checked configurations: the check points of
// closed-chain tracking (each stage-1 edge is a rest-to-rest object path, so the
// joint path turns a corner at every tree vertex and shortcut end) and the free
// arm's transit (straight joint-space lines between RRT vertices, and the retreat
// and approach along the tool axis). A C2 spline through a corner would overshoot
// it, away from the checked configurations, so the path is split at corners into
// *pieces*, each timed rest to rest (the paper's object paths also stop at every
// vertex), and each piece is a cubic spline (not-a-knot ends) through its
// waypoints, parametrised by chord length s (joint-space arc length of all the
// path's joints).
//
//  * A corner is a waypoint where the path's direction, measured over chords of
//    at least `corner_window`, turns by more than `corner_angle` (the largest
//    turn of a cluster, and any other turn of the cluster that is that sharp
//    between its own neighbouring waypoints too).
//  * Between corners, waypoints closer than `min_spacing` to the last kept one
//    are dropped (the tracker's last steps into a vertex are a fraction of a
//    millimetre; splined through, its residual, some 1e-5 rad, would become a
//    large curvature).
//  * A piece whose spline strays (more than `max_deviation` from a waypoint, or
//    from a chord's midpoint by more than the turns at the chord's ends explain:
//    ringing) gets one more stop, at its sharpest waypoint, and its two halves
//    are fitted again.
//  * With joint limits, the path stays inside them everywhere: the interior
//    waypoints are kept `limit_margin` inside them (a redundant arm's tracking
//    holds a joint exactly at its limit, and the path arrives there with a kink),
//    and a piece whose spline still leaves them between its waypoints (its cubic's
//    extrema, exactly) gets one more stop, at the waypoint nearest to where it
//    leaves, until every piece stays inside (a piece of two waypoints is a line).
#pragma once

#include <Eigen/Core>
#include <map>
#include <utility>
#include <vector>

namespace ikswitch {

struct JointPathOptions {
  double corner_angle = 0.25;     ///< rad: a turn of the path's direction above this is a corner (a stop)
  double corner_window = 0.01;    ///< rad of arc length: the chords the turn is measured over
  double min_spacing = 0.005;     ///< rad: the least spacing of the waypoints a spline goes through
  double max_deviation = 5e-4;    ///< rad (max over the joints): how far a spline may stray
  /// rad: how far inside the joint limits the interior waypoints are kept (the
  /// segment's first and last waypoints, where the neighbouring segments join,
  /// are kept as they are)
  double limit_margin = 1e-4;
};

class JointPath {
 public:
  /// `waypoints` (m >= 1 rows, n columns, finite). Repeated waypoints are merged;
  /// a path without motion has length 0 and no piece. `lower`, `upper`: the joint
  /// limits (n each, lower <= upper, infinite for none), or both empty for a path
  /// without limits. Throws InvalidInput on bad input.
  explicit JointPath(const Eigen::MatrixXd& waypoints, const JointPathOptions& options = {},
                     const Eigen::VectorXd& lower = {}, const Eigen::VectorXd& upper = {});

  int dof() const { return static_cast<int>(start_.size()); }
  double length() const { return length_; }
  int numPieces() const { return static_cast<int>(first_.size()); }
  /// Path parameters of the piece boundaries: 0, the stops, length ({0} without motion).
  const std::vector<double>& stops() const { return stops_; }
  /// Number of spline intervals (all pieces, in order); interval k starts at origin(k).
  int numIntervals() const { return static_cast<int>(x_.size()); }
  double origin(int k) const { return x_[k]; }
  /// The end of interval k (the next one's origin, or its piece's stop).
  double intervalEnd(int k) const { return end_[k]; }
  int firstInterval(int piece) const { return first_[piece]; }
  int lastInterval(int piece) const { return last_[piece]; }

  /// The spline interval of s on `piece` (the last piece for larger indices).
  int interval(double s, int piece) const;
  /// q(s), q'(s) and q''(s) on `piece` (any of the pointers may be null); without
  /// motion the start and zeros.
  void evaluate(double s, int piece, double* q, double* dq, double* ddq) const;
  /// q'' of spline interval k at its origin (`at_end` false) or at its end.
  void curvature(int k, bool at_end, double* ddq) const;

 private:
  struct Fit;
  using Fits = std::map<int, std::pair<int, Fit>>;  // by first waypoint: (last waypoint, fit)
  /// P_ and c_: the waypoints without repeats and their arc lengths (none if no motion).
  void mergeWaypoints(const Eigen::MatrixXd& waypoints);
  /// ang_: the turn of the path at each waypoint.
  void measureTurns();
  /// The pieces' ends: the first and last waypoints and the corners between.
  std::vector<int> cornerStops() const;
  /// A spline per piece between stops, pieces that stray split again.
  Fits fitPieces(const std::vector<int>& stops) const;
  /// The fitted pieces, in order, as the path's intervals, stops and length.
  void storePieces(const Fits& fits);
  Fit fitPiece(int a, int b, int* split) const;
  /// Where the spline of `fit` leaves the joint limits (the path parameter of its
  /// worst excursion), or NaN if it stays inside.
  double limitExcursion(const Fit& fit) const;

  Eigen::VectorXd start_;
  double length_ = 0.0;
  std::vector<double> stops_;
  // waypoints with motion, their arc lengths and turn angles (construction only)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> P_;
  std::vector<double> c_, ang_;
  JointPathOptions options_;
  Eigen::VectorXd lower_, upper_;  // empty: no limits
  // the splines: per interval, coefficients of (s - origin)^3 .. ^0, rows of (M, n)
  Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor> c3_, c2_, c1_, c0_;
  std::vector<double> x_, end_;
  std::vector<int> first_, last_;
};

}  // namespace ikswitch
