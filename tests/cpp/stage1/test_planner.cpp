// The IK-switch planner (stage 1) on the L-shape workcell: same-component
// queries solved without IK switches and re-checked from scratch here, a query
// that needs an IK switch, determinism, PlannerData and ompl::tools::Benchmark.
#include <gtest/gtest.h>

#include <ikswitch/stage1/closed_chain_path.hpp>
#include <ikswitch/core/error.hpp>
#include <ikswitch/stage1/ikswitch_planner.hpp>
#include <ikswitch/planning.hpp>
#include <ikswitch/stage2/placement.hpp>
#include <ompl/base/PlannerData.h>
#include <ompl/geometric/SimpleSetup.h>
#include <ompl/tools/benchmark/Benchmark.h>
#include <ompl/util/Console.h>

#include <random>
#include <thread>

#include "../lshape_fixture.hpp"
#include "../test_common.hpp"

using ikswitch::CompositeConfig;
using ikswitch::Pose;
using test::LShape;

namespace {

// Independent re-check of a global path: grasps, limits and collisions at every
// waypoint, continuity between pieces, the start and the goal.
void expectValidPath(const LShape& L, const ikswitch::GlobalPath& g, const Pose& goal, int max_regrasps) {
  const auto& sys = *L.system;
  ASSERT_EQ(g.transfers.size(), g.switches.size() + 1);
  EXPECT_LE(static_cast<int>(g.switches.size()), max_regrasps);
  ikswitch::CollisionWorkspace ws(sys.world());
  auto check = [&](const CompositeConfig& c) {
    const auto r = sys.graspResidual(c);
    EXPECT_LE(r.position, 1e-4);
    EXPECT_LE(r.rotation, 1e-3);
    EXPECT_TRUE(sys.isValid(ws, c));
  };
  for (size_t k = 0; k < g.transfers.size(); ++k) {
    ASSERT_FALSE(g.transfers[k].empty());
    for (const auto& c : g.transfers[k]) check(c);
    if (k < g.switches.size()) {
      const auto& rg = g.switches[k];
      EXPECT_TRUE((g.transfers[k].back().object.matrix() - rg.before.object.matrix()).isZero(1e-9));
      for (int i = 0; i < sys.numArms(); ++i) {
        EXPECT_TRUE((g.transfers[k].back().q[i] - rg.before.q[i]).isZero(1e-9));
        EXPECT_TRUE((g.transfers[k + 1].front().q[i] - rg.after.q[i]).isZero(1e-9));
        const bool listed = std::find(rg.arms.begin(), rg.arms.end(), i) != rg.arms.end();
        if (!listed) EXPECT_TRUE((rg.before.q[i] - rg.after.q[i]).isZero(1e-12));
      }
      check(rg.after);
    }
  }
  for (int i = 0; i < sys.numArms(); ++i) EXPECT_TRUE((g.transfers.front().front().q[i] - L.start.q[i]).isZero(1e-12));
  EXPECT_LT(ikswitch::se3Distance(g.transfers.back().back().object, goal, 1.0), 1e-6);
}

}  // namespace

TEST(Planner, SolvesSameComponentQueriesWithoutIkSwitches) {
  const LShape L;
  // Goals reached by tracking from the start through an intermediate pose: in the start's component.
  ikswitch::ClosedChainTracker tracker(L.system);
  ikswitch::TrackerWorkspace ws(*L.system);
  for (const auto& [via, to] : std::vector<std::pair<Pose, Pose>>{
           {LShape::pose(0.30, -0.05, 0.22, 0.3), LShape::pose(0.25, 0.005, 0.20, -0.3)},
           {LShape::pose(0.33, 0.0, 0.25, -0.2), LShape::pose(0.28, 0.05, 0.20, 0.25)}}) {
    auto r1 = tracker.track(ws, L.start, via, false);
    ASSERT_EQ(r1.status, ikswitch::TrackStatus::Reached) << r1.reason;
    auto r2 = tracker.track(ws, r1.waypoints.back(), to, false);
    ASSERT_EQ(r2.status, ikswitch::TrackStatus::Reached) << r2.reason;
    const Pose goal = r2.waypoints.back().object;
    const auto res = ikswitch::planIKSwitch(L.request(goal, 0, 10.0));
    ASSERT_TRUE(res.success) << res.status;
    EXPECT_EQ(res.stats.regrasps, 0);
    expectValidPath(L, res.path, goal, 0);
  }
}

TEST(Planner, TheReferenceTransportNeedsAnIkSwitch) {
  const LShape L;
  const auto none = ikswitch::planIKSwitch(L.request(L.goal, 0, 2.0));
  EXPECT_FALSE(none.success);
  EXPECT_NE(none.status.find("timeout"), std::string::npos) << none.status;
  for (std::uint64_t seed = 1; seed <= 3; ++seed) {
    const auto one = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, seed));
    ASSERT_TRUE(one.success) << one.status;
    EXPECT_EQ(one.stats.regrasps, 1);
    expectValidPath(L, one.path, L.goal, 1);
    // Stage 2 turned the switch into a release, a transit and a grasp of the
    // switching arm on a support, between closed-chain transfers.
    const auto& segs = one.plan.segments;
    ASSERT_GE(segs.size(), 5u);
    EXPECT_EQ(segs.front().kind, ikswitch::PlanSegment::Kind::Transfer);
    EXPECT_EQ(segs.back().kind, ikswitch::PlanSegment::Kind::Transfer);
    const std::vector<int>& board = L.system->supportBodies(0);
    const auto hull = ikswitch::computeConvexHull(L.system->object());
    int releases = 0, touching = 0;
    ikswitch::CollisionWorkspace ws(L.system->world());
    for (size_t k = 0; k < segs.size(); ++k) {
      ASSERT_FALSE(segs[k].configs.empty());
      if (k + 1 < segs.size()) {  // each segment starts where the previous one ends
        const auto &a = segs[k].configs.back(), &b = segs[k + 1].configs.front();
        EXPECT_LT((a.object.matrix() - b.object.matrix()).cwiseAbs().maxCoeff(), 1e-12) << k;
        for (size_t i = 0; i < a.q.size(); ++i) EXPECT_LT((a.q[i] - b.q[i]).cwiseAbs().maxCoeff(), 1e-12) << k;
      }
      // The clearance everywhere, but between the object and the board near a placement:
      // a waypoint that is closer than the clearance to something is clear of everything
      // but the board, with the object's lowest point within the clearance + 1 mm of it.
      ikswitch::CollisionQuery q;
      q.holding.assign(2, true);
      if (segs[k].arm >= 0) q.holding[segs[k].arm] = false;
      for (const auto& c : segs[k].configs) {
        EXPECT_TRUE(L.system->arm(0).withinLimits(c.q[0]) && L.system->arm(1).withinLimits(c.q[1]));
        if (!L.system->world().inCollision(ws, c.q, &c.object, q)) continue;
        ++touching;
        ikswitch::CollisionQuery resting = q;
        resting.resting_on = board;
        EXPECT_FALSE(L.system->world().inCollision(ws, c.q, &c.object, resting)) << "segment " << k;
        double lowest = 1e9;
        for (const auto& v : hull.vertices)
          lowest = std::min(lowest, (c.object * v).z());
        EXPECT_LT(lowest, test::kClearance + 0.001 + 1e-6) << "segment " << k;
        EXPECT_GT(lowest, -1e-6) << "segment " << k;
      }
      if (segs[k].kind != ikswitch::PlanSegment::Kind::Release) continue;
      ++releases;
      EXPECT_TRUE(segs[k].equilibrium.feasible);
      EXPECT_FALSE(segs[k].contacts.empty());
      ASSERT_LT(k + 2, segs.size());
      EXPECT_EQ(segs[k + 1].kind, ikswitch::PlanSegment::Kind::Transit);
      EXPECT_EQ(segs[k + 2].kind, ikswitch::PlanSegment::Kind::Grasp);
      EXPECT_EQ(segs[k + 1].arm, segs[k].arm);
      // The object rests on the board (z = 0) during the switch: its lowest contact is on it.
      for (const auto& c : segs[k].contacts) EXPECT_NEAR(c.point.z(), 0.0, 1e-6);
    }
    EXPECT_EQ(releases, 1);
    EXPECT_GT(touching, 0);  // the object rests on the board from the end of the descent
  }
}

TEST(Planner, EndsAtTheDesignatedGoalConfiguration) {
  const LShape L;
  ikswitch::CollisionWorkspace ws(L.system->world());
  const auto combos = L.system->ikCombinations(ws, L.goal, L.start.q);
  ASSERT_GE(combos.size(), 2u);
  // Designate the second-closest goal combination: the plan must end in it.
  auto req = L.request(L.goal, 1, 10.0, 2);
  req.goal_configurations = {combos[1]};
  const auto res = ikswitch::planIKSwitch(req);
  ASSERT_TRUE(res.success) << res.status;
  expectValidPath(L, res.path, L.goal, 1);
  for (int i = 0; i < L.system->numArms(); ++i)
    EXPECT_LT((res.path.transfers.back().back().q[i] - combos[1].q[i]).cwiseAbs().maxCoeff(), 1e-6);
  EXPECT_EQ(res.stats.goal_configs, 1);
  // A designated configuration that does not hold the object at the goal pose is bad input.
  auto bad = L.request(L.goal, 1, 1.0);
  bad.goal_configurations = {L.start};
  EXPECT_THROW(ikswitch::planIKSwitch(bad), ikswitch::InvalidInput);
}

TEST(Planner, OneSeedOneResult) {
  const LShape L;
  const auto a = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, 7));
  const auto b = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, 7));
  ASSERT_TRUE(a.success && b.success);
  ASSERT_EQ(a.path.transfers.size(), b.path.transfers.size());
  for (size_t k = 0; k < a.path.transfers.size(); ++k) {
    ASSERT_EQ(a.path.transfers[k].size(), b.path.transfers[k].size());
    for (size_t j = 0; j < a.path.transfers[k].size(); ++j)
      EXPECT_TRUE(a.path.transfers[k][j].object.matrix() == b.path.transfers[k][j].object.matrix());
  }
  EXPECT_EQ(a.stats.iterations, b.stats.iterations);
}

// Two planners in two threads: the same plans as one after the other (the
// planner state is per call; under the sanitizer build this also runs them
// concurrently through ASan), and OMPL's process-wide log level is the
// caller's again once both are done.
TEST(Planner, ConcurrentPlansMatchSerialOnesAndRestoreTheLogLevel) {
  const LShape L;
  ompl::msg::setLogLevel(ompl::msg::LOG_INFO);
  const auto a = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, 3));
  const auto b = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, 4));
  ASSERT_TRUE(a.success && b.success);
  ikswitch::PlanResult ca, cb;
  std::thread ta([&] { ca = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, 3)); });
  std::thread tb([&] { cb = ikswitch::planIKSwitch(L.request(L.goal, 1, 10.0, 4)); });
  ta.join();
  tb.join();
  EXPECT_EQ(ompl::msg::getLogLevel(), ompl::msg::LOG_INFO);
  for (const auto* p : {&a, &b}) {
    const auto& c = p == &a ? ca : cb;
    ASSERT_TRUE(c.success);
    EXPECT_EQ(c.stats.iterations, p->stats.iterations);
    ASSERT_EQ(c.plan.segments.size(), p->plan.segments.size());
    for (size_t k = 0; k < c.plan.segments.size(); ++k) {
      ASSERT_EQ(c.plan.segments[k].configs.size(), p->plan.segments[k].configs.size());
      for (size_t j = 0; j < c.plan.segments[k].configs.size(); ++j)
        for (size_t i = 0; i < c.plan.segments[k].configs[j].q.size(); ++i)
          EXPECT_TRUE(c.plan.segments[k].configs[j].q[i] == p->plan.segments[k].configs[j].q[i]);
    }
  }
}

TEST(Planner, BadRequestsAreErrorsAndBadQueriesAreResults) {
  const LShape L;
  auto r = L.request(L.goal, 1, 1.0);
  r.timeout = -1;
  EXPECT_THROW(ikswitch::planIKSwitch(r), ikswitch::InvalidInput);
  r = L.request(L.goal, 1, 1.0);
  r.start.q[0][1] += 0.2;  // the left arm no longer holds its grasp
  const auto res = ikswitch::planIKSwitch(r);
  EXPECT_FALSE(res.success);
  EXPECT_NE(res.status.find("invalid start"), std::string::npos) << res.status;
  const auto far = ikswitch::planIKSwitch(L.request(LShape::pose(2.0, 0, 0.5, 0), 1, 1.0));
  EXPECT_FALSE(far.success);
  EXPECT_NE(far.status.find("invalid goal"), std::string::npos) << far.status;
}

TEST(Planner, WorksWithOmplPlannerDataAndBenchmark) {
  const LShape L;
  auto space = std::make_shared<ikswitch::CompositeStateSpace>(L.system, L.box);
  ompl::geometric::SimpleSetup ss(space);
  ss.getSpaceInformation()->setStateValidityChecker(
      std::make_shared<ikswitch::CompositeValidityChecker>(ss.getSpaceInformation()));
  ompl::base::ScopedState<> start(space);
  space->toState(L.start, start.get());
  ss.setStartState(start);
  ss.setGoal(std::make_shared<ikswitch::ObjectPoseGoal>(ss.getSpaceInformation(), L.goal));
  auto planner = std::make_shared<ikswitch::IKSwitchPlanner>(ss.getSpaceInformation());
  planner->params().setParam("max_regrasps", "1");
  planner->params().setParam("range", "0.3");
  EXPECT_EQ(planner->getMaxRegrasps(), 1);
  ss.setPlanner(planner);
  ASSERT_EQ(ss.solve(10.0), ompl::base::PlannerStatus::EXACT_SOLUTION);
  // Every state valid by the CompositeValidityChecker (grasps, limits, collisions). (Not
  // PathGeometric::check(): its straight-line motions between states leave the manifold.)
  const auto& path = ss.getSolutionPath();
  ASSERT_GT(path.getStateCount(), 2u);
  for (size_t k = 0; k < path.getStateCount(); ++k) EXPECT_TRUE(ss.getStateValidityChecker()->isValid(path.getState(k)));
  ompl::base::PlannerData pd(ss.getSpaceInformation());
  ss.getPlannerData(pd);
  EXPECT_GE(pd.numStartVertices(), 1u);
  EXPECT_GE(pd.numGoalVertices(), 1u);
  EXPECT_EQ(pd.numEdges() + pd.numStartVertices() + pd.numGoalVertices(), pd.numVertices());

  ompl::tools::Benchmark bench(ss, "lshape");
  bench.addPlanner(std::make_shared<ikswitch::IKSwitchPlanner>(ss.getSpaceInformation()));
  ompl::tools::Benchmark::Request req(5.0, 10000.0, 3, 0.5, false, false, false);
  bench.benchmark(req);
  const auto& exp = bench.getRecordedExperimentData();
  ASSERT_EQ(exp.planners.size(), 1u);
  EXPECT_EQ(exp.planners[0].runs.size(), 3u);
}

// limit_margin: "a joint this close to a limit counts as at the limit". Tracking from
// the start towards random poses (many of them into joint limits), every waypoint keeps
// at least that far from every limit, also when its differential-IK step converged
// inside the margin; a track stopped at a limit says so.
TEST(Planner, TrackedWaypointsKeepTheLimitMargin) {
  const LShape L;
  const ikswitch::ClosedChainTracker tracker(L.system);
  ikswitch::TrackerWorkspace ws(*L.system);
  const double margin = tracker.options().limit_margin;
  std::mt19937_64 rng(7);
  std::normal_distribution<double> g(0.0, 1.0);
  int waypoints = 0, at_limit = 0;
  double least = 1e9;
  for (int k = 0; k < 300; ++k) {
    Pose target = L.start.object;
    const Eigen::Vector3d w(g(rng), g(rng), g(rng));
    target.linear() = Eigen::AngleAxisd(0.8 * g(rng), w.normalized()).toRotationMatrix() * target.linear();
    target.translation() += 0.15 * Eigen::Vector3d(g(rng), g(rng), 0.5 * std::abs(g(rng)));
    const auto r = tracker.track(ws, L.start, target, false);
    if (r.reason.find("joint limit") != std::string::npos) ++at_limit;
    for (const auto& c : r.waypoints) {
      ++waypoints;
      for (int i = 0; i < 2; ++i) {
        const auto& arm = L.system->arm(i);
        for (int j = 0; j < arm.dof(); ++j)
          least = std::min({least, c.q[i][j] - arm.lower()[j], arm.upper()[j] - c.q[i][j]});
      }
    }
  }
  EXPECT_GT(waypoints, 1000);
  EXPECT_GT(at_limit, 10);  // the test reaches limits
  EXPECT_GE(least, margin);
  EXPECT_LT(least, 2 * margin);  // and comes close to them
}
