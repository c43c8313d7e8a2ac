// Bindings of the collision world.
#include <pybind11/pybind11.h>
#include <pybind11/eigen.h>
#include <pybind11/stl.h>

#include <algorithm>
#include <cmath>
#include <optional>
#include <string>

#include <ikswitch/collision/collision_world.hpp>
#include <ikswitch/core/error.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_convert;

namespace ikswitch::py_bind {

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
                    const py::object& holding, bool object_environment, const py::object& clearance = py::none(),
                    const py::object& resting_on = py::tuple()) {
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
  if (!clearance.is_none()) {
    if (isBool(clearance)) throw InvalidInput("clearance: expected a distance in metres, got a bool");
    a.query.clearance = clearance.cast<double>();
    if (!(a.query.clearance >= 0) || !std::isfinite(a.query.clearance))
      throw InvalidInput("clearance must be a finite distance >= 0 (m), got " + std::to_string(a.query.clearance));
  }
  if (!resting_on.is_none()) {
    const auto names = w.bodyNames();
    for (auto r : resting_on) {
      const std::string name = py::str(r);
      const auto it = std::find(names.begin(), names.end(), name);
      if (it == names.end() || name.rfind("env/", 0) != 0)
        throw InvalidInput("resting_on: '" + name + "' is not an environment body (see body_names)");
      a.query.resting_on.push_back(static_cast<int>(it - names.begin()));
    }
  }
  return a;
}

py::tuple pairTuple(const CollisionPairInfo& p) { return py::make_tuple(p.a, p.b, kindName(p.kind)); }

/// CollisionWorld's constructor from Python's arguments (see its docstring).
std::unique_ptr<CollisionWorld> makeWorld(std::vector<Arm> arms, const py::object& object_urdf,
                                          const py::object& environment, const py::object& arm_names,
                                          const py::object& grasp_links, const py::object& allowed, double clearance,
                                          double self_clearance) {
  std::optional<RigidBody> obj;
  if (!object_urdf.is_none()) obj = toRigidBody(object_urdf, "object_urdf");
  auto env = toEnvironment(environment);
  CollisionWorldOptions o;
  if (!arm_names.is_none()) o.arm_names = arm_names.cast<std::vector<std::string>>();
  if (!grasp_links.is_none()) o.grasp_links = grasp_links.cast<std::vector<std::string>>();
  o.allowed_pairs = allowed.cast<std::vector<std::pair<std::string, std::string>>>();
  o.clearance = clearance;
  o.self_clearance = self_clearance;
  return std::make_unique<CollisionWorld>(std::move(arms), std::move(obj), std::move(env), o);
}

/// The world's bodies and pairs: arms, clearance, object, body names, the pairs checked.
void bindWorldContents(py::class_<CollisionWorld>& c) {
  c.def_property_readonly("arms", &CollisionWorld::arms)
      .def_property_readonly("clearance", &CollisionWorld::clearance)
      .def_property_readonly("has_object", &CollisionWorld::hasObject)
      .def_property_readonly("body_names", &CollisionWorld::bodyNames)
      .def_property_readonly("reference_contacts", &CollisionWorld::referenceContacts,
                             "Self pairs left out: they touch at their arm's reference configuration (joints at 0 "
                             "clamped into the limits), as the meshes of some robots do by design (Panda link5 - link7).")
      .def("checked_pairs", [](const CollisionWorld& w, const py::object& holding, bool object_environment) {
             CollisionQuery q;
             if (!holding.is_none())
               for (auto h : holding) q.holding.push_back(h.cast<bool>());
             q.object_environment = object_environment;
             py::list l;
             for (const auto& p : w.checkedPairs(q)) l.append(pairTuple(p));
             return l;
           }, py::arg("holding") = py::none(), py::arg("object_environment") = true);
}

/// The queries at a configuration: in_collision, collisions, distance (the GIL released).
void bindWorldQueries(py::class_<CollisionWorld>& c) {
  c.def("in_collision", [](const CollisionWorld& w, const py::object& qs, const py::object& object_pose,
                           const py::object& holding, bool object_environment, const py::object& clearance,
                           const py::object& resting_on) {
          const auto a = queryArgs(w, qs, object_pose, holding, object_environment, clearance, resting_on);
          py::gil_scoped_release release;
          return w.inCollision(a.q, a.object ? &*a.object : nullptr, a.query);
        }, py::arg("qs"), py::arg("object_pose") = py::none(), py::arg("holding") = py::none(),
        py::arg("object_environment") = true, py::arg("clearance") = py::none(), py::arg("resting_on") = py::tuple(),
        "True when any checked pair collides. qs: one joint vector per arm; holding: one flag per arm (default all).")
      .def("collisions", [](const CollisionWorld& w, const py::object& qs, const py::object& object_pose,
                            const py::object& holding, bool object_environment, const py::object& clearance,
                            const py::object& resting_on) {
             const auto a = queryArgs(w, qs, object_pose, holding, object_environment, clearance, resting_on);
             std::vector<CollisionPairInfo> c;
             {
               py::gil_scoped_release release;
               w.inCollision(a.q, a.object ? &*a.object : nullptr, a.query, &c);
             }
             py::list l;
             for (const auto& p : c) l.append(pairTuple(p));
             return l;
           }, py::arg("qs"), py::arg("object_pose") = py::none(), py::arg("holding") = py::none(),
           py::arg("object_environment") = true, py::arg("clearance") = py::none(), py::arg("resting_on") = py::tuple(),
           "Every colliding pair (closer than the clearance) as (body_a, body_b, kind).")
      .def("distance", [](const CollisionWorld& w, const py::object& qs, const py::object& object_pose,
                          const py::object& holding, bool object_environment, const py::object& clearance,
                          const py::object& resting_on) {
             const auto a = queryArgs(w, qs, object_pose, holding, object_environment, clearance, resting_on);
             CollisionPairInfo d;
             {
               py::gil_scoped_release release;
               d = w.distance(a.q, a.object ? &*a.object : nullptr, a.query);
             }
             return py::make_tuple(d.distance, d.a, d.b, kindName(d.kind));
           }, py::arg("qs"), py::arg("object_pose") = py::none(), py::arg("holding") = py::none(),
           py::arg("object_environment") = true, py::arg("clearance") = py::none(), py::arg("resting_on") = py::tuple(),
           "(distance, body_a, body_b, kind) of the closest checked pair; negative distance is penetration.");
}

}  // namespace

void bindCollision(py::module_& m) {
  py::class_<CollisionWorld> c(m, "CollisionWorld", R"doc(Collision checking (FCL) of arms, one grasped object and a static environment.

CollisionWorld(arms, object_urdf=None, environment=(), arm_names=None, grasp_links=None, allowed_pairs=(),
               clearance=0.0, self_clearance=0.0)
  object_urdf: a URDF path or a RigidBody (RigidBody.from_urdf, to choose how it is read).
  environment: URDF paths or RigidBody objects, or (either, 4x4 pose) pairs.
  grasp_links: links allowed to touch the object while their arm holds it
               (default: left_finger, right_finger).
  allowed_pairs: (name, name) pairs never checked; a name is a body ("left/link3")
                 or an owner ("left", "object", "env").
  clearance: bodies of different groups (arms, object, environment) closer than this (m)
             collide. A query may give its own.
  self_clearance: two links of one arm closer than this (m) collide (0: in contact only).
Queries take holding (one flag per arm), object_environment, clearance (m; None: the world's)
and resting_on (environment body names the object may touch).)doc");
  c.def(py::init(&makeWorld), py::arg("arms"), py::arg("object_urdf") = py::none(),
        py::arg("environment") = py::tuple(), py::arg("arm_names") = py::none(), py::arg("grasp_links") = py::none(),
        py::arg("allowed_pairs") = py::tuple(), py::arg("clearance") = 0.0, py::arg("self_clearance") = 0.0);
  bindWorldContents(c);
  bindWorldQueries(c);
}

}  // namespace ikswitch::py_bind
