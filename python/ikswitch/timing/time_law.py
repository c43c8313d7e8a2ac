"""The time law s(t) of a path: TOPP-RA, then smoothed to C2.

1. **TOPP-RA** (toppra, seidel solver): the time-optimal rest-to-rest
   parameterisation of the whole segment on a grid of the path parameter, under
   the joint velocity limits and the object speed limits (bounds on ds/dt at the
   grid points) and the joint acceleration limits (q' s'' + q'' s'^2 within the
   bounds at both ends of every grid interval). Every stop of the path (a corner,
   see :mod:`ikswitch.timing.path`) gets ds/dt = 0. The constraints are given to
   toppra directly as its canonical linear form (its own constraint classes
   format their limits into strings at construction, which costs more than the
   solve on these short paths).
2. **Smoothing**: TOPP-RA's law has a piecewise-constant s'' (bang-bang), so the
   joint accelerations jump. Each rest-to-rest piece's law is averaged over a
   moving window of :data:`SMOOTHING_TIME`: s_f(t) = (1/T) int_{t-T}^{t} s(u) du
   (s held at its end values outside the piece). Then s_f' and s_f'' are the
   window differences of s and s' over T: s_f is C2 (its jerk is bounded by twice
   the largest |s''| over T), starts and ends at rest with zero acceleration, never
   leaves the piece and never goes back; the piece lasts T longer.
3. **Stretch**: the averaged law stays within the limits up to small excesses
   (the limits depend on s); :func:`time_segment` measures the timed trajectory
   and slows each piece uniformly by the factor it needs (velocities scale by 1/k,
   accelerations by 1/k^2).
"""

from __future__ import annotations

import logging

import numpy as np
import toppra.algorithm as _algo
from toppra.algorithm.algorithm import ParameterizationAlgorithm
from toppra.constraint import DiscretizationType
from toppra.constraint.linear_constraint import LinearConstraint
from toppra.interpolator import AbstractGeometricPath
from toppra.solverwrapper.cy_seidel_solverwrapper import seidelWrapper

__all__ = ["GRID_STEP", "PieceLaw", "SMOOTHING_TIME", "TimingError", "optimal_laws"]

logging.getLogger("toppra").setLevel(logging.ERROR)

#: s: the window of the moving average that makes the TOPP-RA law C2 (the jerk
#: stays below 2 |s''|max / SMOOTHING_TIME; each rest-to-rest piece lasts this much longer).
SMOOTHING_TIME = 0.1
#: rad (path parameter): the spacing of the TOPP-RA grid; each piece gets between
#: MIN_INTERVALS and MAX_INTERVALS grid intervals.
GRID_STEP = 0.3
MIN_INTERVALS = 4
MAX_INTERVALS = 20
#: rad: where the path bends, the grid is finer: q' turns by at most this per interval.
#: (The acceleration bounds hold for the whole range of q'' inside each interval, so a
#: coarse grid only costs a little speed; each grid point costs toppra some 10 us.)
CURVE_TURN = 0.1
_BIG = 1e12
_STOP = 1e-12


class TimingError(RuntimeError):
    """The time parameterisation failed (a numerical failure of TOPP-RA)."""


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
    """A canonical linear constraint whose coefficients are given."""

    def __init__(self, params, dof, identical=False, interpolation=False):
        super().__init__()
        self._params = params
        self.dof = dof
        self.identical = identical
        if interpolation:
            self.discretization_type = DiscretizationType.Interpolation

    def compute_constraint_params(self, path, gridpoints, *args, **kwargs):
        return self._params


class _TOPPRA(_algo.TOPPRA):
    """toppra's TOPPRA with its seidel solver, built without looking for the other
    solvers it could use (an import search per instance, which costs more than a
    short solve)."""

    def __init__(self, constraints, path, gridpoints):
        ParameterizationAlgorithm.__init__(self, constraints, path, gridpoints=gridpoints)
        self.solver_wrapper = seidelWrapper(self.constraints, self.path, self.gridpoints, solve_lp1d=True)


class PieceLaw:
    """The smoothed law of one rest-to-rest piece: ``s(t)`` from ``s0`` to ``s1``
    over ``duration`` = k (T + SMOOTHING_TIME) s, with T the TOPP-RA piece's time
    and k >= 1 the stretch."""

    def __init__(self, t: np.ndarray, s: np.ndarray, sd: np.ndarray, window: float = SMOOTHING_TIME):
        self.t, self.s, self.sd = t, s, sd
        dt = np.diff(t)
        self.u = np.diff(sd) / np.where(dt > 0, dt, 1.0)         # constant s'' on each interval
        self.s0, self.s1 = float(s[0]), float(s[-1])
        self.T = float(t[-1])
        self.window = float(window)
        # integral of s from 0 at every grid time
        seg = s[:-1] * dt + sd[:-1] * dt ** 2 / 2 + self.u * dt ** 3 / 6
        self.S1 = np.concatenate([[0.0], np.cumsum(seg)])
        self.stretch = 1.0

    @property
    def duration(self) -> float:
        return self.stretch * (self.T + self.window)

    def _raw(self, t):
        """s, s', int_0^t s of the unsmoothed law (held at rest outside [0, T])."""
        j = np.clip(np.searchsorted(self.t, t, side="right") - 1, 0, len(self.t) - 2)
        tau = np.clip(t, 0.0, self.T) - self.t[j]
        s = self.s[j] + self.sd[j] * tau + 0.5 * self.u[j] * tau ** 2
        sd = self.sd[j] + self.u[j] * tau
        S1 = self.S1[j] + self.s[j] * tau + self.sd[j] * tau ** 2 / 2 + self.u[j] * tau ** 3 / 6
        before, after = t < 0, t > self.T
        s = np.where(before, self.s0, np.where(after, self.s1, s))
        sd = np.where(before | after, 0.0, sd)
        S1 = np.where(before, self.s0 * t, np.where(after, self.S1[-1] + self.s1 * (t - self.T), S1))
        return s, sd, S1

    def __call__(self, t) -> tuple:
        """(s, ds/dt, d2s/dt2) at times t (s from the piece's start, in [0, duration])."""
        k, w = self.stretch, self.window
        tl = np.clip(np.asarray(t, dtype=float) / k, 0.0, self.T + w)
        s_a, sd_a, S_a = self._raw(tl)
        s_b, sd_b, S_b = self._raw(tl - w)
        s = (S_a - S_b) / w
        s = np.clip(s, self.s0, self.s1)
        return s, (s_a - s_b) / (w * k), (sd_a - sd_b) / (w * k * k)


def _curvature_range(path, g, interval_piece, hi, lo):
    """Per grid interval and joint, the largest and smallest q'' of the path's spline
    over the interval (q'' is linear between the spline's breakpoints: its values at
    the breakpoints inside and at the interval's ends), widened to include ``hi`` /
    ``lo``."""
    a, b = g[:-1], g[1:]
    qa = path.evaluate(a, interval_piece, 2)
    qb = path.evaluate(b, interval_piece, 2)
    hi = np.maximum(hi, np.maximum(qa, qb))
    lo = np.minimum(lo, np.minimum(qa, qb))
    k0 = path.intervals(a, interval_piece)
    k1 = path.intervals(b, interval_piece)
    counts = k1 - k0                       # breakpoints strictly inside: starts of k0+1 .. k1
    total = int(counts.sum())
    if total:
        q2s, _ = path.curvature_at_breakpoints()
        group = np.repeat(np.arange(len(a)), counts)
        offsets = np.arange(total) - np.repeat(np.cumsum(counts) - counts, counts)
        idx = np.repeat(k0 + 1, counts) + offsets
        np.maximum.at(hi, group, q2s[idx])
        np.minimum.at(lo, group, q2s[idx])
    return hi, lo


def optimal_laws(path, vmax: np.ndarray, amax: np.ndarray, derivatives=None) -> list:
    """One :class:`PieceLaw` per piece of ``path`` (a :class:`~ikswitch.timing.path.JointPath`):
    TOPP-RA over the whole path within |q'_j s'| <= vmax_j and |q'_j s'' + q''_j s'^2| <=
    amax_j, with s' = 0 at every stop. ``derivatives(s, piece)`` gives (q', q'', x) at
    the grid points: the path's derivatives there (default: the splines'; a closed chain
    gives the followers' exact ones) and an extra bound on s'^2 per point (e.g. from the
    object's speed) or None."""
    stops = path.stops
    n = len(vmax)
    if derivatives is None:
        def derivatives(ss, pieces):
            return path.evaluate(ss, pieces, 1), path.evaluate(ss, pieces, 2), None
    g, interval_piece = _grid(path)
    laws, crawl = _solve(path, g, interval_piece, vmax, amax, derivatives)
    if len(crawl):
        # A grid interval travelled at a crawl (the greedy TOPP step before it spent the
        # speed on a coarse, strongly curved interval): split it and its neighbours in 4.
        split = np.zeros(len(g) - 1, dtype=bool)
        for i in crawl:
            split[max(0, i - 1):i + 2] = True
        new = [g[:1]]
        for i in range(len(g) - 1):
            new.append(np.linspace(g[i], g[i + 1], 5)[1:] if split[i] else g[i + 1:i + 2])
        g2 = np.concatenate(new)
        ip2 = np.repeat(interval_piece, np.where(split, 4, 1))
        laws, _ = _solve(path, g2, ip2, vmax, amax, derivatives)
    return laws


def _grid(path):
    """The TOPP-RA grid: per piece between MIN_INTERVALS and MAX_INTERVALS intervals,
    GRID_STEP apart on straight stretches and denser where the path bends (q' turns by
    at most CURVE_TURN per interval), from the splines' curvature at their breakpoints.
    Returns the grid points and the piece of each interval."""
    stops = path.stops
    q2s, q2e = path.curvature_at_breakpoints()
    bend = np.maximum(np.abs(q2s), np.abs(q2e)).max(axis=1)          # per spline interval
    ends = np.empty(len(path.x))
    ends[:-1] = path.x[1:]
    ends[path.last] = stops[1:]
    density = np.maximum(1.0 / GRID_STEP, bend / CURVE_TURN)         # grid intervals per unit of s
    grid, piece = [stops[:1]], []
    for p, (a, b) in enumerate(zip(stops[:-1], stops[1:])):
        k = np.arange(path.first[p], path.last[p] + 1)
        x = np.concatenate([[a], ends[k]])
        units = np.concatenate([[0.0], np.cumsum(density[k] * (ends[k] - path.x[k]))])
        m = int(np.clip(np.ceil(units[-1]), MIN_INTERVALS, MAX_INTERVALS))
        pts = np.interp(np.linspace(0.0, units[-1], m + 1), units, x)
        pts[0], pts[-1] = a, b
        grid.append(pts[1:])
        piece.append(np.full(m, p))
    return np.concatenate(grid), np.concatenate(piece)


def _solve(path, g, interval_piece, vmax, amax, derivatives):
    """TOPP-RA on grid g: the laws of the pieces, and the grid intervals where the law
    crawls (more than 10 times the piece's median interval time, and over 0.2 s)."""
    stops = path.stops
    n = len(vmax)
    N = len(g) - 1
    boundary = np.isin(g, stops)
    # Each grid point seen from the interval after it and from the one before it
    # (they differ at a stop, which ends one piece and starts the next).
    gp_start = np.concatenate([interval_piece, interval_piece[-1:]])
    gp_end = np.concatenate([interval_piece[:1], interval_piece])
    qs_s, qss_s, x_extra = derivatives(g, gp_start)
    sides = boundary.copy()                      # only at stops do the two sides differ
    qs_e, qss_e = qs_s.copy(), qss_s.copy()
    if sides.any():
        qs_e[sides], qss_e[sides], _ = derivatives(g[sides], gp_end[sides])
    delta = np.diff(g)

    # velocity: x = s'^2 <= (vmax / |q'|)^2 on both sides of every grid point; 0 at stops
    with np.errstate(divide="ignore"):
        xv = np.minimum(np.min((vmax / np.abs(qs_s)) ** 2, axis=1), np.min((vmax / np.abs(qs_e)) ** 2, axis=1))
    if x_extra is not None:
        xv = np.minimum(xv, x_extra)
    xv = np.minimum(xv, _BIG)
    # A stop: s' = 0. (Exactly 0 inside the path makes toppra's controllable sets
    # empty by rounding; 1e-12 is a path speed of 1e-6, set to 0 afterwards.)
    xv[boundary] = _STOP
    xbound = np.stack([np.zeros(N + 1), xv], axis=1)

    # Acceleration: q' s'' + q'' s'^2 within the limits at both ends of every interval,
    # for every q'' the path has inside the interval (hi / lo: its range there, the
    # spline's q'' at its breakpoints, piecewise linear between them, and the given
    # derivatives at the ends), with q' of the end: 4 rows per joint and interval.
    hi, lo = _curvature_range(path, g, interval_piece, np.maximum(qss_s[:-1], qss_e[1:]),
                              np.minimum(qss_s[:-1], qss_e[1:]))
    hi = np.vstack([hi, np.maximum(qss_s[-1:], qss_e[-1:])])
    lo = np.vstack([lo, np.minimum(qss_s[-1:], qss_e[-1:])])
    a_end = np.vstack([qs_e[1:], qs_e[-1:]])
    d2 = 2 * np.concatenate([delta, [0.0]])[:, None]
    A = np.hstack([qs_s, qs_s, a_end + d2 * hi, a_end + d2 * lo])
    B = np.hstack([hi, lo, hi, lo])
    C = np.zeros_like(A)
    I = np.eye(n)
    F = np.zeros((4 * n, 4 * n))
    for k, sign in enumerate((1.0, -1.0, 1.0, -1.0)):
        F[k * n:(k + 1) * n, k * n:(k + 1) * n] = sign * I
    lim = np.minimum(amax, _BIG)
    h = np.concatenate([lim, lim, lim, lim])
    constraints = [_Precomputed((None, None, None, None, None, None, xbound), 1),
                   _Precomputed((A, B, C, F, h, None, None), n, identical=True)]
    inst = _TOPPRA(constraints, _Path(path.length, n), g)
    _, sd, _ = inst.compute_parameterization(0.0, 0.0)
    if sd is None or not np.all(np.isfinite(sd)):
        raise TimingError(f"TOPP-RA found no time law on a grid of {N + 1} points "
                          f"(return code {inst.problem_data.return_code})")
    sd = np.maximum(sd, 0.0)
    sd[boundary] = 0.0
    laws, crawl = [], []
    idx = np.flatnonzero(boundary)
    for a, b in zip(idx[:-1], idx[1:]):
        s = g[a:b + 1]
        v = sd[a:b + 1]
        dt = 2 * np.diff(s) / (v[:-1] + v[1:])
        if not np.all(np.isfinite(dt)):
            raise TimingError("TOPP-RA stopped inside a piece of the path")
        crawl += [a + i for i in np.flatnonzero((dt > 10 * np.median(dt)) & (dt > 0.2))]
        laws.append(PieceLaw(np.concatenate([[0.0], np.cumsum(dt)]), s, v))
    return laws, crawl
