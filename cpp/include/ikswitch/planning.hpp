// One-call planning: builds the OMPL objects (CompositeStateSpace,
// SpaceInformation, ProblemDefinition, IKSwitchPlanner) for a closed-chain
// query and runs it. The Python `ikswitch.plan` calls this.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "ikswitch/stage1/ikswitch_planner.hpp"

namespace ikswitch {

struct PlanRequest {
  std::shared_ptr<const ClosedChainSystem> system;
  CompositeConfig start;
  Pose goal = Pose::Identity();
  SamplingBox box;
  double timeout = 10.0;  ///< s
  std::uint64_t seed = 1;
  int max_regrasps = 3;
  double range = 0.4;
  int nearest_k = 2;
  int goal_configs = 4;
  /// Designated goal configurations (ObjectPoseGoal::setConfigurations); empty: any
  /// configuration at the goal pose (the planner roots `goal_configs` of them).
  std::vector<CompositeConfig> goal_configurations;
  bool keep_partial = true;
  bool plan_regrasps = true;  ///< stage 2: a complete timed plan (false: the global path only)
  int shortcut_attempts = 30;
  double regrasp_penalty = 0.5;
  double blacklist_radius = 0.0;  ///< 0: range / 20
  TrackingOptions tracking;
  SwitchOptions switch_options;  ///< stage 2
  /// Polled by the planning thread at every iteration (a few milliseconds apart);
  /// returning true stops the planner (e.g. Ctrl-C). Rate-limit expensive checks inside.
  std::function<bool()> should_stop;
};

struct PlanResult {
  bool success = false;
  std::string status;  ///< "solved", or why not
  PlannerStats stats;
  GlobalPath path;     ///< empty unless success
  Plan plan;           ///< the complete plan (with plan_regrasps), empty unless success
};

/// Throws InvalidInput for malformed requests (sizes, NaN, non-positive timeout);
/// a planning failure is a result with success = false and a status.
PlanResult planIKSwitch(const PlanRequest& request);

}  // namespace ikswitch
