"""The trajectory between the points of a plan segment, as plan format v2 defines
it, and the uniform time grid the validator checks it on.

Between two consecutive points every joint follows the quintic polynomial that
matches position, velocity and acceleration at both points (what ROS's
joint_trajectory_controller does with points that carry all three). Written
here rather than taken from :mod:`ikswitch.plan_format`, so that the validator reads
the file format, not the planner's code; and by hand rather than with
``scipy.interpolate.BPoly.from_derivatives`` (which builds the same polynomials
and is what the tests compare against) because that builds them point by point
in Python, about ten times slower on plans of thousands of points.
"""

from __future__ import annotations

import numpy as np

__all__ = ["Quintic", "grid"]


class Quintic:
    """The piecewise quintic of one arm's joints over one segment: knot times
    ``t`` (m,), positions ``P``, velocities ``V``, accelerations ``A`` (m, n)."""

    def __init__(self, t, P, V, A):
        t = np.asarray(t, dtype=float)
        P, V, A = (np.asarray(x, dtype=float) for x in (P, V, A))
        self.t = t
        h = np.diff(t)[:, None]
        d = P[1:] - P[:-1]
        v0, v1, a0, a1 = V[:-1] * h, V[1:] * h, A[:-1] * h * h, A[1:] * h * h
        # Coefficients of p(s) = sum c_k s^k, s = (t - t_j) / h in [0, 1]: the
        # solution of p, p', p'' given at s = 0 and s = 1 (times h, h^2).
        self.c = np.stack([P[:-1], v0, 0.5 * a0,
                           10 * d - 6 * v0 - 4 * v1 - 1.5 * a0 + 0.5 * a1,
                           -15 * d + 8 * v0 + 7 * v1 + 1.5 * a0 - a1,
                           6 * d - 3 * v0 - 3 * v1 - 0.5 * a0 + 0.5 * a1], axis=1)   # (m-1, 6, n)
        self.h = h[:, 0]

    def __call__(self, ts) -> tuple:
        """Positions, velocities and accelerations (k, n) at the times ``ts`` (k,),
        which lie within the knots (clamped to them)."""
        ts = np.asarray(ts, dtype=float)
        j = np.clip(np.searchsorted(self.t, ts, side="right") - 1, 0, len(self.h) - 1)
        h = self.h[j][:, None]
        s = np.clip((ts - self.t[j]) / self.h[j], 0.0, 1.0)[:, None]
        c = self.c[j]
        q = c[:, 0] + s * (c[:, 1] + s * (c[:, 2] + s * (c[:, 3] + s * (c[:, 4] + s * c[:, 5]))))
        v = c[:, 1] + s * (2 * c[:, 2] + s * (3 * c[:, 3] + s * (4 * c[:, 4] + s * 5 * c[:, 5])))
        a = 2 * c[:, 2] + s * (6 * c[:, 3] + s * (12 * c[:, 4] + s * 20 * c[:, 5]))
        return q, v / h, a / (h * h)


def grid(knots, step: float) -> np.ndarray:
    """The sample times of a segment: 0, step, 2 step, ... up to its end, the end
    itself, and every knot (so that each point is checked as given too)."""
    knots = np.asarray(knots, dtype=float)
    end = float(knots[-1])
    n = int(np.floor(end / step + 1e-9))
    ts = np.concatenate([np.arange(n + 1) * step, knots])
    ts = np.unique(ts[ts <= end])
    # merge samples closer than a nanosecond (a knot on the grid)
    keep = np.concatenate([[True], np.diff(ts) > 1e-9])
    return ts[keep]
