"""The checks of a stage-1 global path (see :mod:`ikswitch.validate`): its
transfers are geometric, joints linear between waypoints, so the closed chain
is checked at the waypoints and collisions at interpolated samples."""

from __future__ import annotations

import math

import numpy as np

from ..geometry import as_pose, interpolate_pose, pose_residual
from . import collision, params
from .grasps import check_grasps
from .limits import LIMIT_SLACK
from .plan import GOAL_TOLERANCE, check_goal_q
from .report import small

__all__ = ["validate_path"]

CONTINUITY_TOLERANCE = 1e-6    # rad / m: joints and object pose at the joins, the start
MAX_STEP_TRANSLATION = 0.005   # m, object translation between collision samples
MAX_STEP_ROTATION = 0.01       # rad, object rotation between collision samples
MAX_STEP_JOINT = 0.01          # rad, joint motion between collision samples


def validate_path(task, path, scene, fails, checks) -> None:
    arms, names, n = scene.arms, task.arm_names, len(scene.arms)
    checks.update(transfers=len(path.transfers), switches=len(path.switches),
                  waypoints=sum(len(t) for t in path.transfers), max_position_residual=0.0,
                  max_rotation_residual=0.0, max_joint_speed_ratio=0.0, max_continuity_gap=0.0,
                  clearance=params.value(task, "clearance"), min_clearance=None,
                  distance_queries=0)
    if not _structure(path, arms, names, n, fails):
        return
    for k, tr in enumerate(path.transfers):
        _transfer(task, scene, k, tr, fails, checks)
    _joins(task, path, scene, fails, checks)
    final = path.transfers[-1].object_poses[-1]
    dp, dr = pose_residual(final, task.goal_pose)
    checks["final_position_error"], checks["final_rotation_error"] = dp, dr
    last = f"transfer {len(path.transfers) - 1} waypoint {len(path.transfers[-1]) - 1} (final)"
    if dp > GOAL_TOLERANCE or dr > GOAL_TOLERANCE:
        fails.add("goal", f"{last}: the object pose is {small(dp)} m and {small(dr)} rad from the task's goal_pose "
                          f"(tolerance {GOAL_TOLERANCE:g})")
    check_goal_q("the final waypoint", path.transfers[-1].configuration(len(path.transfers[-1]) - 1), task, fails)
    if len(path.switches) > task.max_regrasps:
        fails.add("IK-switch count", f"the path has {len(path.switches)} IK switch(es), more than the task's "
                                   f"max_regrasps = {task.max_regrasps}")


def _structure(path, arms, names, n, fails) -> bool:
    """One joint array per arm, of the arm's size, finite values; rigid object poses; arm indices."""
    for k, tr in enumerate(path.transfers):
        where = f"transfer {k}"
        if len(tr.joints) != n:
            fails.add("structure", f"{where}: {len(tr.joints)} joint arrays, the task has {n} arms")
            continue
        for i, Q in enumerate(tr.joints):
            if Q.shape[1] != len(arms[i].joints):
                fails.add("structure", f"{where}: arm {names[i]!r} joint arrays have {Q.shape[1]} columns, "
                                       f"the arm has {len(arms[i].joints)} joints")
            elif not np.all(np.isfinite(Q)):
                j = int(np.flatnonzero(~np.all(np.isfinite(Q), axis=1))[0])
                fails.add("structure", f"{where} waypoint {j}: arm {names[i]!r} joints hold NaN or infinite values")
        for j, T in enumerate(tr.object_poses):
            try:
                as_pose(T, "object pose", snap_tolerance=1e-6)
            except ValueError as e:
                fails.add("structure", f"{where} waypoint {j}: {e}")
    for k, rg in enumerate(path.switches):
        where = f"IK switch {k}"
        for label, qs in (("before", rg.before), ("after", rg.after)):
            if len(qs) != n:
                fails.add("structure", f"{where}: '{label}' has {len(qs)} joint vectors, the task has {n} arms")
                continue
            for i, q in enumerate(qs):
                if len(q) != len(arms[i].joints) or not np.all(np.isfinite(q)):
                    fails.add("structure", f"{where}: '{label}' joint vector of arm {names[i]!r} must be "
                                           f"{len(arms[i].joints)} finite numbers, got {q.tolist()}")
        try:
            as_pose(rg.object_pose, "object pose", snap_tolerance=1e-6)
        except ValueError as e:
            fails.add("structure", f"{where}: {e}")
        if any(not 0 <= a < n for a in rg.arms) or len(set(rg.arms)) != len(rg.arms) or not rg.arms:
            fails.add("structure", f"{where}: 'arms' must list distinct arm indices 0..{n - 1}, got {rg.arms}")
    return not fails


def _limits(where_of, arms, names, Qs, fails) -> None:
    for i, (arm, Q) in enumerate(zip(arms, Qs)):
        bad = (Q < arm.lower - LIMIT_SLACK) | (Q > arm.upper + LIMIT_SLACK)
        for j, jj in zip(*np.nonzero(bad)):
            fails.add("joint limit", f"{where_of(j)}: arm {names[i]!r} joint {arm.joint_names[jj]!r} = "
                                     f"{Q[j, jj]:.6g} rad is outside its limits [{arm.lower[jj]:.6g}, "
                                     f"{arm.upper[jj]:.6g}]")


def _transfer(task, scene, k, tr, fails, checks) -> None:
    arms, names = scene.arms, task.arm_names
    P, Qs, t = tr.object_poses, tr.joints, tr.times
    if not np.all(np.isfinite(t)):
        fails.add("time", f"transfer {k}: times hold NaN or infinite values")
    elif abs(t[0]) > 1e-12:
        fails.add("time", f"transfer {k}: times must start at 0, got times[0] = {t[0]:.6g} s")
    tcps = {i: scene.tcp_poses(i, Q) for i, Q in enumerate(Qs)}
    check_grasps(task, tcps, P, lambda j, short=False: f"transfer {k} waypoint {j}", fails, checks, group=False)
    _limits(lambda j: f"transfer {k} waypoint {j}", arms, names, Qs, fails)
    dt = np.diff(t)
    for j in np.flatnonzero(dt < 0):
        fails.add("time", f"transfer {k} segment {j}->{j + 1}: time goes backwards ({t[j]:.6g} s -> {t[j + 1]:.6g} s)")
    moving = np.flatnonzero(dt > 0)
    for i, (arm, Q) in enumerate(zip(arms, Qs)):
        if len(moving) == 0:
            continue
        dq = np.abs(np.diff(Q, axis=0))[moving]
        ratio = dq / dt[moving, None] / arm.velocity
        checks["max_joint_speed_ratio"] = max(checks["max_joint_speed_ratio"], float(ratio.max()))
        for r, jj in zip(*np.nonzero(ratio > 1.0 + LIMIT_SLACK)):
            j = moving[r]
            fails.add("speed", f"transfer {k} segment {j}->{j + 1}: arm {names[i]!r} joint {arm.joint_names[jj]!r} "
                               f"moves at {dq[r, jj] / dt[j]:.4g} rad/s, above its limit {arm.velocity[jj]:.4g} rad/s "
                               f"(dt = {dt[j]:.3g} s)")
    samples, poses, labels = _interpolate(P, Qs, k)
    pairs, movers = collision.pairs_of(scene)
    collision.check_samples(scene, task, pairs, movers, samples, poses, [True] * len(arms), (True, True),
                            checks["clearance"],
                            lambda s, short=False: labels[s], fails, checks)


def _interpolate(P, Qs, k) -> tuple:
    """Samples between the waypoints (joints linearly, the object geodesically) such
    that no sample moves the object more than 5 mm or 0.01 rad, nor a joint more
    than 0.01 rad."""
    joints, poses, labels = [[Q[0]] for Q in Qs], [P[0]], [f"transfer {k} waypoint 0"]
    for j in range(len(P) - 1):
        dp, dr = pose_residual(P[j], P[j + 1])
        dq = max(float(np.abs(Q[j + 1] - Q[j]).max()) for Q in Qs)
        steps = max(1, math.ceil(max(dp / MAX_STEP_TRANSLATION, dr / MAX_STEP_ROTATION, dq / MAX_STEP_JOINT)))
        for s_i in range(1, steps + 1):
            s = s_i / steps
            for out, Q in zip(joints, Qs):
                out.append(Q[j] + s * (Q[j + 1] - Q[j]))
            poses.append(interpolate_pose(P[j], P[j + 1], s) if s_i < steps else P[j + 1])
            labels.append(f"transfer {k} waypoint {j + 1}" if s_i == steps else
                          f"transfer {k} segment {j}->{j + 1} (s = {s:.3f})")
    return [np.array(x) for x in joints], np.array(poses), labels


def _joins(task, path, scene, fails, checks) -> None:
    names, n = task.arm_names, len(scene.arms)

    def compare_config(where, qs, ref, ref_label):
        for i in range(n):
            g = float(np.abs(np.asarray(qs[i]) - np.asarray(ref[i])).max())
            checks["max_continuity_gap"] = max(checks["max_continuity_gap"], g)
            if g > CONTINUITY_TOLERANCE:
                fails.add("continuity", f"{where}: arm {names[i]!r} joints are {g:.3g} rad from {ref_label} "
                                        f"(tolerance {CONTINUITY_TOLERANCE:g})")

    def compare_pose(where, T, ref, ref_label):
        dp, dr = pose_residual(T, ref)
        checks["max_continuity_gap"] = max(checks["max_continuity_gap"], dp, dr)
        if dp > CONTINUITY_TOLERANCE or dr > CONTINUITY_TOLERANCE:
            fails.add("continuity", f"{where}: the object pose is {small(dp)} m and {small(dr)} rad from {ref_label} "
                                    f"(tolerance {CONTINUITY_TOLERANCE:g})")

    first = path.transfers[0]
    compare_config("transfer 0 waypoint 0", first.configuration(0), task.start_q, "the task's start_q")
    compare_pose("transfer 0 waypoint 0", first.object_poses[0], task.start_pose, "the task's start_pose")
    pairs, movers = collision.pairs_of(scene)
    for k, rg in enumerate(path.switches):
        where = f"IK switch {k}"
        prev, nxt = path.transfers[k], path.transfers[k + 1]
        compare_pose(where, rg.object_pose, prev.object_poses[-1], f"the end of transfer {k}")
        compare_pose(where, rg.object_pose, nxt.object_poses[0], f"the start of transfer {k + 1}")
        compare_config(f"{where} 'before'", rg.before, prev.configuration(len(prev) - 1), f"the end of transfer {k}")
        compare_config(f"{where} 'after'", rg.after, nxt.configuration(0), f"the start of transfer {k + 1}")
        for i in range(n):
            g = float(np.abs(rg.after[i] - rg.before[i]).max())
            if i not in rg.arms and g > CONTINUITY_TOLERANCE:
                fails.add("IK switch", f"{where}: arm {names[i]!r} is not in the IK switch's arms {rg.arms} but its joints "
                                     f"change by {g:.3g} rad between 'before' and 'after'")
        after = [np.asarray(q)[None] for q in rg.after]
        check_grasps(task, {i: scene.tcp_poses(i, after[i]) for i in range(n)}, rg.object_pose[None],
                     lambda j, short=False: f"{where} 'after'", fails, checks)
        _limits(lambda j: f"{where} 'after'", scene.arms, names, after, fails)
        collision.check_samples(scene, task, pairs, movers, after, rg.object_pose[None], [True] * n, None,
                                checks["clearance"], lambda s, short=False: f"{where} 'after'", fails, checks)
