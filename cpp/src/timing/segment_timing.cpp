#include "ikswitch/timing/segment_timing.hpp"

#include <algorithm>
#include <cmath>
#include <limits>
#include <sstream>

#include "ikswitch/core/error.hpp"
#include "ikswitch/model/chain_motion.hpp"

namespace ikswitch {

namespace {

using RowMatrix = Eigen::Matrix<double, Eigen::Dynamic, Eigen::Dynamic, Eigen::RowMajor>;
constexpr double kBig = 1e12;
// s' = 0 at a stop: exactly 0 inside the path makes toppra's controllable sets empty
// by rounding; 1e-12 is a path speed of 1e-6, set to 0 afterwards.
constexpr double kStop = 1e-12;
constexpr double kInf = std::numeric_limits<double>::infinity();
// The most knots one timed segment may have (at the 20 ms knot period, 2.8 hours).
constexpr double kMaxKnots = 500000;

// The quintic of interval [t0, t1] through (p, v, a) at both ends: its coefficients
// c3, c4, c5 (c0 = p0, c1 = v0, c2 = a0 / 2).
struct Quintic {
  double c3, c4, c5;
  Quintic(double h, double p0, double v0, double a0, double p1, double v1, double a1) {
    const double dp = p1 - p0;
    c3 = (20 * dp - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h * h) / (2 * h * h * h);
    c4 = (-30 * dp + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h * h) / (2 * h * h * h * h);
    c5 = (12 * dp - 6 * (v1 + v0) * h - (a0 - a1) * h * h) / (2 * h * h * h * h * h);
  }
};

// Everything about one segment's timing; see the header comment for the steps.
class SegmentTimer {
 public:
  SegmentTimer(const ClosedChainSystem& sys, const SegmentTimingRequest& req, const SegmentTimingOptions& o)
      : sys_(sys), req_(req), o_(o) {
    const int na = sys.numArms();
    if (static_cast<int>(req.waypoints.size()) != na)
      throw InvalidInput("segment timing: expected the waypoints of every arm (" + std::to_string(na) + ")");
    m_ = static_cast<int>(req.waypoints.front().rows());
    for (int i = 0; i < na; ++i) {
      const auto& W = req.waypoints[i];
      if (W.rows() != m_ || W.cols() != sys.arm(i).dof() || m_ < 1)
        throw InvalidInput("segment timing: the waypoints of arm '" + sys.armNames()[i] + "' must be (m, " +
                           std::to_string(sys.arm(i).dof()) + ") with the same m >= 1 as the other arms'");
      if (!W.allFinite()) throw InvalidInput("segment timing: the waypoints hold NaN or infinite values");
    }
    if (req.moving.empty()) throw InvalidInput("segment timing: no moving arm");
    std::vector<bool> seen(na, false);
    cols_ = {0};
    for (int i : req.moving) {
      if (i < 0 || i >= na || seen[i]) throw InvalidInput("segment timing: moving arms must be distinct arm indices");
      seen[i] = true;
      cols_.push_back(cols_.back() + sys.arm(i).dof());
    }
    if (req.closed_chain)
      for (int k = 0; k < na; ++k)
        if (req.moving.size() != static_cast<size_t>(na) || req.moving[k] != k)
          throw InvalidInput("segment timing: a closed-chain segment moves every arm, in order");
    N_ = cols_.back();
    if (req.velocity_limits.size() != N_ || req.acceleration_limits.size() != N_)
      throw InvalidInput("segment timing: expected " + std::to_string(N_) + " velocity and acceleration limits");
    if (!((req.velocity_limits.array() > 0).all() && req.velocity_limits.allFinite() &&
          (req.acceleration_limits.array() > 0).all()))
      throw InvalidInput("segment timing: velocity limits must be finite and > 0, acceleration limits > 0");
    if (req.closed_chain && !(req.object_speed_limit > 0 && req.object_angular_speed_limit > 0))
      throw InvalidInput("segment timing: the object's speed limits must be > 0");
    if (!(o.object_speed_guard > 0 && o.object_speed_guard <= 1))
      throw InvalidInput("segment timing: object_speed_guard must be in (0, 1]");
    if (o.leader < 0 || o.leader >= na) throw InvalidInput("segment timing: no leader arm " + std::to_string(o.leader));
    RowMatrix W(m_, N_);
    for (size_t k = 0; k < req.moving.size(); ++k)
      W.middleCols(cols_[k], cols_[k + 1] - cols_[k]) = req.waypoints[req.moving[k]];
    Eigen::VectorXd lower(N_), upper(N_);
    for (size_t k = 0; k < req.moving.size(); ++k) {
      const Arm& arm = sys.arm(req.moving[k]);
      lower.segment(cols_[k], arm.dof()) = arm.lower();
      upper.segment(cols_[k], arm.dof()) = arm.upper();
    }
    path_ = JointPath(W, o.path, lower, upper);
    vtarget_ = o.limit_target * req.velocity_limits;
    atarget_ = o.limit_target * req.acceleration_limits;
  }

  TimedSegment run(const ToppSolver& solve) {
    if (path_.length() == 0.0) return atRest();
    std::vector<int> ip;
    std::vector<double> g = toppGrid(path_, o_.law, ip);
    std::vector<int> crawl;
    laws_ = solveOn(g, ip, solve, &crawl);
    if (!crawl.empty()) {
      // A grid interval travelled at a crawl: split it and its neighbours in 4.
      const int N = static_cast<int>(g.size()) - 1;
      std::vector<bool> split(N, false);
      for (int i : crawl)
        for (int k = std::max(0, i - 1); k <= std::min(N - 1, i + 1); ++k) split[k] = true;
      std::vector<double> g2{g.front()};
      std::vector<int> ip2;
      for (int i = 0; i < N; ++i) {
        const int parts = split[i] ? 4 : 1;
        for (int k = 1; k <= parts; ++k) {
          g2.push_back(k == parts ? g[i + 1] : g[i] + (g[i + 1] - g[i]) * k / parts);
          ip2.push_back(ip[i]);
        }
      }
      laws_ = solveOn(g2, ip2, solve, nullptr);
    }
    return timed();
  }

 private:
  // The path's derivatives at (s, piece) points: q'(s), q''(s) of every moving joint
  // (k, N) and, in a closed chain, the followers' exact ones and a bound on s'^2 from
  // the object's speed per unit of s.
  void derivatives(const std::vector<double>& s, const std::vector<int>& pieces, RowMatrix& d1, RowMatrix& d2,
                   std::vector<double>* x_extra) const {
    const int k = static_cast<int>(s.size());
    RowMatrix q0(k, N_);
    d1.resize(k, N_);
    d2.resize(k, N_);
    for (int r = 0; r < k; ++r) path_.evaluate(s[r], pieces[r], q0.row(r).data(), d1.row(r).data(), d2.row(r).data());
    if (!req_.closed_chain) return;
    const int L = o_.leader;
    const std::vector<Eigen::MatrixXd> dq = split(d1), ddq = split(d2);
    const ChainMotion cm = followLeader(sys_, L, split(q0), dq[L], ddq[L], &dq, &ddq);
    for (int i = 0; i < sys_.numArms(); ++i) {
      d1.middleCols(cols_[i], cols_[i + 1] - cols_[i]) = cm.qd[i];
      d2.middleCols(cols_[i], cols_[i + 1] - cols_[i]) = cm.qdd[i];
    }
    if (!x_extra) return;
    const double lim_v = o_.limit_target * req_.object_speed_limit;
    const double lim_w = o_.limit_target * req_.object_angular_speed_limit;
    x_extra->resize(k);
    for (int r = 0; r < k; ++r) {
      const double v = cm.object_velocity.row(r).head<3>().norm(), w = cm.object_velocity.row(r).tail<3>().norm();
      (*x_extra)[r] = std::min(v > 0 ? (lim_v / v) * (lim_v / v) : kInf, w > 0 ? (lim_w / w) * (lim_w / w) : kInf);
    }
  }

  // Per moving arm, its columns of a (k, N) matrix.
  std::vector<Eigen::MatrixXd> split(const RowMatrix& X) const {
    std::vector<Eigen::MatrixXd> out;
    for (size_t a = 0; a + 1 < cols_.size(); ++a) out.emplace_back(X.middleCols(cols_[a], cols_[a + 1] - cols_[a]));
    return out;
  }

  // TOPP-RA on grid g (intervals of pieces ip): the laws of the pieces, and in `crawl`
  // the grid intervals travelled at a crawl.
  std::vector<PieceLaw> solveOn(const std::vector<double>& g, const std::vector<int>& ip, const ToppSolver& solve,
                                std::vector<int>* crawl) const {
    const int N = static_cast<int>(g.size()) - 1, n = N_;
    const auto& stops = path_.stops();
    std::vector<bool> boundary(N + 1);
    std::vector<int> gp_start(N + 1), gp_end(N + 1);
    for (int i = 0; i <= N; ++i) {
      boundary[i] = std::binary_search(stops.begin(), stops.end(), g[i]);
      gp_start[i] = ip[std::min(i, N - 1)];
      gp_end[i] = ip[std::max(i - 1, 0)];
    }
    // Each grid point seen from the interval after it and from the one before it
    // (they differ at a stop, which ends one piece and starts the next).
    RowMatrix qs_s, qss_s, qs_e, qss_e;
    std::vector<double> x_extra;
    derivatives(g, gp_start, qs_s, qss_s, &x_extra);
    qs_e = qs_s;
    qss_e = qss_s;
    std::vector<double> gb;
    std::vector<int> pb, rows;
    for (int i = 0; i <= N; ++i)
      if (boundary[i]) {
        gb.push_back(g[i]);
        pb.push_back(gp_end[i]);
        rows.push_back(i);
      }
    RowMatrix e1, e2;
    derivatives(gb, pb, e1, e2, nullptr);
    for (size_t r = 0; r < rows.size(); ++r) {
      qs_e.row(rows[r]) = e1.row(r);
      qss_e.row(rows[r]) = e2.row(r);
    }

    ToppProblem P;
    P.dof = n;
    P.grid = Eigen::Map<const Eigen::VectorXd>(g.data(), N + 1);
    // velocity: x = s'^2 <= (vmax / |q'|)^2 on both sides of every grid point; 0 at stops
    P.x_upper.resize(N + 1);
    for (int i = 0; i <= N; ++i) {
      double x = kInf;
      for (int j = 0; j < n; ++j) {
        for (double d : {qs_s(i, j), qs_e(i, j)})
          if (d != 0) x = std::min(x, (vtarget_[j] / std::abs(d)) * (vtarget_[j] / std::abs(d)));
      }
      if (!x_extra.empty()) x = std::min(x, x_extra[i]);
      P.x_upper[i] = boundary[i] ? kStop : std::min(x, kBig);
    }
    // Acceleration: q' s'' + q'' s'^2 within the limits at both ends of every interval,
    // for every q'' the path has inside the interval (hi / lo: its range there, the
    // spline's q'' at its breakpoints, piecewise linear between them, and the given
    // derivatives at the ends), with q' of the end: 4 rows per joint and interval.
    RowMatrix hi(N + 1, n), lo(N + 1, n);
    std::vector<double> qa(n), qb(n), qk(n);
    for (int i = 0; i < N; ++i) {
      path_.evaluate(g[i], ip[i], nullptr, nullptr, qa.data());
      path_.evaluate(g[i + 1], ip[i], nullptr, nullptr, qb.data());
      for (int j = 0; j < n; ++j) {
        hi(i, j) = std::max({qss_s(i, j), qss_e(i + 1, j), qa[j], qb[j]});
        lo(i, j) = std::min({qss_s(i, j), qss_e(i + 1, j), qa[j], qb[j]});
      }
      const int k0 = path_.interval(g[i], ip[i]), k1 = path_.interval(g[i + 1], ip[i]);
      for (int k = k0 + 1; k <= k1; ++k) {  // breakpoints strictly inside
        path_.curvature(k, false, qk.data());
        for (int j = 0; j < n; ++j) {
          hi(i, j) = std::max(hi(i, j), qk[j]);
          lo(i, j) = std::min(lo(i, j), qk[j]);
        }
      }
    }
    for (int j = 0; j < n; ++j) {
      hi(N, j) = std::max(qss_s(N, j), qss_e(N, j));
      lo(N, j) = std::min(qss_s(N, j), qss_e(N, j));
    }
    P.a.resize(N + 1, 4 * n);
    P.b.resize(N + 1, 4 * n);
    for (int i = 0; i <= N; ++i) {
      const double d2 = i < N ? 2 * (g[i + 1] - g[i]) : 0.0;
      const auto a_end = qs_e.row(std::min(i + 1, N));
      for (int j = 0; j < n; ++j) {
        P.a(i, j) = P.a(i, n + j) = qs_s(i, j);
        P.a(i, 2 * n + j) = a_end(j) + d2 * hi(i, j);
        P.a(i, 3 * n + j) = a_end(j) + d2 * lo(i, j);
        P.b(i, j) = P.b(i, 2 * n + j) = hi(i, j);
        P.b(i, n + j) = P.b(i, 3 * n + j) = lo(i, j);
      }
    }
    P.h.resize(4 * n);
    for (int k = 0; k < 4; ++k) P.h.segment(k * n, n) = atarget_.cwiseMin(kBig);

    Eigen::VectorXd sd = solve(P);
    if (sd.size() != N + 1 || !sd.allFinite()) {
      std::ostringstream s;
      s << "TOPP-RA found no time law on a grid of " << N + 1 << " points";
      throw TimingFailure(s.str());
    }
    for (int i = 0; i <= N; ++i) sd[i] = boundary[i] ? 0.0 : std::max(sd[i], 0.0);
    std::vector<PieceLaw> laws;
    int a = 0;
    for (int b = 1; b <= N; ++b) {
      if (!boundary[b]) continue;
      std::vector<double> s(g.begin() + a, g.begin() + b + 1), v(sd.data() + a, sd.data() + b + 1), t{0.0}, dt;
      for (int i = 0; i + 1 < static_cast<int>(s.size()); ++i) {
        dt.push_back(2 * (s[i + 1] - s[i]) / (v[i] + v[i + 1]));
        if (!std::isfinite(dt.back())) throw TimingFailure("TOPP-RA stopped inside a piece of the path");
        t.push_back(t.back() + dt.back());
      }
      if (crawl) {
        std::vector<double> sorted = dt;
        std::sort(sorted.begin(), sorted.end());
        const size_t c = sorted.size();
        const double median = c % 2 ? sorted[c / 2] : 0.5 * (sorted[c / 2 - 1] + sorted[c / 2]);
        for (size_t i = 0; i < dt.size(); ++i)
          if (dt[i] > 10 * median && dt[i] > 0.2) crawl->push_back(a + static_cast<int>(i));
      }
      laws.emplace_back(std::move(t), std::move(s), std::move(v), o_.law.smoothing_time);
      a = b;
    }
    return laws;
  }

  TimedSegment atRest() const {  // no motion: one knot interval at rest
    TimedSegment out;
    out.times = Eigen::Vector2d(0.0, o_.knot_period);
    for (const auto& W : req_.waypoints) {
      out.q.push_back(W.topRows(1).replicate(2, 1));
      out.qd.push_back(Eigen::MatrixXd::Zero(2, W.cols()));
      out.qdd.push_back(Eigen::MatrixXd::Zero(2, W.cols()));
    }
    if (req_.closed_chain) out.object_poses.assign(2, startPose());
    out.pieces = 1;
    return out;
  }

  // A law that crawls along its path lasts so long that its knots would not fit in
  // memory (a segment of hours: millions of knots per joint): a failure, not a plan.
  void checkDuration() const {
    double total = 0.0;
    for (const auto& law : laws_) total += law.duration();
    if (!(total / o_.knot_period <= kMaxKnots)) {
      std::ostringstream s;
      s.precision(3);
      s << "the time law lasts " << total << " s (more than " << kMaxKnots << " knots): it crawls along the path";
      throw TimingFailure(s.str());
    }
  }

  Pose startPose() const {
    if (req_.start_pose) return *req_.start_pose;
    const int L = o_.leader;
    return sys_.arm(L).fk(req_.waypoints[L].row(0).transpose()) * sys_.grasp(L).inverse();
  }

  TimedSegment timed() {
    const int na = sys_.numArms();
    TimedSegment out;
    int stretched = 0;
    double residual = 0.0;
    std::vector<double> ratio;
    for (int attempt = 0; attempt <= o_.max_stretches; ++attempt) {
      checkDuration();
      // Knots: per piece equal intervals of at most knot_period, the shared stop once.
      std::vector<double> t{0.0}, local{0.0};
      std::vector<int> piece{0};
      double start = 0.0;
      for (size_t p = 0; p < laws_.size(); ++p) {
        const double D = laws_[p].duration();
        const int n = std::max(1, static_cast<int>(std::ceil(D / o_.knot_period - 1e-9)));
        for (int i = 1; i <= n; ++i) {
          const double loc = i * (D / n);
          t.push_back(start + loc);
          local.push_back(loc);
          piece.push_back(static_cast<int>(p));
        }
        start += D;
      }
      const int m = static_cast<int>(t.size());
      RowMatrix Q(m, N_), QD(m, N_), QDD(m, N_);
      std::vector<double> q1(N_), q2(N_);
      for (int r = 0; r < m; ++r) {
        double s, sd, sdd;
        laws_[piece[r]](local[r], s, sd, sdd);
        path_.evaluate(s, piece[r], Q.row(r).data(), q1.data(), q2.data());
        for (int j = 0; j < N_; ++j) {
          QD(r, j) = q1[j] * sd;
          QDD(r, j) = q2[j] * sd * sd + q1[j] * sdd;
        }
      }
      out = TimedSegment();
      out.times = Eigen::Map<const Eigen::VectorXd>(t.data(), m);
      out.q.resize(na);
      out.qd.resize(na);
      out.qdd.resize(na);
      for (int i = 0; i < na; ++i) {
        const auto& W = req_.waypoints[i];
        const auto it = std::find(req_.moving.begin(), req_.moving.end(), i);
        if (it == req_.moving.end()) {
          out.q[i] = W.topRows(1).replicate(m, 1);
          out.qd[i] = out.qdd[i] = Eigen::MatrixXd::Zero(m, W.cols());
          continue;
        }
        const int k = static_cast<int>(it - req_.moving.begin()), c0 = cols_[k], w = cols_[k + 1] - cols_[k];
        out.q[i] = Q.middleCols(c0, w);
        out.qd[i] = QD.middleCols(c0, w);
        out.qdd[i] = QDD.middleCols(c0, w);
        // The path's ends are the waypoints' ends exactly (the spline interpolates them).
        out.q[i].row(0) = W.row(0);
        out.q[i].row(m - 1) = W.row(W.rows() - 1);
      }
      Eigen::MatrixXd object_velocity;
      if (req_.closed_chain) {
        const int L = o_.leader;
        ChainMotion cm = followLeader(sys_, L, out.q, out.qd[L], out.qdd[L], &out.qd, &out.qdd);
        out.q = std::move(cm.q);
        out.qd = std::move(cm.qd);
        out.qdd = std::move(cm.qdd);
        out.object_poses = std::move(cm.object);
        object_velocity = std::move(cm.object_velocity);
        residual = std::max(residual, cm.residual);
        fadeStartOffset(out);
        for (int i = 0; i < na; ++i) {
          Q.middleCols(cols_[i], cols_[i + 1] - cols_[i]) = out.q[i];
          QD.middleCols(cols_[i], cols_[i + 1] - cols_[i]) = out.qd[i];
          QDD.middleCols(cols_[i], cols_[i + 1] - cols_[i]) = out.qdd[i];
        }
      } else {
        for (size_t k = 0; k < req_.moving.size(); ++k) {
          const int i = req_.moving[k];
          Q.middleCols(cols_[k], cols_[k + 1] - cols_[k]) = out.q[i];
        }
      }
      // Limits on the quintic a controller plays through the knots, per piece.
      Eigen::MatrixXd vb, ab;
      quinticIntervalExtrema(out.times, Q, QD, QDD, vb, ab);
      ratio.assign(laws_.size(), 0.0);
      double vr = 0.0, ar = 0.0;
      for (int i = 0; i + 1 < m; ++i) {
        double rv = 0.0, ra = 0.0;
        for (int j = 0; j < N_; ++j) {
          rv = std::max(rv, vb(i, j) / req_.velocity_limits[j]);
          if (std::isfinite(req_.acceleration_limits[j])) ra = std::max(ra, ab(i, j) / req_.acceleration_limits[j]);
        }
        vr = std::max(vr, rv);
        ar = std::max(ar, ra);
        double& r = ratio[piece[i + 1]];
        r = std::max({r, rv, std::sqrt(ra)});
      }
      out.velocity_ratio = vr;
      out.acceleration_ratio = ar;
      if (req_.closed_chain) objectSpeeds(out, QD, QDD, object_velocity, piece, ratio);
      bool within = true;
      for (double r : ratio) within = within && r <= 1.0;
      if (within || attempt == o_.max_stretches) break;
      for (size_t p = 0; p < laws_.size(); ++p)
        if (ratio[p] > 1.0) {
          laws_[p].stretch *= ratio[p] * 1.01;
          ++stretched;
        }
    }
    out.pieces = static_cast<int>(laws_.size());
    out.stretched_pieces = stretched;
    out.grasp_residual = residual;
    const double worst = *std::max_element(ratio.begin(), ratio.end());
    if (worst > 1.0) {
      std::ostringstream s;
      s.precision(2);
      s << "the timed motion still exceeds a limit by " << 100 * (worst - 1) << "% after " << o_.max_stretches
        << " stretches";
      throw TimingFailure(s.str());
    }
    return out;
  }

  // The offset of the start configuration (and object pose) from the leader's chain,
  // faded out over the first piece: beta(t) = 1 - smoothstep5(t / D), C2, at rest with
  // zero acceleration at both ends of the piece.
  void fadeStartOffset(TimedSegment& out) const {
    const int m = static_cast<int>(out.times.size());
    const double D = laws_.front().duration();
    std::vector<double> beta(m), dbeta(m), ddbeta(m);
    for (int r = 0; r < m; ++r) {
      const double tau = std::clamp(out.times[r] / D, 0.0, 1.0);
      beta[r] = 1.0 - tau * tau * tau * (10 - 15 * tau + 6 * tau * tau);
      dbeta[r] = -30 * tau * tau * (1 - tau) * (1 - tau) / D;
      ddbeta[r] = -60 * tau * (1 - tau) * (1 - 2 * tau) / (D * D);
    }
    for (int i = 0; i < sys_.numArms(); ++i) {
      const Eigen::RowVectorXd d = req_.waypoints[i].row(0) - out.q[i].row(0);
      for (int r = 0; r < m; ++r) {
        out.q[i].row(r) += beta[r] * d;
        out.qd[i].row(r) += dbeta[r] * d;
        out.qdd[i].row(r) += ddbeta[r] * d;
      }
      out.q[i].row(0) = req_.waypoints[i].row(0);
      out.qd[i].row(0).setZero();
      out.qd[i].row(m - 1).setZero();
      out.qdd[i].row(0).setZero();
      out.qdd[i].row(m - 1).setZero();
    }
    if (!req_.start_pose) return;
    const Pose& start = *req_.start_pose;
    const Pose P0 = out.object_poses.front();
    const Eigen::Vector3d w = logSO3(start.linear() * P0.linear().transpose());
    const Eigen::Vector3d dp = start.translation() - P0.translation();
    for (int r = 1; r < m && beta[r] > 0; ++r) {
      Pose& P = out.object_poses[r];
      P.linear() = expSO3(beta[r] * w) * P.linear();
      P.translation() += beta[r] * dp;
    }
    out.object_poses.front() = start;
  }

  // The object's speed at the knots (the leader's hand, from followLeader) and at
  // object_speed_checks points inside every interval of the leader's quintic.
  void objectSpeeds(TimedSegment& out, const RowMatrix& QD, const RowMatrix& QDD, const Eigen::MatrixXd& knot_velocity,
                    const std::vector<int>& piece, std::vector<double>& ratio) const {
    const int m = static_cast<int>(out.times.size()), L = o_.leader, c0 = cols_[L], n = cols_[L + 1] - cols_[L];
    const Arm& arm = sys_.arm(L);
    const Pose Ginv = sys_.grasp(L).inverse();
    const Eigen::MatrixXd& Q = out.q[L];
    double vmax = 0.0, wmax = 0.0;
    auto account = [&](const Vector6d& V, int p) {
      const double v = V.head<3>().norm(), w = V.tail<3>().norm();
      vmax = std::max(vmax, v);
      wmax = std::max(wmax, w);
      const double g = o_.object_speed_guard;  // the samples' reserve for the peak between them
      ratio[p] = std::max({ratio[p], v / (g * req_.object_speed_limit), w / (g * req_.object_angular_speed_limit)});
    };
    for (int r = 1; r < m; ++r) account(knot_velocity.row(r).transpose(), piece[r]);
    const int checks = o_.object_speed_checks;
    Eigen::VectorXd q(n), qd(n);
    for (int i = 0; i + 1 < m; ++i) {
      const double h = out.times[i + 1] - out.times[i];
      for (int c = 1; c <= checks; ++c) {
        const double tau = h * c / (checks + 1);
        for (int j = 0; j < n; ++j) {
          const double p0 = Q(i, j), v0 = QD(i, c0 + j), a0 = QDD(i, c0 + j);
          const Quintic k(h, p0, v0, a0, Q(i + 1, j), QD(i + 1, c0 + j), QDD(i + 1, c0 + j));
          q[j] = p0 + tau * (v0 + tau * (0.5 * a0 + tau * (k.c3 + tau * (k.c4 + tau * k.c5))));
          qd[j] = v0 + tau * (a0 + tau * (3 * k.c3 + tau * (4 * k.c4 + tau * 5 * k.c5)));
        }
        const Pose T = arm.fk(q);
        const Vector6d V = arm.jacobian(q) * qd;
        const Eigen::Vector3d w = V.tail<3>();
        Vector6d object;
        object << V.head<3>() + w.cross((T * Ginv).translation() - T.translation()), w;
        account(object, piece[i + 1]);
      }
    }
    out.object_speed = vmax;
    out.object_angular_speed = wmax;
  }

  const ClosedChainSystem& sys_;
  const SegmentTimingRequest& req_;
  const SegmentTimingOptions& o_;
  int m_ = 0, N_ = 0;
  std::vector<int> cols_;
  JointPath path_{Eigen::MatrixXd::Zero(1, 1)};
  Eigen::VectorXd vtarget_, atarget_;
  std::vector<PieceLaw> laws_;
};

}  // namespace

TimedSegment timeSegment(const ClosedChainSystem& system, const SegmentTimingRequest& request,
                         const ToppSolver& solve, const SegmentTimingOptions& options) {
  if (!solve) throw InvalidInput("segment timing: no TOPP-RA solver given");
  SegmentTimer timer(system, request, options);
  return timer.run(solve);
}

void quinticIntervalExtrema(const Eigen::VectorXd& times, const Eigen::MatrixXd& p, const Eigen::MatrixXd& v,
                            const Eigen::MatrixXd& a, Eigen::MatrixXd& vmax, Eigen::MatrixXd& amax, int samples) {
  const Eigen::Index m = times.size(), n = p.cols();
  if (m < 2 || p.rows() != m || v.rows() != m || a.rows() != m || v.cols() != n || a.cols() != n || samples < 1)
    throw InvalidInput("quintic extrema: expected m >= 2 times and (m, n) positions, velocities and accelerations");
  vmax.resize(m - 1, n);
  amax.resize(m - 1, n);
  for (Eigen::Index i = 0; i + 1 < m; ++i) {
    const double h = times[i + 1] - times[i];
    for (Eigen::Index j = 0; j < n; ++j) {
      const double v0 = v(i, j), a0 = a(i, j);
      const Quintic q(h, p(i, j), v0, a0, p(i + 1, j), v(i + 1, j), a(i + 1, j));
      auto acc = [&](double tau) { return a0 + tau * (6 * q.c3 + tau * (12 * q.c4 + tau * 20 * q.c5)); };
      auto vel = [&](double tau) { return v0 + tau * (a0 + tau * (3 * q.c3 + tau * (4 * q.c4 + tau * 5 * q.c5))); };
      // jerk 6 c3 + 24 c4 tau + 60 c5 tau^2 = 0, i.e. A tau^2 + B tau + C = 0 (stable roots)
      double A = 10 * q.c5, B = 4 * q.c4, C = q.c3;
      double best = std::max(std::abs(a0), std::abs(a(i + 1, j)));
      const double disc = B * B - 4 * A * C;
      if (disc >= 0) {
        const double r = -0.5 * (B + std::copysign(std::sqrt(disc), B));
        for (double root : {r / A, C / r})
          if (std::isfinite(root)) best = std::max(best, std::abs(acc(std::clamp(root, 0.0, h))));
      }
      amax(i, j) = best;
      const double d = h / samples;
      double prev = std::abs(v0), bound = prev;
      for (int k = 1; k <= samples; ++k) {
        const double cur = std::abs(vel(k * d));
        bound = std::max(bound, 0.5 * (prev + cur + d * best));
        prev = cur;
      }
      vmax(i, j) = bound;
    }
  }
}

}  // namespace ikswitch
