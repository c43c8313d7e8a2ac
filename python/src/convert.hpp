// Conversions between numpy arrays and ikswitch types, with errors that say
// what is wrong (shape, size, NaN) instead of pybind11's generic signature dump.
#pragma once

#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>

#include <ikswitch/model/geometry.hpp>
#include <ikswitch/core/pose_utils.hpp>

#include <Eigen/Core>
#include <string>
#include <vector>

namespace ikswitch::py_convert {

namespace py = pybind11;

/// A 4x4 rigid transform from any array-like; raises ValueError otherwise.
Pose toPose(const py::handle& obj, const std::string& what);
/// True for Python's bool and numpy's bool_ (not for ints or other truthy objects).
bool isBool(const py::handle& obj);
/// A joint vector of `n` finite values.
Eigen::VectorXd toJointVector(const py::handle& obj, int n, const std::string& what);
/// An (m, n) batch of joint vectors (a 1-D vector is a batch of one).
Eigen::MatrixXd toJointBatch(const py::handle& obj, int n, const std::string& what);
/// An (m, 4, 4) batch of poses (a single 4x4 is a batch of one).
std::vector<Pose> toPoseBatch(const py::handle& obj, const std::string& what);

/// Reading options from the Python keywords (None: the default): mesh_collision
/// "bvh" / "convex", packages {name: folder}, package_path [folder, ...],
/// joint_positions {joint: value}, density (kg/m^3).
ModelOptions toModelOptions(const py::handle& mesh_collision, const py::handle& packages, const py::handle& package_path,
                            const py::handle& joint_positions = py::none(), const py::handle& density = py::none());

/// A rigid body from a RigidBody or a URDF path (str or os.PathLike).
RigidBody toRigidBody(const py::handle& obj, const std::string& what);

/// Environment bodies from URDF paths, RigidBody objects, or (either, 4x4 pose) pairs.
std::vector<std::pair<RigidBody, Pose>> toEnvironment(const py::handle& entries);

py::array_t<double> fromPose(const Pose& T);
/// Rows of an (m, n) array; (0, n) when empty.
py::array_t<double> fromRows(const std::vector<Eigen::VectorXd>& rows, int n);
/// Poses as a (k, 4, 4) array.
py::array_t<double> fromPoses(const std::vector<Pose>& poses);

}  // namespace ikswitch::py_convert
