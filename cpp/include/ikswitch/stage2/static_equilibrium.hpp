// Static equilibrium of an object resting on support surfaces and held by the
// parallel grippers of some arms, posed as a linear program (Xian et al., RA-L
// 2017, section IV-B, eq. for the gravito-inertial wrench):
//
//   w_GI = [ -m g ; -m (p_COM x g) ] = G f_all,   G = [ I_3 ... I_3 ; [p_1] ... [p_k] ],
//
// i.e. the contact forces f_i at the points p_i cancel gravity (sum f_i = -m g)
// and its moment about the world origin (sum p_i x f_i = -m p_COM x g; it is
// imposed about the COM, sum (p_i - p_COM) x f_i = 0, which is the same
// equation given the force balance, and better scaled). The forces obey the
// constraints U f_all <= b of the paper:
//
//  * Support contact i: f_i lies in its friction cone, linearised by the
//    `cone_edges` generators e_ij = n_i + mu_i (cos a_j t1 + sin a_j t2),
//    a_j = 2 pi j / cone_edges: f_i = sum_j lambda_ij e_ij, lambda_ij >= 0. The
//    pyramid is inscribed in the true cone (conservative: it accepts tangential
//    forces up to mu cos(pi / cone_edges) in every direction, up to mu along
//    the generators).
//  * Grasp k (two parallel fingers): one grip force 0 <= s_k <= max_grip_force,
//    the same squeeze on both fingers. Each pad is two contact points, at
//    +-pad_half_length along the TCP x axis; each of the four points gets a
//    normal force of exactly s_k / 2 (so each finger presses with s_k in all)
//    plus a tangential force (along TCP z and x) in the cone_edges-gon of radius
//    mu * s_k / 2 inscribed in its friction circle: f = sum_j lambda_j e_j with
//    the same generators and sum_j lambda_j = s_k / 2. Vertical slip of a
//    gripper holding the object alone therefore needs 2 mu s_k >= m g (4 points
//    x mu s_k / 2); an offset pair of points per pad resists torque about the
//    grip axis. (With the equal split the normal forces carry no moment; a
//    finger cannot pull.)
//
// The LP minimises the total grip force sum_k s_k, plus 1e-3 times the largest
// support normal force (which spreads the load over the support points instead
// of returning an arbitrary vertex of the statically indeterminate solution
// set). It is solved with COIN-OR Clp (dual simplex, unscaled, dense LU for
// small bases); a solution is accepted only if it is optimal and its wrench
// residual is below 1e-6 (1 + m |g|).
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ikswitch/core/pose_utils.hpp"

namespace ikswitch {

/// A point contact of the object with a support surface.
struct SupportContact {
  Eigen::Vector3d point = Eigen::Vector3d::Zero();      ///< world
  Eigen::Vector3d normal = Eigen::Vector3d::UnitZ();    ///< unit, pointing into the object
  double friction = 0.4;                                ///< Coulomb coefficient
};

/// A parallel two-finger grasp of a holding arm.
struct GraspContactModel {
  Pose tcp = Pose::Identity();     ///< world TCP pose; the fingers close along TCP y, approach along TCP z
  double half_width = 0.02;        ///< distance from the TCP to each finger pad along TCP y (m)
  double pad_half_length = 0.01;   ///< each pad = 2 contact points at +-this along TCP x (m)
  double friction = 0.5;           ///< finger-object Coulomb coefficient (rubber pads)
  double max_grip_force = 100.0;   ///< N, the squeeze (the same normal force on both fingers)

  /// World positions of the 4 finger contact points, in the order of
  /// EquilibriumResult::finger_forces: pad at +half_width (x = +l, -l), then pad
  /// at -half_width (x = +l, -l).
  std::vector<Eigen::Vector3d> contactPoints() const;
  /// Inward unit normals of the 4 contact points (-y_tcp for the pad at +y, +y_tcp for the other).
  std::vector<Eigen::Vector3d> contactNormals() const;
};

struct EquilibriumOptions {
  int cone_edges = 8;                               ///< generators of each linearised friction cone (>= 3)
  Eigen::Vector3d gravity{0.0, 0.0, -9.81};         ///< m/s^2, world
};

struct EquilibriumResult {
  bool feasible = false;
  std::vector<Eigen::Vector3d> support_forces;  ///< one per support contact (world, on the object), if feasible
  std::vector<Eigen::Vector3d> finger_forces;   ///< 4 per grasp (order of GraspContactModel::contactPoints), if feasible
  std::vector<double> grip_forces;              ///< one squeeze force s_k per grasp (N), if feasible
  double residual = 0.0;                        ///< largest |G f_all - w_GI| entry of the returned forces
  std::string reason;                           ///< why it is not feasible (empty if it is)
};

/// Is an object of `mass` (kg) with its centre of mass at `com_world` in static
/// equilibrium under gravity with the given support contacts and grasps?
/// Throws InvalidInput on a negative or non-finite mass, a non-finite COM or
/// contact point, a non-unit normal, a negative or non-finite friction, a TCP
/// pose that is not a rigid transform, a non-positive half width, a negative pad
/// half length or grip bound, cone_edges < 3 or a non-finite gravity.
/// No contact at all is feasible only for a zero wrench (m = 0 or g = 0).
EquilibriumResult checkStaticEquilibrium(double mass, const Eigen::Vector3d& com_world,
                                         const std::vector<SupportContact>& supports,
                                         const std::vector<GraspContactModel>& grasps,
                                         const EquilibriumOptions& options = {});

}  // namespace ikswitch
