"""The closed chain: every holding arm's TCP against ``object_pose @ grasp``
(forward kinematics of the validator's own PyBullet models), and the object
pose a transfer implies between its points."""

from __future__ import annotations

import numpy as np

from .report import small

__all__ = ["POSITION_TOLERANCE", "ROTATION_TOLERANCE", "check_grasps", "implied_object_poses", "residuals", "runs"]

POSITION_TOLERANCE = 1e-4      # m
ROTATION_TOLERANCE = 1e-3      # rad


def rotation_angles(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Geodesic angles between stacks of rotations (k, 3, 3)."""
    Rr = np.swapaxes(Ra, -1, -2) @ Rb
    v = np.stack([Rr[..., 2, 1] - Rr[..., 1, 2], Rr[..., 0, 2] - Rr[..., 2, 0], Rr[..., 1, 0] - Rr[..., 0, 1]], -1)
    return np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(Rr, axis1=-2, axis2=-1) - 1.0))


def residuals(A: np.ndarray, B: np.ndarray) -> tuple:
    """(translation (k,), rotation (k,)) between two stacks of poses."""
    return np.linalg.norm(A[:, :3, 3] - B[:, :3, 3], axis=1), rotation_angles(A[:, :3, :3], B[:, :3, :3])


def runs(mask: np.ndarray):
    """(start, stop) of each run of True in a boolean array."""
    m = np.concatenate([[False], np.asarray(mask, dtype=bool), [False]])
    edges = np.flatnonzero(m[1:] != m[:-1])
    return list(zip(edges[::2], edges[1::2]))


def implied_object_poses(tcp: np.ndarray, grasp) -> np.ndarray:
    """Object poses (k, 4, 4) held by a TCP at poses ``tcp`` with ``grasp`` (object -> TCP)."""
    return tcp @ np.linalg.inv(np.asarray(grasp, dtype=float))


def check_grasps(task, tcps: dict, poses: np.ndarray, label, fails, checks, verb="does not hold its grasp",
                 against="object_pose @ grasp", group=True) -> None:
    """Each arm i of ``tcps`` (its TCP poses (k, 4, 4) at the samples) against
    ``poses @ grasp_i``; one failure per run of samples out of tolerance, at its
    worst sample (``label(k)`` names it), or with ``group=False`` one per sample."""
    for i, F in tcps.items():
        D = poses @ np.asarray(task.grasps[i], dtype=float)
        dp, dr = residuals(F, D)
        checks["max_position_residual"] = max(checks["max_position_residual"], float(dp.max(initial=0.0)))
        checks["max_rotation_residual"] = max(checks["max_rotation_residual"], float(dr.max(initial=0.0)))
        bad = (dp > POSITION_TOLERANCE) | (dr > ROTATION_TOLERANCE)
        for a, b in (runs(bad) if group else [(k, k + 1) for k in np.flatnonzero(bad)]):
            k = a + int(np.argmax(dp[a:b] / POSITION_TOLERANCE + dr[a:b] / ROTATION_TOLERANCE))
            fails.add("grasp", f"{label(k)}: arm {task.arms[i].name!r} {verb}: fk(q) is {small(dp[k])} m and "
                               f"{small(dr[k])} rad from {against} (tolerance {POSITION_TOLERANCE:g} m, "
                               f"{ROTATION_TOLERANCE:g} rad)" + ("" if b - a == 1 else f"; {b - a} samples from "
                                                                f"{label(a, short=True)} to {label(b - 1, short=True)}"))
