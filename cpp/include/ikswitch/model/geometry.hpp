// Collision primitives and rigid bodies read from URDF files.
#pragma once

#include <Eigen/Core>
#include <string>
#include <vector>

#include "ikswitch/core/pose_utils.hpp"

namespace ikswitch {

/// A collision primitive in its own frame (centred at the origin, cylinders
/// along z, as in URDF).
struct Shape {
  enum class Type { Box, Cylinder, Sphere };
  Type type = Type::Box;
  /// Box: full side lengths. Cylinder: (radius, length, 0). Sphere: (radius, 0, 0).
  Eigen::Vector3d size = Eigen::Vector3d::Zero();

  static Shape box(double x, double y, double z) { return {Type::Box, {x, y, z}}; }
  static Shape cylinder(double radius, double length) { return {Type::Cylinder, {radius, length, 0}}; }
  static Shape sphere(double radius) { return {Type::Sphere, {radius, 0, 0}}; }
  /// Radius of the smallest origin-centred sphere holding the shape.
  double boundingRadius() const;
};

/// A shape placed in some body frame.
struct PlacedShape {
  std::string link;  ///< URDF link that owns the shape
  std::string name;  ///< the <collision name="..."> attribute, or the link name
  Pose local = Pose::Identity();
  Shape shape;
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

  /// Reads a URDF file. Throws InvalidInput if the file is missing or malformed,
  /// or if a link hangs on a movable joint (a rigid body has none).
  static RigidBody fromUrdfFile(const std::string& path);
  static RigidBody fromUrdfString(const std::string& xml, const std::string& what = "URDF string");
};

}  // namespace ikswitch
