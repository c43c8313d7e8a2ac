"""The checks of a complete plan (see :mod:`ikswitch.validate` for the list)."""

from __future__ import annotations

import numpy as np

from ..geometry import as_pose, pose_residual
from . import collision, params, statics
from .grasps import check_grasps, implied_object_poses, residuals, rotation_angles, runs
from .inputs import PlanData, convert_v1
from .limits import check_limits, check_rest, check_still
from .report import small
from .trajectory import Quintic, grid

__all__ = ["CONTINUITY_TOLERANCE", "GOAL_TOLERANCE", "START_TOLERANCE", "validate_plan"]

CONTINUITY_TOLERANCE = 1e-6    # rad, rad/s, rad/s^2, m: segment joins, a resting object
START_TOLERANCE = 1e-4         # m, rad: the plan's first configuration vs the task's start
GOAL_TOLERANCE = 1e-4          # m, rad: the final object pose (and goal_q) vs the task's goal
GRIPPER_ACTIONS = {"release": "open", "grasp": "close"}
# Relative slack of the object speed limits: the speeds are finite differences (second order, on the
# 2 ms grid) of single-precision forward kinematics, good to about 1e-4 of the limits.
OBJECT_SPEED_SLACK = 1e-3


class Label:
    """Names sample k of a segment: ``segment 3 (transit, arm 'right') at 4.2100 s
    (segment time 1.0300 s)``; ``short``: the plan time alone."""

    def __init__(self, where: str, t0: float, times):
        self.where, self.t0, self.times = where, t0, times

    def __call__(self, k: int, short: bool = False) -> str:
        t = float(self.times[k])
        if short:
            return f"{self.t0 + t:.4f} s"
        return f"{self.where} at {self.t0 + t:.4f} s (segment time {t:.4f} s)"


class _Context:
    """What every check of one plan needs."""

    def __init__(self, task, plan, scene, fails, checks, step):
        self.task, self.plan, self.scene, self.fails, self.checks, self.step = task, plan, scene, fails, checks, step
        self.n = len(scene.arms)
        self.names = task.arm_names
        vs, acs = params.value(task, "velocity_scaling"), params.value(task, "acceleration_scaling")
        self.object_speed = (params.value(task, "object_speed_limit"), params.value(task, "object_angular_speed_limit"))
        self.vmax = [a.velocity * vs for a in scene.arms]
        self.amax = [a.acceleration * acs for a in scene.arms]
        # A v1 plan was made without a clearance: unless the task sets one, contact is what it must avoid.
        self.clearance = params.value(task, "clearance") if plan.version >= 2 or "clearance" in task.params else 0.0
        self.v1 = plan.version == 1
        self.max_grip = params.value(task, "max_grip_force")
        self.pairs, self.movers = collision.pairs_of(scene)

    def where(self, k: int) -> str:
        s = self.plan.segments[k]
        if s.arm is None:
            return f"segment {k} ({s.kind})"
        arm = self.names[s.arm] if 0 <= s.arm < self.n else str(s.arm)
        return f"segment {k} ({s.kind}, arm {arm!r})"


def validate_plan(task, plan: PlanData, scene, fails, checks, step: float) -> None:
    ctx = _Context(task, plan, scene, fails, checks, step)
    if plan.task and plan.task != task.name:
        fails.add("task", f"plan is for task {plan.task!r}, not {task.name!r}")
    elif not plan.task:
        checks["task_name"] = "not recorded"
    if not _check_structure(ctx):
        return
    if plan.version == 1:
        plan = ctx.plan = convert_v1(plan, ctx.vmax, ctx.amax, ctx.max_grip)
        checks["converted_from_version"] = 1
    kinds = [s.kind for s in plan.segments]
    checks.update(segments=len(kinds), transfers=kinds.count("transfer"), releases=kinds.count("release"),
                  transits=kinds.count("transit"), grasps=kinds.count("grasp"),
                  waypoints=sum(len(s.times) for s in plan.segments), duration=plan.duration, grid_step=step,
                  grid_samples=0, max_position_residual=0.0, max_rotation_residual=0.0, max_joint_speed_ratio=0.0,
                  max_joint_acceleration_ratio=0.0, max_continuity_gap=0.0, clearance=ctx.clearance,
                  min_clearance=None, distance_queries=0)
    recorded = plan.stats.get("duration")
    if plan.version >= 2 and isinstance(recorded, (int, float)) and abs(recorded - plan.duration) > 1e-6:
        fails.add("stats", f"the plan's stats give a duration of {recorded:.6g} s, its segments last "
                           f"{plan.duration:.6g} s")
    starts = plan.start_times()
    for k, seg in enumerate(plan.segments):
        _check_segment(ctx, k, seg, float(starts[k]))
    _check_joins(ctx, starts)
    _check_start_and_goal(ctx)
    _check_sequence(ctx)
    _check_statics(ctx)


# ---------------------------------------------------------------------------
# Structure
# ---------------------------------------------------------------------------

def _check_structure(ctx) -> bool:
    """Arms, shapes and finite numbers, rigid object poses, times; False when the
    plan cannot be checked further."""
    fails, plan = ctx.fails, ctx.plan
    before = fails.counts.get("structure", 0)
    if plan.arms is not None:
        _check_arm_header(ctx)
    for k, seg in enumerate(plan.segments):
        w = ctx.where(k)
        if len(seg.joints) != ctx.n:
            fails.add("structure", f"{w}: joints of {len(seg.joints)} arm(s), the task has {ctx.n} arms")
            continue
        if seg.arm is not None and not 0 <= seg.arm < ctx.n:
            fails.add("structure", f"{w}: 'arm' = {seg.arm} is not an arm index 0..{ctx.n - 1}")
        for i, arm in enumerate(ctx.scene.arms):
            if seg.joints[i].shape[1] != len(arm.joints):
                fails.add("structure", f"{w}: arm {arm.name!r} joint arrays have {seg.joints[i].shape[1]} columns, "
                                       f"the arm has {len(arm.joints)} joints")
                continue
            for what, X in (("joints", seg.joints[i]), ("velocities", seg.velocities[i]),
                            ("accelerations", seg.accelerations[i])):
                if not np.all(np.isfinite(X)):
                    j = int(np.flatnonzero(~np.all(np.isfinite(X), axis=1))[0])
                    fails.add("structure", f"{w} point {j}: arm {arm.name!r} {what} hold NaN or infinite values")
        for j, T in enumerate(seg.object_poses):
            try:
                as_pose(T, "object pose", snap_tolerance=1e-6)
            except ValueError as e:
                fails.add("structure", f"{w} point {j}: {e}")
        t = seg.times
        if not np.all(np.isfinite(t)):
            fails.add("structure", f"{w}: times hold NaN or infinite values")
        elif abs(t[0]) > 1e-12:
            fails.add("structure", f"{w}: times must start at 0, got times[0] = {t[0]:.6g} s")
        elif plan.version == 1:         # v1: non-decreasing, a repeated time only for a repeated waypoint
            for j in np.flatnonzero(np.diff(t) < 0):
                fails.add("structure", f"{w} points {j}->{j + 1}: time goes backwards ({t[j]:.6g} s -> "
                                       f"{t[j + 1]:.6g} s)")
            for j in np.flatnonzero(np.diff(t) == 0):
                jump = max(float(np.abs(q[j + 1] - q[j]).max()) for q in seg.joints)
                if jump > 1e-9:
                    fails.add("structure", f"{w} points {j}->{j + 1}: the joints jump by {jump:.3g} rad in zero time")
        else:
            for j in np.flatnonzero(np.diff(t) <= 0):
                fails.add("structure", f"{w} points {j}->{j + 1}: times must increase strictly "
                                       f"({t[j]:.6g} s -> {t[j + 1]:.6g} s)")
    return fails.counts.get("structure", 0) == before


def _check_arm_header(ctx) -> None:
    arms = ctx.plan.arms
    if not isinstance(arms, (list, tuple)) or len(arms) != ctx.n:
        ctx.fails.add("structure", f"the plan's 'arms' must list the task's {ctx.n} arms, got {arms!r}")
        return
    for i, (a, model) in enumerate(zip(arms, ctx.scene.arms)):
        name = a.get("name") if isinstance(a, dict) else None
        joints = a.get("joint_names") if isinstance(a, dict) else None
        if name != model.name:
            ctx.fails.add("structure", f"the plan's arm {i} is {name!r}, the task's is {model.name!r}")
        elif joints is not None and list(joints) != model.joint_names:
            ctx.fails.add("structure", f"the plan's arm {name!r} has joints {list(joints)}, its URDF chain "
                                       f"{model.joint_names}")


# ---------------------------------------------------------------------------
# One segment
# ---------------------------------------------------------------------------

def _check_segment(ctx, k, seg, t0) -> None:
    ts = grid(seg.times, ctx.step)
    ctx.checks["grid_samples"] += len(ts)
    label, knots = Label(ctx.where(k), t0, ts), Label(ctx.where(k), t0, seg.times)
    Qs = []
    for i, arm in enumerate(ctx.scene.arms):
        Q, V, A = Quintic(seg.times, seg.joints[i], seg.velocities[i], seg.accelerations[i])(ts)
        Qs.append(Q)
        check_limits(arm, Q, V, A, ctx.vmax[i], ctx.amax[i], label, ctx.fails, ctx.checks)
        check_rest(arm, seg.velocities[i], seg.accelerations[i], (knots(0), knots(len(seg.times) - 1)), ctx.fails)
    a = seg.arm
    if seg.kind != "transfer":
        for i, arm in enumerate(ctx.scene.arms):
            if i != a or seg.kind != "transit":
                why = (f"during the transit of arm {ctx.names[a]!r}" if seg.kind == "transit"
                       else f"during the {seg.kind} (every arm is still)")
                check_still(arm, Qs[i], label, why, ctx.fails)
    poses = _object_poses(ctx, seg, ts, Qs, label, knots)
    holding = [seg.kind == "transfer" or i != a or seg.kind != "transit" for i in range(ctx.n)]
    collision.check_samples(ctx.scene, ctx.task, ctx.pairs, ctx.movers, Qs, poses, holding,
                            _support_waivers(ctx.plan.segments, k), ctx.clearance, label, ctx.fails, ctx.checks)
    if seg.kind in GRIPPER_ACTIONS:
        _check_gripper(ctx, k, seg)


def _support_waivers(segs, k) -> tuple:
    """(first, last): whether the object may near its support in the first and the last
    stretch of segment k: the lift of a transfer from a placement (or the start), its
    descent to a placement (or the goal); None (throughout) for a resting object."""
    if segs[k].kind != "transfer":
        return None
    return (k == 0 or segs[k - 1].kind != "transfer", k == len(segs) - 1 or segs[k + 1].kind != "transfer")


def _object_poses(ctx, seg, ts, Qs, label, knots) -> np.ndarray:
    """The object poses at the samples, and the grasps that hold them: in a transfer
    implied by the first arm's TCP (the others checked against it, and the recorded
    poses at the points); elsewhere the recorded pose, which must stay constant."""
    task, fails = ctx.task, ctx.fails
    P = seg.object_poses
    if seg.kind == "transfer":
        lead = ctx.names[0]
        poses = implied_object_poses(ctx.scene.tcp_poses(0, Qs[0]), task.grasps[0])
        tcps = {i: ctx.scene.tcp_poses(i, Qs[i]) for i in range(1, ctx.n)}
        if ctx.v1:      # v1 defines the closed chain at its waypoints: checked there, measured between them
            for i, F in tcps.items():
                dp, _ = residuals(F, poses @ np.asarray(task.grasps[i], dtype=float))
                ctx.checks["v1_max_residual_between_waypoints"] = max(
                    ctx.checks.get("v1_max_residual_between_waypoints", 0.0), float(dp.max()))
            check_grasps(task, {i: ctx.scene.tcp_poses(i, seg.joints[i]) for i in range(1, ctx.n)},
                         implied_object_poses(ctx.scene.tcp_poses(0, seg.joints[0]), task.grasps[0]), knots, fails,
                         ctx.checks, against=f"the object pose arm {lead!r} implies")
        else:
            check_grasps(task, tcps, poses, label, fails, ctx.checks, against=f"the object pose arm {lead!r} implies")
        if not ctx.v1:
            _check_object_speed(ctx, poses, ts, label)
        at_knots = implied_object_poses(ctx.scene.tcp_poses(0, seg.joints[0]), task.grasps[0])
        dp, dr = residuals(P, at_knots)
        for j in np.flatnonzero((dp > 1e-4) | (dr > 1e-3)):
            fails.add("grasp", f"{knots(j)}: the recorded object pose is {small(dp[j])} m and {small(dr[j])} rad from "
                               f"the pose arm {lead!r} holds it at (tolerance 0.0001 m, 0.001 rad)")
        return poses
    for j in range(1, len(P)):
        dp, dr = pose_residual(P[0], P[j])
        if dp > CONTINUITY_TOLERANCE or dr > CONTINUITY_TOLERANCE:
            fails.add("rest", f"{knots(j)}: the object moves while it rests ({small(dp)} m and {small(dr)} rad from "
                              f"the segment's first pose; tolerance {CONTINUITY_TOLERANCE:g})")
            break
    a, first, last = seg.arm, 0, len(seg.times) - 1
    holders = {i: ctx.scene.tcp_poses(i, seg.joints[i][[first, last]]) for i in range(ctx.n) if i != a}
    check_grasps(task, holders, P[[first, last]], Label(knots.where, knots.t0, seg.times[[first, last]]), fails,
                 ctx.checks)
    if seg.kind in GRIPPER_ACTIONS:
        j = first if seg.kind == "release" else last
        verb = "does not hold its grasp when it releases" if seg.kind == "release" else "does not grasp at its grasp"
        check_grasps(task, {a: ctx.scene.tcp_poses(a, seg.joints[a][[j]])}, P[[j]],
                     Label(knots.where, knots.t0, seg.times[[j]]), fails, ctx.checks, verb=verb)
    return np.repeat(P[:1], len(ts), axis=0)


def _check_object_speed(ctx, poses, ts, label) -> None:
    """The speed of the object frame's origin and its angular speed in a transfer,
    by central differences on the uniform samples of the grid (not the points in
    between, whose small spacing would magnify the forward kinematics' rounding),
    against the task's object speed limits."""
    index = np.round(ts / ctx.step)
    uniform = np.flatnonzero(np.abs(ts / ctx.step - index) < 1e-6)
    # one sample per grid time: a knot within 1e-6 steps of a grid time but not merged
    # with it (grid() merges samples a nanosecond apart) would make a nanosecond interval
    uniform = uniform[np.concatenate([[True], np.diff(index[uniform]) > 0])]
    if len(uniform) < 3:
        return
    ts, poses = ts[uniform], poses[uniform]
    label = Label(label.where, label.t0, ts)
    v = np.linalg.norm(np.gradient(poses[:, :3, 3], ts, axis=0), axis=1)
    w = np.empty(len(ts))
    w[1:-1] = rotation_angles(poses[:-2, :3, :3], poses[2:, :3, :3]) / (ts[2:] - ts[:-2])
    w[0], w[-1] = 0.0, 0.0                       # a transfer starts and ends at rest
    for values, limit, unit, what in ((v, ctx.object_speed[0], "m/s", "object_speed_limit"),
                                      (w, ctx.object_speed[1], "rad/s", "object_angular_speed_limit")):
        key = "max_object_speed" if unit == "m/s" else "max_object_angular_speed"
        ctx.checks[key] = max(ctx.checks.get(key, 0.0), float(values.max()))
        for a, b in runs(values > limit * (1 + OBJECT_SPEED_SLACK)):
            k = a + int(np.argmax(values[a:b]))
            span = "" if b - a == 1 else f" (from {label(a, short=True)} to {label(b - 1, short=True)})"
            ctx.fails.add("object speed", f"{label(k)}: the object moves at {values[k]:.4g} {unit}, above the task's "
                                          f"{what} {limit:g} {unit}{span}")


def _check_gripper(ctx, k, seg) -> None:
    g, w, fails = seg.gripper, ctx.where(k), ctx.fails
    if ctx.plan.version == 1:
        return
    want = GRIPPER_ACTIONS[seg.kind]
    if g.get("action") != want:
        fails.add("gripper", f"{w}: gripper action {g.get('action')!r}, a {seg.kind} is {want!r}")
    vals = {}
    for key in ("force", "duration", "settle"):
        v = g.get(key)
        if isinstance(v, bool) or not isinstance(v, (int, float)) or not np.isfinite(v):
            fails.add("gripper", f"{w}: gripper {key} must be a number, got {v!r}")
            return
        vals[key] = float(v)
    if vals["duration"] <= 0 or vals["settle"] < 0:
        fails.add("gripper", f"{w}: the gripper's duration must be > 0 and its settle time >= 0, got "
                             f"{vals['duration']:g} s and {vals['settle']:g} s")
    if abs(seg.duration - vals["duration"] - vals["settle"]) > 1e-6:
        fails.add("gripper", f"{w}: the segment lasts {seg.duration:.6g} s, not the gripper's duration + settle = "
                             f"{vals['duration'] + vals['settle']:.6g} s")
    if seg.kind == "grasp" and not 0 < vals["force"] <= ctx.max_grip * (1 + 1e-9):
        fails.add("gripper", f"{w}: grip force {vals['force']:g} N is outside (0, max_grip_force = "
                             f"{ctx.max_grip:g} N]")


# ---------------------------------------------------------------------------
# The whole plan
# ---------------------------------------------------------------------------

def _check_joins(ctx, starts) -> None:
    segs = ctx.plan.segments
    for k in range(len(segs) - 1):
        a, b = segs[k], segs[k + 1]
        label = f"segment {k} -> {k + 1} at {starts[k + 1]:.4f} s"
        for i, name in enumerate(ctx.names):
            for what, X, Y, unit in (("joints", a.joints, b.joints, "rad"),
                                     ("velocities", a.velocities, b.velocities, "rad/s"),
                                     ("accelerations", a.accelerations, b.accelerations, "rad/s^2")):
                g = float(np.abs(X[i][-1] - Y[i][0]).max())
                ctx.checks["max_continuity_gap"] = max(ctx.checks["max_continuity_gap"], g)
                if g > CONTINUITY_TOLERANCE:
                    ctx.fails.add("continuity", f"{label}: arm {name!r} {what} jump by {g:.3g} {unit} from the end of "
                                                f"segment {k} to the start of segment {k + 1} (tolerance "
                                                f"{CONTINUITY_TOLERANCE:g})")
        dp, dr = pose_residual(a.object_poses[-1], b.object_poses[0])
        ctx.checks["max_continuity_gap"] = max(ctx.checks["max_continuity_gap"], dp, dr)
        if dp > CONTINUITY_TOLERANCE or dr > CONTINUITY_TOLERANCE:
            ctx.fails.add("continuity", f"{label}: the object pose jumps by {small(dp)} m and {small(dr)} rad from "
                                        f"the end of segment {k} to the start of segment {k + 1} (tolerance "
                                        f"{CONTINUITY_TOLERANCE:g})")


def _check_start_and_goal(ctx) -> None:
    task, segs, fails = ctx.task, ctx.plan.segments, ctx.fails
    first, last = segs[0], segs[-1]
    label = f"{ctx.where(0)} at 0 s"
    for i, name in enumerate(ctx.names):
        g = float(np.abs(first.joints[i][0] - np.asarray(task.start_q[i])).max())
        if g > START_TOLERANCE:
            fails.add("start", f"{label}: arm {name!r} joints are {g:.3g} rad from the task's start_q "
                               f"(tolerance {START_TOLERANCE:g})")
    dp, dr = pose_residual(first.object_poses[0], task.start_pose)
    if dp > START_TOLERANCE or dr > START_TOLERANCE:
        fails.add("start", f"{label}: the object pose is {small(dp)} m and {small(dr)} rad from the task's start_pose "
                           f"(tolerance {START_TOLERANCE:g})")
    end = f"{ctx.where(len(segs) - 1)} at {ctx.plan.duration:.4f} s (final)"
    dp, dr = pose_residual(last.object_poses[-1], task.goal_pose)
    ctx.checks["final_position_error"], ctx.checks["final_rotation_error"] = dp, dr
    if dp > GOAL_TOLERANCE or dr > GOAL_TOLERANCE:
        fails.add("goal", f"{end}: the object pose is {small(dp)} m and {small(dr)} rad from the task's goal_pose "
                          f"(tolerance {GOAL_TOLERANCE:g})")
    check_goal_q(end, [q[-1] for q in last.joints], task, fails)


def check_goal_q(where, final_joints, task, fails) -> None:
    """The final joints against the task's designated goal configuration, if it has one."""
    if task.goal_q is None:
        return
    for q, g, spec in zip(final_joints, task.goal_q, task.arms):
        gap = float(np.abs(np.asarray(q) - np.asarray(g)).max())
        if gap > GOAL_TOLERANCE:
            fails.add("goal", f"{where}: arm {spec.name!r} joints are {gap:.3g} rad from the task's goal_q "
                              f"(tolerance {GOAL_TOLERANCE:g})")


def _check_sequence(ctx) -> None:
    """Release, transit(s), grasp of one arm at a time, no transfer while an arm is
    released; the IK switches (the groups of segments between transfers) counted
    against the task's max_regrasps."""
    fails, names = ctx.fails, ctx.names
    released = None                  # [arm, segment of its release, transits since]
    switches = []                    # [first, last] segment of each IK switch
    for k, seg in enumerate(ctx.plan.segments):
        w = ctx.where(k)
        if seg.kind != "transfer" and (not switches or switches[-1][1] != k - 1):
            switches.append([k, k])
        elif seg.kind != "transfer":
            switches[-1][1] = k
        if seg.kind == "transfer":
            if released is not None:
                fails.add("sequence", f"{w}: arm {names[released[0]]!r} is released (segment {released[1]}) and has "
                                      "not grasped again; a transfer needs every arm holding")
        elif seg.kind == "release":
            if released is not None:
                fails.add("sequence", f"{w}: arm {names[released[0]]!r} is still released (segment {released[1]}); "
                                      "arms release and grasp one at a time")
            released = [seg.arm, k, 0]
        elif released is None or released[0] != seg.arm:
            fails.add("sequence", f"{w}: arm {names[seg.arm]!r} {'moves alone' if seg.kind == 'transit' else 'grasps'} "
                                  f"without having been released (release, transit, grasp of one arm)")
        elif seg.kind == "transit":
            released[2] += 1
        else:
            if released[2] == 0:
                fails.add("sequence", f"{w}: no transit of arm {names[seg.arm]!r} since its release in segment "
                                      f"{released[1]} (release, transit, grasp of one arm)")
            released = None
    if released is not None:
        fails.add("sequence", f"the plan ends with arm {names[released[0]]!r} released (segment {released[1]})")
    ctx.checks["ik_switches"] = len(switches)
    if len(switches) > ctx.task.max_regrasps:
        where = "segments " + ", ".join(f"{a}-{b}" for a, b in switches)
        fails.add("IK-switch count", f"the plan has {len(switches)} IK switch(es) ({where}), more than the task's "
                                   f"max_regrasps = {ctx.task.max_regrasps}")


def _check_statics(ctx) -> None:
    """Static equilibrium at every release: the object on its support contacts, held
    by the other arms, each squeezing at most with the force it last closed with
    (and max_grip_force)."""
    scene, task, fails = ctx.scene, ctx.task, ctx.fails
    pads = [arm.pad_half_length for arm in scene.arms]
    grip = {i: ctx.max_grip for i in range(ctx.n)}
    contacts_count, forces = [], []
    for k, seg in enumerate(ctx.plan.segments):
        if seg.kind == "grasp" and isinstance(seg.gripper.get("force"), (int, float)):
            grip[seg.arm] = min(ctx.max_grip, float(seg.gripper["force"]))
        if seg.kind != "release":
            continue
        w, T = ctx.where(k), seg.object_poses[0]
        if seg.equilibrium and not seg.equilibrium.get("feasible", False):
            fails.add("statics", f"{w}: the plan records an infeasible static equilibrium "
                                 f"({seg.equilibrium.get('reason') or 'no reason given'})")
        contacts = statics.support_contacts(task, T, scene.object_shape)
        contacts_count.append(len(contacts))
        holders = [i for i in range(ctx.n) if i != seg.arm]
        r = statics.static_equilibrium(task, T, holders, contacts, scene.object_shape, pads, grip)
        if r["feasible"]:
            forces.append(float(sum(r["grip_forces"])))
        else:
            fails.add("statics", f"{w}: the object is not in static equilibrium with arm {ctx.names[seg.arm]!r} "
                                 f"released ({len(contacts)} support contact(s), {len(holders)} holding arm(s)): "
                                 f"{r['reason']}")
    ctx.checks.update(support_contacts=contacts_count, release_grip_forces=forces)
    if forces:
        ctx.checks["required_grip_force"] = max(forces)
    ctx.checks["statics"] = (f"{len(contacts_count)} release(s) checked (HiGHS, {statics.CONE_EDGES}-edge friction "
                             "pyramids)" if contacts_count else "no release")
