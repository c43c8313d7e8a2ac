// SwitchMemory: what stage 2 of the IK-switch planner learned, during one query,
// from the IK switches and the placements it could not plan, so that a failure
// is paid for once.
//
// The paper (Xian et al., RA-L 2017, section IV-C) blacklists a small ball of
// object poses (range / 20) around a switch that failed. On an object or cell
// the parameters were not tuned for, the next requests of the trees land just
// outside that ball, with the same arms switching between the same IK
// branches, and fail again for the same reasons: stage 2 then eats the time
// budget. The memory keeps two things:
//
//  * Families of failed IK-switch requests. A family is a region of composite
//    configurations: the same arms switch, every arm's joint vector before the
//    switch (which fixes the object pose through the closed chain) and every
//    switching arm's vector after it within `family_tolerance` (max norm, rad)
//    of the family's first failed request, in either direction (a goal-tree
//    edge is run backwards). Once a family has failed `family_failures` times,
//    stage 1 makes no new request in it and a global path through one fails
//    without stage 2 (refuses()).
//  * Placements that failed for a reason that another request could meet
//    again: no closed-chain descent from a configuration to the placement, no
//    transit of an arm between two joint vectors there. A placement within
//    `placement_translation` and `placement_rotation` of a remembered one,
//    reached from a configuration within `family_tolerance`, is skipped
//    (knownPlacementFailure()). (No static equilibrium is not remembered: the
//    LP is cheap and is checked again, exactly, before anything is tracked.)
//
// The memory belongs to one query: IKSwitchPlanner clears it with its trees.
#pragma once

#include <vector>

#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/stage2/placement.hpp"

namespace ikswitch {

struct SwitchMemoryOptions {
  /// Failed requests after which a family is refused; 0: families are never refused.
  int family_failures = 2;
  /// rad, max-norm joint distance of a request (and of a placement's start) to a
  /// family's (and a remembered placement's) first one.
  double family_tolerance = 0.3;
  /// m and rad: two placements nearer than both share a remembered failure.
  double placement_translation = 0.02;
  double placement_rotation = 0.1;
};

/// Why a placement failed, of the reasons SwitchMemory remembers.
enum class PlacementFailure {
  Descent,  ///< no closed-chain path from `from` down to the placement
  Transit,  ///< arm `arm` found no transit from `from`'s joints to `to` at the placement
};

class SwitchMemory {
 public:
  /// Throws InvalidInput on a negative count or a negative or non-finite tolerance.
  explicit SwitchMemory(SwitchMemoryOptions options = {});
  const SwitchMemoryOptions& options() const { return options_; }
  void clear();

  /// Records a request that stage 2 could not plan; returns the failures of its
  /// family so far (this one included).
  int recordFailure(const SwitchRequest& request);
  /// Is `request` (in either direction) in a family that failed `family_failures` times?
  bool refuses(const SwitchRequest& request) const;
  /// The failures recorded for the family of `request` (0: none).
  int familyFailures(const SwitchRequest& request) const;
  int families() const { return static_cast<int>(families_.size()); }

  /// Records a placement that failed: for Descent, `from` is the configuration
  /// the descent started from (`arm` and `to` unused); for Transit, `from` is the
  /// configuration at the placement and `to` the joint vector `arm` had to reach.
  void recordPlacement(const Pose& placement, PlacementFailure why, const CompositeConfig& from, int arm = -1,
                       const Eigen::VectorXd& to = {});
  /// Has a descent from `from` to a placement like `placement` failed?
  bool knownDescentFailure(const Pose& placement, const CompositeConfig& from) const;
  /// Has a transit of `arm` from `from` to `to` at a placement like `placement` failed?
  bool knownTransitFailure(const Pose& placement, const CompositeConfig& from, int arm, const Eigen::VectorXd& to) const;
  int placements() const { return static_cast<int>(placements_.size()); }

 private:
  struct Family {
    SwitchRequest first;
    int failures = 0;
  };
  struct FailedPlacement {
    Pose pose;
    PlacementFailure why;
    CompositeConfig from;
    int arm;
    Eigen::VectorXd to;
  };
  int familyOf(const SwitchRequest& request) const;
  bool samePlacement(const Pose& a, const Pose& b) const;

  SwitchMemoryOptions options_;
  std::vector<Family> families_;
  std::vector<FailedPlacement> placements_;
};

}  // namespace ikswitch
