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

/// Collision shapes of one link, in the link frame. Throws InvalidInput for
/// geometry kinds ikswitch does not support (meshes).
std::vector<PlacedShape> linkCollisionShapes(const urdf::Link& link);

/// The chain from `base` to `tip`, fixed joints folded into the following
/// movable joint's origin (or into `tip_offset`), limits filled in, and the
/// shapes of every link rigidly attached to a chain frame.
struct ChainDescription {
  std::string robot_name;
  std::vector<ArmJoint> joints;
  Pose tip_offset = Pose::Identity();
  std::vector<double> lower, upper, velocity;
  std::vector<Arm::LinkShape> shapes;
};
ChainDescription extractChain(const urdf::ModelInterface& model, const std::string& base,
                              const std::string& tip, const std::string& what);

}  // namespace ikswitch::detail
