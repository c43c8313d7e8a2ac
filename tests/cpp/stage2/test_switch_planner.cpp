// Stage 2 on its own: IK switches planned by SwitchPlanner::planAtPlacement from
// given configurations at a given placement of the L-shape on the board, checked
// against independent computations (forward kinematics for the grasps, the
// Newton-Euler balance and the friction cones for the equilibrium, full collision
// checks for the transits); the failure statuses; reversedSwitch.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/stage2/placement.hpp>
#include <ikswitch/stage2/switch_planner.hpp>

#include <algorithm>
#include <random>

#include "../lshape_fixture.hpp"

using ikswitch::CollisionQuery;
using ikswitch::CompositeConfig;
using ikswitch::EquilibriumResult;
using ikswitch::Placement;
using ikswitch::PlanSegment;
using ikswitch::Pose;
using ikswitch::SwitchOptions;
using ikswitch::SwitchPlanner;
using ikswitch::SwitchRequest;
using ikswitch::SwitchStats;
using ikswitch::SwitchStatus;
using Kind = ikswitch::PlanSegment::Kind;
using Eigen::Vector3d;

namespace {

bool same(const CompositeConfig& a, const CompositeConfig& b) {
  if (a.object.matrix() != b.object.matrix() || a.q.size() != b.q.size()) return false;
  for (size_t i = 0; i < a.q.size(); ++i)
    if (a.q[i] != b.q[i]) return false;
  return true;
}

// Contact only (clearance 0): at the reference tasks' 3 mm no placement at the start
// pose works, because the fingers of the grasps from above come within 2 mm of the
// board whenever the L lies on it or tilts a little (see TheClearanceKeepsTheFingers...).
struct Stage2 {
  test::LShape L{0.0};
  std::shared_ptr<const ikswitch::ClosedChainTracker> tracker;
  ikswitch::TrackerWorkspace ws;
  std::vector<Placement> placements;  // at the start pose: face, edge, vertex contact

  Stage2() : tracker(std::make_shared<ikswitch::ClosedChainTracker>(L.system)), ws(*L.system) {
    std::mt19937_64 rng(1);
    ikswitch::PlacementOptions o;
    o.lateral_samples = 1;
    placements = ikswitch::placementCandidates(ikswitch::computeConvexHull(L.system->object()), L.start.object,
                                               L.system->supports(), rng, o);
  }
  const Placement& placement(Placement::Contact type) const {
    for (const auto& p : placements)
      if (p.type == type) return p;
    throw std::runtime_error("no placement of that type");
  }
  // The start with `arms` moved to their other valid IK solution of largest IK score.
  SwitchRequest request(const std::vector<int>& arms) {
    const auto& sys = *L.system;
    CompositeConfig after = L.start;
    for (int a : arms) {
      double best = -1;
      for (const auto& s : sys.arm(a).ik(sys.tcpTarget(a, L.start.object))) {
        CompositeConfig c = after;
        c.q[a] = s;
        if ((s - L.start.q[a]).cwiseAbs().maxCoeff() < 1e-3 || !sys.isValid(ws.collision, c)) continue;
        if (sys.arm(a).ikScore(s) > best) {
          best = sys.arm(a).ikScore(s);
          after.q[a] = s;
        }
      }
    }
    return SwitchRequest{arms, L.start, after};
  }
};

// Arm i's TCP by forward kinematics is at its grasp of the object.
void expectHolds(const ikswitch::ClosedChainSystem& sys, const CompositeConfig& c, int i) {
  const Pose tcp = sys.arm(i).fk(c.q[i]);
  const Pose want = c.object * sys.grasp(i);
  EXPECT_LT((tcp.translation() - want.translation()).norm(), 1e-4) << "arm " << i;
  EXPECT_LT(ikswitch::rotationAngle(tcp.linear(), want.linear()), 1e-3) << "arm " << i;
}

// The release's forces, recomputed: they balance gravity (force and moment about
// the COM), the support forces lie in their friction cones, each finger point
// presses with half the grip force and its tangential force stays in its
// friction circle, the grip within its bound.
void expectBalanced(const ikswitch::ClosedChainSystem& sys, const SwitchPlanner& sp, const PlanSegment& release) {
  const EquilibriumResult& eq = release.equilibrium;
  ASSERT_TRUE(eq.feasible) << eq.reason;
  const CompositeConfig& c = release.configs.front();
  const double m = sys.object().mass, g = 9.81;
  const Vector3d com = c.object * sys.object().com;
  ASSERT_EQ(eq.support_forces.size(), release.contacts.size());
  Vector3d F = Vector3d(0, 0, -m * g), M = Vector3d::Zero();
  for (size_t k = 0; k < release.contacts.size(); ++k) {
    const auto& ct = release.contacts[k];
    const Vector3d& f = eq.support_forces[k];
    F += f;
    M += (ct.point - com).cross(f);
    const double fn = f.dot(ct.normal);
    EXPECT_GE(fn, -1e-9);
    EXPECT_LE((f - fn * ct.normal).norm(), ct.friction * fn + 1e-6);
  }
  const auto& o = sp.options();
  std::vector<int> holding;
  for (int i = 0; i < sys.numArms(); ++i)
    if (i != release.arm) holding.push_back(i);
  ASSERT_EQ(eq.finger_forces.size(), 4 * holding.size());
  ASSERT_EQ(eq.grip_forces.size(), holding.size());
  for (size_t h = 0; h < holding.size(); ++h) {
    const Pose tcp = sys.arm(holding[h]).fk(c.q[holding[h]]);  // the fingers where the arm is
    const Vector3d x = tcp.linear().col(0), y = tcp.linear().col(1), p = tcp.translation();
    const double w = sp.graspHalfWidths()[holding[h]], s = eq.grip_forces[h];
    EXPECT_GE(s, -1e-9);
    EXPECT_LE(s, o.max_grip_force + 1e-9);
    int k = 0;
    for (double side : {1.0, -1.0})
      for (double along : {1.0, -1.0}) {
        const Vector3d point = p + side * w * y + along * sp.padHalfLengths()[holding[h]] * x, normal = -side * y;
        const Vector3d& f = eq.finger_forces[4 * h + k++];
        F += f;
        M += (point - com).cross(f);
        EXPECT_NEAR(f.dot(normal), s / 2, 1e-6);
        EXPECT_LE((f - f.dot(normal) * normal).norm(), o.finger_friction * s / 2 + 1e-6);
      }
  }
  EXPECT_LT(F.norm(), 1e-5 * (1 + m * g));
  EXPECT_LT(M.norm(), 1e-5 * (1 + m * g));
}

// What any IK switch at `place` for `req` must look like.
void expectSwitch(const Stage2& S, const SwitchPlanner& sp, const SwitchRequest& req, const Placement& place,
                  const std::vector<PlanSegment>& segs) {
  const auto& sys = *S.L.system;
  ikswitch::CollisionWorkspace cws(sys.world());
  // Order: down, then release / transit / grasp of each switching arm in turn, then up.
  ASSERT_EQ(segs.size(), 2 + 3 * req.arms.size());
  EXPECT_EQ(segs.front().kind, Kind::Transfer);
  EXPECT_EQ(segs.back().kind, Kind::Transfer);
  for (size_t m = 0; m < req.arms.size(); ++m) {
    EXPECT_EQ(segs[1 + 3 * m].kind, Kind::Release);
    EXPECT_EQ(segs[2 + 3 * m].kind, Kind::Transit);
    EXPECT_EQ(segs[3 + 3 * m].kind, Kind::Grasp);
    for (int k = 1; k <= 3; ++k) EXPECT_EQ(segs[3 * m + k].arm, req.arms[m]);
  }
  // From `before` to `after`, every segment starting where the last one ended.
  EXPECT_TRUE(same(segs.front().configs.front(), req.before));
  EXPECT_TRUE(same(segs.back().configs.back(), req.after));
  for (size_t k = 0; k + 1 < segs.size(); ++k) EXPECT_TRUE(same(segs[k].configs.back(), segs[k + 1].configs.front())) << k;
  // Transfers: closed chain all along, with the clearance to everything but the
  // board's bodies near the placement (contact with those allowed); they end and
  // start at the placement.
  CollisionQuery on_board;
  on_board.resting_on = sys.supportBodies(place.support);
  for (const auto* t : {&segs.front(), &segs.back()}) {
    for (const auto& c : t->configs) {
      for (int i = 0; i < sys.numArms(); ++i) expectHolds(sys, c, i);
      EXPECT_TRUE(sys.isValid(cws, c, on_board));
    }
  }
  EXPECT_TRUE(segs.front().configs.back().object.matrix() == place.pose.matrix());
  for (size_t k = 1; k + 1 < segs.size(); ++k) {
    const PlanSegment& s = segs[k];
    const int a = s.arm;
    // The object rests at the placement; the other arms hold it, unmoved.
    for (const auto& c : s.configs) {
      EXPECT_TRUE(c.object.matrix() == place.pose.matrix());
      for (int i = 0; i < sys.numArms(); ++i) {
        if (i == a) continue;
        expectHolds(sys, c, i);
        EXPECT_TRUE(c.q[i] == s.configs.front().q[i]);
      }
    }
    if (s.kind == Kind::Release) {
      EXPECT_EQ(s.contacts.size(), place.contacts.size());
      for (size_t j = 0; j < s.contacts.size(); ++j) {
        EXPECT_TRUE(s.contacts[j].point == place.contacts[j].point);
        EXPECT_NEAR(s.contacts[j].point.z(), 0.0, 1e-6);  // on the board
      }
      expectBalanced(sys, sp, s);
      expectHolds(sys, s.configs.front(), a);
    } else if (s.kind == Kind::Transit) {
      // Only the released arm moves, within its limits and free of collisions
      // (the object resting, the other arms holding it), from one IK branch of
      // its grasp to another.
      CollisionQuery released = on_board;
      released.holding.assign(sys.numArms(), true);
      released.holding[a] = false;
      for (const auto& c : s.configs) EXPECT_TRUE(sys.isValid(cws, c, released));
      expectHolds(sys, s.configs.front(), a);
      expectHolds(sys, s.configs.back(), a);
      EXPECT_GT((s.configs.back().q[a] - s.configs.front().q[a]).cwiseAbs().maxCoeff(), 1e-3);
      EXPECT_GT(s.configs.size(), 2u);
    } else {
      ASSERT_EQ(s.configs.size(), 1u);
      expectHolds(sys, s.configs.front(), a);
    }
  }
}

}  // namespace

TEST(SwitchPlanner, OneArmAtAGivenPlacement) {
  Stage2 S;
  const SwitchPlanner sp(S.L.system, S.tracker);
  for (const auto type : {Placement::Contact::Face, Placement::Contact::Edge, Placement::Contact::Vertex}) {
    const Placement& place = S.placement(type);
    const SwitchRequest req = S.request({1});
    std::mt19937_64 rng(7);
    std::vector<PlanSegment> segs;
    SwitchStats stats;
    ASSERT_EQ(sp.planAtPlacement(S.ws, req, place, rng, {}, segs, stats), SwitchStatus::Planned);
    EXPECT_EQ(stats.placements_tried, 1);
    EXPECT_EQ(stats.equilibrium_failures + stats.path_failures + stats.transit_failures, 0);
    expectSwitch(S, sp, req, place, segs);
    // The same inputs, the same switch.
    std::mt19937_64 rng2(7);
    std::vector<PlanSegment> again;
    ASSERT_EQ(sp.planAtPlacement(S.ws, req, place, rng2, {}, again, stats), SwitchStatus::Planned);
    ASSERT_EQ(again.size(), segs.size());
    for (size_t k = 0; k < segs.size(); ++k) {
      ASSERT_EQ(again[k].configs.size(), segs[k].configs.size());
      for (size_t j = 0; j < segs[k].configs.size(); ++j) EXPECT_TRUE(same(again[k].configs[j], segs[k].configs[j]));
    }
  }
}

TEST(SwitchPlanner, BothArmsInTheRequestedOrder) {
  Stage2 S;
  const SwitchPlanner sp(S.L.system, S.tracker);
  // On an edge: the holding arm must grip (a face placement could stand alone).
  const Placement& place = S.placement(Placement::Contact::Edge);
  for (const std::vector<int>& arms : {std::vector<int>{0, 1}, std::vector<int>{1, 0}}) {
    const SwitchRequest req = S.request(arms);
    std::mt19937_64 rng(3);
    std::vector<PlanSegment> segs;
    SwitchStats stats;
    ASSERT_EQ(sp.planAtPlacement(S.ws, req, place, rng, {}, segs, stats), SwitchStatus::Planned);
    expectSwitch(S, sp, req, place, segs);
    for (size_t k : {1, 4}) EXPECT_GT(segs[k].equilibrium.grip_forces.at(0), 1.0);
    // The second arm's transit happens with the first one regrasped in its new branch.
    const int first = arms[0];
    const auto& regrasped = segs[3].configs.front().q[first];
    for (const auto& c : segs[5].configs) EXPECT_TRUE(c.q[first] == regrasped);
    EXPECT_GT((regrasped - segs[1].configs.front().q[first]).cwiseAbs().maxCoeff(), 1e-3);
  }
}

TEST(SwitchPlanner, FailuresSayWhy) {
  Stage2 S;
  const auto& sys = *S.L.system;
  const SwitchRequest req = S.request({1});
  const std::vector<PlanSegment> untouched{PlanSegment{}};
  // On a vertex the support can balance the weight only if the centre of mass is
  // right above it; here it is not (checked), and a grip of 1e-6 N cannot help
  // (with the default grip this placement works: OneArmAtAGivenPlacement).
  SwitchOptions weak;
  weak.max_grip_force = 1e-6;
  const SwitchPlanner sp_weak(S.L.system, S.tracker, weak);
  const Placement& vertex = S.placement(Placement::Contact::Vertex);
  ASSERT_EQ(vertex.contacts.size(), 1u);
  const Vector3d com = vertex.pose * sys.object().com, d = com - vertex.contacts[0].point;
  EXPECT_GT((d - d.dot(vertex.contacts[0].normal) * vertex.contacts[0].normal).norm(), 0.01);
  std::mt19937_64 rng(1);
  auto segs = untouched;
  SwitchStats stats;
  EXPECT_EQ(sp_weak.planAtPlacement(S.ws, req, vertex, rng, {}, segs, stats), SwitchStatus::NoEquilibrium);
  EXPECT_EQ(stats.equilibrium_failures, 1);
  EXPECT_EQ(segs.size(), 1u);
  // A placement out of the arms' reach: no closed-chain path down to it.
  const SwitchPlanner sp(S.L.system, S.tracker);
  Placement far = S.placement(Placement::Contact::Face);
  far.pose.translation().x() -= 1.5;
  for (auto& c : far.contacts) c.point.x() -= 1.5;
  EXPECT_EQ(sp.planAtPlacement(S.ws, req, far, rng, {}, segs, stats), SwitchStatus::NoPath);
  EXPECT_EQ(stats.path_failures, 1);
  // Asked to stop: the transit gives up.
  EXPECT_EQ(sp.planAtPlacement(S.ws, req, S.placement(Placement::Contact::Face), rng, [] { return true; }, segs, stats),
            SwitchStatus::Stopped);
  EXPECT_EQ(stats.transit_failures, 0);
  EXPECT_EQ(stats.placements_tried, 3);
  EXPECT_EQ(segs.size(), 1u);
}

TEST(SwitchPlanner, AReversedSwitchRunsFromAfterToBefore) {
  Stage2 S;
  const SwitchPlanner sp(S.L.system, S.tracker);
  const SwitchRequest req = S.request({1});
  std::mt19937_64 rng(5);
  std::vector<PlanSegment> segs;
  SwitchStats stats;
  ASSERT_EQ(sp.planAtPlacement(S.ws, req, S.placement(Placement::Contact::Face), rng, {}, segs, stats),
            SwitchStatus::Planned);
  const auto rev = ikswitch::reversedSwitch(segs);
  ASSERT_EQ(rev.size(), segs.size());
  const std::vector<Kind> kinds{Kind::Transfer, Kind::Release, Kind::Transit, Kind::Grasp, Kind::Transfer};
  for (size_t k = 0; k < rev.size(); ++k) {
    EXPECT_EQ(rev[k].kind, kinds[k]);
    const auto& orig = segs[segs.size() - 1 - k].configs;
    ASSERT_EQ(rev[k].configs.size(), orig.size());
    for (size_t j = 0; j < orig.size(); ++j) EXPECT_TRUE(same(rev[k].configs[j], orig[orig.size() - 1 - j]));
  }
  EXPECT_TRUE(same(rev.front().configs.front(), req.after));
  EXPECT_TRUE(same(rev.back().configs.back(), req.before));
  // The new release is the old grasp, with the old release's contacts and forces.
  EXPECT_EQ(rev[1].contacts.size(), segs[1].contacts.size());
  EXPECT_EQ(rev[1].equilibrium.grip_forces, segs[1].equilibrium.grip_forces);
  EXPECT_TRUE(rev[3].contacts.empty());
}

// With the reference tasks' clearance, the flat placement at the start pose is refused:
// once the L lies on the board the fingertips of the grasps from above are less than the
// clearance above it (only the object may touch its support), so no descent arrives.
TEST(SwitchPlanner, TheClearanceKeepsTheFingersOffTheSupport) {
  Stage2 S;  // contact only: the switch at the flat placement is planned
  const SwitchPlanner sp(S.L.system, S.tracker);
  const Placement& place = S.placement(Placement::Contact::Face);
  const SwitchRequest req = S.request({1});
  std::mt19937_64 rng(7);
  std::vector<PlanSegment> segs;
  SwitchStats stats;
  ASSERT_EQ(sp.planAtPlacement(S.ws, req, place, rng, {}, segs, stats), SwitchStatus::Planned);
  const CompositeConfig& placed = segs.front().configs.back();

  const test::LShape strict;  // the 3 mm clearance
  ASSERT_EQ(strict.system->world().clearance(), test::kClearance);
  const auto& world = strict.system->world();
  ikswitch::CollisionWorkspace cws(world);
  CollisionQuery resting;
  resting.resting_on = strict.system->supportBodies(place.support);
  // In contact only, the placed configuration is free (the object on the board allowed) ...
  CollisionQuery contact = resting;
  contact.clearance = 0.0;
  EXPECT_FALSE(world.inCollision(cws, placed.q, &placed.object, contact));
  // ... with the clearance, the fingers are too near the board, and nothing else is.
  std::vector<ikswitch::CollisionPairInfo> close;
  ASSERT_TRUE(world.inCollision(cws, placed.q, &placed.object, resting, &close));
  for (const auto& c : close) {
    EXPECT_EQ(c.kind, ikswitch::PairKind::ArmEnvironment) << c.a << " " << c.b;
    EXPECT_NE(c.a.find("finger"), std::string::npos) << c.a;
    EXPECT_GT(c.distance, 0.0) << c.a << " " << c.b;
    EXPECT_LT(c.distance, test::kClearance) << c.a << " " << c.b;
  }
  // So the planner with the clearance finds no path down to that placement.
  const auto tracker = std::make_shared<ikswitch::ClosedChainTracker>(strict.system);
  ikswitch::TrackerWorkspace ws(*strict.system);
  const SwitchPlanner strict_sp(strict.system, tracker);
  std::vector<PlanSegment> none;
  SwitchStats strict_stats;
  EXPECT_EQ(strict_sp.planAtPlacement(ws, SwitchRequest{req.arms, strict.start, req.after}, place, rng, {}, none,
                                      strict_stats),
            SwitchStatus::NoPath);
  EXPECT_TRUE(none.empty());
}

// The reserve of a placement's equilibrium: the planner's check is the LP with every
// friction coefficient and the grip bound divided by statics_safety_factor, and a
// placement feasible without the reserve but only at its limits is refused with it.
TEST(SwitchPlanner, EquilibriumKeepsTheStaticsReserve) {
  Stage2 S;
  const auto& sys = *S.L.system;
  for (double k : {1.0, 1.5, 3.0}) {
    ikswitch::SwitchOptions o;
    o.statics_safety_factor = k;
    const SwitchPlanner sp(S.L.system, S.tracker, o);
    for (const auto& place : S.placements) {
      std::vector<ikswitch::SupportContact> contacts = place.contacts;
      for (auto& c : contacts) c.friction /= k;
      ikswitch::GraspContactModel g;
      g.tcp = sys.tcpTarget(0, place.pose);
      g.half_width = sp.graspHalfWidths()[0];
      g.pad_half_length = sp.padHalfLengths()[0];
      g.friction = o.finger_friction / k;
      g.max_grip_force = o.max_grip_force / k;
      const auto expected = ikswitch::checkStaticEquilibrium(sys.object().mass, place.pose * sys.object().com,
                                                             contacts, {g}, o.equilibrium);
      const auto got = sp.equilibrium(place.pose, place.contacts, 1);
      ASSERT_EQ(got.feasible, expected.feasible) << k;
      if (got.feasible) EXPECT_NEAR(got.grip_forces.at(0), expected.grip_forces.at(0), 1e-9);
    }
  }
  // A reserve so large that the hand can add almost nothing: a placement is then in
  // equilibrium exactly when the object rests on its support alone, nearly without friction.
  ikswitch::SwitchOptions weak;
  weak.statics_safety_factor = 100.0;
  const SwitchPlanner weak_sp(S.L.system, S.tracker, weak);
  int held_only = 0;
  for (const auto& place : S.placements) {
    std::vector<ikswitch::SupportContact> contacts = place.contacts;
    for (auto& c : contacts) c.friction /= weak.statics_safety_factor;
    const bool alone = ikswitch::checkStaticEquilibrium(sys.object().mass, place.pose * sys.object().com, contacts, {},
                                                        weak.equilibrium)
                           .feasible;
    const bool with_hand = weak_sp.equilibrium(place.pose, place.contacts, 1).feasible;
    EXPECT_EQ(with_hand, alone);
    held_only += !alone && SwitchPlanner(S.L.system, S.tracker).equilibrium(place.pose, place.contacts, 1).feasible;
  }
  EXPECT_GT(held_only, 0);  // the default reserve accepts placements the large one refuses
  ikswitch::SwitchOptions bad;
  bad.statics_safety_factor = 0.5;
  EXPECT_THROW(SwitchPlanner bad_sp(S.L.system, S.tracker, bad), ikswitch::InvalidInput);
}

// The screening before tracking, recomputed here: the equilibrium margin is the
// grip force the holding arm has left, the reach margin the least normalised
// distance from a joint limit of the IK solutions nearest to each arm's branch;
// a placement out of reach is not worth tracking.
TEST(SwitchPlanner, ScreeningRanksPlacementsWithoutTracking) {
  Stage2 S;
  const auto& sys = *S.L.system;
  const SwitchPlanner sp(S.L.system, S.tracker);
  const SwitchRequest req = S.request({1});
  for (const auto& place : S.placements) {
    const auto screen = sp.screenPlacement(S.ws, req, place);
    ASSERT_EQ(screen.status, SwitchStatus::Planned);
    ASSERT_EQ(screen.equilibrium.size(), 1u);
    const auto eq = sp.equilibrium(place.pose, place.contacts, 1);
    ASSERT_TRUE(eq.feasible);
    // the bound the check used: the grip bound divided by the reserve
    EXPECT_NEAR(screen.equilibrium_margin,
                1.0 - eq.grip_forces.at(0) * sp.options().statics_safety_factor / sp.options().max_grip_force, 1e-9);
    double reach = 1.0;
    for (const CompositeConfig* side : {&req.before, &req.after})
      for (int i = 0; i < sys.numArms(); ++i) {
        if (side == &req.after && i != 1) continue;
        const auto& arm = sys.arm(i);
        const auto sols = arm.ik(sys.tcpTarget(i, place.pose));
        ASSERT_FALSE(sols.empty());
        size_t best = 0;
        for (size_t k = 1; k < sols.size(); ++k)
          if ((sols[k] - side->q[i]).cwiseAbs().maxCoeff() < (sols[best] - side->q[i]).cwiseAbs().maxCoeff()) best = k;
        for (int j = 0; j < arm.dof(); ++j) {
          const double lo = arm.lower()[j], hi = arm.upper()[j];
          reach = std::min(reach, 2.0 * std::min(sols[best][j] - lo, hi - sols[best][j]) / (hi - lo));
        }
      }
    EXPECT_NEAR(screen.reach_margin, reach, 1e-9);
    EXPECT_DOUBLE_EQ(screen.score(), std::min(screen.equilibrium_margin, screen.reach_margin));
  }
  // Out of reach: the arms have no IK solution there at all.
  Placement far = S.placement(Placement::Contact::Face);
  far.pose.translation().x() -= 1.5;
  for (auto& c : far.contacts) c.point.x() -= 1.5;
  EXPECT_TRUE(sys.arm(0).ik(sys.tcpTarget(0, far.pose)).empty());
  EXPECT_EQ(sp.screenPlacement(S.ws, req, far).status, SwitchStatus::Unreachable);
  // Not in equilibrium with a 1e-6 N grip on a vertex (FailuresSayWhy).
  SwitchOptions weak;
  weak.max_grip_force = 1e-6;
  const SwitchPlanner sp_weak(S.L.system, S.tracker, weak);
  EXPECT_EQ(sp_weak.screenPlacement(S.ws, req, S.placement(Placement::Contact::Vertex)).status,
            SwitchStatus::NoEquilibrium);
}

// With a memory, plan() skips the placements it knows to fail and records the
// descents and transits that do: the same failing request planned again tracks
// less, and knowledge that covers every placement means nothing is tracked.
TEST(SwitchPlanner, PlanLearnsFromFailedPlacements) {
  Stage2 S;
  const SwitchRequest req = S.request({1});
  // This request can be planned (OneArmAtAGivenPlacement): without a memory, and
  // with an empty one, plan() finds a switch.
  const SwitchPlanner sp(S.L.system, S.tracker);
  {
    std::mt19937_64 rng(11);
    SwitchStats stats;
    std::string why;
    ikswitch::SwitchMemory memory;
    EXPECT_TRUE(sp.plan(S.ws, req, rng, {}, stats, why, &memory).has_value()) << why;
    EXPECT_EQ(stats.known_failures, 0);
  }
  // A memory whose descent failure covers every placement (huge tolerances): no
  // descent is tracked, every placement that passes the screening is a known failure.
  {
    ikswitch::SwitchMemoryOptions wide;
    wide.placement_translation = 10.0;
    wide.placement_rotation = M_PI;
    wide.family_tolerance = 10.0;
    ikswitch::SwitchMemory memory(wide);
    memory.recordPlacement(req.before.object, ikswitch::PlacementFailure::Descent, req.before);
    std::mt19937_64 rng(11);
    SwitchStats stats;
    std::string why;
    EXPECT_FALSE(sp.plan(S.ws, req, rng, {}, stats, why, &memory).has_value());
    EXPECT_GT(stats.known_failures, 0);
    EXPECT_EQ(stats.path_failures + stats.transit_failures, 0);
    EXPECT_EQ(stats.known_failures + stats.equilibrium_failures + stats.reach_failures, stats.placements_tried);
    EXPECT_NE(why.find("known to fail"), std::string::npos) << why;
  }
  // Transits that cannot succeed (no time): plan() records each failed transit;
  // planning the request again skips those placements.
  {
    SwitchOptions no_time;
    no_time.transit_timeout = 1e-9;
    no_time.placement_tries = 1;  // the unperturbed pose only: the same placements in both calls
    const SwitchPlanner sp_fail(S.L.system, S.tracker, no_time);
    ikswitch::SwitchMemory memory;
    std::mt19937_64 rng(11);
    SwitchStats first, second;
    std::string why;
    EXPECT_FALSE(sp_fail.plan(S.ws, req, rng, {}, first, why, &memory).has_value());
    ASSERT_GT(first.transit_failures, 0);
    EXPECT_EQ(memory.placements(), first.transit_failures + first.path_failures);
    std::mt19937_64 rng2(11);  // the same placements again, nothing tracked
    EXPECT_FALSE(sp_fail.plan(S.ws, req, rng2, {}, second, why, &memory).has_value());
    EXPECT_EQ(second.transit_failures, 0);
    EXPECT_EQ(second.path_failures, 0);
    EXPECT_EQ(second.known_failures, first.transit_failures + first.path_failures + first.known_failures);
  }
}

// The grasp model's geometry: each VS060 finger is a 20 x 12 x 65 mm box beside the TCP,
// 20 mm along TCP x, so its pad's line contact reaches 10 mm on both sides of the TCP;
// a given pad_half_length is taken as it is. The finger opening on the L-shape's bars
// is half their 40 mm width. (Mesh fingers and a mesh object: the Python tests compare
// the model with the validator's, found in PyBullet's shapes.)
TEST(SwitchPlanner, GraspModelFromTheHandAndTheObject) {
  Stage2 S;
  const SwitchPlanner sp(S.L.system, S.tracker, SwitchOptions{});
  ASSERT_EQ(sp.padHalfLengths().size(), 2u);
  for (int i = 0; i < 2; ++i) {
    EXPECT_NEAR(sp.padHalfLengths()[i], 0.01, 1e-12);
    EXPECT_NEAR(sp.graspHalfWidths()[i], 0.02, 1e-12);
  }
  SwitchOptions given;
  given.pad_half_length = 0.004;
  const SwitchPlanner sp_given(S.L.system, S.tracker, given);
  EXPECT_EQ(sp_given.padHalfLengths(), std::vector<double>(2, 0.004));
  given.pad_half_length = std::numeric_limits<double>::infinity();
  EXPECT_THROW(SwitchPlanner(S.L.system, S.tracker, given), ikswitch::InvalidInput);
}
