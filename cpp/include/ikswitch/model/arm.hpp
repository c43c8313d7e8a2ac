// A serial arm: kinematic model read from URDF (urdfdom), forward kinematics,
// world-frame Jacobian, every inverse-kinematics solution of a pose, damped
// least-squares differential IK and the IK score of Xian et al. (RA-L 2017).
//
// An Arm is immutable once built and safe to share between threads: every
// query takes its inputs as arguments and keeps no mutable state.
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ikswitch/model/geometry.hpp"
#include "ikswitch/core/pose_utils.hpp"

namespace ikswitch {

namespace detail {
class Analytic6;
class NumericIk;
class RedundantIk;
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

/// How Arm::ik resolves the redundancy of a 7-joint arm: one joint (the
/// redundancy joint) is held at each value of a grid and the other six are
/// solved in every branch (closed form where the six-joint chain left has one,
/// numeric otherwise). A pose then has a finite set of solutions spread over its
/// self-motion: the held joint's values cover its range evenly (one per cell of
/// equal cells), and at each value every branch of the other six joints is there.
/// A pose with no solution at any grid value is solved at the centres of the half
/// cells, then of the quarter cells, down to 1/16 of a cell (grids only, closed form only).
struct RedundancyOptions {
  /// The joint held, by name. Empty: the first of joints 3, 7, 1, 5, 2, 4, 6 (in
  /// that order) whose holding leaves a closed form for the other six (KUKA iiwa:
  /// joint 3, Franka Panda: joint 7), else joint 3.
  std::string joint;
  /// Grid size: the values are the centres of `samples` equal cells of the joint's
  /// range ([-pi, pi) for a continuous joint). Unset: kDefaultRedundancySamples.
  /// Not with `values`.
  std::optional<int> samples;
  /// Explicit values instead of a grid (each within the joint's limits).
  std::vector<double> values;
};
/// The default grid size: 8 values (for a 340 deg joint range, 42.5 deg apart), so up to
/// 64 branches per pose (Panda: 8 on average within its limits, iiwa: 43), few enough
/// for the combinations of two arms in ClosedChainSystem::ikCombinations (README).
inline constexpr int kDefaultRedundancySamples = 8;

/// Options of Arm::ik.
struct IkOptions {
  /// Arms with 7 joints only (an error for others; unset: the defaults of RedundancyOptions).
  std::optional<RedundancyOptions> redundancy;
};

struct DiffIkResult {
  enum class Status { Converged, JointLimit, NotConverged };
  Status status = Status::NotConverged;
  Eigen::VectorXd q;            ///< the last iterate, always within limits
  double error_sq = 0.0;        ///< squared pose error of q
  int iterations = 0;
  int limit_joint = -1;         ///< the joint clamped at a limit when status == JointLimit
  /// When status == Converged: the chain at q (world joint axes and origins, the tip
  /// pose), which a following diffIk into this result from exactly this q reuses
  /// for its first iterate rather than walking the chain again (a tracker starts
  /// each check point's diffIk where the previous one converged).
  std::vector<Eigen::Vector3d> axes, origins;
  Pose tip = Pose::Identity();
  bool chain_at_q = false;
};

class Arm {
 public:
  /// Reads the chain from `base_link` to `tip_link` of a URDF file. `base_pose`
  /// places the base link in the world; the base need not be the URDF's root
  /// (the links above it are not part of the arm). Fixed joints are folded into
  /// the chain; continuous joints have limits -inf and +inf (IK and samplers
  /// treat them as angles, sampled in [-pi, pi]). Links off the chain (fingers)
  /// move with the chain link they hang on, at `options.joint_positions`.
  /// Meshes resolve and are checked as `options` says (geometry.hpp).
  /// Throws InvalidInput for a missing or malformed file, an unknown link, a base
  /// that is not an ancestor of the tip, or a mesh that does not resolve or read.
  Arm(const std::string& urdf_path, const std::string& base_link, const std::string& tip_link,
      const Pose& base_pose = Pose::Identity(), const ModelOptions& options = {});
  static Arm fromUrdfString(const std::string& xml, const std::string& base_link, const std::string& tip_link,
                            const Pose& base_pose = Pose::Identity(), const ModelOptions& options = {});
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
  /// fk(q) and jacobian(q) from one pass along the chain (the same numbers).
  void fkJacobian(const Eigen::VectorXd& q, Pose& T, Eigen::Matrix<double, 6, Eigen::Dynamic>& J) const;
  /// dJ/dt(q, qd) qd: the tip's acceleration (v; w, world) at q moving with qd without
  /// joint acceleration, in closed form (each joint axis turns with the links before
  /// it and its point moves with them).
  Eigen::Matrix<double, 6, 1> jacobianRate(const Eigen::VectorXd& q, const Eigen::VectorXd& qd) const;

  /// Every IK solution of the world tip pose `T` within the joint limits,
  /// 2*pi-shifted copies included. 6 joints: closed form for ortho-parallel arms
  /// with a spherical wrist (OPW), arms with three parallel axes (UR type) and arms
  /// with a spherical wrist or shoulder and two intersecting axes (Pieper), numeric
  /// (multi-start, deduplicated) otherwise. 7 joints: the redundancy joint at each
  /// of its values (RedundancyOptions), the other six as for 6 joints. An
  /// unreachable pose gives an empty vector; a pose with NaN is InvalidInput.
  std::vector<Eigen::VectorXd> ik(const Pose& T) const;
  /// The same into `out`, reusing the joint vectors already there (no allocation
  /// for a caller that keeps `out` between calls and gets as many solutions).
  void ik(const Pose& T, std::vector<Eigen::VectorXd>& out) const;
  /// The solution of ik(T) nearest to `from` in the largest joint difference (the
  /// first of ik()'s order among equally near ones), or none. The same answer as a
  /// scan of ik(T); a 7-joint arm's closed form solves only at the redundancy values
  /// that can hold a nearer solution (nearest values first).
  std::optional<Eigen::VectorXd> ikNearest(const Pose& T, const Eigen::VectorXd& from) const;
  /// The numeric solver alone: `restarts` random starts (seeded), deduplicated
  /// (7 joints: at each redundancy value, `restarts` starts each).
  std::vector<Eigen::VectorXd> ikNumeric(const Pose& T, int restarts = 64, unsigned seed = 1) const;
  bool hasAnalyticIk() const;
  /// Why the analytic solver does not apply (empty when it does).
  const std::string& analyticIkReason() const { return analytic_reason_; }
  /// The analytic solver; throws UnsupportedModel (with the reason) when it does not apply.
  std::vector<Eigen::VectorXd> ikAnalytic(const Pose& T) const;
  /// Which solver ik() uses, in words (e.g. "closed form: three parallel axes (UR type)").
  std::string ikMethod() const;

  /// The same model with other IK options (the solvers are rebuilt). Throws
  /// InvalidInput for options that do not apply or are out of range.
  Arm withIkOptions(const IkOptions& options) const;
  /// The IK options in force, resolved: for a 7-joint arm the redundancy joint's
  /// name and its values (`samples` set when they are a grid).
  const IkOptions& ikOptions() const { return ik_options_; }
  /// Index of the redundancy joint (-1 unless the arm has 7 joints) and its values.
  int redundancyJoint() const;
  const std::vector<double>& redundancyValues() const;
  /// 7-joint arms: every solution with the redundancy joint at `value` (any value
  /// within its limits), as ik() at one value of the grid.
  std::vector<Eigen::VectorXd> ikAt(const Pose& T, double value) const;

  /// Damped least-squares iterations from `q0` towards `target` (world tip pose),
  /// clamping at the joint limits.
  DiffIkResult diffIk(const Pose& target, const Eigen::VectorXd& q0, const DiffIkOptions& options = {}) const;
  /// The same into `result`, reusing its storage (no heap allocation for a caller
  /// that keeps `result` between calls) and, when `q0` is exactly the q at which
  /// `result` converged, its chain (see DiffIkResult::chain_at_q): the same numbers.
  void diffIk(const Pose& target, const Eigen::VectorXd& q0, const DiffIkOptions& options, DiffIkResult& result) const;

  /// The paper's IK score (q_upper - q)^T (q - q_lower): larger is farther from the limits.
  double ikScore(const Eigen::VectorXd& q) const;

  /// Collision shapes of the links rigidly attached to the chain, with the index of
  /// the frame they move with (0 = base, i+1 = after joint i, as framePoses()).
  struct LinkShape {
    int frame = 0;
    PlacedShape placed;  ///< `local` is relative to that frame
  };
  const std::vector<LinkShape>& linkShapes() const { return shapes_; }
  /// How the arm's meshes are checked (ModelOptions::mesh_collision).
  MeshCollision meshCollision() const { return mesh_collision_; }
  /// The same model with its meshes checked another way (cheap: meshes are shared).
  Arm withMeshCollision(MeshCollision mode) const;

 private:
  Arm() = default;
  static Arm build(const std::string& xml, const std::string& what, const std::string& urdf_dir,
                   const std::string& base_link, const std::string& tip_link, const Pose& base_pose,
                   const ModelOptions& options);
  void finalize();
  void configureIk(const IkOptions& options);
  void analyticInto(const Pose& T, std::vector<Eigen::VectorXd>& out) const;

  std::string name_, base_link_, tip_link_, source_;
  Pose base_pose_ = Pose::Identity();
  std::vector<ArmJoint> joints_;
  Pose tip_offset_ = Pose::Identity();
  Eigen::VectorXd lower_, upper_, velocity_, acceleration_;
  std::vector<LinkShape> shapes_;
  IkOptions ik_options_;
  std::shared_ptr<const detail::Analytic6> analytic6_;     // 6 joints, closed form
  std::shared_ptr<const detail::RedundantIk> redundant_;  // 7 joints
  std::string analytic_reason_;
  MeshCollision mesh_collision_ = kDefaultMeshCollision;
  std::shared_ptr<const detail::NumericIk> numeric_;
};

}  // namespace ikswitch
