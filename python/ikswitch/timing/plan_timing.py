"""Timing a geometric plan: :func:`time_plan`."""

from __future__ import annotations

import time
from collections.abc import Mapping  # isinstance() on it: typing.Mapping adds a slow wrapper

import numpy as np

from .. import _core
from ..plan_format import GRIPPER_ACTIONS, Plan, Segment
from .parameters import TimingParameters, timing_parameters
from .time_law import solve

__all__ = ["KNOT_PERIOD", "LIMIT_TARGET", "time_plan", "time_segment_path"]

_DEFAULTS = _core.SEGMENT_TIMING_DEFAULTS
#: s: the largest time between two knots; each rest-to-rest piece of a motion is
#: split into equal intervals of at most this (a quintic joins every two knots).
KNOT_PERIOD = _DEFAULTS["knot_period"]
#: The time law aims at this fraction of every limit, so that the quintic between
#: the knots mostly stays inside; the joint limits are checked on the quintic
#: exactly, the object's speed at the knots and at two points inside every
#: interval, and a piece over a limit is slowed down.
LIMIT_TARGET = _DEFAULTS["limit_target"]
# rad, m: how still the bodies a transit does not move must be in its waypoints
_STILL = 1e-9


def time_segment_path(system, W: list, moving: list, params: TimingParameters, closed_chain: bool,
                      start_pose=None, models=None):
    """Time one moving segment (C++ ``ikswitch::timeSegment``, with toppra solving
    TOPP-RA): ``W`` per arm (m, n_i) waypoints, ``moving`` the arms whose joints follow
    the path (the others stay at W[i][0]). Returns (times, q, qd, qdd, object_poses or
    None, info).

    In a closed chain, W[i][0] and ``start_pose`` are where the previous segments left
    the arms and the object; they hold the object to the planner's tracking tolerance
    (some 1e-5 m), not exactly. The knots are on the leader's closed chain, and that
    small start offset of every arm (and of the object pose) is faded out over the
    first rest-to-rest piece with a quintic smoothstep (C2, at rest at both ends), so
    the plan is continuous without a jump at the second knot."""
    models = system.arms if models is None else models
    vmax = np.concatenate([np.asarray(models[i].velocity_limits, dtype=float) for i in moving])
    amax = np.concatenate([np.asarray(models[i].acceleration_limits, dtype=float) for i in moving])
    r = _core.time_segment(system, [np.ascontiguousarray(w) for w in W], list(moving), bool(closed_chain),
                           params.velocity_scaling * vmax, params.acceleration_scaling * amax,
                           params.object_speed_limit, params.object_angular_speed_limit,
                           None if start_pose is None else np.asarray(start_pose), solve=solve)
    return r["times"], r["q"], r["qd"], r["qdd"], r["object_poses"], r["info"]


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
    gripper actions at rest. Raises :data:`~ikswitch.timing.time_law.TimingError`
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
    prev_q, prev_pose = None, None
    out = []
    totals = {"pieces": 0, "stretched_pieces": 0, "grasp_residual": 0.0, "velocity_ratio": 0.0,
              "acceleration_ratio": 0.0, "object_speed": 0.0, "object_angular_speed": 0.0}
    for k, sd in enumerate(segs_in):
        kind, arm, J, P = _read_segment(k, sd, task)
        if prev_q is None:
            prev_q, prev_pose = [j[0].copy() for j in J], P[0].copy()
        if kind in GRIPPER_ACTIONS:
            seg = _gripper_segment(kind, arm, sd, prev_q, prev_pose, params)
        else:
            if kind == "transit":
                _check_transit(k, arm, J, P)
            seg, info = _motion_segment(kind, arm, J, prev_q, prev_pose, system, params, models)
            _add_totals(totals, info)
        out.append(seg)
        prev_q = [x[-1].copy() for x in seg.joints]
        prev_pose = seg.object_poses[-1].copy()
    arms = [{"name": a.name, "joint_names": list(m.joint_names)} for a, m in zip(task.arms, models)]
    plan_stats = dict(stats or {})
    plan = Plan(out, task=task.name, stats=plan_stats, arms=arms)
    timing_time = time.perf_counter() - t_start
    plan.stats["duration"] = plan.duration
    plan.stats["timing_time"] = timing_time
    plan.stats["timing"] = {**params.to_dict(), "knot_period": KNOT_PERIOD, **totals}
    return plan


def _read_segment(k, sd, task):
    """Segment ``k`` of a geometric plan, checked: (kind, arm or None, per-arm (m, n_i)
    joints, (m, 4, 4) object poses); a version-1 "regrasp" is a grasp."""
    if not isinstance(sd, Mapping):
        raise ValueError(f"time_plan: segment {k} is not a mapping")
    kind = "grasp" if sd.get("kind") == "regrasp" else sd.get("kind")
    if kind not in ("transfer", "release", "transit", "grasp"):
        raise ValueError(f"time_plan: segment {k} has an unknown kind {sd.get('kind')!r}")
    arm = sd.get("arm")
    arm = None if arm is None or arm == -1 else int(arm)
    J = [np.asarray(x, dtype=float) for x in sd["joints"]]
    P = np.asarray(sd["object_poses"], dtype=float)
    if len(J) != task.num_arms or any(j.ndim != 2 or len(j) != len(P) for j in J) or P.ndim != 3:
        raise ValueError(f"time_plan: segment {k} ({kind}) does not have one (m, n) joint array per arm of "
                         f"task {task.name!r} and m object poses")
    return kind, arm, J, P


def _gripper_segment(kind, arm, sd, prev_q, prev_pose, params) -> Segment:
    """A release or a grasp: the gripper's action at rest where the plan stands."""
    T = params.gripper_time + params.gripper_settle_time
    times = np.array([0.0, T])
    q = [np.repeat(x[None], 2, axis=0) for x in prev_q]
    z = [np.zeros_like(x) for x in q]
    gripper = {"action": GRIPPER_ACTIONS[kind], "force": params.grip_force, "duration": params.gripper_time,
               "settle": params.gripper_settle_time}
    return Segment(kind, arm, times, q, z, [np.zeros_like(x) for x in q], np.repeat(prev_pose[None], 2, axis=0),
                   gripper, sd.get("contacts") or [] if kind == "release" else [],
                   (sd.get("equilibrium") or {}) if kind == "release" else {})


def _check_transit(k, arm, J, P):
    """Segment ``k``, a transit, names an arm of the task and moves that arm only."""
    n = len(J)
    if arm is None or not 0 <= arm < n:
        raise ValueError(f"time_plan: segment {k} (transit) names no arm of the task")
    # the timing moves the transit's arm only: another body's motion is no transit
    for i in range(n):
        moved = float(np.abs(J[i] - J[i][0]).max())
        if i != arm and moved > _STILL:
            raise ValueError(f"time_plan: segment {k} (transit of arm {arm}): arm {i} moves by "
                             f"{moved:.3g} rad; only the transit's arm may move")
    moved = float(np.abs(P - P[0]).max())
    if moved > _STILL:
        raise ValueError(f"time_plan: segment {k} (transit of arm {arm}): the object moves (its pose "
                         f"by {moved:.3g}); it rests during a transit")


def _motion_segment(kind, arm, J, prev_q, prev_pose, system, params, models) -> tuple:
    """A transfer (every arm, the closed chain) or a transit (one arm) timed from
    where the plan stands: (the timed :class:`Segment`, the timing's info)."""
    W = [j.copy() for j in J]
    for i in range(len(W)):
        W[i][0] = prev_q[i]
    if kind == "transfer":
        times, q, qd, qdd, poses, info = time_segment_path(system, W, list(range(len(W))), params, True,
                                                           prev_pose, models)
    else:
        times, q, qd, qdd, poses, info = time_segment_path(system, W, [arm], params, False, models=models)
        poses = np.repeat(prev_pose[None], len(times), axis=0)
    return Segment(kind, arm, times, q, qd, qdd, poses), info


def _add_totals(totals, info):
    """The plan's timing figures: pieces summed, ratios and residuals the worst."""
    for key in ("pieces", "stretched_pieces"):
        totals[key] += info[key]
    for key in ("grasp_residual", "velocity_ratio", "acceleration_ratio", "object_speed",
                "object_angular_speed"):
        totals[key] = max(totals[key], info[key])
