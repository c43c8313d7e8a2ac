// IKSwitchPlanner: the two-stage closed-chain planner of
//   Z. Xian, P. Lertkultanon, Q.-C. Pham, "Closed-Chain Manipulation of Large
//   Objects by Multi-Arm Robotic Systems", IEEE RA-L 2(4), 2017 (section IV,
//   Algorithm 1, Plan), an OMPL planner in the shape of RRTConnect.
//
// solve() is a short loop over named steps, each returning a small status:
//   growTree     (Extend) one tree towards a sampled object pose: the arms follow
//                the object path with differential IK (ClosedChainTracker), so
//                each edge is a closed-chain motion inside one component.
//                Tracking that ends with a joint at its limit becomes an IK-switch
//                request: the new vertex holds the configuration after the switch
//                (the stuck arm at its most flexible other IK solution of the same
//                grasp pose). Trapped / Advanced / Reached.
//   connectTree  (Connect) the other tree to the new vertex; a connection whose
//                arm configurations do not match becomes one more switch
//                request. Trapped / Connected. A connection gives a global path:
//                closed-chain transfers separated by IK-switch requests.
//   planSwitches (PlanIKSwitch, Algorithm 3; stage 2) every IK switch of the
//                global path, start to goal (SwitchPlanner). Planned / Failed /
//                Deferred (stage 1 has not had its share since the last failure).
//   reorganizeTrees  after a failed switch (section IV-C): the failed vertex's
//                subtree joins the other tree through the connection, and the
//                switch's region is blacklisted. Moved / Unchanged.
// Nearest neighbours are restricted by the IK-switch budget (max_regrasps).
// With max_regrasps 0 this is a plain closed-chain BiRRT. After success, the
// plan is post-processed (timing/post_processing.hpp).
//
// Failed IK switches are made cheap and learned from, so that on an object or a
// cell nobody tuned the parameters for a higher switch limit does not drown the
// search in failed stage-2 plans (beyond the paper, which blacklists a small
// ball around each failure):
//  - stage 2 screens and ranks placements (equilibrium margin, reach) before it
//    tracks anything, and remembers failed descents and transits;
//  - failed requests form families (SwitchMemory); a family that failed too
//    often is refused: no new request in it, and a global path through an old
//    one fails at once, before any stage-2 work;
//  - after a failure stage 1 gets its share of iterations before stage 2 plans
//    another new switch (setStage1Share), so the trees keep growing and a
//    switch-free path can still be found.
//
// The pieces live in their own headers, all included here: the goal
// (object_pose_goal.hpp), the validity checker (composite_validity_checker.hpp),
// the trees (search_trees.hpp), the global path (global_path.hpp), the
// statistics (planner_stats.hpp) and stage 2 (stage2/switch_planner.hpp).
//
// The goal is an object pose (ObjectPoseGoal). The goal tree is rooted at goal
// composite configurations chosen by a heuristic: every combination of the
// arms' IK solutions at the goal pose that is within limits (not at them) and
// collision free, closest to the start configuration in joint space first
// (they are the likeliest to share the start's component); at most
// `goal_configs` of them. (Or at the goal's designated configurations.)
//
// The planner keeps its own random generator, seeded by `seed`, so one seed
// gives one result whatever other planners run in other threads.
#pragma once

#include <ompl/base/Planner.h>

#include <cstdint>
#include <functional>
#include <memory>
#include <random>
#include <string>
#include <vector>

#include "ikswitch/plan.hpp"
#include "ikswitch/planner_parameters.hpp"
#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/stage1/composite_state_space.hpp"
#include "ikswitch/stage1/composite_validity_checker.hpp"
#include "ikswitch/stage1/global_path.hpp"
#include "ikswitch/stage1/object_pose_goal.hpp"
#include "ikswitch/stage1/planner_stats.hpp"
#include "ikswitch/stage1/search_trees.hpp"
#include "ikswitch/stage2/switch_planner.hpp"

namespace ikswitch {

class IKSwitchPlanner : public ompl::base::Planner {
 public:
  /// The SpaceInformation's state space must be a CompositeStateSpace.
  explicit IKSwitchPlanner(const ompl::base::SpaceInformationPtr& si);
  ~IKSwitchPlanner() override;

  void setup() override;
  ompl::base::PlannerStatus solve(const ompl::base::PlannerTerminationCondition& ptc) override;
  void clear() override;
  void getPlannerData(ompl::base::PlannerData& data) const override;

  /// Extension step: the largest SE(3) distance of one tree edge (paper: 0.3-0.4).
  void setRange(double range);
  double getRange() const { return parameters_.range; }
  /// Largest number of IK switches on a path (the paper's regrasp limit R_max).
  void setMaxRegrasps(int n);
  int getMaxRegrasps() const { return parameters_.max_regrasps; }
  /// Nearest vertices tried per extension or connection (paper: 2).
  void setNearestK(int k);
  int getNearestK() const { return parameters_.nearest_k; }
  /// Largest number of goal composite configurations rooted in the goal tree.
  void setGoalConfigs(int n);
  int getGoalConfigs() const { return parameters_.goal_configs; }
  void setSeed(std::uint64_t seed);
  std::uint64_t getSeed() const { return seed_; }
  /// Keep the valid part of an extension that gets trapped (when it covers at least
  /// a quarter of the step), as RRT-Connect's partial extensions do. The paper
  /// drops such extensions.
  void setKeepPartial(bool keep) { parameters_.keep_partial = keep; }
  bool getKeepPartial() const { return parameters_.keep_partial; }
  void setTrackingOptions(const TrackingOptions& o);
  const TrackingOptions& getTrackingOptions() const { return parameters_.tracking; }
  /// Stage 2 on (default): plan every IK switch of a global path (placement, statics,
  /// transit) and return a complete geometric plan. Off: stop at the global path.
  void setPlanRegrasps(bool on) { parameters_.plan_regrasps = on; }
  bool getPlanRegrasps() const { return parameters_.plan_regrasps; }
  void setSwitchOptions(const SwitchOptions& o);
  const SwitchOptions& getSwitchOptions() const { return parameters_.switch_options; }
  /// Nearest-neighbour bias towards vertices with fewer IK switches: each switch
  /// adds this many `range`s to a vertex's distance (0: the paper's plain
  /// distance). Keeps the trees from spending the IK-switch budget early.
  void setRegraspPenalty(double p);
  double getRegraspPenalty() const { return parameters_.regrasp_penalty; }
  /// Radius (SE(3) tracking metric) of the region blacklisted around the pose of
  /// an IK switch that stage 2 could not plan; 0 means range / 20 (the paper's).
  void setBlacklistRadius(double r);
  double getBlacklistRadius() const { return parameters_.blacklist_radius; }
  /// Stage 1's share of the search while IK switches fail: after stage 2 failed to
  /// plan a switch, stage 1 runs this many iterations per placement that stage 2
  /// tracked (descents and transits) before stage 2 plans another switch it has not
  /// planned before (global paths through such switches meanwhile are left for
  /// later, SwitchesStatus::Deferred). Counted in iterations, not seconds, so that
  /// one seed gives one result; 0: stage 2 runs on every global path.
  void setStage1Share(double s);
  double getStage1Share() const { return parameters_.stage1_share; }
  /// Shortcut attempts per closed-chain transfer of the final plan (re-tracked, grasps kept).
  void setShortcutAttempts(int n);
  int getShortcutAttempts() const { return parameters_.shortcut_attempts; }

  /// All parameters at once (each setter below checks its own, as the registry does).
  void setParameters(const PlannerParameters& p);
  const PlannerParameters& getParameters() const { return parameters_; }

  /// After a successful solve(): the global path, start to goal.
  const GlobalPath& globalPath() const { return path_; }
  /// After a successful solve() with stage 2: the complete plan, geometric (its
  /// transfers merged and shortcut; the Python pipeline's ikswitch.timing times it).
  const Plan& plan() const { return plan_; }
  const PlannerStats& stats() const { return stats_; }
  /// Why the last solve() failed (empty after success).
  const std::string& failureReason() const { return reason_; }
  /// The search trees as the last solve() left them.
  const SearchTrees& trees() const;
  /// Every IK switch stage 2 planned during the last solve() (cache hits not
  /// included), in order: the request, whether it was planned, its placements.
  struct SwitchAttempt {
    SwitchRequest request;
    bool planned = false;
    std::uint64_t iteration = 0;  ///< the solve() iteration it belonged to (1 = first)
    SwitchStats stats;
  };
  const std::vector<SwitchAttempt>& switchAttempts() const;
  /// What stage 2 has learned in the current query (cleared with the trees).
  const SwitchMemory& switchMemory() const;

  struct Impl;

 protected:
  /// The state of a tree after an attempt to grow it (RRTConnect's GrowState).
  enum class GrowStatus {
    Trapped,   ///< no new vertex
    Advanced,  ///< a new vertex short of the target: one `range` step, a kept partial
               ///< extension, or the configuration after an IK-switch request
    Reached,   ///< a new vertex at the target
  };
  /// The result of connecting a tree to a new vertex of the other one.
  enum class ConnectStatus {
    Trapped,    ///< no vertex of the tree reached it
    Connected,  ///< the trees are joined: a candidate global path
  };
  /// The result of stage 2 on a candidate global path.
  enum class SwitchesStatus {
    Planned,   ///< every IK switch of the path is planned (or stage 2 is off)
    Failed,    ///< one could not be planned, or is refused (SwitchMemory), or the planner must stop
    Deferred,  ///< not tried: stage 1 still has its share to run (setStage1Share)
  };

  /// A connection of the two trees found by connectTree.
  struct Connection {
    int grown = -1;  ///< the new vertex of the tree that was grown
    int other = -1;  ///< the vertex of the other tree that reached it
    std::vector<PathPiece> other_to_grown;  ///< from other's configuration to grown's
  };

  /// Extend: grows `tree` from (one of) its `nearest_k` vertices nearest to
  /// `target` by at most `range`; the new vertex's id goes to `new_vertex`.
  GrowStatus growTree(int tree, const Pose& target, int& new_vertex);
  /// Connect: tracks from (one of) the nearest vertices of `tree` to vertex
  /// `vertex` of the other tree; an arm that arrives in another IK branch
  /// switches at the junction (within the IK-switch budget, outside the blacklist).
  ConnectStatus connectTree(int tree, int vertex, Connection& connection);
  /// Stage 2 on `path` (start to goal): the plan's segments in `segments`; on
  /// failure, the vertex whose edge holds the switch that failed in `failed_owner`
  /// (-1: the junction's own switch), its pose blacklisted, why in failureReason().
  SwitchesStatus planSwitches(const std::vector<PathPiece>& path, const ompl::base::PlannerTerminationCondition& ptc,
                              std::vector<PlanSegment>& segments, int& failed_owner);
  /// After planSwitches failed on the path through `connection`: the trees keep
  /// the connection and drop the failed vertex's edge (SearchTrees::reorganize).
  ReorganizeStatus reorganizeTrees(const Connection& connection, int failed_owner);

 private:
  // solve()'s set-up and wrap-up (below) and stage 2 of one switch.
  ompl::base::PlannerStatus::StatusType setUpQuery(CompositeConfig& start);
  ompl::base::PlannerStatus::StatusType checkStart(CompositeConfig& start);
  ompl::base::PlannerStatus::StatusType rootTrees(const CompositeConfig& start, const ObjectPoseGoal& goal);
  Pose sampleObjectPose();
  double blacklistRadius() const { return parameters_.blacklist_radius > 0 ? parameters_.blacklist_radius : parameters_.range / 20.0; }
  bool planSwitch(const PathPiece& piece, const std::function<bool()>& stop, std::vector<PlanSegment>& segments);
  ompl::base::PlannerStatus finishSolve(bool solved, std::vector<PlanSegment> segments,
                                        const ompl::base::PlannerTerminationCondition& ptc);

  PlannerParameters parameters_;  ///< every parameter (planner_parameters.hpp), defaults from its initializers
  std::uint64_t seed_ = 1;
  GlobalPath path_;
  Plan plan_;
  PlannerStats stats_;
  std::string reason_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ikswitch
