#include "ikswitch/stage1/ikswitch_planner.hpp"

#include <ompl/base/PlannerData.h>
#include <ompl/geometric/PathGeometric.h>

#include <algorithm>
#include <chrono>
#include <cmath>
#include <optional>
#include <sstream>

#include "ikswitch/core/error.hpp"
#include "ikswitch/timing/time_parameterization.hpp"

namespace ikswitch {

namespace ob = ompl::base;
using Clock = std::chrono::steady_clock;

// ---------------------------------------------------------------------------
// Goal and validity checker

ObjectPoseGoal::ObjectPoseGoal(const ob::SpaceInformationPtr& si, const Pose& pose, double tolerance)
    : ob::Goal(si), pose_(checkedPose(pose.matrix(), "goal pose")), tolerance_(tolerance) {}

bool ObjectPoseGoal::isSatisfied(const ob::State* st) const { return isSatisfied(st, nullptr); }

bool ObjectPoseGoal::isSatisfied(const ob::State* st, double* distance) const {
  const auto* space = si_->getStateSpace()->as<CompositeStateSpace>();
  const CompositeConfig c = space->fromState(st);
  const double d = se3Distance(c.object, pose_, space->rotationWeight());
  if (distance) *distance = d;
  if (d > tolerance_) return false;
  if (configurations_.empty()) return true;
  for (const auto& g : configurations_) {
    bool same = g.q.size() == c.q.size();
    for (size_t i = 0; same && i < g.q.size(); ++i)
      same = g.q[i].size() == c.q[i].size() && (g.q[i] - c.q[i]).cwiseAbs().maxCoeff() <= joint_tolerance_;
    if (same) return true;
  }
  return false;
}

void ObjectPoseGoal::setConfigurations(std::vector<CompositeConfig> configs, double joint_tolerance) {
  const auto* space = si_->getStateSpace()->as<CompositeStateSpace>();
  const ClosedChainSystem& sys = space->system();
  for (size_t k = 0; k < configs.size(); ++k) {
    const std::string what = "goal configuration " + std::to_string(k);
    sys.checkConfig(configs[k], what);
    if (se3Distance(configs[k].object, pose_, space->rotationWeight()) > tolerance_)
      throw InvalidInput(what + ": its object pose is not the goal pose");
    const auto r = sys.graspResidual(configs[k]);
    if (r.position > 1e-4 || r.rotation > 1e-3)
      throw InvalidInput(what + ": the arms do not hold the object at the goal pose (grasp residual " +
                         std::to_string(r.position) + " m, " + std::to_string(r.rotation) + " rad)");
  }
  configurations_ = std::move(configs);
  joint_tolerance_ = joint_tolerance;
}

CompositeValidityChecker::CompositeValidityChecker(const ob::SpaceInformationPtr& si, double position_tolerance,
                                                   double rotation_tolerance)
    : ob::StateValidityChecker(si),
      space_(si->getStateSpace()->as<CompositeStateSpace>()),
      position_tolerance_(position_tolerance),
      rotation_tolerance_(rotation_tolerance) {}

bool CompositeValidityChecker::isValid(const ob::State* s) const {
  const CompositeConfig c = space_->fromState(s);
  const auto& sys = space_->system();
  const auto r = sys.graspResidual(c);
  if (r.position > position_tolerance_ || r.rotation > rotation_tolerance_) return false;
  // A checker may be called from several threads: one workspace per call.
  CollisionWorkspace ws(sys.world());
  return sys.isValid(ws, c);
}

// ---------------------------------------------------------------------------
// Planner internals

namespace {

// One piece of a path: a closed-chain transfer, or an IK switch at a fixed object pose.
struct Move {
  bool is_switch = false;
  std::vector<CompositeConfig> configs;  // transfer: waypoints, first = start; switch: {before, after}
  std::vector<double> times;             // transfer only, first = 0
  std::vector<int> arms;                 // switch only
  int owner = -1;                        // switch only: the vertex whose edge holds it (-1: a tree junction)
};

std::vector<Move> reversedMoves(const std::vector<Move>& moves);

Move reversed(const Move& m) {
  Move r = m;
  std::reverse(r.configs.begin(), r.configs.end());
  if (!m.is_switch) {
    const double T = m.times.back();
    for (size_t i = 0; i < m.times.size(); ++i) r.times[i] = T - m.times[m.times.size() - 1 - i];
  }
  return r;
}

std::vector<Move> reversedMoves(const std::vector<Move>& moves) {
  std::vector<Move> out;
  for (auto it = moves.rbegin(); it != moves.rend(); ++it) out.push_back(reversed(*it));
  return out;
}

int countSwitches(const std::vector<Move>& moves) {
  int n = 0;
  for (const auto& m : moves) n += m.is_switch;
  return n;
}

Move transferMove(const CompositeConfig& from, const std::vector<CompositeConfig>& waypoints,
                  const std::vector<double>& times) {
  Move m;
  m.configs.push_back(from);
  m.times.push_back(0.0);
  m.configs.insert(m.configs.end(), waypoints.begin(), waypoints.end());
  m.times.insert(m.times.end(), times.begin(), times.end());
  return m;
}

Move switchMove(const CompositeConfig& before, const CompositeConfig& after, const std::vector<int>& arms) {
  Move m;
  m.is_switch = true;
  m.configs = {before, after};
  m.arms = arms;
  return m;
}

// Exactly the same configuration (the planner copies configurations, it does
// not recompute them, so a switch met again compares equal bit for bit).
bool sameConfig(const CompositeConfig& a, const CompositeConfig& b) {
  if (a.object.matrix() != b.object.matrix() || a.q.size() != b.q.size()) return false;
  for (size_t i = 0; i < a.q.size(); ++i)
    if (a.q[i] != b.q[i]) return false;
  return true;
}

// The segments of an IK switch played backwards: transfers and transits run
// the other way, each regrasp becomes the release of the same arm at the same
// placement (so it takes that release's contacts and equilibrium, which depend
// on the object pose and the released arm only) and each release a regrasp.
std::vector<PlanSegment> reversedSwitch(const std::vector<PlanSegment>& segs) {
  std::vector<PlanSegment> out(segs.rbegin(), segs.rend());
  for (auto& s : out) {
    std::reverse(s.configs.begin(), s.configs.end());
    if (s.kind == PlanSegment::Kind::Transfer && !s.times.empty()) {
      const double T = s.times.back();
      std::vector<double> t;
      for (auto it = s.times.rbegin(); it != s.times.rend(); ++it) t.push_back(T - *it);
      s.times = std::move(t);
    } else if (s.kind == PlanSegment::Kind::Transit) {
      s.times.clear();  // timed later (timePlan)
    } else if (s.kind == PlanSegment::Kind::Regrasp) {
      s.kind = PlanSegment::Kind::Release;
      for (const auto& r : segs)
        if (r.kind == PlanSegment::Kind::Release && r.arm == s.arm) {
          s.contacts = r.contacts;
          s.equilibrium = r.equilibrium;
        }
    } else if (s.kind == PlanSegment::Kind::Release) {
      s.kind = PlanSegment::Kind::Regrasp;
      s.contacts.clear();
      s.equilibrium = {};
    }
  }
  return out;
}

std::vector<int> differingArms(const CompositeConfig& a, const CompositeConfig& b, double tol) {
  std::vector<int> arms;
  for (size_t i = 0; i < a.q.size(); ++i)
    if ((a.q[i] - b.q[i]).cwiseAbs().maxCoeff() > tol) arms.push_back(static_cast<int>(i));
  return arms;
}

// Uniform rotation (Shoemake 1992).
Eigen::Matrix3d randomRotation(std::mt19937_64& rng) {
  std::uniform_real_distribution<double> u(0.0, 1.0);
  const double u1 = u(rng), u2 = 2 * M_PI * u(rng), u3 = 2 * M_PI * u(rng);
  const double a = std::sqrt(1 - u1), b = std::sqrt(u1);
  return Eigen::Quaterniond(b * std::cos(u3), a * std::sin(u2), a * std::cos(u2), b * std::sin(u3)).toRotationMatrix();
}

}  // namespace

struct IKSwitchPlanner::Impl {
  struct Vertex {
    CompositeConfig c;                     // configuration the vertex grows from (after its switch, if any)
    int parent = -1;
    int tree = 0;                          // 0: start tree, 1: goal tree
    int regrasps = 0;                      // switches on the path from the root
    std::vector<Move> edge;                // from the parent's c to c
  };

  const CompositeStateSpace* space = nullptr;
  std::shared_ptr<const ClosedChainSystem> system;
  std::shared_ptr<const ClosedChainTracker> tracker;
  std::unique_ptr<RegraspPlanner> regrasp;
  std::unique_ptr<TrackerWorkspace> ws;
  std::mt19937_64 rng;
  std::vector<Vertex> vertices;
  std::vector<int> members[2];
  std::vector<Pose> blacklist;
  // IK switches that stage 2 planned for earlier global paths: a switch stays on
  // its edge after a later switch of the same path fails, and the next global
  // path often passes through it again (possibly the other way round).
  struct SolvedSwitch {
    CompositeConfig before, after;
    std::vector<PlanSegment> segments;
  };
  std::vector<SolvedSwitch> solved_switches;
  bool trees_ready = false;
  double regrasp_penalty = 0.0;  // added to the NN distance per IK switch of a vertex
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
      space->toState(vertices[states.size() - 1].c, states.back());
    }
    return states[k];
  }

  void reset() {
    freeStates();
    vertices.clear();
    members[0].clear();
    members[1].clear();
    blacklist.clear();
    solved_switches.clear();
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

  int addVertex(Vertex v) {
    vertices.push_back(std::move(v));
    const int id = static_cast<int>(vertices.size()) - 1;
    members[vertices.back().tree].push_back(id);
    return id;
  }

  bool blacklisted(const Pose& T, double radius) const {
    for (const auto& b : blacklist)
      if (se3Distance(T, b, space->rotationWeight()) < radius) return true;
    return false;
  }

  // The k vertices of `tree` nearest to T among those with at most `budget` switches.
  std::vector<int> nearest(int tree, const Pose& T, int k, int budget) const {
    std::vector<std::pair<double, int>> d;
    for (int id : members[tree])
      if (vertices[id].regrasps <= budget)
        d.emplace_back(se3Distance(vertices[id].c.object, T, space->rotationWeight()) + regrasp_penalty * vertices[id].regrasps, id);
    const size_t n = std::min<size_t>(k, d.size());
    std::partial_sort(d.begin(), d.begin() + n, d.end());
    std::vector<int> out;
    for (size_t i = 0; i < n; ++i) out.push_back(d[i].second);
    return out;
  }

  // Moves from the root of v's tree to v; switches know their vertex.
  std::vector<Move> chain(int v) const {
    std::vector<int> ids;
    for (int w = v; w >= 0; w = vertices[w].parent) ids.push_back(w);
    std::vector<Move> moves;
    for (auto it = ids.rbegin(); it != ids.rend(); ++it)
      for (Move m : vertices[*it].edge) {
        if (m.is_switch) m.owner = *it;
        moves.push_back(std::move(m));
      }
    return moves;
  }

  // Tree reorganisation after a failed IK switch on vertex f's edge (paper,
  // section IV-C): only the edge from f's parent to f is dropped; f's subtree
  // stays attached through the connection x -- y and joins y's tree. `to_x` are
  // the moves from y's configuration to x's.
  void reorganize(int f, int x, int y, const std::vector<Move>& to_x) {
    std::vector<int> line;  // x, parent(x), ..., f
    for (int w = x; w >= 0; w = vertices[w].parent) {
      line.push_back(w);
      if (w == f) break;
    }
    if (line.back() != f) return;  // f is not on the connection's side (cannot happen)
    std::vector<std::vector<Move>> old;
    for (int w : line) old.push_back(vertices[w].edge);
    vertices[x].parent = y;
    vertices[x].edge = to_x;
    for (size_t k = 1; k < line.size(); ++k) {
      vertices[line[k]].parent = line[k - 1];
      vertices[line[k]].edge = reversedMoves(old[k - 1]);
    }
    // Every vertex whose root chain now passes through y joins y's tree.
    const int tree = vertices[y].tree;
    std::vector<int> order;  // vertices of the moved subtree, parents first
    std::vector<char> moved(vertices.size(), 0);
    order.push_back(x);
    moved[x] = 1;
    for (size_t k = 0; k < order.size(); ++k)
      for (size_t w = 0; w < vertices.size(); ++w)
        if (!moved[w] && vertices[w].parent == order[k]) {
          moved[w] = 1;
          order.push_back(static_cast<int>(w));
        }
    for (int w : order) {
      vertices[w].tree = tree;
      vertices[w].regrasps = vertices[vertices[w].parent].regrasps + countSwitches(vertices[w].edge);
    }
    for (int t = 0; t < 2; ++t) members[t].clear();
    for (size_t w = 0; w < vertices.size(); ++w) members[vertices[w].tree].push_back(static_cast<int>(w));
  }
};

// Joins moves into a GlobalPath: consecutive transfers merge, a switch with no
// transfer before or after it gets a one-configuration transfer.
static GlobalPath assemble(const std::vector<Move>& moves, const CompositeConfig& start) {
  GlobalPath g;
  g.transfers.push_back({start});
  g.times.push_back({0.0});
  for (const auto& m : moves) {
    if (m.is_switch) {
      g.regrasps.push_back(RegraspRequest{m.arms, m.configs[0], m.configs[1]});
      g.transfers.push_back({m.configs[1]});
      g.times.push_back({0.0});
    } else {
      auto& t = g.transfers.back();
      auto& tt = g.times.back();
      const double t0 = tt.back();
      for (size_t i = 1; i < m.configs.size(); ++i) {  // configs[0] is where the last transfer ends
        t.push_back(m.configs[i]);
        tt.push_back(t0 + m.times[i]);
      }
    }
  }
  return g;
}

IKSwitchPlanner::IKSwitchPlanner(const ob::SpaceInformationPtr& si)
    : ob::Planner(si, "IKSwitch"), impl_(std::make_unique<Impl>()) {
  impl_->si = si.get();
  specs_.approximateSolutions = false;
  specs_.directed = true;
  declareParam<double>("range", this, &IKSwitchPlanner::setRange, &IKSwitchPlanner::getRange, "0.01:0.01:2.0");
  declareParam<int>("max_regrasps", this, &IKSwitchPlanner::setMaxRegrasps, &IKSwitchPlanner::getMaxRegrasps, "0:1:10");
  declareParam<int>("nearest_k", this, &IKSwitchPlanner::setNearestK, &IKSwitchPlanner::getNearestK, "1:1:10");
  declareParam<int>("goal_configs", this, &IKSwitchPlanner::setGoalConfigs, &IKSwitchPlanner::getGoalConfigs, "1:1:64");
  declareParam<double>("regrasp_penalty", this, &IKSwitchPlanner::setRegraspPenalty, &IKSwitchPlanner::getRegraspPenalty, "0.:0.1:5.");
  declareParam<double>("blacklist_radius", this, &IKSwitchPlanner::setBlacklistRadius, &IKSwitchPlanner::getBlacklistRadius, "0.:0.01:1.");
  declareParam<bool>("keep_partial", this, &IKSwitchPlanner::setKeepPartial, &IKSwitchPlanner::getKeepPartial, "0,1");
}

IKSwitchPlanner::~IKSwitchPlanner() = default;

void IKSwitchPlanner::setRange(double r) {
  if (!(r > 0) || !std::isfinite(r)) throw InvalidInput("range (step size) must be positive, got " + std::to_string(r));
  range_ = r;
}
void IKSwitchPlanner::setMaxRegrasps(int n) {
  if (n < 0) throw InvalidInput("max_regrasps must be >= 0, got " + std::to_string(n));
  max_regrasps_ = n;
}
void IKSwitchPlanner::setNearestK(int k) {
  if (k < 1) throw InvalidInput("nearest_k must be >= 1, got " + std::to_string(k));
  nearest_k_ = k;
}
void IKSwitchPlanner::setGoalConfigs(int n) {
  if (n < 1) throw InvalidInput("goal_configs must be >= 1, got " + std::to_string(n));
  goal_configs_ = n;
}
void IKSwitchPlanner::setSeed(std::uint64_t seed) { seed_ = seed; }
void IKSwitchPlanner::setTrackingOptions(const TrackingOptions& o) {
  tracking_ = o;
  impl_->tracker.reset();
}
void IKSwitchPlanner::setRegraspOptions(const RegraspOptions& o) {
  regrasp_options_ = o;
  impl_->tracker.reset();
}
void IKSwitchPlanner::setBlacklistRadius(double r) {
  if (!(r >= 0) || !std::isfinite(r)) throw InvalidInput("blacklist_radius must be >= 0");
  blacklist_radius_ = r;
}

void IKSwitchPlanner::setRegraspPenalty(double p) {
  if (!(p >= 0) || !std::isfinite(p)) throw InvalidInput("regrasp_penalty must be >= 0");
  regrasp_penalty_ = p;
}
void IKSwitchPlanner::setShortcutAttempts(int n) {
  if (n < 0) throw InvalidInput("shortcut_attempts must be >= 0");
  shortcut_attempts_ = n;
}

std::vector<PlanSegment> IKSwitchPlanner::finishPlan(std::vector<PlanSegment> segments,
                                                     const std::function<bool()>& stop) {
  auto& I = *impl_;
  const auto& sys = *I.system;
  // Merge consecutive transfers (the robot does not stop at the vertices in between).
  std::vector<PlanSegment> merged;
  for (auto& seg : segments) {
    if (!merged.empty() && seg.kind == PlanSegment::Kind::Transfer && merged.back().kind == PlanSegment::Kind::Transfer) {
      auto& last = merged.back();
      last.configs.insert(last.configs.end(), seg.configs.begin() + 1, seg.configs.end());
    } else {
      merged.push_back(std::move(seg));
    }
  }
  // Shortcut the closed-chain transfers: re-track from waypoint i straight to
  // waypoint j's object pose and keep it when the arms arrive in the same branches.
  auto jointLength = [](const std::vector<CompositeConfig>& cs, size_t i, size_t j) {
    double L = 0;
    for (size_t k = i + 1; k <= j; ++k)
      for (size_t a = 0; a < cs[k].q.size(); ++a) L += (cs[k].q[a] - cs[k - 1].q[a]).norm();
    return L;
  };
  for (auto& seg : merged) {
    if (seg.kind != PlanSegment::Kind::Transfer) continue;
    auto& cs = seg.configs;
    // The shortcuts are optional (the plan is valid without them): once the
    // planner must stop they are skipped, the time parameterisation below is not.
    for (int t = 0; t < shortcut_attempts_ && cs.size() > 3 && !stop(); ++t) {
      std::uniform_int_distribution<size_t> pick(0, cs.size() - 1);
      size_t i = pick(I.rng), j = pick(I.rng);
      if (i > j) std::swap(i, j);
      if (j < i + 3) continue;
      const TrackResult r = I.tracker->track(*I.ws, cs[i], cs[j].object, false);
      if (r.status != TrackStatus::Reached || !differingArms(r.waypoints.back(), cs[j], 1e-3).empty()) continue;
      std::vector<CompositeConfig> repl(r.waypoints.begin(), r.waypoints.end());
      repl.back() = cs[j];
      std::vector<CompositeConfig> trial{cs[i]};
      trial.insert(trial.end(), repl.begin(), repl.end());
      if (jointLength(trial, 0, trial.size() - 1) >= jointLength(cs, i, j)) continue;
      cs.erase(cs.begin() + i + 1, cs.begin() + j + 1);
      cs.insert(cs.begin() + i + 1, repl.begin(), repl.end());
    }
  }
  // One time law per segment, within every joint's velocity and acceleration
  // limits; all arms share it, so a closed chain stays closed.
  Eigen::VectorXd vmax(sys.totalDof()), amax(sys.totalDof());
  int k = 0;
  for (const auto& arm : sys.arms()) {
    vmax.segment(k, arm.dof()) = arm.velocityLimits();
    amax.segment(k, arm.dof()) = arm.accelerationLimits();
    k += arm.dof();
  }
  for (auto& seg : merged) {
    if (seg.configs.size() < 2) {
      seg.times.assign(seg.configs.size(), 0.0);
      continue;
    }
    Eigen::MatrixXd W(seg.configs.size(), sys.totalDof());
    for (size_t r = 0; r < seg.configs.size(); ++r) W.row(r) = sys.flatten(seg.configs[r].q).transpose();
    // Within the limits as the waypoints are followed (finite differences), not
    // only in TOPP-RA's corner model: see parameterizeTimeForWaypoints.
    const TimedPath tp = parameterizeTimeForWaypoints(W, vmax, amax);
    if (!tp.ok) throw std::runtime_error("time parameterisation failed: " + tp.reason);
    seg.times = tp.times;

  }
  return merged;
}

void IKSwitchPlanner::setup() {
  ob::Planner::setup();
  impl_->space = dynamic_cast<const CompositeStateSpace*>(si_->getStateSpace().get());
  if (!impl_->space) throw InvalidInput("IKSwitchPlanner needs a CompositeStateSpace");
  impl_->system = impl_->space->systemPtr();
  impl_->tracker = std::make_shared<ClosedChainTracker>(impl_->system, tracking_);
  impl_->regrasp = std::make_unique<RegraspPlanner>(impl_->system, impl_->tracker, regrasp_options_);
  impl_->ws = std::make_unique<TrackerWorkspace>(*impl_->system);
}

void IKSwitchPlanner::clear() {
  ob::Planner::clear();
  impl_->reset();
  path_ = {};
  stats_ = {};
  reason_.clear();
}

ob::PlannerStatus IKSwitchPlanner::solve(const ob::PlannerTerminationCondition& ptc) {
  const auto t_start = Clock::now();
  checkValidity();
  if (!impl_->tracker) setup();
  auto& I = *impl_;
  const auto& sys = *I.system;
  path_ = {};
  reason_.clear();
  stats_ = {};
  auto fail = [&](ob::PlannerStatus::StatusType st, const std::string& why) {
    reason_ = why;
    stats_.total_time = stats_.global_time = std::chrono::duration<double>(Clock::now() - t_start).count();
    return ob::PlannerStatus(st);
  };

  // Start and goal.
  const ob::State* st = pdef_->getStartState(0);
  if (!st) return fail(ob::PlannerStatus::INVALID_START, "no start state");
  const CompositeConfig start = I.space->fromState(st);
  {
    const auto r = sys.graspResidual(start);
    if (r.position > 1e-4 || r.rotation > 1e-3) {
      std::ostringstream s;
      s << "invalid start: arm '" << sys.armNames()[r.arm] << "' does not match its grasp (residual " << r.position
        << " m, " << r.rotation << " rad)";
      return fail(ob::PlannerStatus::INVALID_START, s.str());
    }
    if (!sys.isValid(I.ws->collision, start))
      return fail(ob::PlannerStatus::INVALID_START, "invalid start: outside the joint limits or in collision");
  }
  auto goal = std::dynamic_pointer_cast<ObjectPoseGoal>(pdef_->getGoal());
  if (!goal) return fail(ob::PlannerStatus::UNRECOGNIZED_GOAL_TYPE, "the goal must be an ObjectPoseGoal");
  const Pose goal_pose = goal->pose();

  if (!I.trees_ready) {
    I.reset();
    I.rng.seed(seed_);
    Impl::Vertex root;
    root.c = start;
    I.addVertex(root);
    // Goal composite configurations: every collision-free combination of IK
    // solutions not at a limit, closest to the start in joint space first.
    // (Or the goal's designated configurations, each checked like the start.)
    std::string why;
    std::vector<CompositeConfig> combos;
    if (!goal->configurations().empty()) {
      for (const auto& g : goal->configurations()) {
        if (!sys.isValid(I.ws->collision, g))
          return fail(ob::PlannerStatus::INVALID_GOAL,
                      "invalid goal: a goal configuration is outside the joint limits or in collision");
        combos.push_back(g);
      }
    } else {
      combos = sys.ikCombinations(I.ws->collision, goal_pose, start.q, tracking_.limit_margin, &why);
    }
    if (combos.empty()) return fail(ob::PlannerStatus::INVALID_GOAL, "invalid goal: " + why + " at the goal pose");
    const size_t n_goal = goal->configurations().empty() ? static_cast<size_t>(goal_configs_) : combos.size();
    for (size_t k = 0; k < combos.size() && k < n_goal; ++k) {
      Impl::Vertex g;
      g.c = combos[k];
      g.tree = 1;
      I.addVertex(g);
    }
    I.trees_ready = true;
  }
  stats_.goal_configs = static_cast<int>(I.members[1].size());

  const auto& box = I.space->box();
  std::uniform_real_distribution<double> u01(0.0, 1.0);
  const double blacklist_radius = blacklist_radius_ > 0 ? blacklist_radius_ : range_ / 20.0;
  I.regrasp_penalty = regrasp_penalty_ * range_;
  int a = 0;  // the tree being extended (T_f)
  bool solved = false;

  std::vector<PlanSegment> segments;  // the complete plan, once stage 2 succeeds
  double stage2_time = 0;
  auto stop = [&ptc] { return static_cast<bool>(ptc); };

  while (!ptc && !solved) {
    ++stats_.iterations;
    Pose T_rand = Pose::Identity();
    T_rand.linear() = randomRotation(I.rng);
    for (int i = 0; i < 3; ++i) T_rand.translation()[i] = box.lower[i] + u01(I.rng) * (box.upper[i] - box.lower[i]);

    // Extend T_f towards T_rand.
    int v_new = -1;
    for (int v : I.nearest(a, T_rand, nearest_k_, max_regrasps_)) {
      const auto& V = I.vertices[v];
      const double d = se3Distance(V.c.object, T_rand, I.space->rotationWeight());
      Pose T_goal = T_rand;
      if (d > range_) {  // geodesic step of length range_
        const double f = range_ / d;
        T_goal.translation() = V.c.object.translation() + f * (T_rand.translation() - V.c.object.translation());
        T_goal.linear() = V.c.object.linear() * expSO3(f * logSO3(V.c.object.linear().transpose() * T_rand.linear()));
      }
      ++stats_.tracking_calls;
      const bool may_switch = V.regrasps < max_regrasps_;
      TrackResult r = I.tracker->track(*I.ws, V.c, T_goal, may_switch);
      Impl::Vertex w;
      w.parent = v;
      w.tree = a;
      w.regrasps = V.regrasps;
      if (r.status == TrackStatus::Reached) {
        w.c = r.waypoints.back();
      } else if (r.status == TrackStatus::NeedRegrasp && !I.blacklisted(r.regrasp->before.object, blacklist_radius)) {
        w.c = r.regrasp->after;
        w.regrasps = V.regrasps + 1;
      } else if (keep_partial_ && !r.waypoints.empty() &&
                 4 * se3Distance(V.c.object, r.waypoints.back().object, I.space->rotationWeight()) >=
                     std::min(d, range_)) {
        w.c = r.waypoints.back();
        r.regrasp.reset();
      } else {
        continue;
      }
      if (!r.waypoints.empty()) w.edge.push_back(transferMove(V.c, r.waypoints, r.times));
      if (r.status == TrackStatus::NeedRegrasp && r.regrasp)
        w.edge.push_back(switchMove(r.regrasp->before, r.regrasp->after, r.regrasp->arms));
      v_new = I.addVertex(std::move(w));
      break;
    }
    if (v_new < 0) {
      a = 1 - a;
      continue;
    }

    // Connect T_b to the new vertex.
    const int b = 1 - a;
    for (int u : I.nearest(b, I.vertices[v_new].c.object, nearest_k_, max_regrasps_ - I.vertices[v_new].regrasps)) {
      const auto& Vn = I.vertices[v_new];
      const auto& U = I.vertices[u];
      ++stats_.tracking_calls;
      TrackResult r = I.tracker->track(*I.ws, U.c, Vn.c.object, false);
      if (r.status != TrackStatus::Reached) continue;
      const CompositeConfig e = r.waypoints.back();
      // The arms that stay on their branch snap onto the vertex (they differ by
      // tracking noise only); the others switch at the junction.
      const std::vector<int> switching = differingArms(e, Vn.c, 1e-3);
      if (!switching.empty() &&
          (Vn.regrasps + U.regrasps >= max_regrasps_ || I.blacklisted(Vn.c.object, blacklist_radius)))
        continue;
      CompositeConfig joint = Vn.c;
      for (int i : switching) joint.q[i] = e.q[i];
      r.waypoints.back() = joint;
      std::vector<Move> to_vn{transferMove(U.c, r.waypoints, r.times)};  // from U's configuration to Vn's
      if (!switching.empty()) to_vn.push_back(switchMove(joint, Vn.c, switching));
      const std::vector<Move> to_u = reversedMoves(to_vn);

      // The global path, start to goal.
      const int vs = a == 0 ? v_new : u, vg = a == 0 ? u : v_new;
      std::vector<Move> moves = I.chain(vs);
      const auto& bridge = a == 0 ? to_u : to_vn;
      moves.insert(moves.end(), bridge.begin(), bridge.end());
      for (auto& m : reversedMoves(I.chain(vg))) moves.push_back(m);

      if (!plan_regrasps_) {
        path_ = assemble(moves, start);
        solved = true;
        break;
      }
      // Stage 2: plan every IK switch of the global path, start to goal.
      const auto t2 = Clock::now();
      segments.clear();
      int failed_owner = -2;
      for (const auto& m : moves) {
        if (!m.is_switch) {
          PlanSegment seg;
          seg.kind = PlanSegment::Kind::Transfer;
          seg.configs = m.configs;
          seg.times = m.times;
          segments.push_back(std::move(seg));
          continue;
        }
        RegraspRequest req{m.arms, m.configs[0], m.configs[1]};
        ++stats_.switch_plans;
        if (auto cached = I.solvedSwitch(req.before, req.after)) {
          ++stats_.switch_cache_hits;
          segments.insert(segments.end(), cached->begin(), cached->end());
          continue;
        }
        std::string why;
        RegraspStats rs;
        auto segs = I.regrasp->plan(*I.ws, req, I.rng, stop, rs, why);
        stats_.placements_tried += rs.placements_tried;
        stats_.equilibrium_failures += rs.equilibrium_failures;
        stats_.path_failures += rs.path_failures;
        stats_.transit_failures += rs.transit_failures;
        if (!segs) {
          failed_owner = m.owner;
          I.blacklist.push_back(req.before.object);
          reason_ = why;
          break;
        }
        segments.insert(segments.end(), segs->begin(), segs->end());
        I.solved_switches.push_back({req.before, req.after, std::move(*segs)});
      }
      stage2_time += std::chrono::duration<double>(Clock::now() - t2).count();
      if (failed_owner == -2) {
        path_ = assemble(moves, start);
        solved = true;
        break;
      }
      ++stats_.stage2_failures;
      if (ptc) break;
      // Reorganise: the failed vertex's subtree joins the other tree through this connection.
      if (failed_owner >= 0) {
        const int ft = I.vertices[failed_owner].tree;
        const int x = ft == I.vertices[v_new].tree ? v_new : u, y = x == v_new ? u : v_new;
        I.reorganize(failed_owner, x, y, x == v_new ? to_vn : to_u);
      }
      break;  // back to stage 1
    }
    a = 1 - a;  // swap the trees
  }

  stats_.start_tree = I.members[0].size();
  stats_.goal_tree = I.members[1].size();
  stats_.total_time = std::chrono::duration<double>(Clock::now() - t_start).count();
  stats_.regrasp_time = stage2_time;
  stats_.global_time = stats_.total_time - stage2_time;
  if (!solved) {
    std::ostringstream s;
    s << "timeout: no path found in " << stats_.iterations << " iterations (trees of " << stats_.start_tree << " and "
      << stats_.goal_tree << " vertices, regrasp limit " << max_regrasps_ << ", " << stats_.stage2_failures
      << " failed IK-switch plans";
    if (stats_.stage2_failures) s << "; last: " << reason_;
    s << ")";
    reason_ = s.str();
    return ob::PlannerStatus::TIMEOUT;
  }
  reason_.clear();
  stats_.regrasps = static_cast<int>(path_.regrasps.size());
  plan_ = {};
  if (plan_regrasps_) {
    const auto tp = Clock::now();
    plan_.segments = finishPlan(std::move(segments), stop);
    stats_.postprocess_time = std::chrono::duration<double>(Clock::now() - tp).count();
    stats_.total_time += stats_.postprocess_time;
  }

  auto gp = std::make_shared<ompl::geometric::PathGeometric>(si_);
  ob::State* tmp = si_->allocState();
  for (size_t k = 0; k < path_.transfers.size(); ++k) {
    for (const auto& c : path_.transfers[k]) {
      I.space->toState(c, tmp);
      gp->append(tmp);
    }
  }
  si_->freeState(tmp);
  pdef_->addSolutionPath(gp, false, 0.0, getName());
  return ob::PlannerStatus::EXACT_SOLUTION;
}

void IKSwitchPlanner::getPlannerData(ob::PlannerData& data) const {
  ob::Planner::getPlannerData(data);
  const auto& I = *impl_;
  if (!I.space) return;
  // Tags: 1 start tree, 2 goal tree; +10 for a vertex reached through an IK switch.
  for (size_t k = 0; k < I.vertices.size(); ++k) {
    const auto& v = I.vertices[k];
    ob::PlannerDataVertex pv(I.stateOf(k), (v.tree + 1) + (countSwitches(v.edge) ? 10 : 0));
    if (v.parent < 0) {
      if (v.tree == 0) data.addStartVertex(pv);
      else data.addGoalVertex(pv);
    } else {
      data.addVertex(pv);
    }
  }
  for (size_t k = 0; k < I.vertices.size(); ++k) {
    const auto& v = I.vertices[k];
    if (v.parent < 0) continue;
    ob::PlannerDataVertex pv(I.stateOf(v.parent)), cv(I.stateOf(k));
    if (v.tree == 0) data.addEdge(pv, cv);
    else data.addEdge(cv, pv);  // the goal tree's edges point towards the goal
  }
}

}  // namespace ikswitch
