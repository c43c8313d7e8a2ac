// Stage 2 of the IK-switch planner (Algorithm 3, PlanIKSwitch, of Xian et al.,
// RA-L 2017): turns one IK-switch request of the global path into motions.
//
// For a request at object pose T (arms A switch from `before` to `after`):
//   1. sample placements near T: the object rests on a support surface through
//      a vertex, an edge or a face of its convex hull (placementCandidates), at
//      T and at `placement_tries - 1` randomly perturbed poses (the paper's
//      retries), `candidates_per_try` placements each;
//   2. screen and rank each try's placements before anything is tracked
//      (screenPlacement): static equilibrium with each switching arm released
//      in turn (the other arms hold: finger contacts with friction, bounded
//      grip force) and its margin (the grip force left); reachability: every
//      arm has an IK solution at the placement in the branch it holds the
//      object with before and after the switch, away from its joint limits;
//      placements that failed before in the same way (SwitchMemory) are
//      skipped. The rest are tried best first (steps 3-5);
//   3. ComputePath2: the closed-chain path from `before` down to the placement
//      and the one from `after` down to it (the new IK branches), tracked;
//   4. for each switching arm, one at a time: release, transit (retreat along
//      the approach axis, OMPL RRTConnect in joint space to the new IK solution's
//      retreat configuration, approach), grasp. The object and the holding
//      arms are obstacles;
// The descent keeps the collision world's clearance to everything down to the
// clearance + 1 mm above the support; from there on, and until the object leaves
// the placement, it may touch the bodies of that support only
// (ClosedChainSystem::supportBodies), and keeps the clearance to the rest.
//   5. the closed-chain path back up to T with the new branches.
// Steps 2-5 at one given placement are planAtPlacement; a descent or a transit
// that fails is remembered (SwitchMemory) when plan() is given a memory.
#pragma once

#include <functional>
#include <memory>
#include <optional>
#include <random>
#include <string>
#include <vector>

#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/stage2/placement.hpp"
#include "ikswitch/plan.hpp"
#include "ikswitch/stage2/static_equilibrium.hpp"
#include "ikswitch/stage2/switch_memory.hpp"

namespace ikswitch {

struct SwitchOptions {
  int placement_tries = 5;               ///< perturbed object poses tried per request (paper: 5)
  int candidates_per_try = 9;            ///< placements (features, lateral shifts) tried per pose
  double pose_perturbation = 0.03;       ///< m, translation perturbation of the retries
  double rotation_perturbation = 0.15;   ///< rad, rotation perturbation of the retries
  PlacementOptions placement;
  double retreat_distance = 0.05;        ///< m along -z of the TCP before and after the transit
  /// s of RRTConnect per transit. 0.1 (chosen; it was 0.5): on 50 seeds of each of the five
  /// shipped cells every transit that succeeded did so within 0.1 s (the plans at 0.1 and at
  /// 0.5 s are the same), while a transit that fails (the arm's goal branch unreachable
  /// between the other arms and the object) spends the whole budget: the three-UR5 cell's
  /// mean planning time fell from 1.58 to 1.28 s, the UR5 bar's from 0.47 to 0.40 s.
  double transit_timeout = 0.1;
  double transit_resolution = 0.02;      ///< rad, joint step of the transit waypoints and their collision checks
  double finger_friction = 0.5;          ///< finger pad - object Coulomb coefficient (chosen: rubber pads)
  double max_grip_force = 100.0;         ///< N (reference: 100 N)
  /// m, half length of a finger pad along TCP x; negative: each arm's own, from the
  /// finger shapes on its last frame (SwitchPlanner::padHalfLengths).
  double pad_half_length = -1;
  /// A placement is in static equilibrium only with this reserve: the check divides every
  /// friction coefficient (finger pads and supports) and the grip bound by it (>= 1; 1: none).
  /// The LP finds some distribution of the contact forces, while a placed object loads its
  /// contacts as their compliance decides (a hand holding it a fraction of a millimetre above
  /// its support carries it all until it slips down): a placement the LP finds feasible only at
  /// the friction limit or the grip bound slips in execution. 1.25 (chosen): 1.5 cost the
  /// three-UR5 cell twice the planning time, 1.2 already refuses the chair placement that slid.
  double statics_safety_factor = 1.25;
  EquilibriumOptions equilibrium;
  /// What the planner remembers of failed switches and placements (IKSwitchPlanner).
  SwitchMemoryOptions memory;
};

/// The result of an IK switch at one placement (SwitchPlanner::planAtPlacement).
enum class SwitchStatus {
  Planned,        ///< the segments are planned
  NoEquilibrium,  ///< the object is not in static equilibrium with a switching arm released
  Unreachable,    ///< an arm has no collision-free IK solution at the placement in its branch, away from its limits
  NoPath,         ///< no closed-chain path down to the placement from `before` or from `after`
  NoTransit,      ///< a switching arm found no collision-free transit
  Stopped,        ///< the caller's stop condition became true
};

/// Placements of the IK-switch requests: every one tried (screened) and why the
/// ones that did not work failed: no static equilibrium and out of reach (found
/// by the screening), known to fail (SwitchMemory), no closed-chain descent, no
/// transit (found by tracking and transit planning).
struct SwitchStats {
  int placements_tried = 0, equilibrium_failures = 0, reach_failures = 0, known_failures = 0, path_failures = 0,
      transit_failures = 0;
};

/// The screening of one placement for a request (SwitchPlanner::screenPlacement).
struct PlacementScreen {
  SwitchStatus status = SwitchStatus::Planned;  ///< Planned: worth tracking; else NoEquilibrium or Unreachable
  std::vector<EquilibriumResult> equilibrium;   ///< one per switching arm released (request order)
  double equilibrium_margin = 0;  ///< the smallest share of max_grip_force left over by the holding arms, in [0, 1]
  double reach_margin = 0;        ///< the smallest normalised distance from a joint limit of the arms' IK solutions there, in [0, 1]
  /// The configurations at the placement in the branches of `before` and of
  /// `after` (where the descents would end), when reachable.
  CompositeConfig before_at, after_at;
  double score() const { return std::min(equilibrium_margin, reach_margin); }
};


class SwitchPlanner {
 public:
  SwitchPlanner(std::shared_ptr<const ClosedChainSystem> system, std::shared_ptr<const ClosedChainTracker> tracker,
                SwitchOptions options = {});
  const SwitchOptions& options() const { return options_; }

  /// The segments of one IK switch: a transfer down to the placement; release,
  /// transit and grasp of each switching arm; a transfer back up. Empty optional
  /// (and `why`) when no placement works. Geometric: the segments are timed
  /// after planning (Python, ikswitch.timing).
  /// `stop` (may be empty) is polled between placements and inside every transit
  /// search; once it returns true, plan() returns nothing with `why` "stopped".
  /// With a `memory`, placements it knows to fail are skipped and the descents and
  /// transits that fail are recorded in it.
  std::optional<std::vector<PlanSegment>> plan(TrackerWorkspace& ws, const SwitchRequest& request,
                                               std::mt19937_64& rng, const std::function<bool()>& stop,
                                               SwitchStats& stats, std::string& why,
                                               SwitchMemory* memory = nullptr) const;

  /// Step 2 at one placement, nothing tracked: static equilibrium with each
  /// switching arm released (and its margin), and reachability: each arm's IK
  /// solution at the placement in the branch of `before` and of `after` (the
  /// analytic solution nearest to it, or differential IK from it for arms without
  /// an analytic solver), away from the joint limits (the margin), and the arms
  /// there collision free (the object may touch the support). Most descents that
  /// fail end in such a configuration; the screening finds them without tracking.
  PlacementScreen screenPlacement(TrackerWorkspace& ws, const SwitchRequest& request,
                                  const Placement& placement) const;

  /// Steps 2-5 at one given placement (object pose and support contacts, as from
  /// placementCandidates): static equilibrium with each switching arm released,
  /// the closed-chain paths down from `before` and from `after`, and for each
  /// switching arm in `request.arms` order a release, a transit and a grasp,
  /// then the path back up. On Planned, `segments` holds them (as plan() returns
  /// them); otherwise it is left unchanged. Counts the placement and its failure
  /// in `stats`. Draws one transit seed per switching arm from `rng`.
  SwitchStatus planAtPlacement(TrackerWorkspace& ws, const SwitchRequest& request, const Placement& placement,
                               std::mt19937_64& rng, const std::function<bool()>& stop,
                               std::vector<PlanSegment>& segments, SwitchStats& stats) const;

  /// Distance from each arm's TCP to the object surface along its TCP y (the finger
  /// half opening on the object), from the object's collision box holding the TCP, else
  /// from the object's convex hull.
  const std::vector<double>& graspHalfWidths() const { return half_widths_; }
  /// Half the length along TCP x of each arm's finger pads (the statics' line contacts):
  /// SwitchOptions::pad_half_length, or when it is negative, found in the shapes on the
  /// arm's last frame that lie on one side of the TCP along TCP y and that the closing
  /// line runs through (0: no such shapes, point contacts).
  const std::vector<double>& padHalfLengths() const { return pad_half_lengths_; }

  /// The static-equilibrium check of the object at `object_pose` on `contacts`,
  /// held by every arm except `released`.
  EquilibriumResult equilibrium(const Pose& object_pose, const std::vector<SupportContact>& contacts,
                                int released) const;

 private:
  // Steps 3-5 at a screened placement.
  SwitchStatus attemptPlacement(TrackerWorkspace& ws, const SwitchRequest& request, const Placement& placement,
                                const std::vector<EquilibriumResult>& eq, std::mt19937_64& rng,
                                const std::function<bool()>& stop, std::vector<PlanSegment>& segments,
                                SwitchStats& stats, SwitchMemory* memory) const;
  bool knownFailure(const SwitchMemory& memory, const SwitchRequest& request, const Placement& placement,
                    const PlacementScreen& screen) const;
  // The joint vector of `arm` at the placement pose in the branch of `from` (see
  // screenPlacement), if any.
  std::optional<Eigen::VectorXd> branchSolution(int arm, const Pose& object, const Eigen::VectorXd& from) const;
  std::optional<std::vector<CompositeConfig>> descend(TrackerWorkspace& ws, const CompositeConfig& from,
                                                      const Placement& place) const;
  // The released arm's retreat, free motion and approach; the object rests on the
  // environment bodies `resting` (its support).
  std::optional<std::vector<CompositeConfig>> transit(TrackerWorkspace& ws, const CompositeConfig& c, int arm,
                                                      const Eigen::VectorXd& goal, const std::vector<int>& resting,
                                                      std::uint64_t seed, const std::function<bool()>& stop) const;
  std::optional<std::vector<CompositeConfig>> retreat(TrackerWorkspace& ws, const CompositeConfig& c, int arm,
                                                      const std::vector<int>& resting) const;
  // RRTConnect in the joint space of `arm` from its joints in `c` to `goal` (the
  // other arms and the object as in `c`), shortcut and interpolated at
  // transit_resolution: the arm's joint vectors, first and last included.
  std::optional<std::vector<Eigen::VectorXd>> freeMotion(CollisionWorkspace& cws, const CollisionQuery& query,
                                                         const CompositeConfig& c, int arm, const Eigen::VectorXd& goal,
                                                         std::uint64_t seed, const std::function<bool()>& stop) const;

  std::shared_ptr<const ClosedChainSystem> system_;
  std::shared_ptr<const ClosedChainTracker> tracker_;
  SwitchOptions options_;
  ConvexHull hull_;
  std::vector<double> half_widths_, pad_half_lengths_;
};

/// The segments of an IK switch (SwitchPlanner::plan) played backwards, the
/// switch from `after` to `before`: transfers and transits run the other way,
/// each grasp becomes the release of the same arm at the same placement (with
/// that release's contacts and equilibrium, which depend on the object pose and
/// the released arm only) and each release a grasp.
std::vector<PlanSegment> reversedSwitch(const std::vector<PlanSegment>& segments);

}  // namespace ikswitch
