// Python bindings of the ikswitch C++ library (module ikswitch._core).
// Poses are 4x4 numpy arrays, joint vectors 1-D arrays, batches 2-D (or 3-D
// for poses). Long computations release the GIL.
#include <algorithm>
#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <coin/ClpConfig.h>  // CLP_VERSION
#include <fcl/config.h>      // FCL_VERSION

#include <string>

#include <ikswitch/arm.hpp>
#include <ikswitch/collision_world.hpp>
#include <ikswitch/error.hpp>
#include <ikswitch/geometry.hpp>

#include "convert.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_convert;

namespace {

const char* kindName(PairKind k) {
  switch (k) {
    case PairKind::Self: return "self";
    case PairKind::ArmArm: return "arm-arm";
    case PairKind::ArmObject: return "arm-object";
    case PairKind::ArmEnvironment: return "arm-environment";
    case PairKind::ObjectEnvironment: return "object-environment";
  }
  return "?";
}

py::dict shapeDict(const PlacedShape& s) {
  py::dict d;
  d["link"] = s.link;
  d["name"] = s.name;
  d["type"] = s.shape.type == Shape::Type::Box ? "box" : s.shape.type == Shape::Type::Cylinder ? "cylinder" : "sphere";
  d["size"] = std::vector<double>{s.shape.size.x(), s.shape.size.y(), s.shape.size.z()};
  d["pose"] = fromPose(s.local);
  return d;
}

std::vector<Eigen::VectorXd> jointVectors(const CollisionWorld& w, const py::handle& qs) {
  std::vector<Eigen::VectorXd> out;
  if (!py::hasattr(qs, "__len__"))
    throw InvalidInput("joint vectors: expected one joint vector per arm");
  if (static_cast<size_t>(py::len(qs)) != w.arms().size())
    throw InvalidInput("joint vectors: expected " + std::to_string(w.arms().size()) + " (one per arm), got " +
                       std::to_string(py::len(qs)));
  for (size_t i = 0; i < w.arms().size(); ++i)
    out.push_back(toJointVector(qs[py::int_(i)], w.arms()[i].dof(), "joint vector of arm " + std::to_string(i)));
  return out;
}

struct QueryArgs {
  std::vector<Eigen::VectorXd> q;
  std::optional<Pose> object;
  CollisionQuery query;
};

QueryArgs queryArgs(const CollisionWorld& w, const py::handle& qs, const py::object& object_pose,
                    const py::object& holding, bool object_environment) {
  QueryArgs a;
  a.q = jointVectors(w, qs);
  if (!object_pose.is_none()) {
    if (!w.hasObject()) throw InvalidInput("object_pose given but the collision world has no object");
    a.object = toPose(object_pose, "object_pose");
  } else if (w.hasObject()) {
    throw InvalidInput("the collision world has an object: give object_pose");
  }
  if (!holding.is_none()) {
    for (auto h : holding) {
      if (!isBool(h)) throw InvalidInput("holding: expected True or False per arm, got " + std::string(py::repr(h)));
      a.query.holding.push_back(h.cast<bool>());
    }
    if (a.query.holding.size() != w.arms().size())
      throw InvalidInput("holding: expected one flag per arm (" + std::to_string(w.arms().size()) + ")");
  }
  a.query.object_environment = object_environment;
  return a;
}

py::tuple pairTuple(const CollisionPairInfo& p) { return py::make_tuple(p.a, p.b, kindName(p.kind)); }

}  // namespace

void bindPlanning(py::module_& m);

PYBIND11_MODULE(_core, m) {
  m.doc() = "ikswitch C++ core: kinematics, inverse kinematics and collision checking";
  m.attr("__version__") = IKSWITCH_VERSION;
  m.def("build_info", [] {
    py::dict d;
    d["version"] = IKSWITCH_VERSION;
    d["build_type"] = IKSWITCH_BUILD_TYPE;
    d["compiler"] = IKSWITCH_COMPILER;
    d["ompl"] = IKSWITCH_OMPL_VERSION;
    d["fcl"] = FCL_VERSION;
    d["kdl"] = IKSWITCH_KDL_VERSION;
    d["eigen"] = IKSWITCH_EIGEN_VERSION;
    d["clp"] = CLP_VERSION;
    d["pybind11"] = std::to_string(PYBIND11_VERSION_MAJOR) + "." + std::to_string(PYBIND11_VERSION_MINOR) + "." +
                    std::to_string(PYBIND11_VERSION_PATCH);
    return d;
  }, "The build type, compiler and library versions this module was built with (a dict of strings).");
  py::register_exception<InvalidInput>(m, "InvalidInputError", PyExc_ValueError);
  py::register_exception<UnsupportedModel>(m, "UnsupportedModelError", PyExc_ValueError);

  py::class_<RigidBody>(m, "RigidBody", "A rigid body (object or environment) read from a URDF with fixed joints only.")
      .def_static("from_urdf", &RigidBody::fromUrdfFile, py::arg("path"))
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

  py::class_<Arm>(m, "Arm", R"doc(A serial arm read from a URDF chain.

Arm(urdf_path, base_link, tip_link, base_pose=None, acceleration_limits=None, expected_dof=None)
  base_pose: 4x4 world pose of the base link (identity by default).
  acceleration_limits: one value per joint, or a dict {joint name: value}.
  expected_dof: when given, a chain with another number of joints is an error.)doc")
      .def(py::init([](const std::string& path, const std::string& base, const std::string& tip,
                       const py::object& base_pose, const py::object& acc, const py::object& expected_dof) {
             const Pose B = base_pose.is_none() ? Pose::Identity() : toPose(base_pose, "base_pose");
             int expected = -1;
             if (!expected_dof.is_none()) {
               if (isBool(expected_dof) || !py::isinstance<py::int_>(expected_dof) || expected_dof.cast<long long>() < 1)
                 throw InvalidInput("expected_dof must be a positive integer, got " + std::string(py::repr(expected_dof)));
               expected = static_cast<int>(std::min<long long>(expected_dof.cast<long long>(), 1 << 20));
             }
             Arm a(path, base, tip, B);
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
             }
             return a;
           }),
           py::arg("urdf_path"), py::arg("base_link"), py::arg("tip_link"), py::arg("base_pose") = py::none(),
           py::arg("acceleration_limits") = py::none(), py::arg("expected_dof") = py::none())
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
      .def("with_base_pose", [](const Arm& a, const py::object& T) { return a.withBasePose(toPose(T, "base_pose")); },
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
           }, py::arg("qs"), "Jacobians of an (m, n) batch: an (m, 6, n) array.")
      .def("ik", [](const Arm& a, const py::object& T) {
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
      .def_property_readonly("link_shapes", [](const Arm& a) {
        py::list l;
        for (const auto& s : a.linkShapes()) {
          py::dict d = shapeDict(s.placed);
          d["frame"] = s.frame;
          l.append(d);
        }
        return l;
      });

  py::class_<CollisionWorld>(m, "CollisionWorld", R"doc(Collision checking (FCL) of arms, one grasped object and a static environment.

CollisionWorld(arms, object_urdf=None, environment=(), arm_names=None, grasp_links=None, allowed_pairs=())
  environment: URDF paths, or (urdf_path, 4x4 pose) pairs.
  grasp_links: links allowed to touch the object while their arm holds it
               (default: left_finger, right_finger).
  allowed_pairs: (name, name) pairs never checked; a name is a body ("left/link3")
                 or an owner ("left", "object", "env").)doc")
      .def(py::init([](std::vector<Arm> arms, const py::object& object_urdf, const py::object& environment,
                       const py::object& arm_names, const py::object& grasp_links, const py::object& allowed) {
             std::optional<RigidBody> obj;
             if (!object_urdf.is_none()) obj = RigidBody::fromUrdfFile(object_urdf.cast<std::string>());
             auto env = toEnvironment(environment);
             CollisionWorldOptions o;
             if (!arm_names.is_none()) o.arm_names = arm_names.cast<std::vector<std::string>>();
             if (!grasp_links.is_none()) o.grasp_links = grasp_links.cast<std::vector<std::string>>();
             o.allowed_pairs = allowed.cast<std::vector<std::pair<std::string, std::string>>>();
             return std::make_unique<CollisionWorld>(std::move(arms), std::move(obj), std::move(env), o);
           }),
           py::arg("arms"), py::arg("object_urdf") = py::none(), py::arg("environment") = py::tuple(),
           py::arg("arm_names") = py::none(), py::arg("grasp_links") = py::none(), py::arg("allowed_pairs") = py::tuple())
      .def_property_readonly("arms", &CollisionWorld::arms)
      .def_property_readonly("has_object", &CollisionWorld::hasObject)
      .def_property_readonly("body_names", &CollisionWorld::bodyNames)
      .def("checked_pairs", [](const CollisionWorld& w, const py::object& holding, bool object_environment) {
             CollisionQuery q;
             if (!holding.is_none())
               for (auto h : holding) q.holding.push_back(h.cast<bool>());
             q.object_environment = object_environment;
             py::list l;
             for (const auto& p : w.checkedPairs(q)) l.append(pairTuple(p));
             return l;
           }, py::arg("holding") = py::none(), py::arg("object_environment") = true)
      .def("in_collision", [](const CollisionWorld& w, const py::object& qs, const py::object& object_pose,
                              const py::object& holding, bool object_environment) {
             const auto a = queryArgs(w, qs, object_pose, holding, object_environment);
             py::gil_scoped_release release;
             return w.inCollision(a.q, a.object ? &*a.object : nullptr, a.query);
           }, py::arg("qs"), py::arg("object_pose") = py::none(), py::arg("holding") = py::none(),
           py::arg("object_environment") = true,
           "True when any checked pair collides. qs: one joint vector per arm; holding: one flag per arm (default all).")
      .def("collisions", [](const CollisionWorld& w, const py::object& qs, const py::object& object_pose,
                            const py::object& holding, bool object_environment) {
             const auto a = queryArgs(w, qs, object_pose, holding, object_environment);
             std::vector<CollisionPairInfo> c;
             {
               py::gil_scoped_release release;
               w.inCollision(a.q, a.object ? &*a.object : nullptr, a.query, &c);
             }
             py::list l;
             for (const auto& p : c) l.append(pairTuple(p));
             return l;
           }, py::arg("qs"), py::arg("object_pose") = py::none(), py::arg("holding") = py::none(),
           py::arg("object_environment") = true, "Every colliding pair as (body_a, body_b, kind).")
      .def("distance", [](const CollisionWorld& w, const py::object& qs, const py::object& object_pose,
                          const py::object& holding, bool object_environment) {
             const auto a = queryArgs(w, qs, object_pose, holding, object_environment);
             CollisionPairInfo d;
             {
               py::gil_scoped_release release;
               d = w.distance(a.q, a.object ? &*a.object : nullptr, a.query);
             }
             return py::make_tuple(d.distance, d.a, d.b, kindName(d.kind));
           }, py::arg("qs"), py::arg("object_pose") = py::none(), py::arg("holding") = py::none(),
           py::arg("object_environment") = true,
           "(distance, body_a, body_b, kind) of the closest checked pair; negative distance is penetration.");

  bindPlanning(m);
}
