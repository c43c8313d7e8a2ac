// ROS-style resolution of `package://` and relative references. Written here
// rather than taken from a library: ROS's resource_retriever needs a ROS
// installation (ament/catkin indexes), and the layouts of description packages
// installed from PyPI (example-robot-data, pybullet_data) are not indexed at all.
#include "ikswitch/model/resource_resolver.hpp"

#include <cstdlib>
#include <filesystem>
#include <set>

#include "ikswitch/core/error.hpp"

namespace fs = std::filesystem;

namespace ikswitch {

namespace {

std::vector<std::string> splitPath(const char* value) {
  std::vector<std::string> out;
  if (!value) return out;
  std::string s(value);
  size_t start = 0;
  while (start <= s.size()) {
    const size_t end = s.find(':', start);
    const std::string part = s.substr(start, end == std::string::npos ? std::string::npos : end - start);
    if (!part.empty()) out.push_back(part);
    if (end == std::string::npos) break;
    start = end + 1;
  }
  return out;
}

bool isFile(const fs::path& p) {
  std::error_code ec;
  return fs::is_regular_file(p, ec);
}

std::string normal(const fs::path& p) { return p.lexically_normal().string(); }

/// Candidate package roots of NAME inside (or at) folder `d`.
void packageRoots(const fs::path& d, const std::string& name, std::vector<fs::path>& out) {
  if (d.filename() == name) out.push_back(d);
  out.push_back(d / name);
  const std::string suffix = "_description";
  if (name.size() > suffix.size() && name.compare(name.size() - suffix.size(), suffix.size(), suffix) == 0)
    out.push_back(d / name.substr(0, name.size() - suffix.size()));
  else
    out.push_back(d / (name + suffix));
  out.push_back(d / "share" / name);
}

}  // namespace

std::vector<std::string> packageSearchPath(const ModelOptions& options) {
  std::vector<std::string> out = options.package_path;
  for (const char* var : {"IKSWITCH_PACKAGE_PATH", "ROS_PACKAGE_PATH"})
    for (const auto& d : splitPath(std::getenv(var))) out.push_back(d);
  return out;
}

std::string resolveResource(const std::string& uri, const std::string& urdf_directory, const ModelOptions& options,
                            const std::string& what) {
  if (uri.empty()) throw InvalidInput(what + ": empty file name");
  fs::path base = urdf_directory.empty() ? fs::path(options.base_directory) : fs::path(urdf_directory);
  if (base.empty()) base = fs::current_path();
  std::vector<fs::path> candidates;
  const std::string pkg = "package://", file = "file://";
  if (uri.compare(0, pkg.size(), pkg) == 0) {
    const std::string rest_all = uri.substr(pkg.size());
    const size_t slash = rest_all.find('/');
    const std::string name = rest_all.substr(0, slash);
    const std::string rest = slash == std::string::npos ? std::string() : rest_all.substr(slash + 1);
    if (name.empty() || rest.empty()) throw InvalidInput(what + ": '" + uri + "' is not package://NAME/path");
    auto it = options.packages.find(name);
    if (it != options.packages.end()) {
      fs::path root = it->second;
      if (root.is_relative()) root = base / root;
      candidates.push_back(root / rest);
    }
    std::vector<fs::path> roots;
    for (const auto& d : packageSearchPath(options)) packageRoots(fs::path(d), name, roots);
    // The URDF's folder and its ancestors: a description installed as files
    // (example-robot-data's robots/NAME/urdf/x.urdf, pybullet_data's
    // franka_panda/panda.urdf naming package://meshes/...).
    fs::path a = fs::absolute(base).lexically_normal();
    for (;;) {
      packageRoots(a, name, roots);
      if (!a.has_parent_path() || a.parent_path() == a) break;
      a = a.parent_path();
    }
    for (const auto& r : roots) candidates.push_back(r / rest);
  } else {
    fs::path p = uri.compare(0, file.size(), file) == 0 ? fs::path(uri.substr(file.size())) : fs::path(uri);
    candidates.push_back(p.is_absolute() ? p : base / p);
  }
  std::set<std::string> seen;
  std::string tried;
  for (const auto& c : candidates) {
    const std::string s = normal(c);
    if (!seen.insert(s).second) continue;
    if (isFile(c)) return s;
    tried += (tried.empty() ? "" : ", ") + s;
  }
  std::string hint;
  if (uri.compare(0, pkg.size(), pkg) == 0)
    hint = "; give the package's folder (C++ ModelOptions::packages, Python packages={NAME: folder}, a task file's "
           "packages:) or put its parent on IKSWITCH_PACKAGE_PATH";
  throw InvalidInput(what + ": cannot resolve '" + uri + "' (looked in: " + tried + ")" + hint);
}

}  // namespace ikswitch
