"""Joint limits, velocity and acceleration limits on the samples of a segment,
rest at its ends, and the arms that must stay still."""

from __future__ import annotations

import numpy as np

from .grasps import runs

__all__ = ["LIMIT_SLACK", "REST_TOLERANCE", "RATE_SLACK", "STILL_TOLERANCE", "check_limits", "check_rest",
           "check_still"]

LIMIT_SLACK = 1e-9         # rad (m): joint limits
RATE_SLACK = 1e-6          # relative: velocity and acceleration limits
REST_TOLERANCE = 1e-6      # rad/s, rad/s^2: a segment starts and ends at rest
STILL_TOLERANCE = 1e-9     # rad: an arm that must not move


def _report(fails, kind, label, arm, joint, values, limit, unit, what, bad, worst) -> None:
    for a, b in runs(bad):
        k = a + int(np.argmax(worst[a:b]))
        span = "" if b - a == 1 else f" (from {label(a, short=True)} to {label(b - 1, short=True)})"
        fails.add(kind, f"{label(k)}: arm {arm!r} joint {joint!r} {what} {values[k]:.6g} {unit} {limit(k)}{span}")


def check_limits(arm, Q, V, A, vmax, amax, label, fails, checks) -> None:
    """Positions Q, velocities V, accelerations A (k, n) of one arm's samples
    against its limits (``vmax``, ``amax`` already scaled)."""
    for j, name in enumerate(arm.joint_names):
        lo, hi = arm.lower[j], arm.upper[j]
        q = Q[:, j]
        out = (q < lo - LIMIT_SLACK) | (q > hi + LIMIT_SLACK)
        _report(fails, "joint limit", label, arm.name, name, q, lambda k: f"is outside its limits [{lo:.6g}, {hi:.6g}]",
                "rad", "=", out, np.maximum(lo - q, q - hi))
        ratio = np.abs(V[:, j]) / vmax[j]
        checks["max_joint_speed_ratio"] = max(checks["max_joint_speed_ratio"], float(ratio.max(initial=0.0)))
        _report(fails, "velocity", label, arm.name, name, np.abs(V[:, j]),
                lambda k: f"is above its limit {vmax[j]:.4g} rad/s", "rad/s", "moves at", ratio > 1.0 + RATE_SLACK,
                ratio)
        if np.isfinite(amax[j]):
            ratio = np.abs(A[:, j]) / amax[j]
            checks["max_joint_acceleration_ratio"] = max(checks["max_joint_acceleration_ratio"],
                                                         float(ratio.max(initial=0.0)))
            _report(fails, "acceleration", label, arm.name, name, np.abs(A[:, j]),
                    lambda k: f"is above its limit {amax[j]:.4g} rad/s^2", "rad/s^2", "accelerates at",
                    ratio > 1.0 + RATE_SLACK, ratio)


def check_rest(arm, V, A, ends, fails) -> None:
    """The velocities and accelerations (m, n) of one arm's points are 0 at the
    segment's first and last point; ``ends`` = (label of the first, of the last)."""
    for row, where in ((0, ends[0]), (-1, ends[1])):
        for what, X, unit in (("velocity", V, "rad/s"), ("acceleration", A, "rad/s^2")):
            j = int(np.argmax(np.abs(X[row])))
            if abs(X[row, j]) > REST_TOLERANCE:
                fails.add("rest", f"{where}: arm {arm.name!r} joint {arm.joint_names[j]!r} {what} {X[row, j]:.6g} "
                                  f"{unit}; every segment starts and ends at rest (tolerance {REST_TOLERANCE:g})")


def check_still(arm, Q, label, why, fails) -> None:
    """The arm's sampled joints (k, n) stay at their first values."""
    g = np.abs(Q - Q[0]).max(axis=1)
    for a, b in runs(g > STILL_TOLERANCE):
        k = a + int(np.argmax(g[a:b]))
        fails.add("still", f"{label(k)}: arm {arm.name!r} moves {why} ({g[k]:.3g} rad from the segment's first "
                           f"configuration; tolerance {STILL_TOLERANCE:g})")
