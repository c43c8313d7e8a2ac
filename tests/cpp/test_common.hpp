// Shared helpers of the C++ tests.
#pragma once

#include <ikswitch/model/arm.hpp>

#include <random>
#include <string>

namespace test {

inline std::string urdf(const std::string& name) { return std::string(IKSWITCH_URDF_DIR) + "/" + name; }

inline ikswitch::Arm vs060(const ikswitch::Pose& base = ikswitch::Pose::Identity(), const std::string& tip = "tcp") {
  return ikswitch::Arm(urdf("denso_vs060.urdf"), "base_link", tip, base);
}

inline Eigen::VectorXd randomQ(const ikswitch::Arm& arm, std::mt19937& rng, double margin = 0.0) {
  Eigen::VectorXd q(arm.dof());
  for (int i = 0; i < arm.dof(); ++i)
    q[i] = std::uniform_real_distribution<double>(arm.lower()[i] + margin, arm.upper()[i] - margin)(rng);
  return q;
}

inline ikswitch::Pose translation(double x, double y, double z) {
  ikswitch::Pose T = ikswitch::Pose::Identity();
  T.translation() << x, y, z;
  return T;
}

}  // namespace test
