// Timing of one moving segment of a geometric plan (a closed-chain transfer or a
// free arm's transit): the timing stage of the pipeline after stage 2. The Python
// pipeline (ikswitch.timing.time_plan) calls it per segment, with toppra as the
// TOPP-RA solver, and writes plan format v2.
//
//  1. the waypoints of the moving arms become a JointPath (rest-to-rest pieces
//     between corners, a cubic spline each, inside the arms' joint limits);
//  2. TOPP-RA over the whole segment (time_law.hpp) within the joint limits times
//     limit_target and, in a transfer, the object's speed limits times
//     limit_target, with a stop at every piece boundary; in a closed chain the
//     constraints use the followers' exact q'(s) and q''(s) on the leader's chain
//     (followLeader with ds/dt = 1), not their splines'. A grid interval travelled
//     at a crawl (more than 10 times its piece's median interval time, and over
//     0.2 s: the greedy step before it spent the speed on a coarse, strongly
//     curved interval) is split with its neighbours in 4 and the problem solved
//     again. Each piece's law is smoothed to C2 (PieceLaw);
//  3. knots every knot_period s at most (equal intervals per piece), with
//     positions, velocities and accelerations; in a transfer the followers are
//     re-solved on the leader's (arm 0's) closed chain at every knot
//     (followLeader), and the small offset of the planner's start configuration
//     from that chain (its tracking residual, some 1e-5) is faded out over the
//     first piece with a quintic smoothstep (C2, at rest at both ends);
//  4. the limits are measured on the trajectory a controller plays, the quintic
//     through the knots (position, velocity and acceleration matched at both
//     ends of every interval): its largest acceleration per interval exactly, its
//     velocity by a bound that is never below it (quinticIntervalExtrema), and
//     the object's speed at the knots and at `object_speed_checks` points inside
//     every interval (against `object_speed_guard` times its limits); a piece over
//     a limit is slowed down uniformly by the factor it needs (at most
//     max_stretches rounds).
// The trajectory is C2: inside a piece s(t) is C2 and the spline is C2; at piece
// boundaries and at the segment's ends the motion is at rest with zero
// acceleration. Its jerk is bounded (the spline's third derivative and
// 2 |s''| / smoothing_time).
#pragma once

#include <Eigen/Core>
#include <functional>
#include <optional>
#include <stdexcept>
#include <string>
#include <vector>

#include "ikswitch/core/pose_utils.hpp"
#include "ikswitch/model/closed_chain_system.hpp"
#include "ikswitch/timing/joint_path.hpp"
#include "ikswitch/timing/time_law.hpp"

namespace ikswitch {

/// The time parameterisation failed (a TOPP-RA failure, or limits still exceeded
/// after every stretch). Python: ikswitch.timing.TimingError.
class TimingFailure : public std::runtime_error {
 public:
  explicit TimingFailure(const std::string& what) : std::runtime_error(what) {}
};

struct SegmentTimingOptions {
  double knot_period = 0.02;   ///< s: the largest time between two knots
  /// The time law aims at this fraction of every limit, so that the quintic between
  /// the knots mostly stays inside (a piece that does not is slowed down).
  double limit_target = 0.98;
  int object_speed_checks = 2;  ///< points inside each interval where the object's speed is checked
  /// A piece is slowed down once its sampled object speed (at the knots and the
  /// object_speed_checks points) exceeds this fraction of a limit: the quintic's peak
  /// between the samples can pass them by a fraction of a percent (0.14% above the
  /// angular limit on lshape seed 60, its samples within it).
  double object_speed_guard = 0.995;
  int max_stretches = 4;
  int leader = 0;               ///< the arm whose joints follow the path exactly in a closed chain
  JointPathOptions path;
  TimeLawOptions law;
};

/// One moving segment. `waypoints`: per arm (m, n_i), every arm; `moving`: the arms
/// whose joints follow the path (all of them in a closed chain; the others stay at
/// their first waypoint). In a closed chain the first waypoints and `start_pose`
/// are where the previous segments left the arms and the object.
struct SegmentTimingRequest {
  std::vector<Eigen::MatrixXd> waypoints;
  std::vector<int> moving;
  bool closed_chain = false;
  Eigen::VectorXd velocity_limits, acceleration_limits;  ///< of the moving arms' joints, in order (scaled)
  double object_speed_limit = 0.0;                        ///< m/s of the object frame's origin (closed chain)
  double object_angular_speed_limit = 0.0;                ///< rad/s (closed chain)
  std::optional<Pose> start_pose;                         ///< closed chain: the object where the segment starts
};

struct TimedSegment {
  Eigen::VectorXd times;                       ///< (k,) s from the segment's start, first 0, increasing
  std::vector<Eigen::MatrixXd> q, qd, qdd;     ///< per arm (k, n_i)
  std::vector<Pose> object_poses;              ///< closed chain: per knot (the leader's hand); else empty
  int pieces = 0, stretched_pieces = 0;
  double grasp_residual = 0.0;                 ///< largest follower hand error left at a knot
  double velocity_ratio = 0.0, acceleration_ratio = 0.0;  ///< largest |qd| / limit, |qdd| / limit on the quintic
  double object_speed = 0.0, object_angular_speed = 0.0;  ///< largest, at the checked points
};

/// Solves a ToppProblem: s' (N + 1 values, >= 0, 0 at both ends) at its grid points.
/// NaN or infinite values mean no law was found.
using ToppSolver = std::function<Eigen::VectorXd(const ToppProblem&)>;

/// Times one moving segment (the steps in the header comment). Throws InvalidInput
/// on malformed requests and TimingFailure when no law is found or the limits are
/// still exceeded after max_stretches.
TimedSegment timeSegment(const ClosedChainSystem& system, const SegmentTimingRequest& request,
                         const ToppSolver& solve, const SegmentTimingOptions& options = {});

/// Per interval of the quintic through the knots (times (m,), positions,
/// velocities, accelerations (m, n)) and per joint: the largest |acceleration|
/// (exact: at the interval's ends or where the jerk, a quadratic, vanishes), and a
/// bound on the largest |velocity| that is never below it (the velocity at
/// `samples` + 1 equally spaced points; between two of them, d apart, at most the
/// mean of their |velocities| plus d / 2 times the interval's largest
/// |acceleration|). `vmax`, `amax` receive (m - 1, n).
void quinticIntervalExtrema(const Eigen::VectorXd& times, const Eigen::MatrixXd& p, const Eigen::MatrixXd& v,
                            const Eigen::MatrixXd& a, Eigen::MatrixXd& vmax, Eigen::MatrixXd& amax, int samples = 4);

}  // namespace ikswitch
