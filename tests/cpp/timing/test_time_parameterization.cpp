// Time-optimal time parameterisation (TOPP-RA for joint velocity and
// acceleration boxes): the bang-bang / trapezoid optimum of a straight line,
// the governing joint of a multi-joint line, limit compliance (finite
// differences of the waypoint times and samples of the trajectory) on curved
// dense paths, degenerate and bad input, and speed.
#include <gtest/gtest.h>

#include <ikswitch/core/error.hpp>
#include <ikswitch/timing/time_parameterization.hpp>

#include <chrono>
#include <cmath>
#include <cstdio>
#include <limits>
#include <random>

using ikswitch::parameterizeTime;
using ikswitch::TimedPath;
using ikswitch::TimedTrajectory;
using ikswitch::TimeParameterizationOptions;

namespace {
constexpr double kPi = 3.14159265358979323846;
const double kInf = std::numeric_limits<double>::infinity();

// Rest-to-rest minimum time over distance D under |v| <= vmax, |a| <= amax.
double bangBangTime(double D, double vmax, double amax) {
  return D < vmax * vmax / amax ? 2.0 * std::sqrt(D / amax) : D / vmax + vmax / amax;
}

Eigen::MatrixXd line(const Eigen::VectorXd& from, const Eigen::VectorXd& to, int m) {
  Eigen::MatrixXd W(m, from.size());
  for (int k = 0; k < m; ++k) W.row(k) = (from + (to - from) * (double(k) / (m - 1))).transpose();
  return W;
}

Eigen::VectorXd dualVs060(const Eigen::VectorXd& arm) {
  Eigen::VectorXd v(12);
  v << arm, arm;
  return v;
}
Eigen::VectorXd vs060Vmax() {
  Eigen::VectorXd v(6);
  v << 3.926991, 2.617994, 2.858326, 3.926991, 3.021689, 6.283185;
  return v;
}
Eigen::VectorXd vs060Amax() {
  Eigen::VectorXd a(6);
  a << 19.7336, 16.8447, 20.7089, 20.9665, 23.7229, 33.5103;
  return a;
}

// A smooth random closed-chain-like path: per joint a few random harmonics,
// m waypoints (joint steps of a few mrad for m = 400).
Eigen::MatrixXd smoothRandomPath(int m, int n, unsigned seed) {
  std::mt19937 rng(seed);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  Eigen::MatrixXd c(n, 3), phase(n, 3);
  Eigen::VectorXd base(n);
  for (int j = 0; j < n; ++j) {
    base[j] = U(rng);
    for (int h = 0; h < 3; ++h) {
      c(j, h) = 0.5 * U(rng) / (h + 1);
      phase(j, h) = kPi * U(rng);
    }
  }
  Eigen::MatrixXd W(m, n);
  for (int k = 0; k < m; ++k) {
    const double tau = double(k) / (m - 1);
    for (int j = 0; j < n; ++j) {
      double q = base[j];
      for (int h = 0; h < 3; ++h) q += c(j, h) * (std::sin(kPi * (h + 1) * tau + phase(j, h)) - std::sin(phase(j, h)));
      W(k, j) = q;
    }
  }
  return W;
}

struct FiniteDifferenceRatios {
  double velocity = 0, acceleration = 0;  // max over waypoints and joints of |.| / limit
};

// Velocities between consecutive waypoints, accelerations between consecutive
// velocities (at the interior waypoints), relative to the limits.
FiniteDifferenceRatios finiteDifferences(const Eigen::MatrixXd& W, const std::vector<double>& t,
                                         const Eigen::VectorXd& vmax, const Eigen::VectorXd& amax) {
  FiniteDifferenceRatios r;
  const int m = static_cast<int>(W.rows());
  std::vector<Eigen::VectorXd> v(m - 1);
  for (int k = 0; k + 1 < m; ++k) {
    const double dt = t[k + 1] - t[k];
    v[k] = (W.row(k + 1) - W.row(k)).transpose() / dt;
    r.velocity = std::max(r.velocity, v[k].cwiseAbs().cwiseQuotient(vmax).maxCoeff());
  }
  for (int k = 1; k + 1 < m; ++k) {
    const Eigen::VectorXd a = (v[k] - v[k - 1]) / (0.5 * (t[k + 1] - t[k - 1]));
    r.acceleration = std::max(r.acceleration, a.cwiseAbs().cwiseQuotient(amax).maxCoeff());
  }
  return r;
}

// Samples of the trajectory: max |qd| / vmax and |qdd| / amax, plus position
// agreement at the waypoint times.
struct SampleRatios {
  double velocity = 0, acceleration = 0, waypoint_error = 0;
};
SampleRatios sampleRatios(const Eigen::MatrixXd& W, const TimedPath& p, const Eigen::VectorXd& vmax,
                          const Eigen::VectorXd& amax, int per_segment = 7) {
  const TimedTrajectory traj(W, p);
  SampleRatios r;
  for (size_t k = 0; k < p.times.size(); ++k) {
    r.waypoint_error = std::max(r.waypoint_error, (traj.sample(p.times[k]).q - W.row(k).transpose()).norm());
    if (k + 1 == p.times.size()) break;
    for (int s = 0; s <= per_segment; ++s) {
      const double t = p.times[k] + (p.times[k + 1] - p.times[k]) * s / per_segment;
      const auto smp = traj.sample(t);
      r.velocity = std::max(r.velocity, smp.qd.cwiseAbs().cwiseQuotient(vmax).maxCoeff());
      r.acceleration = std::max(r.acceleration, smp.qdd.cwiseAbs().cwiseQuotient(amax).maxCoeff());
    }
  }
  return r;
}

Eigen::VectorXd vec(std::initializer_list<double> v) {
  Eigen::VectorXd x(static_cast<Eigen::Index>(v.size()));
  int i = 0;
  for (double d : v) x[i++] = d;
  return x;
}

template <typename F>
std::string errorOf(F f) {
  try {
    f();
  } catch (const ikswitch::InvalidInput& e) {
    return e.what();
  }
  return "";
}
}  // namespace

TEST(TimeParameterization, SingleJointIsBangBangOrTrapezoid) {
  const double vmax = 3.926991, amax = 19.7336;  // vmax^2 / amax = 0.78
  for (double D : {0.05, 0.5, 0.78, 1.2, 3.0}) {
    const Eigen::MatrixXd W = line(vec({0.3}), vec({0.3 + D}), 400);
    const TimedPath p = parameterizeTime(W, vec({vmax}), vec({amax}));
    ASSERT_TRUE(p.ok) << p.reason;
    const double T = bangBangTime(D, vmax, amax);
    EXPECT_NEAR(p.times.back(), T, 0.01 * T) << "D = " << D;
    EXPECT_GE(p.times.back(), T * (1 - 1e-9)) << "faster than the optimum, D = " << D;
    EXPECT_NEAR(TimedTrajectory(W, p).duration(), p.times.back(), 1e-12);
    // Backwards is the same.
    const TimedPath back = parameterizeTime(W.colwise().reverse(), vec({vmax}), vec({amax}));
    EXPECT_NEAR(back.times.back(), p.times.back(), 1e-9 * T);
  }
}

TEST(TimeParameterization, TwoWaypointsAndRefinedGrid) {
  const double vmax = 2.0, amax = 10.0;
  for (double D : {0.2, 2.0}) {
    const double T = bangBangTime(D, vmax, amax);
    // m = 2: a single segment is split internally (rest to rest needs interior points).
    const Eigen::MatrixXd W2 = line(vec({0.0}), vec({D}), 2);
    const TimedPath p2 = parameterizeTime(W2, vec({vmax}), vec({amax}));
    ASSERT_TRUE(p2.ok) << p2.reason;
    EXPECT_NEAR(p2.times.back(), T, 0.02 * T);
    // 20 waypoints with 20 extra grid points per segment: as good as a dense line.
    const Eigen::MatrixXd W = line(vec({0.0}), vec({D}), 20);
    TimeParameterizationOptions opt;
    opt.grid_points_per_segment = 20;
    const TimedPath p = parameterizeTime(W, vec({vmax}), vec({amax}), opt);
    ASSERT_TRUE(p.ok);
    EXPECT_NEAR(p.times.back(), T, 0.01 * T);
    const SampleRatios s = sampleRatios(W, p, vec({vmax}), vec({amax}), 40);
    EXPECT_LE(s.velocity, 1 + 1e-9);
    EXPECT_LE(s.acceleration, 1 + 1e-9);
    EXPECT_LT(s.waypoint_error, 1e-9);
  }
}

TEST(TimeParameterization, StraightLineSlowerJointGoverns) {
  // Joint 0 moves further with lower limits: it alone sets the time.
  {
    const Eigen::MatrixXd W = line(vec({0.0, 0.0}), vec({1.5, 0.3}), 400);
    const TimedPath p = parameterizeTime(W, vec({2.0, 3.0}), vec({10.0, 20.0}));
    ASSERT_TRUE(p.ok);
    const double T = bangBangTime(1.5, 2.0, 10.0);
    EXPECT_NEAR(p.times.back(), T, 0.01 * T);
  }
  // Velocity governed by joint 1, acceleration by joint 0: the line as a whole
  // (s in [0, 1] scaled by D) has vmax = min_j vmax_j / D_j, amax = min_j amax_j / D_j.
  {
    const Eigen::VectorXd D = vec({1.0, 0.8}), vmax = vec({2.0, 0.8}), amax = vec({5.0, 12.0});
    const Eigen::MatrixXd W = line(Eigen::VectorXd::Zero(2), D, 400);
    const TimedPath p = parameterizeTime(W, vmax, amax);
    ASSERT_TRUE(p.ok);
    const double V = vmax.cwiseQuotient(D).minCoeff(), A = amax.cwiseQuotient(D).minCoeff();
    const double T = bangBangTime(1.0, V, A);
    EXPECT_NEAR(p.times.back(), T, 0.01 * T);
    EXPECT_GT(T, std::max(bangBangTime(1.0, 2.0, 5.0), bangBangTime(0.8, 0.8, 12.0)) * 1.01);
    const FiniteDifferenceRatios fd = finiteDifferences(W, p.times, vmax, amax);
    EXPECT_LE(fd.velocity, 1 + 1e-9);
    EXPECT_LE(fd.acceleration, 1 + 1e-6);
  }
}

TEST(TimeParameterization, CircleFiniteDifferenceAcceleration) {
  // A unit circle in the first two VS060 joints, 200 waypoints (4.5 deg apart).
  const Eigen::VectorXd vmax = vs060Vmax().head(2), amax = vs060Amax().head(2);
  const int m = 200;
  Eigen::MatrixXd W(m, 2);
  for (int k = 0; k < m; ++k) {
    const double th = 2 * kPi * k / (m - 1);
    W.row(k) << std::cos(th), std::sin(th);
  }
  const TimedPath p = parameterizeTime(W, vmax, amax);
  ASSERT_TRUE(p.ok);
  const FiniteDifferenceRatios fd = finiteDifferences(W, p.times, vmax, amax);
  const SampleRatios s = sampleRatios(W, p, vmax, amax);
  std::printf("circle: T = %.4f s, finite differences: max |v|/vmax = %.6f, max |a|/amax = %.4f; "
              "samples: %.6f, %.6f\n",
              p.times.back(), fd.velocity, fd.acceleration, s.velocity, s.acceleration);
  EXPECT_LE(fd.velocity, 1 + 1e-9);
  EXPECT_LE(fd.acceleration, 1.05);
  EXPECT_LE(s.velocity, 1 + 1e-9);
  EXPECT_LE(s.acceleration, 1 + 1e-9);
  EXPECT_LT(s.waypoint_error, 1e-9);

  // Without the corner term the path is taken at the velocity limit and the
  // centripetal acceleration (sdot^2 / r, here up to ~22 rad/s^2) is unbounded
  // by the model: this is what corner_acceleration is for.
  TimeParameterizationOptions plain;
  plain.corner_acceleration = false;
  const TimedPath q = parameterizeTime(W, vmax, amax, plain);
  const FiniteDifferenceRatios fq = finiteDifferences(W, q.times, vmax, amax);
  std::printf("circle without the corner term: T = %.4f s, finite-difference max |a|/amax = %.4f\n", q.times.back(),
              fq.acceleration);
  EXPECT_LE(fq.velocity, 1 + 1e-9);
  EXPECT_GT(fq.acceleration, 1.05);
  EXPECT_LT(q.times.back(), p.times.back());
  // A large circle (r = 10) bends slowly: there the corner term costs little.
  const Eigen::MatrixXd W10 = 10.0 * W;
  const double t_corner = parameterizeTime(W10, vmax, amax).times.back();
  const double t_plain = parameterizeTime(W10, vmax, amax, plain).times.back();
  EXPECT_LT(t_corner, 1.1 * t_plain);
}

TEST(TimeParameterization, DualArmVs060RandomSmoothPaths) {
  const Eigen::VectorXd vmax = dualVs060(vs060Vmax()), amax = dualVs060(vs060Amax());
  for (unsigned seed = 1; seed <= 5; ++seed) {
    const Eigen::MatrixXd W = smoothRandomPath(400, 12, seed);
    const TimedPath p = parameterizeTime(W, vmax, amax);
    ASSERT_TRUE(p.ok) << p.reason;
    ASSERT_EQ(p.times.size(), 400u);
    EXPECT_EQ(p.times.front(), 0.0);
    for (size_t k = 1; k < p.times.size(); ++k) ASSERT_GT(p.times[k], p.times[k - 1]) << k;
    const FiniteDifferenceRatios fd = finiteDifferences(W, p.times, vmax, amax);
    const SampleRatios s = sampleRatios(W, p, vmax, amax);
    std::printf("seed %u: T = %.4f s, max joint step %.2e rad; finite differences: |v|/vmax <= %.6f, |a|/amax <= %.4f; "
                "samples: %.6f, %.6f\n",
                seed, p.times.back(), (W.bottomRows(399) - W.topRows(399)).cwiseAbs().maxCoeff(), fd.velocity,
                fd.acceleration, s.velocity, s.acceleration);
    EXPECT_LE(fd.velocity, 1 + 1e-9);
    EXPECT_LE(fd.acceleration, 1.05);
    EXPECT_LE(s.velocity, 1 + 1e-9);
    EXPECT_LE(s.acceleration, 1 + 1e-9);  // within segments exactly: q'(s) u
    EXPECT_LT(s.waypoint_error, 1e-9);
    // Some joint is at a limit somewhere (the law is not needlessly slow).
    EXPECT_GT(std::max(fd.velocity, fd.acceleration), 0.98);

    const TimedTrajectory traj(W, p);
    EXPECT_NEAR(traj.duration(), p.times.back(), 1e-12);
    for (double t : {0.0, traj.duration()}) {
      const auto smp = traj.sample(t);
      EXPECT_LT(smp.qd.norm(), 1e-12) << "not at rest at t = " << t;
    }
    EXPECT_LT((traj.sample(0.0).q - W.row(0).transpose()).norm(), 1e-12);
    EXPECT_LT((traj.sample(traj.duration()).q - W.row(399).transpose()).norm(), 1e-12);
    EXPECT_LT((traj.sample(-1.0).q - W.row(0).transpose()).norm(), 1e-12);  // clamped
    EXPECT_LT((traj.sample(1e9).q - W.row(399).transpose()).norm(), 1e-12);

    // A refined grid: the same limits, about the same time.
    TimeParameterizationOptions fine;
    fine.grid_points_per_segment = 4;
    const TimedPath pf = parameterizeTime(W, vmax, amax, fine);
    ASSERT_TRUE(pf.ok);
    const FiniteDifferenceRatios fdf = finiteDifferences(W, pf.times, vmax, amax);
    const SampleRatios sf = sampleRatios(W, pf, vmax, amax);
    EXPECT_LE(fdf.velocity, 1 + 1e-9);
    EXPECT_LE(fdf.acceleration, 1.05);
    EXPECT_LE(sf.velocity, 1 + 1e-9);
    EXPECT_LE(sf.acceleration, 1 + 1e-9);
    EXPECT_NEAR(pf.times.back(), p.times.back(), 0.01 * p.times.back());
  }
}

// A transit-like path: a coarse random zigzag in joint space (sharp corners,
// a handful of waypoints per corner), where the corner model's discretisation
// leaves the finite-difference accelerations of plain parameterizeTime above
// the limit; parameterizeTimeForWaypoints must bring them within it, keep the
// velocities within theirs, and cost little time on paths that were fine.
TEST(TimeParameterization, ForWaypointsKeepsFiniteDifferencesWithinLimits) {
  const Eigen::VectorXd vmax = vs060Vmax(), amax = vs060Amax();
  std::mt19937 rng(7);
  std::uniform_real_distribution<double> U(-1.0, 1.0);
  int plain_over = 0;
  for (int trial = 0; trial < 20; ++trial) {
    std::vector<Eigen::VectorXd> corners;
    for (int c = 0; c < 4; ++c) {
      Eigen::VectorXd q(6);
      for (int j = 0; j < 6; ++j) q[j] = U(rng);
      corners.push_back(q);
    }
    const int per = 6;  // waypoints per leg: a coarsely interpolated transit
    Eigen::MatrixXd W((corners.size() - 1) * per + 1, 6);
    int r = 0;
    for (size_t c = 0; c + 1 < corners.size(); ++c)
      for (int k = 0; k < per; ++k) W.row(r++) = (corners[c] + (corners[c + 1] - corners[c]) * (double(k) / per)).transpose();
    W.row(r) = corners.back().transpose();
    const TimedPath plain = parameterizeTime(W, vmax, amax);
    const TimedPath p = ikswitch::parameterizeTimeForWaypoints(W, vmax, amax);
    ASSERT_TRUE(plain.ok && p.ok) << p.reason;
    const FiniteDifferenceRatios f0 = finiteDifferences(W, plain.times, vmax, amax);
    const FiniteDifferenceRatios f = finiteDifferences(W, p.times, vmax, amax);
    plain_over += f0.acceleration > 1.0;
    EXPECT_LE(f.acceleration, 1.0 + 1e-9) << "trial " << trial;
    EXPECT_LE(f.velocity, 1.0 + 1e-9) << "trial " << trial;
    EXPECT_NEAR(ikswitch::finiteDifferenceAccelerationRatio(W, p.times, amax), f.acceleration, 1e-9);
    EXPECT_GE(p.times.back(), plain.times.back() * (1 - 1e-12));
  }
  EXPECT_GT(plain_over, 0) << "the zigzags should overshoot without the correction";
  // A dense smooth path that was already within limits keeps its time law.
  const Eigen::MatrixXd S = smoothRandomPath(400, 12, 3);
  const TimedPath a = parameterizeTime(S, dualVs060(vmax), dualVs060(amax));
  const TimedPath b = ikswitch::parameterizeTimeForWaypoints(S, dualVs060(vmax), dualVs060(amax));
  ASSERT_TRUE(a.ok && b.ok);
  EXPECT_LE(b.times.back(), 1.02 * a.times.back());
  EXPECT_LE(finiteDifferences(S, b.times, dualVs060(vmax), dualVs060(amax)).acceleration, 1.0 + 1e-9);
}

TEST(TimeParameterization, SharpCornerIsTakenAtRest) {
  // An L: 100 waypoints along joint 0, then 100 along joint 1. Exact TOPP stops
  // at the corner; so does the corner term (kappa ~ 1 / segment length). The
  // time is then two rest-to-rest legs.
  const Eigen::VectorXd vmax = vec({3.93, 2.62}), amax = vec({19.7, 16.8});
  Eigen::MatrixXd W(201, 2);
  for (int k = 0; k <= 100; ++k) W.row(k) << k / 100.0, 0.0;
  for (int k = 1; k <= 100; ++k) W.row(100 + k) << 1.0, k / 100.0;
  const TimedPath p = parameterizeTime(W, vmax, amax);
  ASSERT_TRUE(p.ok);
  EXPECT_LT(p.grid_sdot[100], 1e-3 * p.grid_sdot[50]);
  const double T = bangBangTime(1.0, 3.93, 19.7) + bangBangTime(1.0, 2.62, 16.8);
  EXPECT_NEAR(p.times.back(), T, 0.01 * T);
  EXPECT_LE(finiteDifferences(W, p.times, vmax, amax).acceleration, 1.05);
  TimeParameterizationOptions plain;
  plain.corner_acceleration = false;
  const TimedPath q = parameterizeTime(W, vmax, amax, plain);  // turns at full speed
  EXPECT_GT(finiteDifferences(W, q.times, vmax, amax).acceleration, 10.0);
}

TEST(TimeParameterization, ScalingAndTimesOnlyReconstruction) {
  const Eigen::VectorXd vmax = dualVs060(vs060Vmax()), amax = dualVs060(vs060Amax());
  const Eigen::MatrixXd W = smoothRandomPath(300, 12, 11);
  const TimedPath p = parameterizeTime(W, vmax, amax);
  // velocity_scale c with acceleration_scale c^2 is the same law slowed by c.
  TimeParameterizationOptions opt;
  opt.velocity_scale = 0.5;
  opt.acceleration_scale = 0.25;
  const TimedPath slow = parameterizeTime(W, vmax, amax, opt);
  for (size_t k = 0; k < p.times.size(); ++k) EXPECT_NEAR(slow.times[k], 2.0 * p.times[k], 1e-9 * (1 + p.times[k]));
  const FiniteDifferenceRatios fd = finiteDifferences(W, slow.times, vmax * 0.5, amax * 0.25);
  EXPECT_LE(fd.velocity, 1 + 1e-9);
  EXPECT_LE(fd.acceleration, 1.05);

  // A TimedPath with the times alone: the trajectory rebuilds the same speeds.
  TimedPath bare;
  bare.ok = true;
  bare.times = p.times;
  const TimedTrajectory full(W, p), rebuilt(W, bare);
  EXPECT_NEAR(rebuilt.duration(), full.duration(), 1e-12);
  double worst = 0;
  for (int i = 0; i <= 1000; ++i) {
    const double t = full.duration() * i / 1000.0;
    const auto a = full.sample(t), b = rebuilt.sample(t);
    worst = std::max({worst, (a.q - b.q).norm(), (a.qd - b.qd).norm() / vmax.norm()});
  }
  EXPECT_LT(worst, 1e-6);
}

TEST(TimeParameterization, DegenerateInput) {
  const Eigen::VectorXd vmax = vec({1.0, 2.0}), amax = vec({5.0, 5.0});
  // One waypoint.
  {
    const TimedPath p = parameterizeTime(Eigen::MatrixXd::Constant(1, 2, 0.4), vmax, amax);
    ASSERT_TRUE(p.ok);
    ASSERT_EQ(p.times, std::vector<double>{0.0});
    const TimedTrajectory traj(Eigen::MatrixXd::Constant(1, 2, 0.4), p);
    EXPECT_EQ(traj.duration(), 0.0);
    EXPECT_NEAR(traj.sample(0.3).q[1], 0.4, 0);
    EXPECT_EQ(traj.sample(0.3).qd.norm(), 0.0);
  }
  // All waypoints equal.
  {
    const TimedPath p = parameterizeTime(Eigen::MatrixXd::Constant(5, 2, 0.1), vmax, amax);
    ASSERT_TRUE(p.ok);
    for (double t : p.times) EXPECT_EQ(t, 0.0);
  }
  // Duplicates get the same time, and do not change the law.
  {
    const Eigen::MatrixXd L = line(vec({0.0, 0.0}), vec({1.0, -0.5}), 50);
    Eigen::MatrixXd D(53, 2);
    D << L.topRows(10), L.row(9), L.row(9), L.middleRows(10, 40), L.row(49);
    const TimedPath pl = parameterizeTime(L, vmax, amax), pd = parameterizeTime(D, vmax, amax);
    ASSERT_TRUE(pd.ok);
    EXPECT_EQ(pd.times[9], pd.times[10]);
    EXPECT_EQ(pd.times[10], pd.times[11]);
    EXPECT_EQ(pd.times[51], pd.times[52]);
    EXPECT_NEAR(pd.times.back(), pl.times.back(), 1e-12);
    const TimedTrajectory traj(D, pd);
    EXPECT_LT((traj.sample(pd.times[10]).q - D.row(10).transpose()).norm(), 1e-12);
  }
  // A joint that does not move, and infinite limits (skipped).
  {
    const Eigen::MatrixXd W = line(vec({0.0, 0.7, -1.0}), vec({1.0, 0.7, 1.0}), 200);
    const double T = bangBangTime(2.0, 2.0, 5.0);
    const TimedPath p = parameterizeTime(W, vec({1.0, 1e-3, 2.0}), vec({kInf, 1e-3, 5.0}));
    ASSERT_TRUE(p.ok);
    EXPECT_NEAR(p.times.back(), T, 0.01 * T);
    // No velocity limit on the governing joints: the triangle profile.
    const TimedPath q = parameterizeTime(W, vec({kInf, 1.0, kInf}), vec({20.0, 1.0, 5.0}));
    ASSERT_TRUE(q.ok);
    EXPECT_NEAR(q.times.back(), 2 * std::sqrt(2.0 / 5.0), 0.01 * 2 * std::sqrt(2.0 / 5.0));
    // No limits at all on the moving joints: instantaneous.
    const TimedPath r = parameterizeTime(W, vec({kInf, 1.0, kInf}), vec({kInf, 1.0, kInf}));
    ASSERT_TRUE(r.ok) << r.reason;
    EXPECT_EQ(r.times.back(), 0.0);
  }
}

TEST(TimeParameterization, BadInputThrows) {
  const Eigen::MatrixXd W = line(vec({0.0, 0.0}), vec({1.0, 1.0}), 10);
  const Eigen::VectorXd v = vec({1.0, 1.0}), a = vec({2.0, 2.0});
  const double nan = std::numeric_limits<double>::quiet_NaN();
  EXPECT_NE(errorOf([&] { parameterizeTime(Eigen::MatrixXd(0, 2), v, a); }).find("at least one"), std::string::npos);
  EXPECT_NE(errorOf([&] { parameterizeTime(W, vec({1.0}), a); }).find("vmax"), std::string::npos);
  EXPECT_NE(errorOf([&] { parameterizeTime(W, v, vec({2.0, 0.0})); }).find("amax[1]"), std::string::npos);
  EXPECT_NE(errorOf([&] { parameterizeTime(W, vec({-1.0, 1.0}), a); }).find("vmax[0]"), std::string::npos);
  EXPECT_NE(errorOf([&] { parameterizeTime(W, vec({nan, 1.0}), a); }).find("vmax[0]"), std::string::npos);
  EXPECT_NE(errorOf([&] { parameterizeTime(W, v, vec({2.0, -kInf})); }).find("amax[1]"), std::string::npos);
  Eigen::MatrixXd Wn = W;
  Wn(3, 1) = nan;
  EXPECT_NE(errorOf([&] { parameterizeTime(Wn, v, a); }).find("finite"), std::string::npos);
  TimeParameterizationOptions opt;
  opt.velocity_scale = 0.0;
  EXPECT_NE(errorOf([&] { parameterizeTime(W, v, a, opt); }).find("velocity_scale"), std::string::npos);
  opt = {};
  opt.acceleration_scale = nan;
  EXPECT_NE(errorOf([&] { parameterizeTime(W, v, a, opt); }).find("acceleration_scale"), std::string::npos);
  opt = {};
  opt.grid_points_per_segment = -1;
  EXPECT_NE(errorOf([&] { parameterizeTime(W, v, a, opt); }).find("grid_points"), std::string::npos);

  const TimedPath p = parameterizeTime(W, v, a);
  EXPECT_NE(errorOf([&] { TimedTrajectory(W.topRows(5), p); }).find("times"), std::string::npos);
  EXPECT_NE(errorOf([&] { TimedTrajectory(2.0 * W, p); }).find("arc length"), std::string::npos);
  TimedPath bad = p;
  bad.ok = false;
  EXPECT_NE(errorOf([&] { TimedTrajectory(W, bad); }).find("not ok"), std::string::npos);
  EXPECT_NE(errorOf([&] { TimedTrajectory(W, p).sample(nan); }).find("NaN"), std::string::npos);
}

TEST(TimeParameterization, Speed) {
  const Eigen::VectorXd vmax = dualVs060(vs060Vmax()), amax = dualVs060(vs060Amax());
  const Eigen::MatrixXd W = smoothRandomPath(500, 12, 42);
  TimeParameterizationOptions plain;
  plain.corner_acceleration = false;
  for (const auto& [name, opt] : {std::pair<const char*, TimeParameterizationOptions>{"corner term", {}},
                                  std::pair<const char*, TimeParameterizationOptions>{"plain", plain}}) {
    const int reps = 200;
    double T = 0;
    const auto t0 = std::chrono::steady_clock::now();
    for (int r = 0; r < reps; ++r) T += parameterizeTime(W, vmax, amax, opt).times.back();
    const double us = std::chrono::duration<double, std::micro>(std::chrono::steady_clock::now() - t0).count() / reps;
    std::printf("parameterizeTime, 500 waypoints x 12 joints (%s): %.1f us per call (T = %.4f s)\n", name, us,
                T / reps);
  }
}
