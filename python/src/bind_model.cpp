// Bindings of the model: rigid bodies (objects, environments) and arms.
#include <algorithm>
#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <cmath>
#include <limits>
#include <optional>
#include <string>

#include <ikswitch/core/error.hpp>
#include <ikswitch/model/arm.hpp>
#include <ikswitch/model/geometry.hpp>
#include <ikswitch/model/resource_resolver.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_convert;

namespace ikswitch::py_bind {

namespace {
const char* shapeTypeName(Shape::Type t) {
  switch (t) {
    case Shape::Type::Box: return "box";
    case Shape::Type::Cylinder: return "cylinder";
    case Shape::Type::Sphere: return "sphere";
    case Shape::Type::Mesh: return "mesh";
  }
  return "?";
}
}  // namespace

py::dict shapeDict(const PlacedShape& s) {
  py::dict d;
  d["link"] = s.link;
  d["name"] = s.name;
  d["type"] = shapeTypeName(s.shape.type);
  d["size"] = std::vector<double>{s.shape.size.x(), s.shape.size.y(), s.shape.size.z()};
  d["pose"] = fromPose(s.local);
  if (s.shape.type == Shape::Type::Mesh && s.shape.mesh) {
    const auto& m = *s.shape.mesh;
    d["file"] = m.file;
    d["mesh_collision"] = meshCollisionName(s.shape.mesh_collision);
    d["closed"] = m.closed();
    py::array_t<double> v({static_cast<py::ssize_t>(m.vertices.size()), py::ssize_t(3)});
    double* pv = v.mutable_data();
    for (const auto& x : m.vertices) pv = std::copy(x.data(), x.data() + 3, pv);
    py::array_t<int> t({static_cast<py::ssize_t>(m.triangles.size()), py::ssize_t(3)});
    int* pt = t.mutable_data();
    for (const auto& x : m.triangles) pt = std::copy(x.data(), x.data() + 3, pt);
    d["vertices"] = v;
    d["triangles"] = t;
  }
  return d;
}

// Redundancy options from Python: None, or a dict with 'joint' (str), 'samples' (int)
// and/or 'values' (numbers); anything else names what is wrong.
std::optional<RedundancyOptions> toRedundancy(const py::object& obj) {
  if (obj.is_none()) return std::nullopt;
  if (!py::isinstance<py::dict>(obj))
    throw InvalidInput("redundancy must be a dict with 'joint', 'samples' or 'values' (or None), got " +
                       std::string(py::repr(obj)));
  RedundancyOptions r;
  for (const auto& kv : obj.cast<py::dict>()) {
    const std::string key = py::str(kv.first);
    const py::handle v = kv.second;
    if (key == "joint") {
      if (v.is_none()) continue;
      if (!py::isinstance<py::str>(v)) throw InvalidInput("redundancy 'joint' must be a joint name, got " + std::string(py::repr(v)));
      r.joint = v.cast<std::string>();
    } else if (key == "samples") {
      if (v.is_none()) continue;
      if (isBool(v) || !py::isinstance<py::int_>(v))
        throw InvalidInput("redundancy 'samples' must be an integer, got " + std::string(py::repr(v)));
      const long long n = v.cast<long long>();
      r.samples = static_cast<int>(std::max<long long>(std::min<long long>(n, 1 << 30), -1));
    } else if (key == "values") {
      if (v.is_none()) continue;
      if (py::isinstance<py::str>(v) || !py::isinstance<py::sequence>(v) || py::len(v) == 0)
        throw InvalidInput("redundancy 'values' must be a non-empty list of numbers, got " + std::string(py::repr(v)));
      for (const auto& x : v.cast<py::sequence>()) {
        if (isBool(x) || !(py::isinstance<py::float_>(x) || py::isinstance<py::int_>(x)))
          throw InvalidInput("redundancy 'values' must be numbers, got " + std::string(py::repr(x)));
        r.values.push_back(x.cast<double>());
      }
    } else {
      throw InvalidInput("redundancy: unknown key '" + key + "' (known: joint, samples, values)");
    }
  }
  return r;
}

py::object fromRedundancy(const Arm& a) {
  const auto& r = a.ikOptions().redundancy;
  if (!r) return py::none();
  py::dict d;
  d["joint"] = r->joint;
  d["samples"] = r->samples ? py::object(py::int_(*r->samples)) : py::object(py::none());
  d["values"] = r->values;
  return std::move(d);
}

namespace {

/// resolve_resource and package_search_path: where package:// URIs point.
void bindResources(py::module_& m) {
  m.def("resolve_resource", [](const std::string& uri, const py::object& base_dir, const py::object& packages,
                               const py::object& package_path) {
          const ModelOptions o = toModelOptions(py::none(), packages, package_path);
          return resolveResource(uri, base_dir.is_none() ? std::string() : py::str(base_dir).cast<std::string>(), o,
                                 "resolve_resource");
        }, py::arg("uri"), py::kw_only(), py::arg("base_dir") = py::none(), py::arg("packages") = py::none(),
        py::arg("package_path") = py::none(),
        R"doc(The file a robot description's URI names, resolved as a URDF's meshes are.

uri: package://NAME/path, file://path, an absolute path or a path relative to base_dir
(default: the current directory; a URDF's own folder when reading one).
packages: {NAME: folder}; package_path: folders holding packages, searched before
IKSWITCH_PACKAGE_PATH and ROS_PACKAGE_PATH; then base_dir and its ancestors.
Raises InvalidInputError naming the URI and every place looked.)doc");
  m.def("package_search_path", [](const py::object& package_path) {
          return packageSearchPath(toModelOptions(py::none(), py::none(), package_path));
        }, py::arg("package_path") = py::none(),
        "The folders package:// URIs are searched in before the URDF's own folder and its ancestors.");
}

/// RigidBody: an object or environment body read from a URDF.
void bindRigidBody(py::module_& m) {
  py::class_<RigidBody>(m, "RigidBody", R"doc(A rigid body (object or environment) read from a URDF with fixed joints only.

RigidBody.from_urdf(path, *, mesh_collision=None, packages=None, package_path=None, density=None)
  mesh_collision: "bvh" (meshes as given; the default) or "convex" (one hull per mesh).
  packages, package_path: where package:// URIs point (see resolve_resource).
  density: kg/m^3; links without <inertial> get the mass properties of their closed
           collision geometry at this density (a mesh must be a closed surface).)doc")
      .def_static("from_urdf", [](const py::object& path, const py::object& mesh_collision, const py::object& packages,
                                  const py::object& package_path, const py::object& density) {
             if (!py::isinstance<py::str>(path) && !py::hasattr(path, "__fspath__"))
               throw InvalidInput("RigidBody.from_urdf: expected a path, got " + std::string(py::repr(path)));
             const std::string p = py::str(path).cast<std::string>();
             return RigidBody::fromUrdfFile(p, toModelOptions(mesh_collision, packages, package_path, py::none(), density));
           }, py::arg("path"), py::kw_only(), py::arg("mesh_collision") = py::none(), py::arg("packages") = py::none(),
           py::arg("package_path") = py::none(), py::arg("density") = py::none())
      .def_property_readonly("mesh_collision", [](const RigidBody& b) { return meshCollisionName(b.mesh_collision); })
      .def_readonly("name", &RigidBody::name)
      .def_readonly("root_link", &RigidBody::root_link)
      .def_readonly("mass", &RigidBody::mass)
      .def_property_readonly("com", [](const RigidBody& b) { return Eigen::Vector3d(b.com); })
      .def_property_readonly("inertia", [](const RigidBody& b) { return Eigen::Matrix3d(b.inertia); })
      .def_property_readonly("shapes", [](const RigidBody& b) {
        py::list l;
        for (const auto& s : b.shapes) l.append(shapeDict(s));
        return l;
      });
}

/// Arm's constructor from Python's arguments (see its docstring).
Arm makeArm(const std::string& path, const std::string& base, const std::string& tip, const py::object& base_pose,
            const py::object& acc, const py::object& expected_dof, const py::object& redundancy,
            const py::object& mesh_collision, const py::object& packages, const py::object& package_path,
            const py::object& joint_positions, const py::object& acceleration_time) {
  const Pose B = base_pose.is_none() ? Pose::Identity() : toPose(base_pose, "base_pose");
  int expected = -1;
  if (!expected_dof.is_none()) {
    if (isBool(expected_dof) || !py::isinstance<py::int_>(expected_dof) || expected_dof.cast<long long>() < 1)
      throw InvalidInput("expected_dof must be a positive integer, got " + std::string(py::repr(expected_dof)));
    expected = static_cast<int>(std::min<long long>(expected_dof.cast<long long>(), 1 << 20));
  }
  Arm a(path, base, tip, B, toModelOptions(mesh_collision, packages, package_path, joint_positions));
  if (expected >= 0 && a.dof() != expected) {
    std::string joints;
    for (const auto& j : a.jointNames()) joints += (joints.empty() ? "" : ", ") + j;
    throw InvalidInput("arm chain '" + base + "' -> '" + tip + "' has " + std::to_string(a.dof()) +
                       " joints (" + joints + "), expected_dof is " + std::to_string(expected));
  }
  if (py::isinstance<py::dict>(acc)) {  // {joint name: limit}
    auto d = acc.cast<py::dict>();
    Eigen::VectorXd v(a.dof());
    const auto names = a.jointNames();
    for (int i = 0; i < a.dof(); ++i) {
      if (!d.contains(names[i])) throw InvalidInput("acceleration_limits: no value for joint '" + names[i] + "'");
      v[i] = d[py::str(names[i])].cast<double>();
    }
    a = a.withAccelerationLimits(v);
  } else if (!acc.is_none()) {
    a = a.withAccelerationLimits(toJointVector(acc, a.dof(), "acceleration_limits"));
  } else if (!acceleration_time.is_none()) {
    const double t = isBool(acceleration_time) ? -1.0 : acceleration_time.cast<double>();
    if (!(t > 0) || !std::isfinite(t))
      throw InvalidInput("acceleration_time must be a positive number of seconds, got " +
                         std::string(py::repr(acceleration_time)));
    Eigen::VectorXd v = a.velocityLimits();
    for (int i = 0; i < v.size(); ++i)
      v[i] = std::isfinite(v[i]) && v[i] > 0 ? v[i] / t : std::numeric_limits<double>::infinity();
    a = a.withAccelerationLimits(v);
  }
  if (!redundancy.is_none()) {
    IkOptions o;
    o.redundancy = toRedundancy(redundancy);
    a = a.withIkOptions(o);
  }
  return a;
}

/// Arm: the class, its constructor and its model's properties (limits, IK method, redundancy).
py::class_<Arm> bindArmClass(py::module_& m) {
  return py::class_<Arm>(m, "Arm", R"doc(A serial arm read from a URDF chain.

Arm(urdf_path, base_link, tip_link, base_pose=None, acceleration_limits=None, expected_dof=None, *,
    redundancy=None, mesh_collision=None, packages=None, package_path=None, joint_positions=None,
    acceleration_time=None)
  base_pose: 4x4 world pose of the base link (identity by default).
  acceleration_limits: one value per joint, or a dict {joint name: value}.
  acceleration_time: without acceleration_limits, each joint's velocity limit divided by this (s:
    full speed from rest in that time); None: no acceleration limits.
  expected_dof: when given, a chain with another number of joints is an error.
  redundancy: 7-joint arms only: how ik() resolves the redundancy, a dict
    {"joint": name, "samples": n} or {"joint": name, "values": [...]}: the joint is
    held at each value (default: the centres of 8 equal cells of its range) and the
    other six are solved in every branch. Default joint: the first of joints 3, 7,
    1, 5, 2, 4, 6 whose holding leaves a closed form (iiwa: 3, Panda: 7), else 3.
  mesh_collision: "bvh" (meshes as given; the default) or "convex" (one hull per mesh).
  packages, package_path: where package:// URIs point (see resolve_resource).
  joint_positions: {joint: value} for movable joints off the chain (gripper fingers);
                   others stand at 0 clamped into their limits, mimic joints follow their master.)doc")
      .def(py::init(&makeArm),
           py::arg("urdf_path"), py::arg("base_link"), py::arg("tip_link"), py::arg("base_pose") = py::none(),
           py::arg("acceleration_limits") = py::none(), py::arg("expected_dof") = py::none(), py::kw_only(),
           py::arg("redundancy") = py::none(), py::arg("mesh_collision") = py::none(), py::arg("packages") = py::none(),
           py::arg("package_path") = py::none(), py::arg("joint_positions") = py::none(),
           py::arg("acceleration_time") = py::none())
      .def_property_readonly("mesh_collision", [](const Arm& a) { return meshCollisionName(a.meshCollision()); })
      .def("with_mesh_collision", [](const Arm& a, const std::string& mode) {
             return a.withMeshCollision(parseMeshCollision(mode));
           }, py::arg("mode"), "The same arm with its meshes checked as \"bvh\" or \"convex\".")
      .def_property_readonly("dof", &Arm::dof)
      .def_property_readonly("name", &Arm::name)
      .def_property_readonly("base_link", &Arm::baseLink)
      .def_property_readonly("tip_link", &Arm::tipLink)
      .def_property_readonly("base_pose", [](const Arm& a) { return fromPose(a.basePose()); })
      .def_property_readonly("joint_names", &Arm::jointNames)
      .def_property_readonly("lower", [](const Arm& a) { return Eigen::VectorXd(a.lower()); })
      .def_property_readonly("upper", [](const Arm& a) { return Eigen::VectorXd(a.upper()); })
      .def_property_readonly("velocity_limits", [](const Arm& a) { return Eigen::VectorXd(a.velocityLimits()); })
      .def_property_readonly("acceleration_limits", [](const Arm& a) { return Eigen::VectorXd(a.accelerationLimits()); })
      .def_property_readonly("has_analytic_ik", &Arm::hasAnalyticIk)
      .def_property_readonly("analytic_ik_reason", &Arm::analyticIkReason)
      .def_property_readonly("ik_method", &Arm::ikMethod, "Which solver ik() uses, in words.")
      .def_property_readonly("redundancy", &fromRedundancy,
                             "7-joint arms: the redundancy in force, {'joint', 'samples', 'values'}; None otherwise.")
      .def_property_readonly("redundancy_joint", &Arm::redundancyJoint,
                             "Index of the joint held by ik() (-1 unless the arm has 7 joints).")
      .def_property_readonly("link_shapes", [](const Arm& a) {
        py::list l;
        for (const auto& s : a.linkShapes()) {
          py::dict d = shapeDict(s.placed);
          d["frame"] = s.frame;
          l.append(d);
        }
        return l;
      });
}

/// Arm's forward kinematics: at another base pose, limits, FK, frame poses, Jacobians (single and batched).
void bindArmKinematics(py::class_<Arm>& c) {
  c.def("with_base_pose", [](const Arm& a, const py::object& T) { return a.withBasePose(toPose(T, "base_pose")); },
           py::arg("base_pose"), "The same arm at another base pose.")
      .def("within_limits", [](const Arm& a, const py::object& q, double tol) {
             return a.withinLimits(toJointVector(q, a.dof(), "q"), tol);
           }, py::arg("q"), py::arg("tol") = 0.0)
      .def("fk", [](const Arm& a, const py::object& q) { return fromPose(a.fk(toJointVector(q, a.dof(), "q"))); },
           py::arg("q"), "World pose (4x4) of the tip.")
      .def("fk_batch", [](const Arm& a, const py::object& qs) {
             const Eigen::MatrixXd Q = toJointBatch(qs, a.dof(), "qs");
             py::array_t<double> out({static_cast<py::ssize_t>(Q.rows()), py::ssize_t(4), py::ssize_t(4)});
             double* p = out.mutable_data();
             {
               py::gil_scoped_release release;
               for (Eigen::Index k = 0; k < Q.rows(); ++k, p += 16) {
                 Eigen::Map<Eigen::Matrix<double, 4, 4, Eigen::RowMajor>> out_k(p);
                 out_k = a.fk(Q.row(k).transpose()).matrix();
               }
             }
             return out;
           }, py::arg("qs"), "Tip poses of an (m, n) batch: an (m, 4, 4) array.")
      .def("frame_poses", [](const Arm& a, const py::object& q) {
             std::vector<Pose> f;
             a.framePoses(toJointVector(q, a.dof(), "q"), f);
             py::list l;
             for (const auto& T : f) l.append(fromPose(T));
             return l;
           }, py::arg("q"), "World poses of the base frame and of the frame after each joint.")
      .def("jacobian", [](const Arm& a, const py::object& q) {
             return Eigen::MatrixXd(a.jacobian(toJointVector(q, a.dof(), "q")));
           }, py::arg("q"), "Geometric Jacobian (6 x n) at the tip, world axes, rows (v; w).")
      .def("jacobian_batch", [](const Arm& a, const py::object& qs) {
             const Eigen::MatrixXd Q = toJointBatch(qs, a.dof(), "qs");
             const int n = a.dof();
             py::array_t<double> out({static_cast<py::ssize_t>(Q.rows()), py::ssize_t(6), py::ssize_t(n)});
             double* p = out.mutable_data();
             {
               py::gil_scoped_release release;
               for (Eigen::Index k = 0; k < Q.rows(); ++k, p += 6 * n) {
                 Eigen::Map<Eigen::Matrix<double, 6, Eigen::Dynamic, Eigen::RowMajor>> out_k(p, 6, n);
                 out_k = a.jacobian(Q.row(k).transpose());
               }
             }
             return out;
           }, py::arg("qs"), "Jacobians of an (m, n) batch: an (m, 6, n) array.");
}

/// Arm's inverse kinematics: every solution (batched too), each solver alone, differential IK,
/// the limit score, and the redundancy options.
void bindArmIk(py::class_<Arm>& c) {
  c.def("ik", [](const Arm& a, const py::object& T) {
             const Pose P = toPose(T, "ik target");
             std::vector<Eigen::VectorXd> s;
             {
               py::gil_scoped_release release;
               s = a.ik(P);
             }
             return fromRows(s, a.dof());
           }, py::arg("T"), "Every IK solution of a world tip pose within the limits: an (m, n) array (m = 0 when unreachable).")
      .def("ik_batch", [](const Arm& a, const py::object& Ts) {
             const auto poses = toPoseBatch(Ts, "ik targets");
             std::vector<std::vector<Eigen::VectorXd>> all(poses.size());
             {
               py::gil_scoped_release release;
               for (size_t k = 0; k < poses.size(); ++k) all[k] = a.ik(poses[k]);
             }
             py::list l;
             for (const auto& s : all) l.append(fromRows(s, a.dof()));
             return l;
           }, py::arg("Ts"), "IK of an (m, 4, 4) batch: a list of (k_i, n) arrays.")
      .def("ik_analytic", [](const Arm& a, const py::object& T) { return fromRows(a.ikAnalytic(toPose(T, "ik target")), a.dof()); },
           py::arg("T"), "The closed-form solver alone (raises UnsupportedModelError for other arms).")
      .def("ik_numeric", [](const Arm& a, const py::object& T, int restarts, unsigned seed) {
             const Pose P = toPose(T, "ik target");
             std::vector<Eigen::VectorXd> s;
             {
               py::gil_scoped_release release;
               s = a.ikNumeric(P, restarts, seed);
             }
             return fromRows(s, a.dof());
           }, py::arg("T"), py::arg("restarts") = 64, py::arg("seed") = 1,
           "The multi-start numeric solver alone (deduplicated, within limits).")
      .def("diff_ik", [](const Arm& a, const py::object& T, const py::object& q0, int max_iterations, double tolerance_sq, double damping) {
             DiffIkOptions o;
             if (max_iterations < 0) throw InvalidInput("max_iterations must be >= 0");
             if (!(tolerance_sq > 0)) throw InvalidInput("tolerance_sq must be positive");
             if (!(damping >= 0)) throw InvalidInput("damping must be >= 0");
             o.max_iterations = max_iterations;
             o.tolerance_sq = tolerance_sq;
             o.damping = damping;
             const auto r = a.diffIk(toPose(T, "diff_ik target"), toJointVector(q0, a.dof(), "q0"), o);
             py::dict d;
             d["status"] = r.status == DiffIkResult::Status::Converged ? "converged"
                           : r.status == DiffIkResult::Status::JointLimit ? "joint_limit" : "not_converged";
             d["q"] = r.q;
             d["error_sq"] = r.error_sq;
             d["iterations"] = r.iterations;
             d["limit_joint"] = r.limit_joint;
             return d;
           }, py::arg("T"), py::arg("q0"), py::arg("max_iterations") = 8, py::arg("tolerance_sq") = 1e-7,
           py::arg("damping") = 1e-3,
           "Damped least-squares iterations from q0 towards T; returns a dict (status, q, error_sq, iterations, limit_joint).")
      .def("ik_score", [](const Arm& a, const py::object& q) { return a.ikScore(toJointVector(q, a.dof(), "q")); },
           py::arg("q"), "(q_upper - q)^T (q - q_lower): larger is farther from the limits.")
      .def("with_redundancy", [](const Arm& a, const py::object& redundancy) {
             IkOptions o;
             o.redundancy = toRedundancy(redundancy);
             return a.withIkOptions(o);
           }, py::arg("redundancy"), "The same arm with other redundancy options (see the class docstring; None: the defaults).")
      .def("ik_at", [](const Arm& a, const py::object& T, double value) {
             const Pose P = toPose(T, "ik target");
             std::vector<Eigen::VectorXd> s;
             {
               py::gil_scoped_release release;
               s = a.ikAt(P, value);
             }
             return fromRows(s, a.dof());
           }, py::arg("T"), py::arg("value"),
           "7-joint arms: every IK solution with the redundancy joint at `value`: an (m, 7) array.");
}

}  // namespace

void bindModel(py::module_& m) {
  bindResources(m);
  bindRigidBody(m);
  py::class_<Arm> arm = bindArmClass(m);
  bindArmKinematics(arm);
  bindArmIk(arm);
}

}  // namespace ikswitch::py_bind
