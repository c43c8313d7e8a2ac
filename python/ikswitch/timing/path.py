"""The geometric path of a moving segment: cubic splines through its waypoints,
with a stop wherever the waypoints turn a corner.

The planner's waypoints are collision-checked configurations: the check points
of closed-chain tracking (each stage-1 edge is a rest-to-rest object path, so
the joint path turns a corner at every tree vertex and shortcut end) and the
free arm's transit (straight joint-space lines between RRT vertices, and the
retreat / approach along the tool axis). A C2 spline through a corner would
overshoot it, away from the checked configurations, so the path is split at
corners into *pieces*, each timed rest to rest (the paper's object paths also
stop at every vertex), and each piece is a cubic spline through its waypoints,
parametrised by chord length (joint-space arc length of all the path's joints).

* A corner is a waypoint where the path's direction, measured over chords of at
  least :data:`CORNER_WINDOW`, turns by more than :data:`CORNER_ANGLE` (the
  largest turn of a cluster).
* Between corners, waypoints closer than :data:`MIN_SPACING` to the last kept one
  are dropped (the tracker's last steps into a vertex are a fraction of a
  millimetre; splined through, the tracker's own residual, some 1e-5 rad, would
  become a large curvature).
* A piece whose spline strays (more than :data:`MAX_DEVIATION` from a waypoint,
  or from a chord's midpoint by more than the curvature at the chord's ends
  explains: ringing) gets one more stop, at its sharpest waypoint, and its two
  halves are fitted again.
"""

from __future__ import annotations

import numpy as np
from scipy.linalg import solve_banded

__all__ = ["CORNER_ANGLE", "CORNER_WINDOW", "JointPath", "MAX_DEVIATION", "MIN_SPACING"]

#: rad: a turn of the path's direction above this is a corner (a stop).
CORNER_ANGLE = 0.25
#: rad (joint-space arc length): the chords the turn is measured over.
CORNER_WINDOW = 0.01
#: rad: the least spacing of the waypoints a spline goes through.
MIN_SPACING = 0.005
#: rad: the largest distance (max over the joints) of a spline from the chord midpoints.
MAX_DEVIATION = 5e-4


def _turn_angles(P: np.ndarray, c: np.ndarray, window: float) -> np.ndarray:
    """At each waypoint, the angle between the chord from the last waypoint at least
    ``window`` before it and the chord to the first one at least ``window`` after it
    (0 where either does not exist)."""
    m = len(P)
    k = np.arange(m)
    prev = np.searchsorted(c, c - window, side="right") - 1
    nxt = np.searchsorted(c, c + window, side="left")
    ok = (prev >= 0) & (nxt < m) & (prev < k) & (nxt > k)
    ang = np.zeros(m)
    if ok.any():
        a = P[k[ok]] - P[prev[ok]]
        b = P[nxt[ok]] - P[k[ok]]
        norms = np.linalg.norm(a, axis=1) * np.linalg.norm(b, axis=1)
        cos = np.einsum("ij,ij->i", a, b) / np.where(norms > 0, norms, 1.0)
        ang[ok] = np.where(norms > 0, np.arccos(np.clip(cos, -1.0, 1.0)), 0.0)
    return ang


def _spline(x: np.ndarray, y: np.ndarray) -> np.ndarray:
    """Coefficients (4, m - 1, n) of the cubic spline through (x, y) (m points, not-a-knot
    ends; a line through 2 points, a parabola through 3), highest power first, each
    interval in its own variable x - x_i (scipy's PPoly layout). Written out, not
    scipy.interpolate.CubicSpline: the same equations without its input checks, which
    cost more than the solve for the short pieces of a path."""
    m = len(x)
    dx = np.diff(x)[:, None]
    slope = np.diff(y, axis=0) / dx
    if m == 2:
        d = np.repeat(slope, 2, axis=0)
    elif m == 3:
        # the parabola through the three points: its slopes at the points
        a = (slope[1] - slope[0]) / (x[2] - x[0])
        d = np.stack([slope[0] - a * dx[0, 0], slope[0] + a * dx[0, 0], slope[1] + a * dx[1, 0]])
    else:
        A = np.zeros((3, m))
        b = np.empty((m, y.shape[1]))
        A[1, 1:-1] = 2 * (dx[:-1, 0] + dx[1:, 0])
        A[0, 2:] = dx[:-1, 0]
        A[-1, :-2] = dx[1:, 0]
        b[1:-1] = 3 * (dx[1:] * slope[:-1] + dx[:-1] * slope[1:])
        d0 = x[2] - x[0]
        A[1, 0], A[0, 1] = dx[1, 0], d0
        b[0] = ((dx[0] + 2 * d0) * dx[1] * slope[0] + dx[0] ** 2 * slope[1]) / d0
        d1 = x[-1] - x[-3]
        A[1, -1], A[-1, -2] = dx[-2, 0], d1
        b[-1] = (dx[-1] ** 2 * slope[-2] + (2 * d1 + dx[-1]) * dx[-2] * slope[-1]) / d1
        d = solve_banded((1, 1), A, b, overwrite_ab=True, overwrite_b=True, check_finite=False)
    t = (d[:-1] + d[1:] - 2 * slope) / dx
    c = np.empty((4, m - 1, y.shape[1]))
    c[0] = t / dx
    c[1] = (slope - d[:-1]) / dx - t
    c[2] = d[:-1]
    c[3] = y[:-1]
    return c


def _horner(c, x0, i, s, order):
    """Value (order 0), first or second derivative of the cubic pieces c (4, M, n) with
    origins x0 (M,) on intervals i (k,) at s (k,)."""
    h = (s - x0[i])[:, None]
    c0, c1, c2, c3 = c[0, i], c[1, i], c[2, i], c[3, i]
    if order == 0:
        return ((c0 * h + c1) * h + c2) * h + c3
    if order == 1:
        return (3 * c0 * h + 2 * c1) * h + c2
    return 6 * c0 * h + 2 * c1


def _eval_local(x, c, s, order):
    i = np.clip(np.searchsorted(x, s, side="right") - 1, 0, len(x) - 2)
    return _horner(c, x, i, s, order)


class JointPath:
    """The path through waypoints ``W`` (m, n): pieces between stops, a cubic
    spline each, on the path parameter s in [0, length] (chord length).

    ``stops``: s of the piece boundaries (first 0, last ``length``);
    ``num_pieces``; the splines' breakpoints ``x`` (all pieces, in order) and
    coefficients ``coeffs`` (4, M, n) with ``first`` / ``last`` the range of
    intervals of each piece; :meth:`evaluate` gives q, q' or q'' on a given piece.
    ``length`` is 0 for a path without motion (then there is no piece)."""

    def __init__(self, W: np.ndarray):
        W = np.asarray(W, dtype=float)
        step = np.linalg.norm(np.diff(W, axis=0), axis=1)
        keep = np.concatenate([[True], step > 1e-12])
        P = W[keep]
        self.start, self.end = W[0].copy(), W[-1].copy()
        self.num_pieces = 0
        if len(P) < 2:
            self.length = 0.0
            self.stops = np.array([0.0])
            return
        c = np.concatenate([[0.0], np.cumsum(np.linalg.norm(np.diff(P, axis=0), axis=1))])
        ang = _turn_angles(P, c, CORNER_WINDOW)
        corners = []
        for j in np.argsort(-ang):
            if ang[j] <= CORNER_ANGLE:
                break
            if all(abs(c[j] - c[i]) >= CORNER_WINDOW for i in corners):
                corners.append(int(j))
        stops = sorted(set([0, len(P) - 1] + corners))
        self._P, self._c, self._ang = P, c, ang
        # Fit a spline per piece; a piece that strays gets a stop at its sharpest
        # waypoint, and only its two halves are fitted again.
        fitted = {}
        todo = list(zip(stops[:-1], stops[1:]))
        while todo:
            a, b = todo.pop()
            fit, bad = self._fit_piece(a, b)
            if bad is None:
                fitted[a] = fit
            else:
                todo += [(a, bad), (bad, b)]
        starts = sorted(fitted)
        xs = [fitted[a][0] for a in starts]
        self.coeffs = np.concatenate([fitted[a][1] for a in starts], axis=1)
        self.x = np.concatenate([x[:-1] for x in xs])      # origin of every interval
        counts = np.array([len(x) - 1 for x in xs])
        self.last = np.cumsum(counts) - 1
        self.first = self.last - counts + 1
        self.num_pieces = len(starts)
        self.length = float(c[-1])
        self.stops = c[starts + [len(P) - 1]]

    def _fit_piece(self, a, b):
        """The spline of waypoints a..b (those MIN_SPACING apart) as (breakpoints,
        coefficients), and None, or the index of a new stop if it strays: farther than
        MAX_DEVIATION from a waypoint, or from a chord's midpoint by more than the
        chord's own sagitta allows (the turns at its ends over 4 times its length: twice
        the sagitta of the arc through them)."""
        P, c, ang = self._P, self._c, self._ang
        # the first waypoint of every MIN_SPACING of arc length (and the piece's ends)
        inner = np.arange(a + 1, b)
        inner = inner[(c[inner] - c[a] >= MIN_SPACING) & (c[b] - c[inner] >= MIN_SPACING)]
        if len(inner):
            bins = np.floor((c[inner] - c[a]) / MIN_SPACING)
            inner = inner[np.concatenate([[True], np.diff(bins) > 0])]
        idx = np.concatenate([[a], inner, [b]])
        x = c[idx]
        coef = _spline(x, P[idx])
        if len(idx) <= 2:
            return (x, coef), None
        j = np.arange(a, b)
        h = c[j + 1] - c[j]
        mid = 0.5 * (c[j] + c[j + 1])
        dev_mid = np.abs(_eval_local(x, coef, mid, 0) - 0.5 * (P[j] + P[j + 1])).max(axis=1)
        allowed = MAX_DEVIATION + h * (ang[j] + ang[j + 1]) / 4
        dev_pts = np.abs(_eval_local(x, coef, c[a:b + 1], 0) - P[a:b + 1]).max(axis=1)
        if np.all(dev_mid <= allowed) and np.all(dev_pts <= MAX_DEVIATION):
            return (x, coef), None
        inner = np.arange(a + 1, b)
        inner = inner[(c[inner] - c[a] >= CORNER_WINDOW / 2) & (c[b] - c[inner] >= CORNER_WINDOW / 2)]
        if len(inner) == 0:
            inner = np.arange(a + 1, b)
        return (x, coef), int(inner[np.argmax(ang[inner])])

    def piece_of(self, s: np.ndarray) -> np.ndarray:
        """The piece of each s (at a stop: the piece that starts there, the last at the end)."""
        return np.clip(np.searchsorted(self.stops, s, side="right") - 1, 0, max(0, self.num_pieces - 1))

    def intervals(self, s: np.ndarray, pieces: np.ndarray) -> np.ndarray:
        """The spline interval of each s on its given piece."""
        i = np.searchsorted(self.x, s, side="right") - 1
        return np.clip(i, self.first[pieces], self.last[pieces])

    def evaluate_all(self, s: np.ndarray, pieces: np.ndarray) -> tuple:
        """(q, q', q'') at s, each s on its given piece."""
        s = np.asarray(s, dtype=float)
        if not self.num_pieces:
            q = np.empty((len(s), len(self.start)))
            q[:] = self.start
            return q, np.zeros_like(q), np.zeros_like(q)
        i = self.intervals(s, np.minimum(pieces, self.num_pieces - 1))
        h = (s - self.x[i])[:, None]
        c0, c1, c2, c3 = self.coeffs[0, i], self.coeffs[1, i], self.coeffs[2, i], self.coeffs[3, i]
        return ((c0 * h + c1) * h + c2) * h + c3, (3 * c0 * h + 2 * c1) * h + c2, 6 * c0 * h + 2 * c1

    def evaluate(self, s: np.ndarray, pieces: np.ndarray, order: int = 0) -> np.ndarray:
        """q(s) (order 0), q'(s) or q''(s) (k, n) with each s on its given piece."""
        s = np.asarray(s, dtype=float)
        if not self.num_pieces:
            out = np.empty((len(s), len(self.start)))
            out[:] = self.start if order == 0 else 0.0
            return out
        pieces = np.minimum(pieces, self.num_pieces - 1)
        return _horner(self.coeffs, self.x, self.intervals(s, pieces), s, order)

    def curvature_at_breakpoints(self) -> tuple:
        """q'' at the start and at the end of every spline interval ((M, n) each)."""
        h = np.diff(np.concatenate([self.x, [self.length]]))
        # the end of the last interval of each piece is that piece's stop, not the next origin
        ends = np.empty(len(self.x))
        ends[:-1] = self.x[1:]
        ends[self.last] = self.stops[1:]
        h = ends - self.x
        return 2 * self.coeffs[1], 6 * self.coeffs[0] * h[:, None] + 2 * self.coeffs[1]
