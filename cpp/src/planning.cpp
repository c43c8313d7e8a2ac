#include "ikswitch/planning.hpp"

#include <ompl/base/PlannerTerminationCondition.h>
#include <ompl/base/ProblemDefinition.h>
#include <ompl/base/SpaceInformation.h>

#include "ikswitch/core/error.hpp"
#include "core/ompl_log.hpp"

namespace ikswitch {

namespace ob = ompl::base;

PlanResult planIKSwitch(const PlanRequest& req) {
  if (!req.system) throw InvalidInput("plan: no closed-chain system");
  if (!(req.timeout > 0) || !std::isfinite(req.timeout))
    throw InvalidInput("plan: timeout must be a positive number of seconds, got " + std::to_string(req.timeout));
  req.system->checkConfig(req.start, "plan: start");
  checkedPose(req.goal.matrix(), "plan: goal pose");
  QuietOmplLogs quiet;

  auto space = std::make_shared<CompositeStateSpace>(req.system, req.box, req.parameters.tracking.rotation_weight);
  auto si = std::make_shared<ob::SpaceInformation>(space);
  si->setStateValidityChecker(std::make_shared<CompositeValidityChecker>(si));
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> start(space);
  space->toState(req.start, start.get());
  pdef->addStartState(start);
  auto goal = std::make_shared<ObjectPoseGoal>(si, req.goal);
  if (!req.goal_configurations.empty()) goal->setConfigurations(req.goal_configurations);
  pdef->setGoal(goal);

  auto planner = std::make_shared<IKSwitchPlanner>(si);
  planner->setParameters(req.parameters);
  planner->setSeed(req.seed);
  planner->setProblemDefinition(pdef);
  planner->setup();

  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(req.timeout);
  if (req.should_stop)
    ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition(req.should_stop));
  const ob::PlannerStatus st = planner->solve(ptc);

  PlanResult res;
  res.success = st == ob::PlannerStatus::EXACT_SOLUTION;
  res.stats = planner->stats();
  if (res.success) {
    res.status = "solved";
    res.path = planner->globalPath();
    res.plan = planner->plan();
  } else {
    res.status = planner->failureReason();
    if (req.should_stop && req.should_stop()) res.status = "interrupted";
  }
  return res;
}

}  // namespace ikswitch
