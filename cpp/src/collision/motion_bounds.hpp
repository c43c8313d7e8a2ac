// Bounds of how much closer two bodies of a collision world can come along a
// straight-line motion between two states: each arm's joints interpolated
// linearly, the object's translation linearly and its rotation about one axis.
// CollisionWorld::motionInCollision uses them for conservative advancement (in
// the manner of Schwarzer, Saha and Latombe, "Adaptive dynamic collision checking
// for single and multiple articulated robots in complex environments", IEEE
// T-RO 21(3), 2005): a state checked with a pair's clearance widened by the
// pair's bound over an interval clears the pair on the whole interval.
//
// A point of a link moves at most sum_j |dq_j| r_j (a prismatic joint: |dq_j|),
// r_j a bound of its distance from joint j's axis in every configuration: the
// lengths of the joint offsets from joint j to the link's frame, plus the
// distance of the link's bounding-sphere centre from that frame, plus its radius
// (the triangle inequality along the chain). A point of the object moves at most
// |dp| + angle (|c| + r). Two bodies come closer by at most the sum of their
// motions, and a link of an arm that holds the object and the object by at most
// what the joints after the link's frame do, the object riding on the arm's last
// frame (as it does on the closed chain; a straight line in joint space leaves
// the chain by its chord error, second order in the step, some micrometres for
// the tracker's steps, which the planner's clearance_margin covers).
//
// Two links of one arm get no bound (0): they are checked for contact only, at the
// states the motion check visits, not on the whole motion. Their meshes come
// within millimetres of each other by design (a UR5's forearm and wrist), so that
// a bound would send nearly every step into bisection.
#pragma once

#include <Eigen/Core>
#include <vector>

#include "ikswitch/core/pose_utils.hpp"
#include "ikswitch/model/arm.hpp"

namespace ikswitch::detail {

class MotionBounds {
 public:
  static constexpr int kObject = -1, kEnvironment = -2;
  struct Body {
    int owner = kEnvironment;  ///< arm index, kObject or kEnvironment
    int frame = 0;             ///< the arm frame it moves with (framePoses' index)
    Eigen::Vector3d center = Eigen::Vector3d::Zero();  ///< bounding-sphere centre, in that frame (or the object's)
    double radius = 0;
  };
  struct Pair {
    int a = 0, b = 0;  ///< body indices
  };

  /// Per-step sums along each arm, at index f over its joints j < f: revolute
  /// |dq_j|, revolute |dq_j| * offset_sum[j + 1], prismatic |dq_j|; each body's
  /// motion; the object's bodies' reach from each arm's last frame.
  struct Scratch {
    std::vector<std::vector<double>> turn, turn_offset, slide;
    std::vector<double> motion, object_reach;
  };

  MotionBounds() = default;
  MotionBounds(const std::vector<Arm>& arms, std::vector<Body> bodies, std::vector<Pair> pairs);

  /// out[k] for each pair k of `pairs`: how much closer its bodies can come on the
  /// motion from (qa, Ta) to (qb, Tb) (m); `out` has one entry per pair given to
  /// the constructor, and the others are left as they are. `holding` as
  /// CollisionQuery::holding (empty: every arm holds the object); Ta and Tb may be
  /// null when there is no object. `last_origins` (per arm, its last frame's
  /// origin) and `centers` (per body, its bounding-sphere centre) are in the world
  /// at one state of the motion: where the object rides on a holding arm, its
  /// bodies' reach from the last frame is the same at every state.
  void pairBounds(const std::vector<Eigen::VectorXd>& qa, const Pose* Ta, const std::vector<Eigen::VectorXd>& qb,
                  const Pose* Tb, const std::vector<bool>& holding, const std::vector<Eigen::Vector3d>& last_origins,
                  const std::vector<Eigen::Vector3d>& centers, const std::vector<int>& pairs, Scratch& scratch,
                  std::vector<double>& out) const;

 private:
  struct ArmChain {
    std::vector<double> offset_sum;  ///< [f]: lengths of the joint offsets 0..f-1
    std::vector<char> prismatic;
  };
  /// What a pair's bound is made of, fixed at construction.
  struct Recipe {
    enum class Kind { Self, ArmObject, Other } kind = Kind::Other;
    int arm = -1;           ///< ArmObject: the arm
    int from = 0, to = 0;   ///< ArmObject: the joints from <= j < to move the link against the object
    double lever = 0;       ///< ArmObject: offset_sum[to]
    int object_body = -1;   ///< ArmObject: the object's body (index into object_bodies_)
    int a = 0, b = 0;       ///< the bodies
  };
  std::vector<ArmChain> chains_;
  std::vector<int> object_bodies_;  ///< the object's bodies
  std::vector<Body> bodies_;
  std::vector<Recipe> recipes_;  ///< per pair
  std::vector<double> reach_;    ///< per body: |center| + radius
};

}  // namespace ikswitch::detail
