// PlannerStats: what one solve() of the IK-switch planner did and how long each
// part took. The columns of Table I of Xian et al., RA-L 2017 (section V-B:
// stage-2 failures, global planning time, regrasp planning time, total), plus
// the planner's own counters (iterations, tree sizes, tracking calls, why stage
// 2 rejected placements).
#pragma once

#include <cstddef>
#include <cstdint>
#include <limits>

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
  /// Stage 2 in detail: IK switches asked for (switch_cache_hits of them reused
  /// from an earlier global path, refused_paths of them refused at once),
  /// placements tried and why they were rejected (SwitchStats).
  int switch_plans = 0, switch_cache_hits = 0;
  int placements_tried = 0, equilibrium_failures = 0, reach_failures = 0, known_failures = 0, path_failures = 0,
      transit_failures = 0;
  /// IK switches that stage 2 planned (cache hits not counted): its successes.
  int stage2_successes = 0;
  /// Global paths that failed without stage 2, through a switch whose family had
  /// failed too often (SwitchMemory; counted in stage2_failures too), and paths
  /// left for later while stage 1 had its share to run (IKSwitchPlanner::setStage1Share).
  int refused_paths = 0, deferred_paths = 0;

  /// Stage-2 failures per success of stage 2 (stage2_failures / stage2_successes:
  /// the failed IK-switch plans per IK switch planned); NaN when stage 2 planned none.
  double stage2FailuresPerSuccess() const {
    return stage2_successes > 0 ? static_cast<double>(stage2_failures) / stage2_successes
                                : std::numeric_limits<double>::quiet_NaN();
  }
};

}  // namespace ikswitch
