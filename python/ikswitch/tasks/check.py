"""Is a task sound before it is planned? :func:`check_task` (``Task.check()``,
``ikswitch check TASK``) reports, for the start and the goal:

* per arm, the IK solutions of its grasp (within the limits), and how many IK
  combinations there are and how many of them are collision free with the object
  held by every arm;
* the nearest pairs of bodies, per pair of owners (an arm's own links, two arms,
  an arm and the object, an arm and the environment, the object and the
  environment), with their distances, at the start configuration and at the
  goal's best combination;
* the object's mass and centre of mass (object frame and world);
* the support placements stage 2 would try near the start and the goal (the
  object on a support through a vertex, edge or face of its convex hull) and how
  many of them are in static equilibrium with each arm released in turn;
* whether the goal is trivially connected (a straight closed-chain tracking from
  the start reaches it), connected without IK switches (the planner with a
  IK-switch limit of 0 finds a path), or needs IK switches (it does not within its
  share of the time budget, and the planner at the task's limit does);
* a picture of the start and of the goal scene (PyBullet's TinyRenderer,
  headless), written next to the report.

Every problem is reported with the task-file field to change.
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

__all__ = ["CheckReport", "Problem", "check_task", "connectivity", "render_scene"]

#: How many nearest pairs the report lists per scene.
NEAREST_PAIRS = 6


@dataclass
class Problem:
    """A problem of the task: the field to change and what is wrong."""

    field: str
    message: str
    severity: str = "error"     # "error": planning cannot work as asked; "warning": it may, but look

    def __str__(self):
        return f"{self.severity}: field {self.field!r}: {self.message}"


@dataclass
class CheckReport:
    """What :func:`check_task` found (``str()`` is the text report, ``to_dict()`` JSON)."""

    task: str
    arms: list = field(default_factory=list)            # per arm: name, model, dof, start/goal IK solutions
    combinations: dict = field(default_factory=dict)    # {"start"/"goal": {"total": n, "collision_free": n}}
    start_q_chosen: bool = False
    nearest_pairs: dict = field(default_factory=dict)   # {"start"/"goal": [(a, b, kind, distance m), ...]}
    object: dict = field(default_factory=dict)          # mass, com (object frame), com_world at start / goal
    placements: dict = field(default_factory=dict)      # {"start"/"goal": {"found": n, "by_type": {...}, "equilibrium": {arm: n}}}
    connectivity: dict = field(default_factory=dict)    # {"verdict": ..., "tracking": ..., "limit0": ..., "switches": ...}
    images: dict = field(default_factory=dict)          # {"start"/"goal": path}
    problems: list = field(default_factory=list)
    time: float = 0.0

    @property
    def ok(self) -> bool:
        """No error (warnings allowed)."""
        return not any(p.severity == "error" for p in self.problems)

    def to_dict(self) -> dict:
        d = {k: getattr(self, k) for k in ("task", "arms", "combinations", "start_q_chosen", "nearest_pairs", "object",
                                           "placements", "connectivity", "images", "time")}
        d["problems"] = [{"field": p.field, "message": p.message, "severity": p.severity} for p in self.problems]
        d["ok"] = self.ok
        return json.loads(json.dumps(d, default=_plain))

    def __str__(self):
        out = [f"task {self.task!r}: check {'OK' if self.ok else 'FAILED'} ({self.time:.1f} s)"]
        for a in self.arms:
            out.append(f"  arm {a['name']!r} ({a['model']}, {a['dof']} joints): IK solutions of its grasp: "
                       f"{a['start_solutions']} at the start, {a['goal_solutions']} at the goal")
        for where in ("start", "goal"):
            c = self.combinations.get(where)
            if c:
                chosen = " (start_q chosen: the best-scoring one)" if where == "start" and self.start_q_chosen else ""
                out.append(f"  {where}: {c['total']} IK combinations, {c['collision_free']} collision free{chosen}")
        o = self.object
        if o:
            out.append(f"  object: {o['mass']:.3f} kg, centre of mass {_fmt(o['com'])} (object frame), "
                       f"{_fmt(o['com_world']['start'])} at the start, {_fmt(o['com_world']['goal'])} at the goal (world)")
        for where, pairs in self.nearest_pairs.items():
            out.append(f"  nearest pairs at the {where}:")
            for a, b, kind, d in pairs:
                out.append(f"    {d * 1000:8.1f} mm  {a} - {b} ({kind})")
        for where, p in self.placements.items():
            types = ", ".join(f"{n} {t}" for t, n in p["by_type"].items() if n)
            eq = ", ".join(f"{n} with {arm!r} released" for arm, n in p["equilibrium"].items())
            out.append(f"  placements near the {where}: {p['found']} ({types or 'none'}); in static equilibrium: {eq}")
        c = self.connectivity
        if c:
            out.append(f"  connectivity: {c['verdict']}")
            for key in ("tracking", "limit0", "switches"):
                if key in c:
                    out.append(f"    {key}: {c[key]}")
        for where, path in self.images.items():
            out.append(f"  picture of the {where}: {path}")
        for p in self.problems:
            out.append(f"  {p}")
        return "\n".join(out)


def _plain(x):
    if isinstance(x, np.ndarray):
        return x.tolist()
    if isinstance(x, np.generic):
        return x.item()
    return str(x)


def _fmt(v) -> str:
    return "(" + ", ".join(f"{x:.3f}" for x in v) + ")"


# ---------------------------------------------------------------------------

def _nearest_pairs(task, qs, object_pose):
    """The nearest pair of every pair of owners, nearest first: (a, b, kind, distance)."""
    owners = task.arm_names + ["object"] + (["env"] if task.environment else [])
    out = []
    holding = [True] * task.num_arms
    for i, a in enumerate(owners):
        for b in owners[i:]:
            if a == b and a in ("object", "env"):
                continue
            world = task.group_world((a, b))
            if not world.checked_pairs(holding=holding):
                continue
            d, x, y, kind = world.distance(list(qs), object_pose=np.asarray(object_pose), holding=holding)
            if x:
                out.append((x, y, kind, float(d)))
    out.sort(key=lambda t: t[3])
    return out


def _placements(task, object_pose, seed=0):
    """Placements stage 2 would try near ``object_pose``, and those in static
    equilibrium with each arm released (the planner's own check)."""
    from .. import _core
    from ..planner import system_of

    from ..parameters import PARAMETERS

    system = system_of(task)
    grip = float(task.params.get("max_grip_force", PARAMETERS["max_grip_force"].default))
    mu = float(task.params.get("finger_friction", PARAMETERS["finger_friction"].default))
    cands = _core.placement_candidates(system, np.asarray(object_pose), seed=seed)
    by_type = {"face": 0, "edge": 0, "vertex": 0}
    equilibrium = {name: 0 for name in task.arm_names}
    for c in cands:
        by_type[c["type"]] += 1
        for i, name in enumerate(task.arm_names):
            if _core.placement_equilibrium(system, c["pose"], c["contacts"], released=i,
                                           max_grip_force=grip, finger_friction=mu):
                equilibrium[name] += 1
    return {"found": len(cands), "by_type": by_type, "equilibrium": equilibrium}


def connectivity(task, budget: float = 20.0, seed: int = 0) -> dict:
    """Whether the goal is trivially connected, connected without IK switches, or
    needs them, screened within ``budget`` seconds: a straight closed-chain tracking
    from the start towards the goal pose (no switch); then the IK-switch planner with
    IK-switch limit 0 for half the budget; then at the task's limit for the rest."""
    from .. import _core
    from ..planner import plan, system_of

    t0 = time.perf_counter()
    out = {}
    tr = _core.track(system_of(task), [np.asarray(q) for q in task.start_q], np.asarray(task.start_pose),
                     np.asarray(task.goal_pose), False)
    reached = tr["status"] == "reached"
    goal_ok = True
    if reached and task.goal_q is not None:   # a designated goal configuration must be the one reached
        goal_ok = all(np.allclose(np.asarray(J)[-1], g, atol=1e-3) for J, g in zip(tr["joints"], task.goal_q))
    out["tracking"] = (f"the straight tracking reaches the goal" if reached and goal_ok else
                       f"the straight tracking stops: {tr['status']}" + (f" ({tr['reason']})" if tr.get("reason") else ""))
    if reached and goal_ok:
        out["verdict"] = "trivially connected (a straight tracking reaches the goal)"
        return out
    half = max(0.5, 0.5 * budget)
    r0 = plan(task, seed=seed, timeout=half, max_regrasps=0)
    out["limit0"] = (f"solved without IK switches in {r0.stats['total_time']:.2f} s" if r0.success else
                     f"not solved without IK switches in {half:.1f} s ({r0.status})")
    if r0.success:
        out["verdict"] = "connected without IK switches (found by planning, not by a straight tracking)"
        return out
    rest = max(0.5, budget - (time.perf_counter() - t0))
    r1 = plan(task, seed=seed, timeout=rest)
    if r1.success:
        out["switches"] = (f"solved with {r1.stats.get('regrasps', 0)} IK switch(es) in "
                           f"{r1.stats['total_time']:.2f} s (limit {task.max_regrasps})")
        out["verdict"] = f"needs IK switches ({r1.stats.get('regrasps', 0)} in the plan found)"
    else:
        out["switches"] = f"not solved at the IK-switch limit {task.max_regrasps} in {rest:.1f} s ({r1.status})"
        out["verdict"] = "not solved within the budget"
    return out


# ---------------------------------------------------------------------------

def render_scene(task, qs, object_pose, path, size=(640, 480), camera=None) -> Path:
    """A PNG of the task's scene: the arms at ``qs``, the object at ``object_pose``,
    the environment (PyBullet DIRECT, TinyRenderer: no screen or GPU)."""
    from PIL import Image

    from ..models import urdf_with_resolved_meshes
    from ..sim.world import _quiet_native
    from .task import search_packages

    with _quiet_native(("stdout", "stderr")):
        import pybullet
        from pybullet_utils import bullet_client

        c = bullet_client.BulletClient(connection_mode=pybullet.DIRECT)
    try:
        tmp = Path(path).parent / ".render-urdf"

        def load(urdf, packages, T, fixed=True):
            u = urdf_with_resolved_meshes(urdf, out_dir=tmp / str(abs(hash(urdf))), packages=search_packages(packages))
            T = np.asarray(T, dtype=float)
            from ..sim.world import pq_from_pose

            pos, orn = pq_from_pose(T)
            with _quiet_native():      # a warning per link without <inertial>
                return c.loadURDF(u, pos, orn, useFixedBase=fixed)

        for e in task.environment:
            load(e.urdf, e.packages, e.pose)
        load(task.object.urdf, task.object.packages, object_pose)
        for spec, q in zip(task.arms, qs):
            body = load(spec.urdf, spec.packages, np.eye(4))
            _set_arm(c, body, spec, q)
        w, h = size
        bases = np.array([np.asarray(a.base_pose)[:3, 3] for a in task.arms])
        target = camera.get("target") if camera else 0.5 * (bases.mean(axis=0) + np.asarray(object_pose)[:3, 3])
        spread = float(np.linalg.norm(bases.max(axis=0) - bases.min(axis=0)))
        dist = camera.get("distance") if camera else max(1.4, 1.5 * spread)
        yaw = camera.get("yaw", 35.0) if camera else 35.0
        pitch = camera.get("pitch", -20.0) if camera else -20.0
        view = c.computeViewMatrixFromYawPitchRoll(list(map(float, target)), float(dist), yaw, pitch, 0.0, 2)
        proj = c.computeProjectionMatrixFOV(fov=50.0, aspect=w / h, nearVal=0.05, farVal=10.0)
        img = c.getCameraImage(w, h, viewMatrix=view, projectionMatrix=proj, renderer=pybullet.ER_TINY_RENDERER,
                               flags=pybullet.ER_NO_SEGMENTATION_MASK)
        rgba = np.reshape(np.asarray(img[2], dtype=np.uint8), (h, w, 4))
        path = Path(path)
        path.parent.mkdir(parents=True, exist_ok=True)
        Image.fromarray(rgba[:, :, :3]).save(path)
        return path
    finally:
        c.disconnect()


def _set_arm(c, body, spec, q):
    """Place an arm's base and joints in PyBullet: the chain's joints by name, the
    base link's world pose as the task gives it."""
    from ..sim.world import pq_from_pose

    info = [c.getJointInfo(body, j) for j in range(c.getNumJoints(body))]
    by_child = {i[12].decode(): j for j, i in enumerate(info)}
    by_name = {i[1].decode(): j for j, i in enumerate(info)}
    # the task places the base link; the URDF's root may be above it (a UR's world link)
    root = c.getBodyInfo(body)[0].decode()
    B = np.asarray(spec.base_pose, dtype=float)
    if spec.base_link != root and spec.base_link in by_child:
        j = by_child[spec.base_link]
        ls = c.getLinkState(body, j, computeForwardKinematics=True)
        from ..sim.world import pose_from_pq

        T_root_base = pose_from_pq(ls[4], ls[5])
        B = B @ np.linalg.inv(T_root_base)
    pos, orn = pq_from_pose(B)
    c.resetBasePositionAndOrientation(body, pos, orn)
    arm = spec.make_arm()
    for name, v in zip(arm.joint_names, q):
        if name in by_name:
            c.resetJointState(body, by_name[name], float(v))
    given = dict(spec.joint_positions or {})
    for name, v in given.items():
        if name in by_name:
            c.resetJointState(body, by_name[name], float(v))
    # mimic joints (a Panda's second finger) follow their master, as the planner places them
    import xml.etree.ElementTree as ET

    for joint in ET.parse(spec.urdf).getroot().findall("joint"):
        m = joint.find("mimic")
        name = joint.get("name")
        if m is None or name in given or name not in by_name or m.get("joint") not in given:
            continue
        v = float(m.get("multiplier", 1.0)) * given[m.get("joint")] + float(m.get("offset", 0.0))
        c.resetJointState(body, by_name[name], v)


# ---------------------------------------------------------------------------

def check_task(task, budget: float = 20.0, out_dir=None, seed: int = 0, render: bool = True) -> CheckReport:
    """Check ``task`` (see the module's doc). ``budget``: seconds for the
    connectivity screening (0 skips it); ``out_dir``: where the pictures and
    ``<task>_check.txt`` / ``.json`` are written (None: nothing is written)."""
    t0 = time.perf_counter()
    rep = CheckReport(task=task.name, start_q_chosen=task.start_q_chosen)
    poses = {"start": np.asarray(task.start_pose), "goal": np.asarray(task.goal_pose)}
    _check_ik_solutions(rep, task, poses)
    configs = _check_ik_combinations(rep, task, poses)
    _check_clearance(rep, task, configs, poses)
    _check_object(rep, task, poses)
    _check_placements(rep, task, poses, seed)
    if budget > 0:
        _check_connectivity(rep, task, budget, seed)
    if out_dir is not None:
        out = Path(out_dir)
        out.mkdir(parents=True, exist_ok=True)
        if render:
            for where, qs in configs.items():
                rep.images[where] = str(render_scene(task, qs, poses[where], out / f"{task.name}_{where}.png"))
    rep.time = time.perf_counter() - t0
    if out_dir is not None:
        (out / f"{task.name}_check.txt").write_text(str(rep) + "\n")
        (out / f"{task.name}_check.json").write_text(json.dumps(rep.to_dict(), indent=1))
    return rep


def _check_ik_solutions(rep, task, poses):
    """Per arm, the IK solutions of its grasp at the start and at the goal."""
    for i, (spec, arm) in enumerate(zip(task.arms, task._arms)):
        rep.arms.append({"name": spec.name, "model": Path(spec.file_urdf).name, "dof": arm.dof,
                         "start_solutions": len(arm.ik(poses["start"] @ task.grasps[i])),
                         "goal_solutions": len(arm.ik(poses["goal"] @ task.grasps[i]))})


def _check_ik_combinations(rep, task, poses) -> dict:
    """The IK combinations at the start and the goal (all, collision free); returns
    the configuration of each scene checked further: the task's start_q, the goal_q
    or else the goal's best collision-free combination."""
    from .task import ik_combinations

    arms, world = task._arms, task._get_world()
    configs = {}
    for where, T in poses.items():
        all_c = ik_combinations(arms, world, T, task.grasps, collision_free=False)
        free = ik_combinations(arms, world, T, task.grasps, collision_free=True)
        rep.combinations[where] = {"total": len(all_c), "collision_free": len(free)}
        if where == "start":
            configs[where] = [np.asarray(q) for q in task.start_q]
        elif task.goal_q is not None:
            configs[where] = [np.asarray(q) for q in task.goal_q]
        elif free:
            configs[where] = free[0][0]
        if len(free) == 1:
            rep.problems.append(Problem(f"{where}_pose", f"has a single collision-free IK combination: the {where} "
                                        "is tightly constrained", "warning"))
    return configs


def _check_clearance(rep, task, configs, poses):
    """The nearest pairs of each scene, and a warning per pair under the clearance."""
    from ..planner import planning_clearance

    # the clearance the planner checks its states with (the task's, plus the margin)
    clearance = planning_clearance(task)
    for where, qs in configs.items():
        pairs = _nearest_pairs(task, qs, poses[where])
        rep.nearest_pairs[where] = pairs[:NEAREST_PAIRS]
        for a, b, kind, d in pairs:
            if d < clearance:
                fieldname = f"{where}_pose" if kind == "object-environment" or where == "goal" else "start_q"
                if where == "start" and task.start_q_chosen:
                    fieldname = "start_pose"
                rep.problems.append(Problem(fieldname, f"{a} - {b} ({kind}) are {d * 1000:.1f} mm apart at the "
                                            f"{where}, under the {clearance * 1000:.1f} mm the planner keeps "
                                            "(params.clearance + params.clearance_margin)", "warning"))


def _check_object(rep, task, poses):
    """The object's mass and centre of mass (object frame, world at start and goal)."""
    obj = task.object
    com = np.asarray(obj.com, dtype=float)
    rep.object = {"mass": float(obj.mass), "com": com.tolist(),
                  "com_world": {w: (T[:3, :3] @ com + T[:3, 3]).tolist() for w, T in poses.items()}}


def _check_placements(rep, task, poses, seed):
    """The placements near the start and the goal, and those in static equilibrium
    with each arm released; a warning where there is none."""
    if not task.supports:
        if task.max_regrasps > 0:
            rep.problems.append(Problem("supports", "is empty: IK switches need a support to rest the object on"))
        return
    for where, T in poses.items():
        p = _placements(task, T, seed=seed)
        rep.placements[where] = p
        if p["found"] == 0:
            rep.problems.append(Problem("supports", f"no placement on any support near the {where} pose: the "
                                        "object cannot rest for an IK switch there (a support within reach, "
                                        "or a start/goal closer to one)", "warning"))
            continue
        for name, n in p["equilibrium"].items():
            if n == 0:
                rep.problems.append(Problem(
                    "params.max_grip_force", f"no placement near the {where} pose is in static equilibrium "
                    f"with arm {name!r} released (raise the grip force, the friction of supports, or move "
                    "the grasps towards the centre of mass)", "warning"))


def _check_connectivity(rep, task, budget, seed):
    """The connectivity screening (:func:`connectivity`); a warning if unsolved."""
    rep.connectivity = connectivity(task, budget=budget, seed=seed)
    if rep.connectivity["verdict"].startswith("not solved"):
        rep.problems.append(Problem("max_regrasps", f"the task was not solved within {budget:g} s (at the limit "
                                    f"{task.max_regrasps}); raise max_regrasps or move start_pose / goal_pose",
                                    "warning"))
