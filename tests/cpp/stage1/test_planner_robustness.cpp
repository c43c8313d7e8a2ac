// The IK-switch planner where stage 2 keeps failing (the L-shape workcell with
// settings no IK switch can be planned with): failed switch families are not
// tried again, stage 1 gets its share of iterations after a failure, and a
// query with a switch-free path is solved with a high switch limit.
#include <gtest/gtest.h>

#include <ikswitch/stage1/ikswitch_planner.hpp>
#include <ikswitch/planning.hpp>
#include <ompl/geometric/SimpleSetup.h>

#include <algorithm>
#include <functional>

#include "../lshape_fixture.hpp"
#include "../test_common.hpp"

using ikswitch::CompositeConfig;
using ikswitch::IKSwitchPlanner;
using ikswitch::Pose;
using ikswitch::SwitchRequest;
using test::LShape;

namespace {

// The L-shape workcell without support surfaces: no placement exists, so every
// IK switch fails in stage 2, at once.
std::shared_ptr<ikswitch::ClosedChainSystem> withoutSupports(const LShape& L) {
  std::vector<ikswitch::Arm> arms = L.system->arms();
  std::vector<Pose> grasps;
  for (int i = 0; i < L.system->numArms(); ++i) grasps.push_back(L.system->grasp(i));
  ikswitch::CollisionWorldOptions o;
  o.arm_names = L.system->armNames();
  return std::make_shared<ikswitch::ClosedChainSystem>(
      arms, L.system->object(), grasps,
      std::vector<std::pair<ikswitch::RigidBody, Pose>>{
          {ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}},
      std::vector<ikswitch::SupportSurface>{}, o);
}

struct Setup {
  std::shared_ptr<ompl::geometric::SimpleSetup> ss;
  std::shared_ptr<IKSwitchPlanner> planner;
};

Setup plannerFor(const std::shared_ptr<ikswitch::ClosedChainSystem>& system, const CompositeConfig& start,
                 const Pose& goal, const ikswitch::SamplingBox& box, int max_regrasps, std::uint64_t seed) {
  Setup s;
  auto space = std::make_shared<ikswitch::CompositeStateSpace>(system, box);
  s.ss = std::make_shared<ompl::geometric::SimpleSetup>(space);
  s.ss->getSpaceInformation()->setStateValidityChecker(
      std::make_shared<ikswitch::CompositeValidityChecker>(s.ss->getSpaceInformation()));
  ompl::base::ScopedState<> st(space);
  space->toState(start, st.get());
  s.ss->setStartState(st);
  s.ss->setGoal(std::make_shared<ikswitch::ObjectPoseGoal>(s.ss->getSpaceInformation(), goal));
  s.planner = std::make_shared<IKSwitchPlanner>(s.ss->getSpaceInformation());
  s.planner->setMaxRegrasps(max_regrasps);
  s.planner->setRange(0.3);
  s.planner->setSeed(seed);
  s.ss->setPlanner(s.planner);
  return s;
}

// Stops after `n` polls: a budget that does not depend on the machine's speed
// (no transit is planned here, so the polls are those of the search loop).
ompl::base::PlannerTerminationCondition afterPolls(int n) {
  auto count = std::make_shared<int>(0);
  return ompl::base::PlannerTerminationCondition([count, n] { return ++*count > n; });
}

// Max-norm joint distance over all arms.
double jointDistance(const CompositeConfig& a, const CompositeConfig& b) {
  double d = 0;
  for (size_t i = 0; i < a.q.size(); ++i) d = std::max(d, (a.q[i] - b.q[i]).cwiseAbs().maxCoeff());
  return d;
}

// The test's own grouping of requests into families (the first request of a
// group is its representative): same arms, before and after within `tol`, in
// either direction.
bool sameFamily(const SwitchRequest& r, const SwitchRequest& f, double tol) {
  auto a = r.arms, b = f.arms;
  std::sort(a.begin(), a.end());
  std::sort(b.begin(), b.end());
  if (a != b) return false;
  return (jointDistance(r.before, f.before) <= tol && jointDistance(r.after, f.after) <= tol) ||
         (jointDistance(r.before, f.after) <= tol && jointDistance(r.after, f.before) <= tol);
}

// The largest number of failed stage-2 attempts in one family, grouping the
// attempts greedily in order (as a family is founded by its first failure).
int mostFailuresInAFamily(const std::vector<IKSwitchPlanner::SwitchAttempt>& attempts, double tol) {
  std::vector<std::pair<SwitchRequest, int>> families;
  int most = 0;
  for (const auto& a : attempts) {
    if (a.planned) continue;
    auto it = std::find_if(families.begin(), families.end(),
                           [&](const auto& f) { return sameFamily(a.request, f.first, tol); });
    if (it == families.end()) {
      families.push_back({a.request, 0});
      it = families.end() - 1;
    }
    most = std::max(most, ++it->second);
  }
  return most;
}

}  // namespace

TEST(PlannerRobustness, AFailingSwitchFamilyIsNotTriedAgain) {
  const LShape L;
  const auto system = withoutSupports(L);
  const double tol = ikswitch::SwitchMemoryOptions{}.family_tolerance;
  int refused = 0, most_without_memory = 0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    // With the memory (default: a family is refused after 2 failures).
    auto s = plannerFor(system, L.start, L.goal, L.box, 2, seed);
    s.ss->setup();
    EXPECT_FALSE(s.planner->solve(afterPolls(2000)));
    const auto& attempts = s.planner->switchAttempts();
    const auto& st = s.planner->stats();
    ASSERT_GE(attempts.size(), 3u);
    for (const auto& a : attempts) EXPECT_FALSE(a.planned);
    EXPECT_LE(mostFailuresInAFamily(attempts, tol), 2) << "seed " << seed;
    // Every failure is counted: planned by stage 2, or refused as a known failure.
    EXPECT_EQ(st.stage2_failures, static_cast<int>(attempts.size()) + st.refused_paths);
    EXPECT_EQ(st.stage2_successes, 0);
    refused += st.refused_paths;
    // Without it (0: never refuse), the same families are planned again and again.
    auto off = plannerFor(system, L.start, L.goal, L.box, 2, seed);
    ikswitch::SwitchOptions o;
    o.memory.family_failures = 0;
    off.planner->setSwitchOptions(o);
    off.ss->setup();
    EXPECT_FALSE(off.planner->solve(afterPolls(2000)));
    most_without_memory = std::max(most_without_memory, mostFailuresInAFamily(off.planner->switchAttempts(), tol));
  }
  EXPECT_GT(refused, 0);              // the trees did come back to failed families
  EXPECT_GT(most_without_memory, 2);  // and without the memory stage 2 would have planned them again
}

TEST(PlannerRobustness, Stage1GetsItsShareAfterAFailedSwitch) {
  const LShape L;
  // Transits that cannot succeed (no time at all): every switch fails after
  // tracking its descents, so stage 1 owes iterations after each failure.
  const double share = 3.0;
  for (std::uint64_t seed = 1; seed <= 2; ++seed) {
    auto s = plannerFor(L.system, L.start, L.goal, L.box, 1, seed);
    ikswitch::SwitchOptions o;
    o.transit_timeout = 1e-9;
    s.planner->setSwitchOptions(o);
    s.planner->setStage1Share(share);
    s.ss->setup();
    s.planner->solve(ompl::base::timedPlannerTerminationCondition(2.0));
    const auto& attempts = s.planner->switchAttempts();
    ASSERT_GE(attempts.size(), 2u);
    int tracked_total = 0;
    for (size_t k = 1; k < attempts.size(); ++k) {
      const auto& prev = attempts[k - 1].stats;
      const int tracked = prev.path_failures + prev.transit_failures;
      tracked_total += tracked;
      // Each iteration pays one off: the next attempt comes that many iterations later at least.
      EXPECT_GE(attempts[k].iteration, attempts[k - 1].iteration + static_cast<std::uint64_t>(share * tracked))
          << "attempt " << k << ", seed " << seed;
    }
    EXPECT_GT(tracked_total, 0);
    EXPECT_GT(s.planner->stats().deferred_paths, 0);
  }
}

TEST(PlannerRobustness, ASwitchFreePathIsFoundWithAHighSwitchLimit) {
  // A goal reached from the start by tracking (so in the start's component),
  // planned with a switch limit of 4 while no IK switch can be planned (no support
  // surface): the search must keep growing the trees and find the switch-free path.
  const LShape L;
  ikswitch::ClosedChainTracker tracker(L.system);
  ikswitch::TrackerWorkspace ws(*L.system);
  auto r1 = tracker.track(ws, L.start, LShape::pose(0.30, -0.05, 0.22, 0.3), false);
  ASSERT_EQ(r1.status, ikswitch::TrackStatus::Reached) << r1.reason;
  auto r2 = tracker.track(ws, r1.waypoints.back(), LShape::pose(0.25, 0.005, 0.20, -0.3), false);
  ASSERT_EQ(r2.status, ikswitch::TrackStatus::Reached) << r2.reason;
  const Pose goal = r2.waypoints.back().object;
  const auto system = withoutSupports(L);
  for (std::uint64_t seed = 1; seed <= 5; ++seed) {
    ikswitch::PlanRequest req = L.request(goal, 4, 20.0, seed);
    req.system = system;
    const auto res = ikswitch::planIKSwitch(req);
    ASSERT_TRUE(res.success) << "seed " << seed << ": " << res.status;
    EXPECT_EQ(res.stats.regrasps, 0);
    EXPECT_EQ(res.path.switches.size(), 0u);
  }
}
