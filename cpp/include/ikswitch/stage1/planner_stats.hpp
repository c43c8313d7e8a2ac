// PlannerStats: what one solve() of the IK-switch planner did and how long each
// part took. The columns of Table I of Xian et al., RA-L 2017 (section V-B:
// stage-2 failures, global planning time, regrasp planning time, total), plus
// the planner's own counters (iterations, tree sizes, tracking calls, why stage
// 2 rejected placements).
#pragma once

#include <cstddef>
#include <cstdint>

namespace ikswitch {

struct PlannerStats {
  /// s: stage 1 (global path), stage 2 (IK-switch moves), smoothing and time
  /// parameterisation; total = all three.
  double total_time = 0, global_time = 0, regrasp_time = 0, postprocess_time = 0;
  std::uint64_t iterations = 0;
  std::size_t start_tree = 0, goal_tree = 0;  ///< vertices
  int regrasps = 0;          ///< IK switches on the returned path
  int stage2_failures = 0;
  int reorganizations = 0;   ///< stage-2 failures after which a subtree moved to the other tree (section IV-C)
  int goal_configs = 0;      ///< goal composite configurations rooted in the goal tree
  std::uint64_t tracking_calls = 0;
  /// Stage 2 in detail: IK switches planned (switch_cache_hits of them reused
  /// from an earlier global path), placements tried and why they were rejected.
  int switch_plans = 0, switch_cache_hits = 0;
  int placements_tried = 0, equilibrium_failures = 0, path_failures = 0, transit_failures = 0;
};

}  // namespace ikswitch
