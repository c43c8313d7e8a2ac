// A serial arm: kinematic model read from URDF (urdfdom), forward kinematics,
// world-frame Jacobian, every inverse-kinematics solution of a pose, damped
// least-squares differential IK and the IK score of Xian et al. (RA-L 2017).
//
// An Arm is immutable once built and safe to share between threads: every
// query takes its inputs as arguments and keeps no mutable state.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ikswitch/model/geometry.hpp"
#include "ikswitch/core/pose_utils.hpp"

namespace ikswitch {

namespace detail {
class OpwIk;
class NumericIk;
}  // namespace detail

/// One movable joint of the chain.
struct ArmJoint {
  std::string name;
  Pose origin = Pose::Identity();  ///< from the previous moving frame to this joint at q = 0
  Eigen::Vector3d axis = Eigen::Vector3d::UnitZ();  ///< unit axis in the joint frame
  bool prismatic = false;
};

/// Options of the damped least-squares tracker (the defaults are the paper's:
/// at most 8 iterations, converged when the squared pose error < 1e-7).
struct DiffIkOptions {
  int max_iterations = 8;
  double tolerance_sq = 1e-7;   ///< on |p error|^2 + |rotation error|^2
  double damping = 1e-3;        ///< lambda of J^T (J J^T + lambda^2 I)^-1
  double max_step = 0.5;        ///< cap on |dq|_inf per iteration (rad or m)
};

struct DiffIkResult {
  enum class Status { Converged, JointLimit, NotConverged };
  Status status = Status::NotConverged;
  Eigen::VectorXd q;            ///< the last iterate, always within limits
  double error_sq = 0.0;        ///< squared pose error of q
  int iterations = 0;
  int limit_joint = -1;         ///< the joint clamped at a limit when status == JointLimit
};

class Arm {
 public:
  /// Reads the chain from `base_link` to `tip_link` of a URDF file. `base_pose`
  /// places the base link in the world. Throws InvalidInput for a missing or
  /// malformed file, an unknown link, or a base that is not an ancestor of the tip.
  Arm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link,
      const Pose& base_pose = Pose::Identity());
  static Arm fromUrdfString(const std::string& xml, const std::string& base_link,
                            const std::string& tip_link, const Pose& base_pose = Pose::Identity());
  ~Arm();
  Arm(const Arm&);
  Arm& operator=(const Arm&);
  Arm(Arm&&) noexcept;
  Arm& operator=(Arm&&) noexcept;

  int dof() const { return static_cast<int>(joints_.size()); }
  const std::string& name() const { return name_; }
  const std::string& baseLink() const { return base_link_; }
  const std::string& tipLink() const { return tip_link_; }
  const Pose& basePose() const { return base_pose_; }
  /// The same model at another base pose (cheap: the model is shared).
  Arm withBasePose(const Pose& base_pose) const;
  /// The same model with acceleration limits (URDF has none; one positive value per joint).
  Arm withAccelerationLimits(const Eigen::VectorXd& acceleration) const;

  std::vector<std::string> jointNames() const;
  const std::vector<ArmJoint>& joints() const { return joints_; }
  const Eigen::VectorXd& lower() const { return lower_; }
  const Eigen::VectorXd& upper() const { return upper_; }
  const Eigen::VectorXd& velocityLimits() const { return velocity_; }
  /// +inf unless set with withAccelerationLimits() (the Python layer reads them from
  /// `<urdf stem>_limits.json` beside the URDF when present).
  const Eigen::VectorXd& accelerationLimits() const { return acceleration_; }
  /// Fixed transform from the last moving frame to the tip.
  const Pose& tipOffset() const { return tip_offset_; }

  bool withinLimits(const Eigen::VectorXd& q, double tol = 0.0) const;

  /// World pose of the tip.
  Pose fk(const Eigen::VectorXd& q) const;
  /// World poses of the base frame (index 0) and of each moving frame after joint i (index i+1).
  void framePoses(const Eigen::VectorXd& q, std::vector<Pose>& out) const;
  /// Geometric Jacobian at the tip origin in world axes, rows (v; w).
  Eigen::Matrix<double, 6, Eigen::Dynamic> jacobian(const Eigen::VectorXd& q) const;

  /// Every IK solution of the world tip pose `T` within the joint limits,
  /// 2*pi-shifted copies included. Analytic for ortho-parallel arms with a
  /// spherical wrist, numeric (multi-start, deduplicated) otherwise.
  /// An unreachable pose gives an empty vector.
  std::vector<Eigen::VectorXd> ik(const Pose& T) const;
  /// The numeric solver alone: `restarts` random starts (seeded), deduplicated.
  std::vector<Eigen::VectorXd> ikNumeric(const Pose& T, int restarts = 64, unsigned seed = 1) const;
  bool hasAnalyticIk() const { return opw_ != nullptr; }
  /// Why the analytic solver does not apply (empty when it does).
  const std::string& analyticIkReason() const { return opw_reason_; }
  /// The analytic solver; throws UnsupportedModel (with the reason) when it does not apply.
  std::vector<Eigen::VectorXd> ikAnalytic(const Pose& T) const;

  /// Damped least-squares iterations from `q0` towards `target` (world tip pose),
  /// clamping at the joint limits.
  DiffIkResult diffIk(const Pose& target, const Eigen::VectorXd& q0, const DiffIkOptions& options = {}) const;

  /// The paper's IK score (q_upper - q)^T (q - q_lower): larger is farther from the limits.
  double ikScore(const Eigen::VectorXd& q) const;

  /// Collision shapes of the links rigidly attached to the chain, with the index of
  /// the frame they move with (0 = base, i+1 = after joint i, as framePoses()).
  struct LinkShape {
    int frame = 0;
    PlacedShape placed;  ///< `local` is relative to that frame
  };
  const std::vector<LinkShape>& linkShapes() const { return shapes_; }

 private:
  Arm() = default;
  void finalize();

  std::string name_, base_link_, tip_link_, source_;
  Pose base_pose_ = Pose::Identity();
  std::vector<ArmJoint> joints_;
  Pose tip_offset_ = Pose::Identity();
  Eigen::VectorXd lower_, upper_, velocity_, acceleration_;
  std::vector<LinkShape> shapes_;
  std::shared_ptr<const detail::OpwIk> opw_;
  std::string opw_reason_;
  std::shared_ptr<const detail::NumericIk> numeric_;
};

}  // namespace ikswitch
