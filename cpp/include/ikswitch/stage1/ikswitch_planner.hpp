// IKSwitchPlanner: the two-stage closed-chain planner of
//   Z. Xian, P. Lertkultanon, Q.-C. Pham, "Closed-Chain Manipulation of Large
//   Objects by Multi-Arm Robotic Systems", IEEE RA-L 2(4), 2017 (Algorithm 1).
//
// Stage 1 grows two trees (BiRRT) in the object's SE(3) space; the arms follow
// every object path with differential IK (ClosedChainTracker), so each edge is
// a closed-chain motion inside one component. Tracking that ends with a joint at
// its limit becomes an IK-switch request: the vertex stores the configuration
// before and after the switch (the stuck arm moves to its most flexible other
// IK solution of the same grasp pose). Nearest neighbours are restricted by the
// IK-switch budget (max_regrasps), and a tree connection whose arm configurations do not match
// becomes one more switch request. The result is a global path: closed-chain
// transfers separated by IK-switch requests.
//
// With max_regrasps 0 this is a plain closed-chain BiRRT.
//
// The goal is an object pose (ObjectPoseGoal). The goal tree is rooted at goal
// composite configurations chosen by a heuristic: every combination of the
// arms' IK solutions at the goal pose that is within limits (not at them) and
// collision free, closest to the start configuration in joint space first
// (they are the likeliest to share the start's component); at most
// `goal_configs` of them.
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
#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/stage1/composite_state_space.hpp"
#include "ikswitch/stage1/composite_validity_checker.hpp"
#include "ikswitch/stage1/global_path.hpp"
#include "ikswitch/stage1/object_pose_goal.hpp"
#include "ikswitch/stage1/planner_stats.hpp"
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
  double getRange() const { return range_; }
  /// Largest number of IK switches on a path (the paper's regrasp limit R_max).
  void setMaxRegrasps(int n);
  int getMaxRegrasps() const { return max_regrasps_; }
  /// Nearest vertices tried per extension or connection (paper: 2).
  void setNearestK(int k);
  int getNearestK() const { return nearest_k_; }
  /// Largest number of goal composite configurations rooted in the goal tree.
  void setGoalConfigs(int n);
  int getGoalConfigs() const { return goal_configs_; }
  void setSeed(std::uint64_t seed);
  std::uint64_t getSeed() const { return seed_; }
  /// Keep the valid part of an extension that gets trapped (when it covers at least
  /// a quarter of the step), as RRT-Connect's partial extensions do. The paper
  /// drops such extensions.
  void setKeepPartial(bool keep) { keep_partial_ = keep; }
  bool getKeepPartial() const { return keep_partial_; }
  void setTrackingOptions(const TrackingOptions& o);
  const TrackingOptions& getTrackingOptions() const { return tracking_; }
  /// Stage 2 on (default): plan every IK switch of a global path (placement, statics,
  /// transit) and return a complete timed plan. Off: stop at the global path.
  void setPlanRegrasps(bool on) { plan_regrasps_ = on; }
  bool getPlanRegrasps() const { return plan_regrasps_; }
  void setSwitchOptions(const SwitchOptions& o);
  const SwitchOptions& getSwitchOptions() const { return switch_options_; }
  /// Nearest-neighbour bias towards vertices with fewer IK switches: each switch
  /// adds this many `range`s to a vertex's distance (0: the paper's plain
  /// distance). Keeps the trees from spending the IK-switch budget early.
  void setRegraspPenalty(double p);
  double getRegraspPenalty() const { return regrasp_penalty_; }
  /// Radius (SE(3) tracking metric) of the region blacklisted around the pose of
  /// an IK switch that stage 2 could not plan; 0 means range / 20 (the paper's).
  void setBlacklistRadius(double r);
  double getBlacklistRadius() const { return blacklist_radius_; }
  /// Shortcut attempts per closed-chain transfer of the final plan (re-tracked, grasps kept).
  void setShortcutAttempts(int n);
  int getShortcutAttempts() const { return shortcut_attempts_; }

  /// After a successful solve(): the global path, start to goal.
  const GlobalPath& globalPath() const { return path_; }
  /// After a successful solve() with stage 2: the complete timed plan.
  const Plan& plan() const { return plan_; }
  const PlannerStats& stats() const { return stats_; }
  /// Why the last solve() failed (empty after success).
  const std::string& failureReason() const { return reason_; }

  struct Impl;

 private:
  double range_ = 0.4;
  int max_regrasps_ = 3;
  int nearest_k_ = 2;
  int goal_configs_ = 4;
  bool keep_partial_ = true;
  std::uint64_t seed_ = 1;
  TrackingOptions tracking_;
  bool plan_regrasps_ = true;
  SwitchOptions switch_options_;
  int shortcut_attempts_ = 30;
  double regrasp_penalty_ = 0.5;
  double blacklist_radius_ = 0.0;
  GlobalPath path_;
  Plan plan_;
  PlannerStats stats_;
  std::string reason_;
  std::unique_ptr<Impl> impl_;
};

}  // namespace ikswitch
