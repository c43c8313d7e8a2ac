#include "convert.hpp"

#include <ikswitch/core/error.hpp>

#include <sstream>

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

std::vector<std::pair<RigidBody, Pose>> toEnvironment(const py::handle& entries) {
  std::vector<std::pair<RigidBody, Pose>> env;
  for (auto e : entries) {
    if (py::isinstance<py::str>(e)) {
      env.emplace_back(RigidBody::fromUrdfFile(e.cast<std::string>()), Pose::Identity());
      continue;
    }
    auto t = e.cast<py::tuple>();
    if (t.size() != 2) throw InvalidInput("environment entries are URDF paths or (path, pose) pairs");
    env.emplace_back(RigidBody::fromUrdfFile(t[0].cast<std::string>()), toPose(t[1], "environment pose"));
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

}  // namespace ikswitch::py_convert
