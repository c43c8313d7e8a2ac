// The OMPL peer: closed-chain motion planning with OMPL's constrained planning
// framework over the grasp constraint (ClosedChainConstraint), configurable the
// way OMPL's own constrained-planning demos are (ompl/demos/constraint/
// ConstrainedPlanningCommon.h): one of the three constrained state spaces,
// one of several planners, and their parameters.
//
//   Z. Kingston, M. Moll, L. E. Kavraki, "Exploring Implicit Spaces for
//   Constrained Sampling-Based Planning", IJRR 38(10-11), 2019.
//
// Constrained state spaces (ConstrainedSpace):
//   Projected      ProjectedStateSpace: samples and walks in the ambient joint space,
//                  each point projected onto the manifold by Newton's method.
//   Atlas          AtlasStateSpace: a piecewise-linear atlas of tangent charts built
//                  while planning, sampled and walked in chart coordinates.
//   TangentBundle  TangentBundleStateSpace: the atlas, evaluated lazily (walks on the
//                  charts, projections only where a chart is left and at the ends).
// Planners (ConstrainedPlanner): RRTConnect, KPIECE1 (with a projection of a
// state to the held object's position), BiTRRT, PRM and LazyPRM.
//
// As in OMPL's demos, the atlas spaces get a chart anchored at the start and at
// every goal, and a planner's range left at 0 is the atlas's sampling radius
// rho_s on those spaces (OMPL's own default, 20% of the space's extent, on the
// projected space).
//
// Two changes to OMPL's behaviour, each optional and off by default:
//  - partial_extension: OMPL's interpolation (every RRT-type extension) walks the
//    manifold to the random sample and returns its start unless the walk arrives
//    there; with partial extension it returns the farthest state reached within the
//    extension distance (CBiRRT's constrained extension, Berenson et al., ICRA 2009).
//    On 18-joint, three-arm systems the stock walk almost never arrives (see
//    ConstrainedPlanStats), so RRTConnect never grows.
//  - simplify: OMPL's PathSimplifier (what SimpleSetup::simplifySolution runs, as
//    the demos do) on the solution, within simplify_time.
// Every state OMPL leaves unchecked is checked: the end state of an edge (OMPL 1.5's
// ConstrainedMotionValidator stops within delta of it) and every state of the
// returned path, densified to `validity_resolution`.
#pragma once

#include <cstddef>
#include <cstdint>
#include <functional>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ikswitch/baseline/closed_chain_constraint.hpp"
#include "ikswitch/model/closed_chain_system.hpp"
#include "ikswitch/plan.hpp"

namespace ikswitch {

enum class ConstrainedSpace { Projected, Atlas, TangentBundle };
enum class ConstrainedPlanner { RRTConnect, KPIECE1, BiTRRT, PRM, LazyPRM };

/// "projected", "atlas", "tangent-bundle".
std::string constrainedSpaceName(ConstrainedSpace s);
/// "RRTConnect", "KPIECE1", "BiTRRT", "PRM", "LazyPRM" (OMPL's names).
std::string constrainedPlannerName(ConstrainedPlanner p);
/// From the names above, or OMPL's demo abbreviations PJ, AT, TB (any case);
/// InvalidInput listing the choices otherwise.
ConstrainedSpace parseConstrainedSpace(const std::string& name);
ConstrainedPlanner parseConstrainedPlanner(const std::string& name);

/// Options of planConstrained(). Defaults are OMPL 1.5's; a parameter that does not
/// apply to the chosen space or planner must stay unset (std::optional) or
/// planConstrained() throws InvalidInput naming it.
struct ConstrainedPlanOptions {
  ConstrainedSpace space = ConstrainedSpace::Projected;
  ConstrainedPlanner planner = ConstrainedPlanner::RRTConnect;
  double timeout = 10.0;  ///< s of planning (solve() only; set-up and post-processing are timed apart)
  /// The planner's extension range (RRTConnect, KPIECE1, BiTRRT; LazyPRM's connection
  /// radius) in the ambient joint space (Euclidean, rad). Unset: OMPL's default, 20% of
  /// the space's extent (about 4.2 rad for two six-joint arms, with which the projected
  /// space rarely extends), or rho_s on the atlas spaces as in OMPL's demos. Not for PRM.
  std::optional<double> range;
  /// Manifold traversal step (ambient distance): walks are checked every delta. OMPL's 0.05.
  double delta = 0.05;
  /// Largest ratio of travelled to direct distance of a walk (> 1). OMPL's 2.
  double lambda = 2.0;
  /// RRTConnect and BiTRRT only (the planners that extend by interpolation): see the file comment.
  std::optional<bool> partial_extension;

  // Atlas and tangent bundle (AtlasStateSpace's setters; OMPL's defaults).
  std::optional<double> epsilon;      ///< largest distance of a chart from the manifold (0.05)
  std::optional<double> rho;          ///< largest chart radius (5 delta)
  std::optional<double> alpha;        ///< largest angle between a chart and the manifold, rad (pi/8)
  std::optional<double> exploration;  ///< in [0, 1): refinement vs exploration of chart sampling (0.75)
  std::optional<unsigned int> max_charts_per_extension;  ///< (200)
  std::optional<bool> separate;       ///< atlas only: charts separated by halfspaces (true)
  std::optional<bool> bias;           ///< frontier-biased chart sampling (OMPL demos' --bias; false)

  /// KPIECE1's grid: the projection is the held object's position (m, world), in cells
  /// of this size (default 0.05 m).
  std::optional<double> projection_cell_size;

  /// OMPL's PathSimplifier on the solution, for at most simplify_time s (default 1 s).
  bool simplify = false;
  std::optional<double> simplify_time;
  /// Return the path also as the result's `plan` (one geometric Transfer segment), which
  /// the timing stage (Python's ikswitch.timing) times as it times the IK-switch planner's
  /// plans: both planners' plan durations then come from the same time law.
  bool time_parameterize = false;

  /// Seed of every random source of the search (samplers, planner, simplifier): with
  /// every planner but PRM (which checks for a solution in a second thread) one seed
  /// gives one path, unless the timeout ends the search.
  std::uint64_t seed = 1;
  /// Largest joint step (rad, max over joints) between consecutive states of the returned
  /// path; every state added by this densification is projected and checked.
  double validity_resolution = 0.01;
  /// A start or goal whose grasp residual (m and rad) is within this is accepted and
  /// projected onto the manifold; beyond it the query is rejected with InvalidInput.
  double input_tolerance = 1e-3;
  /// The constraint's projection tolerance on |F| and Newton iterations.
  double constraint_tolerance = ClosedChainConstraint::kDefaultTolerance;
  unsigned int max_projection_iterations = ClosedChainConstraint::kDefaultMaxIterations;
};

/// What the search did: the figures a failure is explained with.
struct ConstrainedPlanStats {
  double setup_time = 0;        ///< s: OMPL objects, start and goals checked and projected, charts anchored
  double solve_time = 0;        ///< s in the planner's solve()
  double postprocess_time = 0;  ///< s: simplification, interpolation, densification of the path
  std::size_t graph_states = 0;  ///< vertices of the planner's trees or roadmap
  /// Extensions by interpolation (RRTConnect, BiTRRT, and the path simplifier):
  std::size_t extensions = 0;
  std::size_t extensions_stuck = 0;    ///< returned their start state: no progress
  std::size_t extensions_partial = 0;  ///< advanced without reaching the sample (partial extension)
  std::size_t projections = 0;         ///< Newton projections onto the constraint
  std::size_t projection_failures = 0;
  std::size_t validity_checks = 0;
  std::size_t invalid_off_manifold = 0;  ///< the constraint not satisfied (a failed projection)
  std::size_t invalid_joint_limits = 0;
  std::size_t invalid_collision = 0;
  std::size_t motion_checks = 0;
  std::size_t motion_failures = 0;
  std::size_t charts = 0;               ///< atlas spaces: charts at the end
  std::size_t raw_states = 0;           ///< states of the planner's path
  std::size_t simplified_states = 0;    ///< after simplification (0 without)
  bool simplified_path_rejected = false;  ///< the simplified path failed the final checks: the raw one was kept
  std::size_t rejected_interpolated = 0;  ///< states of the returned path that failed the final check (left out)
};

struct ConstrainedPlanResult {
  bool success = false;
  /// "solved", "stopped", "invalid start: ...", or "timeout: <what the search did>"
  /// (a timeout or an approximate solution only, explained from `stats`).
  std::string status;
  /// The path (the planner's, simplified if asked, interpolated along OMPL's manifold
  /// geodesics and densified to validity_resolution), each state with its implied object
  /// pose, from the (projected) start to the (projected) goal it reached. Empty unless success.
  std::vector<CompositeConfig> path;
  /// With time_parameterize: the path as one geometric Transfer segment, to be timed (else empty).
  Plan plan;
  ConstrainedPlanStats stats;
  /// The configuration actually run, every default filled in ("space=atlas planner=RRTConnect range=0.28 ...").
  std::string configuration;
};

/// Plans a closed-chain motion from `start` to one of `goals` (for instance every IK
/// combination at a goal object pose; OMPL GoalStates) over the ambient space
/// RealVectorStateSpace(totalDof) bounded by the joint limits. A state is valid when it
/// satisfies the constraint (except on the tangent bundle, which checks states on its
/// charts and projects lazily), is within the joint limits and collision free with the
/// implied object pose held by every arm.
///
/// Throws InvalidInput for a malformed query: a null system, no goal, options out of
/// range or not applicable to the chosen space or planner, a start or goal of the wrong
/// shape, off the grasps by more than `input_tolerance`, or out of limits or in
/// collision after projection.
///
/// Stops after `options.timeout` s or when `should_stop()` returns true (polled from the
/// calling thread only, at most every 5 ms).
///
/// Each call builds its own OMPL objects, so calls may run in parallel threads. OMPL's
/// console output below warnings is silenced during the call.
ConstrainedPlanResult planConstrained(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                      const std::vector<CompositeConfig>& goals,
                                      const ConstrainedPlanOptions& options = {},
                                      const std::function<bool()>& should_stop = {});

/// The same with one goal configuration.
ConstrainedPlanResult planConstrained(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                      const CompositeConfig& goal, const ConstrainedPlanOptions& options = {},
                                      const std::function<bool()>& should_stop = {});

}  // namespace ikswitch
