"""Clearance between arms, object and environment, with PyBullet's closest points
(``getClosestPoints`` on the scene's own models: its URDF parser and collision
engine, none of the planner's FCL world, pair lists or exclusions).

Pairs checked, link by link (every link with a collision shape):

* self: links of one arm, except links joined rigidly (fixed joints) or by one
  moving joint (adjacent: their shapes meet at the joint by construction) and
  links that touch at the arm's reference configuration
  (:attr:`ikswitch.validate.scene.ArmModel.rest_contacts`);
* arm-arm, arm-object, arm-environment (not an arm's base, which stands on the
  environment and never moves), object-environment.

Every pair must stay at least ``clearance`` apart (the task's
``params["clearance"]``), but the links of one arm, which must only not touch;
touching (distance 0) or penetrating is a collision. Two contacts are allowed:

* a holding arm's fingers (the leaf links on its TCP's link, rigidly or on
  the gripper's own joints) and the object; an arm holds in transfers, and in every segment of an IK
  switch but the transit of that arm;
* the object and a support it rests on: closest points on a support plane of
  the task, inside its extents, with the support's normal, may come closer
  than the clearance, down to touching, while the object rests (release,
  transit, grasp) and in the descent and lift of a transfer (its first and last
  stretches, while such points are within the clearance); it must not sink
  more than :data:`SUPPORT_TOLERANCE` into the support. Where the object's
  hull and an environment body's touch (within their margins), PyBullet's
  penetration solver gives the normal, and at an edge of a body whose top lies
  in the support plane (a pedestal flush with the board) it can be turned by
  several degrees; such a point counts as on the support when, with the object
  lifted by :data:`SUPPORT_LIFT` along the support's normal, the pair is that
  much farther apart and its closest points (the hulls then apart, measured
  exactly) lie on the support plane with its normal.

Sampling: at the given samples (the validator's dense grid), each pair is
re-measured before the motion of its two links, bounded from the joint and
object displacements between samples (:class:`ikswitch.validate.scene.ArmModel`
levers), can have used up its margin above the clearance: every pair is known
to keep the clearance at every sample, at the cost of a query per pair only
when its margin runs out.

Every collision shape but spheres is a convex hull in PyBullet (meshes, and
boxes and cylinders written as meshes, see :mod:`ikswitch.validate.urdf`) with
a collision margin outside it (:data:`ikswitch.validate.urdf.MESH_MARGIN`),
added back to each distance measured from a link made of such shapes (a link
mixing them with spheres keeps it: conservative by 1 mm).
"""

from __future__ import annotations

import heapq
from dataclasses import dataclass

import numpy as np

from .statics import SUPPORT_TOLERANCE

__all__ = ["Pair", "pairs_of", "check_samples"]
QUERY_DISTANCE = 0.3        # m: distances measured up to this; farther pairs count as this far
SUPPORT_LIFT = 0.005        # m: the lift that confirms a touching point with a turned normal is on a support
_NORMAL_COS = 0.999         # a support point's normal within 2.6 deg of the support's


@dataclass
class Pair:
    """Two links: ``a``, ``b`` (body, link), their names, the kind, the movers
    (index of each side in the motion table, None for the environment) and the
    arm whose finger this is against the object (None otherwise)."""

    a: tuple
    b: tuple
    names: tuple
    kind: str
    movers: tuple
    finger_of: int | None = None
    pad: float = 0.0            # m, the collision margins PyBullet puts around the two links' hulls
    pad_b: float = 0.0          # m, that of link b (its closest points lie that far outside it)


def pairs_of(scene) -> tuple:
    """(pairs, movers): every checked pair of the scene, and the movers as
    (arm index, link) for arm links and ("object", -1) for the object."""
    cached = getattr(scene, "_pairs", None)
    if cached is not None:
        return cached
    movers, index = [], {}
    for i, arm in enumerate(scene.arms):
        for link in arm.links:
            if arm.group[link] != -1:               # the base group never moves
                index[(i, link)] = len(movers)
                movers.append((i, link))
    index["object"] = len(movers)
    movers.append(("object", -1))
    obj = (scene.object, -1)
    pairs = []
    for i, arm in enumerate(scene.arms):
        links = arm.links
        for x, la in enumerate(links):
            for lb in links[x + 1:]:
                ga, gb = arm.group[la], arm.group[lb]
                if ga == gb or arm.parent_group[ga] == gb or arm.parent_group[gb] == ga \
                        or (la, lb) in arm.rest_contacts:
                    continue
                pairs.append(Pair((arm.body, la), (arm.body, lb), (arm.link_names[la], arm.link_names[lb]), "self",
                                  (index.get((i, la)), index.get((i, lb)))))
        for la in links:
            ma = index.get((i, la))
            for j in range(i + 1, len(scene.arms)):
                other = scene.arms[j]
                for lb in other.links:
                    mb = index.get((j, lb))
                    if ma is not None or mb is not None:
                        pairs.append(Pair((arm.body, la), (other.body, lb), (arm.link_names[la], other.link_names[lb]),
                                          "arm-arm", (ma, mb)))
            pairs.append(Pair((arm.body, la), obj, (arm.link_names[la], "object"), "arm-object",
                              (ma, index["object"]), i if la in arm.fingers else None))
            if ma is not None:
                for body, link, name in scene.environment:
                    pairs.append(Pair((arm.body, la), (body, link), (arm.link_names[la], name), "arm-environment",
                                      (ma, None)))
    for body, link, name in scene.environment:
        pairs.append(Pair(obj, (body, link), ("object", name), "object-environment", (index["object"], None)))
    for pr in pairs:
        pr.pad_b = scene.margin.get(pr.b, 0.0)
        pr.pad = scene.margin.get(pr.a, 0.0) + pr.pad_b
    scene._pairs = (pairs, movers)
    return scene._pairs


def _motions(scene, movers, joints, poses) -> np.ndarray:
    """Cumulative motion bound (k, movers) of every mover over the samples."""
    k = len(poses)
    out = np.zeros((k, len(movers)))
    dq = [np.abs(np.diff(Q, axis=0)) for Q in joints]
    dp = np.linalg.norm(np.diff(poses[:, :3, 3], axis=0), axis=1)
    Rr = np.einsum("kji,kjl->kil", poses[:-1, :3, :3], poses[1:, :3, :3])
    cos = np.clip(0.5 * (np.trace(Rr, axis1=1, axis2=2) - 1.0), -1.0, 1.0)
    obj = dp + scene.object_radius * np.arccos(cos)
    for m, (i, link) in enumerate(movers):
        step = obj if i == "object" else dq[i] @ scene.arms[i].lever[link]
        out[1:, m] = np.cumsum(step)
    return out


class _Support:
    """Which closest points of an object-environment pair lie on a support plane.

    PyBullet reports a pair's closest points on the hulls inflated by their
    collision margins, but how it splits the margins between the two points
    depends on its algorithm: separated hulls (GJK) give the point on the
    environment a margin off its hull, touching or penetrating ones (its
    penetration solver) up to both margins off (measured: a hexagonal mesh rod
    on one corner on a table, the point on the table 2 mm above its top). The
    point on the environment's own surface is therefore found from the object:
    along the normal, the object's hull reaches its least height (its
    vertices, exactly as PyBullet has them), the environment's surface lies
    the hull distance below it. Without the object's geometry (shapes other
    than meshes and spheres), the reported point is taken on the environment's
    hull or its margin."""

    def __init__(self, task, geometry=None, scene=None):
        self.planes = [(np.asarray(s.pose, dtype=float), np.asarray(s.half_extents, dtype=float), s.name)
                       for s in task.supports]
        self.geometry = geometry            # (hull vertices (k, 3), spheres), object frame; or None
        self.scene = scene                  # to re-measure a pair with the object lifted; or None

    def confirmed_by_lift(self, pr, object_pose, d):
        """The support plane on which the object at ``object_pose`` touches the
        environment link of pair ``pr`` (distance ``d``), confirmed by lifting it
        :data:`SUPPORT_LIFT` along the plane's normal: the pair is then that much
        farther apart and every closest point lies on that plane; or None. The
        object is put back at ``object_pose``."""
        if self.scene is None or object_pose is None:
            return None
        T = np.asarray(object_pose, dtype=float)
        sc = self.scene
        try:
            for S, _, name in self.planes:
                lifted = T.copy()
                lifted[:3, 3] += SUPPORT_LIFT * S[:3, 2]
                sc.set_object(lifted)
                pts = sc.p.getClosestPoints(pr.a[0], pr.b[0], QUERY_DISTANCE, pr.a[1], pr.b[1],
                                            physicsClientId=sc.cid)
                if not pts or min(pt[8] for pt in pts) + pr.pad < d + SUPPORT_LIFT - SUPPORT_TOLERANCE:
                    continue
                near = [pt for pt in pts if pt[8] + pr.pad < d + SUPPORT_LIFT + SUPPORT_TOLERANCE]
                if all(self.name_of(pt[6], pt[7], pr.pad_b) == name
                       for pt in near):
                    return name
        finally:
            sc.set_object(T)
        return None

    def surface_point(self, pt, pad, object_pose):
        """The closest point on the environment's own surface of a closest-points
        record ``pt`` (PyBullet's) of the object at ``object_pose``, or None
        without the object's geometry."""
        if self.geometry is None or object_pose is None:
            return None
        V, spheres = self.geometry
        T = np.asarray(object_pose, dtype=float)
        n = np.asarray(pt[7], dtype=float)
        n = n / np.linalg.norm(n)
        m = np.inf                          # the object's least height along n (the normal from env to object)
        if len(V):
            m = float(np.min((V @ T[:3, :3].T + T[:3, 3]) @ n))
        for c, r in spheres:
            m = min(m, float((T[:3, :3] @ c + T[:3, 3]) @ n) - r)
        if not np.isfinite(m):
            return None
        a = np.asarray(pt[5], dtype=float)
        on_object = a + (m - float(a @ n)) * n   # the object's hull point on the line of the closest points
        return on_object - (pt[8] + pad) * n     # the hulls' distance below it

    def name_of(self, point_on_env, normal_on_env, margin=0.0, surface=None):
        """The support plane a closest point on the environment lies on, or None.
        PyBullet's point on the environment's hull or on its ``margin`` counts, and
        so does ``surface``, that point on the environment's own surface
        (:meth:`surface_point`), when it lies on the plane."""
        for S, half, name in self.planes:
            if float(np.dot(normal_on_env, S[:3, 2])) < _NORMAL_COS:
                continue
            # PyBullet's point on the environment's hull or its margin, or (where it put
            # that point further off) the surface point found from the object; the
            # latter takes the object's least height over all its parts, which for an
            # object of several parts may be another part's than the pair's.
            local = (np.asarray(point_on_env) - S[:3, 3]) @ S[:3, :3]
            height_ok = -SUPPORT_TOLERANCE <= local[2] <= margin + SUPPORT_TOLERANCE
            if not height_ok and surface is not None:
                local = (np.asarray(surface) - S[:3, 3]) @ S[:3, :3]
                height_ok = abs(local[2]) <= SUPPORT_TOLERANCE
            if height_ok and np.all(np.abs(local[:2]) <= half + 1e-9):
                return name
        return None


class _Run:
    """A stretch of samples where one pair violates its limit: where it starts, and its worst sample."""

    def __init__(self, k, d, category, text):
        self.start, self.worst, self.d, self.category, self.text = k, k, d, category, text

    def update(self, k, d, category, text):
        if d < self.d:
            self.worst, self.d, self.category, self.text = k, d, category, text


class _Segment:
    """The state of one segment's check: the pairs' violation runs, and for a
    transfer whether the object is still in its first stretch near a support."""

    def __init__(self, waivers, n_env):
        self.transfer = waivers is not None
        self.prefix = self.transfer and waivers[0]
        self.waive_end = self.transfer and waivers[1]
        self.runs = {}                 # pair -> _Run
        self.approaches = []           # runs of the object nearing a support after a transfer's prefix
        self.near = {}                 # object-environment pair -> its last distance to a support plane
        self.n_env = n_env
        self.last_clear = -1           # last sample with no support within the clearance


def _measure(pr, pts, support, seg, clearance, stats, object_pose=None) -> tuple:
    """(slack, worst violation (d, category, text) or None, distance to a support
    plane or None) of one pair's closest points (the object at ``object_pose``)."""
    if pr.kind == "self":
        clearance = 0.0
    slack, worst, near = QUERY_DISTANCE - clearance, None, None
    for pt in pts:
        d = pt[8] + pr.pad
        name = None
        if pr.kind == "object-environment":
            name = support.name_of(pt[6], pt[7], pr.pad_b, support.surface_point(pt, pr.pad, object_pose))
            if name is None and d < clearance:
                name = support.confirmed_by_lift(pr, object_pose, d)
        waived = name is not None and (not seg.transfer or seg.prefix)
        if name is not None:
            near = d if near is None else min(near, d)
        if name is None and pr.kind != "self":
            stats["min_clearance"] = d if stats["min_clearance"] is None else min(stats["min_clearance"], d)
        if name is not None and d < -SUPPORT_TOLERANCE:
            v = (d, "collision", f"the object sinks {-d:.3g} m into support {name!r} (tolerance "
                                 f"{SUPPORT_TOLERANCE:g} m)")
        elif waived:
            # re-measured before it can sink, or (in a transfer) rise beyond the clearance
            slack = min(slack, d + SUPPORT_TOLERANCE, max(clearance - d, 0.0) if seg.transfer else np.inf)
            continue
        elif d >= clearance and d > 0:     # touching is a collision, whatever the clearance
            slack = min(slack, d - clearance)
            continue
        elif name is not None:
            v = (d, "approach", f"the object comes within {1e3 * d:.3g} mm of support {name!r} away from a "
                                f"placement, less than the clearance {1e3 * clearance:.3g} mm")
        elif d <= 0:
            v = (d, "collision", f"collision: {pr.names[0]} - {pr.names[1]} ({pr.kind}), penetration "
                                 f"{-1e3 * d:.3g} mm")
        else:
            v = (d, "clearance", f"clearance: {pr.names[0]} - {pr.names[1]} ({pr.kind}) {1e3 * d:.3g} mm apart, "
                                 f"less than the clearance {1e3 * clearance:.3g} mm")
        slack = min(slack, d - clearance)
        if worst is None or v[0] < worst[0]:
            worst = v
    return slack, worst, near


def check_samples(scene, task, pairs, movers, joints, poses, holding, waivers, clearance, label, fails, stats):
    """Check one segment's samples: ``joints`` (one (k, n_i) array per arm),
    ``poses`` (k, 4, 4) object poses, ``holding`` (per arm). ``waivers``: None
    for a resting object (it may touch its support throughout), else for a
    transfer (first, last): whether the object may near its support in its first
    stretch (a lift) and its last one (a descent). ``label(k)`` names sample k."""
    p, cid = scene.p, scene.cid
    support = _Support(task, getattr(scene, "object_geometry", None), scene)
    poses = np.asarray(poses, dtype=float)
    C = _motions(scene, movers, joints, poses)
    active = [x for x, pr in enumerate(pairs) if pr.finger_of is None or not holding[pr.finger_of]]
    seg = _Segment(waivers, sum(pairs[x].kind == "object-environment" for x in active))
    heap = [(0, x) for x in active]
    heapq.heapify(heap)
    state, sums = _State(scene, joints, poses), {}
    stats["collision_samples"] = stats.get("collision_samples", 0) + len(poses)
    while heap:
        k, x = heapq.heappop(heap)
        if state.k != k:
            state.set(k)
            stats["collision_instants"] = stats.get("collision_instants", 0) + 1
        pr = pairs[x]
        pts = p.getClosestPoints(pr.a[0], pr.b[0], QUERY_DISTANCE, pr.a[1], pr.b[1], physicsClientId=cid)
        stats["distance_queries"] += 1
        slack, worst, near = _measure(pr, pts, support, seg, clearance, stats, poses[k])
        if pr.kind == "object-environment":
            _support_state(seg, x, k, near, clearance)
        _track(seg, x, k, worst, label, fails)
        nxt = _next_due(C, sums, x, pr.movers, k, slack)
        if nxt < len(poses):
            heapq.heappush(heap, (nxt, x))
    for x in list(seg.runs):
        _emit(seg, seg.runs.pop(x), label, fails)
    for run in seg.approaches:        # the last stretch of a transfer near its support is its descent
        # (strictly after the last clear sample: at that sample another object-support pair, measured
        # after the one found clear, may have started the descent, the clear verdict using its older value)
        if run.start < seg.last_clear or not seg.waive_end:
            fails.add("clearance", f"{label(run.worst)}: {run.text}")


class _State:
    """Puts the scene at sample k: every arm and the object once, then only what moves."""

    def __init__(self, scene, joints, poses):
        self.scene, self.joints = scene, [Q.tolist() for Q in joints]
        self.moving = [i for i, Q in enumerate(joints) if np.any(Q != Q[0])]
        moves = bool(np.any(poses != poses[0]))
        self.objects = scene.object_states(poses if moves else poses[:1])
        self.object_moves = moves
        self.k = None

    def set(self, k) -> None:
        if k == self.k:
            return
        first = self.k is None
        for i in (range(len(self.joints)) if first else self.moving):
            self.scene.set_arm(i, self.joints[i][k])
        if first or self.object_moves:
            self.scene.set_object_state(self.objects[k if self.object_moves else 0])
        self.k = k


def _support_state(seg, x, k, near, clearance) -> None:
    seg.near[x] = near
    if len(seg.near) == seg.n_env and all(v is None or v >= clearance for v in seg.near.values()):
        seg.prefix = False
        seg.last_clear = k


def _track(seg, x, k, worst, label, fails) -> None:
    run = seg.runs.get(x)
    if worst is None:
        if run is not None:
            _emit(seg, seg.runs.pop(x), label, fails)
    elif run is None:
        seg.runs[x] = _Run(k, *worst)
    else:
        run.update(k, *worst)


def _emit(seg, run, label, fails) -> None:
    if run.category == "approach":
        seg.approaches.append(run)
    else:
        fails.add(run.category, f"{label(run.worst)}: {run.text}")


def _next_due(C, sums, x, movers, k, slack) -> int:
    """The first sample after k at which the pair's motion since k reaches ``slack``."""
    if slack <= 0:
        return k + 1
    S = sums.get(x)
    if S is None:
        a, b = movers
        S = np.zeros(len(C))
        for m in (a, b):
            if m is not None:
                S = S + C[:, m]
        sums[x] = S
    return max(k + 1, int(np.searchsorted(S, S[k] + slack, side="left")))
