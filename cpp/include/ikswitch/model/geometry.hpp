// Collision geometry (URDF primitives and triangle meshes), the options of
// reading a robot description, and rigid bodies read from URDF files.
#pragma once

#include <Eigen/Core>
#include <map>
#include <memory>
#include <optional>
#include <string>
#include <vector>

#include "ikswitch/core/pose_utils.hpp"

namespace ikswitch {

/// A triangle mesh in its shape frame, the URDF `scale` applied. Vertices are
/// welded (one vertex per distinct position) and degenerate triangles dropped;
/// triangles are counter-clockwise seen from outside when the file says so.
struct TriangleMesh {
  std::vector<Eigen::Vector3d> vertices;
  std::vector<Eigen::Vector3i> triangles;
  std::string file;       ///< the resolved file it was read from
  /// Edges used by one triangle only (holes) and by more than two (non-manifold).
  int open_edges = 0, nonmanifold_edges = 0;
  /// A closed surface: every edge shared by exactly two triangles, consistently
  /// oriented. Needed for a volume; not for collision checking.
  bool closed() const { return open_edges == 0 && nonmanifold_edges == 0 && consistent_; }
  /// Volume, centre of volume and the inertia tensor about it of the solid
  /// (unit density). Throws InvalidInput naming the file when not closed().
  struct Solid {
    double volume = 0;
    Eigen::Vector3d centroid = Eigen::Vector3d::Zero();
    Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();  ///< per unit density, about the centroid
  };
  Solid solid(const std::string& what) const;

  /// Builds a mesh from raw vertices and triangles (welding, dropping
  /// degenerate triangles, counting open and non-manifold edges). Throws
  /// InvalidInput naming `what` when nothing is left.
  static TriangleMesh fromTriangles(const std::vector<Eigen::Vector3d>& vertices,
                                    const std::vector<Eigen::Vector3i>& triangles, const std::string& what);

 private:
  bool consistent_ = true;  // every edge of two triangles traversed once in each direction
};

/// How FCL checks a mesh: as given (a bounding-volume hierarchy of OBB/RSS
/// nodes over its triangles) or as the convex hull of its vertices (Qhull;
/// conservative: it also covers the mesh's concavities). Flat meshes (no volume)
/// are always checked as given.
enum class MeshCollision { Bvh, Convex };

/// The default of ModelOptions::mesh_collision: the meshes as given. Measured
/// (benchmarks/bench_models.cpp and the README's "Robot descriptions"): one
/// hull per link is cheaper per check but wrong too often on real arms; on a
/// UR5 alone it reports self-collision in 46% of the configurations that are
/// free (the hull of the upper arm covers the shoulder), on an iiwa 6.5%, on a
/// Panda 0%. Checked as given, a mesh pair is first tested by its hulls and
/// oriented boxes (apart means apart, exactly), so only pairs close to contact
/// pay for the BVH traversal.
constexpr MeshCollision kDefaultMeshCollision = MeshCollision::Bvh;

/// "bvh" / "convex"; parseMeshCollision throws InvalidInput naming `what` for anything else.
const char* meshCollisionName(MeshCollision m);
MeshCollision parseMeshCollision(const std::string& name, const std::string& what = "mesh_collision");

/// A collision shape in its own frame (centred at the origin, cylinders along
/// z, as in URDF), or a triangle mesh in its file's frame.
struct Shape {
  enum class Type { Box, Cylinder, Sphere, Mesh };
  Type type = Type::Box;
  /// Box: full side lengths. Cylinder: (radius, length, 0). Sphere: (radius, 0, 0).
  /// Mesh: the URDF scale (already applied to `mesh`).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();
  std::shared_ptr<const TriangleMesh> mesh;      ///< Mesh only
  MeshCollision mesh_collision = kDefaultMeshCollision;  ///< Mesh only: how it is checked

  static Shape box(double x, double y, double z) { return {Type::Box, {x, y, z}, nullptr, MeshCollision::Bvh}; }
  static Shape cylinder(double radius, double length) {
    return {Type::Cylinder, {radius, length, 0}, nullptr, MeshCollision::Bvh};
  }
  static Shape sphere(double radius) { return {Type::Sphere, {radius, 0, 0}, nullptr, MeshCollision::Bvh}; }
  static Shape fromMesh(std::shared_ptr<const TriangleMesh> mesh, const Eigen::Vector3d& scale, MeshCollision m) {
    return {Type::Mesh, scale, std::move(mesh), m};
  }
  /// Centre and radius of a sphere holding the shape (the origin for primitives;
  /// the centre of the vertices' bounding box for meshes), in the shape frame.
  Eigen::Vector3d boundingCenter() const;
  double boundingRadius() const;
};

/// A shape placed in some body frame.
struct PlacedShape {
  std::string link;  ///< URDF link that owns the shape
  std::string name;  ///< the <collision name="..."> attribute, or the link name
  Pose local = Pose::Identity();
  Shape shape;
};


/// How a robot description is read: where `package://` URIs point, how meshes
/// are checked, where the links off the chain stand.
///
/// A mesh reference resolves as ROS tools do (resolveResource): `file://` and
/// absolute paths as they are; relative paths against the URDF's folder;
/// `package://NAME/rest` against, in this order, `packages[NAME]`, each folder of
/// `package_path`, of the environment variables IKSWITCH_PACKAGE_PATH and
/// ROS_PACKAGE_PATH (':'-separated), then the URDF's folder and each of its
/// ancestors; in each folder D the package is D itself when it is named NAME,
/// else D/NAME, D/NAME_description, D/share/NAME (and D/<NAME without
/// _description>); the first that holds the file wins.
struct ModelOptions {
  MeshCollision mesh_collision = kDefaultMeshCollision;  ///< how meshes are checked
  std::map<std::string, std::string> packages;  ///< package NAME -> its folder
  std::vector<std::string> package_path;        ///< folders that hold packages
  /// Folder that relative references are read against when the URDF is a string
  /// (a file's own folder otherwise). Empty: the current directory.
  std::string base_directory;
  /// Arms: positions of the movable joints off the chain (gripper fingers and
  /// other links hanging on them), by joint name. A joint not given stands at 0
  /// clamped into its limits; a mimic joint follows its master
  /// (multiplier * master + offset) unless given itself.
  std::map<std::string, double> joint_positions;
  /// Objects: kg/m^3. Links without an <inertial> get the mass, centre of mass and
  /// inertia of their collision geometry at this density (each shape a closed
  /// solid; overlapping shapes count twice). 0: such links have no mass.
  double density = 0.0;
};

/// A rigid body made of every link of a URDF joined by fixed joints to the root
/// link: the grasped object, or the static environment of a workcell.
/// Shapes and inertia are expressed in the root link frame.
struct RigidBody {
  std::string name;                 ///< URDF robot name
  std::string root_link;
  std::vector<PlacedShape> shapes;
  double mass = 0.0;                ///< kg, sum of the links' masses
  Eigen::Vector3d com = Eigen::Vector3d::Zero();          ///< centre of mass in the root frame
  Eigen::Matrix3d inertia = Eigen::Matrix3d::Zero();      ///< about the COM, root axes
  MeshCollision mesh_collision = kDefaultMeshCollision;  ///< how its meshes are checked

  /// Reads a URDF file. Throws InvalidInput if the file is missing or malformed,
  /// a mesh does not resolve or cannot be read, or a link hangs on a movable
  /// joint (a rigid body has none).
  static RigidBody fromUrdfFile(const std::string& path, const ModelOptions& options = {});
  static RigidBody fromUrdfString(const std::string& xml, const std::string& what = "URDF string",
                                  const ModelOptions& options = {});
};

}  // namespace ikswitch
