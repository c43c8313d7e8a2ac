#include "ikswitch/baseline/constrained_planner.hpp"

#include <ompl/base/ConstrainedSpaceInformation.h>
#include <ompl/base/PlannerData.h>
#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/ProjectionEvaluator.h>
#include <ompl/base/ScopedState.h>
#include <ompl/base/goals/GoalStates.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/base/spaces/constraint/AtlasChart.h>
#include <ompl/base/spaces/constraint/AtlasStateSpace.h>
#include <ompl/base/spaces/constraint/ProjectedStateSpace.h>
#include <ompl/base/spaces/constraint/TangentBundleStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/kpiece/KPIECE1.h>
#include <ompl/geometric/planners/prm/LazyPRM.h>
#include <ompl/geometric/planners/prm/PRM.h>
#include <ompl/geometric/planners/rrt/BiTRRT.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <algorithm>
#include <atomic>
#include <cctype>
#include <chrono>
#include <cmath>
#include <limits>
#include <mutex>
#include <sstream>
#include <thread>
#include <type_traits>

#include "core/ompl_log.hpp"
#include "core/seeded_ompl.hpp"
#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace ob = ompl::base;
namespace og = ompl::geometric;

// ----------------------------------------------------------------------------
// Names

std::string constrainedSpaceName(ConstrainedSpace s) {
  switch (s) {
    case ConstrainedSpace::Projected:
      return "projected";
    case ConstrainedSpace::Atlas:
      return "atlas";
    case ConstrainedSpace::TangentBundle:
      return "tangent-bundle";
  }
  return "?";
}

std::string constrainedPlannerName(ConstrainedPlanner p) {
  switch (p) {
    case ConstrainedPlanner::RRTConnect:
      return "RRTConnect";
    case ConstrainedPlanner::KPIECE1:
      return "KPIECE1";
    case ConstrainedPlanner::BiTRRT:
      return "BiTRRT";
    case ConstrainedPlanner::PRM:
      return "PRM";
    case ConstrainedPlanner::LazyPRM:
      return "LazyPRM";
  }
  return "?";
}

namespace {
std::string lower(std::string s) {
  std::transform(s.begin(), s.end(), s.begin(), [](unsigned char c) { return static_cast<char>(std::tolower(c)); });
  return s;
}
}  // namespace

ConstrainedSpace parseConstrainedSpace(const std::string& name) {
  const std::string n = lower(name);
  if (n == "projected" || n == "pj") return ConstrainedSpace::Projected;
  if (n == "atlas" || n == "at") return ConstrainedSpace::Atlas;
  if (n == "tangent-bundle" || n == "tangent_bundle" || n == "tb") return ConstrainedSpace::TangentBundle;
  throw InvalidInput("unknown constrained state space '" + name +
                     "'; choose projected (PJ), atlas (AT) or tangent-bundle (TB)");
}

ConstrainedPlanner parseConstrainedPlanner(const std::string& name) {
  for (auto p : {ConstrainedPlanner::RRTConnect, ConstrainedPlanner::KPIECE1, ConstrainedPlanner::BiTRRT,
                 ConstrainedPlanner::PRM, ConstrainedPlanner::LazyPRM})
    if (lower(constrainedPlannerName(p)) == lower(name)) return p;
  throw InvalidInput("unknown constrained planner '" + name + "'; choose RRTConnect, KPIECE1, BiTRRT, PRM or LazyPRM");
}

namespace {

std::string num(double v, int precision = 3) {
  std::ostringstream os;
  os.precision(precision);
  os << v;
  return os.str();
}

std::string percent(std::size_t part, std::size_t whole) {
  if (whole == 0) return "0%";
  const double p = 100.0 * static_cast<double>(part) / static_cast<double>(whole);
  return (p > 0 && p < 1 ? num(p, 1) : num(std::round(p), 3)) + "%";
}

/// The search's counters, shared by the space, the constraint, the checkers and
/// (PRM) a second planner thread.
struct Counters {
  std::atomic<std::size_t> extensions{0}, extensions_stuck{0}, extensions_short{0};
  std::atomic<std::size_t> projections{0}, projection_failures{0};
  std::atomic<std::size_t> validity_checks{0}, off_manifold{0}, joint_limits{0}, collision{0};
  std::atomic<std::size_t> motion_checks{0}, motion_failures{0};
};

/// The closed-chain constraint, counting its projections, whose evaluations fail
/// once the search must stop: OMPL's manifold walks (behind every interpolation)
/// poll nothing, and one walk can take a hundred milliseconds and more. A failed
/// projection (projected space) or a non-finite F (atlas charts) ends the walk.
class SearchConstraint : public ClosedChainConstraint {
 public:
  SearchConstraint(std::shared_ptr<const ClosedChainSystem> system, double tolerance, unsigned int iterations,
                   Counters* counters)
      : ClosedChainConstraint(std::move(system), tolerance, iterations), counters_(counters) {}
  using ClosedChainConstraint::function;
  using ClosedChainConstraint::project;
  bool project(Eigen::Ref<Eigen::VectorXd> x) const override {
    if (stopped()) return false;
    ++counters_->projections;
    const bool ok = ClosedChainConstraint::project(x);
    if (!ok) ++counters_->projection_failures;
    return ok;
  }
  void function(const Eigen::Ref<const Eigen::VectorXd>& x, Eigen::Ref<Eigen::VectorXd> out) const override {
    if (stopped()) {
      out.setConstant(std::numeric_limits<double>::quiet_NaN());
      return;
    }
    ClosedChainConstraint::function(x, out);
  }
  /// The search's termination condition (nullptr: none, the plain constraint).
  void setTermination(const ob::PlannerTerminationCondition* stop) { stop_ = stop; }

 private:
  bool stopped() const { return stop_ != nullptr && (*stop_)(); }
  Counters* counters_;
  const ob::PlannerTerminationCondition* stop_ = nullptr;
};

/// Joint limits, no collision (every arm holding the implied object) and, unless
/// `require_constraint` is false, the constraint satisfied. The tangent bundle checks
/// states on its charts (up to epsilon off the manifold) and projects them later, so
/// it must not require the constraint; its returned path is checked in full. Safe
/// for concurrent use (PRM checks goal states from its solution thread).
class ClosedChainValidityChecker : public ob::StateValidityChecker {
 public:
  ClosedChainValidityChecker(ob::SpaceInformation* si, std::shared_ptr<const ClosedChainConstraint> constraint,
                             bool require_constraint, Counters* counters)
      : ob::StateValidityChecker(si),
        constraint_(std::move(constraint)),
        ws_(constraint_->system().world()),
        require_constraint_(require_constraint),
        counters_(counters) {}

  bool isValid(const ob::State* s) const override {
    // Once the search must stop, no state is valid: OMPL 1.5's RRTConnect polls its
    // termination condition once per iteration only, and its connection loop (one
    // growTree after another while they advance, each a manifold walk) can run for
    // hundreds of milliseconds past a timeout or Ctrl-C otherwise.
    if (stop_ && (*stop_)()) return false;
    ++counters_->validity_checks;
    const Eigen::VectorXd x = *s->as<ob::ConstrainedStateSpace::StateType>();
    switch (check(x, require_constraint_)) {
      case Verdict::Valid:
        return true;
      case Verdict::OffManifold:
        ++counters_->off_manifold;
        return false;
      case Verdict::JointLimits:
        ++counters_->joint_limits;
        return false;
      case Verdict::Collision:
        ++counters_->collision;
        return false;
    }
    return false;
  }
  /// The search's termination condition (nullptr: none). valid() ignores it.
  void setTermination(const ob::PlannerTerminationCondition* stop) { stop_ = stop; }

  /// The full check of a state of the returned path (the constraint always required).
  bool valid(const Eigen::VectorXd& x) const { return check(x, true) == Verdict::Valid; }

 private:
  enum class Verdict { Valid, OffManifold, JointLimits, Collision };
  Verdict check(const Eigen::VectorXd& x, bool constraint) const {
    if (constraint && !constraint_->isSatisfied(x)) return Verdict::OffManifold;
    const ClosedChainSystem& sys = constraint_->system();
    const auto q = sys.split(x);
    for (int i = 0; i < sys.numArms(); ++i)
      if (!sys.arm(i).withinLimits(q[i])) return Verdict::JointLimits;
    const Pose object = constraint_->objectPose(x);
    std::lock_guard<std::mutex> lock(mutex_);
    return sys.world().inCollision(ws_, q, &object) ? Verdict::Collision : Verdict::Valid;
  }

  std::shared_ptr<const ClosedChainConstraint> constraint_;
  mutable std::mutex mutex_;  // guards ws_
  mutable CollisionWorkspace ws_;
  bool require_constraint_;
  Counters* counters_;
  const ob::PlannerTerminationCondition* stop_ = nullptr;
};

/// OMPL 1.5's ConstrainedMotionValidator checks the states of the manifold
/// traversal but not the end state itself (the traversal stops within delta of
/// it), and RRTConnect relies on checkMotion() for the end state of start-tree
/// extensions. This one checks the end state too, and counts.
class EndStateMotionValidator : public ob::ConstrainedMotionValidator {
 public:
  EndStateMotionValidator(ob::SpaceInformation* si, Counters* counters)
      : ob::ConstrainedMotionValidator(si), counters_(counters) {}
  bool checkMotion(const ob::State* s1, const ob::State* s2) const override {
    ++counters_->motion_checks;
    const bool ok = si_->isValid(s2) && ob::ConstrainedMotionValidator::checkMotion(s1, s2);
    if (!ok) ++counters_->motion_failures;
    return ok;
  }
  bool checkMotion(const ob::State* s1, const ob::State* s2, std::pair<ob::State*, double>& last_valid) const override {
    ++counters_->motion_checks;
    if (!ob::ConstrainedMotionValidator::checkMotion(s1, s2, last_valid)) {
      ++counters_->motion_failures;
      return false;
    }
    if (si_->isValid(s2)) return true;
    ++counters_->motion_failures;
    // The traversal reached s2 but s2 itself is invalid: fall back to s1 (valid by assumption).
    if (last_valid.first != nullptr) si_->copyState(last_valid.first, s1);
    last_valid.second = 0;
    return false;
  }

 private:
  Counters* counters_;
};

/// The seeded sampler of the ambient space: the k-th sampler allocated gets the
/// k-th seed of the query's sequence (a planner may allocate several).
ob::StateSamplerAllocator seededAmbientSamplers(std::uint_fast32_t seed) {
  auto count = std::make_shared<std::atomic<std::uint_fast32_t>>(0);
  return [seed, count](const ob::StateSpace* s) {
    const std::uint_fast32_t k = (*count)++;
    return std::make_shared<SeededRealVectorSampler>(s, seed + 0x9e3779b9u * k);
  };
}

/// The sampler of the atlas spaces with a seeded generator. OMPL's AtlasStateSampler
/// keeps its generator private (seeded from OMPL's process-wide sequence), so this is
/// our own sampler of the same distributions over the atlas's public interface: a
/// uniform sample is a point uniform in the ball of radius rho_s of a chart drawn from
/// the atlas's chart distribution (inside the chart's polytope), mapped onto the
/// manifold; a sample near a state is uniform within `distance` of it in its chart's
/// coordinates; a Gaussian sample perturbs its chart coordinates. A sample near a
/// chart's border extends the neighbouring chart's polytope, as OMPL's does.
class SeededAtlasSampler : public ob::StateSampler {
 public:
  SeededAtlasSampler(const ob::AtlasStateSpace* atlas, std::uint_fast32_t seed)
      : ob::StateSampler(atlas), atlas_(atlas), k_(atlas->getManifoldDimension()) {
    rng_.setLocalSeed(seed);
  }

  void sampleUniform(ob::State* state) override {
    auto* a = state->as<ob::AtlasStateSpace::StateType>();
    Eigen::VectorXd u(k_);
    ob::AtlasChart* c = nullptr;
    bool ok = false;
    for (unsigned int tries = 0; tries < ompl::magic::ATLAS_STATE_SPACE_SAMPLES && !ok; ++tries) {
      c = atlas_->sampleChart();
      ball(u, atlas_->getRho_s());
      ok = c->inPolytope(u) && c->psi(u, *a);
    }
    if (!ok) atlas_->copyState(a, c->getOrigin());  // the centre of the last chart drawn
    finish(a, c, true);
  }

  void sampleUniformNear(ob::State* state, const ob::State* near, double distance) override {
    perturb(state, near, [&](Eigen::VectorXd& u) {
      Eigen::VectorXd d(k_);
      ball(d, distance);
      u += d;
    });
  }

  void sampleGaussian(ob::State* state, const ob::State* mean, double std_dev) override {
    perturb(state, mean, [&](Eigen::VectorXd& u) {
      for (unsigned int i = 0; i < k_; ++i) u[i] += rng_.gaussian(0, std_dev);
    });
  }

 private:
  /// u uniform in the k-ball of radius r.
  void ball(Eigen::VectorXd& u, double r) {
    for (unsigned int i = 0; i < k_; ++i) u[i] = rng_.gaussian01();
    const double norm = u.norm();
    u *= norm > 0 ? r * std::pow(rng_.uniform01(), 1.0 / k_) / norm : 0.0;
  }

  template <class Move>
  void perturb(ob::State* state, const ob::State* centre, Move move) {
    auto* a = state->as<ob::AtlasStateSpace::StateType>();
    const auto* ac = centre->as<ob::AtlasStateSpace::StateType>();
    ob::AtlasChart* c = atlas_->getChart(ac, true);
    if (c == nullptr) {  // no chart there (a singularity): a uniform sample instead
      sampleUniform(state);
      return;
    }
    Eigen::VectorXd u0(k_), u(k_);
    c->psiInverse(*ac, u0);
    bool ok = false;
    for (unsigned int tries = 0; tries < ompl::magic::ATLAS_STATE_SPACE_SAMPLES && !ok; ++tries) {
      u = u0;
      move(u);
      ok = c->psi(u, *a);
    }
    if (!ok) atlas_->copyState(a, centre);
    finish(a, c, false);
  }

  /// Bounds, the border check of the chart and the state's chart.
  void finish(ob::AtlasStateSpace::StateType* a, ob::AtlasChart* c, bool owning) {
    atlas_->enforceBounds(a);
    Eigen::VectorXd u(k_);
    c->psiInverse(*a, u);
    if (owning) {
      c->borderCheck(u);
      a->setChart(atlas_->owningChart(a));
    } else if (!c->inPolytope(u)) {
      a->setChart(atlas_->getChart(a, true));
    } else {
      c->borderCheck(u);
      a->setChart(c);
    }
  }

  const ob::AtlasStateSpace* atlas_;
  unsigned int k_;
};

/// One of OMPL's constrained spaces (ProjectedStateSpace, AtlasStateSpace,
/// TangentBundleStateSpace) whose interpolation is counted and, with partial
/// extension, keeps the farthest state reached instead of returning `from` when the
/// manifold walk does not arrive at `to`:
///  - projected: the walk goes only t |to - from| (ambient distance) towards `to`, so an
///    extension by `range` costs range / delta projections (CBiRRT's extension);
///  - atlas spaces: OMPL's own walk (discreteGeodesic, which grows the atlas), then the
///    state t of the way along it, or its last state when it stopped before.
/// The atlas spaces' chart sampling (AtlasStateSpace::sampleChart) and their state
/// samplers draw from seeded generators: OMPL's AtlasStateSpace::allocStateSampler()
/// returns its own AtlasStateSampler (seeded from OMPL's process-wide sequence) and
/// ignores a sampler allocator, so the atlas spaces override it here.
template <class Space>
class SearchSpace : public Space {
 public:
  static constexpr bool kAtlas = std::is_base_of_v<ob::AtlasStateSpace, Space>;

  template <class... Args>
  SearchSpace(Counters* counters, bool partial, std::uint_fast32_t seed, Args&&... args)
      : Space(std::forward<Args>(args)...), counters_(counters), partial_(partial), seed_(seed) {
    if constexpr (kAtlas) this->rng_.setLocalSeed(seed);
  }

  ob::StateSamplerPtr allocDefaultStateSampler() const override {
    if constexpr (kAtlas)
      return std::make_shared<SeededAtlasSampler>(this, seed_ ^ (0x68e31da4u + 0x9e3779b9u * samplers_++));
    else
      return Space::allocDefaultStateSampler();
  }
  ob::StateSamplerPtr allocStateSampler() const override {
    if constexpr (kAtlas)
      return allocDefaultStateSampler();
    else
      return Space::allocStateSampler();
  }

  void interpolate(const ob::State* from, const ob::State* to, double t, ob::State* state) const override {
    ++counters_->extensions;
    // BiTRRT interpolates into its `to` state: keep a copy of it.
    ob::State* target = this->cloneState(to);
    bool shortened = false;
    if (!partial_)
      Space::interpolate(from, target, t, state);
    else if constexpr (std::is_same_v<Space, ob::ProjectedStateSpace>)
      shortened = partialWalk(from, target, t, state);
    else
      shortened = partialGeodesic(from, target, t, state);
    if (this->distance(from, state) <= std::numeric_limits<double>::epsilon())
      ++counters_->extensions_stuck;
    else if (shortened)
      ++counters_->extensions_short;
    this->freeState(target);
  }

 private:
  /// Walks from `from` towards `to` for t |to - from|; true if it stopped short.
  bool partialWalk(const ob::State* from, const ob::State* to, double t, ob::State* state) const {
    this->copyState(state, from);
    if (!this->constraint_->isSatisfied(from)) return true;
    const double total = this->distance(from, to);
    const double goal = std::min(1.0, std::max(0.0, t)) * total;
    if (goal <= 0) return false;
    ob::State* scratch = this->allocState();
    double walked = 0, dist = total;
    bool stopped = false;
    while (goal - walked > 1e-3 * this->delta_ && dist > 0) {
      const double step = std::min(this->delta_, goal - walked);
      ob::WrapperStateSpace::interpolate(state, to, std::min(1.0, step / dist), scratch);
      if (!this->constraint_->project(scratch)) {
        stopped = true;
        break;
      }
      const double moved = this->distance(state, scratch);
      const double next = this->distance(scratch, to);
      // The same stopping rules as OMPL's walk: a projection that jumps, or no progress.
      if (moved > this->lambda_ * this->delta_ || next >= dist) {
        stopped = true;
        break;
      }
      walked += moved;
      dist = next;
      this->copyState(state, scratch);
    }
    this->freeState(scratch);
    return stopped;
  }

  /// OMPL's walk, then the state t of the way to `to` along it (or its end); true if
  /// it stopped short of that.
  bool partialGeodesic(const ob::State* from, const ob::State* to, double t, ob::State* state) const {
    std::vector<ob::State*> geodesic;
    const bool reached = this->discreteGeodesic(from, to, true, &geodesic);
    bool shortened = false;
    if (geodesic.size() < 2) {
      this->copyState(state, from);
      shortened = !reached;
    } else if (reached) {
      this->copyState(state, this->geodesicInterpolate(geodesic, t));
    } else {
      double walked = 0;
      for (std::size_t i = 1; i < geodesic.size(); ++i) walked += this->distance(geodesic[i - 1], geodesic[i]);
      const double wanted = std::min(1.0, std::max(0.0, t)) * (walked + this->distance(geodesic.back(), to));
      shortened = wanted > walked;
      // On the tangent bundle geodesicInterpolate() also projects the chosen state.
      this->copyState(state, this->geodesicInterpolate(geodesic, walked > 0 ? std::min(1.0, wanted / walked) : 0.0));
    }
    for (ob::State* s : geodesic) this->freeState(s);
    return shortened;
  }

  Counters* counters_;
  bool partial_;
  std::uint_fast32_t seed_;
  mutable std::atomic<std::uint_fast32_t> samplers_{0};  ///< samplers allocated so far
};

/// KPIECE1 draws from two generators: its own (rng_, protected) and its grid's
/// (Discretization::rng_, private, which chooses the cell and the motion to extend),
/// both seeded from OMPL's process-wide sequence. OMPL has no setter for the grid's,
/// so it is reached with the one legal way to name a private member from outside: an
/// explicit template instantiation, where access checks do not apply ([temp.spec.general]).
template <class Tag, typename Tag::type Member>
struct PrivateMember {
  friend typename Tag::type memberOf(Tag) { return Member; }
};

class SeededKPIECE1 : public og::KPIECE1 {
 public:
  using GridRng = ompl::RNG og::Discretization<Motion>::*;
  using GridMotion = Motion;
  SeededKPIECE1(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed);
};

struct KpieceGridRng {
  using type = SeededKPIECE1::GridRng;
  friend type memberOf(KpieceGridRng);
};
template struct PrivateMember<KpieceGridRng, &og::Discretization<SeededKPIECE1::GridMotion>::rng_>;

SeededKPIECE1::SeededKPIECE1(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::KPIECE1(si) {
  rng_.setLocalSeed(seed);
  (disc_.*memberOf(KpieceGridRng{})).setLocalSeed(seed ^ 0x85ebca6bu);
}

class SeededPRM : public og::PRM {
 public:
  SeededPRM(const ob::SpaceInformationPtr& si, std::uint_fast32_t seed) : og::PRM(si) { rng_.setLocalSeed(seed); }
};

/// KPIECE1's projection: the position of the held object (world, m), the
/// task-space coverage OMPL's documentation recommends over a random linear
/// projection of the joints.
class ObjectPositionProjection : public ob::ProjectionEvaluator {
 public:
  ObjectPositionProjection(const ob::StateSpace* space, std::shared_ptr<const ClosedChainConstraint> constraint,
                           double cell_size)
      : ob::ProjectionEvaluator(space), constraint_(std::move(constraint)), cell_size_(cell_size) {}
  unsigned int getDimension() const override { return 3; }
  void defaultCellSizes() override { cellSizes_.assign(3, cell_size_); }
  void project(const ob::State* state, Eigen::Ref<Eigen::VectorXd> projection) const override {
    const Eigen::VectorXd x = *state->as<ob::ConstrainedStateSpace::StateType>();
    const Arm& arm0 = constraint_->system().arm(0);
    projection = (arm0.fk(x.head(arm0.dof())) * constraint_->system().grasp(0).inverse()).translation();
  }

 private:
  std::shared_ptr<const ClosedChainConstraint> constraint_;
  double cell_size_;
};

bool atlasSpace(ConstrainedSpace s) { return s != ConstrainedSpace::Projected; }

bool usesRange(ConstrainedPlanner p) { return p != ConstrainedPlanner::PRM; }
bool extendsByInterpolation(ConstrainedPlanner p) {
  return p == ConstrainedPlanner::RRTConnect || p == ConstrainedPlanner::BiTRRT;
}

void notApplicable(const std::string& what, const std::string& why) {
  throw InvalidInput("constrained planning: '" + what + "' " + why);
}

void checkPositive(const std::optional<double>& v, const std::string& what) {
  if (v && !(*v > 0 && std::isfinite(*v))) throw InvalidInput("constrained planning: '" + what + "' must be positive");
}

void checkOptions(const ConstrainedPlanOptions& o) {
  const std::string planner = constrainedPlannerName(o.planner);
  if (!(o.timeout > 0)) throw InvalidInput("constrained planning: the timeout must be positive");
  checkPositive(o.range, "range");
  // OMPL also takes delta as the validity-checking resolution, a fraction of the
  // space's extent that must lie in (0, 1): delta >= 1 made it throw.
  if (!(o.delta > 0) || !(o.delta < 1))
    throw InvalidInput("constrained planning: delta must be positive and below 1, got " + std::to_string(o.delta));
  if (!(o.lambda > 1) || !std::isfinite(o.lambda)) throw InvalidInput("constrained planning: lambda must be > 1");
  if (o.range && !usesRange(o.planner)) notApplicable("range", "does not apply to " + planner + " (it has no range)");
  if (o.partial_extension && !extendsByInterpolation(o.planner))
    notApplicable("partial_extension", "applies to RRTConnect and BiTRRT only (" + planner +
                                           " does not extend by interpolation)");
  const bool atlas = atlasSpace(o.space);
  const char* atlas_only = "applies to the atlas and tangent-bundle spaces only";
  if (!atlas) {
    if (o.epsilon) notApplicable("epsilon", atlas_only);
    if (o.rho) notApplicable("rho", atlas_only);
    if (o.alpha) notApplicable("alpha", atlas_only);
    if (o.exploration) notApplicable("exploration", atlas_only);
    if (o.max_charts_per_extension) notApplicable("max_charts_per_extension", atlas_only);
    if (o.bias) notApplicable("bias", atlas_only);
  }
  if (o.separate && o.space != ConstrainedSpace::Atlas)
    notApplicable("separate", "applies to the atlas space only (the tangent bundle never separates its charts)");
  checkPositive(o.epsilon, "epsilon");
  checkPositive(o.rho, "rho");
  if (o.alpha && !(*o.alpha > 0 && *o.alpha < M_PI / 2))
    throw InvalidInput("constrained planning: 'alpha' must lie in (0, pi/2)");
  if (o.exploration && !(*o.exploration >= 0 && *o.exploration < 1))
    throw InvalidInput("constrained planning: 'exploration' must lie in [0, 1)");
  if (o.max_charts_per_extension && *o.max_charts_per_extension == 0)
    throw InvalidInput("constrained planning: 'max_charts_per_extension' must be positive");
  if (o.projection_cell_size && o.planner != ConstrainedPlanner::KPIECE1)
    notApplicable("projection_cell_size", "applies to KPIECE1 only (the planner that uses a projection)");
  checkPositive(o.projection_cell_size, "projection_cell_size");
  if (o.simplify_time && !o.simplify) notApplicable("simplify_time", "applies only with simplify");
  checkPositive(o.simplify_time, "simplify_time");
  if (!(o.validity_resolution > 0) || !std::isfinite(o.validity_resolution))
    throw InvalidInput("constrained planning: the validity resolution must be positive");
  if (!(o.input_tolerance > 0) || !std::isfinite(o.input_tolerance))
    throw InvalidInput("constrained planning: the input tolerance must be positive");
  if (!(o.constraint_tolerance > 0) || !std::isfinite(o.constraint_tolerance))
    throw InvalidInput("constrained planning: the constraint tolerance must be positive");
  if (o.max_projection_iterations == 0)
    throw InvalidInput("constrained planning: needs at least one projection iteration");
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

void copyCounters(const Counters& c, ConstrainedPlanStats& s) {
  s.extensions = c.extensions;
  s.extensions_stuck = c.extensions_stuck;
  s.extensions_partial = c.extensions_short;
  s.projections = c.projections;
  s.projection_failures = c.projection_failures;
  s.validity_checks = c.validity_checks;
  s.invalid_off_manifold = c.off_manifold;
  s.invalid_joint_limits = c.joint_limits;
  s.invalid_collision = c.collision;
  s.motion_checks = c.motion_checks;
  s.motion_failures = c.motion_failures;
}

/// Why a search ended without a path, from what it did.
std::string diagnosis(const ConstrainedPlanStats& s, const ConstrainedPlanOptions& o, bool approximate) {
  std::ostringstream os;
  os << "no path in " << num(s.solve_time) << " s";
  if (approximate) os << " (" << constrainedPlannerName(o.planner) << " has an approximate solution only)";
  os << "; " << s.graph_states << " states in the " << (o.planner == ConstrainedPlanner::PRM ||
                                                         o.planner == ConstrainedPlanner::LazyPRM
                                                     ? "roadmap" : "trees");
  if (s.extensions > 0)
    os << ", " << s.extensions << " extensions (" << percent(s.extensions_stuck, s.extensions) << " made no progress)";
  if (s.projections > 0)
    os << ", " << s.projections << " projections (" << percent(s.projection_failures, s.projections) << " failed)";
  if (s.charts > 0) os << ", " << s.charts << " charts";
  if (s.validity_checks > 0) {
    const std::size_t bad = s.invalid_off_manifold + s.invalid_joint_limits + s.invalid_collision;
    os << ", " << s.validity_checks << " state checks (" << percent(bad, s.validity_checks) << " invalid: "
       << s.invalid_off_manifold << " off the manifold, " << s.invalid_joint_limits << " beyond joint limits, "
       << s.invalid_collision << " in collision)";
  }
  if (s.motion_checks > 0)
    os << ", " << s.motion_checks << " edge checks (" << percent(s.motion_failures, s.motion_checks) << " failed)";
  // The most telling cause, when one dominates (from 3 extensions: a stock walk on a
  // high-dimensional manifold can take seconds each).
  if (s.extensions >= 3 && s.extensions_stuck >= 0.9 * static_cast<double>(s.extensions)) {
    os << ". Almost every extension returned its start state: OMPL's walk towards each random sample did not "
          "arrive there";
    if (!o.partial_extension.value_or(false) && extendsByInterpolation(o.planner))
      os << " (partial_extension keeps the part walked)";
  } else if (s.projections >= 20 && s.projection_failures >= 0.5 * static_cast<double>(s.projections)) {
    os << ". Most projections onto the constraint failed (constraint_tolerance, max_projection_iterations, a "
          "smaller delta)";
  } else if (s.validity_checks >= 20 && s.invalid_collision >= 0.5 * static_cast<double>(s.validity_checks)) {
    os << ". Most states checked were in collision";
  } else if (s.validity_checks >= 20 && s.invalid_joint_limits >= 0.5 * static_cast<double>(s.validity_checks)) {
    os << ". Most states checked were beyond the joint limits";
  }
  return os.str();
}

std::string configurationString(const ConstrainedPlanOptions& o, double range, double rho, double epsilon,
                                double alpha, double exploration, unsigned int charts) {
  std::ostringstream os;
  os << "space=" << constrainedSpaceName(o.space) << " planner=" << constrainedPlannerName(o.planner);
  if (usesRange(o.planner)) os << " range=" << num(range, 4) << (o.range ? "" : " (default)");
  os << " delta=" << num(o.delta, 4) << " lambda=" << num(o.lambda, 4);
  if (extendsByInterpolation(o.planner)) os << " partial_extension=" << (o.partial_extension.value_or(false) ? 1 : 0);
  if (atlasSpace(o.space)) {
    os << " epsilon=" << num(epsilon, 4) << " rho=" << num(rho, 4) << " alpha=" << num(alpha, 4)
       << " exploration=" << num(exploration, 4) << " max_charts_per_extension=" << charts;
    if (o.space == ConstrainedSpace::Atlas) os << " separate=" << (o.separate.value_or(true) ? 1 : 0);
    os << " bias=" << (o.bias.value_or(false) ? 1 : 0);
  }
  if (o.planner == ConstrainedPlanner::KPIECE1) os << " projection_cell_size=" << num(o.projection_cell_size.value_or(0.05), 4);
  os << " simplify=" << (o.simplify ? 1 : 0);
  if (o.simplify) os << " simplify_time=" << num(o.simplify_time.value_or(1.0), 4);
  if (o.time_parameterize) os << " time_parameterize=1";
  os << " constraint_tolerance=" << num(o.constraint_tolerance, 3);
  return os.str();
}

using Clock = std::chrono::steady_clock;
double since(Clock::time_point t0) { return std::chrono::duration<double>(Clock::now() - t0).count(); }

// ----------------------------------------------------------------------------
// Set-up: the query's endpoints, OMPL's spaces, the problem and the planner, in the
// order of OMPL's demos (ConstrainedPlanningCommon.h's ConstrainedProblem).

/// The query on the manifold: the start and every goal, checked and projected.
struct Endpoints {
  Eigen::VectorXd start;
  std::vector<Eigen::VectorXd> goals;
};

Endpoints prepareEndpoints(const ClosedChainConstraint& constraint, const CompositeConfig& start,
                           const std::vector<CompositeConfig>& goals, double input_tolerance) {
  CollisionWorkspace ws(constraint.system().world());
  Endpoints e;
  e.start = prepareEndpoint(constraint, start, "constrained planning start", input_tolerance, ws);
  e.goals.reserve(goals.size());
  for (std::size_t i = 0; i < goals.size(); ++i)
    e.goals.push_back(prepareEndpoint(constraint, goals[i],
                                      goals.size() == 1 ? std::string("constrained planning goal")
                                                        : "constrained planning goal " + std::to_string(i),
                                      input_tolerance, ws));
  return e;
}

/// What OMPL searches: the constraint, the constrained space (and its atlas on the
/// atlas spaces), its space information with our checkers, the problem and the planner.
/// Declared in the order of construction (and destroyed in reverse).
struct Search {
  std::shared_ptr<SearchConstraint> constraint;
  std::shared_ptr<ob::ConstrainedStateSpace> space;
  ob::AtlasStateSpace* atlas = nullptr;  ///< the space as an atlas (atlas, tangent bundle), else null
  std::shared_ptr<ob::ConstrainedSpaceInformation> si;
  std::shared_ptr<ClosedChainValidityChecker> checker;
  ob::ProblemDefinitionPtr pdef;
  ob::PlannerPtr planner;
  std::uint_fast32_t planner_seed = 0;  ///< also seeds the simplifier
  double range = 0.0;                   ///< the planner's range after its setup() (OMPL's default if unset)
};

/// The ambient space: all joints, bounded by the joint limits, with seeded samplers.
std::shared_ptr<ob::RealVectorStateSpace> ambientSpace(const ClosedChainSystem& system, std::uint_fast32_t seed) {
  const int n = system.totalDof();
  auto ambient = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  int k = 0;
  for (const auto& arm : system.arms())
    for (int i = 0; i < arm.dof(); ++i, ++k) {
      bounds.low[k] = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -M_PI;
      bounds.high[k] = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : M_PI;
    }
  ambient->setBounds(bounds);
  ambient->setStateSamplerAllocator(seededAmbientSamplers(seed));
  return ambient;
}

/// The constrained space of `options.space` over the ambient space.
void createSpace(Search& s, const ConstrainedPlanOptions& options, Counters& counters, std::uint_fast32_t seed,
                 const std::shared_ptr<ob::RealVectorStateSpace>& ambient) {
  const bool partial = options.partial_extension.value_or(false);
  switch (options.space) {
    case ConstrainedSpace::Projected:
      s.space = std::make_shared<SearchSpace<ob::ProjectedStateSpace>>(&counters, partial, seed, ambient,
                                                                       s.constraint);
      break;
    case ConstrainedSpace::Atlas: {
      auto a = std::make_shared<SearchSpace<ob::AtlasStateSpace>>(&counters, partial, seed ^ 0x2545f491u, ambient,
                                                                  s.constraint, options.separate.value_or(true));
      s.atlas = a.get();
      s.space = a;
      break;
    }
    case ConstrainedSpace::TangentBundle: {
      auto a = std::make_shared<SearchSpace<ob::TangentBundleStateSpace>>(&counters, partial, seed ^ 0x2545f491u,
                                                                          ambient, s.constraint);
      s.atlas = a.get();
      s.space = a;
      break;
    }
  }
}

/// The atlas's parameters, OMPL's defaults for those not given, as OMPL's demos set them
/// (ConstrainedProblem::setAtlasOptions); frontier-biased chart sampling with `bias`.
void setAtlasOptions(ob::AtlasStateSpace* atlas, const ConstrainedPlanOptions& options) {
  atlas->setExploration(options.exploration.value_or(ompl::magic::ATLAS_STATE_SPACE_EXPLORATION));
  atlas->setEpsilon(options.epsilon.value_or(ompl::magic::ATLAS_STATE_SPACE_EPSILON));
  atlas->setRho(options.rho.value_or(options.delta * ompl::magic::ATLAS_STATE_SPACE_RHO_MULTIPLIER));
  atlas->setAlpha(options.alpha.value_or(ompl::magic::ATLAS_STATE_SPACE_ALPHA));
  atlas->setMaxChartsPerExtension(
      options.max_charts_per_extension.value_or(ompl::magic::ATLAS_STATE_SPACE_MAX_CHARTS_PER_EXTENSION));
  if (options.bias.value_or(false))
    atlas->setBiasFunction([atlas](ob::AtlasChart* c) -> double {
      return static_cast<double>(atlas->getChartCount() - c->getNeighborCount()) + 1;
    });
}

/// The space information with the validity checker and the motion validator; every
/// parameter of the space set, then setup().
void createSpaceInformation(Search& s, const ConstrainedPlanOptions& options, Counters& counters) {
  if (options.space == ConstrainedSpace::TangentBundle)
    s.si = std::make_shared<ob::TangentBundleSpaceInformation>(s.space);
  else
    s.si = std::make_shared<ob::ConstrainedSpaceInformation>(s.space);
  s.space->setDelta(options.delta);
  s.space->setLambda(options.lambda);
  if (s.atlas != nullptr) setAtlasOptions(s.atlas, options);
  const bool require_constraint = options.space != ConstrainedSpace::TangentBundle;
  s.checker = std::make_shared<ClosedChainValidityChecker>(s.si.get(), s.constraint, require_constraint, &counters);
  s.si->setStateValidityChecker(s.checker);
  s.si->setMotionValidator(std::make_shared<EndStateMotionValidator>(s.si.get(), &counters));
  s.si->setup();
  if (s.atlas != nullptr) s.atlas->setup();
}

/// The problem: the start and the goal states (OMPL GoalStates), each anchoring a chart
/// on the atlas spaces.
void createProblem(Search& s, const Endpoints& ends) {
  const auto set = [&s](ob::ScopedState<>& state, const Eigen::VectorXd& x) {
    state->as<ob::ConstrainedStateSpace::StateType>()->copy(x);
    if (s.atlas != nullptr) s.atlas->anchorChart(state.get());
  };
  s.pdef = std::make_shared<ob::ProblemDefinition>(s.si);
  ob::ScopedState<> start(s.space);
  set(start, ends.start);
  s.pdef->addStartState(start);
  auto goal_states = std::make_shared<ob::GoalStates>(s.si);
  for (const Eigen::VectorXd& xg : ends.goals) {
    ob::ScopedState<> g(s.space);
    set(g, xg);
    goal_states->addState(g);
  }
  s.pdef->setGoal(goal_states);
}

/// The planner of `options.planner`, seeded where OMPL lets it be; its range as OMPL's
/// demos set it (createPlannerRange: rho_s on the atlas spaces unless given).
void createPlanner(Search& s, const ConstrainedPlanOptions& options, std::uint_fast32_t seed) {
  s.planner_seed = seed ^ 0x5bd1e995u;
  const double range = options.range ? *options.range : (s.atlas != nullptr ? s.atlas->getRho_s() : 0.0);
  switch (options.planner) {
    case ConstrainedPlanner::RRTConnect: {
      auto p = std::make_shared<SeededRRTConnect>(s.si, s.planner_seed);
      if (range > 0) p->setRange(range);
      s.planner = p;
      break;
    }
    case ConstrainedPlanner::KPIECE1: {
      auto p = std::make_shared<SeededKPIECE1>(s.si, s.planner_seed);
      if (range > 0) p->setRange(range);
      p->setProjectionEvaluator(std::make_shared<ObjectPositionProjection>(
          s.space.get(), s.constraint, options.projection_cell_size.value_or(0.05)));
      s.planner = p;
      break;
    }
    case ConstrainedPlanner::BiTRRT: {
      auto p = std::make_shared<og::BiTRRT>(s.si);
      if (range > 0) p->setRange(range);
      s.planner = p;
      break;
    }
    case ConstrainedPlanner::PRM:
      s.planner = std::make_shared<SeededPRM>(s.si, s.planner_seed);
      break;
    case ConstrainedPlanner::LazyPRM: {
      auto p = std::make_shared<og::LazyPRM>(s.si);
      if (range > 0) p->setRange(range);
      s.planner = p;
      break;
    }
  }
  s.planner->setProblemDefinition(s.pdef);
  s.planner->setup();
  s.range = range;
  if (usesRange(options.planner) && s.planner->params().hasParam("range"))
    s.range = std::stod(s.planner->params()["range"].getValue());
}

/// The whole set-up of a query; the endpoints' projections are not counted as the search's.
Search setUpSearch(const std::shared_ptr<const ClosedChainSystem>& system, const CompositeConfig& start,
                   const std::vector<CompositeConfig>& goals, const ConstrainedPlanOptions& options,
                   Counters& counters) {
  Search s;
  s.constraint = std::make_shared<SearchConstraint>(system, options.constraint_tolerance,
                                                    options.max_projection_iterations, &counters);
  const Endpoints ends = prepareEndpoints(*s.constraint, start, goals, options.input_tolerance);
  counters.projections = 0;
  counters.projection_failures = 0;
  const auto seed = ompl32(options.seed);
  createSpace(s, options, counters, seed, ambientSpace(*system, seed));
  createSpaceInformation(s, options, counters);
  createProblem(s, ends);
  createPlanner(s, options, seed);
  return s;
}

/// The configuration that runs, every default filled in.
std::string configurationOf(const Search& s, const ConstrainedPlanOptions& options) {
  const ob::AtlasStateSpace* a = s.atlas;
  return configurationString(options, s.range, a ? a->getRho() : 0.0, a ? a->getEpsilon() : 0.0,
                             a ? a->getAlpha() : 0.0, a ? a->getExploration() : 0.0,
                             a ? a->getMaxChartsPerExtension() : 0u);
}

// ----------------------------------------------------------------------------
// Solve

/// The caller's should_stop() as a termination condition: polled on the calling
/// thread only (PRM evaluates the termination condition in a second thread too), at
/// most every 5 ms; once true it stays true.
class CallerStop {
 public:
  explicit CallerStop(const std::function<bool()>& should_stop)
      : should_stop_(should_stop), caller_(std::this_thread::get_id()) {}
  bool operator()() {
    if (stopped_.load()) return true;
    if (!should_stop_ || std::this_thread::get_id() != caller_) return false;
    const auto now = Clock::now();
    if (now - last_poll_ < std::chrono::milliseconds(5)) return false;
    last_poll_ = now;
    if (should_stop_()) stopped_.store(true);
    return stopped_.load();
  }
  bool stopped() const { return stopped_.load(); }

 private:
  const std::function<bool()>& should_stop_;
  const std::thread::id caller_;
  Clock::time_point last_poll_ = Clock::now() - std::chrono::hours(1);
  std::atomic<bool> stopped_{false};
};

/// The timeout (none if infinite) or the caller's stop, whichever comes first.
ob::PlannerTerminationCondition terminationCondition(double timeout, CallerStop& stop) {
  return ob::plannerOrTerminationCondition(
      std::isfinite(timeout) ? ob::timedPlannerTerminationCondition(timeout)
                             : ob::PlannerTerminationCondition([] { return false; }),
      ob::PlannerTerminationCondition([&stop] { return stop(); }));
}

/// The planner's solve(), the checker and the constraint ending their work once `ptc`
/// holds; the search's time, graph size and charts into `stats`.
ob::PlannerStatus runSearch(Search& s, const ob::PlannerTerminationCondition& ptc, ConstrainedPlanStats& stats) {
  const auto t_solve = Clock::now();
  s.checker->setTermination(&ptc);
  s.constraint->setTermination(&ptc);
  const ob::PlannerStatus status = s.planner->solve(ptc);
  s.checker->setTermination(nullptr);
  s.constraint->setTermination(nullptr);
  stats.solve_time = since(t_solve);
  ob::PlannerData data(s.si);
  s.planner->getPlannerData(data);
  stats.graph_states = data.numVertices();
  if (s.atlas != nullptr) stats.charts = s.atlas->getChartCount();
  return status;
}

/// The status of a search that found no exact solution.
std::string failureStatus(const ob::PlannerStatus& status, bool stopped, const ConstrainedPlanStats& stats,
                          const ConstrainedPlanOptions& options) {
  if (stopped) return "stopped";
  if (status == ob::PlannerStatus::TIMEOUT || status == ob::PlannerStatus::APPROXIMATE_SOLUTION)
    return "timeout: " + diagnosis(stats, options, status == ob::PlannerStatus::APPROXIMATE_SOLUTION);
  if (status == ob::PlannerStatus::INVALID_START) return "invalid start: " + status.asString();
  if (status == ob::PlannerStatus::INVALID_GOAL) return "invalid goal: " + status.asString();
  return "failed: " + status.asString() + "; " + diagnosis(stats, options, false);
}

// ----------------------------------------------------------------------------
// Post-processing: simplification (optional), geodesic interpolation, densification.

/// A path of OMPL's made the returned one: interpolated along its geodesics, every
/// state projected onto the constraint and checked in full, then projected linear
/// steps of at most h (max over joints) between them, each checked. A state that
/// fails counts as rejected and is left out.
class Densifier {
 public:
  Densifier(const SearchConstraint& constraint, const ClosedChainValidityChecker& checker, double h)
      : constraint_(constraint), checker_(checker), h_(h) {}

  std::vector<Eigen::VectorXd> operator()(og::PathGeometric path, std::size_t& rejected) const {
    std::vector<Eigen::VectorXd> dense;
    for (Eigen::VectorXd& x : geodesicStates(path)) {
      // The tangent bundle's path states may sit on its charts: project them (ends included).
      if ((!constraint_.isSatisfied(x) && !constraint_.project(x)) || !checker_.valid(x)) {
        ++rejected;
        continue;
      }
      if (!dense.empty()) {
        const Eigen::VectorXd last = dense.back();  // fill() appends to `dense`
        fill(last, x, 0, dense, rejected);
      }
      dense.push_back(std::move(x));
    }
    return dense;
  }

 private:
  /// The states of the path interpolated along OMPL's geodesics, without repeats.
  static std::vector<Eigen::VectorXd> geodesicStates(og::PathGeometric& path) {
    path.interpolate();
    std::vector<Eigen::VectorXd> states;
    states.reserve(path.getStateCount());
    for (const ob::State* st : path.getStates()) {
      Eigen::VectorXd x = *st->as<ob::ConstrainedStateSpace::StateType>();
      // interpolate() repeats the first state of every edge (OMPL's geodesics start with it).
      if (!states.empty() && (x - states.back()).cwiseAbs().maxCoeff() < 1e-12) continue;
      states.push_back(std::move(x));
    }
    return states;
  }

  /// Appends the checked states strictly between a and b. Projection moves a point
  /// slightly, so a gap still above h is split again (at most 4 times).
  void fill(const Eigen::VectorXd& a, const Eigen::VectorXd& b, int depth, std::vector<Eigen::VectorXd>& dense,
            std::size_t& rejected) const {
    const double d = (b - a).cwiseAbs().maxCoeff();
    if (d <= h_) return;
    if (depth > 4) {
      ++rejected;  // cannot close the gap: leave it
      return;
    }
    const int m = static_cast<int>(std::ceil(d / (0.9 * h_)));
    Eigen::VectorXd prev = a;
    for (int l = 1; l <= m; ++l) {
      Eigen::VectorXd y = b;
      if (l < m) {
        const Eigen::VectorXd lerp = a + (b - a) * (static_cast<double>(l) / m);
        y = lerp;
        if (!constraint_.project(y) || (y - lerp).cwiseAbs().maxCoeff() > h_ || !checker_.valid(y)) {
          ++rejected;
          continue;
        }
      }
      fill(prev, y, depth + 1, dense, rejected);
      if (l < m) dense.push_back(y);
      prev = y;
    }
  }

  const SearchConstraint& constraint_;
  const ClosedChainValidityChecker& checker_;
  double h_;
};

/// The returned path from the solution: simplified (if asked, and kept only if all of
/// it passes the final check) and densified; the path, its plan and the figures into
/// `res`. Returns how many of its states failed the final check.
std::size_t postProcess(const Search& s, const ConstrainedPlanOptions& options, ConstrainedPlanResult& res) {
  const og::PathGeometric raw(*s.pdef->getSolutionPath()->as<og::PathGeometric>());
  res.stats.raw_states = raw.getStateCount();
  const Densifier densified(*s.constraint, *s.checker, options.validity_resolution);
  std::vector<Eigen::VectorXd> dense;
  std::size_t rejected = 0;
  if (options.simplify) {
    og::PathGeometric simplified(raw);
    SeededSimplifier simplifier(s.si, s.planner_seed ^ 0x1b873593u);
    simplifier.simplify(simplified, ob::timedPlannerTerminationCondition(options.simplify_time.value_or(1.0)));
    res.stats.simplified_states = simplified.getStateCount();
    dense = densified(simplified, rejected);
    if (rejected > 0) {
      res.stats.simplified_path_rejected = true;
      rejected = 0;
      dense = densified(raw, rejected);
    }
  } else {
    dense = densified(raw, rejected);
  }
  res.stats.rejected_interpolated = rejected;
  res.path.reserve(dense.size());
  for (const auto& x : dense) res.path.push_back(s.constraint->toConfig(x));
  if (options.time_parameterize && res.path.size() >= 2) {  // for the timing stage (ikswitch.timing)
    PlanSegment seg;
    seg.kind = PlanSegment::Kind::Transfer;
    seg.configs = res.path;
    res.plan.segments.push_back(std::move(seg));
  }
  return rejected;
}

/// The status of a search that found a path, after post-processing.
std::string solvedStatus(const ConstrainedPlanResult& res, std::size_t rejected) {
  if (!res.success) return "failed: every state of the path failed the final check";
  std::string status = "solved";
  if (rejected > 0) status += " (" + std::to_string(rejected) + " interpolated states failed the final check)";
  if (res.stats.simplified_path_rejected) status += " (the simplified path failed the final check: raw path kept)";
  return status;
}

}  // namespace

ConstrainedPlanResult planConstrained(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                      const CompositeConfig& goal, const ConstrainedPlanOptions& options,
                                      const std::function<bool()>& should_stop) {
  return planConstrained(std::move(system), start, std::vector<CompositeConfig>{goal}, options, should_stop);
}

ConstrainedPlanResult planConstrained(std::shared_ptr<const ClosedChainSystem> system, const CompositeConfig& start,
                                      const std::vector<CompositeConfig>& goals,
                                      const ConstrainedPlanOptions& options,
                                      const std::function<bool()>& should_stop) {
  if (!system) throw InvalidInput("constrained planning: the system is null");
  if (goals.empty()) throw InvalidInput("constrained planning: no goal configuration");
  checkOptions(options);
  QuietOmplLogs quiet;
  ConstrainedPlanResult res;
  Counters counters;

  const auto t_setup = Clock::now();
  Search search = setUpSearch(system, start, goals, options, counters);
  res.configuration = configurationOf(search, options);
  res.stats.setup_time = since(t_setup);

  CallerStop stop(should_stop);
  const ob::PlannerTerminationCondition ptc = terminationCondition(options.timeout, stop);
  const ob::PlannerStatus status = runSearch(search, ptc, res.stats);
  if (status != ob::PlannerStatus::EXACT_SOLUTION) {
    copyCounters(counters, res.stats);
    res.status = failureStatus(status, stop.stopped(), res.stats, options);
    return res;
  }

  const auto t_post = Clock::now();
  const std::size_t rejected = postProcess(search, options, res);
  res.stats.postprocess_time = since(t_post);
  copyCounters(counters, res.stats);
  res.success = !res.path.empty();
  res.status = solvedStatus(res, rejected);
  return res;
}

}  // namespace ikswitch
