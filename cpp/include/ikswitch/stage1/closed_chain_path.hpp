// Closed-chain path computation (Algorithm 2, ComputePath, of Xian et al.,
// RA-L 2017): the object follows a rest-to-rest cubic path in SE(3) and every
// arm tracks its grasp with damped least-squares differential IK from its
// previous configuration, so the chain stays in one component. Each check
// point is tested for convergence, joint limits, joint speed and collision.
#pragma once

#include <Eigen/Core>
#include <limits>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"

namespace ikswitch {

/// Rest-to-rest path of the object between two poses: R(t) = R0 exp(s(t) r),
/// p(t) = p0 + s(t) dp, with s(t) = 3 tau^2 - 2 tau^3, tau = t / duration.
class ObjectPath {
 public:
  /// `duration` is chosen so that the peak speeds (1.5 times the mean) stay within
  /// `max_speed` (m/s) and `max_angular_speed` (rad/s).
  ObjectPath(const Pose& from, const Pose& to, double max_speed, double max_angular_speed);
  double duration() const { return duration_; }
  Pose at(double t) const;
  const Pose& from() const { return from_; }
  const Pose& to() const { return to_; }

 private:
  Pose from_, to_;
  Eigen::Vector3d dp_, r_;
  double duration_ = 0;
};

/// The paper's SE(3) distance: sqrt(c * theta^2 + |dp|^2), theta the geodesic angle.
double se3Distance(const Pose& a, const Pose& b, double rotation_weight);

struct TrackingOptions {
  double rotation_weight = 1.0 / 3.14159265358979323846;  ///< c of the SE(3) distance
  double velocity_scale = 0.5;     ///< scales the object speeds and the check-point period
  double check_period = 0.03;      ///< s, divided by velocity_scale (paper: 0.03 s / 0.5)
  double max_object_speed = 0.5;   ///< m/s at velocity_scale 1 (chosen)
  double max_object_angular_speed = 1.0;  ///< rad/s at velocity_scale 1 (chosen)
  /// Largest object motion between check points (m and rad), whatever the time law:
  /// bounds the gap a collision could hide in (chosen: 1 cm, 0.02 rad).
  double max_step_translation = 0.01;
  double max_step_rotation = 0.02;
  /// Tracker tolerance on the squared pose error. The paper's 1e-7 allows 3e-4 m of
  /// grasp residual; 1e-9 keeps it under 3.2e-5 m, well inside a 1e-4 m check.
  DiffIkOptions diff_ik{8, 1e-9, 1e-3, 0.5};
  /// A joint within this distance of a limit counts as at the limit (rad).
  double limit_margin = 1e-3;
  /// An IK-switch request is placed this far (SE(3) distance) back along the
  /// tracked path from where the joint limit was hit, so that the arm that
  /// switches is not pressed against its limit and the object can still be moved
  /// down to a placement in the old branch (chosen: 5 cm).
  double regrasp_backoff = 0.05;
};

/// What a tracking run ended with.
enum class TrackStatus { Reached, NeedSwitch, Trapped };

/// An IK-switch request at a fixed object pose: `before` and `after` differ in
/// the joint vectors of `arms` only.
struct SwitchRequest {
  std::vector<int> arms;  ///< arms that switch (one from tracking; a tree connection may need several)
  CompositeConfig before, after;
};

struct TrackResult {
  TrackStatus status = TrackStatus::Trapped;
  /// Check-point configurations after the start (the start itself excluded), all valid.
  std::vector<CompositeConfig> waypoints;
  std::vector<double> times;  ///< time of each waypoint on the object path (s)
  std::optional<SwitchRequest> switch_request;  ///< when status == NeedSwitch
  std::string reason;  ///< why it stopped (Trapped / NeedSwitch)
};

/// Per-thread buffers of a tracker.
struct TrackerWorkspace {
  explicit TrackerWorkspace(const ClosedChainSystem& s) : collision(s.world()) {}
  CollisionWorkspace collision;
};

class ClosedChainTracker {
 public:
  ClosedChainTracker(std::shared_ptr<const ClosedChainSystem> system, TrackingOptions options = {});
  const ClosedChainSystem& system() const { return *system_; }
  const TrackingOptions& options() const { return options_; }
  double checkPeriod() const { return options_.check_period / options_.velocity_scale; }

  /// Tracks the object from `start.object` to `target`. `start` must be valid.
  /// With `allow_switch`, a tracking failure with a joint at its limit becomes
  /// NeedSwitch with the most flexible other IK solution of that arm.
  /// `query` sets the collision checks of every check point (by default: all arms
  /// hold the object, object-environment contact checked).
  /// `max_joint_length`: tracking stops (Trapped) once the joint-space length of
  /// the path from `start` through the check points before the last one (summed
  /// over the arms) reaches it, before that check point is tested for collision:
  /// a shortcut that can no longer be shorter than what it would replace (the last
  /// check point is not counted: a caller may snap it onto a known configuration).
  TrackResult track(TrackerWorkspace& ws, const CompositeConfig& start, const Pose& target,
                    bool allow_switch = true, const CollisionQuery& query = {},
                    double max_joint_length = std::numeric_limits<double>::infinity()) const;

  /// The best other IK solution of `arm` at `c.object` (largest IK score, not at a
  /// limit, collision free, and able to track towards `next_object`), if any.
  std::optional<Eigen::VectorXd> switchSolution(TrackerWorkspace& ws, const CompositeConfig& c, int arm,
                                                const Pose& next_object) const;

 private:
  std::shared_ptr<const ClosedChainSystem> system_;
  TrackingOptions options_;
};

}  // namespace ikswitch
