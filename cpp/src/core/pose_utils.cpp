#include "ikswitch/core/pose_utils.hpp"

#include <cmath>
#include <sstream>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

Pose checkedPose(const Eigen::Matrix4d& T, const std::string& what, double tol) {
  if (!T.allFinite()) throw InvalidInput(what + ": the pose has NaN or infinite entries");
  if ((T.row(3) - Eigen::RowVector4d(0, 0, 0, 1)).cwiseAbs().maxCoeff() > tol)
    throw InvalidInput(what + ": the last row of a 4x4 pose must be (0 0 0 1)");
  const Eigen::Matrix3d R = T.topLeftCorner<3, 3>();
  const double orth = (R.transpose() * R - Eigen::Matrix3d::Identity()).cwiseAbs().maxCoeff();
  if (orth > tol || std::abs(R.determinant() - 1.0) > tol) {
    std::ostringstream s;
    s << what << ": the rotation part is not a rotation matrix (|R^T R - I| = " << orth
      << ", det R = " << R.determinant() << ")";
    throw InvalidInput(s.str());
  }
  Pose P = Pose::Identity();
  P.matrix() = T;
  return P;
}

void checkJointVector(const Eigen::VectorXd& q, int n, const std::string& what) {
  if (q.size() != n) {
    std::ostringstream s;
    s << what << ": expected " << n << " joint values, got " << q.size();
    throw InvalidInput(s.str());
  }
  if (!q.allFinite()) throw InvalidInput(what + ": joint values contain NaN or infinity");
}

Eigen::Matrix3d expSO3(const Eigen::Vector3d& w) {
  const double th2 = w.squaredNorm();
  Eigen::Matrix3d K;
  K << 0, -w.z(), w.y(), w.z(), 0, -w.x(), -w.y(), w.x(), 0;
  double a, b;  // sin(th)/th, (1 - cos th)/th^2
  if (th2 < 1e-12) {
    a = 1.0 - th2 / 6.0;
    b = 0.5 - th2 / 24.0;
  } else {
    const double th = std::sqrt(th2);
    a = std::sin(th) / th;
    b = (1.0 - std::cos(th)) / th2;
  }
  return Eigen::Matrix3d::Identity() + a * K + b * K * K;
}

Eigen::Vector3d logSO3(const Eigen::Matrix3d& R) {
  // Eigen's AngleAxis handles the angle-near-pi case through the symmetric part.
  const Eigen::AngleAxisd aa(R);
  return aa.angle() * aa.axis();
}

Vector6d poseError(const Pose& current, const Pose& target) {
  Vector6d e;
  e.head<3>() = target.translation() - current.translation();
  e.tail<3>() = logSO3(target.linear() * current.linear().transpose());
  return e;
}

double rotationAngle(const Eigen::Matrix3d& A, const Eigen::Matrix3d& B) {
  return Eigen::AngleAxisd(A.transpose() * B).angle();
}

}  // namespace ikswitch
