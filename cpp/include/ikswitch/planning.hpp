// One-call planning: builds the OMPL objects (CompositeStateSpace,
// SpaceInformation, ProblemDefinition, IKSwitchPlanner) for a closed-chain
// query and runs it. The Python `ikswitch.plan` calls this.
#pragma once

#include <cstdint>
#include <functional>
#include <memory>
#include <string>

#include "ikswitch/planner_parameters.hpp"
#include "ikswitch/stage1/ikswitch_planner.hpp"

namespace ikswitch {

struct PlanRequest {
  std::shared_ptr<const ClosedChainSystem> system;
  CompositeConfig start;
  Pose goal = Pose::Identity();
  SamplingBox box;
  double timeout = 10.0;  ///< s
  std::uint64_t seed = 1;
  /// Designated goal configurations (ObjectPoseGoal::setConfigurations); empty: any
  /// configuration at the goal pose (the planner roots `goal_configs` of them).
  std::vector<CompositeConfig> goal_configurations;
  /// Every planner parameter (planner_parameters.hpp: the registry, with defaults and ranges).
  PlannerParameters parameters;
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
