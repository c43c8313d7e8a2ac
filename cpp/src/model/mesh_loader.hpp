// Internal: triangle meshes read from files with assimp (STL, OBJ, DAE and the
// other formats assimp reads).
#pragma once

#include <Eigen/Core>
#include <memory>
#include <string>

#include "ikswitch/model/geometry.hpp"

namespace ikswitch::detail {

/// The mesh of a resolved file with `scale` applied (a negative scale mirrors it;
/// the triangles are turned to keep their orientation). Every node of the file is
/// applied with its transform, as ROS tools do, Collada's unit included and its
/// up axis ignored (URDF meshes are z-up as authored). Files are read once per
/// process (cached by path, size and modification time). Throws InvalidInput
/// naming `what` and the file for an unreadable or corrupt file, a file without
/// triangles, or a zero or non-finite scale.
std::shared_ptr<const TriangleMesh> loadMesh(const std::string& path, const Eigen::Vector3d& scale,
                                             const std::string& what);

}  // namespace ikswitch::detail
