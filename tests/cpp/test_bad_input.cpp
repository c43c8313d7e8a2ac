// Bad input gets an ikswitch::InvalidInput naming what is wrong.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>

#include <cmath>

#include "test_common.hpp"

namespace {
template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const ikswitch::InvalidInput& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(BadInput, MissingAndMalformedUrdf) {
  EXPECT_NE(errorOf([] { ikswitch::Arm("/nonexistent/arm.urdf", "base_link", "tcp"); }).find("cannot read"), std::string::npos);
  EXPECT_NE(errorOf([] { ikswitch::Arm::fromUrdfString("<robot name='x'><link name='a'>", "a", "b"); }).find("malformed"), std::string::npos);
  EXPECT_NE(errorOf([] { ikswitch::Arm::fromUrdfString("", "a", "b"); }).find("empty"), std::string::npos);
}

TEST(BadInput, UnknownLinks) {
  const std::string e = errorOf([] { test::vs060(ikswitch::Pose::Identity(), "no_such_link"); });
  EXPECT_NE(e.find("no_such_link"), std::string::npos) << e;
  const std::string e2 = errorOf([] { ikswitch::Arm(test::urdf("denso_vs060.urdf"), "tcp", "base_link"); });
  EXPECT_NE(e2.find("not an ancestor"), std::string::npos) << e2;
}

TEST(BadInput, JointVectors) {
  const auto arm = test::vs060();
  EXPECT_NE(errorOf([&] { arm.fk(Eigen::VectorXd::Zero(5)); }).find("expected 6"), std::string::npos);
  Eigen::VectorXd q = Eigen::VectorXd::Zero(6);
  q[2] = std::nan("");
  EXPECT_NE(errorOf([&] { arm.fk(q); }).find("NaN"), std::string::npos);
  EXPECT_NE(errorOf([&] { arm.jacobian(q); }).find("NaN"), std::string::npos);
}

TEST(BadInput, NonRigidPoses) {
  Eigen::Matrix4d T = Eigen::Matrix4d::Identity();
  T(0, 0) = 2.0;
  EXPECT_NE(errorOf([&] { ikswitch::checkedPose(T, "target"); }).find("not a rotation"), std::string::npos);
  T = Eigen::Matrix4d::Identity();
  T(3, 0) = 1.0;
  EXPECT_NE(errorOf([&] { ikswitch::checkedPose(T, "target"); }).find("last row"), std::string::npos);
  T = Eigen::Matrix4d::Identity();
  T(1, 3) = std::nan("");
  EXPECT_NE(errorOf([&] { ikswitch::checkedPose(T, "target"); }).find("NaN"), std::string::npos);
}
