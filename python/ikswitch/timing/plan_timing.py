"""Timing a geometric plan: :func:`time_plan`."""

from __future__ import annotations

import math
import time
from typing import Mapping

import numpy as np

from .. import _quintic
from ..plan import GRIPPER_ACTIONS, Plan, Segment
from .closed_chain import LEADER, follow_leader, object_twist
from .parameters import TimingParameters, timing_parameters
from .path import JointPath
from .time_law import TimingError, optimal_laws

__all__ = ["KNOT_PERIOD", "time_plan", "time_segment_path"]

#: s: the largest time between two knots; each rest-to-rest piece of a motion is
#: split into equal intervals of at most this (a quintic joins every two knots).
KNOT_PERIOD = 0.02
#: The time law aims at this fraction of every limit, so that the quintic between
#: the knots mostly stays inside. The joint limits are checked on the quintic exactly
#: (:func:`ikswitch._quintic.interval_extrema`), the object's speed at the knots and
#: at QUINTIC_CHECKS points inside every interval; a piece over a limit is slowed down.
LIMIT_TARGET = 0.98
QUINTIC_CHECKS = 2
_MAX_STRETCHES = 4


def _knot_times(laws) -> tuple:
    """Knot times of a chain of rest-to-rest pieces: per piece equal intervals of at
    most KNOT_PERIOD, the shared stop once. Returns (times, piece, local time)."""
    t, piece, local = [0.0], [0], [0.0]
    start = 0.0
    for p, law in enumerate(laws):
        D = law.duration
        n = max(1, int(math.ceil(D / KNOT_PERIOD - 1e-9)))
        loc = np.arange(1, n + 1) * (D / n)
        t.extend(start + loc)
        piece.extend([p] * n)
        local.extend(loc)
        start += D
    # the first knot of each piece is the previous piece's last: give knot 0 piece 0 at time 0
    return np.array(t), np.array(piece), np.array(local)


def _evaluate(path, laws, piece, local):
    """s, s', s'' at the knots, and q, q', q'' of the path there."""
    s = np.empty(len(local))
    sd = np.empty(len(local))
    sdd = np.empty(len(local))
    for p in np.unique(piece):
        sel = piece == p
        s[sel], sd[sel], sdd[sel] = laws[p](local[sel])
    # knot 0 starts piece 0 at rest
    s[0], sd[0], sdd[0] = (float(x[0]) for x in laws[0](np.array([0.0])))
    q, q1, q2 = path.evaluate_all(s, piece)
    qd = q1 * sd[:, None]
    qdd = q2 * (sd ** 2)[:, None] + q1 * sdd[:, None]
    return q, qd, qdd


def _interior(times, Q, V, A, frac):
    """The quintic of every interval at the given fractions of it: (pos, vel, acc), each
    (len(frac) * (m - 1), n), and the interval of each sample."""
    h = np.diff(times)
    tq = (times[:-1][None, :] + np.asarray(frac)[:, None] * h[None, :]).ravel()
    p, v, a, j = _quintic.evaluate(times, Q, V, A, tq)
    return p, v, a, j


def _blend(times, duration):
    """beta(t) = 1 - smoothstep5(t / duration) and its first two derivatives: from 1 to
    0 over ``duration``, at rest with zero acceleration at both ends."""
    tau = np.clip(times / duration, 0.0, 1.0)
    beta = 1.0 - tau ** 3 * (10 - 15 * tau + 6 * tau * tau)
    dbeta = -30 * tau ** 2 * (1 - tau) ** 2 / duration
    ddbeta = -60 * tau * (1 - tau) * (1 - 2 * tau) / duration ** 2
    return beta, dbeta, ddbeta


def time_segment_path(system, W: list, moving: list, params: TimingParameters, closed_chain: bool,
                      start_pose=None, grasps=None, models=None):
    """Time one moving segment: ``W`` per arm (m, n_i) waypoints, ``moving`` the arms
    whose joints follow the path (the others stay at W[i][0]). Returns
    (times, q, qd, qdd, object_poses or None, info).

    In a closed chain, W[i][0] and ``start_pose`` are where the previous segments left
    the arms and the object; they hold the object to the planner's tracking tolerance
    (some 1e-5 m), not exactly. The knots are on the leader's closed chain, and that
    small start offset of every arm (and of the object pose) is faded out over the
    first rest-to-rest piece with a quintic smoothstep (C2, at rest at both ends), so
    the plan is continuous without a jump at the second knot."""
    models = system.arms if models is None else models
    if grasps is None:
        grasps = [np.asarray(G) for G in system.grasps]
    dofs = [w.shape[1] for w in W]
    cols = np.cumsum([0] + [dofs[i] for i in moving])
    path = JointPath(np.hstack([W[i] for i in moving]))
    vmax = np.concatenate([np.asarray(models[i].velocity_limits, dtype=float) for i in moving])
    amax = np.concatenate([np.asarray(models[i].acceleration_limits, dtype=float) for i in moving])
    vlim = params.velocity_scaling * vmax
    alim = params.acceleration_scaling * amax
    rest = {i: W[i][0] for i in range(len(W)) if i not in moving}
    info = {"pieces": max(1, path.num_pieces), "stretched_pieces": 0, "grasp_residual": 0.0,
            "velocity_ratio": 0.0, "acceleration_ratio": 0.0, "object_speed": 0.0, "object_angular_speed": 0.0}
    if closed_chain and moving != list(range(len(W))):
        raise ValueError("a closed-chain segment moves every arm")

    def split(x):
        return [x[:, cols[k]:cols[k + 1]] for k in range(len(moving))]

    if path.length == 0.0:     # no motion: one knot interval at rest
        times = np.array([0.0, KNOT_PERIOD])
        q = [np.repeat(w[:1], 2, axis=0) for w in W]
        z = [np.zeros_like(x) for x in q]
        poses = np.repeat(start_pose[None], 2, axis=0) if closed_chain else None
        return times, q, z, [np.zeros_like(x) for x in q], poses, info

    derivatives = None
    if closed_chain:
        lim_v = LIMIT_TARGET * params.object_speed_limit
        lim_w = LIMIT_TARGET * params.object_angular_speed_limit

        def derivatives(g, pieces):
            # the followers' derivatives on the closed chain (exact), not their splines';
            # the object's speed per unit of s bounds s'
            q0, q1, q2 = path.evaluate_all(g, pieces)
            _, d1, d2, _, vel, _ = follow_leader(system, split(q0), split(q1), split(q2))
            with np.errstate(divide="ignore"):
                x = np.minimum((lim_v / np.linalg.norm(vel[:, :3], axis=1)) ** 2,
                               (lim_w / np.linalg.norm(vel[:, 3:], axis=1)) ** 2)
            return np.hstack(d1), np.hstack(d2), x

    laws = optimal_laws(path, LIMIT_TARGET * vlim, LIMIT_TARGET * alim, derivatives)
    frac = (np.arange(1, QUINTIC_CHECKS + 1)) / (QUINTIC_CHECKS + 1)
    for attempt in range(_MAX_STRETCHES + 1):
        times, piece, local = _knot_times(laws)
        flat_q, flat_qd, flat_qdd = _evaluate(path, laws, piece, local)
        m = len(times)
        q, qd, qdd = [], [], []
        for i in range(len(W)):
            if i in moving:
                k = moving.index(i)
                q.append(flat_q[:, cols[k]:cols[k + 1]])
                qd.append(flat_qd[:, cols[k]:cols[k + 1]])
                qdd.append(flat_qdd[:, cols[k]:cols[k + 1]])
            else:
                q.append(np.repeat(rest[i][None], m, axis=0))
                qd.append(np.zeros((m, dofs[i])))
                qdd.append(np.zeros((m, dofs[i])))
        # The path's ends are the waypoints' ends exactly (the spline interpolates them).
        for i in moving:
            q[i][0], q[i][-1] = W[i][0], W[i][-1]
        poses = None
        ratio = np.zeros(len(laws))
        interval_piece = piece[1:]
        os_max = ow_max = 0.0
        if closed_chain:
            q, qd, qdd, poses, vel, res = follow_leader(system, q, qd, qdd)
            q, qd, qdd = list(q), list(qd), list(qdd)
            info["grasp_residual"] = max(info["grasp_residual"], res)
            beta, dbeta, ddbeta = _blend(times, laws[0].duration)
            for i in range(len(W)):
                d = W[i][0] - q[i][0]
                q[i] = q[i] + beta[:, None] * d
                qd[i] = qd[i] + dbeta[:, None] * d
                qdd[i] = qdd[i] + ddbeta[:, None] * d
                q[i][0] = W[i][0]
                qd[i][0] = qd[i][-1] = 0.0
                qdd[i][0] = qdd[i][-1] = 0.0
            if start_pose is not None:
                poses = _fade_pose(poses, start_pose, beta)
        # Limits on the quintic a controller plays through the knots, per piece: its exact
        # largest acceleration and a bound on its largest velocity in every interval (all
        # moving arms' joints in one evaluation).
        Q = np.hstack([q[i] for i in moving])
        QD = np.hstack([qd[i] for i in moving])
        QDD = np.hstack([qdd[i] for i in moving])
        vb, ab = _quintic.interval_extrema(times, Q, QD, QDD)
        rv = np.max(vb / vlim, axis=1)
        with np.errstate(invalid="ignore"):
            ra = np.max(np.where(np.isfinite(alim), ab / alim, 0.0), axis=1)
        vr, ar = float(rv.max()), float(ra.max())
        np.maximum.at(ratio, interval_piece, np.maximum(rv, np.sqrt(ra)))
        if closed_chain:
            # the object's speed at the knots and on the quintic between them (the leader's hand)
            sl = slice(cols[LEADER], cols[LEADER + 1])
            p_in, v_in, _, j = _interior(times, Q[:, sl], QD[:, sl], QDD[:, sl], frac)
            p_all = np.concatenate([interval_piece, interval_piece[j]])
            vel = np.vstack([vel[1:], object_twist(models[LEADER], grasps[LEADER], p_in, v_in)])
            sv, sw = np.linalg.norm(vel[:, :3], axis=1), np.linalg.norm(vel[:, 3:], axis=1)
            os_max, ow_max = float(sv.max()), float(sw.max())
            np.maximum.at(ratio, p_all, np.maximum(sv / params.object_speed_limit,
                                                   sw / params.object_angular_speed_limit))
        if np.all(ratio <= 1.0) or attempt == _MAX_STRETCHES:
            break
        for p in np.flatnonzero(ratio > 1.0):
            laws[p].stretch *= float(ratio[p]) * 1.01
            info["stretched_pieces"] += 1
    info.update(velocity_ratio=vr, acceleration_ratio=ar, object_speed=os_max, object_angular_speed=ow_max,
                pieces=len(laws))
    if not np.all(ratio <= 1.0):
        raise TimingError(f"the timed motion still exceeds a limit by {100 * (ratio.max() - 1):.2g}% after "
                          f"{_MAX_STRETCHES} stretches")
    return times, q, qd, qdd, poses, info


def _fade_pose(poses, start, beta):
    """``poses`` moved by the fraction beta (k,) of the offset from poses[0] to ``start``
    (a small rotation and translation), so that the first equals ``start``."""
    R0 = poses[0, :3, :3]
    w = _quintic._log_so3((start[:3, :3] @ R0.T)[None])[0]
    dp = start[:3, 3] - poses[0, :3, 3]
    out = poses.copy()
    k = np.flatnonzero(beta > 0)                      # the first piece only
    out[k, :3, :3] = _quintic._exp_so3(beta[k, None] * w[None]) @ poses[k, :3, :3]
    out[k, :3, 3] = poses[k, :3, 3] + beta[k, None] * dp
    out[0] = start
    return out


def _segment_list(geometric):
    if isinstance(geometric, Mapping):
        if "plan" in geometric and "segments" not in geometric:
            geometric = geometric["plan"]
        if not isinstance(geometric, Mapping) or "segments" not in geometric:
            raise ValueError("time_plan: expected a geometric plan {'segments': [...]} (the planner's raw plan or "
                             "a plan file of format version 1)")
        return geometric["segments"]
    return geometric


def time_plan(task, geometric, params: TimingParameters | None = None, stats: Mapping | None = None, **overrides):
    """The timed :class:`ikswitch.Plan` (format v2) of a geometric plan for ``task``.

    ``geometric``: the planner's raw plan ``{"segments": [{"kind", "arm",
    "object_poses", "joints", "contacts", "equilibrium"}, ...]}`` (waypoints only;
    a version-1 plan file's dict also fits, its times are ignored and its
    "regrasp" segments are grasps). ``params``: :class:`TimingParameters`, by
    default the task's (``task.params``) with ``overrides`` on top. ``stats``
    are copied into the plan's stats, with the duration and the timing's own
    figures added (``timing_time``, ``timing``).

    Transfers and transits become dense knots (at most :data:`KNOT_PERIOD`
    apart) of a C2 trajectory within the scaled joint limits (and, in
    transfers, the object speed limits), the followers re-solved on the
    leader's closed chain at every knot; releases and grasps become timed
    gripper actions at rest. Raises :class:`~ikswitch.timing.time_law.TimingError`
    if TOPP-RA fails (numerically) and ValueError for input that is not a
    geometric plan of this task.
    """
    t_start = time.perf_counter()
    from ..planner import system_of

    if params is None:
        params = timing_parameters(task.params, overrides)
    elif overrides:
        raise ValueError("time_plan: give either params or keyword overrides, not both")
    segs_in = _segment_list(geometric)
    if isinstance(segs_in, (str, bytes, Mapping)) or not hasattr(segs_in, "__len__") or not len(segs_in):
        raise ValueError("time_plan: the geometric plan has no segments")
    system = system_of(task)
    models = system.arms
    grasps = [np.asarray(G, dtype=float) for G in task.grasps]
    n = task.num_arms
    prev_q, prev_pose = None, None
    out = []
    totals = {"pieces": 0, "stretched_pieces": 0, "grasp_residual": 0.0, "velocity_ratio": 0.0,
              "acceleration_ratio": 0.0, "object_speed": 0.0, "object_angular_speed": 0.0}
    for k, sd in enumerate(segs_in):
        if not isinstance(sd, Mapping):
            raise ValueError(f"time_plan: segment {k} is not a mapping")
        kind = "grasp" if sd.get("kind") == "regrasp" else sd.get("kind")
        if kind not in ("transfer", "release", "transit", "grasp"):
            raise ValueError(f"time_plan: segment {k} has an unknown kind {sd.get('kind')!r}")
        arm = sd.get("arm")
        arm = None if arm is None or arm == -1 else int(arm)
        J = [np.asarray(x, dtype=float) for x in sd["joints"]]
        P = np.asarray(sd["object_poses"], dtype=float)
        if len(J) != n or any(j.ndim != 2 or len(j) != len(P) for j in J) or P.ndim != 3:
            raise ValueError(f"time_plan: segment {k} ({kind}) does not have one (m, n) joint array per arm of "
                             f"task {task.name!r} and m object poses")
        if prev_q is None:
            prev_q, prev_pose = [j[0].copy() for j in J], P[0].copy()
        if kind in GRIPPER_ACTIONS:
            T = params.gripper_time + params.gripper_settle_time
            times = np.array([0.0, T])
            q = [np.repeat(x[None], 2, axis=0) for x in prev_q]
            z = [np.zeros_like(x) for x in q]
            gripper = {"action": GRIPPER_ACTIONS[kind], "force": params.grip_force, "duration": params.gripper_time,
                       "settle": params.gripper_settle_time}
            seg = Segment(kind, arm, times, q, z, [np.zeros_like(x) for x in q], np.repeat(prev_pose[None], 2, axis=0),
                          gripper, sd.get("contacts") or [] if kind == "release" else [],
                          (sd.get("equilibrium") or {}) if kind == "release" else {})
        else:
            W = [j.copy() for j in J]
            for i in range(n):
                W[i][0] = prev_q[i]
            if kind == "transfer":
                times, q, qd, qdd, poses, info = time_segment_path(system, W, list(range(n)), params, True,
                                                                   prev_pose, grasps, models)
            else:
                if arm is None or not 0 <= arm < n:
                    raise ValueError(f"time_plan: segment {k} (transit) names no arm of the task")
                times, q, qd, qdd, poses, info = time_segment_path(system, W, [arm], params, False, models=models)
                poses = np.repeat(prev_pose[None], len(times), axis=0)
            for key in ("pieces", "stretched_pieces"):
                totals[key] += info[key]
            for key in ("grasp_residual", "velocity_ratio", "acceleration_ratio", "object_speed",
                        "object_angular_speed"):
                totals[key] = max(totals[key], info[key])
            seg = Segment(kind, arm, times, q, qd, qdd, poses)
        out.append(seg)
        prev_q = [x[-1].copy() for x in seg.joints]
        prev_pose = seg.object_poses[-1].copy()
    arms = [{"name": a.name, "joint_names": list(m.joint_names)} for a, m in zip(task.arms, models)]
    plan_stats = dict(stats or {})
    timing_time = time.perf_counter() - t_start
    plan = Plan(out, task=task.name, stats=plan_stats, arms=arms)
    plan.stats["duration"] = plan.duration
    plan.stats["timing_time"] = timing_time
    plan.stats["timing"] = {**params.to_dict(), "knot_period": KNOT_PERIOD, **totals}
    return plan
