// Bindings of the closed-chain system, the tracker and the planners.
#include <pybind11/eigen.h>
#include <pybind11/functional.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <ikswitch/baseline/constrained_planner.hpp>
#include <ikswitch/stage1/closed_chain_path.hpp>
#include <ikswitch/model/chain_motion.hpp>
#include <ikswitch/model/closed_chain_system.hpp>
#include <ikswitch/core/error.hpp>
#include <ikswitch/planner_parameters.hpp>
#include <ikswitch/planning.hpp>
#include <ikswitch/stage2/static_equilibrium.hpp>

#include <chrono>
#include <cmath>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_convert;

namespace {

std::vector<Eigen::VectorXd> jointVectors(const ClosedChainSystem& s, const py::handle& qs, const std::string& what) {
  if (!py::hasattr(qs, "__len__") || static_cast<int>(py::len(qs)) != s.numArms())
    throw InvalidInput(what + ": expected one joint vector per arm (" + std::to_string(s.numArms()) + ")");
  std::vector<Eigen::VectorXd> out;
  for (int i = 0; i < s.numArms(); ++i)
    out.push_back(toJointVector(qs[py::int_(i)], s.arm(i).dof(), what + ", arm '" + s.armNames()[i] + "'"));
  return out;
}

CompositeConfig config(const ClosedChainSystem& s, const py::handle& qs, const py::handle& pose, const std::string& what) {
  CompositeConfig c;
  c.q = jointVectors(s, qs, what);
  c.object = toPose(pose, what + " object pose");
  return c;
}

// Goal configurations at `pose`: one combination (a joint vector per arm) or a list
// of them (three levels of nesting).
std::vector<CompositeConfig> configList(const ClosedChainSystem& s, const py::handle& qs, const py::handle& pose,
                                        const std::string& what) {
  const auto nested = [](const py::handle& h) {
    return py::isinstance<py::sequence>(h) && !py::isinstance<py::str>(h) && py::len(h) > 0;
  };
  if (!nested(qs)) throw InvalidInput(what + " must be a list of goal configurations");
  std::vector<CompositeConfig> out;
  if (nested(qs[py::int_(0)]) && nested(qs[py::int_(0)][py::int_(0)])) {
    const py::sequence list = py::reinterpret_borrow<py::sequence>(qs);
    for (std::size_t i = 0; i < list.size(); ++i) out.push_back(config(s, list[i], pose, what + " " + std::to_string(i)));
  } else {
    out.push_back(config(s, qs, pose, what));
  }
  return out;
}

py::list jointsOf(const CompositeConfig& c) {
  py::list l;
  for (const auto& q : c.q) l.append(Eigen::VectorXd(q));
  return l;
}

// A sequence of composite configurations as arrays: object poses (m, 4, 4) and
// one (m, n_i) joint array per arm.
py::dict configsDict(const ClosedChainSystem& s, const std::vector<CompositeConfig>& cs) {
  const py::ssize_t m = static_cast<py::ssize_t>(cs.size());
  py::array_t<double> poses({m, py::ssize_t(4), py::ssize_t(4)});
  double* p = poses.mutable_data();
  for (const auto& c : cs)
    for (int r = 0; r < 4; ++r)
      for (int k = 0; k < 4; ++k) *p++ = c.object.matrix()(r, k);
  py::list joints;
  for (int i = 0; i < s.numArms(); ++i) {
    std::vector<Eigen::VectorXd> rows;
    for (const auto& c : cs) rows.push_back(c.q[i]);
    joints.append(fromRows(rows, s.arm(i).dof()));
  }
  py::dict d;
  d["object_poses"] = poses;
  d["joints"] = joints;
  return d;
}

// The same with a time per configuration.
py::dict transferDict(const ClosedChainSystem& s, const std::vector<CompositeConfig>& cs, const std::vector<double>& times) {
  py::dict d = configsDict(s, cs);
  d["times"] = py::array_t<double>(times.size(), times.data());
  return d;
}

py::dict switchDict(const SwitchRequest& r) {
  py::dict d;
  d["arms"] = r.arms;
  d["object_pose"] = fromPose(r.before.object);
  d["before"] = jointsOf(r.before);
  d["after"] = jointsOf(r.after);
  return d;
}

const char* statusName(TrackStatus s) {
  return s == TrackStatus::Reached ? "reached" : s == TrackStatus::NeedSwitch ? "need_regrasp" : "trapped";
}

// A real number (not a bool, which Python would also turn into 0 or 1).
double number(const py::handle& v, const std::string& name) {
  if (isBool(v))
    throw InvalidInput("planner parameter '" + name + "' must be a number, got a bool");
  try {
    return v.cast<double>();
  } catch (const py::cast_error&) {
    throw InvalidInput("planner parameter '" + name + "' must be a number, got " +
                       std::string(py::str(py::type::handle_of(v).attr("__name__"))));
  }
}

double positive(const py::handle& v, const std::string& name) {
  const double x = number(v, name);
  if (!(x > 0) || !std::isfinite(x)) throw InvalidInput("planner parameter '" + name + "' must be positive, got " + std::to_string(x));
  return x;
}

double nonnegative(const py::handle& v, const std::string& name) {
  const double x = number(v, name);
  if (!(x >= 0) || !std::isfinite(x)) throw InvalidInput("planner parameter '" + name + "' must be finite and >= 0, got " + std::to_string(x));
  return x;
}

bool boolean(const py::handle& v, const std::string& name) {
  if (!isBool(v))
    throw InvalidInput("planner parameter '" + name + "' must be True or False, got " + std::string(py::repr(v)));
  return v.cast<bool>();
}

int integer(const py::handle& v, const std::string& name, int min) {
  if (py::isinstance<py::bool_>(v) || !py::isinstance<py::int_>(v))
    throw InvalidInput("planner parameter '" + name + "' must be an integer");
  const long long x = v.cast<long long>();
  if (x < min || x > 1000000) throw InvalidInput("planner parameter '" + name + "' must be an integer >= " + std::to_string(min));
  return static_cast<int>(x);
}

// A keyword value converted to the registry's type (a Python bool only for a
// boolean, an int only for an integer) and checked against its range.
double registryValue(const ParameterInfo& info, const py::handle& v) {
  switch (info.type) {
    case ParameterType::Boolean: return info.check(boolean(v, info.name) ? 1.0 : 0.0);
    case ParameterType::Integer: {
      if (isBool(v) || !py::isinstance<py::int_>(v))
        throw InvalidInput("planner parameter '" + info.name + "' must be an integer, got " + std::string(py::repr(v)));
      return info.check(static_cast<double>(v.cast<long long>()));
    }
    case ParameterType::Real: break;
  }
  return info.check(number(v, info.name));
}

// Registry parameters from keywords into `p`; consumed keys are removed from
// `params`. `stage` (if not empty) limits the accepted ones to that stage.
void takeParameters(py::dict& params, PlannerParameters& p, const std::string& stage = "") {
  for (const ParameterInfo& info : plannerParameters()) {
    if (!stage.empty() && info.stage != stage) continue;
    if (!params.contains(info.name.c_str())) continue;
    info.set(p, registryValue(info, params[info.name.c_str()]));
    PyDict_DelItemString(params.ptr(), info.name.c_str());
  }
}

// The error for a keyword left after takeParameters.
[[noreturn]] void unknownParameter(const std::string& where, const std::string& k) {
  if (k == "step_size")
    throw InvalidInput(where + ": planner parameter 'step_size' is called 'range' (OMPL's name for the extension step)");
  std::string known;
  for (const auto& q : plannerParameters()) known += (known.empty() ? "" : ", ") + q.name;
  throw InvalidInput(where + ": unknown planner parameter '" + k + "' (known: " + known + ")");
}

const char* typeName(ParameterType t) {
  switch (t) {
    case ParameterType::Real: return "float";
    case ParameterType::Integer: return "int";
    case ParameterType::Boolean: return "bool";
  }
  return "";
}

// The registry as a list of dicts (name, type, stage, default, lower, upper, lower_open, unit, doc).
py::list registryList() {
  py::list out;
  for (const ParameterInfo& info : plannerParameters()) {
    py::dict d;
    d["name"] = info.name;
    d["type"] = typeName(info.type);
    d["stage"] = info.stage;
    const double def = info.defaultValue();
    if (info.type == ParameterType::Boolean) d["default"] = py::bool_(def != 0.0);
    else if (info.type == ParameterType::Integer) d["default"] = py::int_(static_cast<long long>(def));
    else d["default"] = py::float_(def);
    d["lower"] = info.lower;
    d["upper"] = info.upper;
    d["lower_open"] = info.lower_open;
    d["unit"] = info.unit;
    d["doc"] = info.doc;
    out.append(d);
  }
  return out;
}

py::list vec3s(const std::vector<Eigen::Vector3d>& v) {
  py::list l;
  for (const auto& x : v) l.append(py::make_tuple(x.x(), x.y(), x.z()));
  return l;
}

py::dict equilibriumDict(const EquilibriumResult& e) {
  py::dict d;
  d["feasible"] = e.feasible;
  d["support_forces"] = vec3s(e.support_forces);
  d["finger_forces"] = vec3s(e.finger_forces);
  d["grip_forces"] = e.grip_forces;
  d["reason"] = e.reason;
  return d;
}

py::dict planDict(const ClosedChainSystem& s, const Plan& plan) {
  py::list segs;
  for (const auto& seg : plan.segments) {
    py::dict d = configsDict(s, seg.configs);  // geometric: ikswitch.timing times it
    d["kind"] = segmentKindName(seg.kind);
    d["arm"] = seg.arm >= 0 ? py::object(py::int_(seg.arm)) : py::object(py::none());
    py::list contacts;
    for (const auto& c : seg.contacts) {
      py::dict cd;
      cd["point"] = py::make_tuple(c.point.x(), c.point.y(), c.point.z());
      cd["normal"] = py::make_tuple(c.normal.x(), c.normal.y(), c.normal.z());
      cd["friction"] = c.friction;
      contacts.append(cd);
    }
    d["contacts"] = contacts;
    d["equilibrium"] = seg.kind == PlanSegment::Kind::Release ? py::object(equilibriumDict(seg.equilibrium)) : py::object(py::none());
    segs.append(d);
  }
  py::dict out;
  out["segments"] = segs;
  return out;
}

// The IK-switch planner's statistics as the Python dict (its keys are the Python API).
py::dict statsDict(const PlannerStats& st) {
  py::dict stats;
  stats["total_time"] = st.total_time;
  stats["global_time"] = st.global_time;
  stats["regrasp_time"] = st.regrasp_time;
  stats["postprocess_time"] = st.postprocess_time;
  stats["iterations"] = st.iterations;
  stats["start_tree"] = st.start_tree;
  stats["goal_tree"] = st.goal_tree;
  stats["regrasps"] = st.regrasps;
  stats["stage2_failures"] = st.stage2_failures;
  stats["goal_configs"] = st.goal_configs;
  stats["tracking_calls"] = st.tracking_calls;
  stats["switch_plans"] = st.switch_plans;
  stats["switch_cache_hits"] = st.switch_cache_hits;
  stats["placements_tried"] = st.placements_tried;
  stats["equilibrium_failures"] = st.equilibrium_failures;
  stats["path_failures"] = st.path_failures;
  stats["transit_failures"] = st.transit_failures;
  stats["reach_failures"] = st.reach_failures;
  stats["known_failures"] = st.known_failures;
  stats["stage2_successes"] = st.stage2_successes;
  const double per_success = st.stage2FailuresPerSuccess();
  stats["stage2_failures_per_success"] = std::isnan(per_success) ? py::object(py::none()) : py::object(py::float_(per_success));
  stats["refused_paths"] = st.refused_paths;
  stats["deferred_paths"] = st.deferred_paths;
  stats["reorganizations"] = st.reorganizations;
  return stats;
}

// Ctrl-C: the planner polls this from the calling (main) thread; every 20 ms it
// takes the GIL and lets Python run its signal handlers.
struct InterruptCheck {
  bool interrupted = false;
  std::chrono::steady_clock::time_point last = std::chrono::steady_clock::now();
  bool operator()() {
    if (interrupted) return true;
    const auto now = std::chrono::steady_clock::now();
    if (now - last < std::chrono::milliseconds(20)) return false;
    last = now;
    py::gil_scoped_acquire gil;
    if (PyErr_CheckSignals() != 0) interrupted = true;
    return interrupted;
  }
};

/// Support surfaces from Python: dicts {name, pose, half_extents, friction} (pose required).
std::vector<SupportSurface> toSupports(const py::sequence& supports) {
  std::vector<SupportSurface> sup;
  for (auto item : supports) {
    auto d = item.cast<py::dict>();
    SupportSurface s;
    s.name = d.contains("name") ? d["name"].cast<std::string>() : "support" + std::to_string(sup.size());
    if (!d.contains("pose")) throw InvalidInput("support surface '" + s.name + "': no pose");
    s.pose = toPose(d["pose"], "support surface '" + s.name + "' pose");
    if (d.contains("half_extents")) s.half_extents = toJointVector(d["half_extents"], 2, "support surface '" + s.name + "' half_extents");
    if (d.contains("friction")) s.friction = d["friction"].cast<double>();
    sup.push_back(s);
  }
  return sup;
}

/// ClosedChainSystem's constructor from Python's arguments (see its docstring).
std::shared_ptr<ClosedChainSystem> makeSystem(std::vector<Arm> arms, const py::object& object_urdf,
                                              const py::sequence& grasps, const py::sequence& environment,
                                              const py::sequence& supports, const py::object& arm_names,
                                              const py::object& mass, const py::object& com, double clearance,
                                              double self_clearance) {
  RigidBody obj = toRigidBody(object_urdf, "object_urdf");
  if (!mass.is_none()) {
    obj.mass = mass.cast<double>();
    if (!(obj.mass > 0) || !std::isfinite(obj.mass)) throw InvalidInput("object mass must be positive");
  }
  if (!com.is_none()) {
    obj.com = toJointVector(com, 3, "object centre of mass");
  }
  std::vector<Pose> G;
  for (size_t i = 0; i < grasps.size(); ++i) G.push_back(toPose(grasps[i], "grasp " + std::to_string(i)));
  auto env = toEnvironment(environment);
  std::vector<SupportSurface> sup = toSupports(supports);
  CollisionWorldOptions o;
  if (!arm_names.is_none()) o.arm_names = arm_names.cast<std::vector<std::string>>();
  o.clearance = clearance;
  o.self_clearance = self_clearance;
  return std::make_shared<ClosedChainSystem>(std::move(arms), obj, G, std::move(env), sup, o);
}

/// follow_leader's result: the chain's motion as a dict of arrays.
py::dict followLeaderDict(const ClosedChainSystem& s, int leader, const std::vector<Eigen::MatrixXd>& q,
                          const Eigen::MatrixXd& qd, const Eigen::MatrixXd& qdd) {
  ChainMotion m;
  {
    py::gil_scoped_release release;
    m = followLeader(s, leader, q, qd, qdd);
  }
  py::dict d;
  d["q"] = m.q;
  d["qd"] = m.qd;
  d["qdd"] = m.qdd;
  d["object_poses"] = fromPoses(m.object);
  d["object_velocity"] = m.object_velocity;
  d["residual"] = m.residual;
  return d;
}

/// The system's parts: arms, clearance, supports, object, grasps.
void bindSystemContents(py::class_<ClosedChainSystem, std::shared_ptr<ClosedChainSystem>>& c) {
  c.def_property_readonly("num_arms", &ClosedChainSystem::numArms)
      .def_property_readonly("arm_names", &ClosedChainSystem::armNames)
      .def_property_readonly("arms", &ClosedChainSystem::arms)
      .def_property_readonly("total_dof", &ClosedChainSystem::totalDof)
      .def_property_readonly("clearance", [](const ClosedChainSystem& s) { return s.world().clearance(); })
      .def_property_readonly("support_bodies", [](const ClosedChainSystem& s) {
        const auto names = s.world().bodyNames();
        py::list out;
        for (size_t k = 0; k < s.supports().size(); ++k) {
          py::list l;
          for (int b : s.supportBodies(static_cast<int>(k))) l.append(names[b]);
          out.append(l);
        }
        return out;
      }, "Per support surface, the environment bodies an object placed on it may touch.")
      .def_property_readonly("object_mass", [](const ClosedChainSystem& s) { return s.object().mass; })
      .def_property_readonly("object_com", [](const ClosedChainSystem& s) { return Eigen::Vector3d(s.object().com); })
      .def_property_readonly("grasps", [](const ClosedChainSystem& s) {
        py::list l;
        for (const auto& g : s.grasps()) l.append(fromPose(g));
        return l;
      });
}

/// The closed chain's kinematics: the followers of a leader, the grasps' residual,
/// validity, the IK combinations at an object pose.
void bindSystemKinematics(py::class_<ClosedChainSystem, std::shared_ptr<ClosedChainSystem>>& c) {
  c.def("follow_leader", &followLeaderDict, py::arg("leader"), py::arg("q"), py::arg("qd_leader"),
        py::arg("qdd_leader"),
        "The closed chain driven by arm `leader`: per sample, the other arms re-solved (Newton, from the given "
        "q) to hold the object where the leader's hand holds it, with the velocities and accelerations that keep "
        "them there. q: per arm (k, n_i); qd_leader, qdd_leader: (k, n). Returns {q, qd, qdd (per arm), "
        "object_poses (k, 4, 4), object_velocity (k, 6: linear of the frame origin, angular), residual}.")
      .def("grasp_residual", [](const ClosedChainSystem& s, const py::object& qs, const py::object& pose) {
             const auto r = s.graspResidual(config(s, qs, pose, "grasp_residual"));
             return py::make_tuple(r.position, r.rotation, r.arm);
           }, py::arg("qs"), py::arg("object_pose"), "(position m, rotation rad, worst arm) of the grasps.")
      .def("is_valid", [](const ClosedChainSystem& s, const py::object& qs, const py::object& pose) {
             const auto c = config(s, qs, pose, "is_valid");
             CollisionWorkspace ws(s.world());
             return s.isValid(ws, c);
           }, py::arg("qs"), py::arg("object_pose"), "Joint limits and no collision, all arms holding.")
      .def("ik_combinations", [](const ClosedChainSystem& s, const py::object& pose, const py::object& reference,
                                 double limit_margin) {
             const Pose T = toPose(pose, "ik_combinations object_pose");
             const auto ref = jointVectors(s, reference, "ik_combinations reference");
             if (!(limit_margin >= 0) || !std::isfinite(limit_margin))
               throw InvalidInput("ik_combinations: limit_margin must be a finite number >= 0");
             std::vector<CompositeConfig> cs;
             {
               py::gil_scoped_release release;
               CollisionWorkspace ws(s.world());
               cs = s.ikCombinations(ws, T, ref, limit_margin);
             }
             py::list out;
             for (const auto& c : cs) out.append(py::cast(c.q));
             return out;
           }, py::arg("object_pose"), py::arg("reference"), py::arg("limit_margin") = TrackingOptions{}.limit_margin,
           "Every collision-free combination of the arms' IK solutions at the object pose (each joint at least "
           "limit_margin inside its limits), closest to the reference joint vectors first: a list of per-arm "
           "joint-vector lists. The IK-switch planner roots its goal tree with the first of these.");
}

void bindSystem(py::module_& m) {
  py::class_<ClosedChainSystem, std::shared_ptr<ClosedChainSystem>> c(m, "ClosedChainSystem", R"doc(Arms holding one object with fixed grasps, in a static environment.

ClosedChainSystem(arms, object_urdf, grasps, environment=(), supports=(), arm_names=None,
                  object_mass=None, object_com=None, clearance=0.0, self_clearance=0.0)
  object_urdf: a URDF path or a RigidBody.
  grasps: one object -> TCP 4x4 transform per arm.
  environment: URDF paths or RigidBody objects, or (either, 4x4 pose) pairs.
  supports: dicts {name, pose (4x4, +z the normal), half_extents (x, y), friction}; each must lie
            on the top of environment bodies (support_bodies).
  clearance: least distance (m) between arms, object and environment in every check of the
             planners (the object may touch only the support it is placed on).
  self_clearance: least distance (m) between two links of one arm in those checks (0: contact only).)doc");
  c.def(py::init(&makeSystem),
        py::arg("arms"), py::arg("object_urdf"), py::arg("grasps"), py::arg("environment") = py::tuple(),
        py::arg("supports") = py::tuple(), py::arg("arm_names") = py::none(), py::arg("object_mass") = py::none(),
        py::arg("object_com") = py::none(), py::arg("clearance") = 0.0, py::arg("self_clearance") = 0.0);
  bindSystemContents(c);
  bindSystemKinematics(c);
}

void bindTrack(py::module_& m) {
  m.def("track", [](const std::shared_ptr<ClosedChainSystem>& s, const py::object& start_q, const py::object& start_pose,
                    const py::object& target, bool allow_switch, py::kwargs kw) {
          py::dict params(kw);
          PlannerParameters p;
          takeParameters(params, p, "stage 1");
          if (params.size()) unknownParameter("track", py::str(params.begin()->first));
          const TrackingOptions& o = p.tracking;
          const CompositeConfig c = config(*s, start_q, start_pose, "track start");
          const Pose T = toPose(target, "track target");
          TrackResult r;
          {
            py::gil_scoped_release release;
            ClosedChainTracker tracker(s, o);
            TrackerWorkspace ws(*s);
            r = tracker.track(ws, c, T, allow_switch);
          }
          py::dict d = transferDict(*s, r.waypoints, r.times);
          d["status"] = statusName(r.status);
          d["reason"] = r.reason;
          d["regrasp"] = r.switch_request ? py::object(switchDict(*r.switch_request)) : py::object(py::none());
          return d;
        },
        py::arg("system"), py::arg("start_q"), py::arg("start_pose"), py::arg("target_pose"), py::arg("allow_regrasp") = true,
        "Closed-chain tracking of the object from start_pose to target_pose (ComputePath of the paper).");
}

void bindPlanIKSwitch(py::module_& m) {
  m.def("plan_ikswitch", [](const std::shared_ptr<ClosedChainSystem>& s, const py::object& start_q,
                            const py::object& start_pose, const py::object& goal_pose, const py::object& box_lower,
                            const py::object& box_upper, double timeout, std::uint64_t seed, int max_regrasps,
                            py::kwargs kw) {
          PlanRequest req;
          req.system = s;
          req.start = config(*s, start_q, start_pose, "start");
          req.goal = toPose(goal_pose, "goal pose");
          req.box.lower = toJointVector(box_lower, 3, "sampling box lower");
          req.box.upper = toJointVector(box_upper, 3, "sampling box upper");
          if (!(req.box.lower.array() < req.box.upper.array()).all())
            throw InvalidInput("sampling box: every lower bound must be below its upper bound");
          if (!(timeout > 0) || !std::isfinite(timeout)) throw InvalidInput("timeout must be a positive number of seconds");
          req.timeout = timeout;
          req.seed = seed;
          req.parameters.max_regrasps = static_cast<int>(findPlannerParameter("max_regrasps")->check(max_regrasps));
          py::dict params(kw);
          if (params.contains("goal_q")) {
            req.goal_configurations = configList(*s, params["goal_q"], goal_pose, "goal_q");
            PyDict_DelItemString(params.ptr(), "goal_q");
          }
          takeParameters(params, req.parameters);
          if (params.size()) unknownParameter("plan_ikswitch", py::str(params.begin()->first));
          InterruptCheck interrupt;
          req.should_stop = [&interrupt] { return interrupt(); };
          PlanResult r;
          {
            py::gil_scoped_release release;
            r = planIKSwitch(req);
          }
          if (interrupt.interrupted) throw py::error_already_set();
          py::dict stats = statsDict(r.stats);
          py::dict out;
          out["success"] = r.success;
          out["status"] = r.status;
          out["stats"] = stats;
          if (r.success) {
            py::list transfers, regrasps;
            for (size_t k = 0; k < r.path.transfers.size(); ++k) transfers.append(transferDict(*s, r.path.transfers[k], r.path.times[k]));
            for (const auto& g : r.path.switches) regrasps.append(switchDict(g));
            py::dict gp;
            gp["transfers"] = transfers;
            gp["regrasps"] = regrasps;
            out["global_path"] = gp;
            out["plan"] = req.parameters.plan_regrasps ? py::object(planDict(*s, r.plan)) : py::object(py::none());
          } else {
            out["global_path"] = py::none();
            out["plan"] = py::none();
          }
          return out;
        },
        py::arg("system"), py::arg("start_q"), py::arg("start_pose"), py::arg("goal_pose"), py::arg("box_lower"),
        py::arg("box_upper"), py::arg("timeout") = 10.0, py::arg("seed") = 1, py::arg("max_regrasps") = 3,
        "The IK-switch planner (both stages and post-processing). Keyword parameters: those of planner_parameters() "
        "(except max_regrasps, an argument) and goal_q, the designated goal configurations. Returns a dict.");
  m.def("planner_parameters", &registryList,
        "The planner's parameter registry: a list of dicts (name, type, stage, default, lower, upper, lower_open, "
        "unit, doc), each parameter declared once in C++ (planner_parameters.hpp).");
}

// The constrained planner's options from keyword parameters (names as the
// ConstrainedPlanOptions fields; space and planner by name).
ConstrainedPlanOptions constrainedOptions(const py::kwargs& kw) {
  ConstrainedPlanOptions o;
  auto text = [](const py::handle& v, const std::string& k) {
    if (!py::isinstance<py::str>(v)) throw InvalidInput("planner parameter '" + k + "' must be a name (a string)");
    return v.cast<std::string>();
  };
  for (auto item : kw) {
    const std::string k = py::str(item.first);
    const py::handle v = item.second;
    if (k == "space") o.space = parseConstrainedSpace(text(v, k));
    else if (k == "algorithm") o.planner = parseConstrainedPlanner(text(v, k));
    else if (k == "range" || k == "step_size") o.range = positive(v, k);
    else if (k == "delta") {
      o.delta = positive(v, k);
      if (!(o.delta < 1)) throw InvalidInput("planner parameter 'delta' must be below 1, got " + std::to_string(o.delta));
    }
    else if (k == "lambda") {
      o.lambda = positive(v, k);
      if (!(o.lambda > 1)) throw InvalidInput("planner parameter 'lambda' must be > 1, got " + std::to_string(o.lambda));
    }
    else if (k == "partial_extension") o.partial_extension = boolean(v, k);
    else if (k == "epsilon") o.epsilon = positive(v, k);
    else if (k == "rho") o.rho = positive(v, k);
    else if (k == "alpha") o.alpha = positive(v, k);
    else if (k == "exploration") o.exploration = nonnegative(v, k);
    else if (k == "max_charts_per_extension") o.max_charts_per_extension = static_cast<unsigned int>(integer(v, k, 1));
    else if (k == "separate") o.separate = boolean(v, k);
    else if (k == "bias") o.bias = boolean(v, k);
    else if (k == "projection_cell_size") o.projection_cell_size = positive(v, k);
    else if (k == "simplify") o.simplify = boolean(v, k);
    else if (k == "simplify_time") o.simplify_time = positive(v, k);
    else if (k == "time_parameterize") o.time_parameterize = boolean(v, k);
    else if (k == "validity_resolution") o.validity_resolution = positive(v, k);
    else if (k == "constraint_tolerance") o.constraint_tolerance = positive(v, k);
    else if (k == "max_projection_iterations") o.max_projection_iterations = static_cast<unsigned int>(integer(v, k, 1));
    else throw InvalidInput("unknown parameter of the OMPL constrained planner '" + k + "'");
  }
  return o;
}

py::dict constrainedStats(const ConstrainedPlanStats& st) {
  py::dict d;
  d["setup_time"] = st.setup_time;
  d["solve_time"] = st.solve_time;
  d["graph_states"] = st.graph_states;
  d["extensions"] = st.extensions;
  d["extensions_stuck"] = st.extensions_stuck;
  d["extensions_partial"] = st.extensions_partial;
  d["projections"] = st.projections;
  d["projection_failures"] = st.projection_failures;
  d["validity_checks"] = st.validity_checks;
  d["invalid_off_manifold"] = st.invalid_off_manifold;
  d["invalid_joint_limits"] = st.invalid_joint_limits;
  d["invalid_collision"] = st.invalid_collision;
  d["motion_checks"] = st.motion_checks;
  d["motion_failures"] = st.motion_failures;
  d["charts"] = st.charts;
  d["raw_states"] = st.raw_states;
  d["simplified_states"] = st.simplified_states;
  d["simplified_path_rejected"] = st.simplified_path_rejected;
  d["rejected_interpolated"] = st.rejected_interpolated;
  return d;
}

void bindPlanConstrained(py::module_& m) {
  m.def("plan_constrained", [](const std::shared_ptr<ClosedChainSystem>& s, const py::object& start_q,
                               const py::object& start_pose, const py::object& goal_q, const py::object& goal_pose,
                               double timeout, std::uint64_t seed, py::kwargs kw) {
          if (!(timeout > 0) || !std::isfinite(timeout)) throw InvalidInput("timeout must be a positive number of seconds");
          ConstrainedPlanOptions o = constrainedOptions(kw);
          o.timeout = timeout;
          o.seed = seed;
          const CompositeConfig start = config(*s, start_q, start_pose, "start");
          const std::vector<CompositeConfig> goals = configList(*s, goal_q, goal_pose, "goal");
          InterruptCheck interrupt;
          ConstrainedPlanResult r;
          {
            py::gil_scoped_release release;
            r = planConstrained(s, start, goals, o, [&interrupt] { return interrupt(); });
          }
          if (interrupt.interrupted) throw py::error_already_set();
          py::dict out;
          out["success"] = r.success;
          out["status"] = r.status;
          out["configuration"] = r.configuration;
          py::dict stats = constrainedStats(r.stats);
          // The keys every planner reports: stage 1 is the search, post-processing the
          // path's simplification, interpolation, densification and timing; the total
          // includes set-up.
          stats["global_time"] = r.stats.solve_time;
          stats["postprocess_time"] = r.stats.postprocess_time;
          stats["total_time"] = r.stats.setup_time + r.stats.solve_time + r.stats.postprocess_time;
          stats["regrasp_time"] = 0.0;
          stats["regrasps"] = 0;
          stats["stage2_failures"] = 0;
          stats["tree_states"] = r.stats.graph_states;
          out["stats"] = stats;
          if (r.success) {
            std::vector<double> times(r.path.size(), 0.0);  // geometric path: no time law
            py::dict gp;
            py::list transfers;
            transfers.append(transferDict(*s, r.path, times));
            gp["transfers"] = transfers;
            gp["regrasps"] = py::list();
            out["global_path"] = gp;
            out["plan"] = r.plan.segments.empty() ? py::object(py::none()) : py::object(planDict(*s, r.plan));
          } else {
            out["global_path"] = py::none();
            out["plan"] = py::none();
          }
          return out;
        },
        py::arg("system"), py::arg("start_q"), py::arg("start_pose"), py::arg("goal_q"), py::arg("goal_pose"),
        py::arg("timeout") = 10.0, py::arg("seed") = 1,
        "OMPL's constrained planning with the closed-chain constraint (the OMPL peer). goal_q is one goal "
        "combination (a joint vector per arm) or a list of them (OMPL GoalStates). Parameters: space "
        "(projected|atlas|tangent-bundle), algorithm (the OMPL planner: RRTConnect|KPIECE1|BiTRRT|PRM|LazyPRM), range, delta, lambda, "
        "partial_extension, epsilon, rho, alpha, exploration, max_charts_per_extension, separate, bias, "
        "projection_cell_size, simplify, simplify_time, time_parameterize, validity_resolution, "
        "constraint_tolerance, max_projection_iterations. Returns a dict (success, status, configuration, stats, "
        "global_path, plan: with time_parameterize the path as one geometric transfer, which plan() times, else None).");
}

void bindStaticEquilibrium(py::module_& m) {
  m.def("check_static_equilibrium", [](double mass, const py::object& com, const py::sequence& contacts,
                                       const py::sequence& grasps, int cone_edges) {
          std::vector<SupportContact> cs;
          for (auto c : contacts) {
            auto t = c.cast<py::sequence>();
            if (t.size() != 3) throw InvalidInput("contacts are (point, normal, friction) triples");
            cs.push_back({toJointVector(t[0], 3, "contact point"), toJointVector(t[1], 3, "contact normal"), t[2].cast<double>()});
          }
          std::vector<GraspContactModel> gs;
          for (auto g : grasps) {
            auto t = g.cast<py::sequence>();
            if (t.size() != 4) throw InvalidInput("grasps are (tcp 4x4, half_width, friction, max_grip_force) tuples");
            GraspContactModel m;
            m.tcp = toPose(t[0], "grasp tcp pose");
            m.half_width = t[1].cast<double>();
            m.friction = t[2].cast<double>();
            m.max_grip_force = t[3].cast<double>();
            gs.push_back(m);
          }
          EquilibriumOptions o;
          o.cone_edges = cone_edges;
          return equilibriumDict(checkStaticEquilibrium(mass, toJointVector(com, 3, "centre of mass"), cs, gs, o));
        },
        py::arg("mass"), py::arg("com_world"), py::arg("contacts") = py::tuple(), py::arg("grasps") = py::tuple(),
        py::arg("cone_edges") = 8,
        "Static equilibrium LP (COIN-OR Clp): support contacts (point, normal into the object, friction) and "
        "parallel grasps (tcp pose, half width, finger friction, max grip force). Returns a dict.");
}

}  // namespace

void py_bind::bindPlanning(py::module_& m) {
  bindSystem(m);
  bindTrack(m);
  bindPlanIKSwitch(m);
  bindPlanConstrained(m);
  bindStaticEquilibrium(m);
}
