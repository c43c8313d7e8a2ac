// The model of a closed-chain manipulation problem: k arms holding one object
// with fixed grasps, a static environment with support surfaces, and the
// collision world over all of them. Immutable and shared by every planner,
// tracker and validator (per-query buffers live in workspaces).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>
#include <vector>

#include "ikswitch/model/arm.hpp"
#include "ikswitch/collision/collision_world.hpp"
#include "ikswitch/model/geometry.hpp"

namespace ikswitch {

/// A composite configuration: one joint vector per arm and the object pose.
struct CompositeConfig {
  std::vector<Eigen::VectorXd> q;
  Pose object = Pose::Identity();
};

/// A bounded planar support: the plane z = 0 of `pose` (normal +z of `pose`),
/// |x| <= half_extents.x(), |y| <= half_extents.y() in that frame.
struct SupportSurface {
  std::string name;
  Pose pose = Pose::Identity();
  Eigen::Vector2d half_extents{1.0, 1.0};
  double friction = 0.4;  ///< Coulomb coefficient between object and surface
};

class ClosedChainSystem {
 public:
  /// `grasps[i]` is the object -> TCP transform of arm i.
  ClosedChainSystem(std::vector<Arm> arms, RigidBody object, std::vector<Pose> grasps,
                    std::vector<std::pair<RigidBody, Pose>> environment, std::vector<SupportSurface> supports = {},
                    CollisionWorldOptions options = {});

  int numArms() const { return static_cast<int>(world_->arms().size()); }
  const Arm& arm(int i) const { return world_->arms()[i]; }
  const std::vector<Arm>& arms() const { return world_->arms(); }
  const Pose& grasp(int i) const { return grasps_[i]; }
  const std::vector<Pose>& grasps() const { return grasps_; }
  const RigidBody& object() const { return object_; }
  const std::vector<SupportSurface>& supports() const { return supports_; }
  /// The environment bodies that form support surface `s` (CollisionWorld::bodiesOnPlane):
  /// an object placed on it may touch these, and only these (CollisionQuery::resting_on).
  const std::vector<int>& supportBodies(int s) const { return support_bodies_.at(s); }
  const CollisionWorld& world() const { return *world_; }
  const std::vector<std::string>& armNames() const { return arm_names_; }
  /// Sum of the arms' degrees of freedom.
  int totalDof() const { return total_dof_; }

  /// The TCP pose arm i must reach when the object is at `object`.
  Pose tcpTarget(int i, const Pose& object) const { return object * grasps_[i]; }

  /// Largest grasp residual of a configuration over the arms: position (m) and rotation (rad).
  struct Residual {
    double position = 0, rotation = 0;
    int arm = -1;  ///< the arm with the largest position residual
  };
  Residual graspResidual(const CompositeConfig& c) const;

  /// Throws InvalidInput unless `c` has one finite joint vector of the right size per arm.
  void checkConfig(const CompositeConfig& c, const std::string& what) const;

  /// Joint limits of every arm and no collision. `holding` as in CollisionQuery.
  bool isValid(CollisionWorkspace& ws, const CompositeConfig& c, const CollisionQuery& query = {}) const;

  /// Every collision-free combination of the arms' IK solutions with the object
  /// at `object_pose`, each joint at least `limit_margin` inside its limits,
  /// closest to `reference` first (sum of squared joint differences; stable for
  /// ties). Empty if there is none; then `why` (if given) says why: the first arm
  /// without an IK solution, or that every combination collides.
  std::vector<CompositeConfig> ikCombinations(CollisionWorkspace& ws, const Pose& object_pose,
                                              const std::vector<Eigen::VectorXd>& reference, double limit_margin = 0.0,
                                              std::string* why = nullptr) const;

  /// Joint vectors of all arms concatenated, and back.
  Eigen::VectorXd flatten(const std::vector<Eigen::VectorXd>& q) const;
  std::vector<Eigen::VectorXd> split(const Eigen::VectorXd& flat) const;

 private:
  std::shared_ptr<const CollisionWorld> world_;
  RigidBody object_;
  std::vector<Pose> grasps_;
  std::vector<SupportSurface> supports_;
  std::vector<std::vector<int>> support_bodies_;
  std::vector<std::string> arm_names_;
  int total_dof_ = 0;
};

}  // namespace ikswitch
