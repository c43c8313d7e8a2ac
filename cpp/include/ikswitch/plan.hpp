// A complete plan: closed-chain transfers and the IK-switch moves between
// them (release, transit of the free arm, regrasp), each segment timed.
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
    Regrasp,   ///< `arm` closes its gripper again, at the same grasp (one config)
  };
  Kind kind = Kind::Transfer;
  int arm = -1;  ///< the arm of a Release, Transit or Regrasp
  /// Composite configurations (every arm's joints and the object pose). A Transfer's
  /// object moves and all arms follow; in a Transit only `arm`'s joints change.
  std::vector<CompositeConfig> configs;
  /// Seconds from the segment's start, one per config (first 0); a time law within
  /// every joint's velocity and acceleration limits. Release/Regrasp: {0}.
  std::vector<double> times;
  /// Release: the support contacts the object rests on and the forces of the
  /// static-equilibrium check with `arm` released.
  std::vector<SupportContact> contacts;
  EquilibriumResult equilibrium;
};

struct Plan {
  std::vector<PlanSegment> segments;
  double duration() const {
    double d = 0;
    for (const auto& s : segments) d += s.times.empty() ? 0.0 : s.times.back();
    return d;
  }
};

const char* segmentKindName(PlanSegment::Kind k);

}  // namespace ikswitch
