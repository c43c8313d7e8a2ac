// Robot descriptions from PyPI packages for the C++ tests and benchmarks
// (cmake/IkswitchRobotData.cmake finds them): UR3/UR5/UR10, Unitree Z1 and
// Kinova Jaco (example-robot-data), Franka Panda, KUKA iiwa and UFactory xArm6
// (pybullet_data).
//
// Read from their own files, meshes (package:// and relative URIs) included.
#pragma once

#include <ikswitch/model/arm.hpp>

#include <cmath>
#include <optional>
#include <random>
#include <string>

#ifndef IKSWITCH_EXAMPLE_ROBOT_DATA_DIR
#define IKSWITCH_EXAMPLE_ROBOT_DATA_DIR ""
#endif
#ifndef IKSWITCH_PYBULLET_DATA_DIR
#define IKSWITCH_PYBULLET_DATA_DIR ""
#endif

namespace robots {

inline bool available() {
  return std::string(IKSWITCH_EXAMPLE_ROBOT_DATA_DIR) != "" && std::string(IKSWITCH_PYBULLET_DATA_DIR) != "";
}

inline ikswitch::Arm load(const std::string& path, const std::string& base, const std::string& tip,
                          const ikswitch::Pose& base_pose = ikswitch::Pose::Identity()) {
  return ikswitch::Arm(path, base, tip, base_pose);
}

inline std::string erd(const std::string& rel) { return std::string(IKSWITCH_EXAMPLE_ROBOT_DATA_DIR) + "/" + rel; }
inline std::string pybullet(const std::string& rel) { return std::string(IKSWITCH_PYBULLET_DATA_DIR) + "/" + rel; }

/// "ur3", "ur5", "ur10" (limits +-2 pi, elbow +-pi) or with "_joint_limited" (+-pi).
inline ikswitch::Arm ur(const std::string& model) {
  const std::string file = model + "_robot";
  return load(erd("ur_description/urdf/" + file + ".urdf"), "base_link", "tool0");
}
inline ikswitch::Arm panda(const ikswitch::Pose& base = ikswitch::Pose::Identity()) {
  return load(pybullet("franka_panda/panda.urdf"), "panda_link0", "panda_grasptarget", base);
}
inline ikswitch::Arm iiwa(const ikswitch::Pose& base = ikswitch::Pose::Identity()) {
  return load(pybullet("kuka_iiwa/model.urdf"), "lbr_iiwa_link_0", "lbr_iiwa_link_7", base);
}
inline ikswitch::Arm z1() { return load(erd("z1_description/urdf/z1.urdf"), "link00", "link06"); }
inline ikswitch::Arm jaco() {
  return load(erd("kinova_description/robots/kinova.urdf"), "j2s6s200_link_base", "j2s6s200_end_effector");
}
inline ikswitch::Arm xarm6() { return load(pybullet("xarm/xarm6_robot.urdf"), "link_base", "link6"); }

/// Uniform within the limits (a continuous joint: within [-pi, pi]), `margin` inside them.
inline Eigen::VectorXd randomQ(const ikswitch::Arm& arm, std::mt19937& rng, double margin = 0.0) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i) {
    const double lo = std::isfinite(arm.lower()[i]) ? arm.lower()[i] : -M_PI;
    const double hi = std::isfinite(arm.upper()[i]) ? arm.upper()[i] : M_PI;
    q[i] = std::uniform_real_distribution<double>(lo + margin, hi - margin)(rng);
  }
  return q;
}

}  // namespace robots

#define REQUIRE_ROBOT_DATA()                                                                      \
  if (!robots::available())                                                                       \
  GTEST_SKIP() << "example-robot-data / pybullet_data not found at configure time "               \
                  "(cmake/IkswitchRobotData.cmake)"
