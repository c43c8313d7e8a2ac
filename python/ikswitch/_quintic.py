"""Quintic interpolation of trajectory knots, and geodesic interpolation of poses.

Between two knots (t0, p0, v0, a0) and (t1, p1, v1, a1) a joint follows the
quintic polynomial that matches position, velocity and acceleration at both
ends: what ROS's joint_trajectory_controller does when every point of a
``trajectory_msgs/JointTrajectory`` carries positions, velocities and
accelerations. With h = t1 - t0 and tau = t - t0,

    p(tau) = c0 + c1 tau + c2 tau^2 + c3 tau^3 + c4 tau^4 + c5 tau^5,
    c0 = p0, c1 = v0, c2 = a0 / 2,
    c3 = (20 dp - (8 v1 + 12 v0) h - (3 a0 - a1) h^2) / (2 h^3),
    c4 = (-30 dp + (14 v1 + 16 v0) h + (3 a0 - 2 a1) h^2) / (2 h^4),
    c5 = (12 dp - 6 (v1 + v0) h - (a0 - a1) h^2) / (2 h^5),      dp = p1 - p0.

Used by :meth:`ikswitch.Plan.sample`, the export (:mod:`ikswitch.export`) and
the simulation, so that all three play the same trajectory.
"""

from __future__ import annotations

import numpy as np

__all__ = ["evaluate", "interpolate_poses", "pose_curve"]


def evaluate(times: np.ndarray, p: np.ndarray, v: np.ndarray, a: np.ndarray, t) -> tuple:
    """Positions, velocities and accelerations at the query times ``t`` ((k,) or a
    scalar) of the quintic through the knots ``times`` (m,) with ``p``, ``v``,
    ``a`` (m, n). Queries outside [times[0], times[-1]] are clamped to the ends.
    Returns three (k, n) arrays (or (n,) for a scalar ``t``) and the interval
    index of each query."""
    scalar = np.ndim(t) == 0
    tq = np.atleast_1d(np.asarray(t, dtype=float))
    tq = np.clip(tq, times[0], times[-1])
    j = np.clip(np.searchsorted(times, tq, side="right") - 1, 0, len(times) - 2)
    h = (times[j + 1] - times[j])[:, None]
    tau = (tq - times[j])[:, None]
    p0, v0, a0, p1, v1, a1 = p[j], v[j], a[j], p[j + 1], v[j + 1], a[j + 1]
    dp = p1 - p0
    c3 = (20 * dp - (8 * v1 + 12 * v0) * h - (3 * a0 - a1) * h * h) / (2 * h ** 3)
    c4 = (-30 * dp + (14 * v1 + 16 * v0) * h + (3 * a0 - 2 * a1) * h * h) / (2 * h ** 4)
    c5 = (12 * dp - 6 * (v1 + v0) * h - (a0 - a1) * h * h) / (2 * h ** 5)
    pos = p0 + tau * (v0 + tau * (0.5 * a0 + tau * (c3 + tau * (c4 + tau * c5))))
    vel = v0 + tau * (a0 + tau * (3 * c3 + tau * (4 * c4 + tau * 5 * c5)))
    acc = a0 + tau * (6 * c3 + tau * (12 * c4 + tau * 20 * c5))
    if scalar:
        return pos[0], vel[0], acc[0], int(j[0])
    return pos, vel, acc, j


def _log_so3(R: np.ndarray) -> np.ndarray:
    """Rotation vectors of a stack of rotations (k, 3, 3)."""
    w = np.stack([R[:, 2, 1] - R[:, 1, 2], R[:, 0, 2] - R[:, 2, 0], R[:, 1, 0] - R[:, 0, 1]], axis=1)
    s = 0.5 * np.linalg.norm(w, axis=1)
    c = 0.5 * (np.trace(R, axis1=1, axis2=2) - 1.0)
    th = np.arctan2(s, c)
    out = np.empty_like(w)
    small = s < 1e-7
    big = ~small
    out[big] = w[big] * (th[big] / (2 * s[big]))[:, None]
    # near 0: w / 2; near pi (s small but c < 0): from the symmetric part
    near0 = small & (c > 0)
    out[near0] = 0.5 * w[near0]
    nearpi = small & (c <= 0)
    for k in np.flatnonzero(nearpi):
        B = 0.5 * (R[k] + np.eye(3))
        axis = B[np.argmax(np.diag(B))]
        axis = axis / np.linalg.norm(axis)
        out[k] = np.pi * axis
    return out


def _exp_so3(w: np.ndarray) -> np.ndarray:
    """Rotations (k, 3, 3) of rotation vectors (k, 3) (Rodrigues)."""
    th = np.linalg.norm(w, axis=1)
    K = np.zeros((len(w), 3, 3))
    K[:, 0, 1], K[:, 0, 2], K[:, 1, 2] = -w[:, 2], w[:, 1], -w[:, 0]
    K[:, 1, 0], K[:, 2, 0], K[:, 2, 1] = w[:, 2], -w[:, 1], w[:, 0]
    with np.errstate(invalid="ignore", divide="ignore"):
        a = np.where(th > 1e-9, np.sin(th) / th, 1.0 - th * th / 6)
        b = np.where(th > 1e-9, (1 - np.cos(th)) / (th * th), 0.5 - th * th / 24)
    return np.eye(3)[None] + a[:, None, None] * K + b[:, None, None] * (K @ K)


def interpolate_poses(A: np.ndarray, B: np.ndarray, s: np.ndarray) -> np.ndarray:
    """Poses between stacks A and B (k, 4, 4) at fractions s (k,): rotation along
    the geodesic, translation on the straight line."""
    R = np.swapaxes(A[:, :3, :3], 1, 2) @ B[:, :3, :3]
    out = np.zeros_like(A)
    out[:, :3, :3] = A[:, :3, :3] @ _exp_so3(_log_so3(R) * s[:, None])
    out[:, :3, 3] = A[:, :3, 3] + s[:, None] * (B[:, :3, 3] - A[:, :3, 3])
    out[:, 3, 3] = 1.0
    return out


def pose_curve(times: np.ndarray, poses: np.ndarray, t) -> np.ndarray:
    """Poses (k, 4, 4) at the times ``t`` (k,) (clamped to the knots) on the cubic
    through the four knots around each: Lagrange interpolation in time of the
    translations and of the rotation vectors relative to the interval's first knot
    (log(R_j^T R_i), i = j-1 .. j+2, clamped at the ends), then mapped back. Exact
    at the knots; for knots 10-20 ms apart on a smooth motion its error is far below
    a micrometre, where the geodesic between two knots (linear in time) errs by
    a h^2 / 8 (some 1e-5 m at 1 m/s^2 and 10 ms)."""
    tq = np.clip(np.atleast_1d(np.asarray(t, dtype=float)), times[0], times[-1])
    m = len(times)
    j = np.clip(np.searchsorted(times, tq, side="right") - 1, 0, m - 2)
    if m < 4:
        frac = (tq - times[j]) / (times[j + 1] - times[j])
        return interpolate_poses(poses[j], poses[j + 1], frac)
    i0 = np.clip(j - 1, 0, m - 4)
    idx = i0[:, None] + np.arange(4)[None, :]           # (k, 4) knots of each cubic
    tk = times[idx]
    # Lagrange weights of the 4 knots at tq
    w = np.ones((len(tq), 4))
    for a in range(4):
        for b in range(4):
            if a != b:
                w[:, a] *= (tq - tk[:, b]) / (tk[:, a] - tk[:, b])
    p = np.einsum("ka,kad->kd", w, poses[idx][:, :, :3, 3])
    Rj = poses[j][:, :3, :3]
    RjT = np.swapaxes(Rj, 1, 2)
    rel = RjT[:, None] @ poses[idx][:, :, :3, :3]      # (k, 4, 3, 3)
    r = _log_so3(rel.reshape(-1, 3, 3)).reshape(len(tq), 4, 3)
    R = Rj @ _exp_so3(np.einsum("ka,kad->kd", w, r))
    out = np.zeros((len(tq), 4, 4))
    out[:, :3, :3] = R
    out[:, :3, 3] = p
    out[:, 3, 3] = 1.0
    return out
