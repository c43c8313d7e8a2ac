"""An independent check of a stage-1 global path, or of a complete plan, against its task.

:func:`validate` re-checks a :class:`ikswitch.paths.GlobalPath` or a
:class:`ikswitch.plan.Plan` from scratch, with numpy, :meth:`ikswitch.Arm.fk`
and :class:`ikswitch.CollisionWorld` only (no planner code; the statics with
an LP of its own, see below)::

    report = ikswitch.validate(task, result)     # result.plan (if any) or result.global_path,
                                                 # a Plan, a GlobalPath, a dict or a JSON file
    if not report:
        print(report)                            # every failure, naming the segment/transfer and waypoint
    report.checks["max_position_residual"]

The input's kind is detected: a :class:`Plan`, a mapping with ``"segments"`` or
``"format": "ikswitch-plan"``, a result (object or mapping) whose ``plan`` is
not None are plans; anything else is read as a global path.

Global path checks, for every transfer k and waypoint j (and every regrasp):

1. the grasps hold: ``fk(q_i)`` vs ``object_pose @ grasp_i`` within 1e-4 m and 1e-3 rad;
2. joint limits;
3. joint speeds between consecutive waypoints, ``|dq| / dt`` <= the velocity limit
   (skipped when dt == 0; times start at 0 and never decrease);
4. no collision (object held by every arm) at a fine resolution: between waypoints,
   joints linearly and the object pose geodesically (slerp, linear position), so
   that no sample moves the object more than 5 mm or 0.01 rad, nor a joint more
   than 0.01 rad;
5. continuity: transfer 0 starts at the task's start (1e-6); transfer k ends at
   regrasp k's ``before`` and transfer k+1 starts at its ``after`` (joints and
   object pose, 1e-6); a regrasp moves only its listed arms, and its ``after``
   configuration holds the grasps, is within the limits and collision free;
6. the last object pose is the task's goal (1e-4 m and rad);
7. at most ``task.max_regrasps`` regrasps.

Plan checks (segment kinds: transfer, release, transit, regrasp):

a. transfers: every arm holds its grasp at every waypoint (1e-4 m, 1e-3 rad);
b. release, transit, regrasp of arm a: the object pose is constant (1e-6); in a
   transit only arm a moves (the others' joints constant to 1e-9); the other
   arms hold their grasps throughout, and arm a holds its grasp at the release
   and is back at it at the regrasp;
c. joint limits at every waypoint; from the times, finite-difference speeds
   ``v_k = (q_{k+1} - q_k) / (t_{k+1} - t_k)`` <= the velocity limit (1 + 1e-6),
   no joint jump in zero time, and accelerations ``(v_k - v_{k-1}) /
   ((t_{k+1} - t_{k-1}) / 2)`` <= 1.1 x the acceleration limit (slack for the
   corners of the piecewise-linear samples; that segments start and end at rest
   is not checkable this way and is not checked);
d. collisions at the resolution of (4). Holding arms: all in a transfer, all but
   arm a from its release to its regrasp. Object-environment contact is allowed
   only where the object rests on a support: its lowest box corner over a
   support plane (within its extents) is within 1e-4 m of it, and lifting the
   object 1 mm along that plane's normal clears every object-environment pair
   (so the object touches nothing but the support it rests on). The object must
   not sink into a support: no box corner within a support's extents more than
   1e-4 m below its plane (unless the whole object is below it: under the
   support, not in it);
e. static equilibrium at every release, recomputed: the support contacts are the
   object's box corners within 1e-4 m of a support plane (inside its extents),
   the holding arms all but the released one, each a parallel grip (pads at the
   object surface along TCP +-y, by ray-box intersection; friction 0.5; grip
   force <= ``task.params["max_grip_force"]``, default 100 N). Solved with
   scipy's ``linprog`` when scipy is installed, else with
   ``ikswitch._core.check_static_equilibrium`` when it is bound, else not
   checked (``checks["statics"]`` says so); no contact and no holding arm at all
   fails without a solver. A release whose recorded equilibrium is infeasible
   fails too;
f. continuity: each segment starts where the previous one ends (joints and
   object pose, 1e-6); the plan starts at the task's start_q/start_pose and ends
   at its goal_pose (1e-4), and at its goal_q when the task designates one
   (1e-4 rad); a release of arm a is followed by one or more
   transits of arm a and its regrasp (one arm at a time, no transfer while an
   arm is released); at most ``task.max_regrasps * num_arms`` regrasp segments;
g. the plan's ``task`` name is the task's name (exactly).
"""

from __future__ import annotations

import functools
import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .geometry import as_pose, interpolate_pose, pose_residual
from .paths import GlobalPath
from .plan import FORMAT as PLAN_FORMAT
from .plan import Plan

__all__ = ["ValidationReport", "grasp_half_widths", "static_equilibrium", "statics_solver", "support_contacts",
           "support_penetrations", "validate"]

POSITION_TOLERANCE = 1e-4      # m, grasp residual
ROTATION_TOLERANCE = 1e-3      # rad, grasp residual
CONTINUITY_TOLERANCE = 1e-6    # rad / m / rad, joints and object pose at joints of the path
GOAL_TOLERANCE = 1e-4          # m and rad, final object pose vs the goal
MAX_STEP_TRANSLATION = 0.005   # m, object translation between collision samples
MAX_STEP_ROTATION = 0.01       # rad, object rotation between collision samples
MAX_STEP_JOINT = 0.01          # rad, joint motion between collision samples
LIMIT_SLACK = 1e-9             # rad, joint limits and speed ratio
# plans
PLAN_START_TOLERANCE = 1e-4    # m, rad: the plan's first configuration vs the task's start
TRANSIT_TOLERANCE = 1e-9       # rad: arms other than the transit arm stay still
SPEED_SLACK = 1e-6             # relative, joint velocity limits
ACCELERATION_SLACK = 1.1       # factor on the acceleration limits (piecewise-linear corners)
SUPPORT_TOLERANCE = 1e-4       # m: a corner this close to a support plane touches it; sinking below it fails
REST_LIFT = 1e-3               # m: a resting object lifted this much must touch nothing
FINGER_FRICTION = 0.5          # finger pad - object Coulomb coefficient
PAD_HALF_LENGTH = 0.01         # m: each pad is two contact points at +-this along TCP x
CONE_EDGES = 8                 # generators of the linearised friction cones
GRAVITY = 9.81                 # m/s^2, along -z of the world
DEFAULT_MAX_GRIP_FORCE = 100.0  # N
_FALLBACK_HALF_WIDTH = 0.02    # m, when no box of the object contains a TCP
STATICS_SOLVERS = ("auto", "scipy", "binding", "none")


@dataclass
class ValidationReport:
    """``ok``; ``failures``: one line per failed check, naming where;
    ``checks``: measured maxima and counts. True when ok."""

    ok: bool
    failures: list = field(default_factory=list)
    checks: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        c = self.checks
        parts = []
        what = "plan" if c.get("kind") == "plan" else "global path"
        if what == "plan" and "segments" in c:
            parts.append(f"{c['segments']} segment(s): {c['transfers']} transfer(s), {c['regrasps']} regrasp(s), "
                         f"{c['waypoints']} waypoints, {c['duration']:.3g} s")
        elif "transfers" in c:
            parts.append(f"{c['transfers']} transfer(s), {c['regrasps']} regrasp(s), {c['waypoints']} waypoints")
        if "max_position_residual" in c:
            parts.append(f"max grasp residual {c['max_position_residual']:.2g} m, {c['max_rotation_residual']:.2g} rad")
            parts.append(f"max joint speed {100 * c['max_joint_speed_ratio']:.0f}% of the limit")
            if "max_joint_acceleration_ratio" in c:
                parts.append(f"max joint acceleration {100 * c['max_joint_acceleration_ratio']:.0f}% of the limit")
            parts.append(f"{c['collisions_checked']} collision samples checked")
        if what == "plan" and "statics" in c:
            parts.append(f"statics: {c['statics']}")
        summary = "; ".join(parts)
        if self.ok:
            return f"valid {what}: {summary}"
        lines = [f"INVALID {what}: {len(self.failures)} failure(s)" + (f" ({summary})" if summary else "")]
        lines += [f"  - {f}" for f in self.failures]
        return "\n".join(lines)


class _Failures:
    """Failure messages, at most ``limit`` listed per kind (the rest counted)."""

    def __init__(self, limit: int):
        self.limit = limit
        self.lines: list = []
        self.counts: dict = {}

    def add(self, kind: str, message: str) -> None:
        n = self.counts.get(kind, 0)
        self.counts[kind] = n + 1
        if n < self.limit:
            self.lines.append(message)

    def __bool__(self):
        return bool(self.counts)

    def result(self) -> list:
        out = list(self.lines)
        for kind, n in self.counts.items():
            if n > self.limit:
                out.append(f"... and {n - self.limit} more {kind} failure(s) not listed")
        return out


def _small(x: float) -> str:
    return "0" if abs(x) < 1e-9 else f"{x:.3g}"


def _rotation_angles(Ra: np.ndarray, Rb: np.ndarray) -> np.ndarray:
    """Geodesic angles between stacks of rotations (m, 3, 3)."""
    Rr = np.swapaxes(Ra, -1, -2) @ Rb
    v = np.stack([Rr[..., 2, 1] - Rr[..., 1, 2], Rr[..., 0, 2] - Rr[..., 2, 0], Rr[..., 1, 0] - Rr[..., 0, 1]], -1)
    return np.arctan2(0.5 * np.linalg.norm(v, axis=-1), 0.5 * (np.trace(Rr, axis1=-2, axis2=-1) - 1.0))


class _Malformed(ValueError):
    """A malformed input; ``what`` is "plan" or "global path"."""

    def __init__(self, what: str, message: str):
        self.what = what
        super().__init__(message)


def _read_file(p: Path) -> Any:
    try:
        text = p.read_text()
    except OSError as e:
        raise FileNotFoundError(f"cannot read plan or global path file {str(p)!r}: {e.strerror or e}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        if PLAN_FORMAT in text or '"segments"' in text:
            raise _Malformed("plan", f"{str(p)!r} is not valid JSON: {e}") from None
        import yaml

        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise _Malformed("global path", f"{str(p)!r} is neither JSON nor YAML: {e}") from None


def _is_plan_mapping(x: Mapping) -> bool:
    return "segments" in x or "format" in x or x.get("plan") is not None


def _load(result_or_path: Any):
    """The Plan or GlobalPath of a result, a Plan, a GlobalPath, a dict or a
    JSON/YAML file; raises _Malformed (a ValueError) if malformed."""
    x = result_or_path
    if isinstance(x, (Plan, GlobalPath)):
        return x
    if isinstance(x, (str, os.PathLike)):
        x = _read_file(Path(x))
    if isinstance(x, Mapping):
        if _is_plan_mapping(x):
            try:
                return Plan.from_dict(x)
            except ValueError as e:
                raise _Malformed("plan", str(e)) from None
        try:
            if "global_path" in x and "transfers" not in x:
                if x["global_path"] is None:
                    raise ValueError("the result has no global path")
                return _load(x["global_path"])
            return GlobalPath.from_dict(dict(x))
        except _Malformed:
            raise
        except ValueError as e:
            raise _Malformed("global path", str(e)) from None
    if getattr(x, "plan", None) is not None:
        return _load(x.plan)
    if hasattr(x, "global_path"):
        if x.global_path is None:
            raise _Malformed("global path", "the result has no global path")
        return _load(x.global_path)
    raise TypeError(f"validate: expected a result with .global_path or .plan, a GlobalPath, a Plan, a dict or a "
                    f"file path, got {type(result_or_path).__name__}")


def validate(task, result_or_path, *, max_listed: int = 10, statics: str = "auto") -> ValidationReport:
    """Check a stage-1 global path or a complete plan against ``task`` (a
    :class:`ikswitch.tasks.Task` or the name/path of one); see the module
    docstring for the checks.

    ``result_or_path``: a planner result (its ``plan`` when it has one, else its
    ``global_path``), a :class:`Plan` or :class:`GlobalPath`, a dict of either
    (``to_dict``, possibly under a ``"plan"`` or ``"global_path"`` key) or the
    path of a JSON file of one. At most ``max_listed`` failures of each kind are
    listed. ``statics`` picks the static-equilibrium solver of plan checks:
    "auto" (scipy, else the C++ binding, else none), "scipy", "binding" or
    "none" (not checked).
    """
    if statics not in STATICS_SOLVERS:
        raise ValueError(f"validate: statics must be one of {', '.join(STATICS_SOLVERS)}, got {statics!r}")
    if isinstance(task, (str, os.PathLike)):
        from . import tasks as _tasks

        task = _tasks.load(task)
    fails = _Failures(max_listed)
    checks = {"max_position_residual": 0.0, "max_rotation_residual": 0.0, "max_joint_speed_ratio": 0.0,
              "collisions_checked": 0}
    try:
        loaded = _load(result_or_path)
    except _Malformed as e:
        if e.what == "plan":
            checks["kind"] = "plan"
        fails.add("structure", f"malformed {e.what}: {e}")
        return ValidationReport(ok=False, failures=fails.result(), checks=checks)
    if isinstance(loaded, Plan):
        checks["kind"] = "plan"
        _validate_plan(task, loaded, fails, checks, statics)
    else:
        _validate_path(task, loaded, fails, checks)
    return ValidationReport(ok=not fails, failures=fails.result(), checks=checks)


# ---------------------------------------------------------------------------
# Stage-1 global paths
# ---------------------------------------------------------------------------

def _check_waypoint_structure(where: str, joints, object_poses, arms, names, fails: _Failures) -> None:
    """Each arm's joint array has the arm's columns and finite values; each object pose is rigid."""
    for i, Q in enumerate(joints):
        if Q.shape[1] != arms[i].dof:
            fails.add("structure", f"{where}: arm {names[i]!r} joint arrays have {Q.shape[1]} columns, "
                                   f"the arm has {arms[i].dof} joints")
        elif not np.all(np.isfinite(Q)):
            j = int(np.nonzero(~np.all(np.isfinite(Q), axis=1))[0][0])
            fails.add("structure", f"{where} waypoint {j}: arm {names[i]!r} joints hold NaN or infinite values")
    for j, T in enumerate(object_poses):
        try:
            as_pose(T, "object pose", snap_tolerance=1e-6)
        except ValueError as e:
            fails.add("structure", f"{where} waypoint {j}: {e}")


def _check_goal_q(where: str, final_joints, task, names, fails: _Failures) -> None:
    """The final joints against the task's designated goal configuration, if it has one."""
    if task.goal_q is None:
        return
    for i, (q, g) in enumerate(zip(final_joints, task.goal_q)):
        gap = float(np.abs(np.asarray(q) - np.asarray(g)).max())
        if gap > GOAL_TOLERANCE:
            fails.add("goal", f"{where}: arm {names[i]!r} joints are {gap:.3g} rad from the task's goal_q "
                              f"(tolerance {GOAL_TOLERANCE:g})")


def _validate_path(task, path: GlobalPath, fails: _Failures, checks: dict) -> None:
    arms = task.make_arms()
    world = task.make_world(arms)
    names = task.arm_names
    n = len(arms)
    grasps = [np.asarray(G) for G in task.grasps]
    holding = [True] * n
    checks.update(transfers=len(path.transfers), regrasps=len(path.regrasps),
                  waypoints=sum(len(t) for t in path.transfers))

    # -- structure: one joint array per arm, of the arm's size, finite values; rigid object poses.
    for k, tr in enumerate(path.transfers):
        where = f"transfer {k}"
        if len(tr.joints) != n:
            fails.add("structure", f"{where}: {len(tr.joints)} joint arrays, the task has {n} arms")
            continue
        _check_waypoint_structure(where, tr.joints, tr.object_poses, arms, names, fails)
    for k, rg in enumerate(path.regrasps):
        where = f"regrasp {k}"
        for label, qs in (("before", rg.before), ("after", rg.after)):
            if len(qs) != n:
                fails.add("structure", f"{where}: '{label}' has {len(qs)} joint vectors, the task has {n} arms")
                continue
            for i, q in enumerate(qs):
                if len(q) != arms[i].dof or not np.all(np.isfinite(q)):
                    fails.add("structure", f"{where}: '{label}' joint vector of arm {names[i]!r} must be "
                                           f"{arms[i].dof} finite numbers, got {q.tolist()}")
        try:
            as_pose(rg.object_pose, "object pose", snap_tolerance=1e-6)
        except ValueError as e:
            fails.add("structure", f"{where}: {e}")
        bad = [a for a in rg.arms if not 0 <= a < n]
        if bad or len(set(rg.arms)) != len(rg.arms) or not rg.arms:
            fails.add("structure", f"{where}: 'arms' must list distinct arm indices 0..{n - 1}, got {rg.arms}")
    if fails:
        return

    lower = [np.asarray(a.lower) for a in arms]
    upper = [np.asarray(a.upper) for a in arms]
    vmax = [np.asarray(a.velocity_limits) for a in arms]

    def check_limits(where, i, q):
        out = np.nonzero((q < lower[i] - LIMIT_SLACK) | (q > upper[i] + LIMIT_SLACK))[0]
        for jj in out:
            fails.add("joint limit", f"{where}: arm {names[i]!r} joint {arms[i].joint_names[jj]!r} = {q[jj]:.6g} rad "
                                     f"is outside its limits [{lower[i][jj]:.6g}, {upper[i][jj]:.6g}]")

    def check_grasps(where_of, T_obj, Qs):
        """Grasp residuals of m waypoints: T_obj (m,4,4), Qs one (m, n_i) per arm."""
        for i in range(n):
            F = arms[i].fk_batch(Qs[i])
            D = T_obj @ grasps[i]
            dp = np.linalg.norm(F[:, :3, 3] - D[:, :3, 3], axis=1)
            dr = _rotation_angles(F[:, :3, :3], D[:, :3, :3])
            checks["max_position_residual"] = max(checks["max_position_residual"], float(dp.max()))
            checks["max_rotation_residual"] = max(checks["max_rotation_residual"], float(dr.max()))
            for j in np.nonzero((dp > POSITION_TOLERANCE) | (dr > ROTATION_TOLERANCE))[0]:
                fails.add("grasp", f"{where_of(j)}: arm {names[i]!r} does not hold its grasp: fk(q) is "
                                   f"{_small(dp[j])} m and {_small(dr[j])} rad from object_pose @ grasp "
                                   f"(tolerance {POSITION_TOLERANCE:g} m, {ROTATION_TOLERANCE:g} rad)")

    def collision_message(qs, T):
        hits = world.collisions(qs, object_pose=T, holding=holding)
        return ", ".join(f"{a} - {b} ({kind})" for a, b, kind in hits[:6]) + (" ..." if len(hits) > 6 else "")

    def in_collision(qs, T):
        checks["collisions_checked"] += 1
        return world.in_collision(qs, object_pose=T, holding=holding)

    # -- transfers
    for k, tr in enumerate(path.transfers):
        m = len(tr)
        P = tr.object_poses
        Qs = tr.joints
        t = tr.times
        if not np.all(np.isfinite(t)):
            fails.add("time", f"transfer {k}: times hold NaN or infinite values")
        elif abs(t[0]) > 1e-12:
            fails.add("time", f"transfer {k}: times must start at 0, got times[0] = {t[0]:.6g} s")
        # (1) grasps, (2) limits
        check_grasps(lambda j: f"transfer {k} waypoint {j}", P, Qs)
        for i in range(n):
            bad_rows = np.nonzero(np.any((Qs[i] < lower[i] - LIMIT_SLACK) | (Qs[i] > upper[i] + LIMIT_SLACK), axis=1))[0]
            for j in bad_rows:
                check_limits(f"transfer {k} waypoint {j}", i, Qs[i][j])
        # (3) speeds
        dt = np.diff(t)
        for j in np.nonzero(dt < 0)[0]:
            fails.add("time", f"transfer {k} segment {j}->{j + 1}: time goes backwards "
                              f"({t[j]:.6g} s -> {t[j + 1]:.6g} s)")
        moving = np.nonzero(dt > 0)[0]
        for i in range(n):
            if m < 2 or len(moving) == 0:
                continue
            dq = np.abs(np.diff(Qs[i], axis=0))[moving]
            ratio = dq / dt[moving, None] / vmax[i]
            checks["max_joint_speed_ratio"] = max(checks["max_joint_speed_ratio"], float(ratio.max()))
            for r, jj in zip(*np.nonzero(ratio > 1.0 + LIMIT_SLACK)):
                j = moving[r]
                fails.add("speed", f"transfer {k} segment {j}->{j + 1}: arm {names[i]!r} joint "
                                   f"{arms[i].joint_names[jj]!r} moves at {dq[r, jj] / dt[j]:.4g} rad/s, above its "
                                   f"limit {vmax[i][jj]:.4g} rad/s (dt = {dt[j]:.3g} s)")
        # (4) collisions at a fine resolution
        # every waypoint, then samples inside each segment (the first collision of a segment is reported)
        for j in range(m):
            qs = [Q[j] for Q in Qs]
            if in_collision(qs, P[j]):
                fails.add("collision", f"transfer {k} waypoint {j}: collision: {collision_message(qs, P[j])}")
        for j in range(m - 1):
            qa = [Q[j] for Q in Qs]
            qb = [Q[j + 1] for Q in Qs]
            dp, dr = pose_residual(P[j], P[j + 1])
            dq = max(float(np.abs(b - a).max()) for a, b in zip(qa, qb))
            steps = max(1, math.ceil(max(dp / MAX_STEP_TRANSLATION, dr / MAX_STEP_ROTATION, dq / MAX_STEP_JOINT)))
            for s_i in range(1, steps):
                s = s_i / steps
                qs = [a + s * (b - a) for a, b in zip(qa, qb)]
                T = interpolate_pose(P[j], P[j + 1], s)
                if in_collision(qs, T):
                    fails.add("collision", f"transfer {k} segment {j}->{j + 1} (s = {s:.3f}): collision: "
                                           f"{collision_message(qs, T)}")
                    break

    # -- (5) continuity and regrasps
    def gap_q(a, b):
        return float(np.abs(np.asarray(a) - np.asarray(b)).max())

    def compare_config(where, qs, ref, ref_label):
        for i in range(n):
            g = gap_q(qs[i], ref[i])
            checks["max_continuity_gap"] = max(checks.get("max_continuity_gap", 0.0), g)
            if g > CONTINUITY_TOLERANCE:
                fails.add("continuity", f"{where}: arm {names[i]!r} joints are {g:.3g} rad from {ref_label} "
                                        f"(tolerance {CONTINUITY_TOLERANCE:g})")

    def compare_pose(where, T, ref, ref_label, tol=CONTINUITY_TOLERANCE, kind="continuity"):
        dp, dr = pose_residual(T, ref)
        if kind == "continuity":
            checks["max_continuity_gap"] = max(checks.get("max_continuity_gap", 0.0), dp, dr)
        if dp > tol or dr > tol:
            fails.add(kind, f"{where}: the object pose is {_small(dp)} m and {_small(dr)} rad from {ref_label} "
                            f"(tolerance {tol:g})")

    first = path.transfers[0]
    compare_config("transfer 0 waypoint 0", first.configuration(0), task.start_q, "the task's start_q")
    compare_pose("transfer 0 waypoint 0", first.object_poses[0], task.start_pose, "the task's start_pose")
    for k, rg in enumerate(path.regrasps):
        where = f"regrasp {k}"
        prev, nxt = path.transfers[k], path.transfers[k + 1]
        compare_pose(where, rg.object_pose, prev.object_poses[-1], f"the end of transfer {k}")
        compare_pose(where, rg.object_pose, nxt.object_poses[0], f"the start of transfer {k + 1}")
        compare_config(f"{where} 'before'", rg.before, prev.configuration(len(prev) - 1), f"the end of transfer {k}")
        compare_config(f"{where} 'after'", rg.after, nxt.configuration(0), f"the start of transfer {k + 1}")
        for i in range(n):
            if i not in rg.arms:
                g = gap_q(rg.after[i], rg.before[i])
                if g > CONTINUITY_TOLERANCE:
                    fails.add("regrasp", f"{where}: arm {names[i]!r} is not in the regrasp's arms {rg.arms} but "
                                         f"its joints change by {g:.3g} rad between 'before' and 'after'")
        check_grasps(lambda j: f"{where} 'after'", rg.object_pose[None], [q[None] for q in rg.after])
        for i in range(n):
            check_limits(f"{where} 'after'", i, rg.after[i])
        if in_collision(list(rg.after), rg.object_pose):
            fails.add("collision", f"{where} 'after': collision: {collision_message(list(rg.after), rg.object_pose)}")

    # -- (6) goal, (7) regrasp count
    final = path.transfers[-1].object_poses[-1]
    dp, dr = pose_residual(final, task.goal_pose)
    checks["final_position_error"], checks["final_rotation_error"] = dp, dr
    compare_pose(f"transfer {len(path.transfers) - 1} waypoint {len(path.transfers[-1]) - 1} (final)", final,
                 task.goal_pose, "the task's goal_pose", tol=GOAL_TOLERANCE, kind="goal")
    _check_goal_q("the final waypoint", path.transfers[-1].configuration(len(path.transfers[-1]) - 1), task, names,
                  fails)
    if len(path.regrasps) > task.max_regrasps:
        fails.add("regrasp count", f"the path has {len(path.regrasps)} regrasp(s), more than the task's "
                                   f"max_regrasps = {task.max_regrasps}")
    checks.setdefault("max_continuity_gap", 0.0)
    return


# ---------------------------------------------------------------------------
# The object's boxes, supports and statics (numpy; the LP by scipy or the binding)
# ---------------------------------------------------------------------------

@functools.lru_cache(maxsize=16)
def _object_boxes(urdf: str) -> tuple:
    """((shape name, pose in the object frame (4x4), full sizes (3,)), ...) of the
    object's box shapes, and the number of shapes of other types."""
    from . import _core

    body = _core.RigidBody.from_urdf(urdf)
    boxes, others = [], 0
    for s in body.shapes:
        if s.get("type") != "box":
            others += 1
            continue
        boxes.append((str(s.get("name", "")), np.array(s["pose"], dtype=float), np.array(s["size"], dtype=float)))
    return tuple(boxes), others


_SIGNS = np.array([[sx, sy, sz] for sx in (-1, 1) for sy in (-1, 1) for sz in (-1, 1)], dtype=float)


@functools.lru_cache(maxsize=16)
def _object_corners(urdf: str) -> tuple:
    """(names (8 per box), corners (8 k, 3) in the object frame)."""
    boxes, _ = _object_boxes(urdf)
    names, pts = [], []
    for name, L, size in boxes:
        local = 0.5 * _SIGNS * size
        pts.append(local @ L[:3, :3].T + L[:3, 3])
        names += [name] * 8
    return tuple(names), (np.concatenate(pts) if pts else np.zeros((0, 3)))


def _corners_world(task, T) -> tuple:
    names, P = _object_corners(task.object.urdf)
    T = np.asarray(T, dtype=float)
    return names, P @ T[:3, :3].T + T[:3, 3]


def _support_frames(task) -> list:
    """(support, inverse pose) of every support surface."""
    out = []
    for s in task.supports:
        S = np.asarray(s.pose, dtype=float)
        inv = np.eye(4)
        inv[:3, :3] = S[:3, :3].T
        inv[:3, 3] = -S[:3, :3].T @ S[:3, 3]
        out.append((s, inv))
    return out


def _heights(task, T) -> list:
    """Per support: (support, local corner coordinates (k, 3), inside-extents mask (k,))."""
    _, P = _corners_world(task, T)
    out = []
    for s, inv in _support_frames(task):
        local = P @ inv[:3, :3].T + inv[:3, 3]
        inside = np.all(np.abs(local[:, :2]) <= np.asarray(s.half_extents) + 1e-9, axis=1)
        out.append((s, local, inside))
    return out


def support_contacts(task, object_pose, tolerance: float = SUPPORT_TOLERANCE) -> list:
    """The support contacts of the object at ``object_pose``: its collision-box
    corners within ``tolerance`` (m) of a support plane of the task and inside
    the support's extents, as plan contacts ``{"point", "normal", "friction"}``
    (world point, the support's normal pointing into the object, its friction).
    Coincident corners are listed once."""
    out = []
    for s, local, inside in _heights(task, object_pose):
        S = np.asarray(s.pose, dtype=float)
        for p in local[inside & (np.abs(local[:, 2]) <= tolerance)]:
            world = S[:3, :3] @ p + S[:3, 3]
            if any(np.abs(c["point"] - world).max() < 1e-9 for c in out):
                continue
            out.append({"point": world, "normal": S[:3, 2].copy(), "friction": float(s.friction)})
    return out


def support_penetrations(task, object_pose, tolerance: float = SUPPORT_TOLERANCE) -> list:
    """Where the object at ``object_pose`` sinks into a support: every collision-box
    corner inside a support's extents more than ``tolerance`` (m) below its plane,
    while part of the object is above the plane (an object wholly below a support
    is under it, not in it). Dicts ``{"support", "shape", "corner" (world),
    "depth" (m, > 0)}``, deepest first."""
    names, P = _corners_world(task, object_pose)
    out = []
    for s, local, inside in _heights(task, object_pose):
        if local[:, 2].max() < -tolerance:
            continue
        for idx in np.nonzero(inside & (local[:, 2] < -tolerance))[0]:
            if any(d["support"] == s.name and np.abs(d["corner"] - P[idx]).max() < 1e-9 for d in out):
                continue       # a corner shared by two boxes
            out.append({"support": s.name, "shape": names[idx], "corner": P[idx].copy(),
                        "depth": float(-local[idx, 2])})
    out.sort(key=lambda d: -d["depth"])
    return out


def _resting_support(task, object_pose):
    """Index of the support the object rests on (lowest corner inside its extents
    within SUPPORT_TOLERANCE of its plane, none below), else None."""
    for k, (s, local, inside) in enumerate(_heights(task, object_pose)):
        if not np.any(inside):
            continue
        h = local[inside, 2].min()
        if -SUPPORT_TOLERANCE <= h <= SUPPORT_TOLERANCE:
            return k
    return None


def _exit_distance(p, d, size) -> float:
    """Exit distance of the ray p + t d (t > 0) from an origin-centred box of full sizes `size`."""
    t = math.inf
    for k in range(3):
        if abs(d[k]) > 1e-12:
            t = min(t, ((0.5 if d[k] > 0 else -0.5) * size[k] - p[k]) / d[k])
    return t


def grasp_half_widths(task) -> list:
    """Per arm, ``(w_plus, w_minus)``: the distances (m) from the TCP to the object
    surface along TCP +y and -y (where the finger pads close), by ray-box
    intersection with the box of the object holding the TCP; ``None`` for an arm
    whose TCP lies in no box."""
    boxes, _ = _object_boxes(task.object.urdf)
    out = []
    for G in task.grasps:
        G = np.asarray(G, dtype=float)
        found = None
        for _, L, size in boxes:
            R = L[:3, :3].T
            p = R @ (G[:3, 3] - L[:3, 3])
            d = R @ G[:3, 1]
            if np.any(np.abs(p) - 0.5 * size > 1e-9):
                continue
            found = (_exit_distance(p, d, size), _exit_distance(p, -d, size))
            break
        out.append(found)
    return out


def statics_solver(choice: str = "auto"):
    """The static-equilibrium solver used: "scipy", "binding" or None (with
    "auto": scipy when importable, else the C++ binding when bound)."""
    from . import _core

    has_binding = hasattr(_core, "check_static_equilibrium")
    if choice == "none":
        return None
    if choice in ("auto", "scipy"):
        try:
            import scipy.optimize  # noqa: F401

            return "scipy"
        except ImportError:
            if choice == "scipy":
                return None
    if choice in ("auto", "binding") and has_binding:
        return "binding"
    return None


def _statics_unavailable(choice: str) -> str:
    if choice == "none":
        return "not checked (statics='none')"
    if choice == "scipy":
        return "not checked: scipy is not installed"
    if choice == "binding":
        return "not checked: ikswitch._core.check_static_equilibrium is not bound"
    return "not checked: neither scipy nor ikswitch._core.check_static_equilibrium is available"


def _tangents(n):
    n = np.asarray(n, dtype=float)
    a = np.array([1.0, 0.0, 0.0]) if abs(n[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
    t1 = np.cross(n, a)
    t1 /= np.linalg.norm(t1)
    return t1, np.cross(n, t1)


def _skew(p):
    return np.array([[0.0, -p[2], p[1]], [p[2], 0.0, -p[0]], [-p[1], p[0], 0.0]])


def _finger_points(tcp, w_plus, w_minus):
    """The 4 finger contact points and inward normals of a grasp: pad at +y (x = +l, -l), pad at -y (x = +l, -l)."""
    x, y = tcp[:3, 0], tcp[:3, 1]
    o = tcp[:3, 3]
    pts = [o + w_plus * y + PAD_HALF_LENGTH * x, o + w_plus * y - PAD_HALF_LENGTH * x,
           o - w_minus * y + PAD_HALF_LENGTH * x, o - w_minus * y - PAD_HALF_LENGTH * x]
    normals = [-y, -y, y, y]
    return pts, normals


def _lp_scipy(mass, com, contacts, grasps):
    """The LP of static_equilibrium.hpp, solved by scipy (HiGHS). grasps: (tcp, w+, w-, mu, fmax)."""
    from scipy.optimize import linprog

    E = CONE_EDGES
    angles = 2.0 * np.pi * np.arange(E) / E
    gvec = np.array([0.0, 0.0, -GRAVITY])
    columns, blocks = [], []     # force generator columns (3, cols) and their application points
    nv = 0
    support_slices, grasp_info = [], []
    for c in contacts:
        n = np.asarray(c["normal"], dtype=float)
        t1, t2 = _tangents(n)
        gen = np.stack([n + c["friction"] * (np.cos(a) * t1 + np.sin(a) * t2) for a in angles], axis=1)
        columns.append((nv, gen, np.asarray(c["point"], dtype=float)))
        support_slices.append((nv, nv + E))
        nv += E
    for tcp, wp, wm, mu, fmax in grasps:
        s_index = nv
        nv += 1
        pts, normals = _finger_points(tcp, wp, wm)
        x, z = tcp[:3, 0], tcp[:3, 2]
        tang = np.stack([mu * (np.cos(a) * x + np.sin(a) * z) for a in angles], axis=1)
        point_slices = []
        for p, nrm in zip(pts, normals):
            columns.append((nv, tang, p))
            point_slices.append((nv, nv + E, p, nrm, tang))
            nv += E
        grasp_info.append((s_index, point_slices, fmax))
    t_index = nv
    nv += 1
    A_eq, b_eq = [], []
    W = np.zeros((6, nv))
    for start, gen, p in columns:
        W[:3, start:start + gen.shape[1]] += gen
        W[3:, start:start + gen.shape[1]] += _skew(p - com) @ gen
    for s_index, point_slices, _ in grasp_info:       # the normal parts: s/2 along each point's normal
        for _, _, p, nrm, _ in point_slices:
            W[:3, s_index] += 0.5 * nrm
            W[3:, s_index] += 0.5 * np.cross(p - com, nrm)
    A_eq.extend(W)
    b_eq.extend(np.concatenate([-mass * gvec, np.zeros(3)]))
    for s_index, point_slices, _ in grasp_info:       # sum_j lambda_j = s / 2 per finger point
        for a, b, _, _, _ in point_slices:
            row = np.zeros(nv)
            row[a:b] = 1.0
            row[s_index] = -0.5
            A_eq.append(row)
            b_eq.append(0.0)
    A_ub = []
    for a, b in support_slices:                       # normal force of each support contact <= t
        row = np.zeros(nv)
        row[a:b] = 1.0
        row[t_index] = -1.0
        A_ub.append(row)
    cost = np.zeros(nv)
    bounds = [(0.0, None)] * nv
    for s_index, _, fmax in grasp_info:
        cost[s_index] = 1.0
        bounds[s_index] = (0.0, float(fmax))
    cost[t_index] = 1e-3
    res = linprog(cost, A_ub=np.array(A_ub) if A_ub else None, b_ub=np.zeros(len(A_ub)) if A_ub else None,
                  A_eq=np.array(A_eq), b_eq=np.array(b_eq), bounds=bounds, method="highs")
    out = {"feasible": False, "support_forces": [], "finger_forces": [], "grip_forces": [], "reason": ""}
    if res.status != 0 or res.x is None:
        out["reason"] = ("no forces within the friction cones and grip limits balance gravity"
                         if res.status == 2 else f"LP not solved: {res.message}")
        return out
    xs = res.x
    full = np.array(A_eq)[:6] @ xs - np.array(b_eq)[:6]
    residual = float(np.abs(full).max())
    if residual > 1e-6 * (1.0 + mass * GRAVITY):
        out["reason"] = f"LP solution inaccurate (wrench residual {residual:.3g})"
        return out
    for start, gen, _ in columns[:len(contacts)]:
        out["support_forces"].append(gen @ xs[start:start + E])
    for s_index, point_slices, _ in grasp_info:
        out["grip_forces"].append(float(xs[s_index]))
        for a, b, _, nrm, tang in point_slices:
            out["finger_forces"].append(0.5 * xs[s_index] * nrm + tang @ xs[a:b])
    out["feasible"] = True
    out["residual"] = residual
    return out


def _lp_binding(mass, com, contacts, grasps):
    from . import _core

    r = _core.check_static_equilibrium(
        float(mass), np.asarray(com, dtype=float),
        contacts=[(np.asarray(c["point"], dtype=float), np.asarray(c["normal"], dtype=float), float(c["friction"]))
                  for c in contacts],
        grasps=[(np.asarray(tcp, dtype=float), 0.5 * (wp + wm), float(mu), float(fmax))
                for tcp, wp, wm, mu, fmax in grasps])
    get = (lambda k, d=None: r.get(k, d)) if isinstance(r, Mapping) else (lambda k, d=None: getattr(r, k, d))
    return {"feasible": bool(get("feasible", False)),
            "support_forces": [np.asarray(f, dtype=float) for f in (get("support_forces") or [])],
            "finger_forces": [np.asarray(f, dtype=float) for f in (get("finger_forces") or [])],
            "grip_forces": [float(f) for f in (get("grip_forces") or [])],
            "reason": str(get("reason", "") or "")}


def static_equilibrium(task, object_pose, holding, contacts=None, solver: str = "auto"):
    """Is the object at ``object_pose`` in static equilibrium on ``contacts``
    (default: :func:`support_contacts`) held by the arms ``holding`` (indices)?

    Each holding arm is a parallel grip at ``object_pose @ grasp``: pads at the
    object surface along TCP +-y (:func:`grasp_half_widths`), two points each at
    +-1 cm along TCP x, friction 0.5, grip force at most
    ``task.params["max_grip_force"]`` (default 100 N); mass and COM from
    ``task.object``. Returns a dict ``feasible``, ``support_forces``,
    ``finger_forces``, ``grip_forces`` (minimal total grip), ``reason``,
    ``solver``; None when no solver is available (see :func:`statics_solver`),
    except that no contact and no holding arm is infeasible without one.
    """
    T = as_pose(object_pose, "object pose", snap_tolerance=1e-6)
    contacts = support_contacts(task, T) if contacts is None else list(contacts)
    holding = [int(i) for i in holding]
    mass = float(task.object.mass)
    com = T[:3, :3] @ np.asarray(task.object.com, dtype=float) + T[:3, 3]
    if not contacts and not holding and mass > 0:
        return {"feasible": False, "support_forces": [], "finger_forces": [], "grip_forces": [],
                "reason": "no support contact and no holding arm: nothing balances gravity", "solver": "none"}
    name = statics_solver(solver)
    if name is None:
        return None
    widths = grasp_half_widths(task)
    fmax = float(task.params.get("max_grip_force", DEFAULT_MAX_GRIP_FORCE))
    mu = float(task.params.get("finger_friction", FINGER_FRICTION))
    grasps = []
    for i in holding:
        w = widths[i] or (_FALLBACK_HALF_WIDTH, _FALLBACK_HALF_WIDTH)
        grasps.append((T @ np.asarray(task.grasps[i], dtype=float), float(w[0]), float(w[1]), mu, fmax))
    out = (_lp_scipy if name == "scipy" else _lp_binding)(mass, com, contacts, grasps)
    out["solver"] = name
    return out


# ---------------------------------------------------------------------------
# Complete plans
# ---------------------------------------------------------------------------

def _validate_plan(task, plan: Plan, fails: _Failures, checks: dict, statics: str) -> None:
    arms = task.make_arms()
    world = task.make_world(arms)
    names = task.arm_names
    n = len(arms)
    grasps = [np.asarray(G, dtype=float) for G in task.grasps]
    segs = plan.segments
    kinds = [s.kind for s in segs]
    checks.update(segments=len(segs), transfers=kinds.count("transfer"), releases=kinds.count("release"),
                  transits=kinds.count("transit"), regrasps=kinds.count("regrasp"), waypoints=plan.num_waypoints,
                  duration=plan.duration, max_joint_acceleration_ratio=0.0, max_continuity_gap=0.0,
                  resting_contacts_allowed=0)

    # (g) the task
    if not plan.task:
        checks["task_name"] = "not recorded"
    elif plan.task != task.name:
        fails.add("task", f"plan is for task {plan.task!r}, not {task.name!r}")

    def where(k):
        s = segs[k]
        if s.arm is None:
            return f"segment {k} ({s.kind})"
        arm = names[s.arm] if 0 <= s.arm < n else str(s.arm)
        return f"segment {k} ({s.kind}, arm {arm!r})"

    # -- structure: every arm's joints, finite; rigid object poses; times
    for k, seg in enumerate(segs):
        w = where(k)
        if len(seg.joints) != n:
            fails.add("structure", f"{w}: joints of {len(seg.joints)} arm(s), the task has {n} arms")
            continue
        if seg.arm is not None and not 0 <= seg.arm < n:
            fails.add("structure", f"{w}: 'arm' = {seg.arm} is not an arm index 0..{n - 1}")
        _check_waypoint_structure(w, seg.joints, seg.object_poses, arms, names, fails)
        t = seg.times
        if not np.all(np.isfinite(t)):
            fails.add("structure", f"{w}: times hold NaN or infinite values")
    if fails.counts.get("structure"):
        return
    bad_times = set()
    for k, seg in enumerate(segs):
        t = seg.times
        if abs(t[0]) > 1e-12:
            fails.add("time", f"{where(k)}: times must start at 0, got times[0] = {t[0]:.6g} s")
            bad_times.add(k)
        for j in np.nonzero(np.diff(t) < 0)[0]:
            fails.add("time", f"{where(k)} waypoints {j}->{j + 1}: time goes backwards "
                              f"({t[j]:.6g} s -> {t[j + 1]:.6g} s)")
            bad_times.add(k)

    lower = [np.asarray(a.lower) for a in arms]
    upper = [np.asarray(a.upper) for a in arms]
    vmax = [np.asarray(a.velocity_limits, dtype=float) for a in arms]
    amax = [np.asarray(a.acceleration_limits, dtype=float) for a in arms]

    def check_grasps(where_of, T_obj, Qs, which, verb="does not hold its grasp"):
        for i in which:
            F = arms[i].fk_batch(Qs[i])
            D = T_obj @ grasps[i]
            dp = np.linalg.norm(F[:, :3, 3] - D[:, :3, 3], axis=1)
            dr = _rotation_angles(F[:, :3, :3], D[:, :3, :3])
            checks["max_position_residual"] = max(checks["max_position_residual"], float(dp.max()))
            checks["max_rotation_residual"] = max(checks["max_rotation_residual"], float(dr.max()))
            for j in np.nonzero((dp > POSITION_TOLERANCE) | (dr > ROTATION_TOLERANCE))[0]:
                fails.add("grasp", f"{where_of(j)}: arm {names[i]!r} {verb}: fk(q) is {_small(dp[j])} m and "
                                   f"{_small(dr[j])} rad from object_pose @ grasp (tolerance "
                                   f"{POSITION_TOLERANCE:g} m, {ROTATION_TOLERANCE:g} rad)")

    # -- per segment: (a)/(b) grasps and rest, (c) limits and timing
    for k, seg in enumerate(segs):
        w = where(k)
        P, Qs, m = seg.object_poses, seg.joints, len(seg)
        at = (lambda j, w=w: f"{w} waypoint {j}")
        if seg.kind == "transfer":
            check_grasps(at, P, Qs, range(n))
        else:
            a = seg.arm
            check_grasps(at, P, Qs, [i for i in range(n) if i != a])
            if seg.kind == "release":
                check_grasps(at, P, Qs, [a], "does not hold its grasp when it releases")
            elif seg.kind == "regrasp":
                check_grasps(at, P, Qs, [a], "does not regrasp at its grasp")
            for j in range(1, m):
                dp, dr = pose_residual(P[0], P[j])
                if dp > CONTINUITY_TOLERANCE or dr > CONTINUITY_TOLERANCE:
                    fails.add("rest", f"{w} waypoint {j}: the object moves while it rests (it is {_small(dp)} m "
                                      f"and {_small(dr)} rad from the segment's first pose; tolerance "
                                      f"{CONTINUITY_TOLERANCE:g})")
            if seg.kind == "transit":
                for i in range(n):
                    if i == a:
                        continue
                    g = np.abs(Qs[i] - Qs[i][0]).max(axis=1)
                    for j in np.nonzero(g > TRANSIT_TOLERANCE)[0]:
                        fails.add("transit", f"{w} waypoint {j}: arm {names[i]!r} moves during the transit of arm "
                                             f"{names[a]!r} ({g[j]:.3g} rad from the segment's first "
                                             f"configuration; tolerance {TRANSIT_TOLERANCE:g})")
        for i in range(n):
            bad = (Qs[i] < lower[i] - LIMIT_SLACK) | (Qs[i] > upper[i] + LIMIT_SLACK)
            for j, jj in zip(*np.nonzero(bad)):
                fails.add("joint limit", f"{w} waypoint {j}: arm {names[i]!r} joint {arms[i].joint_names[jj]!r} = "
                                         f"{Qs[i][j, jj]:.6g} rad is outside its limits "
                                         f"[{lower[i][jj]:.6g}, {upper[i][jj]:.6g}]")
        if k in bad_times or m < 2:
            continue
        t = seg.times
        dt = np.diff(t)
        keep = np.nonzero(np.concatenate([dt > 0, [True]]))[0]   # the last waypoint of each run of equal times
        for i in range(n):
            dq = np.diff(Qs[i], axis=0)
            for j in np.nonzero((dt <= 0) & (np.abs(dq).max(axis=1) > TRANSIT_TOLERANCE))[0]:
                fails.add("speed", f"{w} waypoints {j}->{j + 1}: arm {names[i]!r} joints jump by "
                                   f"{np.abs(dq[j]).max():.3g} rad in zero time")
            if len(keep) < 2:
                continue
            tc, Qc = t[keep], Qs[i][keep]
            v = np.diff(Qc, axis=0) / np.diff(tc)[:, None]
            ratio = np.abs(v) / vmax[i]
            checks["max_joint_speed_ratio"] = max(checks["max_joint_speed_ratio"], float(ratio.max()))
            for r, jj in zip(*np.nonzero(ratio > 1.0 + SPEED_SLACK)):
                j0, j1 = keep[r], keep[r + 1]
                fails.add("speed", f"{w} waypoints {j0}->{j1}: arm {names[i]!r} joint {arms[i].joint_names[jj]!r} "
                                   f"moves at {abs(v[r, jj]):.4g} rad/s, above its limit {vmax[i][jj]:.4g} rad/s "
                                   f"(dt = {tc[r + 1] - tc[r]:.3g} s)")
            if len(keep) < 3:
                continue
            acc = np.diff(v, axis=0) / (0.5 * (tc[2:] - tc[:-2]))[:, None]
            with np.errstate(divide="ignore", invalid="ignore"):
                aratio = np.where(np.isfinite(amax[i]), np.abs(acc) / amax[i], 0.0)
            checks["max_joint_acceleration_ratio"] = max(checks["max_joint_acceleration_ratio"], float(aratio.max()))
            for r, jj in zip(*np.nonzero(aratio > ACCELERATION_SLACK)):
                fails.add("acceleration", f"{w} waypoint {keep[r + 1]}: arm {names[i]!r} joint "
                                          f"{arms[i].joint_names[jj]!r} accelerates at {abs(acc[r, jj]):.4g} rad/s^2, "
                                          f"above {ACCELERATION_SLACK:g} x its limit {amax[i][jj]:.4g} rad/s^2")

    # -- (d) collisions, the object on its supports
    rest_cache: dict = {}

    def hit_text(hits):
        return ", ".join(f"{a} - {b} ({kind})" for a, b, kind in hits[:6]) + (" ..." if len(hits) > 6 else "")

    def object_env_allowed(qs, T, holding):
        """Object-environment hits are allowed when the object rests on a support and,
        lifted REST_LIFT along its normal, touches nothing."""
        key = np.round(T, 12).tobytes()
        if key not in rest_cache:
            ok = False
            s = _resting_support(task, T)
            if s is not None and not support_penetrations(task, T):
                lifted = np.array(T, dtype=float)
                lifted[:3, 3] += REST_LIFT * np.asarray(task.supports[s].pose, dtype=float)[:3, 2]
                ok = not any(kind == "object-environment"
                             for _, _, kind in world.collisions(qs, object_pose=lifted, holding=holding))
            rest_cache[key] = ok
        return rest_cache[key]

    def sample_hits(qs, T, holding, resting_segment, sinking):
        """The collisions that count at one sample ([] if none). From a release to
        its regrasp, the object-environment contacts of an object sinking into a
        support are left to the sink check (reported once per segment)."""
        checks["collisions_checked"] += 1
        if not world.in_collision(qs, object_pose=T, holding=holding):
            return []
        hits = world.collisions(qs, object_pose=T, holding=holding)
        if any(kind == "object-environment" for _, _, kind in hits):
            if object_env_allowed(qs, T, holding):
                checks["resting_contacts_allowed"] += 1
                hits = [h for h in hits if h[2] != "object-environment"]
            elif resting_segment and sinking:
                hits = [h for h in hits if h[2] != "object-environment"]
        return hits

    def check_sink(k, label, T, reported):
        """True if the object at T sinks into a support; the first such sample of segment k is reported."""
        deep = support_penetrations(task, T)
        if deep and k not in reported:
            reported.add(k)
            d = deep[0]
            fails.add("support", f"{label}: the object sinks into support {d['support']!r}: a corner of "
                                 f"{d['shape']!r} at {np.round(d['corner'], 4).tolist()} is {d['depth']:.3g} m below "
                                 f"its plane (tolerance {SUPPORT_TOLERANCE:g} m)")
        return bool(deep)

    sink_reported: set = set()

    for k, seg in enumerate(segs):
        w = where(k)
        P, Qs, m = seg.object_poses, seg.joints, len(seg)
        holding = [True] * n if seg.kind == "transfer" else [i != seg.arm for i in range(n)]
        resting = seg.kind != "transfer"
        for j in range(m):
            qs = [Q[j] for Q in Qs]
            sinking = check_sink(k, f"{w} waypoint {j}", P[j], sink_reported)
            hits = sample_hits(qs, P[j], holding, resting, sinking)
            if hits:
                fails.add("collision", f"{w} waypoint {j}: collision: {hit_text(hits)}")
        for j in range(m - 1):
            qa = [Q[j] for Q in Qs]
            qb = [Q[j + 1] for Q in Qs]
            dp, dr = pose_residual(P[j], P[j + 1])
            dq = max(float(np.abs(b - a).max()) for a, b in zip(qa, qb))
            steps = max(1, math.ceil(max(dp / MAX_STEP_TRANSLATION, dr / MAX_STEP_ROTATION, dq / MAX_STEP_JOINT)))
            for s_i in range(1, steps):
                s = s_i / steps
                qs = [a + s * (b - a) for a, b in zip(qa, qb)]
                T = interpolate_pose(P[j], P[j + 1], s)
                sinking = check_sink(k, f"{w} waypoints {j}->{j + 1} (s = {s:.3f})", T, sink_reported)
                hits = sample_hits(qs, T, holding, resting, sinking)
                if hits:
                    fails.add("collision", f"{w} waypoints {j}->{j + 1} (s = {s:.3f}): collision: {hit_text(hits)}")
                    break

    # -- (e) static equilibrium at every release
    solver = statics_solver(statics)
    grip, contacts_count, checked, unchecked = [], [], 0, 0
    for k, seg in enumerate(segs):
        if seg.kind != "release":
            continue
        w = where(k)
        T = seg.object_poses[0]
        contacts = support_contacts(task, T)
        contacts_count.append(len(contacts))
        holders = [i for i in range(n) if i != seg.arm]
        eq = seg.equilibrium
        if eq and not eq.get("feasible", False):
            reason = eq.get("reason") or "no reason given"
            fails.add("statics", f"{w}: the plan records an infeasible static equilibrium ({reason})")
        try:
            res = static_equilibrium(task, T, holders, contacts, solver=statics)
        except Exception as e:   # a solver error is a failed check, not a crash
            fails.add("statics", f"{w}: the static-equilibrium check failed: {type(e).__name__}: {e}")
            continue
        if res is None:
            unchecked += 1
            continue
        checked += 1
        if not res["feasible"]:
            fails.add("statics", f"{w}: the object is not in static equilibrium with arm {names[seg.arm]!r} "
                                 f"released ({len(contacts)} support contact(s), {len(holders)} holding arm(s)): "
                                 f"{res.get('reason') or 'infeasible'}")
        else:
            grip.append(float(sum(res["grip_forces"])))
    checks["support_contacts"] = contacts_count
    checks["statics_checked"] = checked
    checks["release_grip_forces"] = grip
    if grip:
        checks["required_grip_force"] = max(grip)
    if checks["releases"] == 0:
        checks["statics"] = "no release"
    elif unchecked:
        checks["statics"] = _statics_unavailable(statics) + (f" ({checked} of {checked + unchecked} releases "
                                                             "checked without a solver)" if checked else "")
    else:
        checks["statics"] = f"{checked} release(s) checked ({solver or 'no solver needed'})"
    checks["statics_solver"] = solver

    # -- (f) continuity, start and goal
    def gap_q(a, b):
        return float(np.abs(np.asarray(a) - np.asarray(b)).max())

    for k in range(len(segs) - 1):
        a, b = segs[k].configuration(len(segs[k]) - 1), segs[k + 1].configuration(0)
        label = f"segment {k} -> {k + 1}"
        for i in range(n):
            g = gap_q(a.joints[i], b.joints[i])
            checks["max_continuity_gap"] = max(checks["max_continuity_gap"], g)
            if g > CONTINUITY_TOLERANCE:
                fails.add("continuity", f"{label}: arm {names[i]!r} joints jump by {g:.3g} rad from the end of "
                                        f"segment {k} to the start of segment {k + 1} (tolerance "
                                        f"{CONTINUITY_TOLERANCE:g})")
        dp, dr = pose_residual(a.object_pose, b.object_pose)
        checks["max_continuity_gap"] = max(checks["max_continuity_gap"], dp, dr)
        if dp > CONTINUITY_TOLERANCE or dr > CONTINUITY_TOLERANCE:
            fails.add("continuity", f"{label}: the object pose jumps by {_small(dp)} m and {_small(dr)} rad from "
                                    f"the end of segment {k} to the start of segment {k + 1} (tolerance "
                                    f"{CONTINUITY_TOLERANCE:g})")
    first = plan.start
    label = f"{where(0)} waypoint 0"
    for i in range(n):
        g = gap_q(first.joints[i], task.start_q[i])
        if g > PLAN_START_TOLERANCE:
            fails.add("start", f"{label}: arm {names[i]!r} joints are {g:.3g} rad from the task's start_q "
                               f"(tolerance {PLAN_START_TOLERANCE:g})")
    dp, dr = pose_residual(first.object_pose, task.start_pose)
    if dp > PLAN_START_TOLERANCE or dr > PLAN_START_TOLERANCE:
        fails.add("start", f"{label}: the object pose is {_small(dp)} m and {_small(dr)} rad from the task's "
                           f"start_pose (tolerance {PLAN_START_TOLERANCE:g})")
    last = len(segs) - 1
    dp, dr = pose_residual(plan.final.object_pose, task.goal_pose)
    checks["final_position_error"], checks["final_rotation_error"] = dp, dr
    if dp > GOAL_TOLERANCE or dr > GOAL_TOLERANCE:
        fails.add("goal", f"{where(last)} waypoint {len(segs[last]) - 1} (final): the object pose is {_small(dp)} m "
                          f"and {_small(dr)} rad from the task's goal_pose (tolerance {GOAL_TOLERANCE:g})")
    _check_goal_q(f"{where(last)} (final)", plan.final.joints, task, names, fails)

    # -- (f) the release / transit / regrasp sequence and the regrasp count
    released = None     # [arm, segment of its release, transits since]
    for k, seg in enumerate(segs):
        w = where(k)
        if seg.kind == "transfer":
            if released is not None:
                fails.add("sequence", f"{w}: arm {names[released[0]]!r} is released (segment {released[1]}) and has "
                                      "not regrasped; a transfer needs every arm holding")
        elif seg.kind == "release":
            if released is not None:
                fails.add("sequence", f"{w}: arm {names[released[0]]!r} is still released (segment {released[1]}); "
                                      "arms release and regrasp one at a time")
            released = [seg.arm, k, 0]
        elif seg.kind == "transit":
            if released is None or released[0] != seg.arm:
                fails.add("sequence", f"{w}: arm {names[seg.arm]!r} moves alone without having been released "
                                      "(a transit follows a release of the same arm)")
            else:
                released[2] += 1
        elif seg.kind == "regrasp":
            if released is None or released[0] != seg.arm:
                fails.add("sequence", f"{w}: arm {names[seg.arm]!r} regrasps without having been released "
                                      "(a regrasp follows a release and a transit of the same arm)")
            else:
                if released[2] == 0:
                    fails.add("sequence", f"{w}: no transit of arm {names[seg.arm]!r} since its release in segment "
                                          f"{released[1]} (a regrasp follows a release and a transit of the same arm)")
                released = None
    if released is not None:
        fails.add("sequence", f"the plan ends with arm {names[released[0]]!r} released (segment {released[1]}) "
                              "and not regrasped")
    limit = task.max_regrasps * n
    if plan.num_regrasps > limit:
        fails.add("regrasp count", f"the plan has {plan.num_regrasps} regrasp(s), more than the task's "
                                   f"max_regrasps x arms = {task.max_regrasps} x {n} = {limit}")
