// Post-processing of a geometric plan (post_processing.hpp) on the L-shape cell:
// merged transfers, and shortcuts that keep the ends, hold the grasps, shorten
// the joint path of a detour, and leave a transfer that is one straight object
// motion already as it is.
#include <gtest/gtest.h>

#include <ikswitch/stage1/closed_chain_path.hpp>
#include <ikswitch/timing/post_processing.hpp>

#include <random>

#include "../lshape_fixture.hpp"

using ikswitch::CompositeConfig;
using ikswitch::PlanSegment;
using ikswitch::Pose;
using test::LShape;

namespace {

double jointLength(const std::vector<CompositeConfig>& cs) {
  double L = 0;
  for (size_t k = 1; k < cs.size(); ++k)
    for (size_t a = 0; a < cs[k].q.size(); ++a) L += (cs[k].q[a] - cs[k - 1].q[a]).norm();
  return L;
}

bool same(const CompositeConfig& a, const CompositeConfig& b) {
  if (a.object.matrix() != b.object.matrix()) return false;
  for (size_t i = 0; i < a.q.size(); ++i)
    if (a.q[i] != b.q[i]) return false;
  return true;
}

// A transfer tracked from the start through `via` poses.
std::vector<CompositeConfig> tracked(const LShape& L, const ikswitch::ClosedChainTracker& tracker,
                                     ikswitch::TrackerWorkspace& ws, const std::vector<Pose>& via) {
  std::vector<CompositeConfig> cs{L.start};
  for (const Pose& T : via) {
    const auto r = tracker.track(ws, cs.back(), T, false);
    EXPECT_EQ(r.status, ikswitch::TrackStatus::Reached) << r.reason;
    cs.insert(cs.end(), r.waypoints.begin(), r.waypoints.end());
  }
  return cs;
}

PlanSegment transfer(std::vector<CompositeConfig> cs) {
  PlanSegment s;
  s.kind = PlanSegment::Kind::Transfer;
  s.configs = std::move(cs);
  return s;
}

}  // namespace

TEST(PostProcessing, ShortcutsShortenADetourAndKeepItsEndsAndGrasps) {
  const LShape L;
  const ikswitch::ClosedChainTracker tracker(L.system);
  ikswitch::TrackerWorkspace ws(*L.system);
  // A detour through two poses off the line to the last one.
  const auto detour = tracked(L, tracker, ws, {LShape::pose(0.30, -0.05, 0.22, 0.3),
                                               LShape::pose(0.25, 0.005, 0.20, -0.3),
                                               LShape::pose(0.28, 0.05, 0.20, 0.25)});
  std::vector<PlanSegment> plan{transfer(detour)};
  std::mt19937_64 rng(3);
  ikswitch::shortcutTransfers(plan, tracker, ws, rng, 30, {});
  const auto& cs = plan[0].configs;
  EXPECT_TRUE(same(cs.front(), detour.front()));
  EXPECT_TRUE(same(cs.back(), detour.back()));
  EXPECT_LT(jointLength(cs), 0.8 * jointLength(detour));
  ikswitch::CollisionWorkspace cws(L.system->world());
  for (const auto& c : cs) {
    const auto r = L.system->graspResidual(c);
    EXPECT_LT(r.position, 1e-4);
    EXPECT_LT(r.rotation, 1e-3);
    EXPECT_TRUE(L.system->isValid(cws, c));
  }
}

TEST(PostProcessing, AStraightTransferIsLeftAsItIs) {
  // One tracked line (the object on one straight SE(3) motion): every shortcut
  // would be the same motion, so none replaces its waypoints.
  const LShape L;
  const ikswitch::ClosedChainTracker tracker(L.system);
  ikswitch::TrackerWorkspace ws(*L.system);
  const auto line = tracked(L, tracker, ws, {LShape::pose(0.30, -0.05, 0.22, 0.3)});
  ASSERT_GT(line.size(), 10u);
  std::vector<PlanSegment> plan{transfer(line)};
  std::mt19937_64 rng(5);
  ikswitch::shortcutTransfers(plan, tracker, ws, rng, 200, {});
  ASSERT_EQ(plan[0].configs.size(), line.size());
  for (size_t k = 0; k < line.size(); ++k) EXPECT_TRUE(same(plan[0].configs[k], line[k])) << k;
}

TEST(PostProcessing, MergeTransfersJoinsConsecutiveOnes) {
  const LShape L;
  const ikswitch::ClosedChainTracker tracker(L.system);
  ikswitch::TrackerWorkspace ws(*L.system);
  const auto a = tracked(L, tracker, ws, {LShape::pose(0.30, -0.05, 0.22, 0.3)});
  auto b = tracker.track(ws, a.back(), LShape::pose(0.25, 0.005, 0.20, -0.3), false);
  ASSERT_EQ(b.status, ikswitch::TrackStatus::Reached);
  std::vector<CompositeConfig> bc{a.back()};
  bc.insert(bc.end(), b.waypoints.begin(), b.waypoints.end());
  const auto merged = ikswitch::mergeTransfers({transfer(a), transfer(bc)});
  ASSERT_EQ(merged.size(), 1u);
  EXPECT_EQ(merged[0].configs.size(), a.size() + bc.size() - 1);
  EXPECT_TRUE(same(merged[0].configs.back(), bc.back()));
}
