// A complete geometric plan: closed-chain transfers and the IK-switch moves
// between them (release, transit of the free arm, grasp). It is not timed: the
// Python pipeline's timing stage (ikswitch.timing) turns it into smooth timed
// trajectories and timed gripper actions (plan format v2).
#pragma once

#include <string>
#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"
#include "ikswitch/stage2/static_equilibrium.hpp"

namespace ikswitch {

struct PlanSegment {
  enum class Kind {
    Transfer,  ///< closed chain: every arm holds the object, which moves
    Release,   ///< `arm` opens its gripper; the object rests on a support (one config)
    Transit,   ///< `arm` moves alone (retreat, free motion, approach); the object rests
    Grasp,     ///< `arm` closes its gripper again, at the same grasp (one config)
  };
  Kind kind = Kind::Transfer;
  int arm = -1;  ///< the arm of a Release, Transit or Grasp
  /// Composite configurations (every arm's joints and the object pose): the
  /// collision-checked waypoints of the path. A Transfer's object moves and all arms
  /// follow; in a Transit only `arm`'s joints change.
  std::vector<CompositeConfig> configs;
  /// Release: the support contacts the object rests on and the forces of the
  /// static-equilibrium check with `arm` released.
  std::vector<SupportContact> contacts;
  EquilibriumResult equilibrium;
};

struct Plan {
  std::vector<PlanSegment> segments;
};

const char* segmentKindName(PlanSegment::Kind k);

}  // namespace ikswitch
