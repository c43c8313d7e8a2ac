// The IK-switch planner's parameters, each declared once.
//
// PlannerParameters holds every parameter of a planning query (the search, the
// closed-chain tracking of stage 1, the IK switches of stage 2, post-processing);
// its member initializers are the defaults. plannerParameters() is the registry:
// one entry per user-visible parameter with its name, type, range, unit, one line
// of documentation and accessors into PlannerParameters. Everything else reads
// it: IKSwitchPlanner's OMPL ParamSet (so that ompl::tools::Benchmark and
// setParam() see every parameter), the Python bindings (keyword checks), and
// through them the Python side (task files, plan() keywords, the CLI's help and
// the README's parameter table, which are generated from it).
#pragma once

#include <functional>
#include <string>
#include <string_view>
#include <vector>

#include "ikswitch/stage1/closed_chain_path.hpp"
#include "ikswitch/stage2/switch_planner.hpp"

namespace ikswitch {

struct PlannerParameters {
  int max_regrasps = 3;          ///< largest number of IK switches on a path (the paper's R_max)
  double range = 0.4;            ///< SE(3) extension step (paper: 0.3-0.4)
  int nearest_k = 2;             ///< nearest vertices tried per extension (paper: 2)
  int goal_configs = 4;          ///< goal composite configurations rooted in the goal tree
  bool keep_partial = true;      ///< keep the valid part of a trapped extension
  bool plan_regrasps = true;     ///< stage 2 on: a complete plan; off: the global path only
  int shortcut_attempts = 30;    ///< shortcuts tried per closed-chain transfer of the plan
  double regrasp_penalty = 0.5;  ///< nearest-neighbour bias: `range`s added per IK switch
  double blacklist_radius = 0.0; ///< SE(3) radius around a failed switch pose; 0: range / 20
  double stage1_share = 1.0;     ///< stage-1 iterations per placement a failed IK switch tracked
  TrackingOptions tracking;      ///< stage 1
  SwitchOptions switch_options;  ///< stage 2
};

enum class ParameterType { Real, Integer, Boolean };

/// One registry entry. Values travel as doubles (integers and booleans exactly).
struct ParameterInfo {
  std::string name;
  ParameterType type = ParameterType::Real;
  std::string stage;      ///< "search", "stage 1", "stage 2" or "post-processing"
  double lower = 0.0;     ///< smallest allowed value
  double upper = 0.0;     ///< largest allowed value (may be infinity)
  bool lower_open = false;///< true: the value must be strictly above `lower`
  std::string unit;       ///< SI unit, "" when dimensionless
  std::string doc;        ///< one line
  std::function<double(const PlannerParameters&)> get;
  std::function<void(PlannerParameters&, double)> set;

  /// The value of a default-constructed PlannerParameters.
  double defaultValue() const;
  /// `value` if it is of the type and in the range; else throws InvalidInput naming the parameter.
  double check(double value) const;
  /// "(0, inf)", "[1, 64]", "true or false".
  std::string rangeText() const;
  /// OMPL's range suggestion ("lower:step:upper", "0,1").
  std::string omplRange() const;
};

/// The registry, in a fixed order (search, stage 1, stage 2, post-processing).
const std::vector<ParameterInfo>& plannerParameters();
/// The entry named `name`, or nullptr.
const ParameterInfo* findPlannerParameter(std::string_view name);
/// Checks and sets one parameter; an unknown name throws InvalidInput listing the known ones.
void setPlannerParameter(PlannerParameters& p, std::string_view name, double value);

}  // namespace ikswitch
