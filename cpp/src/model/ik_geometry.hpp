// Internal: what every closed-form IK solver of ikswitch shares.
//
//  - Chain6: a 6R chain in product-of-exponentials form (Murray, Li and Sastry,
//    "A Mathematical Introduction to Robotic Manipulation", 1994, ch. 3): the
//    joint axes w_i through points p_i and the tip pose M, all at q = 0 in the
//    arm's base frame, read off the URDF chain. T(q) = e^{xi_1 q_1} ... e^{xi_6 q_6} M.
//  - The Paden-Kahan subproblems 1-3 (ibid., 3.2.2) the solvers are made of.
//  - Expansion of raw branch solutions (angles in (-pi, pi]) into every
//    2*pi-shifted copy inside the joint limits.
#pragma once

#include <Eigen/Core>
#include <Eigen/Geometry>
#include <array>
#include <string>
#include <vector>

#include "ikswitch/core/pose_utils.hpp"
#include "ikswitch/model/arm.hpp"

namespace ikswitch::detail {

constexpr double kPi = 3.14159265358979323846;
constexpr double kAxisTol = 1e-7;   // on products of unit vectors (parallel, perpendicular)
constexpr double kPointTol = 1e-7;  // metres (axes that meet)

using Solution6 = std::array<double, 6>;

/// A 6R chain at q = 0 (see the file comment).
struct Chain6 {
  std::array<Eigen::Vector3d, 6> w;  ///< unit joint axes
  std::array<Eigen::Vector3d, 6> p;  ///< a point on each axis
  Pose M = Pose::Identity();         ///< tip pose at q = 0
};

/// The axes, points and tip of a revolute chain at q = 0, in its base frame.
struct ChainGeometry {
  std::vector<Eigen::Vector3d> w, p;
  Pose M = Pose::Identity();
};
ChainGeometry chainGeometry(const std::vector<ArmJoint>& joints, const Pose& tip_offset);

/// The rigid motion e^{xi q} of a revolute joint (axis w through p).
Pose screwMotion(const Eigen::Vector3d& w, const Eigen::Vector3d& p, double q);

/// The 6R chain left when joint `frozen` of a 7R chain is held at `value`:
/// the axes after it are moved by that joint's motion, and so is the tip.
Chain6 freezeJoint(const ChainGeometry& g, int frozen, double value);
/// The six joints of a 6R chain given as a ChainGeometry.
Chain6 toChain6(const ChainGeometry& g);

/// The reversed chain: T^-1 = e^{xi'_1 q_6} ... e^{xi'_6 q_1} M^-1, with
/// xi'_k = -Ad(M^-1) xi_{7-k}. A solver for `reverse(c)` solves `c` with the
/// target inverted and the joint order reversed.
Chain6 reverseChain(const Chain6& c);

inline Eigen::Matrix3d rot(const Eigen::Vector3d& w, double t) { return Eigen::AngleAxisd(t, w).toRotationMatrix(); }

inline bool parallel(const Eigen::Vector3d& a, const Eigen::Vector3d& b) { return a.cross(b).norm() < kAxisTol; }

/// Distance between two lines (points a, b, unit directions u, v); `mid` is the
/// midpoint of their closest points (for parallel lines: `a`).
double lineDistance(const Eigen::Vector3d& a, const Eigen::Vector3d& u, const Eigen::Vector3d& b,
                    const Eigen::Vector3d& v, Eigen::Vector3d& mid);

/// Subproblem 1: the angle of the rotation about unit `w` that takes `u` to `v`
/// (their components normal to `w`). False when either lies on the axis.
bool subproblem1(const Eigen::Vector3d& w, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double& t);

/// Subproblem 2 about two intersecting axes (unit w1, w2, through the origin):
/// every (t1, t2) with rot(w1, t1) rot(w2, t2) u = v. Returns how many (0-2).
/// `tol` accepts a slightly negative discriminant (a pose at the boundary).
int subproblem2(const Eigen::Vector3d& w1, const Eigen::Vector3d& w2, const Eigen::Vector3d& u,
                const Eigen::Vector3d& v, std::array<double, 2>& t1, std::array<double, 2>& t2, double tol = 1e-9);

/// Subproblem 3: every t with |rot(w, t) u - v| = delta (w through the origin).
/// Returns how many (0-2); -1 when u or v lies on the axis (the distance does not depend on t).
int subproblem3(const Eigen::Vector3d& w, const Eigen::Vector3d& u, const Eigen::Vector3d& v, double delta,
                std::array<double, 2>& t);

/// a cos t + b sin t = c: every t (0-2 solutions); -1 when a = b = 0.
int solveTrig(double a, double b, double c, std::array<double, 2>& t);

/// Into (-pi, pi].
inline double wrapPi(double t) {
  while (t > kPi) t -= 2 * kPi;
  while (t <= -kPi) t += 2 * kPi;
  return t;
}

/// Appends `s` to `out` unless a branch already there equals it modulo 2*pi (|dq|_inf < tol).
void appendBranch(const Solution6& s, std::vector<Solution6>& out, double tol = 1e-9);

/// Every 2*pi-shifted copy of the branches in `raw` inside [lo, hi] (a joint
/// without finite limits keeps the one value in (-pi, pi]), written into
/// out[count], out[count + 1], ... (reusing the vectors already there, appending
/// when `out` is too short; `count` is advanced). With `fixed_index` >= 0 that
/// joint is inserted with `fixed_value` and never shifted: 7 joints.
void expandBranches(const std::vector<Solution6>& raw, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                    std::vector<Eigen::VectorXd>& out, size_t& count, int fixed_index = -1, double fixed_value = 0.0);

/// A closed-form solver of a 6R chain: every branch of a tip pose (in the
/// chain's base frame), angles in (-pi, pi], without limits or duplicates.
class Analytic6 {
 public:
  virtual ~Analytic6() = default;
  virtual void solve(const Pose& T, std::vector<Solution6>& out) const = 0;
  /// The solver's class, as said to users (e.g. "ortho-parallel, spherical wrist").
  virtual std::string family() const = 0;
};

}  // namespace ikswitch::detail
