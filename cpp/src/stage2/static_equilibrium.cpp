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

/// Throws InvalidInput naming the first input out of its range (the mass, the centre of
/// mass, an option, or the field of a support contact or grasp).
void checkInputs(double mass, const Eigen::Vector3d& com_world, const std::vector<SupportContact>& supports,
                 const std::vector<GraspContactModel>& grasps, const EquilibriumOptions& options) {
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
}

/// The equilibrium LP: its columns (support generators, [grip s_k, finger generators]
/// per grasp, the load bound T) and rows (force balance, moment balance about the COM,
/// finger normal split, support loads <= T), with where each contact's columns start.
struct EquilibriumLp {
  Lp lp;
  std::vector<std::vector<Eigen::Vector3d>> gens;  // generators per contact: supports, then fingers
  std::vector<int> first_col, grip_col;
  std::vector<double> row_lo, row_hi;
  int n_supports = 0, n_rows = 0;
};

/// Adds the generator columns of every support contact.
void addSupportColumns(EquilibriumLp& q, const std::vector<SupportContact>& supports, const Eigen::Vector3d& com_world,
                       int cone_edges, int load_row0) {
  Eigen::Vector3d t1, t2;
  for (int i = 0; i < q.n_supports; ++i) {
    const auto& c = supports[i];
    tangents(c.normal, t1, t2);
    generators(c.normal, t1, t2, c.friction, cone_edges, q.gens[i]);
    q.first_col[i] = q.lp.columns();
    for (const auto& e : q.gens[i]) {
      q.lp.addColumn(0.0, COIN_DBL_MAX, 0.0);
      wrenchEntries(q.lp, e, c.point, com_world);
      q.lp.entry(load_row0 + i, 1.0);  // normal force of contact i (every generator has normal part 1) <= T
      q.lp.endColumn();
    }
  }
}

/// Adds, per grasp, the grip column s_k and the generator columns of its four finger contacts.
void addGraspColumns(EquilibriumLp& q, const std::vector<GraspContactModel>& grasps, const Eigen::Vector3d& com_world,
                     int cone_edges, int finger_row0) {
  for (size_t k = 0; k < grasps.size(); ++k) {
    const auto& g = grasps[k];
    q.grip_col[k] = q.lp.columns();
    q.lp.addColumn(0.0, g.max_grip_force, 1.0);
    for (int f = 0; f < 4; ++f) q.lp.entry(finger_row0 + 4 * static_cast<int>(k) + f, -0.5);
    q.lp.endColumn();
    const auto points = g.contactPoints();
    const auto normals = g.contactNormals();
    for (int f = 0; f < 4; ++f) {
      const int ci = q.n_supports + 4 * static_cast<int>(k) + f, row = finger_row0 + 4 * static_cast<int>(k) + f;
      // tangents along the approach (TCP z) and the pad length (TCP x)
      generators(normals[f], g.tcp.linear().col(2), g.tcp.linear().col(0), g.friction, cone_edges, q.gens[ci]);
      q.first_col[ci] = q.lp.columns();
      for (const auto& e : q.gens[ci]) {
        q.lp.addColumn(0.0, COIN_DBL_MAX, 0.0);
        wrenchEntries(q.lp, e, points[f], com_world);
        q.lp.entry(row, 1.0);  // sum_j lambda_j = s_k / 2
        q.lp.endColumn();
      }
    }
  }
}

/// The LP of contact forces balancing `force_rhs` and its moment: least total grip force,
/// plus a small weight on the largest support load.
EquilibriumLp equilibriumLp(const Eigen::Vector3d& com_world, const std::vector<SupportContact>& supports,
                            const std::vector<GraspContactModel>& grasps, const Eigen::Vector3d& force_rhs,
                            int cone_edges) {
  EquilibriumLp q;
  q.n_supports = static_cast<int>(supports.size());
  const int n_fingers = 4 * static_cast<int>(grasps.size());
  const int finger_row0 = 6, load_row0 = 6 + n_fingers;
  q.n_rows = load_row0 + q.n_supports;
  q.gens.resize(q.n_supports + n_fingers);
  q.first_col.resize(q.n_supports + n_fingers);
  q.grip_col.resize(grasps.size());

  addSupportColumns(q, supports, com_world, cone_edges, load_row0);
  addGraspColumns(q, grasps, com_world, cone_edges, finger_row0);
  if (q.n_supports > 0) {
    q.lp.addColumn(0.0, COIN_DBL_MAX, kLoadWeight);
    for (int i = 0; i < q.n_supports; ++i) q.lp.entry(load_row0 + i, -1.0);
    q.lp.endColumn();
  }

  q.row_lo.assign(q.n_rows, 0.0);
  q.row_hi.assign(q.n_rows, 0.0);
  for (int r = 0; r < 3; ++r) q.row_lo[r] = q.row_hi[r] = force_rhs[r];
  for (int i = 0; i < q.n_supports; ++i) q.row_lo[load_row0 + i] = -COIN_DBL_MAX;
  return q;
}

/// Solves the LP with Clp's dual simplex into `model`; false with the reason when not optimal.
bool solve(EquilibriumLp& q, ClpSimplex& model, std::string& reason) {
  // The rows are already O(1) N and N m, so
  // no scaling: with Clp's scaling the dual simplex may stop "optimal" on the
  // scaled problem with unscaled dual infeasibilities (secondary status 3), i.e.
  // a feasible but not least squeeze. The dense factorisation suits these tiny
  // bases and halves the solve time (the default one allocates ~1 MB per factorisation).
  model.setLogLevel(0);
  model.loadProblem(q.lp.columns(), q.n_rows, q.lp.start.data(), q.lp.index.data(), q.lp.value.data(),
                    q.lp.lower.data(), q.lp.upper.data(), q.lp.cost.data(), q.row_lo.data(), q.row_hi.data());
  model.allSlackBasis(true);
  model.setOptimizationDirection(1.0);
  model.scaling(0);
  if (q.n_rows <= kDenseRows) model.factorization()->forceOtherFactorization(1);
  model.dual();
  if (model.isProvenOptimal() && model.secondaryStatus() != 0) model.primal(1);  // clean up, should not happen

  if (model.isProvenOptimal()) return true;
  if (model.isProvenPrimalInfeasible())
    reason = "infeasible: no contact forces within the friction cones and grip bounds balance gravity";
  else
    reason = "the LP solver stopped with Clp status " + std::to_string(model.status());
  return false;
}

/// The contact forces of the LP's solution `x` into `result`, with the residual of an
/// independent check of the wrench balance.
void readForces(const EquilibriumLp& q, const double* x, const Eigen::Vector3d& com_world,
                const std::vector<SupportContact>& supports, const std::vector<GraspContactModel>& grasps,
                const Eigen::Vector3d& force_rhs, EquilibriumResult& result) {
  auto force = [&](int ci) {
    Eigen::Vector3d f = Eigen::Vector3d::Zero();
    for (size_t j = 0; j < q.gens[ci].size(); ++j) f += std::max(0.0, x[q.first_col[ci] + j]) * q.gens[ci][j];
    return f;
  };
  Eigen::Vector3d F = Eigen::Vector3d::Zero(), M = Eigen::Vector3d::Zero();
  for (int i = 0; i < q.n_supports; ++i) {
    result.support_forces.push_back(force(i));
    F += result.support_forces.back();
    M += (supports[i].point - com_world).cross(result.support_forces.back());
  }
  for (size_t k = 0; k < grasps.size(); ++k) {
    result.grip_forces.push_back(x[q.grip_col[k]]);
    const auto points = grasps[k].contactPoints();
    for (int f = 0; f < 4; ++f) {
      result.finger_forces.push_back(force(q.n_supports + 4 * static_cast<int>(k) + f));
      F += result.finger_forces.back();
      M += (points[f] - com_world).cross(result.finger_forces.back());
    }
  }
  result.residual = std::max((F - force_rhs).cwiseAbs().maxCoeff(), M.cwiseAbs().maxCoeff());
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
  checkInputs(mass, com_world, supports, grasps, options);
  EquilibriumResult result;
  const Eigen::Vector3d force_rhs = -mass * options.gravity;  // sum f_i
  const double scale = 1.0 + force_rhs.norm();
  const double tol = 1e-6 * scale;

  if (supports.empty() && grasps.empty()) {
    result.feasible = force_rhs.norm() <= tol;
    if (!result.feasible) result.reason = "no contact: nothing balances gravity";
    return result;
  }

  EquilibriumLp lp = equilibriumLp(com_world, supports, grasps, force_rhs, options.cone_edges);
  // One model per thread, reloaded per call: constructing a ClpSimplex (its message
  // tables, its factorisation) cost a third of these small solves. loadProblem
  // replaces the whole problem and allSlackBasis starts from the slack basis, as a
  // fresh model does, so no solve depends on the one before.
  thread_local ClpSimplex model;
  if (!solve(lp, model, result.reason)) return result;
  readForces(lp, model.primalColumnSolution(), com_world, supports, grasps, force_rhs, result);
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
