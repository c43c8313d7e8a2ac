"""The task as an HPP manipulation problem (runs inside the HPP worker process).

This module imports only numpy, scipy, pinocchio and pyhpp (never ikswitch's
own C++ module: HPP's libraries stay in a process of their own, see
:mod:`ikswitch.peers.hpp.worker`). It reads a plain *problem spec* (a dict of
lists, written by :func:`ikswitch.peers.hpp.problem_spec`) and builds what an
HPP user builds for a two-arm manipulation problem with IK switches:

* one ``hpp.manipulation.Device``: every arm (URDF at its base pose, ``anchor``
  root), the object (``freeflyer`` root, translations bounded by the task's
  sampling box) and the environment bodies (``anchor``);
* self-collision pairs as ikswitch checks them: links of one arm whose moving
  frames are fewer than two joints apart are not checked (written into each
  arm's SRDF as ``disable_collisions``);
* a gripper at each arm's TCP and a handle on the object at each arm's grasp,
  both turned by Ry(-90 deg): HPP's approach axis is x, the project's TCP
  approach axis is z. The pregrasp sits ``retreat_distance`` back along the
  approach axis, as ikswitch's retreat before a transit;
* contact surfaces: every face of the convex hull of the object's collision
  boxes (outward normals), and each support rectangle of the task on the
  environment (normal up); the placement keeps the object
  ``placement_margin`` above the support (HPP's normal margin);
* collision and joint-bound configuration validation, added explicitly (a new
  Problem has none), and a progressive path projector, set with the setter
  calls; the problem's path validation (``path_validation``: the discretized
  one a new Problem has, or a progressive one whose tolerance is the
  penetration it lets through); the arms' joint bounds ``joint_bound_margin``
  inside the URDF's (the IK-switch planner's limit margin);
* the task's collision clearance (``params["clearance"]``, what the planner
  keeps and the validator checks) as HPP's security margins along every edge
  of the graph (HPP's own ``pyhpp.manipulation.security_margins``): between the
  arms, the arms and the object, and arms or object and the environment; not
  between links of one arm, a gripper and the object it grasps, or the object
  and the support while it is placed. Each edge builds its own path
  validation, with its margins and collision pairs, when the graph is
  initialised (from the problem's factory: discretized, step 0.05, which
  pyhpp 9.0.2 cannot change); the StatesPathFinder validates with those. The
  ManipulationPlanner (M-RRT) validates its extensions and connections with
  the problem's path validation instead, and that takes no security margins
  in pyhpp 9.0.2 (no binding sets them): M-RRT keeps no clearance, only
  contact-free paths, and the validator judges its plans by the task's
  clearance all the same;
* a constraint graph from ``constraint_graph_factory`` in which the object is
  in the air only when every arm holds it: a state where one arm holds it also
  requires the placement (the factory's own graph would let one arm hold it in
  the air and grasp it again there, which ikswitch's IK switch does not allow), and
  the holding arm's joints are locked along that state's edges (the other arm
  moves alone, as in an IK switch's transit). The state where no arm holds the
  object is not in the graph (an IK switch releases one arm at a time).
"""

from __future__ import annotations

import ctypes
import math
import os
import re
import xml.etree.ElementTree as ET
from dataclasses import dataclass, field

import numpy as np

OBJECT = "object"
ENVIRONMENT = "env"

# The parameters of the HPP side, with their defaults (the configuration chosen by
# benchmarks/hpp_sweep.py; see benchmarks/RESULTS.md). Every one is used below.
DEFAULT_PARAMS = {
    "algorithm": "auto",              # "manipulation" (M-RRT, ManipulationPlanner), "states" (StatesPathFinder),
                                      #  or "auto": StatesPathFinder when the problem has one goal configuration
                                      #  (a designated goal_q; it takes no more), else M-RRT (the sweep's choice)
    "max_iterations": 1_000_000,      # planner iterations (the timeout ends a run first)
    "error_threshold": 1e-5,          # constraint projection: error norm (the validator checks grasps to 1e-4 m;
                                      #  at 1e-6 HPP's path projection fails on every extension)
    "projection_iterations": 40,      # constraint projection: Newton iterations
    "projector_step": 0.05,           # progressive path projector step (configuration-space distance)
    "path_validation": "discretized",  # the problem's path validation, which validates M-RRT's extensions and
                                      #  connections: "discretized" (the one a new Problem has: collision checks at
                                      #  steps of 0.05 along the path) or "progressive" (continuous, with
                                      #  validation_tolerance); neither takes security margins in pyhpp 9.0.2
    "validation_tolerance": 0.001,    # progressive path validation: the penetration it lets through (m)
    "placement_margin": 5e-5,         # m the placed object rests above the support (validator: within 1e-4)
    "margin_extra": 0.0,              # m added to the task's clearance in HPP's security margins (the edges'
                                      #  discretized validations can miss a shortfall between their samples)
    "joint_bound_margin": 1e-3,       # rad the arms' joint bounds are narrowed by (the IK-switch planner's
                                      #  limit_margin: the timing's splines through a path at a bound overshoot it)
    "preplacement_distance": 0.05,    # m above the support before a placement
    "extend_step": 0.5,               # ManipulationPlanner/extendStep
    "two_arm_loop_weight": 0,         # M-RRT's weight of the two-arm state's loop edge (0: the factory's, not
                                      #  chosen; closed-chain motions then come from the edges towards a
                                      #  placement); with IK-switch limit 0 it is the only edge and gets 1
    "goal_configs": 0,                # goal configurations at a goal pose (0: as many as the IK-switch planner roots)
    "optimizer": "none",              # post-processing of HPP's path: "none" or "random_shortcut"
                                      #  (hpp-manipulation's RandomShortcut, edge by edge)
    "optimizer_iterations": 100,      # its iterations
    "spf_inner_timeout": 10.0,        # StatesPathFinder/innerPlannerTimeOut (s, wall clock: HPP's default 2 s
                                      #  ends the inner searches early on a loaded machine)
    "spf_inner_iterations": 1000,     # StatesPathFinder/innerPlannerMaxIterations
    "spf_tries_until_backtrack": 3,   # StatesPathFinder/nTriesUntilBacktrack
}
ALGORITHMS = ("auto", "manipulation", "states")
OPTIMIZERS = ("none", "random_shortcut")
PATH_VALIDATIONS = ("discretized", "progressive")
CHOICES = {"algorithm": ALGORITHMS, "optimizer": OPTIMIZERS, "path_validation": PATH_VALIDATIONS}
NON_NEGATIVE = ("margin_extra",)


def resolve_algorithm(algorithm: str, n_goals: int) -> str:
    """The planner "auto" stands for: StatesPathFinder with one goal configuration, else M-RRT."""
    if algorithm == "auto":
        return "states" if n_goals == 1 else "manipulation"
    return algorithm


def check_params(params: dict) -> dict:
    """The HPP parameters: the defaults updated with ``params``; raises ValueError
    naming an unknown parameter or a bad value."""
    out = dict(DEFAULT_PARAMS)
    for k, v in (params or {}).items():
        if k not in DEFAULT_PARAMS:
            raise ValueError(f"unknown HPP parameter {k!r}; known: {', '.join(DEFAULT_PARAMS)}")
        default = DEFAULT_PARAMS[k]
        if isinstance(default, str):
            choices = CHOICES[k]
            if v not in choices:
                raise ValueError(f"HPP parameter {k!r} must be one of {', '.join(choices)}, got {v!r}")
        elif isinstance(default, int) and not isinstance(default, bool):
            least = 0 if k in ("goal_configs", "two_arm_loop_weight") else 1
            if isinstance(v, bool) or not isinstance(v, (int, np.integer)) or v < least:
                raise ValueError(f"HPP parameter {k!r} must be an integer >= {least}, "
                                 f"got {v!r}")
            v = int(v)
        else:
            least = "non-negative" if k in NON_NEGATIVE else "positive"
            if (isinstance(v, bool) or not isinstance(v, (int, float, np.floating)) or not math.isfinite(v)
                    or v < 0 or (v == 0 and k not in NON_NEGATIVE)):
                raise ValueError(f"HPP parameter {k!r} must be a {least} number, got {v!r}")
            v = float(v)
        out[k] = v
    return out


#: The parameters that act only with a given algorithm (after "auto" is resolved) or
#: with another parameter's value: given otherwise, they would do nothing.
ONLY_WITH = {
    "validation_tolerance": ("path_validation", "progressive"),
    "optimizer_iterations": ("optimizer", "random_shortcut"),
    "extend_step": ("algorithm", "manipulation"),
    "two_arm_loop_weight": ("algorithm", "manipulation"),
    "path_validation": ("algorithm", "manipulation"),
    "margin_extra": ("algorithm", "states"),
    "spf_inner_timeout": ("algorithm", "states"),
    "spf_inner_iterations": ("algorithm", "states"),
    "spf_tries_until_backtrack": ("algorithm", "states"),
}


def check_effective(given: dict, merged: dict, algorithm: str) -> None:
    """Raises ValueError naming a parameter of ``given`` that does nothing with
    the configuration ``merged`` and the resolved ``algorithm``."""
    for k in given:
        if k not in ONLY_WITH:
            continue
        key, value = ONLY_WITH[k]
        actual = algorithm if key == "algorithm" else merged[key]
        if actual != value:
            what = {"manipulation": "the ManipulationPlanner (M-RRT)", "states": "the StatesPathFinder"}.get(value)
            need = f"{what} (algorithm {value!r}" + (", or 'auto' where it picks it)" if key == "algorithm" else ")") \
                if what else f"{key}={value!r}"
            raise ValueError(f"HPP parameter {k!r} acts only with {need}; this run has "
                             f"{'algorithm' if key == 'algorithm' else key} {actual!r}: leave it out")


# ---------------------------------------------------------------------------
# geometry helpers
# ---------------------------------------------------------------------------

def _ry(angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    T = np.eye(4)
    T[:3, :3] = [[c, 0, s], [0, 1, 0], [-s, 0, c]]
    return T


#: TCP (approach axis z) -> HPP gripper/handle frame (approach axis x).
APPROACH_X = _ry(-math.pi / 2)


def _se3(T):
    from pinocchio import SE3

    T = np.asarray(T, dtype=float)
    return SE3(T[:3, :3].copy(), T[:3, 3].copy())


def _quat_xyzw(R: np.ndarray) -> np.ndarray:
    """Unit quaternion (x, y, z, w) of a rotation matrix, w >= 0."""
    R = np.asarray(R, dtype=float)
    t = np.trace(R)
    if t > 0:
        s = 2.0 * math.sqrt(1.0 + t)
        q = [(R[2, 1] - R[1, 2]) / s, (R[0, 2] - R[2, 0]) / s, (R[1, 0] - R[0, 1]) / s, 0.25 * s]
    else:
        i = int(np.argmax(np.diag(R)))
        j, k = (i + 1) % 3, (i + 2) % 3
        s = 2.0 * math.sqrt(1.0 + R[i, i] - R[j, j] - R[k, k])
        q = [0.0, 0.0, 0.0, (R[k, j] - R[j, k]) / s]
        q[i] = 0.25 * s
        q[j] = (R[j, i] + R[i, j]) / s
        q[k] = (R[k, i] + R[i, k]) / s
    q = np.array(q)
    q /= np.linalg.norm(q)
    return q if q[3] >= 0 else -q


def pose_to_xyzquat(T) -> np.ndarray:
    T = np.asarray(T, dtype=float)
    return np.concatenate([T[:3, 3], _quat_xyzw(T[:3, :3])])


def xyzquat_to_pose(v) -> np.ndarray:
    x, y, z, w = (float(a) for a in v[3:7])
    n = math.sqrt(x * x + y * y + z * z + w * w)
    x, y, z, w = x / n, y / n, z / n, w / n
    T = np.eye(4)
    T[:3, :3] = [[1 - 2 * (y * y + z * z), 2 * (x * y - z * w), 2 * (x * z + y * w)],
                 [2 * (x * y + z * w), 1 - 2 * (x * x + z * z), 2 * (y * z - x * w)],
                 [2 * (x * z - y * w), 2 * (y * z + x * w), 1 - 2 * (x * x + y * y)]]
    T[:3, 3] = [float(a) for a in v[:3]]
    return T


def hull_faces(points, tolerance: float = 1e-9) -> list:
    """The faces of the convex hull of ``points`` (n, 3) as polygons: a list of
    (k, 3) vertex arrays, counter-clockwise seen from outside (so that
    (p1 - p0) x (p2 - p1) is the outward normal, HPP's convention), coplanar
    triangles of Qhull merged into one polygon."""
    from scipy.spatial import ConvexHull

    pts = np.asarray(points, dtype=float)
    hull = ConvexHull(pts)
    faces = []
    used = np.zeros(len(hull.equations), dtype=bool)
    for i, eq in enumerate(hull.equations):
        if used[i]:
            continue
        same = np.all(np.abs(hull.equations - eq) < 1e-7, axis=1)
        used |= same
        idx = np.unique(hull.simplices[same].ravel())
        n = eq[:3] / np.linalg.norm(eq[:3])
        P = pts[idx]
        c = P.mean(axis=0)
        u = P[0] - c
        u -= n * (n @ u)
        u /= np.linalg.norm(u)
        v = np.cross(n, u)
        ang = np.arctan2((P - c) @ v, (P - c) @ u)
        P = P[np.argsort(ang)]
        # drop vertices on a straight edge (collinear with their neighbours)
        keep = []
        for k in range(len(P)):
            a, b, d = P[k - 1], P[k], P[(k + 1) % len(P)]
            if np.linalg.norm(np.cross(b - a, d - b)) > tolerance:
                keep.append(k)
        faces.append(P[keep])
    return faces


# ---------------------------------------------------------------------------
# SRDF files
# ---------------------------------------------------------------------------

def _moving_frame_depths(urdf: str) -> tuple:
    """Each link's moving frame: the number of movable joints between the URDF
    root and the link. Returns (root link, {link: depth})."""
    root = ET.parse(urdf).getroot()
    parent_of, kind_of = {}, {}
    for j in root.findall("joint"):
        child = j.find("child").get("link")
        parent_of[child] = j.find("parent").get("link")
        kind_of[child] = j.get("type")
    links = [link.get("name") for link in root.findall("link")]
    roots = [name for name in links if name not in parent_of]
    if len(roots) != 1:
        raise ValueError(f"{urdf}: expected one root link, found {roots}")
    depth = {}

    def d(name):
        if name not in depth:
            if name not in parent_of:
                depth[name] = 0
            else:
                depth[name] = d(parent_of[name]) + (0 if kind_of[name] == "fixed" else 1)
        return depth[name]

    for name in links:
        d(name)
    return roots[0], depth


def _links_with_collision(urdf: str) -> list:
    root = ET.parse(urdf).getroot()
    return [link.get("name") for link in root.findall("link") if link.find("collision") is not None]


def arm_srdf(urdf: str) -> str:
    """SRDF text of an arm: the pairs ikswitch does not check (links whose moving
    frames are fewer than two joints apart) as ``disable_collisions``."""
    _, depth = _moving_frame_depths(urdf)
    links = _links_with_collision(urdf)
    lines = ['<?xml version="1.0"?>', '<robot name="arm">']
    for i, a in enumerate(links):
        for b in links[i + 1:]:
            if abs(depth[a] - depth[b]) < 2:
                lines.append(f'  <disable_collisions link1="{a}" link2="{b}" reason="Adjacent"/>')
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def contact_srdf(name: str, link: str, polygons: list) -> str:
    """SRDF text with one contact surface per polygon (points in the link frame)."""
    lines = ['<?xml version="1.0"?>', f'<robot name="{name}">']
    for k, poly in enumerate(polygons):
        pts = " ".join(f"{x:.9g}" for p in poly for x in p)
        shape = " ".join(str(i) for i in range(len(poly)))
        lines += [f'  <contact name="surface_{k}">', f'    <link name="{link}"/>', f"    <point>{pts}</point>",
                  f"    <shape>{len(poly)} {shape}</shape>", "  </contact>"]
    lines.append("</robot>")
    return "\n".join(lines) + "\n"


def support_polygon(support: dict) -> np.ndarray:
    """The 4 corners (world) of a support rectangle, counter-clockwise seen from
    above its normal (+z of its pose)."""
    T = np.asarray(support["pose"], dtype=float)
    hx, hy = (float(a) for a in support["half_extents"])
    local = np.array([[-hx, -hy, 0, 1], [hx, -hy, 0, 1], [hx, hy, 0, 1], [-hx, hy, 0, 1]])
    return (T @ local.T).T[:, :3]


# ---------------------------------------------------------------------------
# the problem
# ---------------------------------------------------------------------------

@dataclass
class HppModel:
    """What :func:`build` makes: the device, problem, graph, planner and the
    names and indices the worker needs."""

    robot: object
    problem: object
    graph: object
    planner: object
    params: dict
    arm_names: list
    arm_slices: list            # slice of each arm's joints in HPP's configuration
    object_slice: slice         # the object's x, y, z, qx, qy, qz, qw
    grippers: list
    handles: list
    start: np.ndarray
    goals: list
    state_names: dict = field(default_factory=dict)   # "both", arm name -> HPP state name


def configuration(model_or_slices, joints, pose) -> np.ndarray:
    arm_slices, object_slice = ((model_or_slices.arm_slices, model_or_slices.object_slice)
                                if isinstance(model_or_slices, HppModel) else model_or_slices)
    size = object_slice.stop
    q = np.zeros(size)
    for s, qa in zip(arm_slices, joints):
        q[s] = np.asarray(qa, dtype=float)
    q[object_slice] = pose_to_xyzquat(pose)
    return q


def _factory_class():
    from pyhpp.manipulation.constraint_graph_factory import ConstraintGraphFactory

    class PlacedUnlessHeldByAll(ConstraintGraphFactory):
        """The factory's graph, with the object placed on a support in every state
        in which not all of its handles are grasped. The factory asks
        ``_isObjectGrasped`` both when it gives a state its placement constraint
        and when it builds the waypoints (pregrasp, intersection, preplacement) of
        a transition; answering "held by every gripper" there gives one-grasp
        states with the placement and transitions between them and the two-grasp
        state through the intersection and preplacement waypoints."""

        def _isObjectGrasped(self, grasps, object):
            return all(h in grasps for h in self.handlesPerObjects[object])

    return PlacedUnlessHeldByAll


def srand(seed: int) -> None:
    """Seeds libc's rand(), which HPP's configuration shooters and planners draw from."""
    ctypes.CDLL(None).srand(ctypes.c_uint(int(seed) & 0xFFFFFFFF))


def build(spec: dict, workdir: str) -> HppModel:
    """Builds the HPP problem of ``spec`` (SRDF files go into ``workdir``)."""
    import pyhpp.manipulation as hm

    params = check_params(spec.get("params") or {})
    os.makedirs(workdir, exist_ok=True)
    robot = hm.Device("ikswitch")
    arm_names = [a["name"] for a in spec["arms"]]
    obj_root = _load_bodies(robot, spec, workdir)
    grippers, handles = _add_grippers_and_handles(robot, spec, obj_root)
    arm_slices, object_slice = _configuration_layout(robot, spec, params)

    problem = hm.Problem(robot)
    problem.clearConfigValidations()
    problem.addConfigValidation("CollisionValidation")
    problem.addConfigValidation("JointBoundValidation")
    graph, both = _constraint_graph(robot, problem, spec, params, grippers, handles)
    _configure_paths(robot, problem, graph, params)

    start = configuration((arm_slices, object_slice), spec["start"]["q"], spec["start"]["pose"])
    problem.initConfig(start)
    goals = [configuration((arm_slices, object_slice), g["q"], g["pose"]) for g in spec["goals"]]
    planner, algorithm = _planner(problem, spec, params, goals)

    state_names = {"both": both}
    for i, a in enumerate(arm_names):
        state_names[a] = f"{grippers[i]} grasps {handles[i]}"
    params = dict(params, algorithm_used=algorithm)
    return HppModel(robot=robot, problem=problem, graph=graph, planner=planner, params=params, arm_names=arm_names,
                    arm_slices=arm_slices, object_slice=object_slice, grippers=grippers, handles=handles,
                    start=start, goals=goals, state_names=state_names)


def _write(workdir: str, name: str, text: str) -> str:
    """Writes ``text`` to ``workdir/name`` and returns its absolute path (HPP needs absolute paths)."""
    path = os.path.abspath(os.path.join(workdir, name))
    with open(path, "w") as f:
        f.write(text)
    return path


def _load_bodies(robot, spec: dict, workdir: str) -> str:
    """Loads the arms, the object and the environment into ``robot``, with their SRDFs
    (contact surfaces of the object and of the supports); returns the object's root link."""
    from pinocchio import SE3
    import pyhpp.manipulation.urdf as hurdf

    for a in spec["arms"]:
        srdf = _write(workdir, f"{a['name']}.srdf", arm_srdf(a["urdf"]))
        hurdf.loadModel(robot, 0, a["name"], "anchor", a["urdf"], srdf, _se3(a["base_pose"]))

    # The object: contact surfaces from the convex hull of its collision boxes.
    obj_root, _ = _moving_frame_depths(spec["object"]["urdf"])
    corners = object_box_corners(spec["object"]["urdf"])
    faces = hull_faces(corners)
    obj_srdf = _write(workdir, "object.srdf", contact_srdf("object", obj_root, faces))
    hurdf.loadModel(robot, 0, OBJECT, "freeflyer", spec["object"]["urdf"], obj_srdf, SE3.Identity())

    # The environment; the supports are contact surfaces of the first body.
    envs = spec["environment"]
    if not envs:
        raise ValueError("the task has no environment body to carry its support surfaces")
    for k, e in enumerate(envs):
        polys = []
        if k == 0:
            inv = np.linalg.inv(np.asarray(e["pose"], dtype=float))
            for s in spec["supports"]:
                P = support_polygon(s)
                polys.append((inv[:3, :3] @ P.T).T + inv[:3, 3])
        root, _ = _moving_frame_depths(e["urdf"])
        srdf = _write(workdir, f"env{k}.srdf", contact_srdf(f"env{k}", root, polys))
        hurdf.loadModel(robot, 0, f"{ENVIRONMENT}{k}" if k else ENVIRONMENT, "anchor", e["urdf"], srdf,
                        _se3(e["pose"]))
    if not spec["supports"]:
        raise ValueError("the task has no support surface: an IK switch places the object on one")

    lo, hi = spec["sampling_box"]["lower"], spec["sampling_box"]["upper"]
    robot.setJointBounds(f"{OBJECT}/root_joint", [lo[0], hi[0], lo[1], hi[1], lo[2], hi[2],
                                                  -1.0001, 1.0001, -1.0001, 1.0001, -1.0001, 1.0001, -1.0001, 1.0001])
    return obj_root


def _add_grippers_and_handles(robot, spec: dict, obj_root: str):
    """Grippers at the TCPs and handles at the grasps (approach axis x in HPP); returns their names."""
    grippers, handles = [], []
    clearance = float(spec["retreat_distance"])
    for a, G in zip(spec["arms"], spec["grasps"]):
        g = f"{a['name']}/gripper"
        robot.addGripper(f"{a['name']}/{a['tip_link']}", g, _se3(APPROACH_X), 0.0)
        h = f"{OBJECT}/handle_{a['name']}"
        robot.addHandle(f"{OBJECT}/{obj_root}", h, _se3(np.asarray(G, dtype=float) @ APPROACH_X), clearance,
                        [True] * 6)
        grippers.append(g)
        handles.append(h)
    return grippers, handles


def _configuration_layout(robot, spec: dict, params: dict):
    """The slices of each arm's joints and of the object's pose in HPP's configuration vector; narrows
    the arms' joint bounds by ``params["joint_bound_margin"]``."""
    model = robot.model()
    arm_slices = []
    margin = params["joint_bound_margin"]
    for a in spec["arms"]:
        first = model.joints[model.getJointId(f"{a['name']}/{a['joint_names'][0]}")].idx_q
        arm_slices.append(slice(first, first + len(a["joint_names"])))
        for k, j in enumerate(a["joint_names"]):
            lo, hi = float(model.lowerPositionLimit[first + k]), float(model.upperPositionLimit[first + k])
            if hi - lo > 2 * margin:
                robot.setJointBounds(f"{a['name']}/{j}", [lo + margin, hi - margin])
    oj = model.joints[model.getJointId(f"{OBJECT}/root_joint")]
    object_slice = slice(oj.idx_q, oj.idx_q + 7)
    if object_slice.stop != robot.configSize():
        raise ValueError(f"unexpected HPP configuration layout: object at {object_slice}, size {robot.configSize()}")
    return arm_slices, object_slice


def _constraint_graph(robot, problem, spec: dict, params: dict, grippers, handles):
    """The manipulation graph of the grasp states (placed unless every arm holds the object),
    initialised; returns it and the name of the state in which every arm holds it."""
    import pyhpp.manipulation as hm
    from pyhpp.manipulation.constraint_graph_factory import Rule

    graph = hm.Graph("ikswitch", robot, problem)
    graph.maxIterations(params["projection_iterations"])
    graph.errorThreshold(params["error_threshold"])
    Factory = _factory_class()
    factory = Factory(graph)
    factory.setGrippers(grippers)
    names = robot.contactSurfaceNames()
    obj_contacts = sorted(n for n in names if n.startswith(OBJECT + "/"))
    env_contacts = sorted(n for n in names if n.startswith(ENVIRONMENT + "/"))
    factory.environmentContacts(env_contacts)
    factory.setObjects([OBJECT], [handles], [obj_contacts])
    factory.setPossibleGrasps({g: [h] for g, h in zip(grippers, handles)})
    esc = [f"^{re.escape(g)}$" for g in grippers]
    rules = [Rule(grippers=esc, handles=["^$"] * len(grippers), link=False)]   # nobody holds the object
    if spec.get("max_regrasps") == 0:   # no IK switch: only the state in which every arm holds it
        rules += [Rule(grippers=esc, handles=["^$" if i == k else ".*" for i in range(len(grippers))], link=False)
                  for k in range(len(grippers))]
    rules.append(Rule(grippers=esc, handles=[".*"] * len(grippers), link=True))
    factory.setRules(rules)
    factory.setPreplacementDistance(OBJECT, params["preplacement_distance"])
    # The placement margin: the factory creates the placement constraint through
    # createPlacementConstraint(name, object surfaces, env surfaces, margin).
    place = f"place_{OBJECT}"
    c, comp, both = graph.createPlacementConstraint(place, obj_contacts, env_contacts, params["placement_margin"])
    factory.constraints.registerConstraint(c, place)
    factory.constraints.registerConstraint(comp, place + "/complement")
    if both is not None:
        factory.constraints.registerConstraint(both, place + "/hold")
    factory.generate()
    both = " : ".join(f"{g} grasps {h}" for g, h in zip(grippers, handles))
    _hold_still(robot, graph, spec["arms"], grippers, handles)
    task_clearance = float(spec.get("clearance") or 0.0)
    _security_margins(problem, factory, robot, [a["name"] for a in spec["arms"]],
                      task_clearance + params["margin_extra"])
    weight = params["two_arm_loop_weight"] or (1 if spec.get("max_regrasps") == 0 else 0)
    if weight:
        for name in graph.getTransitionNames():
            t = graph.getTransition(name)
            if name.startswith("Loop | ") and graph.getContainingNode(t) == both:
                graph.setWeight(t, int(weight))
    graph.initialize()
    return graph, both


def _configure_paths(robot, problem, graph, params: dict) -> None:
    """Gives the problem its graph, path validation, path projector and extension step."""
    import pyhpp.core as hcore

    problem.constraintGraph(graph)
    if params["path_validation"] == "progressive":   # else the discretized validation the problem has
        problem.pathValidation(hcore.Progressive(robot, params["validation_tolerance"]))
    problem.pathProjector(hcore.ProgressiveProjector(problem.distance(), problem.steeringMethod(),
                                                     params["projector_step"]))
    problem.setParameter("ManipulationPlanner/extendStep", float(params["extend_step"]))


def _planner(problem, spec: dict, params: dict, goals):
    """Adds the goal configurations and makes the planner of the chosen algorithm;
    returns it and the algorithm's name."""
    import pyhpp.manipulation as hm

    algorithm = resolve_algorithm(params["algorithm"], len(goals))
    if algorithm == "states" and len(goals) != 1:
        raise ValueError(f"HPP's StatesPathFinder takes one goal configuration, the problem has {len(goals)} "
                         "(the goal pose's IK combinations): give goal_configs=1 (the one closest to the start) "
                         "or a task with a designated goal_q")
    for q in goals:
        problem.addGoalConfig(q)

    if algorithm == "states":
        if spec.get("max_regrasps") is not None:
            # one IK switch of each arm: both -> one arm -> both, twice (two graph transitions per arm)
            problem.setParameter("StatesPathFinder/maxDepth", int(2 * len(spec["arms"]) * spec["max_regrasps"]))
        problem.setParameter("StatesPathFinder/innerPlannerTimeOut", float(params["spf_inner_timeout"]))
        problem.setParameter("StatesPathFinder/innerPlannerMaxIterations", int(params["spf_inner_iterations"]))
        problem.setParameter("StatesPathFinder/nTriesUntilBacktrack", int(params["spf_tries_until_backtrack"]))
        planner = hm.StatesPathFinder(problem)
    else:
        planner = hm.ManipulationPlanner(problem)
    planner.maxIterations(params["max_iterations"])
    return planner, algorithm


def _hold_still(robot, graph, arms, grippers, handles) -> None:
    """While one arm holds the placed object and the other moves (the states in
    which one arm grasps), the holding arm stays still: its joints are locked
    along every edge of that state, at the values they have where the edge
    starts (Equality: a foliation, as the placement complement is). Without
    this, HPP moves the holding arm along its self-motion (J4 and J6 turning
    together at a wrist singularity keep the TCP still), which an IK switch's
    transit, in which every other arm holds still, does not allow."""
    from pyhpp.constraints import ComparisonType, ComparisonTypes, LockedJoint

    locks = {}
    for i, a in enumerate(arms):
        cts = ComparisonTypes()
        cts[:] = (ComparisonType.Equality,)
        locks[f"{grippers[i]} grasps {handles[i]}"] = [
            LockedJoint(robot, f"{a['name']}/{j}", np.zeros(1), cts) for j in a["joint_names"]]
    for name in graph.getTransitionNames():
        t = graph.getTransition(name)
        state = graph.getContainingNode(t)
        if state in locks:
            graph.addNumericalConstraintsToTransition(t, locks[state])


def _security_margins(problem, factory, robot, arm_names, clearance: float) -> None:
    """The task's clearance as HPP's security margins along every edge (HPP's
    own tool, ``pyhpp.manipulation.security_margins``): between the two arms,
    each arm and the object, and the arms and the object against the
    environment; none between links of one arm (as the planner: contact only),
    between a gripper and the object it grasps along that grasp's edges, or
    between the object and the environment along the edges in which it is
    placed (it rests on the support there)."""
    if clearance <= 0:
        return
    from pyhpp.manipulation.security_margins import SecurityMargins

    bodies = list(arm_names) + [OBJECT]
    margins = SecurityMargins(problem, factory, bodies, robot)
    for i, a in enumerate(bodies):
        for b in bodies[i + 1:] + ["universe"]:
            margins.setSecurityMarginBetween(a, b, clearance)
    margins.apply()


def object_box_corners(urdf: str) -> np.ndarray:
    """The corners of the object's collision boxes in its root link frame (an
    object of boxes, as the project's; other shapes are rejected)."""
    root = ET.parse(urdf).getroot()
    root_link, _ = _moving_frame_depths(urdf)
    links = root.findall("link")
    if len(links) != 1:
        raise ValueError(f"{urdf}: the object must be one link (found {len(links)})")
    pts = []
    for col in links[0].findall("collision"):
        geom = col.find("geometry")
        box = geom.find("box")
        if box is None:
            raise ValueError(f"{urdf}: object collision shapes must be boxes for the contact surfaces")
        size = np.array([float(x) for x in box.get("size").split()])
        o = col.find("origin")
        xyz = np.zeros(3) if o is None else np.array([float(x) for x in o.get("xyz", "0 0 0").split()])
        rpy = np.zeros(3) if o is None else np.array([float(x) for x in o.get("rpy", "0 0 0").split()])
        R = _rpy(rpy)
        for sx in (-0.5, 0.5):
            for sy in (-0.5, 0.5):
                for sz in (-0.5, 0.5):
                    pts.append(xyz + R @ (size * [sx, sy, sz]))
    return np.array(pts)


def _rpy(rpy) -> np.ndarray:
    r, p, y = rpy
    cr, sr, cp, sp, cy, sy = math.cos(r), math.sin(r), math.cos(p), math.sin(p), math.cos(y), math.sin(y)
    Rx = np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    Ry = np.array([[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]])
    Rz = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]])
    return Rz @ Ry @ Rx
