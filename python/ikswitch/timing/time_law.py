"""TOPP-RA's solve for the timing stage: the C++ side (``ikswitch::timeSegment``,
``cpp/include/ikswitch/timing/``) builds the splines and TOPP-RA's problem in its
canonical linear form, this module solves it with ``toppra`` (its seidel solver),
and the C++ side turns the profile into smoothed laws and knots.

Why TOPP-RA (``toppra``) and not Ruckig: the waypoints are checked configurations
on one geometric path, and in a transfer that path lies on the closed chain; the
timing must keep the path and only choose how fast to travel it. TOPP-RA does
exactly that (a time-optimal law s(t) for a fixed path under velocity and
acceleration bounds). Ruckig (community version) plans each state-to-state motion
on its own, jerk-limited but off the path between the waypoints: the arms would
leave the closed chain and the checked free space.
"""

from __future__ import annotations

import functools
import logging

import numpy as np
import toppra.algorithm as _algo
from toppra.algorithm.algorithm import ParameterizationAlgorithm
from toppra.constraint.linear_constraint import LinearConstraint
from toppra.interpolator import AbstractGeometricPath
from toppra.solverwrapper.cy_seidel_solverwrapper import seidelWrapper

from .. import _core

__all__ = ["SMOOTHING_TIME", "TimingError", "solve"]

logging.getLogger("toppra").setLevel(logging.ERROR)

#: s: the window of the moving average that makes each piece's TOPP-RA law C2 (the
#: jerk stays below 2 |s''|max / SMOOTHING_TIME; each rest-to-rest piece lasts this
#: much longer). Declared in C++ (``ikswitch::TimeLawOptions``).
SMOOTHING_TIME = _core.SEGMENT_TIMING_DEFAULTS["smoothing_time"]

#: The time parameterisation failed (a numerical failure of TOPP-RA, or limits still
#: exceeded after every stretch): C++ ``ikswitch::TimingFailure``, a RuntimeError.
TimingError = _core.TimingError


class _Path(AbstractGeometricPath):
    """What toppra asks of a path when the constraints bring their own numbers."""

    def __init__(self, length: float, dof: int):
        self._interval = np.array([0.0, length])
        self._dof = dof

    def __call__(self, path_positions, order=0):  # not used: the constraints are precomputed
        raise NotImplementedError

    @property
    def dof(self):
        return self._dof

    @property
    def path_interval(self):
        return self._interval


class _Precomputed(LinearConstraint):
    """A canonical linear constraint whose coefficients are given (toppra's own
    constraint classes format their limits into strings at construction, which costs
    more than the solve on these short paths)."""

    def __init__(self, params, dof, identical=False):
        super().__init__()
        self._params = params
        self.dof = dof
        self.identical = identical

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        return self._params


class _TOPPRA(_algo.TOPPRA):
    """toppra's TOPPRA with its seidel solver, built without looking for the other
    solvers it could use (an import search per instance, which costs more than a
    short solve)."""

    def __init__(self, constraints, path, gridpoints):
        ParameterizationAlgorithm.__init__(self, constraints, path, gridpoints=gridpoints)
        self.solver_wrapper = seidelWrapper(self.constraints, self.path, self.gridpoints, solve_lp1d=True)


@functools.lru_cache(maxsize=None)
def _signs(n: int) -> np.ndarray:
    F = np.zeros((4 * n, 4 * n))
    for k, sign in enumerate((1.0, -1.0, 1.0, -1.0)):
        F[k * n:(k + 1) * n, k * n:(k + 1) * n] = sign * np.eye(n)
    return F


def _unit_rows(a: np.ndarray, b: np.ndarray, h: np.ndarray, n: int):
    """The rows F (a s'' + b s'^2) <= h rewritten as F (a' s'' + b' s'^2 + c') <= 0,
    each divided by the length of its (a, b): the same constraints, scaled for toppra's
    seidel solver. That solver starts each stage at a corner of its box |s''| <= 1e8
    and walks along the first violated row's line in steps of that row's (-b, a),
    within +-1e10 steps: a joint that barely moves where it turns (q' = -4e-7,
    q'' = 1e-4, a UR5 wrist next to a stop) makes a row that its box corner violates
    and whose line the box's far side lies 1e11 steps along, and the solver declared
    a feasible stage empty ("Instance is not controllable", ur5_bar seed 47). With
    rows of unit length its steps are distances. A row with a and b both 0 (a joint
    at rest) is scaled by 1e-9 h instead: any positive factor keeps the row's meaning."""
    sign = np.diag(_signs(n))
    scale = np.maximum(np.hypot(a, b), 1e-9 * h)
    return a / scale, b / scale, -sign * h / scale, np.zeros_like(h)


def solve(problem: dict) -> np.ndarray:
    """s' at the grid points of TOPP-RA's problem (``ikswitch::ToppProblem``: ``grid``,
    ``a``, ``b``, ``h``, ``x_upper``, ``dof``): the time-optimal rest-to-rest law with
    0 <= s'^2 <= x_upper and F (a s'' + b s'^2) <= h, F = diag(I, -I, I, -I). Raises
    :data:`TimingError` when toppra finds none."""
    g = problem["grid"]
    n = int(problem["dof"])
    a, b, c, h = _unit_rows(problem["a"], problem["b"], problem["h"], n)
    xbound = np.stack([np.zeros(len(g)), problem["x_upper"]], axis=1)
    constraints = [_Precomputed((None, None, None, None, None, None, xbound), 1),
                   _Precomputed((a, b, c, _signs(n), h, None, None), n, identical=True)]
    inst = _TOPPRA(constraints, _Path(float(g[-1]), n), g)
    _, sd, _ = inst.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise TimingError(f"TOPP-RA found no time law on a grid of {len(g)} points "
                          f"(return code {inst.problem_data.return_code})")
    return sd
