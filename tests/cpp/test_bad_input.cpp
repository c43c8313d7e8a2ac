// Bad input gets an ikswitch::InvalidInput naming what is wrong.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/model/geometry.hpp>

#include <cmath>
#include <filesystem>
#include <fstream>
#include <unistd.h>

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

// Meshes: each error names the link and the file (meshes written here, into a scratch folder).
namespace {
// An arm (a revolute joint) or, with `fixed`, a rigid body of two links; the mesh on 'arm_link'.
std::string meshUrdf(const std::string& file, const std::string& scale = "1 1 1", bool fixed = false) {
  return "<robot name='m'><link name='base'/><link name='arm_link'><collision><geometry><mesh filename='" + file +
         "' scale='" + scale + "'/></geometry></collision></link><joint name='j' type='" +
         (fixed ? "fixed" : "revolute") + "'><parent link='base'/><child link='arm_link'/><axis xyz='0 0 1'/>"
         "<limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>";
}
std::string scratchDir() {
  const auto d = std::filesystem::temp_directory_path() / ("ikswitch_bad_meshes_" + std::to_string(::getpid()));
  std::filesystem::create_directories(d);
  return d.string();
}
void writeFile(const std::string& path, const std::string& text) { std::ofstream(path, std::ios::binary) << text; }
ikswitch::ModelOptions in(const std::string& dir, double density = 0) {
  ikswitch::ModelOptions o;
  o.base_directory = dir;
  o.density = density;
  return o;
}
}  // namespace

TEST(BadInput, MeshThatDoesNotResolve) {
  const std::string d = scratchDir();
  const std::string e = errorOf([&] {
    ikswitch::Arm::fromUrdfString(meshUrdf("package://no_such_pkg/meshes/a.stl"), "base", "arm_link",
                                  ikswitch::Pose::Identity(), in(d));
  });
  EXPECT_NE(e.find("link 'arm_link'"), std::string::npos) << e;
  EXPECT_NE(e.find("cannot resolve 'package://no_such_pkg/meshes/a.stl' (looked in: "), std::string::npos) << e;
  EXPECT_NE(e.find("no_such_pkg_description/meshes/a.stl"), std::string::npos) << e;
  const std::string e2 = errorOf([&] {
    ikswitch::RigidBody::fromUrdfString(meshUrdf("missing.obj", "1 1 1", true), "object", in(d));
  });
  EXPECT_NE(e2.find("cannot resolve 'missing.obj' (looked in: " + d + "/missing.obj)"), std::string::npos) << e2;
}

TEST(BadInput, CorruptAndEmptyMeshes) {
  const std::string d = scratchDir();
  writeFile(d + "/corrupt.stl", std::string("solid x\n facet normal 0 0 1\n  outer loop\n   vertex 0 0 ") +
                                    "zz\n garbage\n");
  static const char kGarbage[] = "\x00\x01\x02 not a collada file";
  writeFile(d + "/binary.dae", std::string(kGarbage, sizeof kGarbage - 1));
  writeFile(d + "/empty.obj", "# no geometry at all\n");
  writeFile(d + "/points.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\n");
  writeFile(d + "/flat.obj", "v 0 0 0\nv 1 0 0\nv 2 0 0\nf 1 2 3\n");  // a triangle of zero area
  for (const std::string f : {"corrupt.stl", "binary.dae"}) {
    const std::string e = errorOf([&] {
      ikswitch::Arm::fromUrdfString(meshUrdf(f), "base", "arm_link", ikswitch::Pose::Identity(), in(d));
    });
    EXPECT_NE(e.find("link 'arm_link'"), std::string::npos) << e;
    EXPECT_NE(e.find("cannot read mesh file '" + d + "/" + f + "'"), std::string::npos) << e;
  }
  for (const std::string f : {"empty.obj", "points.obj", "flat.obj"}) {
    const std::string e = errorOf([&] { ikswitch::RigidBody::fromUrdfString(meshUrdf(f, "1 1 1", true), "object", in(d)); });
    EXPECT_NE(e.find("link 'arm_link'"), std::string::npos) << f << ": " << e;
    EXPECT_NE(e.find(d + "/" + f), std::string::npos) << e;
    EXPECT_TRUE(e.find("empty mesh") != std::string::npos || e.find("cannot read mesh file") != std::string::npos) << e;
  }
}

TEST(BadInput, OpenMeshWhereAClosedSurfaceIsNeeded) {
  const std::string d = scratchDir();
  // A box without its top: fine to check for collision, no volume for a density.
  writeFile(d + "/open.obj",
            "v 0 0 0\nv 1 0 0\nv 1 1 0\nv 0 1 0\nv 0 0 1\nv 1 0 1\nv 1 1 1\nv 0 1 1\n"
            "f 1 3 2\nf 1 4 3\nf 1 2 6\nf 1 6 5\nf 2 3 7\nf 2 7 6\nf 3 4 8\nf 3 8 7\nf 4 1 5\nf 4 5 8\n");
  EXPECT_NO_THROW(ikswitch::RigidBody::fromUrdfString(meshUrdf("open.obj", "1 1 1", true), "object", in(d)));
  const std::string e = errorOf([&] {
    ikswitch::RigidBody::fromUrdfString(meshUrdf("open.obj", "1 1 1", true), "object", in(d, 700));
  });
  EXPECT_NE(e.find("link 'arm_link'"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh '" + d + "/open.obj' is not a closed surface (4 open edges"), std::string::npos) << e;
}

TEST(BadInput, NonManifoldMeshWhereAClosedSurfaceIsNeeded) {
  const std::string d = scratchDir();
  // Two outward tetrahedra sharing one edge (vertices 1-2): that edge has four triangles.
  writeFile(d + "/bowtie.obj",
            "v 0 0 0\nv 0 0 1\nv 1 0 0\nv 0 1 0\nv -1 0 0\nv 0 -1 0\n"
            "f 2 3 4\nf 1 4 3\nf 1 2 4\nf 1 3 2\nf 2 5 6\nf 1 6 5\nf 1 2 6\nf 1 5 2\n");
  EXPECT_NO_THROW(ikswitch::RigidBody::fromUrdfString(meshUrdf("bowtie.obj", "1 1 1", true), "object", in(d)));
  const std::string e = errorOf([&] {
    ikswitch::RigidBody::fromUrdfString(meshUrdf("bowtie.obj", "1 1 1", true), "object", in(d, 700));
  });
  EXPECT_NE(e.find("link 'arm_link'"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh '" + d + "/bowtie.obj' is not a closed surface (0 open edges, 1 non-manifold edge)"),
            std::string::npos)
      << e;
  // Consistently oriented apart from the shared edge: no orientation complaint.
  EXPECT_EQ(e.find("inconsistently oriented"), std::string::npos) << e;
  // One tetrahedron with a flipped face: closed but inconsistently oriented.
  writeFile(d + "/flipped.obj", "v 0 0 0\nv 0 0 1\nv 1 0 0\nv 0 1 0\nf 2 3 4\nf 1 4 3\nf 1 2 4\nf 1 2 3\n");
  const std::string f = errorOf([&] {
    ikswitch::RigidBody::fromUrdfString(meshUrdf("flipped.obj", "1 1 1", true), "object", in(d, 700));
  });
  EXPECT_NE(f.find("(0 open edges, 0 non-manifold edges, inconsistently oriented triangles)"), std::string::npos) << f;
}

TEST(BadInput, ZeroMeshScale) {
  const std::string d = scratchDir();
  writeFile(d + "/tri.obj", "v 0 0 0\nv 1 0 0\nv 0 1 0\nv 0 0 1\nf 1 3 2\nf 1 2 4\nf 2 3 4\nf 3 1 4\n");
  const std::string e = errorOf([&] {
    ikswitch::Arm::fromUrdfString(meshUrdf("tri.obj", "1 0 1"), "base", "arm_link", ikswitch::Pose::Identity(), in(d));
  });
  EXPECT_NE(e.find("link 'arm_link'"), std::string::npos) << e;
  EXPECT_NE(e.find("mesh '" + d + "/tri.obj' has a zero or non-finite scale"), std::string::npos) << e;
}

TEST(BadInput, ModelOptionsThatDoNothing) {
  ikswitch::ModelOptions o;
  o.joint_positions["no_such_joint"] = 0.0;
  EXPECT_NE(errorOf([&] { ikswitch::Arm(test::urdf("denso_vs060.urdf"), "base_link", "tcp", ikswitch::Pose::Identity(), o); })
                .find("joint_positions names no joint of the URDF: 'no_such_joint'"),
            std::string::npos);
  ikswitch::ModelOptions on_chain;
  on_chain.joint_positions["joint2"] = 0.0;
  EXPECT_NE(errorOf([&] { ikswitch::Arm(test::urdf("denso_vs060.urdf"), "base_link", "tcp", ikswitch::Pose::Identity(), on_chain); })
                .find("a joint of the arm's chain"),
            std::string::npos);
  ikswitch::ModelOptions density;
  density.density = 700;
  EXPECT_NE(errorOf([&] { ikswitch::Arm(test::urdf("denso_vs060.urdf"), "base_link", "tcp", ikswitch::Pose::Identity(), density); })
                .find("density applies to objects"),
            std::string::npos);
  EXPECT_NE(errorOf([] { ikswitch::parseMeshCollision("hull"); }).find("'hull' is not a mesh collision mode"), std::string::npos);
}
