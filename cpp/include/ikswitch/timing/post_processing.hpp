// Post-processing of a planned path into a complete timed plan: what comes
// after stage 2 in the IK-switch planner (Xian et al., RA-L 2017, section V-B
// executes the planned trajectories "after being smoothened"; the paper does
// not say how). Here:
//   1. consecutive closed-chain transfers are merged (the robot does not stop at
//      the tree vertices in between);
//   2. each transfer is shortcut: random shortcuts (as OMPL's PathSimplifier and
//      Hauser & Ng-Thow-Hing, ICRA 2010), each one re-tracked as a closed-chain
//      path (ComputePath, Algorithm 2) and kept when the arms arrive in the same
//      IK branches and the joint-space length drops;
//   3. every segment is timed, rest to rest, by the TOPP-RA-style
//      parameterisation within every joint's velocity and acceleration limits
//      (time_parameterization.hpp); all arms share one time law, so a closed
//      chain stays closed.
#pragma once

#include <functional>
#include <random>
#include <vector>

#include "ikswitch/plan.hpp"
#include "ikswitch/stage1/closed_chain_path.hpp"

namespace ikswitch {

/// Consecutive Transfer segments joined into one (the later one's first
/// configuration, equal to the earlier one's last, is dropped; times are not kept).
std::vector<PlanSegment> mergeTransfers(std::vector<PlanSegment> segments);

/// Up to `attempts` random shortcuts per Transfer segment of more than 3
/// configurations: from configuration i straight to configuration j's object
/// pose (j >= i + 3) by `tracker`, kept when every arm arrives within 1e-3 rad
/// of configuration j (which then ends the replacement) and the summed joint
/// path length is shorter. Draws from `rng`; stops early once `stop` (may be
/// empty) returns true (shortcuts are optional: the plan is valid without them).
void shortcutTransfers(std::vector<PlanSegment>& segments, const ClosedChainTracker& tracker, TrackerWorkspace& ws,
                       std::mt19937_64& rng, int attempts, const std::function<bool()>& stop);

/// Times every segment: rest to rest within every joint's velocity and
/// acceleration limits of `system`, followed at the waypoints
/// (parameterizeTimeForWaypoints); one-configuration segments get {0}. Throws
/// std::runtime_error if a parameterisation fails.
void timeSegments(std::vector<PlanSegment>& segments, const ClosedChainSystem& system);

/// The three steps in order: mergeTransfers, shortcutTransfers, timeSegments.
std::vector<PlanSegment> finishPlan(std::vector<PlanSegment> segments, const ClosedChainTracker& tracker,
                                    TrackerWorkspace& ws, std::mt19937_64& rng, int shortcut_attempts,
                                    const std::function<bool()>& stop);

}  // namespace ikswitch
