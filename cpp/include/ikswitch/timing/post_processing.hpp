// Post-processing of a planned path into a complete geometric plan: what comes
// after stage 2 in the IK-switch planner (Xian et al., RA-L 2017, section V-B
// executes the planned trajectories "after being smoothened"; the paper does
// not say how). Here:
//   1. consecutive closed-chain transfers are merged (the robot does not stop at
//      the tree vertices in between);
//   2. each transfer is shortcut: random shortcuts (as OMPL's PathSimplifier and
//      Hauser & Ng-Thow-Hing, ICRA 2010), each one re-tracked as a closed-chain
//      path (ComputePath, Algorithm 2) and kept when the arms arrive in the same
//      IK branches and the joint-space length drops.
// The plan stays geometric (collision-checked waypoints): the timing stage of the
// Python pipeline (ikswitch.timing: TOPP-RA over splines, the closed chain
// re-solved at every knot, timed gripper actions) makes it a trajectory.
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
/// path length is shorter. A draw with no turn of the object's motion between i
/// and j is not tracked (the object already moves on the tracker's straight line
/// there: the shortcut would be the same motion). Draws from `rng`; stops early once `stop` (may be
/// empty) returns true (shortcuts are optional: the plan is valid without them).
void shortcutTransfers(std::vector<PlanSegment>& segments, const ClosedChainTracker& tracker, TrackerWorkspace& ws,
                       std::mt19937_64& rng, int attempts, const std::function<bool()>& stop);

/// The two steps in order: mergeTransfers, shortcutTransfers.
std::vector<PlanSegment> finishPlan(std::vector<PlanSegment> segments, const ClosedChainTracker& tracker,
                                    TrackerWorkspace& ws, std::mt19937_64& rng, int shortcut_attempts,
                                    const std::function<bool()>& stop);

}  // namespace ikswitch
