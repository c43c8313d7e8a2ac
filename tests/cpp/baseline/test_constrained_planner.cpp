// planConstrained(), the OMPL peer: each constrained state space and planner on
// the two-arm L-shape workcell, the three-arm workcell, seeds, stopping, option
// checks and bad queries. Every returned path is checked here against the
// system directly (grasp residual, joint limits, collision, step size).
#include <gtest/gtest.h>

#include <ikswitch/baseline/constrained_planner.hpp>
#include <ikswitch/core/error.hpp>

#include <algorithm>
#include <chrono>
#include <iostream>
#include <string>

#include "closed_chain_fixture.hpp"

using ikswitch::ClosedChainSystem;
using ikswitch::CompositeConfig;
using ikswitch::ConstrainedPlanner;
using ikswitch::ConstrainedPlanOptions;
using ikswitch::ConstrainedPlanResult;
using ikswitch::ConstrainedSpace;
using ikswitch::Pose;
using test::startObject;
using test::workcell;
using test::workcell3;

namespace {

/// The sanitizer build runs a search about 17 times slower (same seed, same states).
#if defined(__SANITIZE_ADDRESS__)
constexpr double kSlowdown = 15;
#else
constexpr double kSlowdown = 1;
#endif

/// The two-arm goal: the object moved 10 cm back and 10 cm up, tracked from the start.
const CompositeConfig& trackedGoal() {
  static const CompositeConfig g =
      test::tracked(workcell().system, workcell().start, test::translation(-0.10, 0.0, 0.10) * startObject());
  return g;
}

double maxStep(const ClosedChainSystem& sys, const CompositeConfig& a, const CompositeConfig& b) {
  return (sys.flatten(a.q) - sys.flatten(b.q)).cwiseAbs().maxCoeff();
}

void expectValidPath(const ClosedChainSystem& sys, const ConstrainedPlanResult& res, const CompositeConfig& start,
                     const CompositeConfig& goal, double resolution) {
  ASSERT_TRUE(res.success) << res.status;
  EXPECT_EQ(res.status, "solved");
  EXPECT_EQ(res.stats.rejected_interpolated, 0u);
  ASSERT_GE(res.path.size(), 2u);
  EXPECT_LT(maxStep(sys, res.path.front(), start), 1e-3);
  EXPECT_LT(maxStep(sys, res.path.back(), goal), 1e-3);
  ikswitch::CollisionWorkspace ws(sys.world());
  for (std::size_t k = 0; k < res.path.size(); ++k) {
    const auto& s = res.path[k];
    const auto r = sys.graspResidual(s);
    ASSERT_LE(r.position, 1e-4) << "state " << k;
    ASSERT_LE(r.rotation, 1e-3) << "state " << k;
    for (int i = 0; i < sys.numArms(); ++i) ASSERT_TRUE(sys.arm(i).withinLimits(s.q[i])) << "state " << k;
    ASSERT_FALSE(sys.world().inCollision(ws, s.q, &s.object)) << "state " << k;
    if (k > 0) ASSERT_LE(maxStep(sys, s, res.path[k - 1]), resolution + 1e-6) << "state " << k;
  }
}

void report(const std::string& what, const ConstrainedPlanResult& res) {
  std::cout << "[planConstrained " << what << "] " << res.status.substr(0, 200) << " in " << res.stats.solve_time
            << " s: " << res.stats.raw_states << " raw states, " << res.path.size() << " returned, "
            << res.stats.graph_states << " graph states; " << res.configuration << "\n";
}

double jointLength(const ClosedChainSystem& sys, const std::vector<CompositeConfig>& path) {
  double L = 0;
  for (std::size_t k = 1; k < path.size(); ++k) L += (sys.flatten(path[k].q) - sys.flatten(path[k - 1].q)).norm();
  return L;
}

struct Case {
  const char* name;
  ConstrainedSpace space;
  ConstrainedPlanner planner;
  double range;  // 0: the default
  bool partial;
};

}  // namespace

// Every space with RRTConnect, and every planner on the projected space, connects two
// configurations of one component with a path that holds the object, keeps the joint
// limits, is collision free and is densified to the validity resolution.
TEST(ConstrainedPlanner, EverySpaceAndPlannerConnectsOneComponent) {
  const auto& w = workcell();
  const Case cases[] = {
      {"projected RRTConnect range 0.3", ConstrainedSpace::Projected, ConstrainedPlanner::RRTConnect, 0.3, false},
      {"projected RRTConnect partial", ConstrainedSpace::Projected, ConstrainedPlanner::RRTConnect, 0.3, true},
      {"atlas RRTConnect", ConstrainedSpace::Atlas, ConstrainedPlanner::RRTConnect, 0, false},
      {"tangent-bundle RRTConnect", ConstrainedSpace::TangentBundle, ConstrainedPlanner::RRTConnect, 0, false},
      {"atlas RRTConnect partial", ConstrainedSpace::Atlas, ConstrainedPlanner::RRTConnect, 0, true},
      {"projected KPIECE1", ConstrainedSpace::Projected, ConstrainedPlanner::KPIECE1, 0.3, false},
      {"projected BiTRRT partial", ConstrainedSpace::Projected, ConstrainedPlanner::BiTRRT, 0.3, true},
      {"projected LazyPRM", ConstrainedSpace::Projected, ConstrainedPlanner::LazyPRM, 0, false},
      {"projected PRM", ConstrainedSpace::Projected, ConstrainedPlanner::PRM, 0, false},
      {"tangent-bundle KPIECE1", ConstrainedSpace::TangentBundle, ConstrainedPlanner::KPIECE1, 0, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ConstrainedPlanOptions o;
    o.space = c.space;
    o.planner = c.planner;
    if (c.range > 0) o.range = c.range;
    if (c.partial) o.partial_extension = true;
    o.timeout = 20 * kSlowdown;
    const auto res = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
    report(c.name, res);
    expectValidPath(*w.system, res, w.start, trackedGoal(), o.validity_resolution);
    EXPECT_GE(res.stats.raw_states, 2u);
    EXPECT_GT(res.stats.graph_states, 0u);
    EXPECT_GT(res.stats.projections, 0u);
    if (c.space != ConstrainedSpace::Projected) EXPECT_GT(res.stats.charts, 0u);
    EXPECT_NE(res.configuration.find("space=" + ikswitch::constrainedSpaceName(c.space)), std::string::npos);
    EXPECT_NE(res.configuration.find("planner=" + ikswitch::constrainedPlannerName(c.planner)), std::string::npos);
  }
}

// The configuration string names what ran, the defaults filled in: OMPL's range is
// 20% of the joint box's extent on the projected space, rho_s on the atlas spaces.
TEST(ConstrainedPlanner, ReportsTheConfigurationThatRan) {
  const auto& w = workcell();
  ConstrainedPlanOptions o;
  o.timeout = 0.05;
  auto res = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
  // The extent of the 12-joint box: the diagonal of the joint ranges.
  double sq = 0;
  for (const auto& arm : w.system->arms())
    for (int i = 0; i < arm.dof(); ++i) sq += std::pow(arm.upper()[i] - arm.lower()[i], 2);
  const double extent = std::sqrt(sq);
  const std::string cfg = res.configuration;
  const auto at = cfg.find("range=");
  ASSERT_NE(at, std::string::npos) << cfg;
  EXPECT_NEAR(std::stod(cfg.substr(at + 6)), 0.2 * extent, 0.01 * extent) << cfg;
  EXPECT_NE(cfg.find("(default)"), std::string::npos) << cfg;
  EXPECT_NE(cfg.find("partial_extension=0"), std::string::npos) << cfg;

  o.space = ConstrainedSpace::Atlas;
  o.rho = 0.4;
  res = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
  EXPECT_NE(res.configuration.find("rho=0.4"), std::string::npos) << res.configuration;
  EXPECT_NE(res.configuration.find("epsilon=0.05"), std::string::npos) << res.configuration;
}

// One seed gives one path, with every planner that runs in one thread (the
// simplifier included), and another seed another search.
TEST(ConstrainedPlanner, OneSeedGivesOnePath) {
  const auto& w = workcell();
  const Case cases[] = {
      {"projected RRTConnect partial", ConstrainedSpace::Projected, ConstrainedPlanner::RRTConnect, 0.3, true},
      {"atlas RRTConnect", ConstrainedSpace::Atlas, ConstrainedPlanner::RRTConnect, 0, false},
      {"tangent-bundle RRTConnect", ConstrainedSpace::TangentBundle, ConstrainedPlanner::RRTConnect, 0, false},
      {"projected KPIECE1", ConstrainedSpace::Projected, ConstrainedPlanner::KPIECE1, 0.3, false},
      {"projected BiTRRT", ConstrainedSpace::Projected, ConstrainedPlanner::BiTRRT, 0.3, true},
      {"projected LazyPRM", ConstrainedSpace::Projected, ConstrainedPlanner::LazyPRM, 0, false},
  };
  for (const Case& c : cases) {
    SCOPED_TRACE(c.name);
    ConstrainedPlanOptions o;
    o.space = c.space;
    o.planner = c.planner;
    if (c.range > 0) o.range = c.range;
    if (c.partial) o.partial_extension = true;
    o.timeout = 20 * kSlowdown;
    std::vector<ConstrainedPlanResult> runs;
    for (auto [seed, simplify] : {std::pair<std::uint64_t, bool>{7, false}, {7, false}, {8, false}, {7, true}, {7, true}}) {
      o.seed = seed;
      o.simplify = simplify;
      runs.push_back(ikswitch::planConstrained(w.system, w.start, trackedGoal(), o));
      ASSERT_TRUE(runs.back().success) << runs.back().status;
    }
    for (auto [a, b] : {std::pair<int, int>{0, 1}, {3, 4}}) {
      ASSERT_EQ(runs[a].path.size(), runs[b].path.size());
      EXPECT_EQ(runs[a].stats.validity_checks, runs[b].stats.validity_checks);
      for (std::size_t k = 0; k < runs[a].path.size(); ++k)
        for (int i = 0; i < 2; ++i) ASSERT_EQ(runs[a].path[k].q[i], runs[b].path[k].q[i]) << "state " << k;
    }
    // Another seed, another search (the seed reaches the samplers): the trees saw other
    // states. (Unless the start and goal were joined directly, as LazyPRM's first edge does.)
    if (runs[0].stats.raw_states > 2 || runs[2].stats.raw_states > 2)
      EXPECT_TRUE(runs[0].stats.validity_checks != runs[2].stats.validity_checks ||
                  runs[0].stats.projections != runs[2].stats.projections ||
                  runs[0].path.size() != runs[2].path.size());
  }
}

// OMPL's PathSimplifier shortens the path and keeps it valid.
TEST(ConstrainedPlanner, SimplifiedPathsAreShorterAndValid) {
  const auto& w = workcell();
  ConstrainedPlanOptions o;
  o.range = 0.3;
  o.partial_extension = true;
  o.timeout = 20 * kSlowdown;
  o.seed = 3;
  const auto raw = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
  o.simplify = true;
  const auto simple = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
  expectValidPath(*w.system, raw, w.start, trackedGoal(), o.validity_resolution);
  expectValidPath(*w.system, simple, w.start, trackedGoal(), o.validity_resolution);
  EXPECT_FALSE(simple.stats.simplified_path_rejected);
  EXPECT_EQ(raw.stats.raw_states, simple.stats.raw_states);  // the same search
  EXPECT_GT(simple.stats.simplified_states, 0u);
  EXPECT_LE(simple.stats.simplified_states, simple.stats.raw_states);
  EXPECT_LE(jointLength(*w.system, simple.path), jointLength(*w.system, raw.path) + 1e-9);
  EXPECT_GT(simple.stats.postprocess_time, 0);
}

// Several goal configurations (OMPL GoalStates): the path ends at one of them.
TEST(ConstrainedPlanner, ReachesOneOfSeveralGoals) {
  const auto& w = workcell();
  const CompositeConfig far = test::tracked(w.system, w.start, test::translation(-0.08, -0.05, 0.08) * startObject());
  ConstrainedPlanOptions o;
  o.range = 0.3;
  o.partial_extension = true;
  o.timeout = 20 * kSlowdown;
  const auto res = ikswitch::planConstrained(w.system, w.start, std::vector<CompositeConfig>{far, trackedGoal()}, o);
  ASSERT_TRUE(res.success) << res.status;
  const double to_far = maxStep(*w.system, res.path.back(), far);
  const double to_goal = maxStep(*w.system, res.path.back(), trackedGoal());
  EXPECT_LT(std::min(to_far, to_goal), 1e-3);
}

// Three arms (18 joints, a 6-dimensional manifold). OMPL's stock extension walks the
// manifold towards each random sample and keeps nothing when the walk does not get
// there: on this system no walk gets there, and the status says so. With partial
// extension, and on the atlas spaces, RRTConnect connects a 5 mm lift and a move of 7 cm and 17 deg.
TEST(ConstrainedPlanner, ThreeArms) {
  const auto& w = workcell3();
  const CompositeConfig lift = test::tracked(w.system, w.start, test::translation(0, 0, 0.005) * startObject());
  const CompositeConfig move = test::tracked(
      w.system, w.start, test::translation(0.05, 0, 0.05) * startObject() * test::rotZ(0.3));

  ConstrainedPlanOptions stock;
  // Each stock extension walks up to OMPL's default range (about 5 here) in thousands of
  // projections; the status explains a timeout from at least 3 extensions, which take
  // 1-2 s on a loaded machine (seconds each under the sanitizers).
  stock.timeout = 3.0 * std::max(1.0, kSlowdown / 3);
  const auto s = ikswitch::planConstrained(w.system, w.start, lift, stock);
  report("three arms, stock", s);
  EXPECT_FALSE(s.success);
  EXPECT_EQ(s.status.rfind("timeout: ", 0), 0u) << s.status;
  EXPECT_NE(s.status.find("Almost every extension returned its start state"), std::string::npos) << s.status;
  EXPECT_NE(s.status.find("partial_extension"), std::string::npos) << s.status;
  EXPECT_GT(s.stats.extensions, 0u);
  EXPECT_GE(s.stats.extensions_stuck, s.stats.extensions * 9 / 10);

  const Case cases[] = {
      {"projected partial", ConstrainedSpace::Projected, ConstrainedPlanner::RRTConnect, 0.3, true},
      {"atlas", ConstrainedSpace::Atlas, ConstrainedPlanner::RRTConnect, 0, false},
      {"tangent-bundle", ConstrainedSpace::TangentBundle, ConstrainedPlanner::RRTConnect, 0, false},
  };
  for (const Case& c : cases) {
    for (const CompositeConfig* goal : {&lift, &move}) {
      SCOPED_TRACE(std::string(c.name) + (goal == &lift ? ", lift" : ", move"));
      ConstrainedPlanOptions o;
      o.space = c.space;
      if (c.range > 0) o.range = c.range;
      if (c.partial) o.partial_extension = true;
      o.timeout = 20 * kSlowdown;
      const auto res = ikswitch::planConstrained(w.system, w.start, *goal, o);
      report(std::string("three arms, ") + c.name, res);
      expectValidPath(*w.system, res, w.start, *goal, o.validity_resolution);
    }
  }
}

TEST(ConstrainedPlanner, StopsWhenAsked) {
  const auto& w = workcell();
  for (auto planner : {ConstrainedPlanner::RRTConnect, ConstrainedPlanner::PRM}) {
    ConstrainedPlanOptions o;
    o.planner = planner;
    const auto t0 = std::chrono::steady_clock::now();
    const auto res = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o, [] { return true; });
    EXPECT_LT(std::chrono::duration<double>(std::chrono::steady_clock::now() - t0).count(), 2.0 * kSlowdown);
    EXPECT_FALSE(res.success);
    EXPECT_EQ(res.status, "stopped");
    EXPECT_TRUE(res.path.empty());
  }
}

// A parameter that does not apply to the chosen space or planner is an error naming it.
TEST(ConstrainedPlanner, RejectsOptionsThatDoNotApply) {
  const auto& w = workcell();
  auto rejects = [&](const ConstrainedPlanOptions& o, const std::string& name) {
    try {
      ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
      ADD_FAILURE() << "accepted " << name;
    } catch (const ikswitch::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find(name), std::string::npos) << e.what();
    }
  };
  ConstrainedPlanOptions o;
  o.rho = 0.3;  // projected space
  rejects(o, "rho");
  o = {};
  o.epsilon = 0.1;
  rejects(o, "epsilon");
  o = {};
  o.space = ConstrainedSpace::TangentBundle;
  o.separate = false;
  rejects(o, "separate");
  o = {};
  o.planner = ConstrainedPlanner::PRM;
  o.range = 0.3;
  rejects(o, "range");
  o = {};
  o.planner = ConstrainedPlanner::KPIECE1;
  o.partial_extension = true;
  rejects(o, "partial_extension");
  o = {};
  o.projection_cell_size = 0.1;  // RRTConnect
  rejects(o, "projection_cell_size");
  o = {};
  o.simplify_time = 1.0;  // without simplify
  rejects(o, "simplify_time");
  o = {};
  o.lambda = 1.0;
  rejects(o, "lambda");
  o = {};
  o.delta = 1.0;
  rejects(o, "delta");
  o = {};
  o.space = ConstrainedSpace::Atlas;
  o.exploration = 1.0;
  rejects(o, "exploration");
  o.exploration.reset();
  o.alpha = 2.0;
  rejects(o, "alpha");
}

TEST(ConstrainedPlanner, ParsesNames) {
  EXPECT_EQ(ikswitch::parseConstrainedSpace("TB"), ConstrainedSpace::TangentBundle);
  EXPECT_EQ(ikswitch::parseConstrainedSpace("atlas"), ConstrainedSpace::Atlas);
  EXPECT_EQ(ikswitch::parseConstrainedSpace("Projected"), ConstrainedSpace::Projected);
  EXPECT_EQ(ikswitch::parseConstrainedPlanner("kpiece1"), ConstrainedPlanner::KPIECE1);
  EXPECT_EQ(ikswitch::parseConstrainedPlanner("LazyPRM"), ConstrainedPlanner::LazyPRM);
  EXPECT_THROW(ikswitch::parseConstrainedSpace("manifold"), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::parseConstrainedPlanner("RRT*"), ikswitch::InvalidInput);
  for (auto s : {ConstrainedSpace::Projected, ConstrainedSpace::Atlas, ConstrainedSpace::TangentBundle})
    EXPECT_EQ(ikswitch::parseConstrainedSpace(ikswitch::constrainedSpaceName(s)), s);
}

TEST(ConstrainedPlanner, RejectsInvalidQueries) {
  const auto& w = workcell();
  // The right arm off its grasp.
  CompositeConfig bad = w.start;
  bad.q[1][0] += 0.2;
  EXPECT_THROW(ikswitch::planConstrained(w.system, bad, w.start), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::planConstrained(w.system, w.start, bad), ikswitch::InvalidInput);
  // The object pose not the one the arms hold.
  CompositeConfig moved = w.start;
  moved.object = test::translation(0.01, 0, 0) * moved.object;
  EXPECT_THROW(ikswitch::planConstrained(w.system, moved, w.start), ikswitch::InvalidInput);
  // Wrong shape, null system, no goal.
  CompositeConfig one_arm = w.start;
  one_arm.q.pop_back();
  EXPECT_THROW(ikswitch::planConstrained(w.system, one_arm, w.start), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::planConstrained(nullptr, w.start, w.start), ikswitch::InvalidInput);
  EXPECT_THROW(ikswitch::planConstrained(w.system, w.start, std::vector<CompositeConfig>{}), ikswitch::InvalidInput);
  // A start holding the object inside the table.
  Pose low = startObject();
  low.translation().z() = 0.005;
  const auto l = w.system->arm(0).ik(w.system->tcpTarget(0, low));
  const auto r = w.system->arm(1).ik(w.system->tcpTarget(1, low));
  ASSERT_FALSE(l.empty() || r.empty());
  const CompositeConfig in_table{{l.front(), r.front()}, low};
  try {
    ikswitch::planConstrained(w.system, in_table, w.start);
    ADD_FAILURE() << "a start in collision was accepted";
  } catch (const ikswitch::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("collision"), std::string::npos) << e.what();
  }
  try {
    ikswitch::planConstrained(w.system, bad, w.start);
    ADD_FAILURE() << "a start off the grasps was accepted";
  } catch (const ikswitch::InvalidInput& e) {
    EXPECT_NE(std::string(e.what()).find("start"), std::string::npos) << e.what();
    EXPECT_NE(std::string(e.what()).find("grasp"), std::string::npos) << e.what();
  }
}

// time_parameterize: the path handed on as one geometric transfer for the timing stage,
// the same configurations as the path.
TEST(ConstrainedPlanner, ReturnsThePathAsATransferToTime) {
  const auto& w = workcell();
  ConstrainedPlanOptions o;
  o.range = 0.3;
  o.partial_extension = true;
  o.timeout = 20 * kSlowdown;
  const auto untimed = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
  ASSERT_TRUE(untimed.success) << untimed.status;
  EXPECT_TRUE(untimed.plan.segments.empty());
  o.time_parameterize = true;
  const auto res = ikswitch::planConstrained(w.system, w.start, trackedGoal(), o);
  ASSERT_TRUE(res.success) << res.status;
  ASSERT_EQ(res.plan.segments.size(), 1u);
  const auto& seg = res.plan.segments[0];
  EXPECT_EQ(seg.kind, ikswitch::PlanSegment::Kind::Transfer);
  ASSERT_EQ(seg.configs.size(), res.path.size());
  for (std::size_t k = 0; k < seg.configs.size(); ++k)
    for (int i = 0; i < 2; ++i) ASSERT_EQ(seg.configs[k].q[i], res.path[k].q[i]) << "waypoint " << k;
  EXPECT_NE(res.configuration.find("time_parameterize=1"), std::string::npos);
}
