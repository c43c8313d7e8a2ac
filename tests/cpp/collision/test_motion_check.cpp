// CollisionWorld::motionInCollision, the clearance along a straight-line motion,
// against dense samples of the motion: FCL's distance (no culling, no bounds) at
// 400 points, and the tracker's paths sampled between their waypoints.
#include <gtest/gtest.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/core/error.hpp>

#include <algorithm>
#include <random>

#include "../lshape_fixture.hpp"
#include "../test_common.hpp"

using ikswitch::CollisionQuery;
using ikswitch::Pose;

namespace {

constexpr double kClearance = 0.02;

ikswitch::CollisionWorld workcell(double clearance) {
  std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
  std::vector<std::pair<ikswitch::RigidBody, Pose>> env{
      {ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()}};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  opt.allowed_pairs = {{"left", "left"}, {"right", "right"}};  // links of one arm: contact only, not the clearance
  opt.clearance = clearance;
  return ikswitch::CollisionWorld(arms, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")), env, opt);
}

Pose interpolate(const Pose& a, const Pose& b, double s) {
  Pose T = Pose::Identity();
  const Eigen::AngleAxisd turn(a.linear().transpose() * b.linear());
  T.linear() = a.linear() * Eigen::AngleAxisd(s * turn.angle(), turn.axis()).toRotationMatrix();
  T.translation() = (1 - s) * a.translation() + s * b.translation();
  return T;
}

std::vector<Eigen::VectorXd> interpolate(const std::vector<Eigen::VectorXd>& a, const std::vector<Eigen::VectorXd>& b,
                                         double s) {
  std::vector<Eigen::VectorXd> q;
  for (size_t i = 0; i < a.size(); ++i) q.push_back((1 - s) * a[i] + s * b[i]);
  return q;
}

}  // namespace

// Random motions of both arms and the free object (0.15 rad per joint at most, the
// object 3 cm and 0.05 rad), and of the object alone 10 cm across the distance's
// gradient, whose midpoints are within 5 mm of the clearance and whose ends keep it: a motion is free when no sample comes within the
// clearance, and one found colliding has a sample within the clearance plus the
// samples' spacing.
TEST(MotionCheck, AgreesWithDenseSamplesOfTheDistance) {
  const auto w = workcell(kClearance), w0 = workcell(0.0);
  ikswitch::CollisionWorkspace ws(w), ws0(w0);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  CollisionQuery released;
  released.holding = {false, false};
  int free = 0, colliding = 0, through = 0;
  for (int k = 0; k < 40000 && (free < 30 || colliding < 20 || through < 10); ++k) {
    const std::vector<Eigen::VectorXd> mid{test::randomQ(w.arms()[0], rng), test::randomQ(w.arms()[1], rng)};
    Pose Tm = test::translation(0.3 + 0.4 * u(rng), 0.6 * u(rng), 0.5 + 0.5 * u(rng));
    Tm.linear() = Eigen::AngleAxisd(3.14 * u(rng), Eigen::Vector3d(u(rng), u(rng), u(rng) + 1e-3).normalized())
                      .toRotationMatrix();
    const double d_mid = w0.distance(ws0, mid, &Tm, released).distance;
    if (std::abs(d_mid - kClearance) > 5e-3) continue;
    // Every other motion moves the object alone, across the gradient of the distance
    // (finite differences): past the nearest body, rather than towards it.
    const bool across = k % 2 == 0;
    std::vector<Eigen::VectorXd> qa = mid, qb = mid;
    for (size_t i = 0; i < mid.size() && !across; ++i)
      for (Eigen::Index j = 0; j < mid[i].size(); ++j) {
        const double half = 0.075 * u(rng);
        qa[i][j] -= half;
        qb[i][j] += half;
      }
    Eigen::Vector3d dp = 0.015 * Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized();
    if (across) {
      Eigen::Vector3d grad;
      for (int c = 0; c < 3; ++c) {
        Pose T = Tm;
        T.translation()[c] += 1e-4;
        grad[c] = w0.distance(ws0, mid, &T, released).distance - d_mid;
      }
      if (!(grad.norm() > 0)) continue;
      dp = 0.05 * (dp - dp.dot(grad.normalized()) * grad.normalized()).normalized();
    }
    const Eigen::Matrix3d half_turn =
        Eigen::AngleAxisd(0.025, Eigen::Vector3d(u(rng), u(rng), u(rng)).normalized()).toRotationMatrix();
    Pose Ta = Tm, Tb = Tm;
    Ta.translation() -= dp;
    Tb.translation() += dp;
    if (!across) {
      Ta.linear() = Tm.linear() * half_turn.transpose();
      Tb.linear() = Tm.linear() * half_turn;
    }
    if (w.inCollision(ws, qa, &Ta, released) || w.inCollision(ws, qb, &Tb, released)) continue;
    const bool hit = w.motionInCollision(ws, qa, &Ta, qb, &Tb, released);
    if (hit ? colliding >= 20 && d_mid >= kClearance : free >= 30) continue;
    double least = 1e9;
    for (int s = 0; s <= 400; ++s) {
      const Pose T = interpolate(Ta, Tb, s / 400.0);
      least = std::min(least, w0.distance(ws0, interpolate(qa, qb, s / 400.0), &T, released).distance);
    }
    through += d_mid < kClearance;
    if (hit) {
      ++colliding;
      EXPECT_LT(least, kClearance + 1e-3) << k;  // a sample within the clearance, give or take their spacing
    } else {
      ++free;
      EXPECT_GE(least, kClearance - 1e-9) << k;
    }
  }
  EXPECT_GE(free, 30);
  EXPECT_GE(colliding, 20);
  EXPECT_GE(through, 10);  // motions with both ends clear that pass within the clearance
}

// The tracker's paths with the arms holding the L-shape among thin posts (2 x 2 cm,
// at random places around the start), with the reference clearance (3 mm): the
// straight lines between waypoints (the start included) keep the clearance at 20
// points each, not only the waypoints (objects and links pass the posts' edges).
TEST(MotionCheck, TrackedPathsKeepTheClearanceBetweenWaypoints) {
  std::mt19937_64 rng(5);
  std::normal_distribution<double> g(0.0, 1.0);
  std::uniform_real_distribution<double> u(-1.0, 1.0);
  int cells = 0, steps = 0, collisions = 0;
  for (int cell = 0; cell < 300 && cells < 40; ++cell) {
    std::vector<std::pair<ikswitch::RigidBody, Pose>> posts;
    for (int k = 0; k < 4; ++k) {
      ikswitch::RigidBody post;
      post.shapes.push_back({"post", "post", Pose::Identity(), ikswitch::Shape::box(0.02, 0.02, 0.5)});
      posts.emplace_back(post, test::translation(0.37 + 0.3 * u(rng), 0.35 * u(rng), 0.25));
    }
    const test::LShape L(test::kClearance, posts);
    ikswitch::CollisionWorkspace probe_ws(L.system->world());
    if (L.start.q.empty()) continue;  // a post too near the start
    ++cells;
    const ikswitch::ClosedChainTracker tracker(L.system);
    ikswitch::TrackerWorkspace ws(*L.system);
    for (int k = 0; k < 50; ++k) {
      Pose target = L.start.object;
      const Eigen::Vector3d axis(g(rng), g(rng), g(rng));
      target.linear() = Eigen::AngleAxisd(0.4 * g(rng), axis.normalized()).toRotationMatrix() * target.linear();
      target.translation() += 0.2 * Eigen::Vector3d(g(rng), g(rng), 0.3 * std::abs(g(rng)));
      const auto r = tracker.track(ws, L.start, target, false);
      collisions += r.reason == "collision";
      const ikswitch::CompositeConfig* prev = &L.start;
      for (const auto& c : r.waypoints) {
        ++steps;
        for (int s = 1; s < 20; ++s) {
          const Pose T = interpolate(prev->object, c.object, s / 20.0);
          EXPECT_FALSE(L.system->world().inCollision(probe_ws, interpolate(prev->q, c.q, s / 20.0), &T))
              << "cell " << cell << ", track " << k << ", step " << steps;
        }
        prev = &c;
      }
    }
  }
  EXPECT_GE(cells, 40);
  EXPECT_GT(steps, 3000);
  EXPECT_GT(collisions, 50);  // the paths run into the posts
}

TEST(MotionCheck, RejectsMismatchedStates) {
  const auto w = workcell(kClearance);
  ikswitch::CollisionWorkspace ws(w);
  const std::vector<Eigen::VectorXd> q{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(6)};
  const std::vector<Eigen::VectorXd> short_q{Eigen::VectorXd::Zero(6), Eigen::VectorXd::Zero(5)};
  const Pose T = test::translation(0.4, 0, 0.6);
  EXPECT_THROW(w.motionInCollision(ws, short_q, &T, q, &T), ikswitch::InvalidInput);
  EXPECT_THROW(w.motionInCollision(ws, q, nullptr, q, &T), ikswitch::InvalidInput);
  EXPECT_THROW(w.motionInCollision(ws, q, &T, q, nullptr), ikswitch::InvalidInput);
}
