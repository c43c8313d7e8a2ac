// The closed-chain workcells of the baseline tests: two VS060 arms of the
// reference workcell holding the L-shape from above, and the same with a third
// VS060 facing them from the far side of the table (grasping bar A too).
#pragma once

#include <ikswitch/model/closed_chain_system.hpp>
#include <ikswitch/stage1/closed_chain_path.hpp>

#include <gtest/gtest.h>

#include <memory>
#include <vector>

#include "../test_common.hpp"

namespace test {

constexpr double kPi = 3.14159265358979323846;

inline ikswitch::Pose rotZ(double a) {
  ikswitch::Pose T = ikswitch::Pose::Identity();
  T.linear() = Eigen::AngleAxisd(a, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  return T;
}

/// The object above the table, z down; left arm on bar B, right arm on bar A, TCP z = object z
/// (approach from above). (0.45, 0, 0.25) is out of the left arm's reach with this grasp.
inline ikswitch::Pose startObject() {
  ikswitch::Pose P = translation(0.30, 0.0, 0.15);
  P.linear() << 0, 1, 0, 1, 0, 0, 0, 0, -1;
  return P;
}

/// `arms` = 2: left and right of the reference workcell; 3: and "far", based at
/// (0.85, 0, 0) facing -x, holding bar A 2 cm from its centre (the other side of
/// the object frame from the right arm's grasp), its hand turned by pi.
inline std::shared_ptr<const ikswitch::ClosedChainSystem> makeSystem(int arms = 2) {
  std::vector<ikswitch::Arm> a{vs060(translation(0, -0.536, 0)), vs060(translation(0, 0.536, 0))};
  std::vector<ikswitch::Pose> grasps{translation(-0.16, 0.15, 0) * rotZ(kPi / 2), translation(0.12, 0, 0)};
  ikswitch::CollisionWorldOptions opt;
  opt.arm_names = {"left", "right"};
  if (arms == 3) {
    a.push_back(vs060(translation(0.85, 0, 0) * rotZ(kPi)));
    grasps.push_back(translation(-0.02, 0, 0) * rotZ(kPi));
    opt.arm_names.push_back("far");
  }
  std::vector<std::pair<ikswitch::RigidBody, ikswitch::Pose>> env{
      {ikswitch::RigidBody::fromUrdfFile(urdf("workcell.urdf")), ikswitch::Pose::Identity()}};
  return std::make_shared<const ikswitch::ClosedChainSystem>(
      a, ikswitch::RigidBody::fromUrdfFile(urdf("lshape.urdf")), grasps, env,
      std::vector<ikswitch::SupportSurface>{}, opt);
}

/// The collision-free combination of IK solutions with the largest summed IK score.
inline ikswitch::CompositeConfig bestConfig(const ikswitch::ClosedChainSystem& sys, const ikswitch::Pose& object) {
  ikswitch::CollisionWorkspace ws(sys.world());
  std::vector<std::vector<Eigen::VectorXd>> sols;
  for (int i = 0; i < sys.numArms(); ++i) {
    sols.push_back(sys.arm(i).ik(sys.tcpTarget(i, object)));
    EXPECT_FALSE(sols.back().empty()) << "arm " << i << " has no IK solution";
    if (sols.back().empty()) return {};
  }
  ikswitch::CompositeConfig best;
  double best_score = -1e300;
  std::vector<int> idx(sys.numArms(), 0);
  for (;;) {
    ikswitch::CompositeConfig c{{}, object};
    double score = 0;
    for (int i = 0; i < sys.numArms(); ++i) {
      c.q.push_back(sols[i][idx[i]]);
      score += sys.arm(i).ikScore(c.q.back());
    }
    if (score > best_score && sys.isValid(ws, c)) {
      best_score = score;
      best = c;
    }
    int i = 0;
    while (i < sys.numArms() && ++idx[i] == static_cast<int>(sols[i].size())) idx[i++] = 0;
    if (i == sys.numArms()) break;
  }
  EXPECT_FALSE(best.q.empty()) << "no collision-free IK combination";
  return best;
}

/// `target` (object pose) reached from `start` by closed-chain tracking: certainly in
/// the start's component.
inline ikswitch::CompositeConfig tracked(const std::shared_ptr<const ikswitch::ClosedChainSystem>& system,
                                         const ikswitch::CompositeConfig& start, const ikswitch::Pose& target) {
  const ikswitch::ClosedChainTracker tracker(system);
  ikswitch::TrackerWorkspace tws(*system);
  const auto tr = tracker.track(tws, start, target, false);
  EXPECT_EQ(tr.status, ikswitch::TrackStatus::Reached) << tr.reason;
  return tr.waypoints.empty() ? start : tr.waypoints.back();
}

struct Workcell {
  explicit Workcell(int arms) : system(makeSystem(arms)), start(bestConfig(*system, startObject())) {}
  std::shared_ptr<const ikswitch::ClosedChainSystem> system;
  ikswitch::CompositeConfig start;
};

/// The two-arm workcell (built once).
inline const Workcell& workcell() {
  static const Workcell w(2);
  return w;
}

/// The three-arm workcell (built once).
inline const Workcell& workcell3() {
  static const Workcell w(3);
  return w;
}

}  // namespace test
