// Robot descriptions with meshes, written into a scratch folder by the tests:
// mesh files (OBJ, STL, DAE) with scale, package:// resolution, links on
// movable joints off the chain, continuous joints, bases below the URDF root,
// mass properties from a density, collision of meshes as given and as hulls
// against the same solids as primitives, and the convex hull and the stage-2
// placements of mesh objects.
#include <gtest/gtest.h>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/core/error.hpp>
#include <ikswitch/model/convex_hull.hpp>
#include <ikswitch/model/resource_resolver.hpp>
#include <ikswitch/stage2/placement.hpp>

#include <cmath>
#include <cstdlib>
#include <filesystem>
#include <fstream>
#include <map>
#include <random>
#include <sstream>
#include <unistd.h>

#include "../test_common.hpp"

namespace fs = std::filesystem;
using ikswitch::MeshCollision;
using ikswitch::ModelOptions;
using ikswitch::Pose;
using ikswitch::RigidBody;

namespace {

fs::path scratch(const std::string& name) {
  const fs::path d = fs::temp_directory_path() / ("ikswitch_test_meshes_" + std::to_string(::getpid())) / name;
  fs::create_directories(d);
  return d;
}

void write(const fs::path& p, const std::string& text) {
  fs::create_directories(p.parent_path());
  std::ofstream(p) << text;
}

// A box of full sizes (x, y, z) centred at c: 8 vertices, 12 outward triangles.
std::string boxObj(Eigen::Vector3d size, Eigen::Vector3d c = Eigen::Vector3d::Zero()) {
  std::string s;
  for (int i = 0; i < 8; ++i) {
    const Eigen::Vector3d v = c + 0.5 * Eigen::Vector3d(i & 4 ? size.x() : -size.x(), i & 2 ? size.y() : -size.y(),
                                                        i & 1 ? size.z() : -size.z());
    s += "v " + std::to_string(v.x()) + " " + std::to_string(v.y()) + " " + std::to_string(v.z()) + "\n";
  }
  const int quads[6][4] = {{1, 2, 4, 3}, {5, 7, 8, 6}, {1, 5, 6, 2}, {3, 4, 8, 7}, {1, 3, 7, 5}, {2, 6, 8, 4}};
  for (const auto& q : quads)
    s += "f " + std::to_string(q[0]) + " " + std::to_string(q[1]) + " " + std::to_string(q[2]) + "\nf " +
         std::to_string(q[0]) + " " + std::to_string(q[2]) + " " + std::to_string(q[3]) + "\n";
  return s;
}

// Several boxes (size, centre) in one OBJ file.
std::string boxesObj(const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>>& boxes) {
  std::string vs, fs;
  int offset = 0;
  for (const auto& [size, c] : boxes) {
    std::istringstream in(boxObj(size, c));
    for (std::string line; std::getline(in, line);) {
      if (line.rfind("v ", 0) == 0) {
        vs += line + "\n";
      } else if (line.rfind("f ", 0) == 0) {
        std::istringstream f(line.substr(2));
        int a, b, k;
        f >> a >> b >> k;
        fs += "f " + std::to_string(a + offset) + " " + std::to_string(b + offset) + " " + std::to_string(k + offset) + "\n";
      }
    }
    offset += 8;
  }
  return vs + fs;
}

// The same box as an ASCII STL.
std::string boxStl(Eigen::Vector3d size) {
  std::vector<Eigen::Vector3d> v;
  for (int i = 0; i < 8; ++i)
    v.emplace_back(0.5 * Eigen::Vector3d(i & 4 ? size.x() : -size.x(), i & 2 ? size.y() : -size.y(),
                                         i & 1 ? size.z() : -size.z()));
  const int quads[6][4] = {{0, 1, 3, 2}, {4, 6, 7, 5}, {0, 4, 5, 1}, {2, 3, 7, 6}, {0, 2, 6, 4}, {1, 5, 7, 3}};
  std::string s = "solid box\n";
  auto tri = [&](int a, int b, int c) {
    s += " facet normal 0 0 0\n  outer loop\n";
    for (int k : {a, b, c})
      s += "   vertex " + std::to_string(v[k].x()) + " " + std::to_string(v[k].y()) + " " + std::to_string(v[k].z()) + "\n";
    s += "  endloop\n endfacet\n";
  };
  for (const auto& q : quads) {
    tri(q[0], q[1], q[2]);
    tri(q[0], q[2], q[3]);
  }
  return s + "endsolid box\n";
}

std::string body(const std::string& geometry, const std::string& origin = "0 0 0") {
  return "<robot name='b'><link name='root'><collision><origin xyz='" + origin + "'/><geometry>" + geometry +
         "</geometry></collision></link></robot>";
}

}  // namespace

TEST(Meshes, ObjAndStlWithScaleGiveTheBoxesSolid) {
  const fs::path d = scratch("solid");
  write(d / "box.obj", boxObj({1, 1, 1}));
  write(d / "box.stl", boxStl({1, 1, 1}));
  write(d / "b.urdf", body("<mesh filename='box.obj' scale='0.2 0.1 0.05'/>", "0.1 0 0"));
  write(d / "s.urdf", body("<mesh filename='box.stl' scale='0.2 0.1 0.05'/>", "0.1 0 0"));
  ModelOptions o;
  o.density = 1000;
  for (const char* f : {"b.urdf", "s.urdf"}) {
    const RigidBody b = RigidBody::fromUrdfFile((d / f).string(), o);
    ASSERT_EQ(b.shapes.size(), 1u);
    const auto& m = *b.shapes[0].shape.mesh;
    EXPECT_EQ(m.vertices.size(), 8u) << f;  // STL facets welded
    EXPECT_EQ(m.triangles.size(), 12u);
    EXPECT_TRUE(m.closed());
    EXPECT_EQ(b.shapes[0].shape.size, Eigen::Vector3d(0.2, 0.1, 0.05));
    // Single precision in the file reader: 1e-7 relative.
    const double mass = 1000 * 0.2 * 0.1 * 0.05;
    EXPECT_NEAR(b.mass, mass, 1e-6 * mass) << f;
    EXPECT_TRUE(b.com.isApprox(Eigen::Vector3d(0.1, 0, 0), 1e-6)) << b.com.transpose();
    const Eigen::Vector3d I = mass / 12 * Eigen::Vector3d(0.01 + 0.0025, 0.04 + 0.0025, 0.04 + 0.01);
    EXPECT_TRUE(b.inertia.diagonal().isApprox(I, 1e-5)) << b.inertia;
    EXPECT_LT((b.inertia - Eigen::Matrix3d(b.inertia.diagonal().asDiagonal())).norm(), 1e-9);
    EXPECT_EQ(b.mesh_collision, MeshCollision::Bvh);
  }
}

TEST(Meshes, DensityMatchesTheInertiaOfPrimitives) {
  // Primitives at a density: box, cylinder, sphere against their textbook inertia.
  ModelOptions o;
  o.density = 500;
  const RigidBody c = RigidBody::fromUrdfString(body("<cylinder radius='0.1' length='0.4'/>"), "cyl", o);
  const double m = 500 * M_PI * 0.01 * 0.4;
  EXPECT_NEAR(c.mass, m, 1e-12);
  EXPECT_NEAR(c.inertia(0, 0), m * (3 * 0.01 + 0.16) / 12, 1e-12);
  EXPECT_NEAR(c.inertia(2, 2), m * 0.01 / 2, 1e-12);
  const RigidBody s = RigidBody::fromUrdfString(body("<sphere radius='0.1'/>", "0 0 1"), "sph", o);
  EXPECT_NEAR(s.mass, 500 * 4.0 / 3 * M_PI * 1e-3, 1e-12);
  EXPECT_NEAR(s.com.z(), 1.0, 1e-15);
  // <inertial> wins over the density.
  const RigidBody g = RigidBody::fromUrdfString(
      "<robot name='b'><link name='root'><inertial><mass value='2'/><inertia ixx='1' ixy='0' ixz='0' iyy='1' iyz='0' "
      "izz='1'/></inertial><collision><geometry><box size='1 1 1'/></geometry></collision></link></robot>",
      "given", o);
  EXPECT_EQ(g.mass, 2.0);
}

TEST(Meshes, NegativeScaleMirrorsAndKeepsTheSolidOutward) {
  const fs::path d = scratch("mirror");
  write(d / "box.obj", boxObj({1, 2, 3}, {1, 0, 0}));
  ModelOptions o;
  o.density = 1;
  o.base_directory = d.string();
  const RigidBody b = RigidBody::fromUrdfString(body("<mesh filename='box.obj' scale='-1 1 1'/>"), "mirror", o);
  EXPECT_NEAR(b.mass, 6.0, 1e-5);  // positive volume: the triangles were turned
  EXPECT_NEAR(b.com.x(), -1.0, 1e-6);
}

TEST(Meshes, ColladaNodesAndUnitAreApplied) {
  // One triangle-mesh cube in centimetres (unit 0.01 m), under a node translated by 100 units.
  const fs::path d = scratch("dae");
  std::string pos, idx;
  for (int i = 0; i < 8; ++i)
    pos += std::to_string(i & 4 ? 5 : -5) + " " + std::to_string(i & 2 ? 5 : -5) + " " + std::to_string(i & 1 ? 5 : -5) + " ";
  const int tris[12][3] = {{0, 1, 3}, {0, 3, 2}, {4, 6, 7}, {4, 7, 5}, {0, 4, 5}, {0, 5, 1},
                           {2, 3, 7}, {2, 7, 6}, {0, 2, 6}, {0, 6, 4}, {1, 5, 7}, {1, 7, 3}};
  for (const auto& t : tris) idx += std::to_string(t[0]) + " " + std::to_string(t[1]) + " " + std::to_string(t[2]) + " ";
  write(d / "cube.dae", R"(<?xml version="1.0" encoding="utf-8"?>
<COLLADA xmlns="http://www.collada.org/2005/11/COLLADASchema" version="1.4.1">
  <asset><unit name="centimeter" meter="0.01"/><up_axis>Y_UP</up_axis></asset>
  <library_geometries><geometry id="cube" name="cube"><mesh>
    <source id="cube-pos"><float_array id="cube-pos-array" count="24">)" + pos + R"(</float_array>
      <technique_common><accessor source="#cube-pos-array" count="8" stride="3">
        <param name="X" type="float"/><param name="Y" type="float"/><param name="Z" type="float"/></accessor></technique_common></source>
    <vertices id="cube-vtx"><input semantic="POSITION" source="#cube-pos"/></vertices>
    <triangles count="12"><input semantic="VERTEX" source="#cube-vtx" offset="0"/><p>)" + idx + R"(</p></triangles>
  </mesh></geometry></library_geometries>
  <library_visual_scenes><visual_scene id="scene"><node id="n" name="n"><translate>100 0 0</translate>
    <instance_geometry url="#cube"/></node></visual_scene></library_visual_scenes>
  <scene><instance_visual_scene url="#scene"/></scene>
</COLLADA>
)");
  ModelOptions o;
  o.density = 1000;
  o.base_directory = d.string();
  const RigidBody b = RigidBody::fromUrdfString(body("<mesh filename='cube.dae'/>"), "dae", o);
  EXPECT_NEAR(b.mass, 1000 * 0.1 * 0.1 * 0.1, 1e-6);                         // 10 cm cube
  EXPECT_TRUE(b.com.isApprox(Eigen::Vector3d(1.0, 0, 0), 1e-6)) << b.com.transpose();  // the node, in metres; z-up kept
}

TEST(Meshes, PackageUrisResolveLikeRos) {
  const fs::path d = scratch("packages");
  write(d / "share" / "acme_description" / "meshes" / "m.obj", boxObj({0.1, 0.1, 0.1}));
  write(d / "share" / "acme_description" / "urdf" / "r.urdf", body("<mesh filename='package://acme/meshes/m.obj'/>"));
  // The URDF's ancestors hold NAME_description.
  EXPECT_NO_THROW(RigidBody::fromUrdfFile((d / "share" / "acme_description" / "urdf" / "r.urdf").string()));
  // An explicit map and the search path.
  ModelOptions o;
  o.packages["acme"] = (d / "share" / "acme_description").string();
  EXPECT_EQ(ikswitch::resolveResource("package://acme/meshes/m.obj", "/", o, "t"),
            (d / "share" / "acme_description" / "meshes" / "m.obj").string());
  ModelOptions o2;
  o2.package_path = {(d / "share").string()};
  EXPECT_EQ(ikswitch::resolveResource("package://acme_description/meshes/m.obj", "/", o2, "t"),
            (d / "share" / "acme_description" / "meshes" / "m.obj").string());
  setenv("IKSWITCH_PACKAGE_PATH", (d / "share").string().c_str(), 1);
  EXPECT_EQ(ikswitch::resolveResource("package://acme/meshes/m.obj", "/", {}, "t"),
            (d / "share" / "acme_description" / "meshes" / "m.obj").string());
  unsetenv("IKSWITCH_PACKAGE_PATH");
  try {
    ikswitch::resolveResource("package://acme/meshes/m.obj", "/", {}, "link 'l': mesh");
    FAIL() << "resolved without a way to find the package";
  } catch (const ikswitch::InvalidInput& e) {
    const std::string m = e.what();
    EXPECT_NE(m.find("link 'l': mesh: cannot resolve 'package://acme/meshes/m.obj' (looked in: /acme/meshes/m.obj, "
                     "/acme_description/meshes/m.obj"),
              std::string::npos)
        << m;
  }
}

TEST(Meshes, ArmWithFingersContinuousJointsAndABaseBelowTheRoot) {
  const fs::path d = scratch("arm");
  write(d / "meshes" / "link.obj", boxObj({0.1, 0.1, 0.4}, {0, 0, 0.2}));
  write(d / "meshes" / "finger.obj", boxObj({0.02, 0.02, 0.06}, {0, 0, 0.03}));
  const std::string urdf = R"(<robot name="r">
  <link name="world"/>
  <link name="base"/>
  <joint name="mount" type="fixed"><parent link="world"/><child link="base"/><origin xyz="1 0 0"/></joint>
  <link name="l1"><collision><geometry><mesh filename="package://meshes/link.obj"/></geometry></collision></link>
  <joint name="j1" type="continuous"><parent link="base"/><child link="l1"/><axis xyz="0 0 1"/></joint>
  <link name="l2"><collision><geometry><mesh filename="meshes/link.obj"/></geometry></collision></link>
  <joint name="j2" type="revolute"><parent link="l1"/><child link="l2"/><origin xyz="0 0 0.4"/><axis xyz="0 1 0"/>
    <limit lower="-2" upper="2" effort="1" velocity="1"/></joint>
  <link name="hand"/>
  <joint name="wrist" type="fixed"><parent link="l2"/><child link="hand"/><origin xyz="0 0 0.4"/></joint>
  <link name="tip"/>
  <joint name="tip_joint" type="fixed"><parent link="hand"/><child link="tip"/><origin xyz="0 0 0.1"/></joint>
  <link name="left"><collision><geometry><mesh filename="meshes/finger.obj"/></geometry></collision></link>
  <joint name="f1" type="prismatic"><parent link="hand"/><child link="left"/><origin xyz="0 0.01 0"/><axis xyz="0 1 0"/>
    <limit lower="0.005" upper="0.04" effort="1" velocity="1"/></joint>
  <link name="right"><collision><geometry><mesh filename="meshes/finger.obj"/></geometry></collision></link>
  <joint name="f2" type="prismatic"><parent link="hand"/><child link="right"/><origin xyz="0 -0.01 0"/><axis xyz="0 -1 0"/>
    <limit lower="0" upper="0.04" effort="1" velocity="1"/><mimic joint="f1" multiplier="2" offset="0.001"/></joint>
</robot>)";
  write(d / "r.urdf", urdf);
  const ikswitch::Arm arm((d / "r.urdf").string(), "base", "tip");
  ASSERT_EQ(arm.dof(), 2);
  EXPECT_TRUE(std::isinf(arm.lower()[0]) && arm.lower()[0] < 0 && std::isinf(arm.upper()[0]));  // continuous
  Eigen::VectorXd q(2);
  q << 0.3, -0.5;
  // The base is 'base', not the root 'world': the mount is not part of the arm.
  const Pose expected = Eigen::AngleAxisd(0.3, Eigen::Vector3d::UnitZ()) * test::translation(0, 0, 0.4) *
                        Eigen::AngleAxisd(-0.5, Eigen::Vector3d::UnitY()) * test::translation(0, 0, 0.5);
  EXPECT_TRUE(arm.fk(q).isApprox(expected, 1e-12));
  std::map<std::string, ikswitch::Arm::LinkShape> by_link;
  for (const auto& s : arm.linkShapes()) by_link[s.placed.link] = s;
  ASSERT_EQ(by_link.size(), 4u);
  // Fingers on the last frame at f1 = 0 clamped into [0.005, 0.04], f2 = 2 f1 + 0.001 (the mimic).
  EXPECT_EQ(by_link["left"].frame, 2);
  EXPECT_TRUE(by_link["left"].placed.local.translation().isApprox(Eigen::Vector3d(0, 0.015, 0.4), 1e-12));
  EXPECT_TRUE(by_link["right"].placed.local.translation().isApprox(Eigen::Vector3d(0, -0.021, 0.4), 1e-12));
  ModelOptions o;
  o.joint_positions["f1"] = 0.03;
  const ikswitch::Arm open((d / "r.urdf").string(), "base", "tip", Pose::Identity(), o);
  for (const auto& s : open.linkShapes())
    if (s.placed.link == "right") EXPECT_TRUE(s.placed.local.translation().isApprox(Eigen::Vector3d(0, -0.071, 0.4), 1e-12));
  // The arm's meshes: shared between the shapes of one file, and the mode of the options.
  EXPECT_EQ(by_link["l1"].placed.shape.mesh, by_link["l2"].placed.shape.mesh);
  EXPECT_EQ(arm.meshCollision(), MeshCollision::Bvh);
  EXPECT_EQ(arm.withMeshCollision(MeshCollision::Convex).linkShapes()[0].placed.shape.mesh_collision, MeshCollision::Convex);
}

TEST(Meshes, MeshesCollideAsThePrimitivesOfTheSameSolids) {
  // A mesh "U" of three boxes (concave: a notch) against a sphere moved around it: as given
  // (BVH) it collides where the three box primitives do, as its hull where the hull (here the
  // U's bounding box) does. A BVH is a surface: a sphere wholly inside the solid touches no
  // triangle, so those samples are not compared (FCL's and every BVH checker's behaviour).
  const fs::path d = scratch("collide");
  const std::vector<std::pair<Eigen::Vector3d, Eigen::Vector3d>> u_boxes{
      {{0.4, 0.2, 0.05}, {0.1, 0, -0.075}}, {{0.2, 0.2, 0.15}, {0, 0, 0.025}}, {{0.05, 0.2, 0.15}, {0.275, 0, 0.025}}};
  write(d / "u.obj", boxesObj(u_boxes));
  write(d / "arm.urdf",
        "<robot name='a'><link name='b'/><link name='m'><collision><geometry><mesh filename='u.obj'/></geometry>"
        "</collision></link><joint name='j' type='prismatic'><parent link='b'/><child link='m'/>"
        "<axis xyz='1 0 0'/><limit lower='-1' upper='1' effort='1' velocity='1'/></joint></robot>");
  const double r = 0.03;
  const auto sphere = RigidBody::fromUrdfString(body("<sphere radius='0.03'/>"), "sphere");
  std::string prims = "<robot name='p'><link name='root'>";
  for (const auto& [size, c] : u_boxes)
    prims += "<collision><origin xyz='" + std::to_string(c.x()) + " " + std::to_string(c.y()) + " " +
             std::to_string(c.z()) + "'/><geometry><box size='" + std::to_string(size.x()) + " " +
             std::to_string(size.y()) + " " + std::to_string(size.z()) + "'/></geometry></collision>";
  const auto boxes = RigidBody::fromUrdfString(prims + "</link></robot>", "U");
  const auto hull_box = RigidBody::fromUrdfString(body("<box size='0.4 0.2 0.2'/>", "0.1 0 0"), "U hull");
  ikswitch::CollisionWorldOptions opt;
  opt.grasp_links = {};
  ModelOptions convex;
  convex.mesh_collision = MeshCollision::Convex;
  const std::string arm_urdf = (d / "arm.urdf").string();
  const ikswitch::Arm bvh_arm(arm_urdf, "b", "m"), convex_arm(arm_urdf, "b", "m", Pose::Identity(), convex);
  std::mt19937 rng(3);
  std::uniform_real_distribution<double> u(-0.2, 0.4);
  int hits = 0, hull_only = 0, compared = 0;
  const Eigen::VectorXd q = Eigen::VectorXd::Zero(1);
  const Pose I = Pose::Identity();
  for (int k = 0; k < 400; ++k) {
    const Pose at = test::translation(u(rng), 0.6 * u(rng), 0.6 * u(rng));
    const ikswitch::CollisionWorld w_bvh({bvh_arm}, std::nullopt, {{sphere, at}}, opt);
    const ikswitch::CollisionWorld w_cvx({convex_arm}, std::nullopt, {{sphere, at}}, opt);
    // The primitives as an object against the same sphere: their object-environment pair.
    const ikswitch::CollisionWorld w_prim({}, boxes, {{sphere, at}}, opt), w_hull({}, hull_box, {{sphere, at}}, opt);
    const bool prim = w_prim.inCollision({}, &I), hull = w_hull.inCollision({}, &I);
    EXPECT_EQ(w_cvx.inCollision({q}, nullptr), hull) << at.translation().transpose();
    const double d_prim = w_prim.distance({}, &I).distance;
    if (d_prim < -2 * r + 1e-6) continue;  // the sphere wholly inside a box
    ++compared;
    EXPECT_EQ(w_bvh.inCollision({q}, nullptr), prim) << at.translation().transpose();
    const double d_bvh = w_bvh.distance({q}, nullptr).distance;
    if (!prim) {
      // The exact distance of the sphere from the union of boxes; FCL's (libccd GJK) are within 1e-4 of it.
      double exact = 1e9;
      for (const auto& [size, c] : u_boxes) {
        const Eigen::Vector3d p = at.translation() - c;
        exact = std::min(exact, (p.cwiseAbs() - 0.5 * size).cwiseMax(0.0).norm() - r);
      }
      EXPECT_NEAR(d_bvh, exact, 1e-4) << at.translation().transpose();
      EXPECT_NEAR(d_prim, exact, 1e-4) << at.translation().transpose();
    }
    else EXPECT_LT(d_bvh, 0.0) << at.translation().transpose();
    hits += prim;
    hull_only += hull && !prim;
  }
  EXPECT_GT(compared, 300);
  EXPECT_GT(hits, 20);
  EXPECT_GT(hull_only, 5);  // the hull fills the U's notch
}

TEST(Meshes, ConvexHullOfAMeshObjectHoldsAllItsVertices) {
  const fs::path d = scratch("hull");
  write(d / "box.obj", boxObj({0.3, 0.2, 0.1}));
  ModelOptions o;
  o.base_directory = d.string();
  const RigidBody b = RigidBody::fromUrdfString(
      "<robot name='o'><link name='root'><collision><origin xyz='0 0 0.05'/><geometry><mesh filename='box.obj'/>"
      "</geometry></collision><collision><origin xyz='0.3 0 0'/><geometry><sphere radius='0.05'/></geometry>"
      "</collision></link></robot>",
      "object", o);
  const ikswitch::ConvexHull h = ikswitch::computeConvexHull(b);
  // The box's 8 corners are hull vertices (the sphere's polyhedron reaches x = 0.35).
  int corners = 0;
  for (const auto& v : h.vertices)
    if (std::abs(std::abs(v.x()) - 0.15) < 1e-6 && std::abs(std::abs(v.y()) - 0.1) < 1e-6) ++corners;
  EXPECT_GE(corners, 6);
  double xmax = -1;
  for (const auto& v : h.vertices) xmax = std::max(xmax, v.x());
  EXPECT_GT(xmax, 0.35 - 1e-9);
  for (const auto& f : h.faces)
    for (const auto& v : b.shapes[0].shape.mesh->vertices)
      EXPECT_LE(f.normal.dot(b.shapes[0].local * v - h.vertices[f.vertices[0]]), 1e-7);
}

// Stage 2 places a mesh object by the convex hull of its collision geometry: an
// L-shape as one OBJ of two boxes rests where the same L-shape of two URDF boxes does.
TEST(Meshes, PlacementsOfAMeshObjectAreThoseOfTheSameSolidAsPrimitives) {
  const fs::path d = scratch("placements");
  const Eigen::Vector3d size_a(0.36, 0.04, 0.034), size_b(0.04, 0.24, 0.034), centre_b(-0.16, 0.10, 0);
  write(d / "lshape.obj", boxesObj({{size_a, Eigen::Vector3d::Zero()}, {size_b, centre_b}}));
  ModelOptions o;
  o.base_directory = d.string();
  const RigidBody mesh = RigidBody::fromUrdfString(body("<mesh filename='lshape.obj'/>"), "mesh L", o);
  const RigidBody boxes = RigidBody::fromUrdfString(
      "<robot name='l'><link name='root'><collision><geometry><box size='0.36 0.04 0.034'/></geometry></collision>"
      "<collision><origin xyz='-0.16 0.10 0'/><geometry><box size='0.04 0.24 0.034'/></geometry></collision>"
      "</link></robot>",
      "box L");
  const ikswitch::ConvexHull hm = ikswitch::computeConvexHull(mesh), hb = ikswitch::computeConvexHull(boxes);
  ASSERT_EQ(hm.vertices.size(), hb.vertices.size());
  ASSERT_EQ(hm.faces.size(), hb.faces.size());
  for (const auto& v : hb.vertices) {
    double nearest = 1e9;
    for (const auto& w : hm.vertices) nearest = std::min(nearest, (v - w).norm());
    EXPECT_LT(nearest, 1e-6) << v.transpose();
  }
  ikswitch::SupportSurface table;
  table.name = "table";
  ikswitch::PlacementOptions po;
  po.lateral_samples = 1;  // no random perturbation: the same placements whatever the hulls' vertex order
  std::mt19937 rng(5);
  size_t compared = 0;
  for (int k = 0; k < 8; ++k) {  // objects held in 8 random orientations
    Pose object = Pose::Identity();
    object.translation() << 0.4, 0, 0.3;
    std::normal_distribution<double> n01;
    const Eigen::Quaterniond r(n01(rng), n01(rng), n01(rng), n01(rng));  // uniform once normalised
    object.linear() = r.normalized().toRotationMatrix();
    std::mt19937_64 rm(1), rb(1);
    const auto pm = ikswitch::placementCandidates(hm, object, {table}, rm, po);
    const auto pb = ikswitch::placementCandidates(hb, object, {table}, rb, po);
    ASSERT_EQ(pm.size(), pb.size());
    compared += pb.size();
    for (const auto& p : pb) {
      bool found = false;
      for (const auto& q : pm)
        found = found || (q.type == p.type && q.contacts.size() == p.contacts.size() &&
                          (q.pose.matrix() - p.pose.matrix()).cwiseAbs().maxCoeff() < 1e-6);
      EXPECT_TRUE(found) << "a placement of the box L-shape has no match among the mesh's:\n" << p.pose.matrix();
    }
  }
  EXPECT_GT(compared, 20u);
}
