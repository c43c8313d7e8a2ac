#include "ikswitch/stage1/closed_chain_path.hpp"

#include <algorithm>
#include <cmath>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

ObjectPath::ObjectPath(const Pose& from, const Pose& to, double max_speed, double max_angular_speed)
    : from_(from), to_(to) {
  dp_ = to.translation() - from.translation();
  r_ = logSO3(from.linear().transpose() * to.linear());
  // The cubic's peak rate is 1.5 times its mean.
  duration_ = 1.5 * std::max(dp_.norm() / max_speed, r_.norm() / max_angular_speed);
}

Pose ObjectPath::at(double t) const {
  if (duration_ <= 0) return to_;
  const double tau = std::min(1.0, std::max(0.0, t / duration_));
  const double s = tau * tau * (3 - 2 * tau);
  Pose T = Pose::Identity();
  T.linear() = from_.linear() * expSO3(s * r_);
  T.translation() = from_.translation() + s * dp_;
  return T;
}

double se3Distance(const Pose& a, const Pose& b, double rotation_weight) {
  const double th = rotationAngle(a.linear(), b.linear());
  return std::sqrt(rotation_weight * th * th + (a.translation() - b.translation()).squaredNorm());
}

ClosedChainTracker::ClosedChainTracker(std::shared_ptr<const ClosedChainSystem> system, TrackingOptions options)
    : system_(std::move(system)), options_(options) {
  const auto& o = options_;
  if (!(o.velocity_scale > 0) || !(o.check_period > 0) || !(o.max_object_speed > 0) ||
      !(o.max_object_angular_speed > 0) || !(o.max_step_translation > 0) || !(o.max_step_rotation > 0) ||
      !(o.rotation_weight >= 0))
    throw InvalidInput("tracking options: speeds, periods, step sizes and the velocity scale must be positive");
  if (!(o.regrasp_backoff >= 0) || !std::isfinite(o.regrasp_backoff))
    throw InvalidInput("tracking options: regrasp_backoff must be finite and >= 0");
  if (o.diff_ik.max_iterations < 1 || !(o.diff_ik.tolerance_sq > 0))
    throw InvalidInput("tracking options: differential IK needs at least one iteration and a positive tolerance");
}

namespace {
bool nearLimit(const Arm& arm, const Eigen::VectorXd& q, double margin) {
  return ((q - arm.lower()).array() < margin).any() || ((arm.upper() - q).array() < margin).any();
}
}  // namespace

std::optional<Eigen::VectorXd> ClosedChainTracker::switchSolution(TrackerWorkspace& ws, const CompositeConfig& c,
                                                                  int arm_index, const Pose& next_object) const {
  const Arm& arm = system_->arm(arm_index);
  auto sols = arm.ik(system_->tcpTarget(arm_index, c.object));
  std::sort(sols.begin(), sols.end(),
            [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b) { return arm.ikScore(a) > arm.ikScore(b); });
  const Pose next_tcp = system_->tcpTarget(arm_index, next_object);
  for (const auto& s : sols) {
    if ((s - c.q[arm_index]).cwiseAbs().maxCoeff() < 1e-3) continue;  // the current solution
    if (nearLimit(arm, s, options_.limit_margin)) continue;
    CompositeConfig after = c;
    after.q[arm_index] = s;
    if (!system_->isValid(ws.collision, after)) continue;
    const auto r = arm.diffIk(next_tcp, s, options_.diff_ik);
    if (r.status != DiffIkResult::Status::Converged) continue;
    return s;
  }
  return std::nullopt;
}

namespace {
// Adds the joint-space length of the step prev -> next to `length`, arm by arm
// (the order of postprocessing's jointLength, so that a prefix adds up the same).
void addStepLength(double& length, const CompositeConfig& prev, const CompositeConfig& next) {
  for (size_t a = 0; a < next.q.size(); ++a) length += (next.q[a] - prev.q[a]).norm();
}
}  // namespace

namespace {
// How many check points track() places on an object path of `duration` (s) from
// `from` to `to`, `period` (s) apart at most.
int checkPoints(const TrackingOptions& o, double period, const Pose& from, const Pose& to, double duration) {
  const double dist = (to.translation() - from.translation()).norm();
  const double angle = rotationAngle(from.linear(), to.linear());
  // Uniform time steps: no longer than the check period, and no check point moves the
  // object by more than the step bounds (the cubic's largest step is 1.5 times the mean).
  return std::max({1, static_cast<int>(std::ceil(duration / period)),
                   static_cast<int>(std::ceil(1.5 * dist / o.max_step_translation)),
                   static_cast<int>(std::ceil(1.5 * angle / o.max_step_rotation))});
}
}  // namespace

TrackResult ClosedChainTracker::track(TrackerWorkspace& ws, const CompositeConfig& start, const Pose& target,
                                      bool allow_switch, const CollisionQuery& query, double max_joint_length) const {
  const auto& o = options_;
  const double vs = o.velocity_scale;
  const ObjectPath path(start.object, target, o.max_object_speed * vs, o.max_object_angular_speed * vs);
  const double T = path.duration();
  const int n = checkPoints(o, checkPeriod(), start.object, target, T);
  const double dt = T > 0 ? T / n : 0.0;

  TrackResult res;
  res.waypoints.reserve(n);
  res.times.reserve(n);
  const CompositeConfig* prev = &start;  // the last waypoint (or the start): not copied per step
  CompositeConfig next = start;
  const int k_arms = system_->numArms();
  // One result per arm, reused: no allocation per step, and each arm's diffIk
  // starts from the chain at which its previous one converged (see DiffIkResult).
  std::vector<DiffIkResult> dik(k_arms);
  const bool bounded = max_joint_length < std::numeric_limits<double>::infinity();
  double length = 0;  // of the waypoints so far (with max_joint_length)
  for (int step = 1; step <= n; ++step) {
    const double t = step == n ? T : step * dt;
    next.object = step == n ? target : path.at(t);
    for (int i = 0; i < k_arms; ++i) {
      const Arm& arm = system_->arm(i);
      DiffIkResult& r = dik[i];
      arm.diffIk(system_->tcpTarget(i, next.object), prev->q[i], o.diff_ik, r);
      // Converged within limit_margin is at the limit too: every waypoint keeps the margin,
      // which the timing's spline and re-solved followers use up by some 0.3 mrad.
      const bool near_limit = nearLimit(arm, r.q, o.limit_margin);
      if (r.status != DiffIkResult::Status::Converged || near_limit) {
        const bool at_limit = r.status == DiffIkResult::Status::JointLimit || near_limit;
        if (at_limit && allow_switch) {
          // Back off along the tracked path before switching (see regrasp_backoff).
          size_t keep = res.waypoints.size();
          while (keep > 0 && se3Distance(res.waypoints[keep - 1].object, prev->object, o.rotation_weight) < o.regrasp_backoff)
            --keep;
          const CompositeConfig& at = keep > 0 ? res.waypoints[keep - 1] : start;
          const Pose& towards = keep < res.waypoints.size() ? res.waypoints[keep].object : next.object;
          if (auto s = switchSolution(ws, at, i, towards)) {
            res.status = TrackStatus::NeedSwitch;
            res.switch_request = SwitchRequest{{i}, at, at};
            res.switch_request->after.q[i] = *s;
            res.waypoints.resize(keep);
            res.times.resize(keep);
            res.reason = "arm '" + system_->armNames()[i] + "' reached a joint limit";
            return res;
          }
          res.reason = "arm '" + system_->armNames()[i] + "' reached a joint limit and has no other IK solution";
        } else {
          res.reason = at_limit ? "arm '" + system_->armNames()[i] + "' reached a joint limit"
                                : "differential IK of arm '" + system_->armNames()[i] + "' did not converge";
        }
        res.status = TrackStatus::Trapped;
        return res;
      }
      if (dt > 0 && ((r.q - prev->q[i]).cwiseAbs().array() > arm.velocityLimits().array() * dt).any()) {
        res.status = TrackStatus::Trapped;
        res.reason = "arm '" + system_->armNames()[i] + "' would exceed a joint speed limit";
        return res;
      }
      next.q[i] = r.q;
    }
    if (bounded && step < n && (addStepLength(length, *prev, next), length >= max_joint_length)) {
      res.status = TrackStatus::Trapped;
      res.reason = "longer in joint space than max_joint_length";
      return res;
    }
    if (system_->world().motionInCollision(ws.collision, prev->q, &prev->object, next.q, &next.object, query)) {
      res.status = TrackStatus::Trapped;
      res.reason = "collision";
      return res;
    }
    res.waypoints.push_back(next);
    res.times.push_back(t);
    prev = &res.waypoints.back();  // stable: the waypoints' n slots are reserved
  }
  res.status = TrackStatus::Reached;
  return res;
}

}  // namespace ikswitch
