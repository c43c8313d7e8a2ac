// Bindings of the timing stage: one moving segment timed (the splines, TOPP-RA's
// problem handed to a Python solver, the smoothed laws, the knots on the closed
// chain, the limit checks), and the quintic's extrema between knots.
#include <pybind11/eigen.h>
#include <pybind11/numpy.h>
#include <pybind11/pybind11.h>
#include <pybind11/stl.h>

#include <ikswitch/timing/segment_timing.hpp>

#include "bindings.hpp"
#include "convert.hpp"

namespace py = pybind11;
using namespace ikswitch;
using namespace ikswitch::py_convert;

namespace ikswitch::py_bind {

namespace {

py::dict defaults() {
  const SegmentTimingOptions o;
  py::dict d;
  d["knot_period"] = o.knot_period;
  d["limit_target"] = o.limit_target;
  d["object_speed_checks"] = o.object_speed_checks;
  d["object_speed_guard"] = o.object_speed_guard;
  d["max_stretches"] = o.max_stretches;
  d["leader"] = o.leader;
  d["smoothing_time"] = o.law.smoothing_time;
  d["grid_step"] = o.law.grid_step;
  d["min_intervals"] = o.law.min_intervals;
  d["max_intervals"] = o.law.max_intervals;
  d["curve_turn"] = o.law.curve_turn;
  d["corner_angle"] = o.path.corner_angle;
  d["corner_window"] = o.path.corner_window;
  d["min_spacing"] = o.path.min_spacing;
  d["max_deviation"] = o.path.max_deviation;
  return d;
}

/// The TOPP-RA solver, a Python function of the canonical problem as a dict, called
/// with the GIL held.
ToppSolver pythonSolver(const py::function& solve) {
  const py::function* f = &solve;
  return [f](const ToppProblem& P) {
    py::gil_scoped_acquire gil;
    py::dict d;
    d["grid"] = P.grid;
    d["a"] = P.a;
    d["b"] = P.b;
    d["h"] = P.h;
    d["x_upper"] = P.x_upper;
    d["dof"] = P.dof;
    return (*f)(d).cast<Eigen::VectorXd>();
  };
}

/// A timed segment as a dict of arrays, with its figures under "info".
py::dict timedSegmentDict(const TimedSegment& t) {
  py::dict d;
  d["times"] = t.times;
  d["q"] = t.q;
  d["qd"] = t.qd;
  d["qdd"] = t.qdd;
  d["object_poses"] = t.object_poses.empty() ? py::object(py::none()) : py::object(fromPoses(t.object_poses));
  py::dict info;
  info["pieces"] = t.pieces;
  info["stretched_pieces"] = t.stretched_pieces;
  info["grasp_residual"] = t.grasp_residual;
  info["velocity_ratio"] = t.velocity_ratio;
  info["acceleration_ratio"] = t.acceleration_ratio;
  info["object_speed"] = t.object_speed;
  info["object_angular_speed"] = t.object_angular_speed;
  d["info"] = info;
  return d;
}

/// time_segment: the request from Python's arguments, timed with the GIL released.
py::dict timeSegmentDict(const ClosedChainSystem& s, const std::vector<Eigen::MatrixXd>& waypoints,
                         const std::vector<int>& moving, bool closed_chain, const Eigen::VectorXd& velocity_limits,
                         const Eigen::VectorXd& acceleration_limits, double object_speed_limit,
                         double object_angular_speed_limit, const py::object& start_pose, const py::function& solve) {
  SegmentTimingRequest req;
  req.waypoints = waypoints;
  req.moving = moving;
  req.closed_chain = closed_chain;
  req.velocity_limits = velocity_limits;
  req.acceleration_limits = acceleration_limits;
  req.object_speed_limit = object_speed_limit;
  req.object_angular_speed_limit = object_angular_speed_limit;
  if (!start_pose.is_none()) req.start_pose = toPose(start_pose, "time_segment start_pose");
  const ToppSolver solver = pythonSolver(solve);
  TimedSegment t;
  {
    py::gil_scoped_release release;
    t = timeSegment(s, req, solver);
  }
  return timedSegmentDict(t);
}

}  // namespace

void bindTiming(py::module_& m) {
  py::register_exception<TimingFailure>(m, "TimingError", PyExc_RuntimeError);
  m.attr("SEGMENT_TIMING_DEFAULTS") = defaults();

  m.def("time_segment", &timeSegmentDict,
        py::arg("system"), py::arg("waypoints"), py::arg("moving"), py::arg("closed_chain"),
        py::arg("velocity_limits"), py::arg("acceleration_limits"), py::arg("object_speed_limit") = 0.0,
        py::arg("object_angular_speed_limit") = 0.0, py::arg("start_pose") = py::none(), py::kw_only(),
        py::arg("solve"),  // keyword-only: required after defaulted ones (a valid signature in the stubs)
        "One moving segment timed (C++ ikswitch::timeSegment, cpp/include/ikswitch/timing/segment_timing.hpp). "
        "waypoints: per arm (m, n_i); moving: the arms that follow the path (all, in order, in a closed chain); "
        "velocity_limits, acceleration_limits: the moving joints' (scaled) limits; start_pose: the object where a "
        "closed-chain segment starts. solve(problem) -> s' at the grid points: the TOPP-RA solver, given "
        "{grid, a, b, h, x_upper, dof} (the canonical form: 0 <= x <= x_upper, F (a u + b x) <= h with "
        "F = diag(I, -I, I, -I)). Returns {times, q, qd, qdd (per arm), object_poses (k, 4, 4) or None, info}. "
        "Raises TimingError when no law is found or the limits stay exceeded.");

  m.def("quintic_interval_extrema", [](const Eigen::VectorXd& times, const Eigen::MatrixXd& p, const Eigen::MatrixXd& v,
                                       const Eigen::MatrixXd& a, int samples) {
          Eigen::MatrixXd vmax, amax;
          quinticIntervalExtrema(times, p, v, a, vmax, amax, samples);
          return py::make_tuple(vmax, amax);
        },
        py::arg("times"), py::arg("p"), py::arg("v"), py::arg("a"), py::arg("samples") = 4,
        "Per interval of the quintic through the knots and per joint: (a bound on the largest |velocity| never "
        "below it, the largest |acceleration|), two (m - 1, n) arrays.");
}

}  // namespace ikswitch::py_bind
