// Internal: inverse kinematics of 7-joint arms by holding one joint (the
// redundancy joint) at each value of a grid and solving the other six in
// every branch: in closed form when the six-joint chain left at that value has
// one (analytic_ik.hpp: KUKA iiwa with joint 3 held leaves a spherical wrist
// and intersecting shoulder axes; Panda with joint 7 held leaves a spherical
// shoulder, as in He and Liu, "Analytical Inverse Kinematics for Franka Emika
// Panda", ICARM 2021), numerically (numeric_ik.hpp) otherwise.
#pragma once

#include <memory>
#include <string>
#include <vector>

#include "model/ik_geometry.hpp"
#include "model/numeric_ik.hpp"

namespace ikswitch::detail {

class RedundantIk {
 public:
  /// `joint` (index) held at each of `values` (within its limits). `cell` > 0: the
  /// values are the centres of grid cells of that width, refined for poses that
  /// have no solution at any of them (see solveAnalytic).
  RedundantIk(const std::vector<ArmJoint>& joints, const Pose& tip_offset, int joint, std::vector<double> values,
              double cell = 0.0);

  int joint() const { return joint_; }
  const std::vector<double>& values() const { return values_; }
  /// Every value has a closed form for the other six joints.
  bool analytic() const { return analytic_; }
  /// The closed form's class, or why there is none.
  const std::string& description() const { return description_; }

  /// Every solution at every value (closed form), within [lo, hi], 2*pi copies of
  /// the six solved joints included (not of the held one: the grid covers its range).
  /// A pose with no solution at any grid value (its self-motion passes between
  /// them within the limits) is tried at the centres of the half cells, then of
  /// the quarter cells, ..., down to 1/16 of a cell, until some value gives one.
  /// Written into out[count], ... as expandBranches does.
  void solveAnalytic(const Pose& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                     std::vector<Eigen::VectorXd>& out, size_t& count) const;
  /// The solution of solveAnalytic's list nearest to `from` in the largest joint
  /// difference (the first in the list's order among equally near ones): the values
  /// are solved nearest to from[joint] first, until the next one is farther from it
  /// than the best solution found (its solutions would be too: the held joint is the
  /// value itself). When none of the values has a solution, solveAnalytic's list
  /// (with its refinement) is scanned. False when there is no solution.
  bool solveNearest(const Pose& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi, const Eigen::VectorXd& from,
                    Eigen::VectorXd& best) const;
  /// solveAnalytic's refinement alone (the half cells, quarter cells, ... until a level
  /// gives a solution), appended as expandBranches does.
  void solveRefined(const Pose& T, const Eigen::VectorXd& lo, const Eigen::VectorXd& hi,
                    std::vector<Eigen::VectorXd>& out, size_t& count) const;
  /// The same at one value of the held joint, closed form when it applies there, else numeric.
  void solveAt(const Arm& arm, const Pose& T, double value, int restarts, unsigned seed,
               std::vector<Eigen::VectorXd>& out) const;
  /// The numeric solver at every value (`restarts` starts each).
  void solveNumeric(const Arm& arm, const Pose& T, int restarts, unsigned seed, std::vector<Eigen::VectorXd>& out) const;

  /// Whether holding `joint` leaves a closed form at each of `values` (and at two
  /// more values inside [lo, hi], so that the class does not hold by accident);
  /// `why` gives the class, or the reason when not.
  static bool closedFormWhenHeld(const ChainGeometry& g, int joint, const std::vector<double>& values, double lo,
                                 double hi, std::string& why);

 private:
  std::vector<ArmJoint> joints_;
  Pose tip_offset_;
  ChainGeometry geometry_;
  int joint_ = -1;
  std::vector<double> values_;
  double cell_ = 0.0;
  std::vector<std::shared_ptr<const Analytic6>> solvers_;  // per value
  std::vector<std::shared_ptr<const NumericIk>> numeric_;  // per value
  // The refinement's values and their solvers, level by level in solveAnalytic's
  // order (built once: they do not depend on the pose, and building one costs
  // more than a solve with it).
  struct Refined {
    double value;
    std::shared_ptr<const Analytic6> solver;
  };
  std::vector<std::vector<Refined>> refined_;
  bool analytic_ = false;
  std::string description_;
};

}  // namespace ikswitch::detail
