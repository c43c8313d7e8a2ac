// The L-shape workcell of reference Task 1 (as python/ikswitch/tasks/lshape.yaml),
// shared by the planner tests of stage 1 and stage 2: two VS060 arms holding the
// L-shape from above, the board as the support surface.
#pragma once

#include <ikswitch/planning.hpp>

#include <cmath>
#include <memory>
#include <vector>

#include "test_common.hpp"

namespace test {

using ikswitch::CompositeConfig;
using ikswitch::Pose;

inline Pose rz(double a) {
  Pose T = Pose::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

constexpr double kClearance = 0.003;  // m, as the reference tasks' default

// The L-shape of reference Task 1 held from above by both arms (as python/ikswitch/tasks/lshape.yaml),
// with the given collision clearance (m).
struct LShape {
  std::shared_ptr<ikswitch::ClosedChainSystem> system;
  CompositeConfig start;
  Pose goal;  // the reference goal, 0.6 m in -x: needs an IK switch
  ikswitch::SamplingBox box;

  /// `posts`: environment bodies beside the workcell's (the tests of the clearance).
  explicit LShape(double clearance = kClearance, std::vector<std::pair<ikswitch::RigidBody, Pose>> posts = {}) {
    std::vector<ikswitch::Arm> arms{test::vs060(test::translation(0, -0.536, 0)), test::vs060(test::translation(0, 0.536, 0))};
    std::vector<Pose> grasps{test::translation(-0.16, 0.06, 0) * rz(M_PI / 2), test::translation(0.12, 0, 0)};
    ikswitch::CollisionWorldOptions o;
    o.arm_names = {"left", "right"};
    o.clearance = clearance;
    system = std::make_shared<ikswitch::ClosedChainSystem>(
        arms, ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")), grasps,
        environment(std::move(posts)),
        std::vector<ikswitch::SupportSurface>{{"board", test::translation(0.10, 0, 0), {0.85, 1.0}, 0.4}}, o);
    start.object = pose(0.37, 0.005, 0.159, 0);
    // Start: the valid IK combination with the largest summed IK score.
    double best = -1;
    ikswitch::CollisionWorkspace ws(system->world());
    for (const auto& ql : arms[0].ik(system->tcpTarget(0, start.object)))
      for (const auto& qr : arms[1].ik(system->tcpTarget(1, start.object))) {
        CompositeConfig c{{ql, qr}, start.object};
        const double s = arms[0].ikScore(ql) + arms[1].ikScore(qr);
        if (s > best && system->isValid(ws, c)) {
          best = s;
          start = c;
        }
      }
    goal = pose(-0.23, 0.005, 0.159, 0);
    box.lower << -0.5, -0.5, 0.0;
    box.upper << 0.7, 0.5, 1.2;
  }
  static std::vector<std::pair<ikswitch::RigidBody, Pose>> environment(std::vector<std::pair<ikswitch::RigidBody, Pose>> posts) {
    posts.insert(posts.begin(), {ikswitch::RigidBody::fromUrdfFile(test::urdf("workcell.urdf")), Pose::Identity()});
    return posts;
  }
  // The reference orientation (object z down), rotated by `yaw` about world z, at p.
  static Pose pose(double x, double y, double z, double yaw) {
    Pose T = Pose::Identity();
    T.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
    T = rz(yaw) * T;
    T.translation() << x, y, z;
    return T;
  }
  ikswitch::PlanRequest request(const Pose& g, int max_regrasps, double timeout, std::uint64_t seed = 1) const {
    ikswitch::PlanRequest r;
    r.system = system;
    r.start = start;
    r.goal = g;
    r.box = box;
    r.timeout = timeout;
    r.seed = seed;
    r.parameters.max_regrasps = max_regrasps;
    r.parameters.range = 0.3;
    return r;
  }
};

}  // namespace test
