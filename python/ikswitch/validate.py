"""An independent check of a stage-1 global path against its task.

:func:`validate` re-checks a :class:`ikswitch.paths.GlobalPath` from scratch,
with numpy, :meth:`ikswitch.Arm.fk` and :class:`ikswitch.CollisionWorld` only
(no planner code)::

    report = ikswitch.validate(task, result)     # result.global_path, a GlobalPath, a dict or a JSON file
    if not report:
        print(report)                            # every failure, naming the transfer/regrasp and waypoint
    report.checks["max_position_residual"]

Checks, for every transfer k and waypoint j (and every regrasp):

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
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from .geometry import as_pose, interpolate_pose, pose_residual
from .paths import GlobalPath

__all__ = ["ValidationReport", "validate"]

POSITION_TOLERANCE = 1e-4      # m, grasp residual
ROTATION_TOLERANCE = 1e-3      # rad, grasp residual
CONTINUITY_TOLERANCE = 1e-6    # rad / m / rad, joints and object pose at joints of the path
GOAL_TOLERANCE = 1e-4          # m and rad, final object pose vs the goal
MAX_STEP_TRANSLATION = 0.005   # m, object translation between collision samples
MAX_STEP_ROTATION = 0.01       # rad, object rotation between collision samples
MAX_STEP_JOINT = 0.01          # rad, joint motion between collision samples
LIMIT_SLACK = 1e-9             # rad, joint limits and speed ratio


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
        if "transfers" in c:
            parts.append(f"{c['transfers']} transfer(s), {c['regrasps']} regrasp(s), {c['waypoints']} waypoints")
        if "max_position_residual" in c:
            parts.append(f"max grasp residual {c['max_position_residual']:.2g} m, {c['max_rotation_residual']:.2g} rad")
            parts.append(f"max joint speed {100 * c['max_joint_speed_ratio']:.0f}% of the limit")
            parts.append(f"{c['collisions_checked']} collision samples checked")
        summary = "; ".join(parts)
        if self.ok:
            return f"valid global path: {summary}"
        lines = [f"INVALID global path: {len(self.failures)} failure(s)" + (f" ({summary})" if summary else "")]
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


def _load(result_or_path: Any) -> GlobalPath:
    """The GlobalPath of a result, a GlobalPath, a dict or a JSON/YAML file; raises ValueError if malformed."""
    x = result_or_path
    if isinstance(x, GlobalPath):
        return x
    if isinstance(x, (str, os.PathLike)):
        p = Path(x)
        try:
            text = p.read_text()
        except OSError as e:
            raise FileNotFoundError(f"cannot read global path file {str(p)!r}: {e.strerror or e}") from None
        try:
            x = json.loads(text)
        except json.JSONDecodeError:
            import yaml

            try:
                x = yaml.safe_load(text)
            except yaml.YAMLError as e:
                raise ValueError(f"{str(p)!r} is neither JSON nor YAML: {e}") from None
    if isinstance(x, Mapping):
        if "global_path" in x and "transfers" not in x:
            if x["global_path"] is None:
                raise ValueError("the result has no global path")
            return _load(x["global_path"])
        return GlobalPath.from_dict(dict(x))
    if hasattr(x, "global_path"):
        if x.global_path is None:
            raise ValueError("the result has no global path")
        return _load(x.global_path)
    raise TypeError(f"validate: expected a result with .global_path, a GlobalPath, a dict or a file path, "
                    f"got {type(result_or_path).__name__}")


def validate(task, result_or_path, *, max_listed: int = 10) -> ValidationReport:
    """Check a stage-1 global path against ``task`` (a :class:`ikswitch.tasks.Task`
    or the name/path of one); see the module docstring for the checks.

    ``result_or_path``: an object with a ``global_path`` attribute (a planner
    result), a :class:`GlobalPath`, a dict of the same shape (``GlobalPath.to_dict``,
    possibly under a ``"global_path"`` key) or the path of a JSON file of one.
    At most ``max_listed`` failures of each kind are listed.
    """
    if isinstance(task, (str, os.PathLike)):
        from . import tasks as _tasks

        task = _tasks.load(task)
    fails = _Failures(max_listed)
    checks = {"max_position_residual": 0.0, "max_rotation_residual": 0.0, "max_joint_speed_ratio": 0.0,
              "collisions_checked": 0}

    def report():
        return ValidationReport(ok=not fails, failures=fails.result(), checks=checks)

    try:
        path = _load(result_or_path)
    except ValueError as e:
        fails.add("structure", f"malformed global path: {e}")
        return report()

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
        for i, Q in enumerate(tr.joints):
            if Q.shape[1] != arms[i].dof:
                fails.add("structure", f"{where}: arm {names[i]!r} joint arrays have {Q.shape[1]} columns, "
                                       f"the arm has {arms[i].dof} joints")
            elif not np.all(np.isfinite(Q)):
                j = int(np.nonzero(~np.all(np.isfinite(Q), axis=1))[0][0])
                fails.add("structure", f"{where} waypoint {j}: arm {names[i]!r} joints hold NaN or infinite values")
        for j, T in enumerate(tr.object_poses):
            try:
                as_pose(T, "object pose", snap_tolerance=1e-6)
            except ValueError as e:
                fails.add("structure", f"{where} waypoint {j}: {e}")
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
        return report()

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
    if len(path.regrasps) > task.max_regrasps:
        fails.add("regrasp count", f"the path has {len(path.regrasps)} regrasp(s), more than the task's "
                                   f"max_regrasps = {task.max_regrasps}")
    checks.setdefault("max_continuity_gap", 0.0)
    return report()
