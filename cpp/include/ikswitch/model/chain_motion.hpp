// The motion of a closed chain driven by one of its arms: at every sample of a
// timed leader motion, the other arms (the followers) re-solved to hold the
// object where the leader's hand holds it, with the joint velocities and
// accelerations that keep them there. The timing stage (Python ikswitch.timing)
// calls it at the knots of every closed-chain transfer.
//
// With T_L = fk_L(q_L), the object is at T_obj = T_L G_L^-1 and follower f must
// reach T_obj G_f: Newton steps on the world pose error from the given guess.
// The follower's hand moves rigidly with the leader's (r = p_f - p_L):
//   w_f = w_L,   v_f = v_L + w x r,
//   dw_f = dw_L, a_f = a_L + dw x r + w x (w x r),
//   qd_f = J_f^-1 (v_f; w_f),   qdd_f = J_f^-1 ((a_f; dw_f) - dJ_f qd_f),
// with (v_L; w_L) = J_L qd_L, (a_L; dw_L) = J_L qdd_L + dJ_L qd_L, and dJ qd the
// derivative of the Jacobian along qd (a central difference over 1e-6 rad).
// J^-1 is a damped least-squares inverse toward a reference motion (the path's
// derivatives when given): exact away from singularities (damping 1e-9); where a
// singular value of J_f falls below 0.04 its direction is damped more, the closer
// the more (Chiaverini's selective damping), and follows the reference there
// instead of growing like 1 / sigma: a follower whose path crosses a singularity
// (a UR5's wrist through q5 = 0) moves its joints there as its path does, and its
// Newton steps keep the path's guess along that direction (the hand's error this
// leaves is the guess's, the planner's tracking tolerance). A redundant follower's
// joints within 0.01 rad of a limit are weighted (weighted least norm) so that the
// Newton steps move the others and leave those at their guesses' (the planner's
// tracking holds a joint at its limit; the minimum-norm correction of the small
// grasp error between waypoints took it past). Where either is at work, qd_f and
// qdd_f are central differences of the positions along the motion, so that they
// agree with them. A follower of more
// than 6 joints also moves in J_f's null space as the path does: qd_f =
// J_f^+ (v_f; w_f) + (I - J_f^+ J_f) qd_path_f, and the same for qdd_f, so that its
// velocities agree with its positions (which follow the path's guesses in the null
// space).
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"

namespace ikswitch {

struct ChainMotion {
  std::vector<Eigen::MatrixXd> q, qd, qdd;  ///< per arm (k, n_i); the leader's as given
  std::vector<Pose> object;                 ///< per sample, the object pose (world)
  Eigen::MatrixXd object_velocity;          ///< (k, 6): linear (of the object frame's origin) and angular, world
  double residual = 0.0;                    ///< largest remaining hand pose error of a follower (m or rad)
};

/// `q`: per arm (k, n_i) joint positions (the followers' are the Newton steps'
/// starting guesses); `qd_leader`, `qdd_leader`: (k, n_leader); `qd_path`,
/// `qdd_path` (optional, per arm (k, n_i)): the derivatives of the path the
/// guesses lie on, whose null-space part a redundant follower keeps. Throws
/// InvalidInput on mismatched sizes or a bad leader index.
ChainMotion followLeader(const ClosedChainSystem& system, int leader, const std::vector<Eigen::MatrixXd>& q,
                         const Eigen::MatrixXd& qd_leader, const Eigen::MatrixXd& qdd_leader,
                         const std::vector<Eigen::MatrixXd>* qd_path = nullptr,
                         const std::vector<Eigen::MatrixXd>* qdd_path = nullptr);

}  // namespace ikswitch
