// Where the files a robot description names (meshes, `package://` URIs) are,
// resolved as ROS tools resolve them; see ModelOptions (geometry.hpp).
#pragma once

#include <string>
#include <vector>

#include "ikswitch/model/geometry.hpp"

namespace ikswitch {

/// The folders `package://` URIs are searched in, before the URDF's own folder
/// and its ancestors: `options.package_path`, then IKSWITCH_PACKAGE_PATH, then
/// ROS_PACKAGE_PATH (each ':'-separated).
std::vector<std::string> packageSearchPath(const ModelOptions& options);

/// The file a URI of a robot description names: `package://NAME/rest`,
/// `file://path`, an absolute path, or a path relative to `urdf_directory`
/// (empty: `options.base_directory`, else the current directory). Throws
/// InvalidInput, "<what>: cannot resolve '<uri>' (looked in: <every candidate>)",
/// when no candidate is a file.
std::string resolveResource(const std::string& uri, const std::string& urdf_directory, const ModelOptions& options,
                            const std::string& what);

}  // namespace ikswitch
