// Small rigid-transform helpers shared by kinematics, collision and planning.
#pragma once

#include <Eigen/Geometry>
#include <string>

namespace ikswitch {

using Pose = Eigen::Isometry3d;
using Vector6d = Eigen::Matrix<double, 6, 1>;

/// Throws InvalidInput (naming `what`) unless `T` is a finite rigid transform:
/// last row (0 0 0 1), R^T R = I and det R = 1 within `tol`.
Pose checkedPose(const Eigen::Matrix4d& T, const std::string& what, double tol = 1e-6);

/// Throws InvalidInput unless `q` has `n` finite entries.
void checkJointVector(const Eigen::VectorXd& q, int n, const std::string& what);

/// Rotation of angle |w| about w / |w| (Rodrigues), exact for small angles.
Eigen::Matrix3d expSO3(const Eigen::Vector3d& w);

/// Inverse of expSO3: the rotation vector of R, angle in [0, pi].
Eigen::Vector3d logSO3(const Eigen::Matrix3d& R);

/// Pose error of `current` against `target` in the world frame:
/// (p_target - p_current, log(R_target R_current^T)), linear part first.
Vector6d poseError(const Pose& current, const Pose& target);

/// Geodesic angle between two rotations, in [0, pi].
double rotationAngle(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B);

/// T = T * X. When X's rotation is exactly the identity (a URDF origin or a
/// collision origin with rpy 0, the usual case), only T's translation changes,
/// by T's rotation times X's: a quarter of the product's work, and the same
/// numbers (the product's rotation would be T's, times 1 and plus zeros). Forward
/// kinematics and the collision world's body poses run at every check point.
inline void postMultiply(Pose& T, const Pose& X) {
  if (X.linear().isIdentity(0.0))
    T.translation() += T.linear() * X.translation();
  else
    T = T * X;
}

}  // namespace ikswitch
