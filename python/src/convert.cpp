#include "convert.hpp"

#include <ikswitch/core/error.hpp>

#include <cmath>
#include <sstream>

#include <pybind11/stl.h>

namespace ikswitch::py_convert {

namespace {
using Array = py::array_t<double, py::array::c_style | py::array::forcecast>;

Array asArray(const py::handle& obj, const std::string& what) {
  if (obj.is_none()) throw InvalidInput(what + ": got None");
  Array a = Array::ensure(obj);
  if (!a)
    throw InvalidInput(what + ": expected an array of numbers, got " +
                       std::string(py::str(py::type::handle_of(obj).attr("__name__"))));
  return a;
}

std::string shapeOf(const Array& a) {
  std::ostringstream s;
  s << "(";
  for (py::ssize_t i = 0; i < a.ndim(); ++i) s << (i ? ", " : "") << a.shape(i);
  s << (a.ndim() == 1 ? ",)" : ")");
  return s.str();
}
}  // namespace

bool isBool(const py::handle& obj) {
  if (PyBool_Check(obj.ptr())) return true;
  const auto type = py::type::handle_of(obj);
  if (std::string(py::str(type.attr("__module__"))) != "numpy") return false;
  const std::string name = py::str(type.attr("__name__"));
  return name == "bool_" || name == "bool";  // numpy 1 and numpy 2
}

Pose toPose(const py::handle& obj, const std::string& what) {
  Array a = asArray(obj, what);
  if (a.ndim() != 2 || a.shape(0) != 4 || a.shape(1) != 4)
    throw InvalidInput(what + ": a pose must be a 4x4 array, got shape " + shapeOf(a));
  Eigen::Matrix4d T = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data());
  return checkedPose(T, what);
}

Eigen::VectorXd toJointVector(const py::handle& obj, int n, const std::string& what) {
  Array a = asArray(obj, what);
  if (a.ndim() != 1)
    throw InvalidInput(what + ": a joint vector must be 1-D, got shape " + shapeOf(a));
  Eigen::VectorXd q = Eigen::Map<const Eigen::VectorXd>(a.data(), a.shape(0));
  checkJointVector(q, n, what);
  return q;
}

Eigen::MatrixXd toJointBatch(const py::handle& obj, int n, const std::string& what) {
  Array a = asArray(obj, what);
  if (a.ndim() == 1) return toJointVector(obj, n, what).transpose();
  if (a.ndim() != 2 || a.shape(1) != n)
    throw InvalidInput(what + ": expected an (m, " + std::to_string(n) + ") array, got shape " + shapeOf(a));
  Eigen::MatrixXd Q = Eigen::Map<const Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>>(
      a.data(), a.shape(0), a.shape(1));
  if (!Q.allFinite()) throw InvalidInput(what + ": joint values contain NaN or infinity");
  return Q;
}

std::vector<Pose> toPoseBatch(const py::handle& obj, const std::string& what) {
  Array a = asArray(obj, what);
  if (a.ndim() == 2) return {toPose(obj, what)};
  if (a.ndim() != 3 || a.shape(1) != 4 || a.shape(2) != 4)
    throw InvalidInput(what + ": expected an (m, 4, 4) array of poses, got shape " + shapeOf(a));
  std::vector<Pose> out;
  for (py::ssize_t k = 0; k < a.shape(0); ++k) {
    Eigen::Matrix4d T = Eigen::Map<const Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(a.data() + 16 * k);
    out.push_back(checkedPose(T, what + "[" + std::to_string(k) + "]"));
  }
  return out;
}

namespace {
std::string pathString(const py::handle& obj, const std::string& what) {
  if (py::isinstance<py::str>(obj)) return obj.cast<std::string>();
  if (py::hasattr(obj, "__fspath__")) return py::str(obj.attr("__fspath__")()).cast<std::string>();
  throw InvalidInput(what + ": expected a path, got " + std::string(py::repr(obj)));
}

bool isPathLike(const py::handle& obj) { return py::isinstance<py::str>(obj) || py::hasattr(obj, "__fspath__"); }
}  // namespace

ModelOptions toModelOptions(const py::handle& mesh_collision, const py::handle& packages, const py::handle& package_path,
                            const py::handle& joint_positions, const py::handle& density) {
  ModelOptions o;
  if (!mesh_collision.is_none()) {
    if (!py::isinstance<py::str>(mesh_collision))
      throw InvalidInput("mesh_collision: expected \"bvh\" or \"convex\", got " + std::string(py::repr(mesh_collision)));
    o.mesh_collision = parseMeshCollision(mesh_collision.cast<std::string>());
  }
  if (!packages.is_none()) {
    if (!py::isinstance<py::dict>(packages))
      throw InvalidInput("packages: expected a dict {package name: folder}, got " + std::string(py::repr(packages)));
    for (auto [k, v] : packages.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw InvalidInput("packages: a package name must be a string, got " + std::string(py::repr(k)));
      o.packages[k.cast<std::string>()] = pathString(v, "packages['" + k.cast<std::string>() + "']");
    }
  }
  if (!package_path.is_none()) {
    if (isPathLike(package_path))
      throw InvalidInput("package_path: expected a list of folders, got " + std::string(py::repr(package_path)));
    for (auto d : package_path) o.package_path.push_back(pathString(d, "package_path"));
  }
  if (!joint_positions.is_none()) {
    if (!py::isinstance<py::dict>(joint_positions))
      throw InvalidInput("joint_positions: expected a dict {joint name: value}, got " + std::string(py::repr(joint_positions)));
    for (auto [k, v] : joint_positions.cast<py::dict>()) {
      if (!py::isinstance<py::str>(k)) throw InvalidInput("joint_positions: a joint name must be a string");
      if (isBool(v) || !(py::isinstance<py::float_>(v) || py::isinstance<py::int_>(v) || py::hasattr(v, "__float__")))
        throw InvalidInput("joint_positions['" + k.cast<std::string>() + "']: expected a number, got " + std::string(py::repr(v)));
      o.joint_positions[k.cast<std::string>()] = v.cast<double>();
    }
  }
  if (!density.is_none()) {
    if (isBool(density) || !(py::isinstance<py::float_>(density) || py::isinstance<py::int_>(density)))
      throw InvalidInput("density: expected a number (kg/m^3), got " + std::string(py::repr(density)));
    o.density = density.cast<double>();
    if (!std::isfinite(o.density) || o.density <= 0)
      throw InvalidInput("density: must be a positive number (kg/m^3), got " + std::string(py::repr(density)));
  }
  return o;
}

RigidBody toRigidBody(const py::handle& obj, const std::string& what) {
  if (py::isinstance<RigidBody>(obj)) return obj.cast<RigidBody>();
  if (isPathLike(obj)) return RigidBody::fromUrdfFile(pathString(obj, what));
  throw InvalidInput(what + ": expected a URDF path or a RigidBody, got " + std::string(py::repr(obj)));
}

std::vector<std::pair<RigidBody, Pose>> toEnvironment(const py::handle& entries) {
  std::vector<std::pair<RigidBody, Pose>> env;
  for (auto e : entries) {
    if (isPathLike(e) || py::isinstance<RigidBody>(e)) {
      env.emplace_back(toRigidBody(e, "environment"), Pose::Identity());
      continue;
    }
    if (!py::isinstance<py::tuple>(e) && !py::isinstance<py::list>(e))
      throw InvalidInput("environment entries are URDF paths, RigidBody objects or (either, pose) pairs");
    auto t = e.cast<py::sequence>();
    if (t.size() != 2) throw InvalidInput("environment entries are URDF paths, RigidBody objects or (either, pose) pairs");
    env.emplace_back(toRigidBody(t[0], "environment"), toPose(t[1], "environment pose"));
  }
  return env;
}

py::array_t<double> fromPose(const Pose& T) {
  py::array_t<double> out({4, 4});
  Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>>(out.mutable_data()) = T.matrix();
  return out;
}

py::array_t<double> fromRows(const std::vector<Eigen::VectorXd>& rows, int n) {
  py::array_t<double> out({static_cast<py::ssize_t>(rows.size()), static_cast<py::ssize_t>(n)});
  double* p = out.mutable_data();
  for (const auto& r : rows)
    for (int i = 0; i < n; ++i) *p++ = r[i];
  return out;
}

py::array_t<double> fromPoses(const std::vector<Pose>& poses) {
  py::array_t<double> out({static_cast<py::ssize_t>(poses.size()), py::ssize_t(4), py::ssize_t(4)});
  double* p = out.mutable_data();
  for (const auto& T : poses)
    for (int r = 0; r < 4; ++r)
      for (int c = 0; c < 4; ++c) *p++ = T.matrix()(r, c);
  return out;
}

}  // namespace ikswitch::py_convert
