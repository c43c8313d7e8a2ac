"""The task's models as PyBullet reads them: the validator's own kinematics and
geometry, built afresh from the URDF files (PyBullet's URDF parser, shapes and
collision engine; nothing of the planner's KDL/FCL models). Meshes and
``package://`` URIs resolve as the task's do, and boxes and cylinders are
handed to PyBullet as convex meshes (:mod:`ikswitch.validate.urdf`: PyBullet
rounds a primitive's corners by its collision margin); PyBullet checks each
mesh as its convex hull, which holds the mesh, so a mesh checked as given by
the planner (``mesh_collision: bvh``) is checked here conservatively, one
checked as hulls (``convex``) as the planner does.

:class:`Scene` loads every arm at its base pose, the environment and the
object into a headless PyBullet client, and provides forward kinematics of
the arms' TCP links, the joint limits of each arm's chain (URDF velocity
limits; acceleration limits from ``<urdf stem>_limits.json``, URDF having no
field for them, else the velocity limits over 0.25 s), the object's boxes, and for the collision check: the links,
which of them are rigidly joined (fixed joints), the fingers of each hand, and
a bound on how far each link can move when the joints move. The links off an
arm's chain (gripper fingers on their own joints) stand where the planner
puts them: at the arm's ``joint_positions``, else as their URDF ``<mimic>``
says, else at 0 clamped into their limits.
"""

from __future__ import annotations

import functools
import json
import tempfile
import threading
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from . import urdf as _urdf

__all__ = ["ArmModel", "Scene", "scene_of"]

_CACHE: dict = {}
_CACHE_LOCK = threading.Lock()
_CACHE_SIZE = 4


def _pq(T):
    from ..sim.world import pq_from_pose

    return pq_from_pose(T)


def _pose(pos, quat) -> np.ndarray:
    from ..sim.world import pose_from_pq

    return pose_from_pq(pos, quat)


@dataclass
class ArmModel:
    """One arm in the scene: its PyBullet ``body``, the moving ``joints`` of the
    chain base -> TCP (PyBullet joint indices, in chain order) with their names
    and limits, the ``tcp`` link, the ``fingers`` (the links of the hand, the
    TCP's rigid group and what hangs from it off the chain, with a shape that the
    closing line, the TCP's y axis, runs through), each link's rigid ``group`` (links joined by fixed joints share one)
    and ``lever[link]``: per chain joint, a bound (m/rad) on how far any point of
    that link moves per radian of the joint (1 per metre for a prismatic joint;
    0 for joints that do not move it). ``rest_contacts``: the pairs of its links
    that touch at its reference configuration (see :meth:`Scene._rest_contacts`)."""

    name: str
    body: int
    joints: list
    joint_names: list
    lower: np.ndarray
    upper: np.ndarray
    velocity: np.ndarray
    acceleration: np.ndarray
    tcp: int
    links: list
    link_names: dict
    fingers: set
    group: dict
    hand_links: set = field(default_factory=set)
    lever: dict = field(default_factory=dict)
    parent_group: dict = field(default_factory=dict)
    pad_half_length: float = 0.0
    rest_contacts: set = field(default_factory=set)


#: m: a finger mesh's pad is its surface within this of its innermost point along the closing direction
#: (the Panda's finger pad, a slightly curved face, spans 0.11 mm of it)
PAD_DEPTH = 5e-4


class _Client:
    """PyBullet's functions bound to one headless client, as pybullet_utils'
    BulletClient (whose ``__del__`` raises at interpreter exit) for the set-up;
    the per-sample calls go to the module with ``physicsClientId``, a few
    microseconds faster each than through such a wrapper."""

    def __init__(self, p):
        self._p = p
        self.cid = p.connect(p.DIRECT)

    def __getattr__(self, name):
        attr = getattr(self._p, name)
        return functools.partial(attr, physicsClientId=self.cid) if callable(attr) else attr

    def close(self) -> None:
        try:
            self._p.disconnect(physicsClientId=self.cid)
        except Exception:       # at interpreter exit the module may be gone already
            pass


class Scene:
    """A PyBullet client holding the task's arms, environment and object.

    Not thread safe: :func:`scene_of` hands each caller the scene under a lock.
    """

    def __init__(self, task):
        from ..sim.world import _quiet_native

        with _quiet_native(("stdout", "stderr")):
            import pybullet as p
        self.p = p
        self._files = tempfile.TemporaryDirectory(prefix="ikswitch-validate-")   # resolved URDF copies
        self.margin = {}                                # (body, link) -> collision margin of its hulls
        self._paths = {}                                # body -> the URDF file PyBullet read
        with _quiet_native():
            self.client = c = _Client(p)
            self.cid = c.cid
            flags = 0                                   # boxes and cylinders come as meshes (validate.urdf)
            self.environment = []                       # (body, link, name)
            for e in task.environment:
                b = self._load(e.urdf, e.pose, flags, getattr(e, "packages", None))
                for link in range(-1, c.getNumJoints(b)):
                    if c.getCollisionShapeData(b, link):
                        self.environment.append((b, link, f"env/{self._link_name(b, link)}"))
            self.arms = [self._load_arm(spec, flags) for spec in task.arms]
            self.object = self._load(task.object.urdf, np.eye(4), flags, getattr(task.object, "packages", None))
            self._object_inertial = self._inertial(self.object, -1)
            self.object_radius = self._radius(self.object, -1, np.eye(4))
            self.object_shape = self._object_shape(self.object, task.object, flags)

    @property
    def object_boxes(self) -> list:
        return self.object_shape.boxes

    def __del__(self):
        for name in ("client", "_probe"):
            client = self.__dict__.get(name)
            if client is not None:
                client.close()

    # -- loading ----------------------------------------------------------

    def _inertial(self, body, link) -> np.ndarray:
        info = self.client.getDynamicsInfo(body, link)
        return _pose(info[3], info[4])

    def _load(self, urdf, T, flags, packages) -> int:
        b = self._read(urdf, flags, packages)[0]
        self._place(b, T)
        return b

    def _read(self, urdf, flags, packages) -> tuple:
        """(body, :class:`ikswitch.validate.urdf.UrdfInfo`) of a URDF loaded into the
        client; its mesh links' collision margins noted."""
        path = _urdf.for_pybullet(urdf, packages, self._files.name)
        info = _urdf.read(path)
        b = self.client.loadURDF(path, useFixedBase=True, flags=flags)
        self._paths[b] = path
        for link in range(-1, self.client.getNumJoints(b)):
            if self._link_name(b, link) in info.mesh_links:
                self.margin[(b, link)] = _urdf.MESH_MARGIN
        return b, info

    def _place(self, body, T) -> None:
        """Put the URDF root link frame of ``body`` at the world pose T (PyBullet's
        base pose is the root's inertial frame)."""
        pos, orn = _pq(np.asarray(T, dtype=float) @ self._inertial(body, -1))
        self.client.resetBasePositionAndOrientation(body, pos, orn)

    def _link_name(self, body, link) -> str:
        if link == -1:
            return self.client.getBodyInfo(body)[0].decode()
        return self.client.getJointInfo(body, link)[12].decode()

    def _load_arm(self, spec, flags) -> ArmModel:
        c = self.client
        b, info = self._read(spec.urdf, flags, getattr(spec, "packages", None))
        names = {self._link_name(b, link): link for link in range(-1, c.getNumJoints(b))}
        parent = {j: c.getJointInfo(b, j)[16] for j in range(c.getNumJoints(b))}
        moving = {j for j in parent if c.getJointInfo(b, j)[2] != c.JOINT_FIXED}
        for what, link in (("base_link", spec.base_link), ("tip_link", spec.tip_link)):
            if link not in names:
                raise ValueError(f"arm {spec.name!r}: {what} {link!r} is not a link of {Path(spec.urdf).name} "
                                 "as PyBullet reads it")
        base, tip = names[spec.base_link], names[spec.tip_link]
        chain = _path(parent, base, tip)
        if chain is None:
            raise ValueError(f"arm {spec.name!r}: base_link {spec.base_link!r} is not an ancestor of tip_link "
                             f"{spec.tip_link!r} in {Path(spec.urdf).name}")
        if any(j in moving for j in (_path(parent, -1, base) or [])):
            raise ValueError(f"arm {spec.name!r}: the validator needs base_link {spec.base_link!r} joined to the "
                             f"root of {Path(spec.urdf).name} by fixed joints")
        # base_link at the arm's base pose
        self._place(b, np.eye(4))
        T_base = self._link_pose(b, base)
        self._place(b, np.asarray(spec.base_pose, dtype=float) @ np.linalg.inv(T_base))
        joints = [j for j in chain if j in moving]
        joint_info = [c.getJointInfo(b, j) for j in joints]
        joint_names = [i[1].decode() for i in joint_info]
        velocity = np.array([i[11] for i in joint_info])
        arm = ArmModel(name=spec.name, body=b, joints=joints, joint_names=joint_names,
                       lower=np.array([i[8] for i in joint_info]), upper=np.array([i[9] for i in joint_info]),
                       velocity=velocity, acceleration=_acceleration_limits(spec, joint_names, velocity),
                       tcp=tip, links=[link for link in range(-1, c.getNumJoints(b))
                                       if c.getCollisionShapeData(b, link)],
                       link_names={link: f"{spec.name}/{self._link_name(b, link)}" for link in names.values()},
                       fingers=set(), group={})
        self._place_off_chain(arm, spec, info, moving)
        self._groups(arm, parent, moving)
        self._levers(arm, parent, joint_info)
        arm.pad_half_length = self._pad_half_length(arm, info)
        arm.rest_contacts = self._rest_contacts(arm)
        return arm

    def _place_off_chain(self, arm, spec, info, moving) -> None:
        """The movable joints off the chain at the arm's ``joint_positions``, else at
        their ``<mimic>`` of another such joint, else at 0 clamped into their limits."""
        c, given = self.client, dict(getattr(spec, "joint_positions", None) or {})
        off = {c.getJointInfo(arm.body, j)[1].decode(): j for j in moving if j not in arm.joints}
        values: dict = {}

        def value(name, depth=0):
            if name not in values:
                lo, hi = c.getJointInfo(arm.body, off[name])[8:10]
                if name in given:
                    values[name] = float(given[name])
                elif name in info.mimic and depth < 16:
                    master, mult, offset = info.mimic[name]
                    if master not in off:
                        raise ValueError(f"arm {spec.name!r}: joint {name!r} off the chain mimics {master!r}, "
                                         "which is not a movable joint off the chain; give it in joint_positions")
                    values[name] = mult * value(master, depth + 1) + offset
                else:
                    values[name] = min(max(0.0, lo), hi) if lo <= hi else 0.0
            return values[name]

        for name, j in off.items():
            c.resetJointState(arm.body, j, value(name))

    def _pad_half_length(self, arm, info) -> float:
        """Half the extent along TCP x of the fingers' pads (the smallest), the
        half length of a pad's line contact. The fingers are the shapes of the hand
        that the closing line (the TCP's y axis) runs through, on either side of
        the TCP (:meth:`_finger_shapes`); a pad is the part of such a shape within
        :data:`PAD_DEPTH` of its innermost point along that line, and its half
        length the least of its extents on both sides of the TCP along TCP x. 0 (a
        point contact) for a hand without such shapes."""
        pads = [max(0.0, min(float(pad[:, 0].max()), -float(pad[:, 0].min())))
                for pad in self._finger_shapes(arm, info).values() for pad in pad]
        return min(pads) if pads else 0.0

    def _finger_shapes(self, arm, info) -> dict:
        """The hand's finger pads: link -> [pad vertices (TCP frame) of each of its
        shapes the closing line runs through]. Sets ``arm.fingers`` to those links
        (a gripper whose fingers are shapes of one link, as a UR's tool0 of
        example-robot-data, has that link for its fingers; a leaf link off the
        closing line, such as a UR's ee_link marker, is none)."""
        T_tcp = self._link_pose(arm.body, arm.tcp)
        out = {}
        for link in sorted(arm.hand_links):
            for V in self._shape_vertices(arm.body, link, info):
                local = (V - T_tcp[:3, 3]) @ T_tcp[:3, :3]     # TCP frame
                y = local[:, 1]
                if not (np.all(y > 0) or np.all(y < 0)) or not _crosses(local[:, [0, 2]]):
                    continue
                inner = y.min() if y.mean() > 0 else y.max()    # the side facing the TCP
                out.setdefault(link, []).append(local[np.abs(y - inner) <= PAD_DEPTH])
        arm.fingers = set(out)
        return out

    def _shape_vertices(self, body, link, info) -> list:
        """World vertices of each collision shape of a link: a URDF box's 8 corners,
        the hull of a mesh (PyBullet's), nothing for other shapes."""
        boxes = info.boxes.get(self._link_name(body, link), [])
        shapes = self.client.getCollisionShapeData(body, link)
        T_link = self._link_pose(body, link)
        if len(boxes) == len(shapes):
            corners = np.array([(x, y, z) for x in (-0.5, 0.5) for y in (-0.5, 0.5) for z in (-0.5, 0.5)])
            return [(corners * size) @ (T_link @ L)[:3, :3].T + (T_link @ L)[:3, 3] for L, size in boxes]
        return [self._hull_vertices(body, link, [sh]) for sh in shapes if sh[2] == self.client.GEOM_MESH]

    def _hull_vertices(self, body, link, shapes) -> np.ndarray:
        """World vertices of the hulls of a link's collision meshes (each on its own
        in a client of its own: getMeshData gives a link's first mesh only)."""
        s = self.client.getLinkState(body, link, computeForwardKinematics=True)
        T_com = _pose(s[0], s[1])               # shape frames are given in the link's inertial frame
        probe = _Client(self.p)
        try:
            out = []
            for sh in shapes:
                alone = probe.createMultiBody(0, probe.createCollisionShape(
                    probe.GEOM_MESH, fileName=sh[4].decode(), meshScale=sh[3]))
                v = np.array(probe.getMeshData(alone)[1], dtype=float).reshape(-1, 3)
                L = T_com @ _pose(sh[5], sh[6])
                out.append(v @ L[:3, :3].T + L[:3, 3])
            return np.concatenate(out)
        finally:
            probe.close()

    def _groups(self, arm, parent, moving) -> None:
        """Rigid groups (links joined by fixed joints), the group each group hangs
        from, and the hand: the links with shapes in the TCP's group or hanging
        from it (on fixed joints or the gripper's own)."""
        c = self.client
        n = c.getNumJoints(arm.body)
        group = {-1: -1}
        for link in range(n):                   # PyBullet orders links parent first
            group[link] = link if link in moving else group[parent[link]]
        arm.group = group
        arm.parent_group = {g: (group[parent[g]] if g != -1 else None) for g in set(group.values())}
        children = {link: [k for k in range(n) if parent[k] == link] for link in range(-1, n)}
        def on_hand(link):
            while link != -1 and group[link] != group[arm.tcp]:
                link = parent[link]
            return link != -1 or group[-1] == group[arm.tcp]

        # the hand's links with shapes; the fingers among them: _finger_shapes
        arm.hand_links = {link for link in range(-1, n) if on_hand(link) and c.getCollisionShapeData(arm.body, link)}

    def _rest_contacts(self, arm) -> set:
        """Pairs (la, lb) of the arm's links, neither rigidly nor adjacently joined,
        that touch or overlap at its reference configuration (every chain joint at
        0 clamped into its limits): coarse geometry where the links meet, left
        out of the check as the planner leaves them (MoveIt's "Default" pairs)."""
        c = self.client
        q = np.clip(0.0, arm.lower, arm.upper)
        c.resetJointStatesMultiDof(arm.body, arm.joints, [[float(v)] for v in q])
        out = set()
        for x, la in enumerate(arm.links):
            for lb in arm.links[x + 1:]:
                ga, gb = arm.group[la], arm.group[lb]
                if ga == gb or arm.parent_group[ga] == gb or arm.parent_group[gb] == ga:
                    continue
                pad = self.margin.get((arm.body, la), 0.0) + self.margin.get((arm.body, lb), 0.0)
                if any(pt[8] + pad <= 0.0 for pt in c.getClosestPoints(arm.body, arm.body, 0.0, la, lb)):
                    out.add((la, lb))
        return out

    def _levers(self, arm, parent, info) -> None:
        """lever[link][k]: a bound on the displacement of any point of ``link`` per unit
        motion of chain joint k, valid in every configuration: the distance from the
        joint's axis to the point is at most the sum of the (constant) distances
        between the link frames on the way, plus the link's radius about its frame."""
        c = self.client
        c.resetJointStatesMultiDof(arm.body, arm.joints, [[0.0]] * len(arm.joints))
        origin = {link: self._link_pose(arm.body, link)[:3, 3] for link in range(-1, c.getNumJoints(arm.body))}
        prismatic = [i[2] == c.JOINT_PRISMATIC for i in info]
        for link in arm.links:
            radius = self._radius(arm.body, link, self._link_pose(arm.body, link))
            path = _path(parent, -1, link) or []
            lev = np.zeros(len(arm.joints))
            for k, j in enumerate(arm.joints):
                if j not in path:
                    continue
                if prismatic[k]:
                    lev[k] = 1.0
                    continue
                below = path[path.index(j):]       # joint j's child link ... link
                reach = sum(float(np.linalg.norm(origin[b] - origin[a])) for a, b in zip(below, below[1:]))
                lev[k] = reach + radius
            arm.lever[link] = lev

    def _radius(self, body, link, T_link) -> float:
        """Radius about the link frame's origin of a ball holding the link's shapes
        (from the corners of their world bounding box)."""
        lo, hi = (np.array(x) for x in self.client.getAABB(body, link))
        corners = np.array([[x, y, z] for x in (lo[0], hi[0]) for y in (lo[1], hi[1]) for z in (lo[2], hi[2])])
        return float(np.linalg.norm(corners - T_link[:3, 3], axis=1).max())

    def _object_shape(self, body, spec, flags):
        """The object as PyBullet reads it (:class:`ikswitch.validate.statics.ObjectShape`):
        its boxes (name, pose in the object's link frame, full sizes), the vertices
        of its meshes' hulls, and rays against it in a client of its own."""
        from .statics import ObjectShape

        c = self.client
        self._probe = _Client(self.p)
        inertial = self._inertial(body, -1)
        info = _urdf.read(self._paths[body])
        boxes = [(f"box {k}", L, size) for k, (L, size) in enumerate(info.boxes.get(self._link_name(body, -1), []))]
        vertices, self.object_other_shapes = [], 0
        hull, spheres, other = [], [], False    # every shape's hull vertices, spheres (centre, radius)
        for k, s in enumerate(c.getCollisionShapeData(body, -1)):
            L = inertial @ _pose(s[5], s[6])    # shape frames are given in the link's inertial frame
            if s[2] == c.GEOM_MESH:
                # getMeshData gives the first mesh of a link only: each mesh's hull on its own in the probe
                shape = self._probe.createCollisionShape(c.GEOM_MESH, fileName=s[4].decode(), meshScale=s[3])
                alone = self._probe.createMultiBody(0, shape)
                v = np.array(self._probe.getMeshData(alone)[1], dtype=float).reshape(-1, 3)
                self._probe.removeBody(alone)
                hull.append(v @ L[:3, :3].T + L[:3, 3])
                if not _urdf.is_primitive(s[4].decode()):      # a box (above) or a cylinder
                    vertices.append(hull[-1])
            elif s[2] == c.GEOM_SPHERE:
                spheres.append((L[:3, 3], float(s[3][0])))
                self.object_other_shapes += 1
            else:
                self.object_other_shapes += 1
                other = True
        #: the object's collision geometry as PyBullet checks it, in the object frame: the hulls'
        #: vertices (k, 3) and spheres [(centre, radius)]; None with a shape of another kind
        self.object_geometry = None if other else (
            np.concatenate(hull) if hull else np.zeros((0, 3)), spheres)
        probe = self._probe.loadURDF(self._paths[body], useFixedBase=True, flags=flags)
        pos, orn = _pq(inertial)                # the object frame at the probe's origin
        self._probe.resetBasePositionAndOrientation(probe, pos, orn)
        reach = 2.0 * self.object_radius + 0.1

        def ray(origin, direction):
            start = np.asarray(origin, dtype=float) + reach * np.asarray(direction, dtype=float)
            hit = self._probe.rayTest(start.tolist(), np.asarray(origin, dtype=float).tolist())[0]
            if hit[0] != probe:
                return None
            # a ray meets a mesh's hull at its collision margin
            return float(np.linalg.norm(np.asarray(hit[3]) - origin)) - self.margin.get((body, hit[1]), 0.0)

        return ObjectShape(boxes, np.concatenate(vertices) if vertices else np.zeros((0, 3)), ray)

    def _link_pose(self, body, link) -> np.ndarray:
        if link == -1:
            pos, orn = self.client.getBasePositionAndOrientation(body)
            return _pose(pos, orn) @ np.linalg.inv(self._inertial(body, -1))
        s = self.client.getLinkState(body, link, computeForwardKinematics=True)
        return _pose(s[4], s[5])

    # -- state and kinematics ------------------------------------------------

    def set_arm(self, i: int, q) -> None:
        arm = self.arms[i]
        q = q.tolist() if isinstance(q, np.ndarray) else q
        self.p.resetJointStatesMultiDof(arm.body, arm.joints, [[v] for v in q], physicsClientId=self.cid)

    def set_object(self, T) -> None:
        pos, orn = _pq(np.asarray(T, dtype=float) @ self._object_inertial)
        self.p.resetBasePositionAndOrientation(self.object, pos, orn, physicsClientId=self.cid)

    def object_states(self, poses) -> list:
        """PyBullet base (position, quaternion) of the object at each of the poses (k, 4, 4)."""
        from scipy.spatial.transform import Rotation

        B = np.asarray(poses, dtype=float) @ self._object_inertial
        quats = Rotation.from_matrix(B[:, :3, :3]).as_quat()
        return list(zip(B[:, :3, 3].tolist(), quats.tolist()))

    def set_object_state(self, state) -> None:
        self.p.resetBasePositionAndOrientation(self.object, state[0], state[1], physicsClientId=self.cid)

    def tcp_poses(self, i: int, Q) -> np.ndarray:
        """World poses (m, 4, 4) of arm i's TCP link at the joint vectors Q (m, n).
        PyBullet computes in single precision: about 1e-6 m and rad."""
        arm, p, cid = self.arms[i], self.p, self.cid
        Q = np.asarray(Q, dtype=float).tolist()
        pos, rot = np.empty((len(Q), 3)), np.empty((len(Q), 9))
        for k, q in enumerate(Q):
            p.resetJointStatesMultiDof(arm.body, arm.joints, [[v] for v in q], physicsClientId=cid)
            s = p.getLinkState(arm.body, arm.tcp, computeForwardKinematics=True, physicsClientId=cid)
            pos[k] = s[4]
            rot[k] = p.getMatrixFromQuaternion(s[5], physicsClientId=cid)
        out = np.zeros((len(Q), 4, 4))
        out[:, :3, :3] = rot.reshape(-1, 3, 3)
        out[:, :3, 3] = pos
        out[:, 3, 3] = 1.0
        return out


def _path(parent: dict, top: int, link: int):
    """Links from ``top`` down to ``link`` (both included), or None when ``top``
    is not an ancestor of ``link``."""
    out = [link]
    while out[-1] != top:
        if out[-1] == -1:
            return None
        out.append(parent[out[-1]])
    return out[::-1]


def _crosses(points) -> bool:
    """Does the convex hull of 2-D ``points`` (a shape seen along the closing line)
    hold the origin (where that line runs)? False for a degenerate (flat) view."""
    from scipy.spatial import Delaunay, QhullError

    try:
        return bool(Delaunay(np.asarray(points, dtype=float)).find_simplex(np.zeros(2)) >= 0)
    except (QhullError, ValueError):
        return False


#: s: the acceleration limits of an arm without a limits file, as ikswitch documents
#: them for its arms (README, "Robot descriptions"): each joint's URDF velocity limit
#: divided by this (full speed from rest in 0.25 s). Stated here again: the contract
#: is checked, not the planner's code.
DEFAULT_ACCELERATION_TIME = 0.25


def _acceleration_limits(spec, joint_names, velocity) -> np.ndarray:
    """From ``<urdf stem>_limits.json`` beside the URDF (``{"acceleration": {joint:
    value}}``; infinite, unchecked, for a joint it does not list); without one, the
    URDF velocity limits over :data:`DEFAULT_ACCELERATION_TIME` (none for a joint
    without a finite, positive velocity limit)."""
    f = Path(spec.urdf).with_name(Path(spec.urdf).stem + "_limits.json")
    if not f.is_file():
        v = np.asarray(velocity, dtype=float)
        return np.where(np.isfinite(v) & (v > 0), v / DEFAULT_ACCELERATION_TIME, np.inf)
    try:
        table = json.loads(f.read_text())["acceleration"]
        return np.array([float(table.get(n, np.inf)) for n in joint_names])
    except (ValueError, KeyError, TypeError, AttributeError) as e:
        raise ValueError(f"arm {spec.name!r}: {f.name}: bad acceleration limits file ({e})") from None


def _options(spec) -> tuple:
    """A model's loading options that change the scene: its packages and off-chain joint positions."""
    return tuple(sorted(dict(getattr(spec, "packages", None) or {}).items())), tuple(sorted(
        dict(getattr(spec, "joint_positions", None) or {}).items()))


def _key(task) -> tuple:
    return (tuple((a.name, str(a.urdf), a.base_link, a.tip_link, np.asarray(a.base_pose).tobytes(), _options(a))
                  for a in task.arms),
            tuple((str(e.urdf), np.asarray(e.pose).tobytes(), _options(e)) for e in task.environment),
            str(task.object.urdf), _options(task.object))


class scene_of:
    """``with scene_of(task) as scene:`` the task's scene, built once per set of
    models and reused (at most a few kept), held under a lock meanwhile."""

    def __init__(self, task):
        key = _key(task)
        with _CACHE_LOCK:
            entry = _CACHE.pop(key, None)
            if entry is None:
                entry = (Scene(task), threading.RLock())
            _CACHE[key] = entry                     # most recently used last
            while len(_CACHE) > _CACHE_SIZE:
                _CACHE.pop(next(iter(_CACHE)))
        self.scene, self.lock = entry

    def __enter__(self) -> Scene:
        self.lock.acquire()
        return self.scene

    def __exit__(self, *exc):
        self.lock.release()
        return False
