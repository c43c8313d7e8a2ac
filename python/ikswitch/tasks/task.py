"""The model of a closed-chain manipulation task: the :class:`Task`, its parts
(arms, object, environment, supports, sampling box) and what it builds: the
arms, the collision world, the IK combinations that hold the object, and the
checks of the start and the goal against them.

Reading and writing task files (the fields, their checks and errors) is
:mod:`ikswitch.tasks.task_file`; the parts parse their fields with it.
"""

from __future__ import annotations

import itertools
import os
import types
from dataclasses import dataclass, fields
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .. import _core
from ..geometry import pose_residual
from ..kinematics import Arm
from ..models import acceleration_limits
from ..parameters import PARAMETERS
from .task_file import (MODEL_PARTS, OPTIONAL, REQUIRED, FieldError, _check_keys, _parse_count,
                        _parse_joint_positions, _parse_mesh_collision, _parse_name, _parse_number, _parse_packages,
                        _parse_pose, _parse_redundancy, _parse_vector, _plain, _pose_dict, _readonly, _urdf_ref,
                        parse_params, resolve_urdf, save_task, search_packages, task_from_dict, task_to_dict)

__all__ = [
    "ArmSpec",
    "EnvironmentSpec",
    "FieldError",
    "ObjectSpec",
    "SamplingBox",
    "SupportSurface",
    "Task",
    "best_ik_combination",
    "ik_combinations",
    "resolve_urdf",
    "search_packages",
]

#: A start configuration must match the grasps within these tolerances.
GRASP_POSITION_TOLERANCE = 1e-4   # m
GRASP_ROTATION_TOLERANCE = 1e-3   # rad


def _small(x: float) -> str:
    """A residual for a message: 3 significant digits, 0 below 1e-9."""
    return "0" if abs(x) < 1e-9 else f"{x:.3g}"


_TCP_URDFS: dict = {}


def _urdf_with_tcp(urdf: str, tip_link: str, offset, packages) -> str:
    """A copy of ``urdf`` with the link ``ikswitch_tcp`` fixed to ``tip_link`` at
    ``offset`` and its mesh paths made absolute, in a temporary folder (once per
    process and content)."""
    import hashlib
    import tempfile
    import xml.etree.ElementTree as ET

    from ..geometry import matrix_to_rpy
    from ..models import urdf_with_resolved_meshes

    T = np.asarray(offset, dtype=float)
    key = (str(urdf), tip_link, T.tobytes(), tuple(sorted(dict(packages or {}).items())))
    if key in _TCP_URDFS and Path(_TCP_URDFS[key]).is_file():
        return _TCP_URDFS[key]
    digest = hashlib.sha1(repr(key).encode()).hexdigest()[:16]
    folder = Path(tempfile.gettempdir()) / f"ikswitch-tcp-{os.getuid() if hasattr(os, 'getuid') else 0}" / digest
    resolved = urdf_with_resolved_meshes(urdf, out_dir=folder / "resolved", packages=search_packages(packages))
    tree = ET.parse(resolved)
    robot = tree.getroot()
    links = {e.get("name") for e in robot.findall("link")}
    if tip_link not in links:
        raise FieldError("tip_link", f"{tip_link!r} is not a link of {Path(urdf).name} (the tcp_offset is given in it)")
    if ArmSpec.TCP_LINK in links:
        raise FieldError("tcp_offset", f"{Path(urdf).name} already has a link {ArmSpec.TCP_LINK!r}")
    ET.SubElement(robot, "link", name=ArmSpec.TCP_LINK)
    joint = ET.SubElement(robot, "joint", name=ArmSpec.TCP_LINK + "_joint", type="fixed")
    ET.SubElement(joint, "parent", link=tip_link)
    ET.SubElement(joint, "child", link=ArmSpec.TCP_LINK)
    ET.SubElement(joint, "origin", xyz=" ".join(f"{v:.17g}" for v in T[:3, 3]),
                  rpy=" ".join(f"{v:.17g}" for v in matrix_to_rpy(T[:3, :3])))
    out = folder / Path(urdf).name
    tree.write(out)
    _TCP_URDFS[key] = str(out)
    return str(out)



# ---------------------------------------------------------------------------
# Parts of a task.
# ---------------------------------------------------------------------------

@dataclass(frozen=True, eq=False)
class ArmSpec:
    """One arm: a URDF chain ``base_link`` -> ``tip_link`` (the TCP) placed at ``base_pose``.

    ``dof``: the number of joints the chain must have. When not given it is the
    number of joints in the ``<urdf stem>_limits.json`` beside the URDF (the
    joints of the robot, as for the bundled VS060), or not checked without one;
    a chain that ends at the wrong link then fails to build with a clear error.

    ``redundancy`` (7-joint arms): how IK resolves the redundancy, a mapping
    ``{joint: name, samples: n}`` or ``{joint: name, values: [...]}`` (see
    :class:`ikswitch.Arm`); by default one joint is held at the centres of 8
    equal cells of its range. A task file writes it under the arm::

        arms:
          - {name: left, urdf: panda.urdf, base_link: panda_link0, tip_link: panda_grasptarget,
             redundancy: {joint: panda_joint7, samples: 12}}

    ``mesh_collision``: ``"bvh"`` (meshes as given, the default) or ``"convex"``
    (one convex hull per mesh); ``joint_positions``: positions of the movable
    joints off the chain (gripper fingers; others at 0 clamped into their limits);
    ``packages``: ``{package name: folder}`` for ``package://`` URIs (a task file's
    ``packages:`` fills it).

    ``tcp_offset``: the TCP in the ``tip_link`` frame, for a URDF without a link at
    the TCP (the fingertip centre, fingers closing along TCP y, approach along TCP z,
    the convention of the grasps and of the statics). The arm is then a copy of the
    URDF with a link ``ikswitch_tcp`` fixed there and its mesh paths made absolute:
    ``urdf`` and ``tip_link`` are that copy and that link (what the planner, the
    validator and the simulation load), ``source_urdf`` and ``source_tip_link`` the
    file's, which the task file keeps.
    """

    name: str
    urdf: str
    base_link: str = "base_link"
    tip_link: str = "tcp"
    base_pose: Any = None
    dof: Any = None
    redundancy: Any = None
    mesh_collision: Any = None
    joint_positions: Any = None
    packages: Any = None
    tcp_offset: Any = None
    source_urdf: Any = None
    source_tip_link: Any = None

    def __post_init__(self):
        try:
            object.__setattr__(self, "name", _parse_name(self.name, "name"))
            object.__setattr__(self, "packages", _parse_packages(self.packages))
            object.__setattr__(self, "urdf", resolve_urdf(self.urdf, name="urdf", packages=self.packages))
            object.__setattr__(self, "mesh_collision", _parse_mesh_collision(self.mesh_collision))
            object.__setattr__(self, "joint_positions", _parse_joint_positions(self.joint_positions))
            object.__setattr__(self, "base_link", _parse_name(self.base_link, "base_link"))
            object.__setattr__(self, "tip_link", _parse_name(self.tip_link, "tip_link"))
            object.__setattr__(self, "base_pose", _parse_pose(np.eye(4) if self.base_pose is None else self.base_pose,
                                                              "base_pose"))
            if self.dof is not None:
                object.__setattr__(self, "dof", _parse_count(self.dof, "dof", positive=True))
            if self.redundancy is not None:
                object.__setattr__(self, "redundancy", _parse_redundancy(self.redundancy, "redundancy"))
            # the file's URDF and tip link (set once; a copy made by dataclasses.replace keeps them)
            if self.source_urdf is not None:
                object.__setattr__(self, "urdf", resolve_urdf(self.source_urdf, name="urdf", packages=self.packages))
                object.__setattr__(self, "tip_link", _parse_name(self.source_tip_link, "tip_link"))
            object.__setattr__(self, "source_urdf", None)
            object.__setattr__(self, "source_tip_link", None)
            if self.tcp_offset is not None:
                object.__setattr__(self, "tcp_offset", _parse_pose(self.tcp_offset, "tcp_offset"))
                object.__setattr__(self, "source_urdf", self.urdf)
                object.__setattr__(self, "source_tip_link", self.tip_link)
                object.__setattr__(self, "urdf", _urdf_with_tcp(self.urdf, self.tip_link, self.tcp_offset,
                                                                self.packages))
                object.__setattr__(self, "tip_link", self.TCP_LINK)
        except FieldError as e:
            raise FieldError(e.field, e.problem, "ArmSpec") from None

    TCP_LINK = "ikswitch_tcp"

    @property
    def file_urdf(self) -> str:
        """The URDF as the task gives it (``source_urdf`` with a ``tcp_offset``)."""
        return self.urdf if self.source_urdf is None else self.source_urdf

    @property
    def expected_dof(self):
        """``dof``, else the number of joints of the limits file beside the URDF, else None."""
        if self.dof is not None:
            return self.dof
        limits = acceleration_limits(self.file_urdf)
        return len(limits) if limits else None

    def make_arm(self) -> Arm:
        """The arm; raises ValueError when its chain does not have ``expected_dof`` joints."""
        expected = self.expected_dof
        redundancy = None if self.redundancy is None else dict(self.redundancy)
        try:
            return Arm(self.urdf, self.base_link, self.tip_link, base_pose=np.array(self.base_pose),
                       acceleration_limits=acceleration_limits(self.file_urdf),
                       expected_dof=expected, redundancy=redundancy, mesh_collision=self.mesh_collision,
                       packages=search_packages(self.packages),
                       joint_positions=None if self.joint_positions is None else dict(self.joint_positions))
        except ValueError as e:
            if redundancy is not None and "IK options" in str(e):
                raise FieldError("redundancy", f"does not apply: {e}", "ArmSpec") from None
            if expected is not None and self.dof is None and "expected_dof" in str(e):
                limits = Path(self.file_urdf).stem + "_limits.json"
                raise type(e)(f"{e} (the joints listed in {limits}; give the arm a 'dof' to use another "
                              "chain)") from None
            raise

    def to_dict(self, relative_to=None) -> dict:
        d = {"name": self.name, "urdf": _urdf_ref(self.file_urdf, relative_to), "base_link": self.base_link,
             "tip_link": self.tip_link if self.source_tip_link is None else self.source_tip_link,
             "base_pose": _pose_dict(self.base_pose)}
        if self.dof is not None:
            d["dof"] = self.dof
        if self.redundancy is not None:
            d["redundancy"] = {k: (list(v) if isinstance(v, list) else v) for k, v in self.redundancy.items()}
        if self.mesh_collision is not None:
            d["mesh_collision"] = self.mesh_collision
        if self.joint_positions is not None:
            d["joint_positions"] = dict(self.joint_positions)
        if self.tcp_offset is not None:
            d["tcp_offset"] = _pose_dict(self.tcp_offset)
        return d

    @classmethod
    def from_dict(cls, d: Mapping, base_dir=None, packages=None) -> "ArmSpec":
        _check_keys(d, "", ("name", "urdf"), ("base_link", "tip_link", "base_pose", "dof", "redundancy",
                                               "mesh_collision", "joint_positions", "tcp_offset"))
        return cls(d["name"], resolve_urdf(d["urdf"], base_dir, packages=packages), d.get("base_link", "base_link"),
                   d.get("tip_link", "tcp"), d.get("base_pose"), d.get("dof"), redundancy=d.get("redundancy"),
                   mesh_collision=d.get("mesh_collision"), joint_positions=d.get("joint_positions"),
                   packages=packages, tcp_offset=d.get("tcp_offset"))

    def __eq__(self, other):
        return isinstance(other, ArmSpec) and (
            self.name, self.urdf, self.base_link, self.tip_link, self.dof, self.redundancy, self.mesh_collision,
            _plain(self.joint_positions), dict(self.packages)) == (
            other.name, other.urdf, other.base_link, other.tip_link, other.dof, other.redundancy,
            other.mesh_collision, _plain(other.joint_positions), dict(other.packages)) and np.array_equal(
                self.base_pose, other.base_pose) \
            and (self.tcp_offset is None) == (other.tcp_offset is None) \
            and (self.tcp_offset is None or np.array_equal(self.tcp_offset, other.tcp_offset))

    __hash__ = None


@dataclass(frozen=True, eq=False)
class ObjectSpec:
    """The manipulated object: a URDF (links joined by fixed joints; primitives or
    meshes) and its mass properties; ``mass`` (kg), ``com`` (object frame) and
    ``inertia`` (3x3 at the COM) default to the URDF's ``<inertial>``, and for
    links without one to their closed collision geometry at ``density`` (kg/m^3)
    when given. ``mesh_collision``: ``"bvh"`` (the default) or ``"convex"``;
    ``packages`` as for :class:`ArmSpec`."""

    urdf: str
    mass: Any = None
    com: Any = None
    inertia: Any = None
    density: Any = None
    mesh_collision: Any = None
    packages: Any = None

    def __post_init__(self):
        try:
            object.__setattr__(self, "packages", _parse_packages(self.packages))
            object.__setattr__(self, "urdf", resolve_urdf(self.urdf, name="urdf", packages=self.packages))
            object.__setattr__(self, "mesh_collision", _parse_mesh_collision(self.mesh_collision))
            if self.density is not None:
                object.__setattr__(self, "density", _parse_number(self.density, "density", 0.0, strict=True))
            body = None
            if self.mass is None or self.com is None or self.inertia is None:
                try:
                    body = self.make_body()
                except ValueError as e:
                    raise FieldError("urdf", f"cannot read the object: {e}") from None
            if self.mass is None and not body.mass > 0:
                raise FieldError("mass", "is missing: the URDF gives the object no mass (no <inertial>); give "
                                         "'mass' (and 'com', 'inertia') or a 'density' (kg/m^3) to compute them "
                                         "from its collision geometry")
            mass = body.mass if self.mass is None else self.mass
            object.__setattr__(self, "mass", _parse_number(mass, "mass", 0.0, strict=True))
            object.__setattr__(self, "com", _parse_vector(body.com if self.com is None else self.com, "com", 3))
            inertia = np.array(body.inertia if self.inertia is None else self.inertia, dtype=float)
            if inertia.shape != (3, 3) or not np.all(np.isfinite(inertia)) or np.abs(inertia - inertia.T).max() > 1e-9:
                raise FieldError("inertia", f"must be a symmetric 3x3 matrix, got {self.inertia!r}")
            object.__setattr__(self, "inertia", _readonly(inertia))
        except FieldError as e:
            raise FieldError(e.field, e.problem, "ObjectSpec") from None

    def make_body(self):
        """The object as a :class:`ikswitch.RigidBody` (read with this spec's options)."""
        return _core.RigidBody.from_urdf(self.urdf, mesh_collision=self.mesh_collision, packages=search_packages(self.packages),
                                         density=self.density)

    def to_dict(self, relative_to=None) -> dict:
        d = {"urdf": _urdf_ref(self.urdf, relative_to), "mass": self.mass, "com": self.com.tolist(),
             "inertia": self.inertia.tolist()}
        if self.density is not None:
            d["density"] = self.density
        if self.mesh_collision is not None:
            d["mesh_collision"] = self.mesh_collision
        return d

    @classmethod
    def from_dict(cls, d: Mapping, base_dir=None, packages=None) -> "ObjectSpec":
        if isinstance(d, (str, os.PathLike)):
            d = {"urdf": d}
        _check_keys(d, "", ("urdf",), ("mass", "com", "inertia", "density", "mesh_collision"))
        return cls(resolve_urdf(d["urdf"], base_dir, packages=packages), d.get("mass"), d.get("com"),
                   d.get("inertia"), d.get("density"), d.get("mesh_collision"), packages)

    def __eq__(self, other):
        return (isinstance(other, ObjectSpec) and self.urdf == other.urdf and self.mass == other.mass
                and np.array_equal(self.com, other.com) and np.array_equal(self.inertia, other.inertia)
                and self.density == other.density and self.mesh_collision == other.mesh_collision
                and dict(self.packages) == dict(other.packages))

    __hash__ = None


@dataclass(frozen=True, eq=False)
class EnvironmentSpec:
    """A static environment model (URDF; primitives or meshes) placed at ``pose``;
    ``mesh_collision`` and ``packages`` as for :class:`ArmSpec`."""

    urdf: str
    pose: Any = None
    mesh_collision: Any = None
    packages: Any = None

    def __post_init__(self):
        try:
            object.__setattr__(self, "packages", _parse_packages(self.packages))
            object.__setattr__(self, "urdf", resolve_urdf(self.urdf, name="urdf", packages=self.packages))
            object.__setattr__(self, "pose", _parse_pose(np.eye(4) if self.pose is None else self.pose, "pose"))
            object.__setattr__(self, "mesh_collision", _parse_mesh_collision(self.mesh_collision))
        except FieldError as e:
            raise FieldError(e.field, e.problem, "EnvironmentSpec") from None

    def make_body(self):
        """The environment model as a :class:`ikswitch.RigidBody` (in its own frame)."""
        return _core.RigidBody.from_urdf(self.urdf, mesh_collision=self.mesh_collision, packages=search_packages(self.packages))

    def to_dict(self, relative_to=None) -> dict:
        d = {"urdf": _urdf_ref(self.urdf, relative_to), "pose": _pose_dict(self.pose)}
        if self.mesh_collision is not None:
            d["mesh_collision"] = self.mesh_collision
        return d

    @classmethod
    def from_dict(cls, d, base_dir=None, packages=None) -> "EnvironmentSpec":
        if isinstance(d, (str, os.PathLike)):
            d = {"urdf": d}
        _check_keys(d, "", ("urdf",), ("pose", "mesh_collision"))
        return cls(resolve_urdf(d["urdf"], base_dir, packages=packages), d.get("pose"), d.get("mesh_collision"),
                   packages)

    def __eq__(self, other):
        return (isinstance(other, EnvironmentSpec) and self.urdf == other.urdf
                and np.array_equal(self.pose, other.pose) and self.mesh_collision == other.mesh_collision
                and dict(self.packages) == dict(other.packages))

    __hash__ = None


@dataclass(frozen=True, eq=False)
class SupportSurface:
    """A planar support (a rectangle) the object may rest on during an IK switch.

    ``pose``: its centre, +z the plane normal (pointing out of the support);
    ``half_extents``: (x, y) half sizes along the pose's x and y axes;
    ``friction``: Coulomb coefficient between object and surface.
    """

    name: str
    pose: Any
    half_extents: Any
    friction: float

    def __post_init__(self):
        try:
            object.__setattr__(self, "name", _parse_name(self.name, "name"))
            object.__setattr__(self, "pose", _parse_pose(self.pose, "pose"))
            h = _parse_vector(self.half_extents, "half_extents", 2)
            if np.any(h <= 0):
                raise FieldError("half_extents", f"must be two positive half sizes, got {h.tolist()}")
            object.__setattr__(self, "half_extents", h)
            object.__setattr__(self, "friction", _parse_number(self.friction, "friction", 0.0))
        except FieldError as e:
            raise FieldError(e.field, e.problem, "SupportSurface") from None

    @property
    def normal(self) -> np.ndarray:
        return self.pose[:3, 2].copy()

    def contains(self, point, tolerance: float = 1e-6) -> bool:
        """Whether a world point lies on the rectangle (within ``tolerance`` of the plane)."""
        local = self.pose[:3, :3].T @ (np.asarray(point, dtype=float) - self.pose[:3, 3])
        return bool(abs(local[2]) <= tolerance and np.all(np.abs(local[:2]) <= self.half_extents + tolerance))

    def to_dict(self, relative_to=None) -> dict:
        return {"name": self.name, "pose": _pose_dict(self.pose), "half_extents": self.half_extents.tolist(),
                "friction": self.friction}

    @classmethod
    def from_dict(cls, d, base_dir=None) -> "SupportSurface":
        _check_keys(d, "", ("name", "pose", "half_extents", "friction"))
        return cls(d["name"], d["pose"], d["half_extents"], d["friction"])

    def __eq__(self, other):
        return (isinstance(other, SupportSurface) and self.name == other.name and self.friction == other.friction
                and np.array_equal(self.pose, other.pose) and np.array_equal(self.half_extents, other.half_extents))

    __hash__ = None


@dataclass(frozen=True, eq=False)
class SamplingBox:
    """The box object translations are sampled from: ``lower`` < ``upper`` (x, y, z)."""

    lower: Any
    upper: Any

    def __post_init__(self):
        try:
            lo = _parse_vector(self.lower, "lower", 3)
            hi = _parse_vector(self.upper, "upper", 3)
        except FieldError as e:
            raise FieldError(e.field, e.problem, "SamplingBox") from None
        bad = [i for i in range(3) if not lo[i] < hi[i]]
        if bad:
            i = bad[0]
            raise FieldError("lower", f"is empty or inverted along {'xyz'[i]}: lower {lo[i]:g} >= upper {hi[i]:g}",
                             "SamplingBox")
        object.__setattr__(self, "lower", lo)
        object.__setattr__(self, "upper", hi)

    def __iter__(self):
        return iter((self.lower, self.upper))

    def contains(self, p) -> bool:
        p = np.asarray(p, dtype=float)
        return bool(np.all(p >= self.lower) and np.all(p <= self.upper))

    def to_dict(self, relative_to=None) -> dict:
        return {"lower": self.lower.tolist(), "upper": self.upper.tolist()}

    @classmethod
    def from_dict(cls, d, base_dir=None) -> "SamplingBox":
        """From ``{lower: xyz, upper: xyz}`` or a pair ``(lower, upper)``."""
        if (isinstance(d, Sequence) and not isinstance(d, str) or isinstance(d, np.ndarray)) and len(d) == 2:
            return cls(d[0], d[1])
        _check_keys(d, "", ("lower", "upper"))
        return cls(d["lower"], d["upper"])

    def __eq__(self, other):
        return (isinstance(other, SamplingBox) and np.array_equal(self.lower, other.lower)
                and np.array_equal(self.upper, other.upper))

    __hash__ = None


# ---------------------------------------------------------------------------
# IK combinations.
# ---------------------------------------------------------------------------

def _ranked_combinations(arms, object_pose, grasps):
    """Every combination of IK solutions holding the object at ``object_pose``,
    as ``(qs, score)`` with the summed ``ik_score``, highest first."""
    T = np.asarray(object_pose, dtype=float)
    sols = [arm.ik(T @ np.asarray(G, dtype=float)) for arm, G in zip(arms, grasps)]
    scored = [[(q, arm.ik_score(q)) for q in s] for arm, s in zip(arms, sols)]
    combos = [([np.array(q) for q, _ in combo], float(sum(sc for _, sc in combo)))
              for combo in itertools.product(*scored)]
    combos.sort(key=lambda c: -c[1])
    return combos


def ik_combinations(arms, world, object_pose, grasps, collision_free: bool = True,
                    object_environment: bool = True):
    """Every combination of IK solutions (one per arm) holding the object at
    ``object_pose`` with the ``grasps`` (object -> TCP), best first.

    Returns a list of ``(qs, score)`` with ``score`` the sum of ``ik_score``
    (distance from the joint limits), highest first; with ``collision_free``
    only the combinations that are collision free with the object held by
    every arm (``holding`` all) are kept.
    """
    T = np.asarray(object_pose, dtype=float)
    combos = _ranked_combinations(arms, T, grasps)
    if collision_free:
        holding = [True] * len(arms)
        combos = [c for c in combos
                  if not world.in_collision(c[0], object_pose=T, holding=holding,
                                            object_environment=object_environment)]
    return combos


def best_ik_combination(arms, world, object_pose, grasps):
    """The collision-free IK combination with the largest summed ``ik_score``
    (see :func:`ik_combinations`) as ``(qs, score)``, or None."""
    T = np.asarray(object_pose, dtype=float)
    holding = [True] * len(arms)
    for qs, score in _ranked_combinations(arms, T, grasps):
        if not world.in_collision(qs, object_pose=T, holding=holding):
            return qs, score
    return None


# ---------------------------------------------------------------------------
# The task.
# ---------------------------------------------------------------------------

class _Missing:
    def __repr__(self):
        return "<missing>"


MISSING = _Missing()

_REQUIRED, _OPTIONAL, _MODEL_PARTS = REQUIRED, OPTIONAL, MODEL_PARTS
# Fields whose change needs the start (grasps, limits, collisions) checked again.
_START_FIELDS = ("arms", "object", "environment", "grasps", "start_q", "start_pose", "packages")


@dataclass(frozen=True, eq=False)
class Task:
    """A closed-chain manipulation task: arms, object, environment, one grasp
    per arm, the start composite configuration and the goal object pose.

    Build one with keywords (every pose a 4x4 array, ``{"R": rows, "p": xyz}``
    or ``{"rpy": ..., "p": xyz}``; every part a spec object or its dict)::

        from ikswitch.tasks import Task, ArmSpec, SupportSurface
        from ikswitch.geometry import translation, rot_z
        task = Task(
            name="my_task",
            arms=[ArmSpec("left", "denso_vs060", base_pose=translation(0, -0.536, 0)),
                  ArmSpec("right", "denso_vs060", base_pose=translation(0, 0.536, 0))],
            object="lshape",                        # or {"urdf": ..., "mass": 0.6, "com": [...]}
            environment=["workcell"],               # or [{"urdf": ..., "pose": T}]
            supports=[SupportSurface("board", translation(0.1, 0, 0), [0.85, 1.0], 0.4)],
            grasps=[G_left, G_right],               # object -> TCP, one per arm
            start_q=[q_left, q_right], start_pose=T_start, goal_pose=T_goal,
            sampling_box=([-0.5, -0.5, 0.0], [0.7, 0.5, 1.2]),
            max_regrasps=1, params={"range": 0.3})

    :func:`ikswitch.tasks.workcell_task` fills in the two-arm workcell and
    picks ``start_q``. URDFs are file paths or bundled model names.

    Construction checks everything and raises a ValueError naming the field:
    types and shapes, rigid poses, one joint vector and one grasp per arm,
    joint limits, the grasps matched at the start (1e-4 m, 1e-3 rad), a
    collision-free start (object held by every arm), a sampling box that is not
    empty, and a goal every arm can reach with at least one collision-free IK
    combination. Arrays are read-only copies; sequences are tuples.
    """

    name: str = MISSING
    arms: Any = MISSING
    object: Any = MISSING
    grasps: Any = MISSING
    #: One joint vector per arm holding the object at ``start_pose``, or None: then the
    #: collision-free IK combination there with the largest summed ``ik_score`` (as
    #: :func:`best_ik_combination` finds it; ``start_q_chosen`` is then True).
    start_q: Any = None
    start_pose: Any = MISSING
    goal_pose: Any = MISSING
    sampling_box: Any = MISSING
    max_regrasps: Any = MISSING
    environment: Any = ()
    supports: Any = ()
    params: Any = None
    description: str = ""
    #: The designated goal configuration (one joint vector per arm at the goal pose),
    #: ``"best"`` (the best-scoring collision-free IK combination there, chosen when the
    #: task is built; ``goal_q_chosen`` is then True), or None: any collision-free IK
    #: combination at the goal pose will do. The
    #: paper selects one goal configuration per task (section VI); the planners then
    #: end there, and validate() checks that they do.
    goal_q: Any = None
    #: ``{package name: folder}`` for the ``package://NAME/...`` URIs of every model
    #: (URDF references and their meshes), folders relative to the task file's
    #: folder; searched before IKSWITCH_PACKAGE_PATH, ROS_PACKAGE_PATH and each
    #: URDF's own folder and ancestors (:func:`ikswitch.resolve_resource`).
    packages: Any = None

    # -- construction -----------------------------------------------------

    def __post_init__(self):
        self._check(start=True, goal=True)

    def _label(self):
        return self.name if isinstance(self.name, str) and self.name else "<unnamed>"

    def _fail(self, field_name: str, problem: str):
        raise ValueError(f"task {self._label()!r}: field {field_name!r} {problem}") from None

    def _set(self, name, value):
        object.__setattr__(self, name, value)

    def _check(self, start: bool, goal: bool, cache=None):
        try:
            self._convert()
        except FieldError as e:
            self._fail(e.field, e.problem)
        arms, world = cache if cache is not None else (None, None)
        if arms is None:
            arms = self._build_arms()
            world = None
        self._set("_arms", arms)
        self._set("_world", world)
        if start:
            self._check_start()
        if goal:
            self._check_goal()

    def _convert(self):
        for f in _REQUIRED:
            if getattr(self, f) is MISSING:
                raise FieldError(f, "is missing")
        self._set("name", _parse_name(self.name, "name"))
        if not isinstance(self.description, str):
            raise FieldError("description", f"must be a string, got {self.description!r}")

        packages = self.packages if isinstance(self.packages, types.MappingProxyType) else _parse_packages(self.packages)
        self._set("packages", packages)
        arms = self._sequence(self.arms, "arms", ArmSpec, nonempty=True)
        names = [a.name for a in arms]
        dup = [n for n in names if names.count(n) > 1]
        if dup:
            raise FieldError("arms", f"has two arms named {dup[0]!r}; arm names must be unique")
        self._set("arms", arms)
        self._set("object", self._part(self.object, "object", ObjectSpec))
        self._set("environment", self._sequence(self.environment, "environment", EnvironmentSpec))
        self._set("supports", self._sequence(self.supports, "supports", SupportSurface))

        self._set("start_pose", _parse_pose(self.start_pose, "start_pose"))
        self._set("goal_pose", _parse_pose(self.goal_pose, "goal_pose"))
        grasps = self._per_arm(self.grasps, "grasps", "grasp")
        self._set("grasps", tuple(_parse_pose(g, f"grasps[{i}]") for i, g in enumerate(grasps)))
        if self.start_q is not None:
            qs = self._per_arm(self.start_q, "start_q", "joint vector")
            self._set("start_q", tuple(_parse_vector(q, f"start_q[{i}]") for i, q in enumerate(qs)))
        if isinstance(self.goal_q, str):
            if self.goal_q != "best":
                raise FieldError("goal_q", f"must be one joint vector per arm, 'best' or absent, got {self.goal_q!r}")
        elif self.goal_q is not None:
            qs = self._per_arm(self.goal_q, "goal_q", "joint vector")
            self._set("goal_q", tuple(_parse_vector(q, f"goal_q[{i}]") for i, q in enumerate(qs)))

        box = self.sampling_box
        if not isinstance(box, SamplingBox):
            try:
                box = SamplingBox.from_dict(box)
            except FieldError as e:
                raise FieldError(f"sampling_box.{e.field}", e.problem) from None
        self._set("sampling_box", box)
        self._set("max_regrasps", _parse_count(self.max_regrasps, "max_regrasps"))
        self._set("params", parse_params(self.params))

    def _part(self, value, name, cls):
        model = cls.__name__ in _MODEL_PARTS
        if isinstance(value, cls):
            if model and any(value.packages.get(k) != v for k, v in self.packages.items()):
                import dataclasses   # the task's packages, under the part's own
                try:
                    return dataclasses.replace(value, packages={**self.packages, **value.packages})
                except FieldError as e:
                    raise FieldError(f"{name}.{e.field}" if e.field else name, e.problem) from None
            return value
        try:
            if isinstance(value, Mapping) or (isinstance(value, (str, os.PathLike))
                                              and cls in (ObjectSpec, EnvironmentSpec)):
                return cls.from_dict(value, packages=self.packages) if model else cls.from_dict(value)
        except FieldError as e:
            raise FieldError(f"{name}.{e.field}" if e.field else name, e.problem) from None
        raise FieldError(name, f"must be a {cls.__name__} or a mapping, got {value!r}")

    def _sequence(self, value, name, cls, nonempty=False):
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
            raise FieldError(name, f"must be a list, got {value!r}")
        if nonempty and len(value) == 0:
            raise FieldError(name, "must list at least one entry")
        return tuple(self._part(v, f"{name}[{i}]", cls) for i, v in enumerate(value))

    def _per_arm(self, value, name, what):
        """One entry per arm: a list in arm order, or a mapping by arm name."""
        names = [a.name for a in self.arms]
        if isinstance(value, Mapping):
            missing = [n for n in names if n not in value]
            unknown = [k for k in value if k not in names]
            if unknown:
                raise FieldError(name, f"names an unknown arm {unknown[0]!r} (arms: {', '.join(names)})")
            if missing:
                raise FieldError(name, f"has no {what} for arm {missing[0]!r}")
            return [value[n] for n in names]
        if isinstance(value, (str, bytes)) or not isinstance(value, (Sequence, np.ndarray)):
            raise FieldError(name, f"must be a list with one {what} per arm, got {value!r}")
        if len(value) != len(names):
            raise FieldError(name, f"must have one {what} per arm ({len(names)}: {', '.join(names)}), "
                                   f"got {len(value)}")
        return list(value)

    def _build_arms(self):
        arms = []
        for i, spec in enumerate(self.arms):
            try:
                arms.append(spec.make_arm())
            except ValueError as e:
                self._fail(f"arms[{i}]", f"(arm {spec.name!r}): cannot build the arm: {e}")
        return arms

    def _get_world(self):
        if self.__dict__.get("_world") is None:
            try:
                world = self.make_world(self._arms)
            except ValueError as e:
                self._fail("environment", f"cannot build the collision world: {e}")
            self._set("_world", world)
        return self.__dict__["_world"]

    def _check_start(self):
        if self.start_q is None:
            qs = self._choose_configuration("start_pose", self.start_pose, "start")
            self._set("start_q", tuple(_readonly(q) for q in qs))
            self._set("_start_q_chosen", True)
        else:
            self._set("_start_q_chosen", False)
            self._check_configuration("start_q", self.start_q, self.start_pose, "start")

    @property
    def goal_q_chosen(self) -> bool:
        """True when the task file says ``goal_q: best``: the designated goal
        configuration is the best-scoring collision-free IK combination at ``goal_pose``."""
        return bool(self.__dict__.get("_goal_q_chosen", False))

    @property
    def start_q_chosen(self) -> bool:
        """True when ``start_q`` was not given and is the best-scoring collision-free
        IK combination at ``start_pose`` (a new start pose then chooses again)."""
        return bool(self.__dict__.get("_start_q_chosen", False))

    def group_world(self, pair):
        """A collision world of this task that checks only the pairs between two
        owners (``("left", "env")``, ``("object", "env")``, ``("left", "left")`` for
        an arm's self pairs, ...): the others are allowed. Built once per pair."""
        cache = self.__dict__.setdefault("_group_worlds", {})
        key = tuple(sorted(pair))
        if key not in cache:
            owners = self.arm_names + ["object", "env"]
            allowed = [(a, b) for i, a in enumerate(owners) for b in owners[i:]
                       if tuple(sorted((a, b))) != key and not (a == b and a in ("object", "env"))]
            cache[key] = _core.CollisionWorld(self._arms, object_urdf=self.object.make_body(),
                                              environment=[(e.make_body(), np.array(e.pose)) for e in self.environment],
                                              arm_names=self.arm_names, allowed_pairs=allowed)
        return cache[key]

    def object_clearance(self, object_pose):
        """``(distance, object body, environment body)`` of the object at ``object_pose``
        to the environment (negative: the penetration depth), or None without an
        environment."""
        if not self.environment:
            return None
        world = self.group_world(("object", "env"))
        qs = [np.clip(np.zeros(a.dof), a.lower, a.upper) for a in self._arms]
        d, a, b, _ = world.distance(qs, object_pose=np.asarray(object_pose), holding=[True] * len(self._arms))
        if a.startswith("env/"):
            a, b = b, a
        return float(d), a, b

    def _check_object_placement(self, pose_field, pose, where):
        """The object at ``pose`` must not touch the environment: that is the pose's fault."""
        c = self.object_clearance(pose)
        if c is not None and c[0] <= 0.0:
            d, a, b = c
            self._fail(pose_field, f"puts the object into the environment: {a} - {b}, penetration depth "
                                   f"{-d * 1000:.1f} mm at the {where} pose (move the {where} pose out by at least "
                                   f"that much)")

    def _choose_configuration(self, pose_field, pose, where):
        """The best-scoring collision-free IK combination at ``pose``; a failure names
        ``pose_field`` and says why (the object in the environment, an arm out of
        reach, every combination colliding)."""
        self._check_object_placement(pose_field, pose, where)
        for i, (spec, arm, G) in enumerate(zip(self.arms, self._arms, self.grasps)):
            if len(arm.ik(pose @ G)) == 0:
                tcp = (pose @ G)[:3, 3]
                r = float(np.linalg.norm(tcp - np.asarray(spec.base_pose)[:3, 3]))
                self._fail(pose_field, f"is out of reach: arm {spec.name!r} has no IK solution within its limits for "
                                       f"{pose_field} @ grasps[{i}] (TCP at {np.round(tcp, 3).tolist()}, {r:.3f} m from "
                                       f"its base; move the {where} pose, arms[{i}].base_pose or grasps[{i}])")
        best = best_ik_combination(self._arms, self._get_world(), pose, self.grasps)
        if best is None:
            combos = ik_combinations(self._arms, self._get_world(), pose, self.grasps, collision_free=False)
            hits = self._get_world().collisions(combos[0][0], object_pose=pose, holding=[True] * len(self.arms))
            pairs = ", ".join(f"{a} - {b} ({k})" for a, b, k in hits[:4])
            self._fail(pose_field, f"has no collision-free IK combination ({len(combos)} checked; the best-scored "
                                   f"one collides: {pairs}; move the {where} pose, the arms' base_pose or the grasps)")
        return best[0]

    def _check_configuration(self, field_name, qs, pose, where):
        """Joint vectors of the right size within the limits, matching the grasps at
        ``pose``, collision free with the object held by every arm."""
        for i, (spec, arm, q) in enumerate(zip(self.arms, self._arms, qs)):
            if len(q) != arm.dof:
                self._fail(f"{field_name}[{i}]", f"(arm {spec.name!r}) must have {arm.dof} joint values, got {len(q)}")
            for j, (v, lo, hi) in enumerate(zip(q, arm.lower, arm.upper)):
                if not lo <= v <= hi:
                    self._fail(f"{field_name}[{i}]", f"(arm {spec.name!r}): joint {arm.joint_names[j]!r} = {v:.6g} "
                                                     f"rad is outside its limits [{lo:.6g}, {hi:.6g}]")
        for i, (spec, arm, q, G) in enumerate(zip(self.arms, self._arms, qs, self.grasps)):
            dp, dr = pose_residual(arm.fk(q), pose @ G)
            if dp > GRASP_POSITION_TOLERANCE or dr > GRASP_ROTATION_TOLERANCE:
                self._fail(field_name, f"does not match the grasps[{i}] of arm {spec.name!r} at the {where} pose: "
                                       f"fk({field_name}[{i}]) is {_small(dp)} m and {_small(dr)} rad away from "
                                       f"{where}_pose @ grasps[{i}] (tolerance {GRASP_POSITION_TOLERANCE:g} m, "
                                       f"{GRASP_ROTATION_TOLERANCE:g} rad)")
        hits = self._get_world().collisions(list(qs), object_pose=pose, holding=[True] * len(self.arms))
        if any(k == "object-environment" for _, _, k in hits):
            self._check_object_placement(f"{where}_pose", pose, where)
        if hits:
            pairs = ", ".join(f"{a} - {b} ({k})" for a, b, k in hits)
            self._fail(field_name, f"puts the {where} in collision (object held by every arm): {pairs}")

    def _check_goal(self):
        best = self._choose_configuration("goal_pose", self.goal_pose, "goal")
        self._set("_goal_q_chosen", isinstance(self.goal_q, str))
        if self._goal_q_chosen:
            self._set("goal_q", tuple(_readonly(q) for q in best))
            return
        if self.goal_q is not None:
            self._check_configuration("goal_q", self.goal_q, self.goal_pose, "goal")

    # -- use ----------------------------------------------------------------

    @property
    def arm_names(self) -> list:
        return [a.name for a in self.arms]

    @property
    def num_arms(self) -> int:
        return len(self.arms)

    def make_arms(self) -> list:
        """New :class:`ikswitch.Arm` objects, at their base poses."""
        return [spec.make_arm() for spec in self.arms]

    def make_world(self, arms=None):
        """A new :class:`ikswitch.CollisionWorld` of the arms (``make_arms()`` when not
        given), the object and the environment, with the clearance the planner checks
        its states with (the task's clearance and margin, ``params`` or the declared
        defaults: :func:`ikswitch.planner.planning_clearance`)."""
        from ..planner import planning_clearance, self_clearance_of

        arms = self.make_arms() if arms is None else arms
        return _core.CollisionWorld(arms, object_urdf=self.object.make_body(),
                                    environment=[(e.make_body(), np.array(e.pose)) for e in self.environment],
                                    arm_names=self.arm_names, clearance=planning_clearance(self),
                                    self_clearance=self_clearance_of(self))

    def check(self, budget: float = 20.0, out_dir=None, seed: int = 0, render: bool = True):
        """Is the task sound? A :class:`ikswitch.tasks.check.CheckReport`: per arm the IK
        solutions of the grasps at start and goal, IK combinations (collision free),
        nearest pairs with distances, object mass and COM, support placements, whether
        the goal is trivially connected or needs IK switches (screened within
        ``budget`` s), pictures of the start and goal scenes in ``out_dir``. Every
        problem names the field to change."""
        from .check import check_task

        return check_task(self, budget=budget, out_dir=out_dir, seed=seed, render=render)

    def tcp_poses(self, object_pose=None) -> list:
        """World TCP pose of every arm when the object is at ``object_pose`` (default: the start)."""
        T = self.start_pose if object_pose is None else np.asarray(object_pose, dtype=float)
        return [T @ G for G in self.grasps]

    def ik_combinations(self, object_pose=None, collision_free: bool = True) -> list:
        """IK combinations ``(qs, score)`` at ``object_pose`` (default: the goal), best
        first; see :func:`ik_combinations`."""
        T = self.goal_pose if object_pose is None else object_pose
        return ik_combinations(self._arms, self._get_world(), T, self.grasps, collision_free)

    def replace(self, **changes) -> "Task":
        """A copy with some fields changed. A new goal is checked again but keeps
        grasps and start (a new ``goal_pose`` without a ``goal_q`` clears the
        designated goal configuration); changing the start, the grasps or the
        models checks everything again."""
        unknown = sorted(set(changes) - set(_REQUIRED) - set(_OPTIONAL))
        if unknown:
            raise ValueError(f"task {self.name!r}: replace() got an unknown field {unknown[0]!r}")
        if self.goal_q_chosen and "goal_q" not in changes and (
                "goal_pose" in changes or any(k in changes for k in _START_FIELDS)):
            changes = {**changes, "goal_q": "best"}  # chosen again at the new goal pose
        if "goal_pose" in changes and "goal_q" not in changes:
            changes = {**changes, "goal_q": None}   # a new goal pose: any configuration there
        if self.start_q_chosen and "start_q" not in changes and any(k in changes for k in _START_FIELDS):
            changes = {**changes, "start_q": None}  # a chosen start_q is chosen again
        new = object.__new__(Task)
        for f in fields(self):
            object.__setattr__(new, f.name, changes.get(f.name, getattr(self, f.name)))
        for flag in ("_start_q_chosen", "_goal_q_chosen"):   # kept unless the start / goal is chosen again
            object.__setattr__(new, flag, self.__dict__.get(flag, False))
        start = any(k in changes for k in _START_FIELDS)
        goal = start or "goal_pose" in changes or "goal_q" in changes
        models_changed = any(k in changes for k in ("arms", "object", "environment", "packages"))
        cache = None if models_changed else (self._arms, self.__dict__.get("_world"))
        new._check(start=start, goal=goal, cache=cache)
        return new

    # -- files --------------------------------------------------------------

    def to_dict(self, relative_to=None) -> dict:
        """Plain lists, floats and strings (YAML/JSON); see
        :func:`ikswitch.tasks.task_file.task_to_dict`."""
        return task_to_dict(self, relative_to)

    @classmethod
    def from_dict(cls, d: Mapping, base_dir=None, name: str | None = None) -> "Task":
        """A task from a dict as written by :meth:`to_dict` (or read from YAML).
        Relative URDF paths are relative to ``base_dir``; ``name`` labels error
        messages when the dict has no name."""
        return task_from_dict(cls, d, base_dir, name)

    def save(self, path) -> None:
        """Write the task as YAML (URDFs relative to the file's folder when inside it)."""
        save_task(self, path)

    # -- comparison ---------------------------------------------------------

    def __eq__(self, other):
        if not isinstance(other, Task):
            return NotImplemented
        return (self.name == other.name and self.description == other.description and self.arms == other.arms
                and self.object == other.object and self.environment == other.environment
                and self.supports == other.supports and self.sampling_box == other.sampling_box
                and self.max_regrasps == other.max_regrasps and dict(self.params) == dict(other.params)
                and dict(self.packages) == dict(other.packages)
                and all(np.array_equal(a, b) for a, b in zip(self.grasps, other.grasps))
                and all(np.array_equal(a, b) for a, b in zip(self.start_q, other.start_q))
                and np.array_equal(self.start_pose, other.start_pose)
                and np.array_equal(self.goal_pose, other.goal_pose)
                and (self.goal_q is None) == (other.goal_q is None)
                and (self.goal_q is None or all(np.array_equal(a, b) for a, b in zip(self.goal_q, other.goal_q))))

    __hash__ = None

    def __copy__(self):
        return self            # immutable

    def __deepcopy__(self, memo):
        return self

    def __reduce__(self):      # pickle through the plain dict (the models are rebuilt and checked)
        return (_task_from_dict, (self.to_dict(),))

    def __repr__(self):
        p0, p1 = self.start_pose[:3, 3], self.goal_pose[:3, 3]
        return (f"Task({self.name!r}, arms={self.arm_names}, object={Path(self.object.urdf).name!r}, "
                f"start p={np.round(p0, 4).tolist()}, goal p={np.round(p1, 4).tolist()}, "
                f"max_regrasps={self.max_regrasps})")


def _task_from_dict(d):
    return Task.from_dict(d)
