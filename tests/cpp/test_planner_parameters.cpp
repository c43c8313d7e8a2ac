// The parameter registry (planner_parameters.hpp) against the planner's OMPL
// ParamSet and PlannerParameters: every entry is an OMPL parameter of the planner
// with the registry's default, a value set through either reaches the struct the
// planner reads, and bad values are refused with the parameter's name.
#include <gtest/gtest.h>
#include <ompl/base/SpaceInformation.h>

#include <cmath>
#include <set>
#include <sstream>
#include <string>

#include "ikswitch/core/error.hpp"
#include "ikswitch/planner_parameters.hpp"
#include "lshape_fixture.hpp"

namespace {

using ikswitch::ParameterInfo;
using ikswitch::ParameterType;
using ikswitch::PlannerParameters;

// A valid value other than the default: inside the range, of the type.
double otherValue(const ParameterInfo& p) {
  const double d = p.defaultValue();
  if (p.type == ParameterType::Boolean) return d != 0.0 ? 0.0 : 1.0;
  if (p.type == ParameterType::Integer) return d + 1 <= p.upper ? d + 1 : d - 1;
  return d > 0 ? 1.5 * d : 0.25;
}

std::shared_ptr<ikswitch::IKSwitchPlanner> makePlanner(const test::LShape& L) {
  auto space = std::make_shared<ikswitch::CompositeStateSpace>(L.system, L.box);
  auto si = std::make_shared<ompl::base::SpaceInformation>(space);
  return std::make_shared<ikswitch::IKSwitchPlanner>(si);
}

TEST(PlannerParameters, NamesAreUniqueAndDocumented) {
  std::set<std::string> names;
  for (const auto& p : ikswitch::plannerParameters()) {
    EXPECT_TRUE(names.insert(p.name).second) << p.name;
    EXPECT_FALSE(p.doc.empty()) << p.name;
    EXPECT_TRUE(p.stage == "search" || p.stage == "stage 1" || p.stage == "stage 2" || p.stage == "post-processing")
        << p.name;
    EXPECT_NO_THROW(p.check(p.defaultValue())) << p.name << ": its default is outside its own range";
  }
  EXPECT_GE(names.size(), 25u);
}

TEST(PlannerParameters, EveryOneIsAnOmplParameterOfThePlannerWithItsDefault) {
  const test::LShape L;
  auto planner = makePlanner(L);
  const PlannerParameters defaults;
  EXPECT_EQ(planner->params().size(), ikswitch::plannerParameters().size());
  for (const auto& p : ikswitch::plannerParameters()) {
    ASSERT_TRUE(planner->params().hasParam(p.name)) << p.name;
    // OMPL prints values with six significant digits: compare numerically to that.
    const std::string shown = planner->params()[p.name].getValue();
    EXPECT_NEAR(std::stod(shown), p.get(defaults), 1e-5 * std::abs(p.get(defaults))) << p.name << " = " << shown;
    EXPECT_FALSE(p.omplRange().empty()) << p.name;
  }
}

TEST(PlannerParameters, SetThroughOmplReachesThePlannersParameters) {
  const test::LShape L;
  for (const auto& p : ikswitch::plannerParameters()) {
    auto planner = makePlanner(L);
    const double v = otherValue(p);
    std::ostringstream text;
    text.precision(17);
    if (p.type == ParameterType::Real) text << v;
    else text << static_cast<long long>(v);
    ASSERT_TRUE(planner->params().setParam(p.name, text.str())) << p.name << " = " << text.str();
    EXPECT_NEAR(p.get(planner->getParameters()), v, 1e-6 * (1 + std::abs(v))) << p.name;
    // Nothing else moved.
    for (const auto& q : ikswitch::plannerParameters())
      if (q.name != p.name) EXPECT_EQ(q.get(planner->getParameters()), q.defaultValue()) << p.name << " moved " << q.name;
  }
}

TEST(PlannerParameters, BadValuesAreRefusedWithTheName) {
  PlannerParameters params;
  for (const auto& p : ikswitch::plannerParameters()) {
    if (p.type == ParameterType::Boolean) {
      EXPECT_THROW(ikswitch::setPlannerParameter(params, p.name, 0.5), ikswitch::InvalidInput) << p.name;
      continue;
    }
    EXPECT_THROW(ikswitch::setPlannerParameter(params, p.name, std::nan("")), ikswitch::InvalidInput) << p.name;
    EXPECT_THROW(ikswitch::setPlannerParameter(params, p.name, p.lower - 1), ikswitch::InvalidInput) << p.name;
    if (p.lower_open) EXPECT_THROW(ikswitch::setPlannerParameter(params, p.name, p.lower), ikswitch::InvalidInput);
    if (std::isfinite(p.upper))
      EXPECT_THROW(ikswitch::setPlannerParameter(params, p.name, p.upper + 1), ikswitch::InvalidInput) << p.name;
    if (p.type == ParameterType::Integer)
      EXPECT_THROW(ikswitch::setPlannerParameter(params, p.name, p.defaultValue() + 0.5), ikswitch::InvalidInput);
    try {
      ikswitch::setPlannerParameter(params, p.name, p.lower - 1);
    } catch (const ikswitch::InvalidInput& e) {
      EXPECT_NE(std::string(e.what()).find("'" + p.name + "'"), std::string::npos) << e.what();
    }
  }
  // Through OMPL's setParam (which reports a setter's exception as a false return
  // and a warning) a bad value is refused and changes nothing.
  const test::LShape L;
  auto planner = makePlanner(L);
  EXPECT_FALSE(planner->params().setParam("range", "-1"));
  EXPECT_FALSE(planner->params().setParam("nearest_k", "0"));
  EXPECT_EQ(planner->getRange(), PlannerParameters{}.range);
  EXPECT_EQ(planner->getNearestK(), PlannerParameters{}.nearest_k);
}

TEST(PlannerParameters, AnUnknownNameListsTheKnownOnes) {
  PlannerParameters params;
  try {
    ikswitch::setPlannerParameter(params, "step_sise", 0.3);
    FAIL() << "no error";
  } catch (const ikswitch::InvalidInput& e) {
    const std::string what = e.what();
    EXPECT_NE(what.find("'step_sise'"), std::string::npos) << what;
    EXPECT_NE(what.find("range"), std::string::npos) << what;
  }
}

}  // namespace
