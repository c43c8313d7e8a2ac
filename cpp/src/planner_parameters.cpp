#include "ikswitch/planner_parameters.hpp"

#include <cmath>
#include <limits>
#include <algorithm>
#include <sstream>
#include <type_traits>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

constexpr double kInf = std::numeric_limits<double>::infinity();

std::string number(double v) {
  if (std::isinf(v)) return v > 0 ? "inf" : "-inf";
  std::ostringstream os;
  os << v;
  return os.str();
}

// An entry whose value is the member `field` of PlannerParameters (or of one of
// its option structs, reached through `owner`).
template <class Owner, class T>
ParameterInfo entry(const char* name, ParameterType type, const char* stage, double lower, bool lower_open,
                    double upper, const char* unit, const char* doc,
                    Owner& (*owner)(PlannerParameters&), T Owner::*field) {
  ParameterInfo i;
  i.name = name;
  i.type = type;
  i.stage = stage;
  i.lower = lower;
  i.lower_open = lower_open;
  i.upper = upper;
  i.unit = unit;
  i.doc = doc;
  i.get = [owner, field](const PlannerParameters& p) {
    return static_cast<double>(owner(const_cast<PlannerParameters&>(p)).*field);
  };
  i.set = [owner, field](PlannerParameters& p, double v) {
    if constexpr (std::is_same_v<T, bool>) owner(p).*field = v != 0.0;
    else owner(p).*field = static_cast<T>(v);
  };
  return i;
}

PlannerParameters& self(PlannerParameters& p) { return p; }
TrackingOptions& tracking(PlannerParameters& p) { return p.tracking; }
DiffIkOptions& diffIk(PlannerParameters& p) { return p.tracking.diff_ik; }
SwitchOptions& stage2(PlannerParameters& p) { return p.switch_options; }
PlacementOptions& placement(PlannerParameters& p) { return p.switch_options.placement; }
SwitchMemoryOptions& memory(PlannerParameters& p) { return p.switch_options.memory; }

using T = ParameterType;

constexpr bool open = true, closed = false;

// The registry's declarations, one table per stage in the order of the pipeline.

/// The search (section IV-A).
std::vector<ParameterInfo> searchParameters() {
  return {
      entry("max_regrasps", T::Integer, "search", 0, closed, 100, "",
            "largest number of IK switches on a path (the paper's R_max; a task's own field, not one of its params)", self, &PlannerParameters::max_regrasps),
      entry("range", T::Real, "search", 0, open, kInf, "",
            "extension step: the largest SE(3) distance of one tree edge (paper: 0.3-0.4)", self,
            &PlannerParameters::range),
      entry("nearest_k", T::Integer, "search", 1, closed, 64, "", "nearest vertices tried per extension (paper: 2)",
            self, &PlannerParameters::nearest_k),
      entry("goal_configs", T::Integer, "search", 1, closed, 256, "",
            "goal composite configurations (IK combinations) rooted in the goal tree", self,
            &PlannerParameters::goal_configs),
      entry("keep_partial", T::Boolean, "search", 0, closed, 1, "",
            "keep the valid part of a trapped extension (at least a quarter step), as RRT-Connect does", self,
            &PlannerParameters::keep_partial),
      entry("regrasp_penalty", T::Real, "search", 0, closed, kInf, "",
            "nearest-neighbour bias: each IK switch adds this many ranges to a vertex's distance", self,
            &PlannerParameters::regrasp_penalty),
      entry("blacklist_radius", T::Real, "search", 0, closed, kInf, "",
            "SE(3) radius blacklisted around an IK switch stage 2 could not plan; 0: range / 20", self,
            &PlannerParameters::blacklist_radius),
      entry("stage1_share", T::Real, "search", 0, closed, kInf, "",
            "after a failed IK switch, stage-1 iterations per placement it tracked before stage 2 plans a new "
            "switch (0: none)", self, &PlannerParameters::stage1_share),
      entry("plan_regrasps", T::Boolean, "search", 0, closed, 1, "",
            "plan the IK switches (stage 2) and return a complete plan; false: the global path only", self,
            &PlannerParameters::plan_regrasps),
  };
}

/// Stage 1: closed-chain tracking (section IV-B).
std::vector<ParameterInfo> stage1Parameters() {
  return {
      entry("rotation_weight", T::Real, "stage 1", 0, closed, kInf, "m/rad",
            "c of the SE(3) distance sqrt(c theta^2 + |dp|^2)", tracking, &TrackingOptions::rotation_weight),
      entry("velocity_scale", T::Real, "stage 1", 0, open, kInf, "",
            "scales the tracked object speeds; check points every check_period / velocity_scale", tracking,
            &TrackingOptions::velocity_scale),
      entry("check_period", T::Real, "stage 1", 0, open, kInf, "s",
            "time between check points of a tracked path at velocity_scale 1 (paper: 0.03 s / 0.5)", tracking,
            &TrackingOptions::check_period),
      entry("max_object_speed", T::Real, "stage 1", 0, open, kInf, "m/s",
            "the tracked object's linear speed at velocity_scale 1", tracking, &TrackingOptions::max_object_speed),
      entry("max_object_angular_speed", T::Real, "stage 1", 0, open, kInf, "rad/s",
            "the tracked object's angular speed at velocity_scale 1", tracking,
            &TrackingOptions::max_object_angular_speed),
      entry("max_step_translation", T::Real, "stage 1", 0, open, kInf, "m",
            "largest object translation between check points", tracking, &TrackingOptions::max_step_translation),
      entry("max_step_rotation", T::Real, "stage 1", 0, open, kInf, "rad",
            "largest object rotation between check points", tracking, &TrackingOptions::max_step_rotation),
      entry("diff_ik_iterations", T::Integer, "stage 1", 1, closed, 1000, "",
            "differential-IK iterations per check point", diffIk, &DiffIkOptions::max_iterations),
      entry("diff_ik_tolerance_sq", T::Real, "stage 1", 0, open, kInf, "",
            "differential IK's tolerance on the squared pose error (m^2 + rad^2)", diffIk,
            &DiffIkOptions::tolerance_sq),
      entry("limit_margin", T::Real, "stage 1", 0, open, kInf, "rad",
            "a joint this close to a limit counts as at the limit", tracking, &TrackingOptions::limit_margin),
      entry("regrasp_backoff", T::Real, "stage 1", 0, closed, kInf, "",
            "SE(3) distance back along the path from a joint limit to the IK-switch request", tracking,
            &TrackingOptions::regrasp_backoff),
  };
}

/// Stage 2: the IK switches (section IV-C, Algorithm 3).
std::vector<ParameterInfo> stage2Parameters() {
  return {
      entry("placement_tries", T::Integer, "stage 2", 1, closed, 1000, "",
            "perturbed object poses tried per IK switch (paper: 5)", stage2, &SwitchOptions::placement_tries),
      entry("candidates_per_try", T::Integer, "stage 2", 1, closed, 1000, "",
            "placements (distinct features, then lateral shifts) tried per pose", stage2, &SwitchOptions::candidates_per_try),
      entry("switch_family_failures", T::Integer, "stage 2", 0, closed, 1000, "",
            "failed IK-switch requests after which their family (same arms, nearby joints) is refused; 0: never",
            memory, &SwitchMemoryOptions::family_failures),
      entry("switch_family_tolerance", T::Real, "stage 2", 0, closed, kInf, "rad",
            "joint distance (max norm) within which IK-switch requests and placement starts are one family",
            memory, &SwitchMemoryOptions::family_tolerance),
      entry("placement_features", T::Integer, "stage 2", 1, closed, 1000, "",
            "hull features per contact type (face, edge, vertex) placed per pose, least rotation first "
            "(paper: 1)",
            placement, &PlacementOptions::features_per_type),
      entry("placement_perturbation", T::Real, "stage 2", 0, open, kInf, "m",
            "radius of the lateral perturbations of a placement", placement,
            &PlacementOptions::lateral_perturbation),
      entry("retreat_distance", T::Real, "stage 2", 0, open, kInf, "m",
            "retreat of the TCP along its -z before and after a transit", stage2, &SwitchOptions::retreat_distance),
      entry("transit_timeout", T::Real, "stage 2", 0, open, kInf, "s",
            "RRT-Connect time per transit of a released arm", stage2, &SwitchOptions::transit_timeout),
      entry("max_grip_force", T::Real, "stage 2", 0, open, kInf, "N",
            "largest grip force of a gripper in the static-equilibrium check (hardware)", stage2,
            &SwitchOptions::max_grip_force),
      entry("finger_friction", T::Real, "stage 2", 0, open, kInf, "",
            "Coulomb coefficient of finger pad and object in the static-equilibrium check (hardware)", stage2,
            &SwitchOptions::finger_friction),
      entry("statics_safety_factor", T::Real, "stage 2", 1, closed, 100, "",
            "reserve of a placement's static equilibrium: every friction coefficient and grip bound divided by it",
            stage2, &SwitchOptions::statics_safety_factor),
  };
}

/// Post-processing.
std::vector<ParameterInfo> postProcessingParameters() {
  return {
      entry("shortcut_attempts", T::Integer, "post-processing", 0, closed, 100000, "",
            "shortcuts tried per closed-chain transfer of the plan (re-tracked, grasps kept)", self,
            &PlannerParameters::shortcut_attempts),
  };
}

/// Every parameter, stage by stage.
std::vector<ParameterInfo> makeRegistry() {
  std::vector<ParameterInfo> all;
  for (auto stage : {searchParameters, stage1Parameters, stage2Parameters, postProcessingParameters})
    for (ParameterInfo& p : stage()) all.push_back(std::move(p));
  return all;
}

}  // namespace

double ParameterInfo::defaultValue() const { return get(PlannerParameters{}); }

double ParameterInfo::check(double v) const {
  const std::string what = "planner parameter '" + name + "'";
  if (type == ParameterType::Boolean) {
    if (v != 0.0 && v != 1.0) throw InvalidInput(what + " must be true or false, got " + number(v));
    return v;
  }
  if (!std::isfinite(v)) throw InvalidInput(what + " must be a finite number, got " + number(v));
  if (type == ParameterType::Integer && v != std::floor(v))
    throw InvalidInput(what + " must be an integer, got " + number(v));
  if ((lower_open ? !(v > lower) : !(v >= lower)) || v > upper)
    throw InvalidInput(what + " must be in " + rangeText() + ", got " + number(v));
  return v;
}

std::string ParameterInfo::rangeText() const {
  if (type == ParameterType::Boolean) return "true or false";
  return (lower_open ? "(" : "[") + number(lower) + ", " + number(upper) + (std::isinf(upper) ? ")" : "]");
}

std::string ParameterInfo::omplRange() const {
  if (type == ParameterType::Boolean) return "0,1";
  // OMPL's suggestion is a finite sweep: unbounded ranges end at ten times the default (or 1).
  const double def = defaultValue();
  const double hi = std::isinf(upper) ? std::max(10.0 * def, 1.0) : upper;
  if (type == ParameterType::Integer) return number(lower) + ":1:" + number(hi);
  return number(lower) + ":" + number((hi - lower) / 100.0) + ":" + number(hi);
}

const std::vector<ParameterInfo>& plannerParameters() {
  static const std::vector<ParameterInfo> registry = makeRegistry();
  return registry;
}

const ParameterInfo* findPlannerParameter(std::string_view name) {
  for (const auto& p : plannerParameters())
    if (p.name == name) return &p;
  return nullptr;
}

void setPlannerParameter(PlannerParameters& p, std::string_view name, double value) {
  const ParameterInfo* info = findPlannerParameter(name);
  if (!info) {
    std::string known;
    for (const auto& q : plannerParameters()) known += (known.empty() ? "" : ", ") + q.name;
    throw InvalidInput("unknown planner parameter '" + std::string(name) + "' (known: " + known + ")");
  }
  info->set(p, info->check(value));
}

}  // namespace ikswitch
