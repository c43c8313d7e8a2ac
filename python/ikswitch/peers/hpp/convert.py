"""HPP's solution path as an ikswitch :class:`~ikswitch.plan.Plan`.

The worker hands back HPP's path as *pieces*: the densely sampled
configurations of each edge of the constraint graph, labelled with the state
that contains the edge (:mod:`.worker`). The state says who holds the object:

* the state in which every arm grasps the object: a closed-chain **transfer**;
* the state in which only arm ``a`` grasps it (and the object rests on a
  support, the graph requires it): the other arm is free: a **transit** of
  that arm, after its **release** and before its **regrasp**.

So the grasp-state sequence gives the plan's segments::

    transfer, release(b), transit(b), regrasp(b), transfer, ...

A transfer of no length between two transits (HPP's preplacement waypoints
crossed down and up again in one place) is dropped: the two switches then
follow each other, as the plan format allows.

HPP's configurations satisfy the constraints to its error threshold, not
exactly. In a release, transit and regrasp of arm ``b`` the object and the
other arms must be still (the validator checks it to 1e-6 / 1e-9): where they
moved by at most :data:`SNAP_TOLERANCE`, they are held at their values at the
release, and the first configuration of the next transfer is the regrasp's.
The largest change this makes to a joint or the object position is
``stats["hpp_snap"]`` (a few times the error threshold). A larger motion is
HPP's own and stays in the plan, for the validator to report.

Timing: each segment is timed rest to rest on its own (:func:`rest_to_rest_times`),
a placeholder until the project's timing stage times HPP's plans too; the plan's
``stats["timing"]`` says so.
"""

from __future__ import annotations

import math

import numpy as np

from ...plan import Plan, Segment
from .hpp_model import xyzquat_to_pose

__all__ = ["pieces_to_segments", "plan_from_pieces", "rest_to_rest_times", "xyzquat_to_pose", "TIMING"]

TIMING = "rest-to-rest per segment (quintic time scaling along the sampled path; provisional)"

# The largest motion (rad, m) of a body that should be still that is taken for
# HPP's projection error and removed; more is a motion of HPP's plan.
SNAP_TOLERANCE = 1e-3

# How much slower than the limits the rest-to-rest timing goes (finite-difference
# speeds and accelerations stay this far under them).
TIMING_MARGIN = 1.01


def _mode(state: str, state_names: dict, arm_names: list):
    """None for the state in which every arm holds the object; else the index of
    the free arm (the one state where exactly that arm does not hold it)."""
    if state == state_names["both"]:
        return None
    holders = [i for i, a in enumerate(arm_names) if state == state_names.get(a)]
    if len(holders) == 1 and len(arm_names) == 2:
        return 1 - holders[0]
    raise ValueError(f"HPP path in state {state!r}, which is neither the two-arm grasp nor a one-arm grasp on a "
                     f"support ({', '.join(repr(v) for v in state_names.values())})")


def pieces_to_segments(pieces, state_names: dict, arm_names: list, arm_slices, object_slice):
    """The untimed segments of HPP's pieces: a list of dicts ``kind``, ``arm``,
    ``joints`` (one (m, n) array per arm), ``object_poses`` (m, 4, 4), and the
    largest change made to hold the still bodies exactly still (see the module)."""
    runs = []          # (mode, configs) with consecutive pieces of one mode merged
    for p in pieces:
        mode = _mode(p["state"], state_names, arm_names)
        q = np.asarray(p["configs"], dtype=float)
        if q.ndim != 2 or len(q) == 0:
            raise ValueError("an HPP piece without configurations")
        if runs and runs[-1][0] == mode:
            runs[-1] = (mode, np.vstack([runs[-1][1], q[1:]]))
        else:
            runs.append((mode, q))
    if not runs:
        raise ValueError("HPP returned an empty path")
    arm_sl = [slice(a, b) for a, b in arm_slices] if not isinstance(arm_slices[0], slice) else list(arm_slices)
    obj_sl = object_slice if isinstance(object_slice, slice) else slice(*object_slice)

    def split(Q):
        return [Q[:, s].copy() for s in arm_sl], np.array([xyzquat_to_pose(row[obj_sl]) for row in Q])

    segments = []
    snap = 0.0
    pending_start = None   # the configuration the next transfer must start from (after a regrasp)
    for k, (mode, Q) in enumerate(runs):
        joints, poses = split(Q)
        if mode is None:
            if pending_start is not None:
                pj, pp = pending_start
                change = max(max(float(np.abs(j[0] - p).max()) for j, p in zip(joints, pj)),
                             float(np.abs(poses[0][:3, 3] - pp[:3, 3]).max()))
                if change <= SNAP_TOLERANCE:
                    snap = max(snap, change)
                    for j, p in zip(joints, pj):
                        j[0] = p
                    poses[0] = pp
                pending_start = None
            moved = len(Q) > 1 and (max(float(np.abs(np.diff(j, axis=0)).max()) for j in joints) > 0
                                    or float(np.abs(np.diff(poses, axis=0)).max()) > 0)
            if not moved and 0 < k < len(runs) - 1:
                continue    # a transfer of no length between two switches
            segments.append({"kind": "transfer", "arm": None, "joints": joints, "object_poses": poses})
            continue
        a = mode
        if segments and segments[-1]["kind"] == "transfer":
            ref_j = [j[-1].copy() for j in segments[-1]["joints"]]
            ref_p = segments[-1]["object_poses"][-1].copy()
        elif segments:   # straight after another switch: where its regrasp left the bodies
            ref_j = [j[-1].copy() for j in segments[-1]["joints"]]
            ref_p = segments[-1]["object_poses"][-1].copy()
        else:
            ref_j = [j[0].copy() for j in joints]
            ref_p = poses[0].copy()
        # the free arm starts where it is at the release; everything else is held still
        # (when its motion is HPP's projection error, see the module)
        def still(change, assign):
            nonlocal snap
            if change <= SNAP_TOLERANCE:
                snap = max(snap, change)
                assign()

        still(float(np.abs(joints[a][0] - ref_j[a]).max()), lambda: joints[a].__setitem__(0, ref_j[a]))
        for i, j in enumerate(joints):
            if i != a:
                still(float(np.abs(j - ref_j[i]).max()), lambda j=j, i=i: j.__setitem__(slice(None), ref_j[i]))
        still(float(np.abs(poses[:, :3, 3] - ref_p[:3, 3]).max()), lambda: poses.__setitem__(slice(None), ref_p))
        one = lambda idx: ([j[idx:idx + 1].copy() for j in joints], poses[idx:idx + 1].copy())  # noqa: E731
        rj, rp = one(0)
        segments.append({"kind": "release", "arm": a, "joints": rj, "object_poses": rp})
        segments.append({"kind": "transit", "arm": a, "joints": joints, "object_poses": poses})
        gj, gp = one(len(Q) - 1)
        segments.append({"kind": "regrasp", "arm": a, "joints": gj, "object_poses": gp})
        pending_start = ([j[0] for j in gj], gp[0])
    return segments, snap


def rest_to_rest_times(joints, velocity_limits, acceleration_limits, margin: float = TIMING_MARGIN) -> np.ndarray:
    """Times of the samples of one segment, rest to rest: the samples are
    passed along their joint-space arc length with a quintic time scaling
    (zero speed and acceleration at both ends), slowed down as a whole until
    the finite-difference joint speeds and accelerations at the samples are
    within ``1 / margin`` of the limits. ``joints``: one (m, n_i) array per arm.

    A hand-written stand-in (a time scaling of the path as sampled) until the
    project's timing stage takes HPP's plans."""
    Q = np.hstack([np.asarray(j, dtype=float) for j in joints])
    m = len(Q)
    if m < 2:
        return np.zeros(m)
    vmax = np.concatenate([np.asarray(v, dtype=float) for v in velocity_limits])
    amax = np.concatenate([np.asarray(a, dtype=float) for a in acceleration_limits])
    step = np.linalg.norm(np.diff(Q, axis=0), axis=1)
    total = float(step.sum())
    if total <= 0:
        return np.linspace(0.0, 1e-3, m)  # a still segment: any strictly increasing times
    u = np.concatenate([[0.0], np.cumsum(step)]) / total
    # invert the quintic smoothstep s(tau) = 10 tau^3 - 15 tau^4 + 6 tau^5 on a fine table
    tau_tab = np.linspace(0.0, 1.0, 20001)
    s_tab = tau_tab ** 3 * (10 - 15 * tau_tab + 6 * tau_tab ** 2)
    tau = np.interp(u, s_tab, tau_tab)
    # strictly increasing times even for repeated samples
    tau = np.maximum.accumulate(tau)
    for k in range(1, m):
        if tau[k] <= tau[k - 1]:
            tau[k] = tau[k - 1] + 1e-12
    dt = np.diff(tau)
    v = np.diff(Q, axis=0) / dt[:, None]
    ratio_v = float(np.max(np.abs(v) / vmax)) if len(v) else 0.0
    ratio_a = 0.0
    if m > 2:
        a = (v[1:] - v[:-1]) / (0.5 * (tau[2:] - tau[:-2]))[:, None]
        ratio_a = float(np.max(np.abs(a) / amax))
    T = margin * max(ratio_v, math.sqrt(ratio_a), 1e-9)
    return tau * T


def plan_from_pieces(task, pieces, state_names: dict, arm_slices, object_slice, stats=None) -> Plan:
    """The timed :class:`Plan` of HPP's pieces for ``task`` (see the module)."""
    arms = task.make_arms()
    segs, snap = pieces_to_segments(pieces, state_names, task.arm_names, arm_slices, object_slice)
    vel = [np.asarray(a.velocity_limits) for a in arms]
    acc = [np.asarray(a.acceleration_limits) for a in arms]
    out = []
    for s in segs:
        if s["kind"] in ("release", "regrasp"):
            times = np.zeros(1)
        elif s["kind"] == "transit":
            i = s["arm"]
            times = rest_to_rest_times([s["joints"][i]], [vel[i]], [acc[i]])
        else:
            times = rest_to_rest_times(s["joints"], vel, acc)
        out.append(Segment(s["kind"], s["arm"], s["object_poses"], s["joints"], times))
    st = dict(stats or {})
    st["hpp_snap"] = snap
    st["timing"] = TIMING
    return Plan(out, task=task.name, stats=st)
