"""HPP's solution path as an ikswitch :class:`~ikswitch.plan_format.Plan`.

The worker hands back HPP's path as *pieces*: the densely sampled
configurations of each edge of the constraint graph, labelled with the state
that contains the edge (:mod:`.worker`). The state says who holds the object:

* the state in which every arm grasps the object: a closed-chain **transfer**;
* the state in which only arm ``a`` grasps it (and the object rests on a
  support, the graph requires it): the other arm is free: a **transit** of
  that arm, after its **release** and before its **grasp**.

So the grasp-state sequence gives the plan's segments::

    transfer, release(b), transit(b), grasp(b), transfer, ...

A transfer of no length between two transits (HPP's preplacement waypoints
crossed down and up again in one place) is dropped: the two switches then
follow each other, as the plan format allows.

HPP's configurations satisfy the constraints to its error threshold, not
exactly. In a release, transit and grasp of arm ``b`` the object and the
other arms must be still (the validator checks it to 1e-6 / 1e-9): where they
moved by at most :data:`SNAP_TOLERANCE`, they are held at their values at the
release, and the first configuration of the next transfer is the grasp's.
The largest change this makes to a joint or the object position is
``stats["hpp_snap"]`` (a few times the error threshold). A larger motion is
HPP's own, and not a transit: the timing stage refuses it (ValueError).

Timing: the segments, sampled densely from HPP's path, are a geometric plan
that the project's timing stage times like the IK-switch planner's
(:func:`ikswitch.timing.time_plan`: TOPP-RA along the sampled path within the
task's scaled limits, the followers of a transfer re-solved on the leader's
closed chain at every knot, timed gripper actions).
"""

from __future__ import annotations

import numpy as np

from ...plan_format import Plan
from ...timing import time_plan
from .hpp_model import xyzquat_to_pose

__all__ = ["pieces_to_segments", "plan_from_pieces", "xyzquat_to_pose", "TIMING"]

TIMING = ("the timing stage's, as for the IK-switch planner (ikswitch.timing: TOPP-RA along the sampled path, the "
          "closed chain re-solved at every knot)")

# The largest motion (rad, m) of a body that should be still that is taken for
# HPP's projection error and removed; more is a motion of HPP's plan.
SNAP_TOLERANCE = 1e-3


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
    pending_start = None   # the configuration the next transfer must start from (after an IK switch)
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
        elif segments:   # straight after another switch: where its grasp left the bodies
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
        segments.append({"kind": "grasp", "arm": a, "joints": gj, "object_poses": gp})
        pending_start = ([j[0] for j in gj], gp[0])
    return segments, snap


def plan_from_pieces(task, pieces, state_names: dict, arm_slices, object_slice, stats=None, timing=None) -> Plan:
    """The timed :class:`Plan` (format v2) of HPP's pieces for ``task`` (see the
    module): their segments timed by :func:`ikswitch.timing.time_plan` with the
    :class:`~ikswitch.timing.TimingParameters` ``timing`` (default: the task's).
    Raises ValueError for a path that is not a plan (a body that moves where it must
    be still) and :data:`ikswitch.timing.TimingError` when no time law is found."""
    segs, snap = pieces_to_segments(pieces, state_names, task.arm_names, arm_slices, object_slice)
    st = dict(stats or {})
    st["hpp_snap"] = snap
    return time_plan(task, {"segments": segs}, timing, stats=st)
