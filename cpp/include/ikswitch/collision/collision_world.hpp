// A collision world (FCL) of several arms, at most one grasped object and
// static environment bodies, made of URDF primitives and meshes (as given or
// as convex hulls, per model: MeshCollision in geometry.hpp).
//
// The model is immutable after construction and can be shared by threads; the
// per-query buffers live in a CollisionWorkspace owned by the caller (one per
// thread), in the manner of Pinocchio's Model / Data split.
//
// Checked pairs, fixed at construction:
//   self:        links of one arm whose moving frames are at least two joints apart
//                (adjacent links and links on one frame are excluded), except the
//                pairs that touch at the arm's reference configuration (every joint
//                at 0 clamped into its limits): their meshes overlap by design, as
//                MoveIt's setup assistant finds "Default" pairs (Panda: link5 with
//                link7 and the hand);
//   arm-arm:     every link of one arm against every link of another;
//   arm-object:  every link against the object, except the arm's grasp links
//                (the closing fingers) while that arm holds the object;
//   arm-env:     every link but the base frame (the base stands on the environment);
//   object-env:  the object against the environment, but the bodies a query says
//                it rests on (an object placed on a support surface touches it).
// Any further pair can be excluded by name with `allowed_pairs`.
//
// Meshes checked as given: a pair whose convex filters are apart is apart, exactly
// (the answer is always the BVH's): the hulls, or for a mesh that is far from
// convex (a UR's links) the hulls of four pieces of its triangles, pairwise. A
// first-hit query tries first the pairs its workspace found colliding most often.
//
// Clearance: bodies of different groups (arm-arm, arm-object, arm-env, object-env)
// closer than `clearance` count as colliding (links of one arm: contact only).
// FCL 0.7 has no security margin, so a pair is tested in three steps: bounding
// spheres and world AABBs widened by the clearance (and for meshes oriented boxes
// and convex hulls) reject the far pairs, a boolean FCL test finds the penetrating
// ones, and a distance query decides the few that remain (those whose widened
// boxes overlap).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <optional>
#include <string>
#include <utility>
#include <vector>

#include "ikswitch/model/arm.hpp"
#include "ikswitch/model/geometry.hpp"

namespace ikswitch {

struct CollisionWorldOptions {
  std::vector<std::string> arm_names;  ///< default "arm0", "arm1", ...
  /// Links of each arm allowed to touch the object while the arm holds it.
  std::vector<std::string> grasp_links{"left_finger", "right_finger"};
  /// Pairs never checked, by body name ("arm0/link3", "object/bar_a", "env/floor")
  /// or by owner ("arm0", "object", "env"): a pair matches when each side matches.
  std::vector<std::pair<std::string, std::string>> allowed_pairs;
  /// Leave out the self pairs in contact at each arm's reference configuration
  /// (see above; referenceContacts() lists them).
  bool skip_reference_contacts = true;
  /// Least distance (m) between bodies of different groups; 0: contact only.
  double clearance = 0.0;
  /// Least distance (m) between two links of one arm (the pairs that are checked:
  /// not adjacent, not in contact at the reference configuration); 0: contact only.
  double self_clearance = 0.0;
};

struct CollisionQuery {
  /// Which arms hold the object (empty: all of them). Their grasp links may touch it.
  std::vector<bool> holding;
  /// Check the object against the environment.
  bool object_environment = true;
  /// Environment bodies (indices of bodyNames()) the object rests on: the object is
  /// not checked against these (see CollisionWorld::bodiesOnPlane).
  std::vector<int> resting_on;
  /// The clearance of this query (m); negative: the world's.
  double clearance = -1.0;
  /// Which arms move (empty: all of them), and whether the object does. A pair of
  /// bodies that are both at rest is skipped: for a motion of some bodies only,
  /// such as one arm's transit, whose start configuration was checked in full.
  std::vector<bool> moving;
  bool object_moving = true;
};

enum class PairKind { Self, ArmArm, ArmObject, ArmEnvironment, ObjectEnvironment };

struct CollisionPairInfo {
  std::string a, b;  ///< body names
  PairKind kind = PairKind::Self;
  double distance = 0.0;  ///< for distance queries; negative in penetration
};

class CollisionWorkspace;

class CollisionWorld {
 public:
  /// `environment` bodies are placed at the given world poses; `object` is the
  /// grasped object, placed per query.
  CollisionWorld(std::vector<Arm> arms, std::optional<RigidBody> object,
                 std::vector<std::pair<RigidBody, Pose>> environment, CollisionWorldOptions options = {});
  ~CollisionWorld();

  const std::vector<Arm>& arms() const { return arms_; }
  bool hasObject() const { return has_object_; }
  std::vector<std::string> bodyNames() const;
  /// The self pairs left out because they touch at their arm's reference configuration.
  std::vector<std::pair<std::string, std::string>> referenceContacts() const;
  /// The world's clearance (CollisionWorldOptions::clearance).
  double clearance() const;
  /// Environment bodies whose top lies in the plane z = 0 of `plane` (within
  /// `tolerance`, their local boxes' corners at most that far above it) and which
  /// overlap the rectangle |x| <= half_extents.x, |y| <= half_extents.y of that
  /// frame: the bodies an object resting on that support surface may touch.
  std::vector<int> bodiesOnPlane(const Pose& plane, const Eigen::Vector2d& half_extents,
                                 double tolerance = 1e-6) const;
  /// The pairs a query with these settings checks.
  std::vector<CollisionPairInfo> checkedPairs(const CollisionQuery& query = {}) const;

  /// True when any checked pair collides. `q` has one joint vector per arm;
  /// `object_pose` is required when the world has an object. When `contacts`
  /// is given, every colliding pair is listed (otherwise the check stops at the first).
  bool inCollision(CollisionWorkspace& ws, const std::vector<Eigen::VectorXd>& q, const Pose* object_pose,
                   const CollisionQuery& query = {}, std::vector<CollisionPairInfo>* contacts = nullptr) const;
  bool inCollision(const std::vector<Eigen::VectorXd>& q, const Pose* object_pose, const CollisionQuery& query = {},
                   std::vector<CollisionPairInfo>* contacts = nullptr) const;

  /// True when a pair of bodies of different groups comes closer than its clearance
  /// anywhere on the straight-line motion from (qa, object_a) to (qb, object_b)
  /// (each arm's joints linearly, the object's translation linearly and its
  /// rotation about one axis; the ends included), or two links of one arm touch
  /// at its end. Conservative advancement: the midpoint checked with each pair's
  /// clearance widened by half a bound of how much closer the pair can come on the
  /// motion (motion_bounds.hpp) clears the pair on the whole motion; the pairs
  /// not cleared are checked at the end (a motion into a collision mostly ends in
  /// it), then on the halves in the same way, down to a widening of
  /// kMotionResolution. So a motion found free keeps the clearance everywhere, and
  /// one found colliding comes within the clearance plus kMotionResolution
  /// somewhere, or needed more than kMaxMotionChecks checks (a long stretch just
  /// above the clearance). Links of one arm, checked for contact only, are checked
  /// at the end alone (consecutive motions check each of their states).
  bool motionInCollision(CollisionWorkspace& ws, const std::vector<Eigen::VectorXd>& qa, const Pose* object_a,
                         const std::vector<Eigen::VectorXd>& qb, const Pose* object_b,
                         const CollisionQuery& query = {}) const;
  static constexpr double kMotionResolution = 1e-5;  ///< m
  static constexpr int kMaxMotionChecks = 256;

  /// Smallest distance over the checked pairs (negative when penetrating: the
  /// penetration depth) and the closest pair. A pair with a mesh checked as
  /// given (MeshCollision::Bvh) in contact reports its hulls' penetration depth
  /// (FCL computes none for a BVH): negative, an estimate.
  CollisionPairInfo distance(CollisionWorkspace& ws, const std::vector<Eigen::VectorXd>& q, const Pose* object_pose,
                             const CollisionQuery& query = {}) const;
  CollisionPairInfo distance(const std::vector<Eigen::VectorXd>& q, const Pose* object_pose,
                             const CollisionQuery& query = {}) const;

  struct Impl;

 private:
  friend class CollisionWorkspace;
  std::vector<Arm> arms_;
  bool has_object_ = false;
  std::unique_ptr<Impl> impl_;
};

/// Per-thread scratch buffers of a CollisionWorld query.
class CollisionWorkspace {
 public:
  explicit CollisionWorkspace(const CollisionWorld& world);
  ~CollisionWorkspace();
  CollisionWorkspace(CollisionWorkspace&&) noexcept;
  struct Data;
  std::unique_ptr<Data> data;
};

}  // namespace ikswitch
