"""Plans made by hand for the tests: the L-shape lowered onto the board, one arm
released, moved away and back, regrasped, the object lifted (the planner's raw,
geometric form; ikswitch.timing.time_plan times it)."""

import numpy as np

from ikswitch.geometry import translation
from ikswitch.validate import static_equilibrium, support_contacts

REST_Z = 0.017          # object frame height when the L-shape (0.034 thick) lies on the board z = 0
# Lying flat on the board the L-shape has the fingertips of the grasps from above 2 mm over the
# board, inside the default 3 mm clearance (the planner places it tilted instead): the hand-built
# plans' task keeps this clearance.
CLEARANCE = 0.001
# The hand-built plans put it 1 um into the board (within the 1e-4 m support tolerance), so
# that the collision checks see the contact: the timed plan's object pose is where the
# leader's hand holds it, which rounding may otherwise leave a hair above the board.
TOUCH = 1e-6


def track(task, arms, q0, poses):
    """Every arm's joints following the object poses by differential IK from q0."""
    configs = [list(q0)]
    for T in poses[1:]:
        new = []
        for arm, G, q in zip(arms, task.grasps, configs[-1]):
            r = arm.diff_ik(T @ G, q, max_iterations=20, tolerance_sq=1e-12)
            assert r["status"] == "converged", r
            new.append(r["q"])
        configs.append(new)
    return [np.array([c[i] for c in configs]) for i in range(len(arms))]


def geometric(kind, arm, poses, joints, contacts=(), equilibrium=None):
    """A segment of a geometric plan (the planner's raw form: waypoints only)."""
    return {"kind": kind, "arm": arm, "object_poses": np.asarray(poses), "joints": [np.asarray(q) for q in joints],
            "contacts": list(contacts), "equilibrium": equilibrium or {}}


def build_geometry(task, arms, rest_z=REST_Z - TOUCH, steps=20, lift=0.10, released=1):
    """Lower the object from the start straight down to height rest_z (on the board
    for REST_Z), release arm `released` (equilibrium computed when a solver is
    available), retreat it 5 cm along -TCP z and come back down the same way,
    grasp, and lift the object `lift` m. Returns (task with the final pose as its
    goal and a clearance of CLEARANCE, geometric plan)."""
    T0 = np.asarray(task.start_pose)
    down = [translation(0, 0, (rest_z - T0[2, 3]) * k / steps) @ T0 for k in range(steps + 1)]
    J0 = track(task, arms, task.start_q, down)
    T = down[-1]
    q = [J[-1] for J in J0]
    contacts = support_contacts(task, T)
    eq = static_equilibrium(task, T, [i for i in range(len(arms)) if i != released], contacts)
    eq = {} if eq is None else {k: eq[k] for k in ("feasible", "support_forces", "finger_forces", "grip_forces")}
    a = arms[released]
    tcp = a.fk(q[released])
    path = [q[released]]
    for k in range(1, 11):
        r = a.diff_ik(tcp @ translation(0, 0, -0.05 * k / 10), path[-1], max_iterations=20, tolerance_sq=1e-12)
        assert r["status"] == "converged", r
        path.append(r["q"])
    moving = np.concatenate([np.array(path), np.array(path)[-2::-1]])      # up and straight back down
    m = len(moving)
    ups = [translation(0, 0, lift * k / steps) @ T for k in range(steps + 1)]
    J1 = track(task, arms, q, ups)
    one = [x[None] for x in q]
    segs = [geometric("transfer", None, down, J0),
            geometric("release", released, T[None], one, contacts, eq),
            geometric("transit", released, np.repeat(T[None], m, axis=0),
                      [moving if i == released else np.repeat(q[i][None], m, axis=0) for i in range(len(arms))]),
            geometric("grasp", released, T[None], one),
            geometric("transfer", None, ups, J1)]
    return task.replace(goal_pose=ups[-1], params={**task.params, "clearance": CLEARANCE}), {"segments": segs}
