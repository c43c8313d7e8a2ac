#include "ikswitch/baseline/closed_chain_constraint.hpp"

#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>
#include <ompl/util/Console.h>

#include <chrono>
#include <cmath>
#include <limits>
#include <sstream>

#include "ikswitch/core/error.hpp"
#include "core/ompl_log.hpp"
#include "core/seeded_ompl.hpp"

namespace ikswitch {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

Eigen::Matrix3d skew(const Eigen::Vector3d& v) {
  Eigen::Matrix3d K;
  K << 0, -v.z(), v.y(), v.z(), 0, -v.x(), -v.y(), v.x(), 0;
  return K;
}

/// Inverse of the left Jacobian of SO(3) at phi: d log(exp(e) exp(phi)) / de at e = 0.
Eigen::Matrix3d leftJacobianInverse(const Eigen::Vector3d& phi) {
  const double th2 = phi.squaredNorm();
  double c;  // 1/th^2 - (1 + cos th) / (2 th sin th)
  if (th2 < 1e-8) {
    c = 1.0 / 12.0 + th2 / 720.0;
  } else {
    const double th = std::sqrt(th2);
    const double s = std::sin(th);
    // Near pi the coefficient is unbounded: the log itself is not differentiable there.
    c = std::abs(s) < 1e-9 ? 1.0 / th2 : 1.0 / th2 - (1.0 + std::cos(th)) / (2.0 * th * s);
  }
  const Eigen::Matrix3d K = skew(phi);
  return Eigen::Matrix3d::Identity() - 0.5 * K + c * K * K;
}

const ClosedChainSystem& checkedSystem(const std::shared_ptr<const ClosedChainSystem>& s) {
  if (!s) throw InvalidInput("closed-chain constraint: the system is null");
  if (s->numArms() < 2)
    throw InvalidInput("closed-chain constraint: needs at least two arms (a single arm closes no chain)");
  if (s->totalDof() <= 6 * (s->numArms() - 1))
    throw InvalidInput("closed-chain constraint: " + std::to_string(s->totalDof()) + " joints cannot satisfy " +
                       std::to_string(6 * (s->numArms() - 1)) + " grasp equations with a motion left");
  return *s;
}

std::string num(double v) {
  std::ostringstream os;
  os.precision(3);
  os << v;
  return os.str();
}

}  // namespace

// ----------------------------------------------------------------------------
// ClosedChainConstraint

ClosedChainConstraint::ClosedChainConstraint(std::shared_ptr<const ClosedChainSystem> system, double tolerance,
                                             unsigned int max_iterations)
    : ompl::base::Constraint(checkedSystem(system).totalDof(), 6 * (checkedSystem(system).numArms() - 1), tolerance),
      system_(std::move(system)) {
  if (!(tolerance > 0) || !std::isfinite(tolerance))
    throw InvalidInput("closed-chain constraint: the tolerance must be positive");
  if (max_iterations == 0) throw InvalidInput("closed-chain constraint: needs at least one projection iteration");
  setMaxIterations(max_iterations);
  const Pose g0_inv = system_->grasp(0).inverse();
  relation_.resize(system_->numArms(), Pose::Identity());
  offset_.resize(system_->numArms(), 0);
  int k = 0;
  for (int i = 0; i < system_->numArms(); ++i) {
    relation_[i] = g0_inv * system_->grasp(i);
    offset_[i] = k;
    k += system_->arm(i).dof();
  }
}

void ClosedChainConstraint::function(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::VectorXd> out) const {
  evaluate(x, out, nullptr);
}

void ClosedChainConstraint::jacobian(const Eigen::Ref<const Eigen::VectorXd>& x,
                                     Eigen::Ref<Eigen::MatrixXd> out) const {
  Eigen::VectorXd f(getCoDimension());
  Eigen::MatrixXd J(getCoDimension(), getAmbientDimension());
  evaluate(x, f, &J);
  out = J;
}

// e_i = (p_i - p*_i, log(E)), E = R_i R*_i^T, T*_i = T_0 M_i (M_i = G_0^{-1} G_i).
// With r = p*_i - p_0 and omega_j = Jw_j dq_j:
//   d(p_i - p*_i) = Jv_i dq_i - (Jv_0 dq_0 + omega_0 x r) = Jv_i dq_i + (-Jv_0 + [r]x Jw_0) dq_0
//   E has the world-frame rate dE E^T = [omega_i - E omega_0]x, so
//   d log(E) = Jl^{-1}(log E) (Jw_i dq_i - E Jw_0 dq_0)   (Jl^{-1} = I and E = I on the manifold).
void ClosedChainConstraint::evaluate(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> f,
                                     Eigen::MatrixXd* jac) const {
  const Arm& arm0 = system_->arm(0);
  const Eigen::VectorXd q0 = x.segment(0, arm0.dof());
  const Pose T0 = arm0.fk(q0);
  Eigen::Matrix<double, 6, Eigen::Dynamic> J0;
  if (jac) {
    jac->setZero(getCoDimension(), getAmbientDimension());
    J0 = arm0.jacobian(q0);
  }
  for (int i = 1; i < system_->numArms(); ++i) {
    const Arm& arm = system_->arm(i);
    const Eigen::VectorXd qi = x.segment(offset_[i], arm.dof());
    const Pose Ti = arm.fk(qi);
    const Pose target = T0 * relation_[i];
    const Eigen::Matrix3d E = Ti.linear() * target.linear().transpose();
    const Eigen::Vector3d phi = logSO3(E);
    const int row = 6 * (i - 1);
    f.segment<3>(row) = Ti.translation() - target.translation();
    f.segment<3>(row + 3) = phi;
    if (!jac) continue;
    const Eigen::Matrix<double, 6, Eigen::Dynamic> Ji = arm.jacobian(qi);
    const Eigen::Vector3d r = target.translation() - T0.translation();
    const Eigen::Matrix3d Jinv = leftJacobianInverse(phi);
    jac->block(row, 0, 3, arm0.dof()) = -J0.topRows<3>() + skew(r) * J0.bottomRows<3>();
    jac->block(row, offset_[i], 3, arm.dof()) = Ji.topRows<3>();
    jac->block(row + 3, 0, 3, arm0.dof()) = -Jinv * E * J0.bottomRows<3>();
    jac->block(row + 3, offset_[i], 3, arm.dof()) = Jinv * Ji.bottomRows<3>();
  }
}

bool ClosedChainConstraint::project(Eigen::Ref<Eigen::VectorXd> x) const {
  const int m = static_cast<int>(getCoDimension());
  Eigen::VectorXd f(m);
  Eigen::MatrixXd J(m, static_cast<int>(getAmbientDimension()));
  const double tol2 = tolerance_ * tolerance_;
  evaluate(x, f, &J);
  for (unsigned int it = 0; f.squaredNorm() >= tol2 && it < maxIterations_; ++it) {
    // Minimum-norm solution of J dx = f: dx = J^T (J J^T)^{-1} f, as J^+ f.
    const Eigen::LDLT<Eigen::MatrixXd> ldlt(J * J.transpose());
    if (ldlt.info() == Eigen::Success && ldlt.isPositive() && ldlt.rcond() > 1e-10)
      x -= J.transpose() * ldlt.solve(f);
    else
      x -= J.jacobiSvd(Eigen::ComputeThinU | Eigen::ComputeThinV).solve(f);
    if (!x.allFinite()) return false;
    evaluate(x, f, &J);
  }
  return f.squaredNorm() < tol2;
}

Pose ClosedChainConstraint::objectPose(const Eigen::VectorXd& flat) const {
  checkJointVector(flat, system_->totalDof(), "closed-chain constraint, joint vector");
  return system_->arm(0).fk(flat.head(system_->arm(0).dof())) * system_->grasp(0).inverse();
}

CompositeConfig ClosedChainConstraint::toConfig(const Eigen::VectorXd& flat) const {
  CompositeConfig c;
  c.object = objectPose(flat);
  c.q = system_->split(flat);
  return c;
}

// ----------------------------------------------------------------------------
// planProjected

namespace {

/// The closed-chain constraint whose projection fails once the search must stop.
/// OMPL's manifold walk (ProjectedStateSpace::discreteGeodesic, behind every
/// interpolate() of an RRTConnect extension) polls nothing and walks all the
/// way to the sample: one walk can take a hundred milliseconds and more. A
/// failed projection ends the walk.
class StoppableConstraint : public ClosedChainConstraint {
 public:
  using ClosedChainConstraint::ClosedChainConstraint;
  using ClosedChainConstraint::project;
  bool project(Eigen::Ref<Eigen::VectorXd> x) const override {
    if (stop_ && (*stop_)()) return false;
    return ClosedChainConstraint::project(x);
  }
  /// The search's termination condition (nullptr: none, the plain constraint).
  void setTermination(const ob::PlannerTerminationCondition* stop) { stop_ = stop; }

 private:
  const ob::PlannerTerminationCondition* stop_ = nullptr;
};

/// Constraint satisfied, joint limits, no collision (all arms holding the implied
/// object). Owns one collision workspace: not for concurrent use.
class ClosedChainValidityChecker : public ob::StateValidityChecker {
 public:
  ClosedChainValidityChecker(ob::SpaceInformation* si, std::shared_ptr<const ClosedChainConstraint> constraint)
      : ob::StateValidityChecker(si), constraint_(std::move(constraint)), ws_(constraint_->system().world()) {}

  bool isValid(const ob::State* s) const override {
    // Once the search must stop, no state is valid: OMPL 1.5's RRTConnect polls
    // its termination condition once per iteration only, and its connection loop
    // (one growTree after another while they advance, each a manifold walk) can
    // run for hundreds of milliseconds past a timeout or Ctrl-C otherwise.
    if (stop_ && (*stop_)()) return false;
    const Eigen::VectorXd x = *s->as<ob::ConstrainedStateSpace::StateType>();
    return valid(x);
  }
  /// The search's termination condition (nullptr: none). valid() ignores it.
  void setTermination(const ob::PlannerTerminationCondition* stop) { stop_ = stop; }

  bool valid(const Eigen::VectorXd& x) const {
    if (!constraint_->isSatisfied(x)) return false;
    const ClosedChainSystem& sys = constraint_->system();
    const auto q = sys.split(x);
    for (int i = 0; i < sys.numArms(); ++i)
      if (!sys.arm(i).withinLimits(q[i])) return false;
    const Pose object = constraint_->objectPose(x);
    return !sys.world().inCollision(ws_, q, &object);
  }

 private:
  std::shared_ptr<const ClosedChainConstraint> constraint_;
  mutable CollisionWorkspace ws_;
  const ob::PlannerTerminationCondition* stop_ = nullptr;
};

/// OMPL 1.5's ConstrainedMotionValidator checks the states of the manifold
/// traversal but not the end state itself (the traversal stops within delta of
/// it), and RRTConnect relies on checkMotion() for the end state of start-tree
/// extensions. This one checks the end state too.
class EndStateMotionValidator : public ob::ConstrainedMotionValidator {
 public:
  explicit EndStateMotionValidator(ob::SpaceInformation* si) : ob::ConstrainedMotionValidator(si) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    return si_->isValid(s2) && ob::ConstrainedMotionValidator::checkMotion(s1, s2);
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    if (!ob::ConstrainedMotionValidator::checkMotion(s1, s2, last_valid)) return false;
    if (si_->isValid(s2)) return true;
    // The traversal reached s2 but s2 itself is invalid: fall back to s1 (valid by assumption).
    if (last_valid.first != nullptr) si_->copyState(last_valid.first, s1);
    last_valid.second = 0;
    return false;
  }
};

/// ProjectedStateSpace whose interpolate(from, to, t) walks the manifold from `from`
/// towards `to` only for t |to - from| (ambient distance) and returns the farthest
/// state reached, instead of OMPL's walk all the way to `to` (which returns `from`
/// unless the walk reaches `to`). RRTConnect's extension by `range` then costs
/// range / delta projections and advances even towards a sample it cannot reach,
/// as the constrained extension of CBiRRT (Berenson et al., ICRA 2009).
class PartialProjectedStateSpace : public ob::ProjectedStateSpace {
 public:
  using ob::ProjectedStateSpace::ProjectedStateSpace;
  void interpolate(const ob::State* from, const ob::State* to, double t, ob::State* state) const override {
    copyState(state, from);
    if (!constraint_->isSatisfied(from)) return;
    const double total = distance(from, to);
    const double goal = std::min(1.0, std::max(0.0, t)) * total;
    if (goal <= 0) return;
    ob::State* scratch = allocState();
    double walked = 0, dist = total;
    while (goal - walked > 1e-3 * delta_ && dist > 0) {
      const double step = std::min(delta_, goal - walked);
      WrapperStateSpace::interpolate(state, to, std::min(1.0, step / dist), scratch);
      if (!constraint_->project(scratch)) break;
      const double moved = distance(state, scratch);
      const double next = distance(scratch, to);
      // The same stopping rules as OMPL's walk: a projection that jumps, or no progress.
      if (moved > lambda_ * delta_ || next >= dist) break;
      walked += moved;
      dist = next;
      copyState(state, scratch);
    }
    freeState(scratch);
  }
};

void checkOptions(const ProjectedPlanOptions& o) {
  if (!(o.timeout > 0)) throw InvalidInput("projected planning: the timeout must be positive");
  if (!(o.range >= 0) || !std::isfinite(o.range))
    throw InvalidInput("projected planning: the range must be >= 0 (0: OMPL's default)");
  // OMPL also takes delta as the validity-checking resolution, a fraction of the
  // space's extent that must lie in (0, 1): delta >= 1 made it throw.
  if (!(o.delta > 0) || !(o.delta < 1))
    throw InvalidInput("projected planning: delta must be positive and below 1, got " + std::to_string(o.delta));
  if (!(o.lambda > 1) || !std::isfinite(o.lambda)) throw InvalidInput("projected planning: lambda must be > 1");
  if (!(o.validity_resolution > 0) || !std::isfinite(o.validity_resolution))
    throw InvalidInput("projected planning: the validity resolution must be positive");
  if (!(o.input_tolerance > 0) || !std::isfinite(o.input_tolerance))
    throw InvalidInput("projected planning: the input tolerance must be positive");
  if (!(o.constraint_tolerance > 0) || !std::isfinite(o.constraint_tolerance))
    throw InvalidInput("projected planning: the constraint tolerance must be positive");
  if (o.max_projection_iterations == 0)
    throw InvalidInput("projected planning: needs at least one projection iteration");
}

/// Checks a start or goal, projects it onto the manifold and checks it again.
Eigen::VectorXd prepareEndpoint(const ClosedChainConstraint& constraint, const CompositeConfig& c,
                                const std::string& what, double input_tolerance, CollisionWorkspace& ws) {
  const ClosedChainSystem& sys = constraint.system();
  sys.checkConfig(c, what);
  const auto r = sys.graspResidual(c);
  if (r.position > input_tolerance || r.rotation > input_tolerance)
    throw InvalidInput(what + ": the arms do not hold the object with the system's grasps (grasp residual " +
                       num(r.position) + " m, " + num(r.rotation) + " rad, worst arm '" + sys.armNames()[r.arm] +
                       "'; accepted up to " + num(input_tolerance) + ")");
  Eigen::VectorXd x = sys.flatten(c.q);
  if (!constraint.project(x))
    throw InvalidInput(what + ": could not be projected onto the closed-chain constraint (residual " +
                       num(constraint.distance(x)) + " after " + std::to_string(constraint.getMaxIterations()) +
                       " Newton iterations)");
  const auto q = sys.split(x);
  for (int i = 0; i < sys.numArms(); ++i)
    if (!sys.arm(i).withinLimits(q[i]))
      throw InvalidInput(what + ": arm '" + sys.armNames()[i] + "' is outside its joint limits");
  const Pose object = constraint.objectPose(x);
  std::vector<CollisionPairInfo> contacts;
  if (sys.world().inCollision(ws, q, &object, {}, &contacts)) {
    std::string pair = contacts.empty() ? std::string("?") : contacts.front().a + " - " + contacts.front().b;
    throw InvalidInput(what + " is in collision (" + pair + (contacts.size() > 1 ? ", ..." : "") + ")");
  }
  return x;
}

std::string statusString(const ob::PlannerStatus& s, bool stopped) {
  // Once stopped, the validity checker rejects every state: a stop before the
  // start was checked shows up as INVALID_START, yet the start is fine.
  if (stopped && s != ob::PlannerStatus::EXACT_SOLUTION) return "stopped";
  switch (static_cast<ob::PlannerStatus::StatusType>(s)) {
    case ob::PlannerStatus::EXACT_SOLUTION:
      return "solved";
    case ob::PlannerStatus::APPROXIMATE_SOLUTION:
      return "approximate solution only";
    case ob::PlannerStatus::TIMEOUT:
      return stopped ? "stopped" : "timeout";
    case ob::PlannerStatus::INVALID_START:
      return "invalid start: " + s.asString();
    case ob::PlannerStatus::INVALID_GOAL:
      return "invalid goal: " + s.asString();
    default:
      return "failed: " + s.asString();
  }
}

}  // namespace

ProjectedPlanResult planProjected(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                  const CompositeConfig& goal, const ProjectedPlanOptions& options,
                                  const std::function<bool()>& should_stop) {
  return planProjected(std::move(system), start, std::vector<CompositeConfig>{goal}, options, should_stop);
}

// long: one OMPL set-up and solve, kept whole until the constrained-planning peer (planConstrained) replaces it.
ProjectedPlanResult planProjected(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                  const std::vector<CompositeConfig>& goals, const ProjectedPlanOptions& options,
                                  const std::function<bool()>& should_stop) {
  if (!system) throw InvalidInput("projected planning: the system is null");
  if (goals.empty()) throw InvalidInput("projected planning: no goal configuration");
  checkOptions(options);
  QuietOmplLogs quiet;

  auto constraint = std::make_shared<StoppableConstraint>(system, options.constraint_tolerance,
                                                            options.max_projection_iterations);
  CollisionWorkspace ws(system->world());
  const Eigen::VectorXd xs = prepareEndpoint(*constraint, start, "projected planning start", options.input_tolerance, ws);
  std::vector<Eigen::VectorXd> xgs;
  xgs.reserve(goals.size());
  for (std::size_t i = 0; i < goals.size(); ++i)
    xgs.push_back(prepareEndpoint(*constraint, goals[i],
                                  goals.size() == 1 ? std::string("projected planning goal")
                                                    : "projected planning goal " + std::to_string(i),
                                  options.input_tolerance, ws));

  // Ambient space: all joints, bounded by the joint limits.
  const int n = system->totalDof();
  auto ambient = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  int k = 0;
  for (const auto& arm : system->arms())
    for (int i = 0; i < arm.dof(); ++i, ++k) {
      bounds.low[k] = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -M_PI;
      bounds.high[k] = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : M_PI;
    }
  ambient->setBounds(bounds);
  const auto seed = ompl32(options.seed);
  ambient->setStateSamplerAllocator(
      [seed](const ob::StateSpace* s) { return std::make_shared<SeededRealVectorSampler>(s, seed); });

  auto space = options.partial_extension ? std::make_shared<PartialProjectedStateSpace>(ambient, constraint)
                                          : std::make_shared<ob::ProjectedStateSpace>(ambient, constraint);
  auto si = std::make_shared<ob::ConstrainedSpaceInformation>(space);
  space->setDelta(options.delta);
  space->setLambda(options.lambda);
  auto checker = std::make_shared<ClosedChainValidityChecker>(si.get(), constraint);
  si->setStateValidityChecker(checker);
  si->setMotionValidator(std::make_shared<EndStateMotionValidator>(si.get()));
  si->setup();

  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> s(space);
  s->as<ob::ConstrainedStateSpace::StateType>()->copy(xs);
  pdef->addStartState(s);
  auto goal_states = std::make_shared<ob::GoalStates>(si);
  for (const Eigen::VectorXd& xg : xgs) {
    ob::ScopedState<> g(space);
    g->as<ob::ConstrainedStateSpace::StateType>()->copy(xg);
    goal_states->addState(g);
  }
  pdef->setGoal(goal_states);

  auto planner = std::make_shared<SeededRRTConnect>(si, seed ^ 0x5bd1e995u);
  if (options.range > 0) planner->setRange(options.range);
  planner->setProblemDefinition(pdef);
  planner->setup();

  // should_stop() is polled on this thread, at most every 5 ms; once true it stays true.
  bool stopped = false;
  auto last_poll = std::chrono::steady_clock::now() - std::chrono::hours(1);
  ob::PlannerTerminationCondition user([&]() {
    if (stopped) return true;
    if (!should_stop) return false;
    const auto now = std::chrono::steady_clock::now();
    if (now - last_poll < std::chrono::milliseconds(5)) return false;
    last_poll = now;
    stopped = should_stop();
    return stopped;
  });
  const auto ptc = ob::plannerOrTerminationCondition(
      std::isfinite(options.timeout) ? ob::timedPlannerTerminationCondition(options.timeout)
                                     : ob::PlannerTerminationCondition([] { return false; }),
      user);

  ProjectedPlanResult res;
  const auto t0 = std::chrono::steady_clock::now();
  checker->setTermination(&ptc);
  constraint->setTermination(&ptc);
  const ob::PlannerStatus status = planner->solve(ptc);
  checker->setTermination(nullptr);
  constraint->setTermination(nullptr);
  res.time = std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count();
  res.status = statusString(status, stopped);
  {
    ob::PlannerData data(si);
    planner->getPlannerData(data);
    res.iterations_or_states = data.numVertices();
  }
  if (status != ob::PlannerStatus::EXACT_SOLUTION) return res;

  og::PathGeometric path(*pdef->getSolutionPath()->as<og::PathGeometric>());
  res.raw_states = path.getStateCount();
  path.interpolate();

  std::vector<Eigen::VectorXd> states;
  states.reserve(path.getStateCount());
  for (const ob::State* st : path.getStates()) {
    Eigen::VectorXd x = *st->as<ob::ConstrainedStateSpace::StateType>();
    // interpolate() repeats the first state of every edge (OMPL's geodesics start with it).
    if (!states.empty() && (x - states.back()).cwiseAbs().maxCoeff() < 1e-12) continue;
    states.push_back(std::move(x));
  }

  // Densify: projected linear steps of at most validity_resolution (max over joints),
  // each checked. Projection moves a point slightly, so a gap still above the
  // resolution is split again.
  const double h = options.validity_resolution;
  std::vector<Eigen::VectorXd> dense;
  std::function<void(const Eigen::VectorXd&, const Eigen::VectorXd&, int)> fill =
      [&](const Eigen::VectorXd& a, const Eigen::VectorXd& b, int depth) {
        const double d = (b - a).cwiseAbs().maxCoeff();
        if (d <= h) return;
        if (depth > 4) {
          ++res.rejected_interpolated;  // cannot close the gap: leave it
          return;
        }
        const int m = static_cast<int>(std::ceil(d / (0.9 * h)));
        Eigen::VectorXd prev = a;
        for (int l = 1; l <= m; ++l) {
          Eigen::VectorXd y = b;
          if (l < m) {
            const Eigen::VectorXd lerp = a + (b - a) * (static_cast<double>(l) / m);
            y = lerp;
            if (!constraint->project(y) || (y - lerp).cwiseAbs().maxCoeff() > h || !checker->valid(y)) {
              ++res.rejected_interpolated;
              continue;
            }
          }
          fill(prev, y, depth + 1);
          if (l < m) dense.push_back(y);
          prev = y;
        }
      };
  for (std::size_t j = 0; j < states.size(); ++j) {
    if (!checker->valid(states[j])) {
      ++res.rejected_interpolated;
      continue;
    }
    if (!dense.empty()) {
      const Eigen::VectorXd last = dense.back();  // fill() appends to `dense`
      fill(last, states[j], 0);
    }
    dense.push_back(states[j]);
  }

  res.path.reserve(dense.size());
  for (const auto& x : dense) res.path.push_back(constraint->toConfig(x));
  res.success = !res.path.empty();
  if (res.rejected_interpolated > 0)
    res.status += " (" + std::to_string(res.rejected_interpolated) + " interpolated states failed the final check)";
  return res;
}

}  // namespace ikswitch
