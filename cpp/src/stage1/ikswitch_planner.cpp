#include "ikswitch/stage1/ikswitch_planner.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/geometric/PathGeometric.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "ikswitch/core/error.hpp"
#include "ikswitch/stage1/search_trees.hpp"
#include "ikswitch/stage2/switch_memory.hpp"
#include "ikswitch/timing/post_processing.hpp"

namespace ikswitch {

namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

namespace {

// Exactly the same configuration (the planner copies configurations, it does
// not recompute them, so a switch met again compares equal bit for bit).
bool sameConfig(const CompositeConfig& a, const CompositeConfig& b) {
  if (a.object.matrix() != b.object.matrix() || a.q.size() != b.q.size()) return false;
  for (size_t i = 0; i < a.q.size(); ++i)
    if (a.q[i] != b.q[i]) return false;
  return true;
}

// Uniform rotation (Shoemake 1992).
Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2 * M_PI * u(rng), u3 = 2 * M_PI * u(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3)).toRotationMatrix();
}

// The pose at SE(3) distance `range` from `from` towards `to` (geodesic in
// rotation, straight in translation), or `to` itself if it is nearer; `d` is
// their distance.
Pose steer(const Pose& from, const Pose& to, double d, double range) {
  if (d <= range) return to;
  const double f = range / d;
  Pose T = to;
  T.translation() = from.translation() + f * (to.translation() - from.translation());
  T.linear() = from.linear() * expSO3(f * logSO3(from.linear().transpose() * to.linear()));
  return T;
}

double secondsSince(Clock::time_point t) { return std::chrono::duration<double>(Clock::now() - t).count(); }

}  // namespace

struct IKSwitchPlanner::Impl {
  const CompositeStateSpace* space = nullptr;
  std::shared_ptr<const ClosedChainSystem> system;
  std::shared_ptr<const ClosedChainTracker> tracker;
  std::unique_ptr<SwitchPlanner> switch_planner;
  std::unique_ptr<TrackerWorkspace> ws;
  std::mt19937_64 rng;
  SearchTrees trees;
  std::vector<Pose> blacklist;
  // IK switches that stage 2 planned for earlier global paths: a switch stays on
  // its edge after a later switch of the same path fails, and the next global
  // path often passes through it again (possibly the other way round).
  struct SolvedSwitch {
    CompositeConfig before, after;
    std::vector<PlanSegment> segments;
  };
  std::vector<SolvedSwitch> solved_switches;
  // What stage 2 learned from its failures (families of requests, placements).
  SwitchMemory memory;
  std::vector<IKSwitchPlanner::SwitchAttempt> attempts;  // of the last solve()
  // Stage 1's share: iterations stage 1 still owes before stage 2 may plan a new
  // IK switch (after a failure; see setSwitchShare).
  double stage1_debt = 0;
  bool trees_ready = false;
  Clock::time_point solve_start;
  // OMPL states of the vertices for PlannerData (which keeps pointers, not copies).
  ob::SpaceInformation* si = nullptr;
  mutable std::vector<ob::State*> states;

  ~Impl() { freeStates(); }
  void freeStates() {
    for (auto* s : states) si->freeState(s);
    states.clear();
  }
  ob::State* stateOf(size_t k) const {
    while (states.size() <= k) {
      states.push_back(si->allocState());
      space->toState(trees.vertex(static_cast<int>(states.size()) - 1).c, states.back());
    }
    return states[k];
  }

  void reset() {
    freeStates();
    trees.clear();
    blacklist.clear();
    solved_switches.clear();
    memory.clear();
    stage1_debt = 0;
    trees_ready = false;
  }

  // The segments of a switch from `before` to `after` planned earlier, reversed
  // if it was planned the other way; empty if none.
  std::optional<std::vector<PlanSegment>> solvedSwitch(const CompositeConfig& before, const CompositeConfig& after) const {
    for (const auto& s : solved_switches) {
      if (sameConfig(s.before, before) && sameConfig(s.after, after)) return s.segments;
      if (sameConfig(s.before, after) && sameConfig(s.after, before)) return reversedSwitch(s.segments);
    }
    return std::nullopt;
  }

  bool blacklisted(const Pose& T, double radius) const {
    for (const auto& b : blacklist)
      if (se3Distance(T, b, space->rotationWeight()) < radius) return true;
    return false;
  }
  // A switch request that stage 1 does not make (and stage 2 does not plan): in
  // the blacklist (the paper's) or in a family that failed too often (SwitchMemory).
  bool refused(const SwitchRequest& r, double radius) const {
    return blacklisted(r.before.object, radius) || memory.refuses(r);
  }
};

IKSwitchPlanner::IKSwitchPlanner(const ob::SpaceInformationPtr& si)
    : ob::Planner(si, "IKSwitch"), impl_(std::make_unique<Impl>()) {
  impl_->si = si.get();
  specs_.approximateSolutions = false;
  specs_.directed = true;
  // Every registry parameter in OMPL's ParamSet (Benchmark, setParam), typed as declared.
  for (const ParameterInfo& info : plannerParameters()) {
    auto set = [this, &info](double v) {
      PlannerParameters p = parameters_;
      info.set(p, info.check(v));
      setParameters(p);
    };
    auto get = [this, &info] { return info.get(parameters_); };
    switch (info.type) {
      case ParameterType::Real:
        params().declareParam<double>(info.name, set, get);
        break;
      case ParameterType::Integer:
        params().declareParam<int>(info.name, [set](int v) { set(v); }, [get] { return static_cast<int>(get()); });
        break;
      case ParameterType::Boolean:
        params().declareParam<bool>(info.name, [set](bool v) { set(v ? 1.0 : 0.0); }, [get] { return get() != 0.0; });
        break;
    }
    params()[info.name].setRangeSuggestion(info.omplRange());
  }
}

IKSwitchPlanner::~IKSwitchPlanner() = default;

void IKSwitchPlanner::setRange(double r) {
  if (!(r > 0) || !std::isfinite(r)) throw InvalidInput("range (step size) must be positive, got " + std::to_string(r));
  parameters_.range = r;
}
void IKSwitchPlanner::setMaxRegrasps(int n) {
  if (n < 0) throw InvalidInput("max_regrasps must be >= 0, got " + std::to_string(n));
  parameters_.max_regrasps = n;
}
void IKSwitchPlanner::setNearestK(int k) {
  if (k < 1) throw InvalidInput("nearest_k must be >= 1, got " + std::to_string(k));
  parameters_.nearest_k = k;
}
void IKSwitchPlanner::setGoalConfigs(int n) {
  if (n < 1) throw InvalidInput("goal_configs must be >= 1, got " + std::to_string(n));
  parameters_.goal_configs = n;
}
void IKSwitchPlanner::setSeed(std::uint64_t seed) { seed_ = seed; }
void IKSwitchPlanner::setParameters(const PlannerParameters& p) {
  setRange(p.range);
  setMaxRegrasps(p.max_regrasps);
  setNearestK(p.nearest_k);
  setGoalConfigs(p.goal_configs);
  setKeepPartial(p.keep_partial);
  setPlanRegrasps(p.plan_regrasps);
  setShortcutAttempts(p.shortcut_attempts);
  setRegraspPenalty(p.regrasp_penalty);
  setBlacklistRadius(p.blacklist_radius);
  setStage1Share(p.stage1_share);
  setTrackingOptions(p.tracking);
  setSwitchOptions(p.switch_options);
}
void IKSwitchPlanner::setTrackingOptions(const TrackingOptions& o) {
  parameters_.tracking = o;
  impl_->tracker.reset();
}
void IKSwitchPlanner::setSwitchOptions(const SwitchOptions& o) {
  parameters_.switch_options = o;
  impl_->tracker.reset();
}
void IKSwitchPlanner::setBlacklistRadius(double r) {
  if (!(r >= 0) || !std::isfinite(r)) throw InvalidInput("blacklist_radius must be >= 0");
  parameters_.blacklist_radius = r;
}

void IKSwitchPlanner::setRegraspPenalty(double p) {
  if (!(p >= 0) || !std::isfinite(p)) throw InvalidInput("regrasp_penalty must be >= 0");
  parameters_.regrasp_penalty = p;
}
void IKSwitchPlanner::setStage1Share(double s) {
  if (!(s >= 0) || !std::isfinite(s)) throw InvalidInput("stage1_share must be finite and >= 0");
  parameters_.stage1_share = s;
}
void IKSwitchPlanner::setShortcutAttempts(int n) {
  if (n < 0) throw InvalidInput("shortcut_attempts must be >= 0");
  parameters_.shortcut_attempts = n;
}

void IKSwitchPlanner::setup() {
  ob::Planner::setup();
  impl_->space = dynamic_cast<const CompositeStateSpace*>(si_->getStateSpace().get());
  if (!impl_->space) throw InvalidInput("IKSwitchPlanner needs a CompositeStateSpace");
  impl_->system = impl_->space->systemPtr();
  impl_->tracker = std::make_shared<ClosedChainTracker>(impl_->system, parameters_.tracking);
  impl_->switch_planner = std::make_unique<SwitchPlanner>(impl_->system, impl_->tracker, parameters_.switch_options);
  impl_->ws = std::make_unique<TrackerWorkspace>(*impl_->system);
  impl_->memory = SwitchMemory(parameters_.switch_options.memory);
}

void IKSwitchPlanner::clear() {
  ob::Planner::clear();
  impl_->reset();
  path_ = {};
  stats_ = {};
  reason_.clear();
}

// Algorithm 1 (Plan) in RRTConnect's shape: sample, grow one tree, connect the
// other, plan the switches of the global path or reorganise, swap the trees.
ob::PlannerStatus IKSwitchPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  impl_->solve_start = Clock::now();
  checkValidity();
  if (!impl_->tracker) setup();
  auto& I = *impl_;
  path_ = {};
  reason_.clear();
  stats_ = {};
  I.attempts.clear();
  CompositeConfig start;
  if (const auto invalid = setUpQuery(start); invalid != ob::PlannerStatus::UNKNOWN) {
    stats_.total_time = stats_.global_time = secondsSince(I.solve_start);
    return invalid;
  }

  std::vector<PlanSegment> segments;  // the complete plan, once stage 2 succeeds
  bool solved = false;
  int tree = 0;  // the tree grown in this iteration (T_f); the other one is T_b
  // A connection whose switches stage 2 deferred (stage 1 had its share to run):
  // planned once the share is run, if the trees have not joined its ends since.
  std::optional<Connection> deferred;
  // Stage 2 on the global path through a connection, then a reorganisation on failure.
  auto joinTrees = [&](const Connection& connection) {
    const bool from_start = I.trees.vertex(connection.grown).tree == 0;  // the grown vertex is in the start tree
    const std::vector<PathPiece> path =
        from_start ? I.trees.pathThrough(connection.grown, connection.other, reversed(connection.other_to_grown))
                   : I.trees.pathThrough(connection.other, connection.grown, connection.other_to_grown);
    int failed_owner = -1;
    const SwitchesStatus status = planSwitches(path, ptc, segments, failed_owner);
    if (status == SwitchesStatus::Planned) {
      path_ = assembleGlobalPath(path, start);
      solved = true;
    } else if (status == SwitchesStatus::Deferred) {
      deferred = connection;
    } else if (!ptc) {
      reorganizeTrees(connection, failed_owner);
    }
  };
  while (!ptc && !solved) {
    ++stats_.iterations;
    I.stage1_debt = std::max(0.0, I.stage1_debt - 1);
    if (deferred && I.stage1_debt <= 0) {
      const Connection c = *deferred;
      deferred.reset();
      if (I.trees.vertex(c.grown).tree != I.trees.vertex(c.other).tree) {
        joinTrees(c);
        continue;
      }
    }
    int v_new = -1;
    Connection connection;
    if (growTree(tree, sampleObjectPose(), v_new) != GrowStatus::Trapped &&
        connectTree(1 - tree, v_new, connection) == ConnectStatus::Connected)
      joinTrees(connection);
    tree = 1 - tree;  // swap the trees
  }
  return finishSolve(solved, std::move(segments), ptc);
}

// The start and the goal checked, the trees rooted (once per query); UNKNOWN
// when the query is valid, else why not (failureReason()).
ob::PlannerStatus::StatusType IKSwitchPlanner::setUpQuery(CompositeConfig& start) {
  if (const auto invalid = checkStart(start); invalid != ob::PlannerStatus::UNKNOWN) return invalid;
  const auto goal = std::dynamic_pointer_cast<ObjectPoseGoal>(pdef_->getGoal());
  if (!goal) {
    reason_ = "the goal must be an ObjectPoseGoal";
    return ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE;
  }
  const auto status = rootTrees(start, *goal);
  impl_->trees.setSwitchPenalty(parameters_.regrasp_penalty * parameters_.range);
  return status;
}

ob::PlannerStatus::StatusType IKSwitchPlanner::checkStart(CompositeConfig& start) {
  const ob::State* st = pdef_->getStartState(0);
  if (!st) {
    reason_ = "no start state";
    return ob::PlannerStatus::INVALID_START;
  }
  const auto& sys = *impl_->system;
  start = impl_->space->fromState(st);
  const auto r = sys.graspResidual(start);
  if (r.position > 1e-4 || r.rotation > 1e-3) {
    std::ostringstream s;
    s << "invalid start: arm '" << sys.armNames()[r.arm] << "' does not match its grasp (residual " << r.position
      << " m, " << r.rotation << " rad)";
    reason_ = s.str();
    return ob::PlannerStatus::INVALID_START;
  }
  if (!sys.isValid(impl_->ws->collision, start)) {
    reason_ = "invalid start: outside the joint limits or in collision";
    return ob::PlannerStatus::INVALID_START;
  }
  return ob::PlannerStatus::UNKNOWN;
}

// The start tree at the start; the goal tree at the goal composite
// configurations: every collision-free combination of IK solutions not at a
// limit, closest to the start in joint space first (or the goal's designated
// configurations, each checked like the start). Once per query: a later
// solve() goes on with the trees of the earlier one.
ob::PlannerStatus::StatusType IKSwitchPlanner::rootTrees(const CompositeConfig& start, const ObjectPoseGoal& goal) {
  auto& I = *impl_;
  const auto& sys = *I.system;
  if (!I.trees_ready) {
    I.reset();
    I.rng.seed(seed_);
    I.trees = SearchTrees(I.space->rotationWeight());
    I.trees.addRoot(0, start);
    std::string why;
    std::vector<CompositeConfig> combos;
    if (!goal.configurations().empty()) {
      for (const auto& g : goal.configurations()) {
        if (!sys.isValid(I.ws->collision, g)) {
          reason_ = "invalid goal: a goal configuration is outside the joint limits or in collision";
          return ob::PlannerStatus::INVALID_GOAL;
        }
        combos.push_back(g);
      }
    } else {
      combos = sys.ikCombinations(I.ws->collision, goal.pose(), start.q, parameters_.tracking.limit_margin, &why);
    }
    if (combos.empty()) {
      reason_ = "invalid goal: " + why + " at the goal pose";
      return ob::PlannerStatus::INVALID_GOAL;
    }
    const size_t n_goal = goal.configurations().empty() ? static_cast<size_t>(parameters_.goal_configs) : combos.size();
    for (size_t k = 0; k < combos.size() && k < n_goal; ++k) I.trees.addRoot(1, combos[k]);
    I.trees_ready = true;
  }
  stats_.goal_configs = static_cast<int>(I.trees.members(1).size());
  return ob::PlannerStatus::UNKNOWN;
}

// SampleSE3Config: a uniform rotation, a uniform position in the sampling box.
Pose IKSwitchPlanner::sampleObjectPose() {
  auto& I = *impl_;
  const auto& box = I.space->box();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  Pose T = Pose::Identity();
  T.linear() = randomRotation(I.rng);
  for (int i = 0; i < 3; ++i) T.translation()[i] = box.lower[i] + u01(I.rng) * (box.upper[i] - box.lower[i]);
  return T;
}

IKSwitchPlanner::GrowStatus IKSwitchPlanner::growTree(int tree, const Pose& target, int& new_vertex) {
  auto& I = *impl_;
  const double c = I.space->rotationWeight();
  for (int v : I.trees.nearest(tree, target, parameters_.nearest_k, parameters_.max_regrasps)) {
    const TreeVertex& V = I.trees.vertex(v);
    const double d = se3Distance(V.c.object, target, c);
    ++stats_.tracking_calls;
    TrackResult r = I.tracker->track(*I.ws, V.c, steer(V.c.object, target, d, parameters_.range), V.switches < parameters_.max_regrasps);
    CompositeConfig end;
    GrowStatus status = GrowStatus::Advanced;
    if (r.status == TrackStatus::Reached) {
      end = r.waypoints.back();
      if (d <= parameters_.range) status = GrowStatus::Reached;
    } else if (r.status == TrackStatus::NeedSwitch && !I.refused(*r.switch_request, blacklistRadius())) {
      end = r.switch_request->after;
    } else if (parameters_.keep_partial && !r.waypoints.empty() &&
               4 * se3Distance(V.c.object, r.waypoints.back().object, c) >= std::min(d, parameters_.range)) {
      end = r.waypoints.back();
      r.switch_request.reset();
    } else {
      continue;
    }
    std::vector<PathPiece> edge;
    if (!r.waypoints.empty()) edge.push_back(transferPiece(V.c, r.waypoints, r.times));
    if (r.switch_request)
      edge.push_back(switchPiece(r.switch_request->before, r.switch_request->after, r.switch_request->arms));
    new_vertex = I.trees.addVertex(v, end, std::move(edge));
    return status;
  }
  return GrowStatus::Trapped;
}

IKSwitchPlanner::ConnectStatus IKSwitchPlanner::connectTree(int tree, int vertex, Connection& connection) {
  auto& I = *impl_;
  const TreeVertex& Vn = I.trees.vertex(vertex);
  for (int u : I.trees.nearest(tree, Vn.c.object, parameters_.nearest_k, parameters_.max_regrasps - Vn.switches)) {
    const TreeVertex& U = I.trees.vertex(u);
    ++stats_.tracking_calls;
    TrackResult r = I.tracker->track(*I.ws, U.c, Vn.c.object, false);
    if (r.status != TrackStatus::Reached) continue;
    const CompositeConfig e = r.waypoints.back();
    // The arms that stay on their branch snap onto the vertex (they differ by
    // tracking noise only); the others switch at the junction.
    const std::vector<int> switching = differingArms(e, Vn.c, 1e-3);
    CompositeConfig joint = Vn.c;
    for (int i : switching) joint.q[i] = e.q[i];
    if (!switching.empty() &&
        (Vn.switches + U.switches >= parameters_.max_regrasps || I.refused({switching, joint, Vn.c}, blacklistRadius())))
      continue;
    r.waypoints.back() = joint;
    connection.grown = vertex;
    connection.other = u;
    connection.other_to_grown = {transferPiece(U.c, r.waypoints, r.times)};
    if (!switching.empty()) connection.other_to_grown.push_back(switchPiece(joint, Vn.c, switching));
    return ConnectStatus::Connected;
  }
  return ConnectStatus::Trapped;
}

IKSwitchPlanner::SwitchesStatus IKSwitchPlanner::planSwitches(const std::vector<PathPiece>& path,
                                                              const ob::PlannerTerminationCondition& ptc,
                                                              std::vector<PlanSegment>& segments, int& failed_owner) {
  if (!parameters_.plan_regrasps) return SwitchesStatus::Planned;
  auto& I = *impl_;
  // What is known first, nothing planned: a switch that stage 1 would not request
  // now (its family failed too often since the edge was made) fails the path at
  // once; a switch not planned before waits while stage 1 owes iterations.
  bool unplanned = false;
  for (const auto& m : path) {
    if (!m.is_switch) continue;
    const SwitchRequest req{m.arms, m.configs[0], m.configs[1]};
    if (I.solvedSwitch(req.before, req.after)) continue;
    if (I.refused(req, blacklistRadius())) {
      failed_owner = m.owner;
      ++stats_.refused_paths;
      ++stats_.switch_plans;     // asked for, and
      ++stats_.stage2_failures;  // a failure all the same, known without planning
      return SwitchesStatus::Failed;
    }
    unplanned = true;
  }
  if (unplanned && I.stage1_debt > 0) {
    ++stats_.deferred_paths;
    return SwitchesStatus::Deferred;
  }
  const auto t0 = Clock::now();
  const std::function<bool()> stop = [&ptc] { return static_cast<bool>(ptc); };
  SwitchesStatus status = SwitchesStatus::Planned;
  segments.clear();
  for (const auto& m : path) {
    if (!m.is_switch) {
      PlanSegment seg;
      seg.kind = PlanSegment::Kind::Transfer;
      seg.configs = m.configs;
      segments.push_back(std::move(seg));
    } else if (!planSwitch(m, stop, segments)) {
      failed_owner = m.owner;
      status = SwitchesStatus::Failed;
      ++stats_.stage2_failures;
      break;
    }
  }
  stats_.regrasp_time += secondsSince(t0);
  return status;
}

// One IK switch of the global path: reused if an earlier global path planned it
// (either way round), else planned by stage 2 (and remembered); on failure its
// pose is blacklisted, its family and placements remembered (SwitchMemory), and
// stage 1 owes stage1_share iterations per placement that was tracked.
bool IKSwitchPlanner::planSwitch(const PathPiece& piece, const std::function<bool()>& stop,
                                 std::vector<PlanSegment>& segments) {
  auto& I = *impl_;
  const SwitchRequest req{piece.arms, piece.configs[0], piece.configs[1]};
  ++stats_.switch_plans;
  if (auto cached = I.solvedSwitch(req.before, req.after)) {
    ++stats_.switch_cache_hits;
    segments.insert(segments.end(), cached->begin(), cached->end());
    return true;
  }
  SwitchStats rs;
  auto segs = I.switch_planner->plan(*I.ws, req, I.rng, stop, rs, reason_, &I.memory);
  I.attempts.push_back({req, segs.has_value(), stats_.iterations, rs});
  stats_.placements_tried += rs.placements_tried;
  stats_.equilibrium_failures += rs.equilibrium_failures;
  stats_.reach_failures += rs.reach_failures;
  stats_.known_failures += rs.known_failures;
  stats_.path_failures += rs.path_failures;
  stats_.transit_failures += rs.transit_failures;
  if (!segs) {
    I.blacklist.push_back(req.before.object);
    if (!(stop && stop())) {
      I.memory.recordFailure(req);
      I.stage1_debt += parameters_.stage1_share * (rs.path_failures + rs.transit_failures);
    }
    return false;
  }
  ++stats_.stage2_successes;
  segments.insert(segments.end(), segs->begin(), segs->end());
  I.solved_switches.push_back({req.before, req.after, std::move(*segs)});
  return true;
}

ReorganizeStatus IKSwitchPlanner::reorganizeTrees(const Connection& connection, int failed_owner) {
  if (failed_owner < 0) return ReorganizeStatus::Unchanged;  // the junction's switch: no edge to drop
  auto& trees = impl_->trees;
  // x: the end of the connection in the failed vertex's tree; y: the other end.
  const bool grown_side = trees.vertex(failed_owner).tree == trees.vertex(connection.grown).tree;
  const int x = grown_side ? connection.grown : connection.other;
  const int y = grown_side ? connection.other : connection.grown;
  const ReorganizeStatus status =
      trees.reorganize(failed_owner, x, y, grown_side ? connection.other_to_grown : reversed(connection.other_to_grown));
  stats_.reorganizations += status == ReorganizeStatus::Moved;
  return status;
}

// Statistics, the failure reason or the post-processed plan, and the OMPL solution path.
ob::PlannerStatus IKSwitchPlanner::finishSolve(bool solved, std::vector<PlanSegment> segments,
                                               const ob::PlannerTerminationCondition& ptc) {
  auto& I = *impl_;
  stats_.start_tree = I.trees.members(0).size();
  stats_.goal_tree = I.trees.members(1).size();
  stats_.total_time = secondsSince(I.solve_start);
  stats_.global_time = stats_.total_time - stats_.regrasp_time;
  if (!solved) {
    std::ostringstream s;
    s << "timeout: no path found in " << stats_.iterations << " iterations (trees of " << stats_.start_tree << " and "
      << stats_.goal_tree << " vertices, regrasp limit " << parameters_.max_regrasps << ", " << stats_.stage2_failures
      << " failed IK-switch plans";
    if (stats_.refused_paths) s << ", " << stats_.refused_paths << " paths through refused switch families";
    if (stats_.stage2_failures) s << "; last: " << reason_;
    s << ")";
    reason_ = s.str();
    return ob::PlannerStatus::TIMEOUT;
  }
  reason_.clear();
  stats_.regrasps = static_cast<int>(path_.switches.size());
  plan_ = {};
  if (parameters_.plan_regrasps) {
    const auto t0 = Clock::now();
    plan_.segments = finishPlan(std::move(segments), *I.tracker, *I.ws, I.rng, parameters_.shortcut_attempts,
                                [&ptc] { return static_cast<bool>(ptc); });
    stats_.postprocess_time = secondsSince(t0);
    stats_.total_time += stats_.postprocess_time;
  }
  auto gp = std::make_shared<ompl::geometric::PathGeometric>(si_);
  ob::State* tmp = si_->allocState();
  for (const auto& transfer : path_.transfers)
    for (const auto& c : transfer) {
      I.space->toState(c, tmp);
      gp->append(tmp);
    }
  si_->freeState(tmp);
  pdef_->addSolutionPath(gp, false, 0.0, getName());
  return ob::PlannerStatus::EXACT_SOLUTION;
}

const SearchTrees& IKSwitchPlanner::trees() const { return impl_->trees; }
const std::vector<IKSwitchPlanner::SwitchAttempt>& IKSwitchPlanner::switchAttempts() const { return impl_->attempts; }
const SwitchMemory& IKSwitchPlanner::switchMemory() const { return impl_->memory; }

void IKSwitchPlanner::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  const auto& I = *impl_;
  if (!I.space) return;
  // Tags: 1 start tree, 2 goal tree; +10 for a vertex reached through an IK switch.
  for (int k = 0; k < I.trees.size(); ++k) {
    const TreeVertex& v = I.trees.vertex(k);
    ob::PlannerDataVertex pv(I.stateOf(k), (v.tree + 1) + (countSwitches(v.edge) ? 10 : 0));
    if (v.parent < 0) {
      if (v.tree == 0) data.addStartVertex(pv);
      else data.addGoalVertex(pv);
    } else {
      data.addVertex(pv);
    }
  }
  for (int k = 0; k < I.trees.size(); ++k) {
    const TreeVertex& v = I.trees.vertex(k);
    if (v.parent < 0) continue;
    ob::PlannerDataVertex pv(I.stateOf(v.parent)), cv(I.stateOf(k));
    if (v.tree == 0) data.addEdge(pv, cv);
    else data.addEdge(cv, pv);  // the goal tree's edges point towards the goal
  }
}

}  // namespace ikswitch
