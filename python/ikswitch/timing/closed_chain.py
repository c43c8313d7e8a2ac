"""The closed chain at every knot of a transfer: the followers re-solved on the
leader's object pose, with the velocities and accelerations that keep them there.

The leader (:data:`LEADER`, arm 0) follows its spline exactly; the object is
where the leader's hand holds it, T_obj = fk_L(q_L) G_L^-1; each follower f is
re-solved (Newton steps from its spline's value, to 1e-12) to hold it at
T_obj G_f, and its velocity and acceleration follow from the leader's hand
motion carried rigidly over to its own hand (C++:
``ikswitch::followLeader``, ``ClosedChainSystem.follow_leader``; see its header
for the formulas). Called with path derivatives instead of time derivatives
(ds/dt = 1, d2s/dt2 = 0) it gives the followers' exact q'(s) and q''(s), which
TOPP-RA's constraints use.
"""

from __future__ import annotations

import numpy as np

__all__ = ["LEADER", "follow_leader", "object_twist"]

#: The arm whose joints the timed path follows exactly in a transfer.
LEADER = 0


def follow_leader(system, q: list, qd: list, qdd: list) -> tuple:
    """Every arm's joints, velocities and accelerations (lists of (k, n_i) arrays) with
    the followers on the leader's closed chain, the object poses (k, 4, 4), the object's
    velocity (k, 6: linear of its frame's origin, then angular) and the largest remaining
    hand pose error. ``q`` per arm: the followers' values start the Newton steps;
    ``qd``, ``qdd``: only the leader's are read."""
    d = system.follow_leader(LEADER, [np.ascontiguousarray(x) for x in q], np.ascontiguousarray(qd[LEADER]),
                             np.ascontiguousarray(qdd[LEADER]))
    return d["q"], d["qd"], d["qdd"], d["object_poses"], d["object_velocity"], float(d["residual"])


def object_twist(arm, grasp, q, qd) -> np.ndarray:
    """The object's velocity (k, 6: linear of its frame's origin, then angular) when
    ``arm`` holds it with ``grasp`` (object -> TCP) and moves with q, qd (k, n)."""
    T = arm.fk_batch(q)
    V = np.einsum("kij,kj->ki", arm.jacobian_batch(q), qd)
    p_obj = T[:, :3, 3] - np.einsum("kij,j->ki", T[:, :3, :3] @ np.asarray(grasp)[:3, :3].T, np.asarray(grasp)[:3, 3])
    w = V[:, 3:]
    return np.concatenate([V[:, :3] + np.cross(w, p_obj - T[:, :3, 3]), w], axis=1)
