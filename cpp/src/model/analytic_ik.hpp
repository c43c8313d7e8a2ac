// Internal: the choice of a closed-form solver for a 6R chain. The solvers are
// tried in turn, each on the chain as given and with its joint order reversed:
//   OPW (opw_ik.hpp): ortho-parallel basis, spherical wrist (most industrial arms);
//   UR (ur_ik.hpp): axes 2, 3, 4 parallel, axes 5, 6 meeting (Universal Robots);
//   Pieper (pieper_ik.hpp): spherical wrist and two intersecting axes among the first three.
// A solver is kept only after it re-finds sampled configurations of the chain
// (a self-check against tolerances at the edge of the class tests).
#pragma once

#include <memory>
#include <string>

#include "model/ik_geometry.hpp"

namespace ikswitch::detail {

/// The first solver that applies, or null with `reason` saying why none does.
/// `self_check` false skips the self-check (for chains of a family already checked,
/// such as a 7-DOF arm's at more values of its held joint).
std::shared_ptr<const Analytic6> makeAnalytic6(const Chain6& chain, std::string& reason, bool self_check = true);

/// Tip pose of a Chain6 at q (product of exponentials).
Pose chainFk(const Chain6& chain, const Solution6& q);

}  // namespace ikswitch::detail
