// SwitchMemory on its own: families of failed IK-switch requests (the same arms
// between nearby configurations, either direction; refused after the set
// number of failures), placements remembered with their cause, bad options.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/stage2/switch_memory.hpp>

using ikswitch::CompositeConfig;
using ikswitch::PlacementFailure;
using ikswitch::Pose;
using ikswitch::SwitchMemory;
using ikswitch::SwitchMemoryOptions;
using ikswitch::SwitchRequest;

namespace {

CompositeConfig config(double a, double b, double x = 0.3) {
  CompositeConfig c;
  c.q = {Eigen::VectorXd::Constant(6, a), Eigen::VectorXd::Constant(6, b)};
  c.object = Pose::Identity();
  c.object.translation() << x, 0.0, 0.2;
  return c;
}

// Arm 1 switches from joints b to joints b2 (arm 0 holds at a).
SwitchRequest request(double a, double b, double b2) {
  SwitchRequest r;
  r.arms = {1};
  r.before = config(a, b);
  r.after = r.before;
  r.after.q[1].setConstant(b2);
  return r;
}

}  // namespace

TEST(SwitchMemory, AFamilyIsRefusedAfterItsFailures) {
  SwitchMemoryOptions o;
  o.family_failures = 2;
  o.family_tolerance = 0.3;
  SwitchMemory m(o);
  const SwitchRequest r = request(0.0, 1.0, -1.0);
  EXPECT_FALSE(m.refuses(r));
  EXPECT_EQ(m.recordFailure(r), 1);
  EXPECT_FALSE(m.refuses(r));  // one failure: not yet
  // A request within the tolerance in every joint, before and after, is the same family.
  const SwitchRequest near = request(0.25, 1.2, -0.8);
  EXPECT_EQ(m.familyFailures(near), 1);
  EXPECT_EQ(m.recordFailure(near), 2);
  EXPECT_EQ(m.families(), 1);
  EXPECT_TRUE(m.refuses(r));
  EXPECT_TRUE(m.refuses(near));
  // Run the other way (a goal-tree edge read towards the goal): the same family.
  SwitchRequest back = r;
  std::swap(back.before, back.after);
  EXPECT_TRUE(m.refuses(back));
  // Outside the tolerance before, or after the switch, or other arms: another family.
  EXPECT_FALSE(m.refuses(request(0.35, 1.0, -1.0)));
  EXPECT_FALSE(m.refuses(request(0.0, 1.0, -0.6)));
  SwitchRequest other_arm = r;
  other_arm.arms = {0};
  other_arm.after = other_arm.before;
  other_arm.after.q[0].setConstant(-1.0);
  EXPECT_FALSE(m.refuses(other_arm));
  SwitchRequest both = r;
  both.arms = {1, 0};
  EXPECT_FALSE(m.refuses(both));
  EXPECT_EQ(m.recordFailure(request(0.0, 1.0, -0.6)), 1);
  EXPECT_EQ(m.families(), 2);
  m.clear();
  EXPECT_EQ(m.families(), 0);
  EXPECT_FALSE(m.refuses(r));
}

TEST(SwitchMemory, ZeroFailuresNeverRefuses) {
  SwitchMemoryOptions o;
  o.family_failures = 0;
  SwitchMemory m(o);
  const SwitchRequest r = request(0.0, 1.0, -1.0);
  for (int k = 0; k < 5; ++k) m.recordFailure(r);
  EXPECT_EQ(m.familyFailures(r), 5);
  EXPECT_FALSE(m.refuses(r));
}

TEST(SwitchMemory, RemembersPlacementsWithTheirCause) {
  SwitchMemory m;  // placements within 2 cm and 0.1 rad, configurations within 0.3 rad
  Pose p = Pose::Identity();
  p.translation() << 0.4, 0.1, 0.02;
  const CompositeConfig from = config(0.0, 1.0);
  m.recordPlacement(p, PlacementFailure::Descent, from);
  EXPECT_EQ(m.placements(), 1);
  Pose q = p;
  q.translation().x() += 0.015;
  q.linear() = Eigen::AngleAxisd(0.08, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  EXPECT_TRUE(m.knownDescentFailure(q, from));
  EXPECT_TRUE(m.knownDescentFailure(q, config(0.2, 1.2)));
  EXPECT_FALSE(m.knownDescentFailure(q, config(0.5, 1.0)));  // from another configuration
  Pose far = p;
  far.translation().y() += 0.03;
  EXPECT_FALSE(m.knownDescentFailure(far, from));
  Pose turned = p;
  turned.linear() = Eigen::AngleAxisd(0.15, Eigen::Vector3d::UnitX()).toRotationMatrix();
  EXPECT_FALSE(m.knownDescentFailure(turned, from));
  // A descent failure says nothing about transits, and a transit is per arm and goal.
  const Eigen::VectorXd goal = Eigen::VectorXd::Constant(6, -1.0);
  EXPECT_FALSE(m.knownTransitFailure(p, from, 1, goal));
  m.recordPlacement(p, PlacementFailure::Transit, from, 1, goal);
  EXPECT_TRUE(m.knownTransitFailure(q, from, 1, goal));
  EXPECT_FALSE(m.knownTransitFailure(q, from, 0, goal));
  EXPECT_FALSE(m.knownTransitFailure(q, from, 1, Eigen::VectorXd::Constant(6, -0.5)));
}

TEST(SwitchMemory, BadOptionsAreErrors) {
  SwitchMemoryOptions o;
  o.family_failures = -1;
  EXPECT_THROW(SwitchMemory{o}, ikswitch::InvalidInput);
  o = {};
  o.family_tolerance = -0.1;
  EXPECT_THROW(SwitchMemory{o}, ikswitch::InvalidInput);
  o = {};
  o.placement_translation = NAN;
  EXPECT_THROW(SwitchMemory{o}, ikswitch::InvalidInput);
}
