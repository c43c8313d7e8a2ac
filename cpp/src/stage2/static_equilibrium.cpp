#include "ikswitch/stage2/static_equilibrium.hpp"

#include <ClpFactorization.hpp>
#include <ClpSimplex.hpp>

#include <cmath>
#include <limits>

#include "ikswitch/core/error.hpp"

namespace ikswitch {

namespace {

constexpr double kUnitTol = 1e-6;        // |n| = 1 within this
constexpr double kLoadWeight = 1e-3;     // objective weight of the largest support normal force
constexpr int kDenseRows = 100;          // dense LU up to this many rows

bool finite(const Eigen::Vector3d& v) { return v.allFinite(); }

void checkFriction(double mu, const std::string& what) {
  if (!std::isfinite(mu) || mu < 0) throw InvalidInput(what + ": friction must be finite and >= 0");
}

/// Two unit tangents completing the unit normal n to a right-handed frame.
void tangents(const Eigen::Vector3d& n, Eigen::Vector3d& t1, Eigen::Vector3d& t2) {
  Eigen::Index k;
  n.cwiseAbs().minCoeff(&k);  // the world axis least aligned with n
  t1 = n.cross(Eigen::Vector3d::Unit(k)).normalized();
  t2 = n.cross(t1);
}

/// Generators of the pyramid inscribed in the friction cone {|f_t| <= mu f_n}.
/// Each has normal component 1. A frictionless contact has the normal alone.
void generators(const Eigen::Vector3d& n, const Eigen::Vector3d& t1, const Eigen::Vector3d& t2, double mu,
                int edges, std::vector<Eigen::Vector3d>& out) {
  out.clear();
  if (mu == 0.0) {
    out.push_back(n);
    return;
  }
  for (int j = 0; j < edges; ++j) {
    const double a = 2.0 * M_PI * j / edges;
    out.push_back(n + mu * (std::cos(a) * t1 + std::sin(a) * t2));
  }
}

/// Column-major sparse LP being assembled.
struct Lp {
  std::vector<int> start{0}, index;
  std::vector<double> value, lower, upper, cost;
  void addColumn(double lo, double hi, double c) {
    lower.push_back(lo);
    upper.push_back(hi);
    cost.push_back(c);
  }
  void entry(int row, double v) {
    if (v != 0.0) {
      index.push_back(row);
      value.push_back(v);
    }
  }
  void endColumn() { start.push_back(static_cast<int>(index.size())); }
  int columns() const { return static_cast<int>(lower.size()); }
};

/// A contact force column: the force `e` applied at `p`, moment about `com`.
void wrenchEntries(Lp& lp, const Eigen::Vector3d& e, const Eigen::Vector3d& p, const Eigen::Vector3d& com) {
  const Eigen::Vector3d m = (p - com).cross(e);
  for (int r = 0; r < 3; ++r) lp.entry(r, e[r]);
  for (int r = 0; r < 3; ++r) lp.entry(3 + r, m[r]);
}

}  // namespace

std::vector<Eigen::Vector3d> GraspContactModel::contactPoints() const {
  const Eigen::Vector3d p = tcp.translation(), x = tcp.linear().col(0), y = tcp.linear().col(1);
  return {p + half_width * y + pad_half_length * x, p + half_width * y - pad_half_length * x,
          p - half_width * y + pad_half_length * x, p - half_width * y - pad_half_length * x};
}

std::vector<Eigen::Vector3d> GraspContactModel::contactNormals() const {
  const Eigen::Vector3d y = tcp.linear().col(1);
  return {-y, -y, y, y};
}

EquilibriumResult checkStaticEquilibrium(double mass, const Eigen::Vector3d& com_world,
                                         const std::vector<SupportContact>& supports,
                                         const std::vector<GraspContactModel>& grasps,
                                         const EquilibriumOptions& options) {
  // ---- validation
  if (!std::isfinite(mass) || mass < 0) throw InvalidInput("static equilibrium: the mass must be finite and >= 0");
  if (!finite(com_world)) throw InvalidInput("static equilibrium: the centre of mass has NaN or infinite entries");
  if (options.cone_edges < 3) throw InvalidInput("static equilibrium: cone_edges must be >= 3");
  if (!finite(options.gravity)) throw InvalidInput("static equilibrium: gravity has NaN or infinite entries");
  for (size_t i = 0; i < supports.size(); ++i) {
    const auto& c = supports[i];
    const std::string what = "static equilibrium: support contact " + std::to_string(i);
    if (!finite(c.point)) throw InvalidInput(what + ": the point has NaN or infinite entries");
    if (!finite(c.normal) || std::abs(c.normal.norm() - 1.0) > kUnitTol)
      throw InvalidInput(what + ": the normal must be a unit vector");
    checkFriction(c.friction, what);
  }
  for (size_t k = 0; k < grasps.size(); ++k) {
    const auto& g = grasps[k];
    const std::string what = "static equilibrium: grasp " + std::to_string(k);
    checkedPose(g.tcp.matrix(), what + " TCP pose");
    if (!std::isfinite(g.half_width) || g.half_width <= 0) throw InvalidInput(what + ": half_width must be > 0");
    if (!std::isfinite(g.pad_half_length) || g.pad_half_length < 0)
      throw InvalidInput(what + ": pad_half_length must be >= 0");
    checkFriction(g.friction, what);
    if (!std::isfinite(g.max_grip_force) || g.max_grip_force < 0)
      throw InvalidInput(what + ": max_grip_force must be finite and >= 0");
  }

  EquilibriumResult result;
  const Eigen::Vector3d force_rhs = -mass * options.gravity;  // sum f_i
  const double scale = 1.0 + force_rhs.norm();
  const double tol = 1e-6 * scale;

  if (supports.empty() && grasps.empty()) {
    result.feasible = force_rhs.norm() <= tol;
    if (!result.feasible) result.reason = "no contact: nothing balances gravity";
    return result;
  }

  // ---- columns: support generators, [grip s_k, finger generators] per grasp, the load bound T
  const int n_supports = static_cast<int>(supports.size());
  const int n_fingers = 4 * static_cast<int>(grasps.size());
  const int finger_row0 = 6, load_row0 = 6 + n_fingers;
  const int n_rows = load_row0 + n_supports;
  const double inf = COIN_DBL_MAX;

  Lp lp;
  std::vector<std::vector<Eigen::Vector3d>> gens(n_supports + n_fingers);  // generators per contact
  std::vector<int> first_col(n_supports + n_fingers);
  std::vector<int> grip_col(grasps.size());
  Eigen::Vector3d t1, t2;

  for (int i = 0; i < n_supports; ++i) {
    const auto& c = supports[i];
    tangents(c.normal, t1, t2);
    generators(c.normal, t1, t2, c.friction, options.cone_edges, gens[i]);
    first_col[i] = lp.columns();
    for (const auto& e : gens[i]) {
      lp.addColumn(0.0, inf, 0.0);
      wrenchEntries(lp, e, c.point, com_world);
      lp.entry(load_row0 + i, 1.0);  // normal force of contact i (every generator has normal part 1) <= T
      lp.endColumn();
    }
  }
  for (size_t k = 0; k < grasps.size(); ++k) {
    const auto& g = grasps[k];
    grip_col[k] = lp.columns();
    lp.addColumn(0.0, g.max_grip_force, 1.0);
    for (int f = 0; f < 4; ++f) lp.entry(finger_row0 + 4 * static_cast<int>(k) + f, -0.5);
    lp.endColumn();
    const auto points = g.contactPoints();
    const auto normals = g.contactNormals();
    for (int f = 0; f < 4; ++f) {
      const int ci = n_supports + 4 * static_cast<int>(k) + f, row = finger_row0 + 4 * static_cast<int>(k) + f;
      // tangents along the approach (TCP z) and the pad length (TCP x)
      generators(normals[f], g.tcp.linear().col(2), g.tcp.linear().col(0), g.friction, options.cone_edges, gens[ci]);
      first_col[ci] = lp.columns();
      for (const auto& e : gens[ci]) {
        lp.addColumn(0.0, inf, 0.0);
        wrenchEntries(lp, e, points[f], com_world);
        lp.entry(row, 1.0);  // sum_j lambda_j = s_k / 2
        lp.endColumn();
      }
    }
  }
  if (n_supports > 0) {
    lp.addColumn(0.0, inf, kLoadWeight);
    for (int i = 0; i < n_supports; ++i) lp.entry(load_row0 + i, -1.0);
    lp.endColumn();
  }

  // ---- rows: force balance, moment balance about the COM, finger normal split, support loads <= T
  std::vector<double> row_lo(n_rows, 0.0), row_hi(n_rows, 0.0);
  for (int r = 0; r < 3; ++r) row_lo[r] = row_hi[r] = force_rhs[r];
  for (int i = 0; i < n_supports; ++i) row_lo[load_row0 + i] = -inf;

  // A fresh model per call (reentrant). The rows are already O(1) N and N m, so
  // no scaling: with Clp's scaling the dual simplex may stop "optimal" on the
  // scaled problem with unscaled dual infeasibilities (secondary status 3), i.e.
  // a feasible but not least squeeze. The dense factorisation suits these tiny
  // bases and halves the solve time (the default one allocates ~1 MB per factorisation).
  ClpSimplex model;
  model.setLogLevel(0);
  model.loadProblem(lp.columns(), n_rows, lp.start.data(), lp.index.data(), lp.value.data(), lp.lower.data(),
                    lp.upper.data(), lp.cost.data(), row_lo.data(), row_hi.data());
  model.setOptimizationDirection(1.0);
  model.scaling(0);
  if (n_rows <= kDenseRows) model.factorization()->forceOtherFactorization(1);
  model.dual();
  if (model.isProvenOptimal() && model.secondaryStatus() != 0) model.primal(1);  // clean up, should not happen

  if (!model.isProvenOptimal()) {
    if (model.isProvenPrimalInfeasible())
      result.reason = "infeasible: no contact forces within the friction cones and grip bounds balance gravity";
    else
      result.reason = "the LP solver stopped with Clp status " + std::to_string(model.status());
    return result;
  }

  // ---- forces and an independent check of the wrench balance
  const double* x = model.primalColumnSolution();
  auto force = [&](int ci) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < gens[ci].size(); ++j) f += std::max(0.0, x[first_col[ci] + j]) * gens[ci][j];
    return f;
  };
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
  for (int i = 0; i < n_supports; ++i) {
    result.support_forces.push_back(force(i));
    F += result.support_forces.back();
    M += (supports[i].point - com_world).cross(result.support_forces.back());
  }
  for (size_t k = 0; k < grasps.size(); ++k) {
    result.grip_forces.push_back(x[grip_col[k]]);
    const auto points = grasps[k].contactPoints();
    for (int f = 0; f < 4; ++f) {
      result.finger_forces.push_back(force(n_supports + 4 * static_cast<int>(k) + f));
      F += result.finger_forces.back();
      M += (points[f] - com_world).cross(result.finger_forces.back());
    }
  }
  result.residual = std::max((F - force_rhs).cwiseAbs().maxCoeff(), M.cwiseAbs().maxCoeff());
  if (result.residual > tol) {
    result.reason = "the LP solution leaves a wrench residual of " + std::to_string(result.residual);
    result.support_forces.clear();
    result.finger_forces.clear();
    result.grip_forces.clear();
    return result;
  }
  result.feasible = true;
  return result;
}

}  // namespace ikswitch
