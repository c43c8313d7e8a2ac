#include "ikswitch/stage2/switch_planner.hpp"

#include <ompl/base/SpaceInformation.h>
#include <ompl/base/spaces/RealVectorStateSpace.h>
#include <ompl/geometric/PathGeometric.h>
#include <ompl/geometric/PathSimplifier.h>
#include <ompl/geometric/planners/rrt/RRTConnect.h>

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "ikswitch/core/error.hpp"
#include "core/seeded_ompl.hpp"

namespace ikswitch {

namespace ob = ompl::base;
namespace og = ompl::geometric;

namespace {

// m: the part of a descent above the clearance that is still checked against the
// support (so that the object arrives there slowly, not at the clearance's edge).
constexpr double kPlacementApproach = 0.001;

// Exit distance of the ray p + t d (t > 0) from an origin-centred box of full sizes s.
double exitDistance(const Eigen::Vector3d& p, const Eigen::Vector3d& d, const Eigen::Vector3d& s) {
  double t = std::numeric_limits<double>::infinity();
  for (int k = 0; k < 3; ++k)
    if (std::abs(d[k]) > 1e-12) t = std::min(t, ((d[k] > 0 ? 0.5 : -0.5) * s[k] - p[k]) / d[k]);
  return t;
}


// m: a finger's pad is its surface within this of its innermost point along the
// closing direction (TCP y); a flat box face is exactly at it, a slightly curved
// mesh pad (the Panda's spans 0.11 mm) within it.
constexpr double kPadDepth = 5e-4;

// Does the convex hull of 2-D points hold the origin? Yes when no half-plane through
// the origin holds them all: every angular gap between them, seen from the origin,
// is below pi (a point at the origin holds it).
bool holdsOrigin(const std::vector<Eigen::Vector2d>& pts) {
  std::vector<double> a;
  for (const auto& p : pts) {
    if (p.norm() < 1e-12) return true;
    a.push_back(std::atan2(p.y(), p.x()));
  }
  if (a.size() < 3) return false;
  std::sort(a.begin(), a.end());
  double gap = 2 * M_PI - (a.back() - a.front());
  for (size_t k = 1; k < a.size(); ++k) gap = std::max(gap, a[k] - a[k - 1]);
  return gap < M_PI - 1e-9;
}

// Half the length along TCP x of an arm's finger pads, the half length of each pad's
// line contact in the statics (the smallest over the pads). A finger is a shape on
// the arm's last frame lying on one side of the TCP along TCP y that the closing line
// (the TCP's y axis) runs through; its pad the part within kPadDepth of its innermost
// point along that line, and the pad's half length the least of its extents on both
// sides of the TCP along TCP x. 0 (point contacts) for a hand without such shapes.
// Written here (not taken from the validator): the validator must share no code with
// the planner, and finds the pads in PyBullet's shapes on its own.
double padHalfLength(const Arm& arm) {
  const Pose to_tcp = arm.tipOffset().inverse();
  double best = std::numeric_limits<double>::infinity();
  for (const auto& ls : arm.linkShapes()) {
    // a sphere touches at one point: no pad
    if (ls.frame != arm.dof() || ls.placed.shape.type == Shape::Type::Sphere) continue;
    std::vector<Eigen::Vector3d> v;
    appendShapePoints(ls.placed, v);
    for (auto& p : v) p = to_tcp * p;
    if (v.empty()) continue;
    bool pos = true, neg = true;
    std::vector<Eigen::Vector2d> xz;
    for (const auto& p : v) {
      pos = pos && p.y() > 0;
      neg = neg && p.y() < 0;
      xz.emplace_back(p.x(), p.z());
    }
    if (!(pos || neg) || !holdsOrigin(xz)) continue;
    double inner = pos ? std::numeric_limits<double>::infinity() : -std::numeric_limits<double>::infinity();
    for (const auto& p : v) inner = pos ? std::min(inner, p.y()) : std::max(inner, p.y());
    double lo = std::numeric_limits<double>::infinity(), hi = -lo;
    for (const auto& p : v)
      if (std::abs(p.y() - inner) <= kPadDepth) {
        lo = std::min(lo, p.x());
        hi = std::max(hi, p.x());
      }
    best = std::min(best, std::max(0.0, std::min(hi, -lo)));
  }
  return std::isfinite(best) ? best : 0.0;
}

// Exit distance of the ray p + t d (t > 0) from a convex hull holding p (infinity
// when it does not leave it, which a bounded hull rules out).
double hullExitDistance(const ConvexHull& h, const Eigen::Vector3d& p, const Eigen::Vector3d& d) {
  double t = std::numeric_limits<double>::infinity();
  for (const auto& f : h.faces) {
    const double nd = f.normal.dot(d);
    if (nd > 1e-12) t = std::min(t, f.normal.dot(h.vertices[f.vertices[0]] - p) / nd);
  }
  return t;
}

// Whether p lies in the convex hull (within tol).
bool insideHull(const ConvexHull& h, const Eigen::Vector3d& p, double tol) {
  for (const auto& f : h.faces)
    if (f.normal.dot(p - h.vertices[f.vertices[0]]) > tol) return false;
  return true;
}

// The object rests on its support (the bodies `resting`): it may touch those, and
// keeps the clearance to the rest of the environment.
CollisionQuery releasedQuery(int n_arms, int released, const std::vector<int>& resting) {
  CollisionQuery q;
  q.holding.assign(n_arms, true);
  q.holding[released] = false;
  q.resting_on = resting;
  return q;
}

// Distinct features first, least rotation first: the lateral copies of one
// feature mostly share its fate (the rotation decides whether the chain can
// reach it), so every feature's unperturbed placement is tried before any copy.
std::vector<Placement> orderedByRotation(std::vector<Placement> c) {
  std::vector<int> copy(c.size(), 0);
  for (size_t k = 1; k < c.size(); ++k)
    for (size_t j = 0; j < k; ++j)
      if (c[j].support == c[k].support && c[j].type == c[k].type && c[j].feature == c[k].feature) ++copy[k];
  std::vector<size_t> idx(c.size());
  for (size_t k = 0; k < idx.size(); ++k) idx[k] = k;
  std::stable_sort(idx.begin(), idx.end(), [&](size_t a, size_t b) {
    return copy[a] != copy[b] ? copy[a] < copy[b] : c[a].rotation < c[b].rotation;
  });
  std::vector<Placement> out;
  out.reserve(c.size());
  for (size_t k : idx) out.push_back(std::move(c[k]));
  return out;
}

PlanSegment segment(PlanSegment::Kind kind, int arm, std::vector<CompositeConfig> configs) {
  PlanSegment s;
  s.kind = kind;
  s.arm = arm;
  s.configs = std::move(configs);
  return s;
}

}  // namespace

SwitchPlanner::SwitchPlanner(std::shared_ptr<const ClosedChainSystem> system,
                             std::shared_ptr<const ClosedChainTracker> tracker, SwitchOptions options)
    : system_(std::move(system)), tracker_(std::move(tracker)), options_(options) {
  const auto& o = options_;
  if (o.placement_tries < 1 || o.candidates_per_try < 1) throw InvalidInput("IK-switch options: tries must be >= 1");
  if (!(o.retreat_distance >= 0) || !(o.transit_timeout > 0) || !(o.transit_resolution > 0) ||
      !(o.max_grip_force > 0) || !(o.finger_friction >= 0))
    throw InvalidInput("IK-switch options: distances, timeouts, forces and friction must be positive");
  if (!(o.statics_safety_factor >= 1) || !std::isfinite(o.statics_safety_factor))
    throw InvalidInput("IK-switch options: statics_safety_factor must be a finite number >= 1");
  if (!(o.pad_half_length < 0 || std::isfinite(o.pad_half_length)))
    throw InvalidInput("IK-switch options: pad_half_length must be finite (negative: each arm's own)");
  hull_ = computeConvexHull(system_->object());
  for (int i = 0; i < system_->numArms(); ++i) {
    // The finger pads close on the object surface along TCP y: the box holding the
    // TCP, else the object's convex hull (a mesh or a cylinder: exact for a convex
    // object, the hull's surface for another).
    const Pose& G = system_->grasp(i);
    double w = -1;
    for (const auto& s : system_->object().shapes) {
      if (s.shape.type != Shape::Type::Box) continue;
      const Pose Li = s.local.inverse();
      const Eigen::Vector3d p = Li * G.translation(), d = Li.linear() * G.linear().col(1);
      if (((p.cwiseAbs() - 0.5 * s.shape.size).array() > 1e-9).any()) continue;
      w = 0.5 * (exitDistance(p, d, s.shape.size) + exitDistance(p, -d, s.shape.size));
      break;
    }
    if (w < 0 && insideHull(hull_, G.translation(), 1e-9)) {
      const Eigen::Vector3d y = G.linear().col(1);
      w = 0.5 * (hullExitDistance(hull_, G.translation(), y) + hullExitDistance(hull_, G.translation(), -y));
    }
    if (!(w >= 0 && std::isfinite(w)))
      throw InvalidInput("grasp of arm '" + system_->armNames()[i] +
                         "': its TCP is not inside the object (the fingers close on the object along TCP y)");
    half_widths_.push_back(w);
    pad_half_lengths_.push_back(o.pad_half_length >= 0 ? o.pad_half_length : padHalfLength(system_->arm(i)));
  }
}

EquilibriumResult SwitchPlanner::equilibrium(const Pose& object_pose, const std::vector<SupportContact>& contacts,
                                             int released) const {
  // The reserve (SwitchOptions::statics_safety_factor): frictions and grip bounds divided by it.
  const double k = options_.statics_safety_factor;
  std::vector<GraspContactModel> grasps;
  for (int i = 0; i < system_->numArms(); ++i) {
    if (i == released) continue;
    GraspContactModel g;
    g.tcp = system_->tcpTarget(i, object_pose);
    g.half_width = half_widths_[i];
    g.pad_half_length = pad_half_lengths_[i];
    g.friction = options_.finger_friction / k;
    g.max_grip_force = options_.max_grip_force / k;
    grasps.push_back(g);
  }
  std::vector<SupportContact> reserved = contacts;
  for (SupportContact& c : reserved) c.friction /= k;
  return checkStaticEquilibrium(system_->object().mass, object_pose * system_->object().com, reserved, grasps,
                                options_.equilibrium);
}

std::optional<std::vector<CompositeConfig>> SwitchPlanner::descend(TrackerWorkspace& ws, const CompositeConfig& from,
                                                                   const Placement& place) const {
  CollisionQuery touching;
  touching.resting_on = system_->supportBodies(place.support);
  // A cheap test first: the arms at the placement in the IK solutions nearest to where
  // they start (the branches the tracking stays in) must keep the clearance to all but
  // the support. Most placements that fail, fail there (a gripper too near the support).
  {
    CompositeConfig at = from;
    at.object = place.pose;
    for (int i = 0; i < system_->numArms(); ++i) {
      auto q = system_->arm(i).ikNearest(system_->tcpTarget(i, place.pose), from.q[i]);
      if (!q) return std::nullopt;
      at.q[i] = std::move(*q);
    }
    if (!system_->isValid(ws.collision, at, touching)) return std::nullopt;
  }
  // Down to the clearance (and kPlacementApproach) above the support with every check,
  // then the rest of the way with contact allowed between the object and the bodies of
  // that support only (the clearance kept to everything else).
  Pose above = place.pose;
  const Eigen::Vector3d n = place.contacts.empty() ? Eigen::Vector3d::UnitZ() : place.contacts.front().normal;
  above.translation() += (system_->world().clearance() + kPlacementApproach) * n;
  const TrackResult r1 = tracker_->track(ws, from, above, false);
  if (r1.status != TrackStatus::Reached) return std::nullopt;
  const TrackResult r2 = tracker_->track(ws, r1.waypoints.back(), place.pose, false, touching);
  if (r2.status != TrackStatus::Reached) return std::nullopt;
  std::vector<CompositeConfig> out{from};
  out.insert(out.end(), r1.waypoints.begin(), r1.waypoints.end());
  out.insert(out.end(), r2.waypoints.begin(), r2.waypoints.end());
  return out;
}

std::optional<std::vector<CompositeConfig>> SwitchPlanner::retreat(TrackerWorkspace& ws, const CompositeConfig& c,
                                                                   int arm, const std::vector<int>& resting) const {
  const Arm& a = system_->arm(arm);
  const Pose T0 = a.fk(c.q[arm]);
  const CollisionQuery query = releasedQuery(system_->numArms(), arm, resting);
  const int n = std::max(1, static_cast<int>(std::ceil(options_.retreat_distance / 0.005)));
  std::vector<CompositeConfig> out{c};
  DiffIkOptions dik = tracker_->options().diff_ik;
  for (int k = 1; k <= n; ++k) {
    Pose target = T0;
    target.translation() -= T0.linear().col(2) * (options_.retreat_distance * k / n);  // back along the approach axis
    CompositeConfig next = out.back();
    const auto r = a.diffIk(target, next.q[arm], dik);
    if (r.status != DiffIkResult::Status::Converged) return std::nullopt;
    next.q[arm] = r.q;
    const CompositeConfig& prev = out.back();
    if (system_->world().motionInCollision(ws.collision, prev.q, &prev.object, next.q, &next.object, query))
      return std::nullopt;
    out.push_back(next);
  }
  return out;
}

std::optional<std::vector<CompositeConfig>> SwitchPlanner::transit(TrackerWorkspace& ws, const CompositeConfig& c,
                                                                   int arm, const Eigen::VectorXd& goal,
                                                                   const std::vector<int>& resting, std::uint64_t seed,
                                                                   const std::function<bool()>& stop) const {
  auto away = retreat(ws, c, arm, resting);
  if (!away) return std::nullopt;
  CompositeConfig cg = c;
  cg.q[arm] = goal;
  auto back = retreat(ws, cg, arm, resting);
  if (!back) return std::nullopt;
  // Only the released arm moves: the pairs among the other arms, the object and the
  // environment keep what the full check of the retreat configurations found.
  CollisionQuery query = releasedQuery(system_->numArms(), arm, resting);
  query.moving.assign(system_->numArms(), false);
  query.moving[arm] = true;
  query.object_moving = false;
  CollisionWorkspace cws(system_->world());
  const auto free = freeMotion(cws, query, away->back(), arm, back->back().q[arm], seed, stop);
  if (!free) return std::nullopt;
  std::vector<CompositeConfig> out = *away;
  for (size_t k = 1; k < free->size(); ++k) {
    CompositeConfig x = away->back();
    x.q[arm] = (*free)[k];
    out.push_back(x);
  }
  out.back().q[arm] = back->back().q[arm];
  for (auto it = back->rbegin() + 1; it != back->rend(); ++it) out.push_back(*it);
  // The final waypoints' straight lines keep the clearance everywhere (OMPL's motion
  // validator checks states `transit_resolution` apart, and simplification adds
  // lines it did not visit), in pieces on which no joint moves more than the
  // resolution (the motion check's bisection stays short).
  CompositeConfig from = c, to = c;
  for (size_t k = 1; k < out.size(); ++k) {
    const Eigen::VectorXd d = out[k].q[arm] - out[k - 1].q[arm];
    const int pieces = std::max(1, static_cast<int>(std::ceil(d.cwiseAbs().maxCoeff() / options_.transit_resolution)));
    for (int s = 1; s <= pieces; ++s) {
      from.q[arm] = out[k - 1].q[arm] + d * (static_cast<double>(s - 1) / pieces);
      to.q[arm] = out[k - 1].q[arm] + d * (static_cast<double>(s) / pieces);
      if (system_->world().motionInCollision(cws, from.q, &from.object, to.q, &to.object, query)) return std::nullopt;
    }
  }
  return out;
}

std::optional<std::vector<Eigen::VectorXd>> SwitchPlanner::freeMotion(CollisionWorkspace& cws,
                                                                      const CollisionQuery& query,
                                                                      const CompositeConfig& c, int arm,
                                                                      const Eigen::VectorXd& goal, std::uint64_t seed,
                                                                      const std::function<bool()>& stop) const {
  const Arm& a = system_->arm(arm);
  const int n = a.dof();
  auto space = std::make_shared<ob::RealVectorStateSpace>(n);
  ob::RealVectorBounds bounds(n);
  for (int i = 0; i < n; ++i) {
    bounds.low[i] = std::isfinite(a.lower()[i]) ? a.lower()[i] : -M_PI;
    bounds.high[i] = std::isfinite(a.upper()[i]) ? a.upper()[i] : M_PI;
  }
  space->setBounds(bounds);
  const auto s32 = ompl32(seed);
  space->setStateSamplerAllocator([s32](const ob::StateSpace* s) { return std::make_shared<SeededRealVectorSampler>(s, s32); });
  auto si = std::make_shared<ob::SpaceInformation>(space);
  CompositeConfig probe = c;
  si->setStateValidityChecker([&](const ob::State* s) {
    const auto* v = s->as<ob::RealVectorStateSpace::StateType>();
    for (int i = 0; i < n; ++i) probe.q[arm][i] = v->values[i];
    if (!a.withinLimits(probe.q[arm])) return false;
    return !system_->world().inCollision(cws, probe.q, &probe.object, query);
  });
  si->setStateValidityCheckingResolution(options_.transit_resolution / space->getMaximumExtent());
  si->setup();
  auto pdef = std::make_shared<ob::ProblemDefinition>(si);
  ob::ScopedState<> from(space), to(space);
  for (int i = 0; i < n; ++i) {
    from[i] = c.q[arm][i];
    to[i] = goal[i];
  }
  pdef->setStartAndGoalStates(from, to);
  auto rrt = std::make_shared<SeededRRTConnect>(si, s32 ^ 0x5bd1e995u);
  rrt->setProblemDefinition(pdef);
  rrt->setup();
  // The transit's own time budget, or sooner when the whole planner must stop.
  ob::PlannerTerminationCondition ptc = ob::timedPlannerTerminationCondition(options_.transit_timeout);
  if (stop) ptc = ob::plannerOrTerminationCondition(ptc, ob::PlannerTerminationCondition(stop));
  if (rrt->solve(ptc) != ob::PlannerStatus::EXACT_SOLUTION) return std::nullopt;
  if (stop && stop()) return std::nullopt;
  auto path = *pdef->getSolutionPath()->as<og::PathGeometric>();
  SeededSimplifier simplifier(si, s32 ^ 0x9e3779b9u);
  simplifier.shortcutPath(path);  // bounded: as many attempts as the path has states
  if (stop && stop()) return std::nullopt;
  simplifier.reduceVertices(path);
  double length = 0;
  for (size_t k = 1; k < path.getStateCount(); ++k) {
    const auto* p = path.getState(k - 1)->as<ob::RealVectorStateSpace::StateType>();
    const auto* q = path.getState(k)->as<ob::RealVectorStateSpace::StateType>();
    double d = 0;
    for (int i = 0; i < n; ++i) d = std::max(d, std::abs(q->values[i] - p->values[i]));
    length += d;
  }
  path.interpolate(std::max<unsigned>(2, static_cast<unsigned>(std::ceil(length / options_.transit_resolution)) + 1));
  std::vector<Eigen::VectorXd> out;
  for (size_t k = 0; k < path.getStateCount(); ++k) {
    const auto* v = path.getState(k)->as<ob::RealVectorStateSpace::StateType>();
    out.push_back(Eigen::Map<const Eigen::VectorXd>(v->values, n));
  }
  return out;
}

std::optional<Eigen::VectorXd> SwitchPlanner::branchSolution(int arm_index, const Pose& object,
                                                             const Eigen::VectorXd& from) const {
  const Arm& arm = system_->arm(arm_index);
  const Pose tcp = system_->tcpTarget(arm_index, object);
  if (arm.hasAnalyticIk()) return arm.ikNearest(tcp, from);
  // No analytic solver (redundant arms): the local solution reached from `from`
  // (numeric multi-start IK would cost far more than the screening saves).
  DiffIkOptions dik = tracker_->options().diff_ik;
  dik.max_iterations = 100;
  const auto r = arm.diffIk(tcp, from, dik);
  if (r.status != DiffIkResult::Status::Converged) return std::nullopt;
  return r.q;
}

PlacementScreen SwitchPlanner::screenPlacement(TrackerWorkspace& ws, const SwitchRequest& req,
                                               const Placement& place) const {
  // Cheapest first: the arms' IK solutions at the placement (closed form, or a few
  // differential IK steps), then the collision checks of the arms there, then the
  // static-equilibrium LPs (some 1.3M instructions each with Clp: most of the
  // screening's time). Many placements of a request put a gripper within the
  // clearance of the support (the grasps fix where the fingers are on the object, so
  // every placement on that face does), and those now fail before their LP. Which
  // placements pass, and their margins, do not depend on the order; only the reason
  // given for one that fails both reach and equilibrium does.
  PlacementScreen out;
  auto unreachable = [&out]() {
    out.status = SwitchStatus::Unreachable;
    out.reach_margin = 0;
    return out;
  };
  // Each arm's joints at the placement, in the branch it has before and (for the
  // switching arms) after the switch: away from the limits by the tracker's margin.
  out.reach_margin = 1.0;
  const double limit_margin = tracker_->options().limit_margin;
  CompositeConfig at = req.before;
  at.object = place.pose;
  for (const CompositeConfig* side : {&req.before, &req.after}) {
    for (int i = 0; i < system_->numArms(); ++i) {
      if (side == &req.after && std::find(req.arms.begin(), req.arms.end(), i) == req.arms.end()) continue;
      const Arm& arm = system_->arm(i);
      const auto q = branchSolution(i, place.pose, side->q[i]);
      if (q) at.q[i] = *q;
      constexpr double inf = std::numeric_limits<double>::infinity();
      double m = -inf;
      if (q) {
        m = inf;
        for (int k = 0; k < arm.dof(); ++k) {
          const double lo = arm.lower()[k], hi = arm.upper()[k];
          if (!std::isfinite(lo) || !std::isfinite(hi)) continue;  // a continuous joint
          const double slack = std::min((*q)[k] - lo, hi - (*q)[k]);
          if (slack < limit_margin) m = -inf;
          m = std::min(m, 2.0 * slack / (hi - lo));
        }
      }
      if (!(m > 0)) return unreachable();
      out.reach_margin = std::min(out.reach_margin, m);
    }
    (side == &req.before ? out.before_at : out.after_at) = at;
  }
  out.reach_margin = std::min(1.0, out.reach_margin);
  CollisionQuery touching;
  touching.object_environment = false;  // the object rests on the support
  for (const CompositeConfig* c : {&out.before_at, &out.after_at})
    if (!system_->isValid(ws.collision, *c, touching)) return unreachable();
  out.equilibrium_margin = 1.0;
  for (int j : req.arms) {
    out.equilibrium.push_back(equilibrium(place.pose, place.contacts, j));
    const EquilibriumResult& e = out.equilibrium.back();
    if (!e.feasible) {
      out.status = SwitchStatus::NoEquilibrium;
      out.equilibrium_margin = 0;
      return out;
    }
    for (double s : e.grip_forces)  // against the bound the check used (statics_safety_factor)
      out.equilibrium_margin =
          std::min(out.equilibrium_margin, 1.0 - s * options_.statics_safety_factor / options_.max_grip_force);
  }
  out.equilibrium_margin = std::max(0.0, out.equilibrium_margin);
  return out;
}

// Does the memory know that a placement fails for this request: a descent from
// `before` or `after` to a placement like it, or a transit of a switching arm
// between the branches there (the screening's configurations at the placement,
// the arms switched in request order)?
bool SwitchPlanner::knownFailure(const SwitchMemory& memory, const SwitchRequest& req, const Placement& place,
                                 const PlacementScreen& screen) const {
  if (memory.knownDescentFailure(place.pose, req.before) || memory.knownDescentFailure(place.pose, req.after))
    return true;
  CompositeConfig c = screen.before_at;
  for (int j : req.arms) {
    if (memory.knownTransitFailure(place.pose, c, j, screen.after_at.q[j])) return true;
    c.q[j] = screen.after_at.q[j];
  }
  return false;
}

std::optional<std::vector<PlanSegment>> SwitchPlanner::plan(TrackerWorkspace& ws, const SwitchRequest& req,
                                                            std::mt19937_64& rng, const std::function<bool()>& stop,
                                                            SwitchStats& stats, std::string& why,
                                                            SwitchMemory* memory) const {
  const Pose T = req.before.object;
  std::normal_distribution<double> g(0.0, 1.0);
  struct Ranked {
    Placement place;
    PlacementScreen screen;
  };
  for (int attempt = 0; attempt < options_.placement_tries; ++attempt) {
    Pose Tt = T;
    if (attempt > 0) {  // the paper's small random perturbation of the request pose
      Eigen::Vector3d dp(g(rng), g(rng), g(rng)), w(g(rng), g(rng), g(rng));
      Tt.translation() += options_.pose_perturbation / std::sqrt(3.0) * dp;
      Tt.linear() = expSO3(options_.rotation_perturbation / std::sqrt(3.0) * w) * Tt.linear();
    }
    // The try's placements screened before anything is tracked, then tried best first.
    auto candidates = orderedByRotation(placementCandidates(hull_, Tt, system_->supports(), rng, options_.placement));
    std::vector<Ranked> ranked;
    for (size_t k = 0; k < candidates.size() && static_cast<int>(k) < options_.candidates_per_try; ++k) {
      ++stats.placements_tried;
      PlacementScreen screen = screenPlacement(ws, req, candidates[k]);
      if (screen.status == SwitchStatus::NoEquilibrium) {
        ++stats.equilibrium_failures;
      } else if (screen.status == SwitchStatus::Unreachable) {
        ++stats.reach_failures;
      } else if (memory && knownFailure(*memory, req, candidates[k], screen)) {
        ++stats.known_failures;
      } else {
        ranked.push_back({std::move(candidates[k]), std::move(screen)});
      }
    }
    // The larger the smaller margin (equilibrium or reach), the sooner; ties keep
    // the order of placementCandidates (distinct features, least rotation, first).
    std::stable_sort(ranked.begin(), ranked.end(),
                     [](const Ranked& a, const Ranked& b) { return a.screen.score() > b.screen.score(); });
    for (const Ranked& r : ranked) {
      if (stop && stop()) {
        why = "stopped";
        return std::nullopt;
      }
      std::vector<PlanSegment> segments;
      const SwitchStatus status =
          attemptPlacement(ws, req, r.place, r.screen.equilibrium, rng, stop, segments, stats, memory);
      if (status == SwitchStatus::Planned) return segments;
      if (status == SwitchStatus::Stopped) {
        why = "stopped";
        return std::nullopt;
      }
    }
  }
  std::ostringstream s;
  s << "no IK switch found: " << stats.placements_tried << " placements tried (" << stats.equilibrium_failures
    << " not in equilibrium, " << stats.reach_failures << " out of reach, " << stats.known_failures
    << " known to fail, " << stats.path_failures << " without a closed-chain path, " << stats.transit_failures
    << " without a transit)";
  why = s.str();
  return std::nullopt;
}

SwitchStatus SwitchPlanner::planAtPlacement(TrackerWorkspace& ws, const SwitchRequest& req, const Placement& place,
                                            std::mt19937_64& rng, const std::function<bool()>& stop,
                                            std::vector<PlanSegment>& segments, SwitchStats& stats) const {
  ++stats.placements_tried;
  std::vector<EquilibriumResult> eq;
  for (int j : req.arms) {
    eq.push_back(equilibrium(place.pose, place.contacts, j));
    if (!eq.back().feasible) {
      ++stats.equilibrium_failures;
      return SwitchStatus::NoEquilibrium;
    }
  }
  return attemptPlacement(ws, req, place, eq, rng, stop, segments, stats, nullptr);
}

SwitchStatus SwitchPlanner::attemptPlacement(TrackerWorkspace& ws, const SwitchRequest& req, const Placement& place,
                                             const std::vector<EquilibriumResult>& eq, std::mt19937_64& rng,
                                             const std::function<bool()>& stop, std::vector<PlanSegment>& segments,
                                             SwitchStats& stats, SwitchMemory* memory) const {
  auto go = descend(ws, req.before, place);
  if (!go && memory) memory->recordPlacement(place.pose, PlacementFailure::Descent, req.before);
  auto back = go ? descend(ws, req.after, place) : std::nullopt;
  if (go && !back && memory) memory->recordPlacement(place.pose, PlacementFailure::Descent, req.after);
  if (!back) {
    ++stats.path_failures;
    return SwitchStatus::NoPath;
  }
  // The arms that do not switch hold the object in one branch all along: snap
  // the end of the way back onto the way down (they differ by tracking noise).
  CompositeConfig c = go->back();
  for (int i = 0; i < system_->numArms(); ++i)
    if (std::find(req.arms.begin(), req.arms.end(), i) == req.arms.end()) back->back().q[i] = c.q[i];
  std::vector<PlanSegment> segs{segment(PlanSegment::Kind::Transfer, -1, *go)};
  const std::vector<int>& resting = system_->supportBodies(place.support);
  for (size_t m = 0; m < req.arms.size(); ++m) {
    const int j = req.arms[m];
    auto tr = transit(ws, c, j, back->back().q[j], resting, rng(), stop);
    if (stop && stop()) return SwitchStatus::Stopped;
    if (!tr) {
      if (memory) memory->recordPlacement(place.pose, PlacementFailure::Transit, c, j, back->back().q[j]);
      ++stats.transit_failures;
      return SwitchStatus::NoTransit;
    }
    segs.push_back(segment(PlanSegment::Kind::Release, j, {c}));
    segs.back().contacts = place.contacts;
    segs.back().equilibrium = eq[m];
    segs.push_back(segment(PlanSegment::Kind::Transit, j, std::move(*tr)));
    c.q[j] = back->back().q[j];
    segs.push_back(segment(PlanSegment::Kind::Grasp, j, {c}));
  }
  // The way back up: the way from `after` down, reversed.
  segs.push_back(segment(PlanSegment::Kind::Transfer, -1, {back->rbegin(), back->rend()}));
  segments = std::move(segs);
  return SwitchStatus::Planned;
}

std::vector<PlanSegment> reversedSwitch(const std::vector<PlanSegment>& segs) {
  std::vector<PlanSegment> out(segs.rbegin(), segs.rend());
  for (auto& s : out) {
    std::reverse(s.configs.begin(), s.configs.end());
    if (s.kind == PlanSegment::Kind::Grasp) {
      s.kind = PlanSegment::Kind::Release;
      for (const auto& r : segs)
        if (r.kind == PlanSegment::Kind::Release && r.arm == s.arm) {
          s.contacts = r.contacts;
          s.equilibrium = r.equilibrium;
        }
    } else if (s.kind == PlanSegment::Kind::Release) {
      s.kind = PlanSegment::Kind::Grasp;
      s.contacts.clear();
      s.equilibrium = {};
    }
  }
  return out;
}

const char* segmentKindName(PlanSegment::Kind k) {
  switch (k) {
    case PlanSegment::Kind::Transfer: return "transfer";
    case PlanSegment::Kind::Release: return "release";
    case PlanSegment::Kind::Transit: return "transit";
    case PlanSegment::Kind::Grasp: return "grasp";
  }
  return "?";
}

}  // namespace ikswitch
