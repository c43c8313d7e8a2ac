// Internal: reading URDF with urdfdom into ikswitch's own structures.
#pragma once

#include <urdf_model/model.h>
#include <urdf_world/types.h>

#include <string>
#include <vector>

#include "ikswitch/model/arm.hpp"
#include "ikswitch/model/geometry.hpp"

namespace ikswitch::detail {

/// Parses URDF text; throws InvalidInput naming `what` when it is not a valid URDF.
urdf::ModelInterfaceSharedPtr parseUrdf(const std::string& xml, const std::string& what);
/// Reads a whole file; throws InvalidInput when it cannot be read.
std::string readFile(const std::string& path, const std::string& what);

Pose toPose(const urdf::Pose& p);

/// Reads the collision geometry of links: primitives, and meshes resolved
/// against `urdf_dir` and the options' packages (resource_resolver.hpp), read
/// with assimp and checked as `options.mesh_collision` says.
struct ShapeReader {
  std::string urdf_dir;  ///< the URDF's folder; empty for a string (options.base_directory, else the cwd)
  const ModelOptions& options;
  MeshCollision mesh_collision;  ///< how the model's meshes are checked (options.mesh_collision)
  /// Collision shapes of one link, in the link frame. Throws InvalidInput naming
  /// the link (and the file) for a bad size, an unresolved, unreadable, corrupt or
  /// empty mesh, or a zero scale.
  std::vector<PlacedShape> linkShapes(const urdf::Link& link) const;
};

/// RigidBody::fromUrdf*: `urdf_dir` as in ShapeReader.
RigidBody rigidBodyFromUrdf(const std::string& xml, const std::string& what, const std::string& urdf_dir,
                            const ModelOptions& options);

/// The chain from `base` to `tip`, fixed joints folded into the following
/// movable joint's origin (or into `tip_offset`), limits filled in (+-inf for
/// continuous joints), and the shapes of every link attached to a chain frame:
/// through fixed joints, or through movable joints off the chain (fingers) at
/// the positions ModelOptions::joint_positions says.
struct ChainDescription {
  std::string robot_name;
  std::vector<ArmJoint> joints;
  Pose tip_offset = Pose::Identity();
  std::vector<double> lower, upper, velocity;
  std::vector<Arm::LinkShape> shapes;
};
ChainDescription extractChain(const urdf::ModelInterface& model, const std::string& base,
                              const std::string& tip, const std::string& what, const ShapeReader& shapes);

}  // namespace ikswitch::detail
