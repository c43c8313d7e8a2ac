// Bindings of stage 2's placements on their own (for checking a task before
// planning it): the placements the IK-switch planner tries near an object pose,
// and their static equilibrium with one arm released.
#include <pybind11/eigen.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/model/closed_chain_system.hpp>
#include <ikswitch/model/convex_hull.hpp>
#include <ikswitch/stage1/closed_chain_path.hpp>
#include <ikswitch/stage2/placement.hpp>
#include <ikswitch/stage2/switch_planner.hpp>

#include <random>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_convert;

namespace {

const char* contactName(Placement::Contact c) {
  switch (c) {
    case Placement::Contact::Vertex: return "vertex";
    case Placement::Contact::Edge: return "edge";
    case Placement::Contact::Face: return "face";
  }
  return "?";
}

std::vector<SupportContact> toContacts(const py::sequence& contacts) {
  std::vector<SupportContact> cs;
  for (auto c : contacts) {
    auto d = c.cast<py::dict>();
    if (!d.contains("point") || !d.contains("normal") || !d.contains("friction"))
      throw InvalidInput("a support contact is a dict with point, normal and friction");
    cs.push_back({toJointVector(d["point"], 3, "contact point"), toJointVector(d["normal"], 3, "contact normal"),
                  d["friction"].cast<double>()});
  }
  return cs;
}

}  // namespace

void py_bind::bindStage2(py::module_& m) {
  m.def("placement_candidates", [](const std::shared_ptr<ClosedChainSystem>& s, const py::object& pose, std::uint64_t seed) {
          const Pose T = toPose(pose, "placement_candidates: object_pose");
          std::vector<Placement> c;
          {
            py::gil_scoped_release release;
            const ConvexHull hull = computeConvexHull(s->object());
            std::mt19937_64 rng(seed);
            c = placementCandidates(hull, T, s->supports(), rng);
          }
          py::list out;
          for (const auto& p : c) {
            py::dict d;
            d["pose"] = fromPose(p.pose);
            d["type"] = contactName(p.type);
            d["support"] = p.support;
            d["feature"] = p.feature;
            d["rotation"] = p.rotation;
            py::list cs;
            for (const auto& k : p.contacts) {
              py::dict e;
              e["point"] = Eigen::Vector3d(k.point);
              e["normal"] = Eigen::Vector3d(k.normal);
              e["friction"] = k.friction;
              cs.append(e);
            }
            d["contacts"] = cs;
            out.append(d);
          }
          return out;
        },
        py::arg("system"), py::arg("object_pose"), py::arg("seed") = 0,
        "The placements stage 2 tries near object_pose: the object resting on a support surface through a vertex, "
        "an edge or a face of its convex hull (dicts: pose, type, support, feature, rotation, contacts).");
  m.def("placement_equilibrium", [](const std::shared_ptr<ClosedChainSystem>& s, const py::object& pose,
                                    const py::sequence& contacts, int released, double max_grip_force,
                                    double finger_friction) {
          if (released < 0 || released >= s->numArms())
            throw InvalidInput("placement_equilibrium: released must be an arm index (0.." +
                               std::to_string(s->numArms() - 1) + ")");
          SwitchOptions o;
          o.max_grip_force = max_grip_force;
          o.finger_friction = finger_friction;
          const Pose T = toPose(pose, "placement_equilibrium: object_pose");
          const auto cs = toContacts(contacts);
          py::gil_scoped_release release;
          SwitchPlanner planner(s, std::make_shared<ClosedChainTracker>(s), o);
          return planner.equilibrium(T, cs, released).feasible;
        },
        py::arg("system"), py::arg("object_pose"), py::arg("contacts"), py::arg("released"),
        py::arg("max_grip_force") = 100.0, py::arg("finger_friction") = 0.5,
        "Whether the object at object_pose on these support contacts is in static equilibrium held by every arm "
        "except `released` (stage 2's LP, with its grasp model).");
  m.def("grasp_contact_model", [](const std::shared_ptr<ClosedChainSystem>& s) {
          SwitchPlanner planner(s, std::make_shared<ClosedChainTracker>(s), SwitchOptions{});
          py::list out;
          for (int i = 0; i < s->numArms(); ++i) {
            py::dict d;
            d["half_width"] = planner.graspHalfWidths()[i];
            d["pad_half_length"] = planner.padHalfLengths()[i];
            out.append(d);
          }
          return out;
        },
        py::arg("system"),
        "Stage 2's model of each arm's grasp in the statics (dicts: half_width, the distance from the TCP to "
        "the object's surface along TCP y; pad_half_length, half the length along TCP x of the finger pads' "
        "line contacts, found in the hand's shapes).");
}
