// The closed-chain grasp constraint as an OMPL constraint, and the projection
// baseline planner built on it (OMPL ProjectedStateSpace + RRTConnect).
//
// OMPL's constrained planning framework is described in
//   Z. Kingston, M. Moll, L. E. Kavraki, "Exploring Implicit Spaces for
//   Constrained Sampling-Based Planning", IJRR 38(10-11), 2019.
// A constraint F(x) = 0 over an ambient space defines an implicit manifold;
// ProjectedStateSpace samples and interpolates in the ambient space and
// projects onto the manifold with Newton's method (J^+ F steps).
//
// Here the ambient space is the joint vectors of all k arms concatenated (in
// the order of ClosedChainSystem::flatten) and the manifold is the set of
// closed-chain configurations: with the object -> TCP grasps G_i fixed, every
// arm i >= 1 must see its TCP at the pose G_0^{-1} G_i relative to arm 0's TCP.
// The object pose is implied by arm 0: fk_0(q_0) G_0^{-1}. The co-dimension
// is 6 (k - 1), so the manifold has dimension totalDof - 6 (k - 1).
//
// ClosedChainConstraint is usable on its own with any OMPL constrained state
// space (projected, atlas or tangent bundle) and planner; planProjected() is the
// project's peer baseline against IKSwitchPlanner.
#pragma once

#include <ompl/base/Constraint.h>
#include <ompl/base/spaces/constraint/ConstrainedStateSpace.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <string>
#include <vector>

#include "ikswitch/model/closed_chain_system.hpp"

namespace ikswitch {

/// F(x) = (e_1, ..., e_{k-1}), one 6-vector per arm i >= 1, for x the joints of all
/// arms concatenated. With T_j = fk_j(q_j) and the target of arm i
/// T*_i = T_0 G_0^{-1} G_i (its TCP pose as the grasp relation to arm 0 requires):
///   e_i = ( p_i - p*_i ,  log(R_i R*_i^T) )        (metres; radians, world frame),
/// i.e. current minus target, in the sign convention of poseError() reversed.
/// The Jacobian is analytic (from Arm::jacobian), exact everywhere the rotation
/// error is below pi (it includes the inverse left Jacobian of SO(3)).
///
/// Immutable after construction apart from OMPL's tolerance and iteration
/// settings; function(), jacobian() and project() keep no state, so one
/// constraint can serve planners in several threads.
class ClosedChainConstraint : public ompl::base::Constraint {
 public:
  static constexpr double kDefaultTolerance = 1e-5;
  static constexpr unsigned int kDefaultMaxIterations = 50;

  /// Throws InvalidInput for a null system, a system of fewer than two arms, or
  /// one with too few joints to leave a manifold of positive dimension.
  explicit ClosedChainConstraint(std::shared_ptr<const ClosedChainSystem> system,
                                 double tolerance = kDefaultTolerance,
                                 unsigned int max_iterations = kDefaultMaxIterations);

  using ompl::base::Constraint::function;
  using ompl::base::Constraint::jacobian;
  using ompl::base::Constraint::project;
  using ompl::base::Constraint::distance;
  using ompl::base::Constraint::isSatisfied;

  /// `out` has 6 (k - 1) rows: arm 1's position then rotation error, then arm 2's...
  void function(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const override;
  /// `out` is 6 (k - 1) x totalDof.
  void jacobian(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::MatrixXd> out) const override;
  /// Newton's method as OMPL's Constraint::project (at most getMaxIterations() steps
  /// x -= J^+ F(x), converged when |F| < getTolerance()), with the minimum-norm step
  /// computed from the 6(k-1) x 6(k-1) system J J^T (SVD only when it is
  /// ill-conditioned) and F and J evaluated together: the same iterates, several
  /// times faster. Returns false if it did not converge (x is modified anyway).
  bool project(Eigen::Ref<Eigen::VectorXd> x) const override;

  /// The object pose a joint vector implies: fk_0(q_0) G_0^{-1}.
  Pose objectPose(const Eigen::VectorXd& flat) const;
  /// The joint vector split per arm, with the implied object pose.
  CompositeConfig toConfig(const Eigen::VectorXd& flat) const;
  /// The joints of a composite configuration concatenated (the object pose is ignored).
  Eigen::VectorXd flatten(const CompositeConfig& c) const { return system_->flatten(c.q); }

  /// F(x) and, when `jac` is not null, its Jacobian, sharing the forward kinematics.
  void evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f,
                Eigen::MatrixXd* jac) const;

  const ClosedChainSystem& system() const { return *system_; }
  const std::shared_ptr<const ClosedChainSystem>& systemPtr() const { return system_; }

 private:
  std::shared_ptr<const ClosedChainSystem> system_;
  std::vector<Pose> relation_;  ///< G_0^{-1} G_i per arm (index 0 unused)
  std::vector<int> offset_;     ///< first column of each arm in x
};

/// Options of planProjected().
struct ProjectedPlanOptions {
  double timeout = 10.0;  ///< s of planning (setup and path post-processing excluded)
  /// RRTConnect's extension range in the ambient joint space (Euclidean, rad);
  /// 0 lets OMPL choose (20% of the space's extent: ~4.2 rad for two 6-joint arms,
  /// with which the stock space rarely extends; ~0.3 works, see partial_extension).
  double range = 0.0;
  /// Manifold traversal step of ProjectedStateSpace (ambient Euclidean distance):
  /// edges are followed and checked for validity every `delta`. OMPL's default.
  double delta = ompl::magic::CONSTRAINED_STATE_SPACE_DELTA;  // 0.05
  /// Largest ratio of travelled to direct distance of a manifold traversal (> 1). OMPL's default.
  double lambda = ompl::magic::CONSTRAINED_STATE_SPACE_LAMBDA;  // 2
  /// false: OMPL's ProjectedStateSpace as shipped, whose interpolation walks the
  /// manifold all the way to the sample and returns the start of the walk when it
  /// does not arrive (an RRTConnect extension then fails). true: interpolation walks
  /// only the extension distance and keeps the farthest state reached (CBiRRT-style
  /// constrained extension). Everything else is unchanged.
  bool partial_extension = false;
  /// Seed of this query's ambient-space sampler, the only random source of RRTConnect
  /// on this space: one seed gives one path (unless the timeout ends the search).
  std::uint64_t seed = 1;
  /// Largest joint step (rad, max over all joints) between consecutive states of the
  /// returned path. Every state added by this densification is projected onto the
  /// manifold and checked (limits, collision). (During the search OMPL checks edges
  /// every `delta` instead: a constrained space overrides SpaceInformation's
  /// state-validity-checking resolution with delta.)
  double validity_resolution = 0.01;
  /// A start or goal whose grasp residual (ClosedChainSystem::graspResidual, m and
  /// rad) is within this is accepted and projected onto the manifold (to the
  /// constraint tolerance) before planning; beyond it the query is rejected with
  /// InvalidInput. (ClosedChainTracker leaves up to ~3e-5 m.)
  double input_tolerance = 1e-3;
  /// The constraint's projection tolerance on |F| and Newton iterations.
  double constraint_tolerance = ClosedChainConstraint::kDefaultTolerance;
  unsigned int max_projection_iterations = ClosedChainConstraint::kDefaultMaxIterations;
};

struct ProjectedPlanResult {
  bool success = false;
  /// "solved", "timeout", "stopped", "approximate solution only", or another OMPL status.
  std::string status;
  double time = 0.0;  ///< s spent in RRTConnect::solve
  /// The raw RRTConnect path (no simplification), interpolated along OMPL's manifold
  /// geodesics (PathGeometric::interpolate) and densified to `validity_resolution`,
  /// each state with its implied object pose. Starts at the (projected) start and
  /// ends at the (projected) goal. Empty unless `success`.
  std::vector<CompositeConfig> path;
  std::size_t raw_states = 0;            ///< states of the raw RRTConnect path
  std::size_t iterations_or_states = 0;  ///< vertices of both RRTConnect trees
  /// States of the interpolated or densified path that failed projection or the final
  /// validity check and were left out (the status then says so): the OMPL path is
  /// validated every `delta` only. Zero in the tests.
  std::size_t rejected_interpolated = 0;
};

/// Plans a closed-chain motion from `start` to `goal` with OMPL's projection-based
/// constrained planning: RealVectorStateSpace(totalDof) bounded by the joint limits,
/// ProjectedStateSpace with a ClosedChainConstraint, ConstrainedSpaceInformation,
/// RRTConnect. A state is valid when it satisfies the constraint, is within the joint
/// limits and is collision free with the implied object pose (all arms holding it).
/// Edges are checked by OMPL's ConstrainedMotionValidator (every state of the manifold
/// walk) and, in addition, at their end state, which OMPL 1.5 leaves unchecked.
///
/// Throws InvalidInput for a malformed query: a null system, bad options, start or
/// goal of the wrong shape, whose grasp residual exceeds `input_tolerance` (the arms do
/// not hold its object pose with the system's grasps), or that is out of limits or in
/// collision after projection.
///
/// Stops after `options.timeout` seconds or when `should_stop()` returns true; it is
/// polled from the calling thread, at most every 5 ms, between RRTConnect iterations.
///
/// Randomness: the ambient sampler (the only random source of RRTConnect on this
/// space) is seeded with `options.seed`, so a query that ends by finding a path is
/// reproducible whatever else uses OMPL's global generator, in any thread. OMPL's
/// global seed (ompl::RNG::setSeed) is not touched.
///
/// Each call builds its own OMPL objects and collision workspace, so calls may run in
/// parallel threads. OMPL's console output below warnings is silenced during the call
/// (OMPL's log level is process-global; the level found on entry is restored on return,
/// so overlapping calls from several threads can leave it at LOG_WARN).
ProjectedPlanResult planProjected(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                  const CompositeConfig& goal, const ProjectedPlanOptions& options = {},
                                  const std::function<bool()>& should_stop = {});

/// The same with several goal configurations (for instance every IK combination of
/// a goal object pose, ClosedChainSystem::ikCombinations): RRTConnect roots its goal
/// tree in each of them (ompl::base::GoalStates) and the path ends at the one it
/// reaches. Every goal is checked and projected as above; `goals` must not be empty.
ProjectedPlanResult planProjected(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                  const std::vector<CompositeConfig>& goals, const ProjectedPlanOptions& options = {},
                                  const std::function<bool()>& should_stop = {});

}  // namespace ikswitch
