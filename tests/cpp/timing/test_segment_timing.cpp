// The timing stage's C++ side: the joint path's splines (through the waypoints,
// C2 inside a piece, a stop at a corner), the quintic's extrema between knots
// against dense sampling, and timeSegment on a transit and on a closed-chain
// transfer of the L-shape, with a slow stand-in for TOPP-RA (the Python pipeline
// passes toppra): knots, rest at the ends and at the corner, the limits on the
// quintic sampled densely here, the closed chain at every knot by forward
// kinematics; a follower crossing its wrist singularity and a path held at a
// joint limit; bad input and solver failures.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/stage1/closed_chain_path.hpp>
#include <ikswitch/timing/segment_timing.hpp>

#include <Eigen/SVD>

#include <cmath>
#include <iostream>
#include <random>

#include "../lshape_fixture.hpp"
#include "../robot_models.hpp"

using ikswitch::JointPath;
using ikswitch::Pose;
using ikswitch::SegmentTimingRequest;
using ikswitch::TimedSegment;
using ikswitch::ToppProblem;

namespace {

// Waypoints along straight joint-space lines through `corners`, `step` apart.
Eigen::MatrixXd polyline(const std::vector<Eigen::VectorXd>& corners, double step) {
  std::vector<Eigen::VectorXd> pts{corners.front()};
  for (size_t k = 1; k < corners.size(); ++k) {
    const Eigen::VectorXd d = corners[k] - corners[k - 1];
    const int n = std::max(1, static_cast<int>(std::ceil(d.norm() / step)));
    for (int i = 1; i <= n; ++i) pts.push_back(corners[k - 1] + d * (static_cast<double>(i) / n));
  }
  Eigen::MatrixXd W(pts.size(), corners.front().size());
  for (size_t r = 0; r < pts.size(); ++r) W.row(r) = pts[r].transpose();
  return W;
}

// A slow profile in place of TOPP-RA's optimum: on every piece (between the grid
// points whose bound marks a stop) a half sine of 20 % of the speed the velocity
// bound allows. timeSegment must still make it C2, check it and slow it where needed.
Eigen::VectorXd slowProfile(const ToppProblem& P) {
  const int N = static_cast<int>(P.grid.size()) - 1;
  Eigen::VectorXd sd = Eigen::VectorXd::Zero(N + 1);
  int a = 0;
  for (int b = 1; b <= N; ++b) {
    if (P.x_upper[b] > 1e-9) continue;
    for (int i = a + 1; i < b; ++i) {
      const double f = std::sin(M_PI * (P.grid[i] - P.grid[a]) / (P.grid[b] - P.grid[a]));
      sd[i] = 0.2 * std::sqrt(std::min(P.x_upper[i], 1e6)) * f;
    }
    a = b;
  }
  return sd;
}

// The quintic through two knots, at tau seconds from the first (position, velocity, acceleration).
Eigen::Vector3d quintic(double h, double p0, double v0, double a0, double p1, double v1, double a1, double tau) {
  const double dp = p1 - p0;
  const double c3 = (20 * dp - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h * h) / (2 * std::pow(h, 3));
  const double c4 = (-30 * dp + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h * h) / (2 * std::pow(h, 4));
  const double c5 = (12 * dp - 6 * (v1 + v0) * h - (a0 - a1) * h * h) / (2 * std::pow(h, 5));
  const double t = tau;
  return {p0 + v0 * t + a0 * t * t / 2 + c3 * std::pow(t, 3) + c4 * std::pow(t, 4) + c5 * std::pow(t, 5),
          v0 + a0 * t + 3 * c3 * t * t + 4 * c4 * std::pow(t, 3) + 5 * c5 * std::pow(t, 4),
          a0 + 6 * c3 * t + 12 * c4 * t * t + 20 * c5 * std::pow(t, 3)};
}

// Largest |velocity| / limit and |acceleration| / limit of arm i's quintic, 50 samples per interval.
std::pair<double, double> sampledRatios(const TimedSegment& t, int i, const Eigen::VectorXd& vmax,
                                        const Eigen::VectorXd& amax) {
  double rv = 0, ra = 0;
  for (int k = 0; k + 1 < t.times.size(); ++k) {
    const double h = t.times[k + 1] - t.times[k];
    for (int s = 0; s <= 50; ++s)
      for (int j = 0; j < t.q[i].cols(); ++j) {
        const Eigen::Vector3d x = quintic(h, t.q[i](k, j), t.qd[i](k, j), t.qdd[i](k, j), t.q[i](k + 1, j),
                                          t.qd[i](k + 1, j), t.qdd[i](k + 1, j), h * s / 50);
        rv = std::max(rv, std::abs(x[1]) / vmax[j]);
        ra = std::max(ra, std::abs(x[2]) / amax[j]);
      }
  }
  return {rv, ra};
}

void expectKnots(const TimedSegment& t, double period) {
  ASSERT_GE(t.times.size(), 2);
  EXPECT_EQ(t.times[0], 0.0);
  for (int k = 1; k < t.times.size(); ++k) {
    EXPECT_GT(t.times[k], t.times[k - 1]);
    EXPECT_LE(t.times[k] - t.times[k - 1], period + 1e-12);
  }
}

// A closed-chain transfer of both arms of a two-arm cell, at half their velocity
// limits, 3 rad/s^2 and the object's default speed limits.
void closedChainLimits(const ikswitch::ClosedChainSystem& sys, SegmentTimingRequest& req) {
  req.moving = {0, 1};
  req.closed_chain = true;
  req.velocity_limits.resize(12);
  req.velocity_limits << 0.5 * sys.arm(0).velocityLimits(), 0.5 * sys.arm(1).velocityLimits();
  req.acceleration_limits = Eigen::VectorXd::Constant(12, 3.0);
  req.object_speed_limit = 0.25;
  req.object_angular_speed_limit = 0.5;
}

}  // namespace

TEST(JointPath, SplinesThroughTheWaypointsWithAStopAtTheCorner) {
  // A straight line, a 90 degree corner, then a quarter circle: 3 joints.
  std::vector<Eigen::VectorXd> pts;
  for (int i = 0; i <= 20; ++i) pts.push_back(Eigen::Vector3d(0.02 * i, 0, 0));
  for (int i = 1; i <= 20; ++i) {
    const double a = M_PI / 2 * i / 20;
    pts.push_back(Eigen::Vector3d(0.4 + 0.3 * std::sin(a), 0.3 * (1 - std::cos(a)), 0.01 * i));
  }
  Eigen::MatrixXd W(pts.size(), 3);
  for (size_t r = 0; r < pts.size(); ++r) W.row(r) = pts[r].transpose();
  W.row(5) = W.row(4);  // a repeated waypoint is merged
  const JointPath path(W);
  double length = 0;
  std::vector<double> c{0.0};
  for (int r = 1; r < W.rows(); ++r) {
    length += (W.row(r) - W.row(r - 1)).norm();
    c.push_back(length);
  }
  EXPECT_NEAR(path.length(), length, 1e-12);
  ASSERT_EQ(path.numPieces(), 2);
  EXPECT_NEAR(path.stops()[1], c[20], 1e-12);  // the corner
  // Through every waypoint (within the allowed deviation), exactly through its ends.
  Eigen::Vector3d q;
  for (int r = 0; r < W.rows(); ++r) {
    path.evaluate(c[r], r < 20 ? 0 : 1, q.data(), nullptr, nullptr);
    EXPECT_LE((q - W.row(r).transpose()).cwiseAbs().maxCoeff(), 5e-4 + 1e-12) << r;
  }
  path.evaluate(path.length(), 1, q.data(), nullptr, nullptr);
  EXPECT_LT((q - W.row(W.rows() - 1).transpose()).norm(), 1e-12);
  // C2 across the breakpoints inside each piece.
  for (int p = 0; p < 2; ++p)
    for (int k = path.firstInterval(p) + 1; k <= path.lastInterval(p); ++k) {
      Eigen::Vector3d a, da, dda, b, db, ddb;
      path.evaluate(path.origin(k) - 1e-9, p, a.data(), da.data(), dda.data());
      path.evaluate(path.origin(k) + 1e-9, p, b.data(), db.data(), ddb.data());
      EXPECT_LT((a - b).norm(), 1e-8);
      EXPECT_LT((da - db).norm(), 1e-6);
      EXPECT_LT((dda - ddb).norm(), 1e-4);
    }
  // Unit speed in the chord-length parameter, near enough on these dense waypoints.
  Eigen::Vector3d dq;
  path.evaluate(0.5 * c[20], 0, nullptr, dq.data(), nullptr);
  EXPECT_NEAR(dq.norm(), 1.0, 1e-6);
  // No motion: no piece, the start everywhere.
  const JointPath still(Eigen::MatrixXd::Constant(3, 2, 0.7));
  EXPECT_EQ(still.length(), 0.0);
  EXPECT_EQ(still.numPieces(), 0);
  Eigen::Vector2d s, ds;
  still.evaluate(0.3, 0, s.data(), ds.data(), nullptr);
  EXPECT_EQ(s, Eigen::Vector2d(0.7, 0.7));
  EXPECT_EQ(ds, Eigen::Vector2d::Zero());
  Eigen::MatrixXd bad = W;
  bad(3, 1) = std::nan("");
  EXPECT_THROW(JointPath{bad}, ikswitch::InvalidInput);
}

// Two corners closer than a corner window: a lift from a placement (up, the
// reversal at its top, then a short step into the path that leaves, at an angle,
// and long steps on), as stage 2 joins its descent to the tree's path. Both corners
// are stops and the short step between them a line; a spline through the second
// corner dipped below it (ur5_trio seed 11: the object 2 mm back towards the
// support it had left).
TEST(JointPath, StopsAtTwoCornersCloserThanAWindow) {
  // Up 49 mm, back down 6 mm at an angle, then long steps along a gentle arc.
  std::vector<Eigen::Vector2d> pts{{0, 0}, {0, 0.049}, {0.006, 0.043}};
  for (int i = 0; i < 8; ++i) pts.push_back(pts.back() + 0.12 * Eigen::Vector2d(std::cos(0.05 * i), std::sin(0.05 * i)));
  Eigen::MatrixXd W(pts.size(), 2);
  for (size_t r = 0; r < pts.size(); ++r) W.row(r) = pts[r].transpose();
  const ikswitch::JointPathOptions o;
  ASSERT_LT((pts[2] - pts[1]).norm(), o.corner_window);
  const JointPath path(W, o);
  const double cb = pts[1].norm(), cc = cb + (pts[2] - pts[1]).norm();
  ASSERT_EQ(path.numPieces(), 3);
  EXPECT_NEAR(path.stops()[1], cb, 1e-12);
  EXPECT_NEAR(path.stops()[2], cc, 1e-12);
  // The short step between them is a line (without the second
  // stop, the spline from the first on through the second dipped 13 mm below it).
  Eigen::Vector2d q;
  const Eigen::Vector2d u = (pts[2] - pts[1]).normalized();
  for (int i = 0; i <= 100; ++i) {
    path.evaluate(cb + (cc - cb) * i / 100.0, 1, q.data(), nullptr, nullptr);
    const Eigen::Vector2d d = q - pts[1];
    EXPECT_LT(std::abs(d.x() * u.y() - d.y() * u.x()), 1e-12) << i;
  }
  // A turn that sharp over a step shorter than min_spacing is no second corner: no
  // piece shorter than that (one of 1e-9 rad left TOPP-RA a grid of equal points).
  Eigen::MatrixXd tiny = W;
  tiny.row(2) = W.row(1) + 1e-9 * (W.row(2) - W.row(1)).normalized();
  const JointPath one(tiny, o);
  EXPECT_EQ(one.numPieces(), 2);
  for (int p = 0; p < one.numPieces(); ++p) EXPECT_GE(one.stops()[p + 1] - one.stops()[p], o.min_spacing) << p;
}

// Waypoints that rise to a joint's upper limit, stay there and leave it: without
// limits the spline overshoots the limit between them; with the limits (and no
// margin) it gets stops where it would leave them and stays inside, sampled
// densely here; with the default margin its interior waypoints sit 1e-4 inside.
TEST(JointPath, StaysInsideItsJointLimits) {
  const int m = 61;
  Eigen::MatrixXd W(m, 3);
  for (int k = 0; k < m; ++k) {
    const double u = static_cast<double>(k) / (m - 1);
    W.row(k) << 1.0 - 0.01 * std::max(0.0, std::max(0.35 - u, u - 0.65)) / 0.35, 0.6 * u, -0.4 * u;
  }
  const Eigen::VectorXd lower = Eigen::Vector3d::Constant(-2.0), upper = Eigen::Vector3d(1.0, 2.0, 2.0);
  auto highest = [](const JointPath& p) {
    double top = -1e9;
    std::vector<double> q(3);
    for (int piece = 0; piece < p.numPieces(); ++piece)
      for (int i = 0; i <= 2000; ++i) {
        const double s = p.stops()[piece] + (p.stops()[piece + 1] - p.stops()[piece]) * i / 2000;
        p.evaluate(s, piece, q.data(), nullptr, nullptr);
        top = std::max(top, q[0]);
      }
    return top;
  };
  const JointPath free(W);
  EXPECT_GT(highest(free), 1.0 + 1e-5);
  ikswitch::JointPathOptions exact;
  exact.limit_margin = 0.0;
  const JointPath bounded(W, exact, lower, upper);
  EXPECT_LE(highest(bounded), 1.0);
  EXPECT_GT(bounded.numPieces(), free.numPieces());
  const JointPath margin(W, {}, lower, upper);
  EXPECT_LE(highest(margin), 1.0);
  EXPECT_THROW(JointPath(W, {}, lower, Eigen::Vector2d(1.0, 2.0)), ikswitch::InvalidInput);
  EXPECT_THROW(JointPath(W, {}, upper, lower), ikswitch::InvalidInput);
}

TEST(SegmentTiming, QuinticExtremaMatchDenseSampling) {
  std::mt19937 rng(4);
  std::uniform_real_distribution<double> dt(0.005, 0.02);
  std::normal_distribution<double> g(0.0, 1.0);
  const int m = 30, n = 3;
  Eigen::VectorXd t(m);
  Eigen::MatrixXd p(m, n), v(m, n), a(m, n);
  t[0] = 0;
  for (int k = 0; k < m; ++k) {
    if (k) t[k] = t[k - 1] + dt(rng);
    for (int j = 0; j < n; ++j) {
      p(k, j) = 0.01 * g(rng);
      v(k, j) = 0.5 * g(rng);
      a(k, j) = 5.0 * g(rng) * (k % 3 == 0 ? 20.0 : 1.0);
    }
  }
  Eigen::MatrixXd vb, ab;
  ikswitch::quinticIntervalExtrema(t, p, v, a, vb, ab);
  ASSERT_EQ(vb.rows(), m - 1);
  for (int k = 0; k + 1 < m; ++k)
    for (int j = 0; j < n; ++j) {
      const double h = t[k + 1] - t[k];
      double vs = 0, as = 0;
      for (int s = 0; s <= 5000; ++s) {
        const Eigen::Vector3d x =
            quintic(h, p(k, j), v(k, j), a(k, j), p(k + 1, j), v(k + 1, j), a(k + 1, j), h * s / 5000);
        vs = std::max(vs, std::abs(x[1]));
        as = std::max(as, std::abs(x[2]));
      }
      EXPECT_NEAR(ab(k, j), as, 1e-6 * as + 1e-12) << k << " " << j;
      EXPECT_GE(vb(k, j), vs * (1 - 1e-9));
      EXPECT_LE(vb(k, j), vs + 0.5 * 0.25 * h * ab(k, j) + 1e-12);
    }
  EXPECT_THROW(ikswitch::quinticIntervalExtrema(t.head(1), p.topRows(1), v.topRows(1), a.topRows(1), vb, ab),
               ikswitch::InvalidInput);
}

TEST(SegmentTiming, ATransitStaysWithinItsLimitsAndStopsAtItsCorner) {
  const test::LShape L;
  const auto& sys = *L.system;
  const Eigen::VectorXd q0 = L.start.q[1];
  Eigen::VectorXd corner = q0, end = q0;
  corner[0] += 0.4;
  corner[2] -= 0.2;
  end = corner;
  end[1] += 0.3;
  end[4] -= 0.3;
  SegmentTimingRequest req;
  const Eigen::MatrixXd W1 = polyline({q0, corner, end}, 0.02);
  req.waypoints = {L.start.q[0].transpose().replicate(W1.rows(), 1), W1};
  req.moving = {1};
  req.velocity_limits = 0.5 * sys.arm(1).velocityLimits();
  req.acceleration_limits = Eigen::VectorXd::Constant(6, 3.0);
  int calls = 0;
  const TimedSegment t = ikswitch::timeSegment(sys, req, [&](const ToppProblem& P) {
    ++calls;
    EXPECT_EQ(P.dof, 6);
    EXPECT_EQ(P.a.rows(), P.grid.size());
    EXPECT_EQ(P.a.cols(), 24);
    EXPECT_EQ(P.grid[0], 0.0);
    EXPECT_LE(P.x_upper[0], 1e-12);
    EXPECT_LE(P.x_upper[P.grid.size() - 1], 1e-12);
    return slowProfile(P);
  });
  EXPECT_GE(calls, 1);
  const ikswitch::SegmentTimingOptions o;
  expectKnots(t, o.knot_period);
  EXPECT_EQ(t.pieces, 2);
  EXPECT_TRUE(t.object_poses.empty());
  const int k = static_cast<int>(t.times.size()) - 1;
  // The resting arm does not move; the moving one starts and ends at its waypoints, at rest.
  for (int r = 0; r <= k; ++r) EXPECT_TRUE(t.q[0].row(r) == L.start.q[0].transpose());
  EXPECT_EQ(t.qd[0].cwiseAbs().maxCoeff(), 0.0);
  EXPECT_TRUE(t.q[1].row(0) == q0.transpose());
  EXPECT_LT((t.q[1].row(k).transpose() - end).norm(), 1e-12);
  for (int r : {0, k}) {
    EXPECT_EQ(t.qd[1].row(r).cwiseAbs().maxCoeff(), 0.0);
    EXPECT_LT(t.qdd[1].row(r).cwiseAbs().maxCoeff(), 1e-12);
  }
  // It stops at the corner: a knot there at rest.
  double nearest = 1e9;
  int at = -1;
  for (int r = 0; r <= k; ++r) {
    const double d = (t.q[1].row(r).transpose() - corner).norm();
    if (d < nearest) {
      nearest = d;
      at = r;
    }
  }
  EXPECT_LT(nearest, 1e-9);
  EXPECT_LT(t.qd[1].row(at).norm(), 1e-9);
  // Within the limits on the quintic through the knots, as the header says.
  const auto [rv, ra] = sampledRatios(t, 1, req.velocity_limits, req.acceleration_limits);
  EXPECT_LE(rv, 1.0 + 1e-9);
  EXPECT_LE(ra, 1.0 + 1e-9);
  EXPECT_LE(rv, t.velocity_ratio + 1e-9);
  EXPECT_NEAR(ra, t.acceleration_ratio, 1e-3);
}

TEST(SegmentTiming, ATransferHoldsTheClosedChainAtEveryKnot) {
  const test::LShape L;
  const auto& sys = *L.system;
  auto tracker = std::make_shared<ikswitch::ClosedChainTracker>(L.system);
  ikswitch::TrackerWorkspace ws(sys);
  Pose target = L.start.object;
  target.translation() += Eigen::Vector3d(-0.05, 0.0, 0.1);
  target.linear() = Eigen::AngleAxisd(0.1, Eigen::Vector3d::UnitZ()).toRotationMatrix() * target.linear();
  const auto r = tracker->track(ws, L.start, target, false);
  ASSERT_EQ(r.status, ikswitch::TrackStatus::Reached);
  SegmentTimingRequest req;
  req.waypoints.assign(2, Eigen::MatrixXd(r.waypoints.size() + 1, 6));
  for (int i = 0; i < 2; ++i) {
    req.waypoints[i].row(0) = L.start.q[i].transpose();
    for (size_t k = 0; k < r.waypoints.size(); ++k) req.waypoints[i].row(k + 1) = r.waypoints[k].q[i].transpose();
  }
  closedChainLimits(sys, req);
  req.start_pose = L.start.object;
  const TimedSegment t = ikswitch::timeSegment(sys, req, slowProfile);
  expectKnots(t, ikswitch::SegmentTimingOptions().knot_period);
  const int k = static_cast<int>(t.times.size()) - 1;
  ASSERT_EQ(static_cast<int>(t.object_poses.size()), k + 1);
  EXPECT_TRUE(t.object_poses.front().matrix() == L.start.object.matrix());
  // Every knot: the object where the leader holds it, the follower holding it there
  // (after the first piece, where the start's tracking offset fades out).
  const Pose Ginv = sys.grasp(0).inverse();
  double worst = 0;
  for (int n = 0; n <= k; ++n) {
    const Pose obj = sys.arm(0).fk(t.q[0].row(n).transpose()) * Ginv;
    if (n > 0) EXPECT_LT((obj.matrix() - t.object_poses[n].matrix()).cwiseAbs().maxCoeff(), 1e-4);
    const Pose want = obj * sys.grasp(1), got = sys.arm(1).fk(t.q[1].row(n).transpose());
    worst = std::max(worst, (want.translation() - got.translation()).norm());
  }
  EXPECT_LT(worst, 1e-4);
  EXPECT_LT(t.grasp_residual, 1e-10);
  EXPECT_LT((t.q[0].row(k) - req.waypoints[0].row(req.waypoints[0].rows() - 1)).norm(), 1e-12);
  for (int i = 0; i < 2; ++i) {
    const auto [rv, ra] =
        sampledRatios(t, i, req.velocity_limits.segment(6 * i, 6), req.acceleration_limits.segment(6 * i, 6));
    EXPECT_LE(rv, 1.0 + 1e-9);
    EXPECT_LE(ra, 1.0 + 1e-9);
  }
  EXPECT_LE(t.object_speed, 0.25 + 1e-12);
  EXPECT_LE(t.object_angular_speed, 0.5 + 1e-12);
  EXPECT_GT(t.object_speed, 0.0);
}

// Two UR5s carry a bar (the ur5_bar cell); the follower's joints move on a straight
// line through its wrist singularity (q5 = 0; the leader's joints from its closed
// form IK of the object pose the follower holds), as the planner's paths of that
// cell do. The follower's exact inverse there amplified the small error of the
// leader spline's derivative into a time law of 1e8 s; now the timing holds the
// grasp at every knot (forward kinematics here), stays inside the limits on the
// quintic sampled densely here, its velocities agree with the knots' positions
// (finite differences here) and it takes seconds.
TEST(SegmentTiming, AFollowerCrossesItsWristSingularity) {
  if (!robots::available()) GTEST_SKIP() << "the PyPI robot descriptions were not found";
  auto ur5 = [](double y) {
    return robots::load(robots::erd("ur_description/urdf/ur5_robot.urdf"), "base_link", "tool0",
                        test::translation(0, y, 0));
  };
  // object -> tool0: the cell's grasps (TCP from above, 0.2 m either side of the
  // centre) and its TCP 40 mm out along tool0 z, turned by 90 degrees about it
  Pose tcp = test::translation(0, 0, 0.04);
  tcp.linear() = Eigen::AngleAxisd(M_PI / 2, Eigen::Vector3d::UnitZ()).toRotationMatrix();
  auto grasp = [&](double x) {
    Pose G = test::translation(x, 0, 0);
    G.linear() = Eigen::AngleAxisd(M_PI, Eigen::Vector3d::UnitY()).toRotationMatrix();
    return G * tcp.inverse();
  };
  const std::vector<Pose> grasps{grasp(-0.2), grasp(0.2)};
  const ikswitch::ClosedChainSystem sys({ur5(-0.42), ur5(0.42)},
                                        ikswitch::RigidBody::fromUrdfFile(test::urdf("lshape.urdf")), grasps, {});
  const Eigen::VectorXd qa = (Eigen::VectorXd(6) << -0.979, -1.223, 1.221, 0.222, -0.235, 1.979).finished();
  const Eigen::VectorXd qb = (Eigen::VectorXd(6) << -0.797, -1.367, 1.265, 0.324, 0.075, 2.068).finished();
  Eigen::VectorXd lead = (Eigen::VectorXd(6) << -2.586, -2.337, -1.160, -2.733, -1.836, 2.207).finished();
  // The object's path passes the singularity 1e-5 rad away (turned about the
  // direction the wrist loses there, near the crossing): the exact chain would spin
  // the wrist by about pi there, and the follower's waypoints, on the straight line,
  // are 1e-5 rad off the chain there (as a tracker's are).
  const double uc = -qa[4] / (qb[4] - qa[4]);
  const Eigen::JacobiSVD<Eigen::MatrixXd> svd(sys.arm(1).jacobian(qa + (qb - qa) * uc), Eigen::ComputeFullU);
  const Eigen::Vector3d lost = svd.matrixU().col(5).tail<3>().normalized();
  const int m = 41;
  SegmentTimingRequest req;
  req.waypoints.assign(2, Eigen::MatrixXd(m, 6));
  for (int k = 0; k < m; ++k) {
    const double u = static_cast<double>(k) / (m - 1);
    const Eigen::VectorXd qf = qa + (qb - qa) * u;
    Pose hand = sys.arm(1).fk(qf);
    hand.linear() = Eigen::AngleAxisd(1e-5 * std::exp(-std::pow((u - uc) / 0.05, 2)), lost) * hand.linear();
    const Pose object = hand * grasps[1].inverse();
    const auto sols = sys.arm(0).ik(object * grasps[0]);
    ASSERT_FALSE(sols.empty());
    Eigen::VectorXd best = sols.front();
    for (const auto& q : sols)
      if ((q - lead).norm() < (best - lead).norm()) best = q;
    ASSERT_LT((best - lead).norm(), 0.1) << "the leader's IK jumps at waypoint " << k;
    lead = best;
    req.waypoints[0].row(k) = lead.transpose();
    req.waypoints[1].row(k) = qf.transpose();
  }
  closedChainLimits(sys, req);
  const TimedSegment t = ikswitch::timeSegment(sys, req, slowProfile);
  expectKnots(t, ikswitch::SegmentTimingOptions().knot_period);
  const int k = static_cast<int>(t.times.size()) - 1;
  std::cout << "crossing the wrist singularity: " << t.times[k] << " s, " << t.pieces << " pieces, grasp residual "
            << t.grasp_residual << "\n";
  EXPECT_LT(t.times[k], 30.0);
  // the follower's wrist does pass q5 = 0 (not around it)
  EXPECT_LT(t.q[1].col(4).minCoeff(), -0.2);
  EXPECT_GT(t.q[1].col(4).maxCoeff(), 0.07);
  double dp = 0, dr = 0, mismatch = 0;
  for (int n = 0; n <= k; ++n) {
    const Pose want = sys.arm(0).fk(t.q[0].row(n).transpose()) * grasps[0].inverse() * grasps[1];
    const Pose got = sys.arm(1).fk(t.q[1].row(n).transpose());
    dp = std::max(dp, (want.translation() - got.translation()).norm());
    dr = std::max(dr, Eigen::AngleAxisd(want.linear().transpose() * got.linear()).angle());
    if (n == k) continue;
    const double h = t.times[n + 1] - t.times[n];
    for (int i = 0; i < 2; ++i) {
      // the knots' positions against their velocities and accelerations: Hermite's
      // rule q1 - q0 = h (v0 + v1) / 2 + h^2 (a0 - a1) / 12 + O(h^5)
      const Eigen::RowVectorXd rule = h * (t.qd[i].row(n) + t.qd[i].row(n + 1)) / 2 +
                                      h * h * (t.qdd[i].row(n) - t.qdd[i].row(n + 1)) / 12;
      mismatch = std::max(mismatch, (t.q[i].row(n + 1) - t.q[i].row(n) - rule).cwiseAbs().maxCoeff() / h);
    }
  }
  // a grasp's tolerances (the validator's): 1e-4 m, 1e-3 rad
  EXPECT_LT(dp, 1e-4);
  EXPECT_LT(dr, 1e-3);
  EXPECT_LT(dr, 2e-5);  // about the waypoints' own error there (1e-5 rad)
  std::cout << "grasp " << dp << " m, " << dr << " rad; positions vs velocities " << mismatch << " rad/s\n";
  EXPECT_LT(mismatch, 1e-4);
  for (int i = 0; i < 2; ++i) {
    const auto [rv, ra] =
        sampledRatios(t, i, req.velocity_limits.segment(6 * i, 6), req.acceleration_limits.segment(6 * i, 6));
    EXPECT_LE(rv, 1.0 + 1e-9);
    EXPECT_LE(ra, 1.0 + 1e-9);
  }
}

// A transit whose joint 0 rises to its upper limit, is held there (as a redundant
// arm's tracking holds a joint at its limit) and leaves it, while the other joints
// keep moving: a kink too shallow for a corner. The spline through those waypoints
// overshot the limit by some 1e-4 rad; the quintic through the knots, sampled
// densely here, now stays inside every joint's limits.
TEST(SegmentTiming, APathHeldAtAJointLimitStaysInsideIt) {
  const test::LShape L;
  const auto& sys = *L.system;
  const ikswitch::Arm& arm = sys.arm(1);
  const double hi = arm.upper()[0];
  ASSERT_TRUE(std::isfinite(hi));
  const int m = 61;
  Eigen::MatrixXd W(m, 6);
  for (int k = 0; k < m; ++k) {
    const double u = static_cast<double>(k) / (m - 1);
    Eigen::VectorXd q = L.start.q[1];
    q[1] += 0.3 * u;
    q[2] -= 0.4 * u;
    q[4] += 0.3 * u;
    q[0] = hi - 0.01 * std::max(0.0, std::max(0.35 - u, u - 0.65)) / 0.35;
    W.row(k) = q.transpose();
  }
  ASSERT_TRUE((W.rowwise() - arm.lower().transpose()).minCoeff() >= 0.0);
  SegmentTimingRequest req;
  req.waypoints = {L.start.q[0].transpose().replicate(m, 1), W};
  req.moving = {1};
  req.velocity_limits = 0.5 * arm.velocityLimits();
  req.acceleration_limits = Eigen::VectorXd::Constant(6, 3.0);
  const TimedSegment t = ikswitch::timeSegment(sys, req, slowProfile);
  double over = -1e9, top = -1e9;
  for (int k = 0; k + 1 < t.times.size(); ++k) {
    const double h = t.times[k + 1] - t.times[k];
    for (int s = 0; s <= 50; ++s)
      for (int j = 0; j < 6; ++j) {
        const double q = quintic(h, t.q[1](k, j), t.qd[1](k, j), t.qdd[1](k, j), t.q[1](k + 1, j), t.qd[1](k + 1, j),
                                 t.qdd[1](k + 1, j), h * s / 50)[0];
        over = std::max({over, q - arm.upper()[j], arm.lower()[j] - q});
        if (j == 0) top = std::max(top, q);
      }
  }
  std::cout << "held at a limit: " << t.pieces << " pieces, " << t.times[t.times.size() - 1]
            << " s, closest to a limit " << -over << " rad\n";
  EXPECT_LE(over, 0.0);
  EXPECT_GT(top, hi - 2e-4);  // it does go up to the limit
  const auto [rv, ra] = sampledRatios(t, 1, req.velocity_limits, req.acceleration_limits);
  EXPECT_LE(rv, 1.0 + 1e-9);
  EXPECT_LE(ra, 1.0 + 1e-9);
}

TEST(SegmentTiming, BadInputAndFailuresSayWhat) {
  const test::LShape L;
  const auto& sys = *L.system;
  SegmentTimingRequest req;
  const Eigen::VectorXd q0 = L.start.q[1];
  Eigen::VectorXd q1 = q0;
  q1[0] += 0.3;
  const Eigen::MatrixXd W1 = polyline({q0, q1}, 0.02);
  req.waypoints = {L.start.q[0].transpose().replicate(W1.rows(), 1), W1};
  req.moving = {1};
  req.velocity_limits = sys.arm(1).velocityLimits();
  req.acceleration_limits = Eigen::VectorXd::Constant(6, 3.0);
  auto expectMessage = [&](const SegmentTimingRequest& r, const ikswitch::ToppSolver& s, const std::string& part) {
    try {
      ikswitch::timeSegment(sys, r, s);
      ADD_FAILURE() << "no exception, expected one saying " << part;
    } catch (const std::exception& e) {
      EXPECT_NE(std::string(e.what()).find(part), std::string::npos) << e.what();
    }
  };
  EXPECT_NO_THROW(ikswitch::timeSegment(sys, req, slowProfile));
  auto r = req;
  r.waypoints.pop_back();
  expectMessage(r, slowProfile, "waypoints of every arm");
  r = req;
  r.closed_chain = true;
  expectMessage(r, slowProfile, "moves every arm");
  r = req;
  r.velocity_limits[2] = 0.0;
  expectMessage(r, slowProfile, "velocity limits");
  r = req;
  r.moving = {1, 1};
  expectMessage(r, slowProfile, "distinct");
  expectMessage(req, {}, "no TOPP-RA solver");
  EXPECT_THROW(ikswitch::timeSegment(sys, req, [](const ToppProblem& P) {
                 return Eigen::VectorXd::Constant(P.grid.size(), std::nan(""));
               }),
               ikswitch::TimingFailure);
  EXPECT_THROW(ikswitch::timeSegment(sys, req, [](const ToppProblem&) { return Eigen::VectorXd::Zero(2); }),
               ikswitch::TimingFailure);
  // A profile that stops inside a piece.
  expectMessage(req, [](const ToppProblem& P) { return Eigen::VectorXd::Zero(P.grid.size()); }, "stopped inside");
  // No motion: one knot interval at rest.
  r = req;
  r.waypoints[1] = q0.transpose().replicate(W1.rows(), 1);
  const TimedSegment still = ikswitch::timeSegment(sys, r, slowProfile);
  ASSERT_EQ(still.times.size(), 2);
  EXPECT_TRUE(still.q[1].row(1) == q0.transpose());
  EXPECT_EQ(still.qd[1].cwiseAbs().maxCoeff(), 0.0);
}
