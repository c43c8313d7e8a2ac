"""Plans in file format version 2 built by hand for the validator's tests: every
segment timed rest to rest, the transfers sampled densely with exact joint
velocities and accelerations (differential kinematics), so that the closed
chain holds between the points too.

Built with the planner's own kinematics (``ikswitch.Arm``): these are test
inputs, checked by the validator with its own (PyBullet) models.
"""

from __future__ import annotations

import math

import numpy as np

from ikswitch.geometry import translation

REST_Z = 0.017          # object frame height when the L-shape (0.034 thick) lies on the board z = 0
GRIPPER = {"duration": 0.4, "settle": 0.2, "force": 60.0}


def profile(t, T):
    """Rest-to-rest quintic s(t) on [0, T]: s, ds/dt, d2s/dt2."""
    u = np.clip(np.asarray(t, dtype=float) / T, 0.0, 1.0)
    s = u ** 3 * (10 - 15 * u + 6 * u * u)
    sd = 30 * u ** 2 * (1 - u) ** 2 / T
    sdd = 60 * u * (1 - u) * (1 - 2 * u) / T ** 2
    return s, sd, sdd


def _track(arm, T, q):
    r = arm.diff_ik(T, q, max_iterations=50, tolerance_sq=1e-24)
    assert r["status"] == "converged", r
    return np.asarray(r["q"])


def transfer(task, arms, q0, T0, d, duration, knot_dt=0.02) -> tuple:
    """The object translated by d (world) from T0 in ``duration`` s, every arm
    holding it: a v2 segment dict and the final joints."""
    d = np.asarray(d, dtype=float)
    n = max(2, int(math.ceil(duration / knot_dt)))
    times = np.linspace(0.0, duration, n + 1)
    s, sd, sdd = profile(times, duration)
    q = [np.asarray(x, dtype=float) for x in q0]
    J, V, A, poses = [[] for _ in arms], [[] for _ in arms], [[] for _ in arms], []
    for k in range(len(times)):
        T = translation(*(d * s[k])) @ T0
        poses.append(T)
        for i, (arm, G) in enumerate(zip(arms, task.grasps)):
            q[i] = _track(arm, T @ G, q[i])
            jac = arm.jacobian(q[i])
            v = np.linalg.lstsq(jac, np.concatenate([d * sd[k], np.zeros(3)]), rcond=None)[0]   # least norm (7 joints)
            eps = 1e-6
            jdot = (arm.jacobian(q[i] + eps * v) - arm.jacobian(q[i] - eps * v)) / (2 * eps)
            a = np.linalg.lstsq(jac, np.concatenate([d * sdd[k], np.zeros(3)]) - jdot @ v, rcond=None)[0]
            J[i].append(q[i].copy())
            V[i].append(v)
            A[i].append(a)
    seg = {"kind": "transfer", "arm": None, "times": times.tolist(), "object_poses": np.array(poses).tolist(),
           "joints": [np.array(x).tolist() for x in J], "velocities": [np.array(x).tolist() for x in V],
           "accelerations": [np.array(x).tolist() for x in A]}
    return seg, [np.array(x[-1]) for x in J], poses[-1]


def hold(kind, arm, qs, T, gripper=None) -> dict:
    """A release or grasp of ``arm``: every arm still for the gripper's duration + settle."""
    g = dict(GRIPPER, **(gripper or {}))
    g["action"] = "open" if kind == "release" else "close"
    total = g["duration"] + g["settle"]
    z = [np.zeros((2, len(q))).tolist() for q in qs]
    return {"kind": kind, "arm": arm, "times": [0.0, total], "object_poses": [np.asarray(T).tolist()] * 2,
            "joints": [[np.asarray(q).tolist()] * 2 for q in qs], "velocities": z, "accelerations": z,
            "gripper": g}


def joint_moves(qs, arm, targets, T, durations, knots=8) -> dict:
    """A transit of ``arm``: straight joint-space moves through ``targets``, each rest
    to rest in its duration, the other arms still."""
    times, J, V, A = [0.0], [[np.asarray(qs[arm], dtype=float)]], [[np.zeros(len(qs[arm]))]], \
        [[np.zeros(len(qs[arm]))]]
    q = np.asarray(qs[arm], dtype=float)
    for target, dur in zip(targets, durations):
        delta = np.asarray(target, dtype=float) - q
        t = np.linspace(0.0, dur, knots + 1)[1:]
        s, sd, sdd = profile(t, dur)
        t0 = times[-1]
        for k in range(len(t)):
            times.append(t0 + t[k])
            J[0].append(q + delta * s[k])
            V[0].append(delta * sd[k])
            A[0].append(delta * sdd[k])
        q = np.asarray(target, dtype=float)
    m = len(times)
    joints = [np.array(J[0]) if i == arm else np.repeat(np.asarray(x, dtype=float)[None], m, axis=0)
              for i, x in enumerate(qs)]
    vel = [np.array(V[0]) if i == arm else np.zeros((m, len(x))) for i, x in enumerate(qs)]
    acc = [np.array(A[0]) if i == arm else np.zeros((m, len(x))) for i, x in enumerate(qs)]
    return {"kind": "transit", "arm": arm, "times": times, "object_poses": [np.asarray(T).tolist()] * m,
            "joints": [x.tolist() for x in joints], "velocities": [x.tolist() for x in vel],
            "accelerations": [x.tolist() for x in acc]}


def retreat(arms, q, arm, distance=0.05):
    """The joints of ``arm`` with its TCP ``distance`` back along -TCP z."""
    a = arms[arm]
    return _track(a, a.fk(q) @ translation(0, 0, -distance), q)


def ik_switch(task, arms, qs, T, arm, retreat_distance=0.05, duration=1.0, via=None) -> list:
    """Release, transit (retreat and come back, or through ``via`` joint vectors), grasp of ``arm``."""
    back = retreat(arms, qs[arm], arm, retreat_distance)
    targets = [back, qs[arm]] if via is None else list(via)
    return [hold("release", arm, qs, T), joint_moves(qs, arm, targets, T, [duration] * len(targets)),
            hold("grasp", arm, qs, T)]


def plan_dict(task, arms, segments) -> dict:
    duration = float(sum(s["times"][-1] for s in segments))
    return {"format": "ikswitch-plan", "version": 2, "task": task.name, "stats": {"duration": duration},
            "arms": [{"name": spec.name, "joint_names": list(a.joint_names)} for spec, a in zip(task.arms, arms)],
            "segments": segments}


def lshape_plan(task, arms, rest_z=REST_Z, released=(1,), lift=0.10, placements=1, descent=2.0):
    """Lower the L-shape from its start straight down to ``rest_z``, IK-switch the
    arms ``released`` (one after the other) there and lift it ``lift``;
    ``placements`` > 1 repeats the lowering and switching. Returns (task with the
    final pose as its goal, plan dict)."""
    T = np.asarray(task.start_pose, dtype=float)
    qs = [np.asarray(q, dtype=float) for q in task.start_q]
    segs = []
    for p in range(placements):
        drop = rest_z - T[2, 3]
        seg, qs, T = transfer(task, arms, qs, T, [0, 0, drop], descent)
        segs.append(seg)
        for a in released:
            segs += ik_switch(task, arms, qs, T, a)
        if p < placements - 1:
            seg, qs, T = transfer(task, arms, qs, T, [0, 0, lift], descent)
            segs.append(seg)
    seg, qs, T = transfer(task, arms, qs, T, [0, 0, lift], descent)
    segs.append(seg)
    return task.replace(goal_pose=T), plan_dict(task, arms, segs)
