"""The complete plan of a task: timed segments of every arm's trajectory (format v2).

A :class:`Plan` is what the planner returns as ``result.plan``: closed-chain
transfers and, for each IK switch, the release, transit and grasp of each
switching arm (one arm at a time)::

    transfer, release(a), transit(a), grasp(a), [release(b), transit(b), grasp(b), ...] transfer, ...

One IK switch is the group of segments between two transfers; the IK switch
limit counts IK switches (:attr:`Plan.num_switches`), not segments.

Every segment is a sequence of m >= 2 *knots*: a time, every arm's joint
positions, velocities and accelerations, and the object pose. Between two
knots every joint follows the quintic polynomial that matches position,
velocity and acceleration at both (what ROS's joint_trajectory_controller
does); :meth:`Plan.sample` evaluates it. Every segment starts and ends at rest
(velocities and accelerations 0) and starts where the previous one ends, so
the whole plan is C2. The planner's knots are dense (:data:`ikswitch.timing.KNOT_PERIOD`
apart); its segments are timed by :mod:`ikswitch.timing`.

Segment kinds (:data:`KINDS`)
-----------------------------
``"transfer"``
    closed chain: every arm holds the object, which moves with the arms; ``arm`` is None.
``"release"``
    arm ``arm`` opens its gripper; the object rests on a support and every arm is
    still. ``gripper`` = {"action": "open", "force", "duration", "settle"}: the
    gripper opens over ``duration`` s, then ``settle`` s of rest; the segment lasts
    duration + settle. ``contacts`` lists the support contacts and ``equilibrium``
    the static-equilibrium forces with ``arm`` released.
``"transit"``
    arm ``arm`` moves alone (retreat along -TCP z, free motion, approach); the
    object and the other arms stay still.
``"grasp"``
    arm ``arm`` closes its gripper at the same grasp with ``gripper["force"]`` N
    (``"action": "close"``) over ``duration``, then ``settle`` s; every arm still.
    (Format v1 called it "regrasp"; "regrasp" now names the whole IK switch.)

JSON file format (``Plan.save`` / ``Plan.load``), version 2
-----------------------------------------------------------
One JSON object; units are metres, radians, seconds, kilograms and newtons;
poses are 4x4 homogeneous matrices written as 4 rows of 4 numbers (world)::

    {
      "format": "ikswitch-plan", "version": 2,
      "task": "lshape",
      "stats": {..., "duration": 31.2},        # free form; the plan's duration (s)
      "arms": [{"name": "left", "joint_names": ["joint1", ...]}, ...],   # task.arms order
      "segments": [
        {
          "kind": "transfer",                  # transfer | release | transit | grasp
          "arm": null,                         # arm index; null for a transfer
          "times": [0.0, 0.01, ...],           # (m,) s from the segment's start; first 0, increasing, m >= 2
          "joints": [[[...n_0...], ...], ...], # one (m, n_i) list per arm, EVERY arm
          "velocities": [...],                 # the same shape, rad/s (m/s for prismatic joints)
          "accelerations": [...],              # the same shape, rad/s^2
          "object_poses": [[[..4..] x 4], ...],    # (m, 4, 4) world
          "gripper": {"action": "open", "force": 100.0, "duration": 0.5, "settle": 0.2},
                                               # release ("open") and grasp ("close") only
          "contacts": [{"point": [x, y, z], "normal": [nx, ny, nz], "friction": 0.4}, ...],
                                               # release only: support contacts, normal into the object
          "equilibrium": {"feasible": true, "support_forces": [[fx, fy, fz], ...],
                          "finger_forces": [...], "grip_forces": [...], "reason": "..."}
                                               # release only, with arm `arm` released
        }, ...
      ]
    }

Loading checks the format and the structure (keys, types, array shapes and
counts, times, the gripper entries) and raises ValueError saying what is
wrong; whether the plan is *valid* for its task (grasps, limits, collisions,
statics, continuity, ...) is :func:`ikswitch.validate`'s job, so that any plan,
valid or not, can be held. A version-1 file (piecewise-linear joints, untimed
gripper actions) is refused with a message saying how to re-time it for its
task (:func:`ikswitch.timing.time_plan`).
"""

from __future__ import annotations

import json
import math
import numbers
import typing
from collections.abc import Mapping  # isinstance() on it: typing.Mapping adds a slow wrapper
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, NamedTuple

import numpy as np

from . import _quintic
from ._arrays import as_array as _array

__all__ = ["FORMAT", "KINDS", "VERSION", "CompositeConfig", "Plan", "PlanSample", "Segment"]

FORMAT = "ikswitch-plan"
VERSION = 2
KINDS = ("transfer", "release", "transit", "grasp")
#: The gripper action of each gripper segment.
GRIPPER_ACTIONS = {"release": "open", "grasp": "close"}
_GRIPPER_KEYS = ("action", "force", "duration", "settle")
_TIME_TOLERANCE = 1e-9     # s: a gripper segment lasts duration + settle to this

_SEGMENT_KEYS = ("kind", "arm", "times", "joints", "velocities", "accelerations", "object_poses")
_SEGMENT_OPTIONAL = ("gripper", "contacts", "equilibrium")
_PLAN_KEYS = ("format", "version", "task", "arms", "segments")
_PLAN_OPTIONAL = ("stats",)

_V1_MESSAGE = ("plan format version 1 (piecewise-linear joint paths, untimed gripper actions) is no longer "
               "read as a plan; its geometry can be timed again for its task with "
               "ikswitch.timing.time_plan(task, json.load(open(path))), or plan the task again")


class CompositeConfig(NamedTuple):
    """Every arm's joint vector (a list, task.arms order) and the object pose (4x4)."""

    joints: list
    object_pose: np.ndarray


class PlanSample(NamedTuple):
    """The trajectory at one time (or at k times): per arm ``joints``,
    ``velocities``, ``accelerations`` ((n_i,) or (k, n_i)), the ``object_pose``
    ((4, 4) or (k, 4, 4)) and the ``segment`` index (int or (k,))."""

    joints: list
    velocities: list
    accelerations: list
    object_pose: np.ndarray
    segment: Any


# A NamedTuple's generated __new__ belongs to another module's namespace, where the
# string annotations (from __future__) name nothing: give it the resolved ones, so
# that typing.get_type_hints and the API reference read them.
for _cls in (CompositeConfig, PlanSample):
    _cls.__new__.__annotations__ = {**typing.get_type_hints(_cls), "return": _cls}
del _cls


def _keys(d: Any, what: str, required, optional=()):
    if not isinstance(d, Mapping):
        raise ValueError(f"{what} must be a mapping (JSON object), got {type(d).__name__}")
    missing = [k for k in required if k not in d]
    if missing:
        raise ValueError(f"{what}: key {missing[0]!r} is missing")
    unknown = sorted(str(k) for k in set(d) - set(required) - set(optional))
    if unknown:
        raise ValueError(f"{what}: unknown key {unknown[0]!r} (known: {', '.join(list(required) + list(optional))})")


def _number(x, what, minimum=None) -> float:
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(float(x)):
        raise ValueError(f"{what} must be a finite number, got {x!r}")
    x = float(x)
    if minimum is not None and x < minimum:
        raise ValueError(f"{what} must be >= {minimum:g}, got {x:g}")
    return x


def _contact(c, what) -> dict:
    """A support contact from {"point", "normal", "friction"} (or a (point, normal, friction) triple)."""
    if isinstance(c, Mapping):
        _keys(c, what, ("point", "normal", "friction"))
        p, n, mu = c["point"], c["normal"], c["friction"]
    elif isinstance(c, (list, tuple)) and len(c) == 3:
        p, n, mu = c
    else:
        raise ValueError(f"{what} must be a mapping {{point, normal, friction}}, got {c!r}")
    return {"point": _array(p, f"{what}.point", shape=(3,)), "normal": _array(n, f"{what}.normal", shape=(3,)),
            "friction": _number(mu, f"{what}.friction")}


def _equilibrium(e, what) -> dict:
    """The recorded static-equilibrium result ({} when none)."""
    if e is None:
        return {}
    if not isinstance(e, Mapping):
        raise ValueError(f"{what} must be a mapping (feasible, support_forces, finger_forces, grip_forces), "
                         f"got {type(e).__name__}")
    out = dict(e)
    if not out:
        return out
    if "feasible" not in out:
        raise ValueError(f"{what}: key 'feasible' is missing")
    if not isinstance(out["feasible"], (bool, np.bool_)):
        raise ValueError(f"{what}.feasible must be true or false, got {out['feasible']!r}")
    out["feasible"] = bool(out["feasible"])
    for key in ("support_forces", "finger_forces"):
        v = out.get(key)
        out[key] = np.zeros((0, 3)) if v is None or len(v) == 0 else _array(v, f"{what}.{key}", shape=(None, 3))
    v = out.get("grip_forces")
    out["grip_forces"] = np.zeros(0) if v is None or len(v) == 0 else _array(v, f"{what}.grip_forces", ndim=1)
    return out


def _gripper(g, kind, what) -> dict | None:
    if kind not in GRIPPER_ACTIONS:
        if g is not None and g != {}:
            raise ValueError(f"{what}: a {kind} has no gripper action (gripper must be null or absent)")
        return None
    if g is None:
        raise ValueError(f"{what}: a {kind} needs its gripper action "
                         f"{{\"action\": {GRIPPER_ACTIONS[kind]!r}, \"force\", \"duration\", \"settle\"}}")
    _keys(g, f"{what}.gripper", _GRIPPER_KEYS)
    if g["action"] != GRIPPER_ACTIONS[kind]:
        raise ValueError(f"{what}.gripper.action must be {GRIPPER_ACTIONS[kind]!r} for a {kind}, got {g['action']!r}")
    return {"action": g["action"], "force": _number(g["force"], f"{what}.gripper.force (N)", 0.0),
            "duration": _number(g["duration"], f"{what}.gripper.duration (s)", 0.0),
            "settle": _number(g["settle"], f"{what}.gripper.settle (s)", 0.0)}


def _plain(v):
    """JSON-ready copy of a value (numpy arrays and scalars to lists and floats)."""
    if isinstance(v, np.ndarray):
        return v.tolist()
    if isinstance(v, np.generic):
        return v.item()
    if isinstance(v, Mapping):
        return {str(k): _plain(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_plain(x) for x in v]
    return v


def _per_arm(x, what, m, ref=None) -> list:
    """One (m, n_i) float array per arm; ``ref`` (a list of arrays) fixes the shapes."""
    if isinstance(x, np.ndarray) and x.ndim == 3:
        x = list(x)
    if isinstance(x, (str, bytes, Mapping)) or not hasattr(x, "__len__") or not len(x):
        raise ValueError(f"{what} must be a list of one (m, n) array per arm")
    out = [_array(q, f"{what}[{i}]", ndim=2) for i, q in enumerate(x)]
    for i, q in enumerate(out):
        if len(q) != m:
            raise ValueError(f"{what}[{i}] has {len(q)} rows, but there are {m} times")
        if not np.isfinite(q).all():
            raise ValueError(f"{what}[{i}] holds NaN or infinite values")
    if ref is not None:
        if len(out) != len(ref):
            raise ValueError(f"{what} has {len(out)} arm(s), joints has {len(ref)}")
        for i, (q, r) in enumerate(zip(out, ref)):
            if q.shape != r.shape:
                raise ValueError(f"{what}[{i}] has shape {q.shape}, joints[{i}] has {r.shape}")
    return out


@dataclass
class Segment:
    """One segment of a :class:`Plan`; see the module docstring.

    ``kind`` (one of :data:`KINDS`), ``arm`` (index; None for a transfer),
    ``times`` (m,) s from the segment's start, ``joints``, ``velocities``,
    ``accelerations`` (one (m, n_i) array per arm, all arms), ``object_poses``
    (m, 4, 4); ``gripper`` for a release or a grasp; for a release ``contacts``
    (dicts with ``point``, ``normal``, ``friction``) and ``equilibrium`` (dict:
    ``feasible``, ``support_forces``, ``finger_forces``, ``grip_forces``).
    Construction checks the structure only.
    """

    kind: str
    arm: Any
    times: np.ndarray
    joints: list
    velocities: list
    accelerations: list
    object_poses: np.ndarray
    gripper: dict | None = None
    contacts: list = field(default_factory=list)
    equilibrium: dict = field(default_factory=dict)

    def __post_init__(self):
        if self.kind == "regrasp":
            raise ValueError("Segment.kind 'regrasp' is plan format v1's name of a 'grasp' (the gripper closing); "
                             "'regrasp' now names the whole IK switch")
        if not isinstance(self.kind, str) or self.kind not in KINDS:
            raise ValueError(f"Segment.kind must be one of {', '.join(KINDS)}, got {self.kind!r}")
        what = f"Segment ({self.kind})"
        if self.kind == "transfer":
            if isinstance(self.arm, numbers.Integral) and not isinstance(self.arm, bool) and self.arm == -1:
                self.arm = None      # the C++ PlanSegment's "no arm"
            if self.arm is not None:
                raise ValueError(f"{what}: a transfer moves every arm; 'arm' must be null, got {self.arm!r}")
        else:
            if isinstance(self.arm, bool) or not isinstance(self.arm, numbers.Integral) or self.arm < 0:
                raise ValueError(f"{what}: 'arm' must be the index of the {self.kind} arm (an integer >= 0), "
                                 f"got {self.arm!r}")
            self.arm = int(self.arm)
        t = _array(self.times, f"{what}.times", ndim=1)
        if len(t) < 2:
            raise ValueError(f"{what}.times: a segment has at least 2 knots, got {len(t)}")
        if not np.isfinite(t).all():
            raise ValueError(f"{what}.times hold NaN or infinite values")
        if t[0] != 0.0:
            raise ValueError(f"{what}.times must start at 0, got {t[0]!r}")
        bad = np.flatnonzero(np.diff(t) <= 0)
        if len(bad):
            j = int(bad[0])
            raise ValueError(f"{what}.times must increase strictly: times[{j}] = {t[j]!r}, times[{j + 1}] = {t[j + 1]!r}")
        self.times = t
        m = len(t)
        self.joints = _per_arm(self.joints, f"{what}.joints", m)
        self.velocities = _per_arm(self.velocities, f"{what}.velocities", m, self.joints)
        self.accelerations = _per_arm(self.accelerations, f"{what}.accelerations", m, self.joints)
        P = _array(self.object_poses, f"{what}.object_poses", shape=(None, 4, 4))
        if len(P) != m:
            raise ValueError(f"{what}.object_poses has {len(P)} poses, but there are {m} times")
        if not np.isfinite(P).all():
            raise ValueError(f"{what}.object_poses hold NaN or infinite values")
        self.object_poses = P
        if self.arm is not None and self.arm >= len(self.joints):
            raise ValueError(f"{what}: 'arm' = {self.arm}, but there are joints of {len(self.joints)} arms")
        self.gripper = _gripper(self.gripper, self.kind, what)
        if self.gripper is not None:
            total = self.gripper["duration"] + self.gripper["settle"]
            if abs(total - t[-1]) > _TIME_TOLERANCE * max(1.0, total):
                raise ValueError(f"{what}: the segment lasts {t[-1]:.9g} s, but its gripper action takes "
                                 f"duration + settle = {total:.9g} s")
        contacts = [] if self.contacts is None else self.contacts
        if isinstance(contacts, (str, bytes, Mapping)):
            raise ValueError(f"{what}.contacts must be a list of contacts, got {type(contacts).__name__}")
        self.contacts = [_contact(c, f"{what}.contacts[{i}]") for i, c in enumerate(contacts)]
        self.equilibrium = _equilibrium(self.equilibrium, f"{what}.equilibrium")
        if self.kind != "release" and (self.contacts or self.equilibrium):
            raise ValueError(f"{what}: only a release records support contacts and an equilibrium")

    def __len__(self):
        return len(self.times)

    @property
    def duration(self) -> float:
        """Seconds from the first knot to the last."""
        return float(self.times[-1])

    def configuration(self, j: int) -> CompositeConfig:
        """The composite configuration at knot j."""
        return CompositeConfig([q[j] for q in self.joints], self.object_poses[j])

    def sample(self, t) -> PlanSample:
        """The trajectory ``t`` s after the segment's start (a number or an array;
        clamped to [0, duration]): the quintic of every joint through the knots, the
        object pose on the cubic through the four knots around t
        (:func:`ikswitch._quintic.pose_curve`)."""
        scalar = np.ndim(t) == 0
        tq = np.atleast_1d(np.asarray(t, dtype=float))
        qs, vs, As = [], [], []
        j = None
        for Q, V, A in zip(self.joints, self.velocities, self.accelerations):
            q, v, a, j = _quintic.evaluate(self.times, Q, V, A, tq)
            qs.append(q[0] if scalar else q)
            vs.append(v[0] if scalar else v)
            As.append(a[0] if scalar else a)
        P = _quintic.pose_curve(self.times, self.object_poses, tq)
        if scalar:
            return PlanSample(qs, vs, As, P[0], 0)
        return PlanSample(qs, vs, As, P, np.zeros(len(tq), dtype=int))

    def to_dict(self) -> dict:
        d = {"kind": self.kind, "arm": self.arm, "times": self.times.tolist(),
             "joints": [q.tolist() for q in self.joints], "velocities": [q.tolist() for q in self.velocities],
             "accelerations": [q.tolist() for q in self.accelerations], "object_poses": self.object_poses.tolist()}
        if self.gripper is not None:
            d["gripper"] = dict(self.gripper)
        if self.kind == "release":
            d["contacts"] = [{"point": c["point"].tolist(), "normal": c["normal"].tolist(),
                              "friction": float(c["friction"])} for c in self.contacts]
            d["equilibrium"] = _plain(self.equilibrium)
        return d

    @classmethod
    def from_dict(cls, d: Mapping) -> "Segment":
        if isinstance(d, Mapping) and d.get("kind") == "regrasp":
            raise ValueError("kind 'regrasp' is plan format v1's name of a 'grasp'; " + _V1_MESSAGE)
        _keys(d, "segment", _SEGMENT_KEYS, _SEGMENT_OPTIONAL)
        return cls(d["kind"], d["arm"], d["times"], d["joints"], d["velocities"], d["accelerations"],
                   d["object_poses"], d.get("gripper"), d.get("contacts") or [], d.get("equilibrium") or {})


def _check_arms(arms, dofs) -> list:
    if arms is None:
        return [{"name": f"arm{i}", "joint_names": [f"joint{j + 1}" for j in range(n)]} for i, n in enumerate(dofs)]
    if isinstance(arms, (str, bytes, Mapping)) or not hasattr(arms, "__len__"):
        raise ValueError("Plan.arms must be a list of {name, joint_names}, one per arm")
    if len(arms) != len(dofs):
        raise ValueError(f"Plan.arms lists {len(arms)} arm(s), the segments move {len(dofs)}")
    out = []
    for i, (a, n) in enumerate(zip(arms, dofs)):
        _keys(a, f"arms[{i}]", ("name", "joint_names"))
        if not isinstance(a["name"], str) or not a["name"]:
            raise ValueError(f"arms[{i}].name must be a non-empty string, got {a['name']!r}")
        names = a["joint_names"]
        if isinstance(names, (str, bytes)) or not hasattr(names, "__len__") or not all(
                isinstance(x, str) and x for x in names):
            raise ValueError(f"arms[{i}].joint_names must be a list of joint names, got {names!r}")
        if len(names) != n:
            raise ValueError(f"arms[{i}] ({a['name']!r}) names {len(names)} joints, its trajectory has {n}")
        out.append({"name": a["name"], "joint_names": list(names)})
    return out


@dataclass
class Plan:
    """A complete plan: ``segments`` (:class:`Segment`, in order), the ``task``
    name it is for, planner ``stats`` and ``arms`` ({"name", "joint_names"} per
    arm, task.arms order; placeholders "arm0", "joint1", ... when not given). See
    the module docstring for the JSON format; construction checks the structure
    only (every segment has the same arms and joint counts)."""

    segments: list
    task: str = ""
    stats: dict = field(default_factory=dict)
    arms: list | None = None

    def __post_init__(self):
        if isinstance(self.segments, (str, bytes, Mapping)) or not hasattr(self.segments, "__iter__"):
            raise ValueError(f"Plan.segments must be a list of segments, got {type(self.segments).__name__}")
        segs = []
        for k, s in enumerate(self.segments):
            try:
                segs.append(s if isinstance(s, Segment) else Segment.from_dict(s))
            except ValueError as e:
                raise ValueError(f"segment {k}: {e}") from None
        self.segments = segs
        if not segs:
            raise ValueError("Plan: a plan needs at least one segment")
        dofs = [q.shape[1] for q in segs[0].joints]
        for k, s in enumerate(segs[1:], 1):
            other = [q.shape[1] for q in s.joints]
            if other != dofs:
                raise ValueError(f"segment {k}: joints of {len(other)} arm(s) with {other} joints, but segment 0 "
                                 f"has {len(dofs)} arm(s) with {dofs} joints")
        self.arms = _check_arms(self.arms, dofs)
        if self.task is None:
            self.task = ""
        if not isinstance(self.task, str):
            raise ValueError(f"Plan.task must be the task's name (a string), got {self.task!r}")
        if self.stats is None:
            self.stats = {}
        if not isinstance(self.stats, Mapping):
            raise ValueError(f"Plan.stats must be a mapping, got {type(self.stats).__name__}")
        self.stats = dict(self.stats)
        self._starts = np.concatenate([[0.0], np.cumsum([s.duration for s in segs])])

    # -- queries ---------------------------------------------------------------

    def __len__(self):
        return len(self.segments)

    def __iter__(self):
        return iter(self.segments)

    @property
    def arm_names(self) -> list:
        return [a["name"] for a in self.arms]

    @property
    def duration(self) -> float:
        """Total time (s): the sum of the segments' durations."""
        return float(self._starts[-1])

    @property
    def num_switches(self) -> int:
        """The number of IK switches: groups of release / transit / grasp segments
        between two transfers (what a task's ``max_regrasps`` counts)."""
        n, inside = 0, False
        for s in self.segments:
            if s.kind == "transfer":
                inside = False
            elif not inside:
                n, inside = n + 1, True
        return n

    @property
    def num_grasps(self) -> int:
        """The number of grasp segments (one per switching arm per IK switch)."""
        return sum(1 for s in self.segments if s.kind == "grasp")

    @property
    def num_waypoints(self) -> int:
        """The number of knots over all segments."""
        return sum(len(s) for s in self.segments)

    @property
    def num_arms(self) -> int:
        return len(self.segments[0].joints)

    @property
    def start(self) -> CompositeConfig:
        return self.segments[0].configuration(0)

    @property
    def final(self) -> CompositeConfig:
        last = self.segments[-1]
        return last.configuration(len(last) - 1)

    def start_times(self) -> np.ndarray:
        """When each segment starts (s from the plan's start)."""
        return self._starts[:-1].copy()

    def gripper_events(self) -> list:
        """Every gripper action: dicts with ``time`` (s, when it starts), ``arm``
        (index), ``arm_name``, ``action`` ("open" / "close"), ``force`` (N),
        ``duration`` and ``settle`` (s), ``segment`` (index)."""
        out = []
        for k, s in enumerate(self.segments):
            if s.gripper is not None:
                out.append({"time": float(self._starts[k]), "arm": s.arm, "arm_name": self.arms[s.arm]["name"],
                            "segment": k, **s.gripper})
        return out

    def segment_at(self, t):
        """Index of the segment that plays at time t (a number or an array; at a
        boundary the segment that starts there, the last one at the very end)."""
        k = np.searchsorted(self._starts, t, side="right") - 1
        return np.clip(k, 0, len(self.segments) - 1)

    def sample(self, t) -> PlanSample:
        """The trajectory at time ``t`` (s from the plan's start; a number or a 1-D
        array; clamped to [0, duration]): every arm's joint positions, velocities
        and accelerations on the quintic through the knots, the object pose (a cubic
        through the four knots around t) and the segment index (see :meth:`segment_at`)."""
        if isinstance(t, bool) or (np.ndim(t) == 0 and not isinstance(t, numbers.Real)):
            raise ValueError(f"Plan.sample: t must be a number of seconds or an array of them, got {t!r}")
        ta = np.asarray(t, dtype=float)
        if ta.ndim > 1:
            raise ValueError(f"Plan.sample: t must be a number or a 1-D array, got shape {ta.shape}")
        if not np.isfinite(ta).all():
            raise ValueError("Plan.sample: t holds NaN or infinite values")
        ks = np.atleast_1d(self.segment_at(ta))
        tq = np.atleast_1d(ta)
        n = self.num_arms
        dofs = [q.shape[1] for q in self.segments[0].joints]
        qs = [np.empty((len(tq), d)) for d in dofs]
        vs = [np.empty((len(tq), d)) for d in dofs]
        As = [np.empty((len(tq), d)) for d in dofs]
        P = np.empty((len(tq), 4, 4))
        for k in np.unique(ks):
            sel = ks == k
            s = self.segments[k].sample(tq[sel] - self._starts[k])
            for i in range(n):
                qs[i][sel], vs[i][sel], As[i][sel] = s.joints[i], s.velocities[i], s.accelerations[i]
            P[sel] = s.object_pose
        if ta.ndim == 0:
            return PlanSample([q[0] for q in qs], [v[0] for v in vs], [a[0] for a in As], P[0], int(ks[0]))
        return PlanSample(qs, vs, As, P, ks)

    def uniform_times(self, dt: float) -> np.ndarray:
        """0, dt, 2 dt, ... and the duration (so playback ends at the goal)."""
        if isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not math.isfinite(dt) or dt <= 0:
            raise ValueError(f"Plan.uniform_times: dt must be a positive number of seconds, got {dt!r}")
        total = self.duration
        n = int(math.floor(total / dt + 1e-9))
        t = np.arange(n + 1) * dt
        if total - t[-1] > 1e-9 * max(1.0, total):
            t = np.append(t, total)
        else:
            t[-1] = total
        return t

    # -- conversion ------------------------------------------------------------

    def to_joint_trajectory(self) -> dict:
        """Each arm's trajectory in the layout of ROS ``trajectory_msgs/JointTrajectory``
        and the gripper events; see :func:`ikswitch.export.to_joint_trajectory`."""
        from .export import to_joint_trajectory

        return to_joint_trajectory(self)

    def to_dict(self) -> dict:
        """The JSON object of the file format (plain lists, floats and strings)."""
        return {"format": FORMAT, "version": VERSION, "task": self.task, "stats": _plain(self.stats),
                "arms": [dict(a) for a in self.arms], "segments": [s.to_dict() for s in self.segments]}

    @classmethod
    def from_dict(cls, d: Mapping, task: str | None = None, stats: Mapping | None = None) -> "Plan":
        """A plan from a dict: the file format (:meth:`to_dict`). ``format``,
        ``version`` and ``task`` are optional here but checked when present (a
        result's ``{"plan": {...}}`` is read through that entry); ``task`` and
        ``stats`` given as arguments override the dict's."""
        if isinstance(d, Mapping) and "plan" in d and "segments" not in d:
            d = d["plan"]
            if d is None:
                raise ValueError("the result has no plan")
        _check_header(d)
        _keys(d, "plan", ("segments",), ("format", "version", "task", "stats", "arms"))
        return cls(d["segments"], d.get("task", "") if task is None else task,
                   (d.get("stats") or {}) if stats is None else stats, d.get("arms"))

    def save(self, path) -> None:
        """Write the plan as JSON (see the module docstring for the format)."""
        Path(path).write_text(json.dumps(self.to_dict()))

    @classmethod
    def load(cls, path) -> "Plan":
        """Read a plan file written by :meth:`save`; raises ValueError naming the file
        and the problem for bad JSON, a wrong format or version, a missing key or a
        wrong array shape. A JSON object with a ``"plan"`` entry (a saved result) is
        read through that entry."""
        try:
            text = Path(path).read_text()
        except OSError as e:
            raise FileNotFoundError(f"cannot read plan file {str(path)!r}: {e.strerror or e}") from None
        try:
            d = json.loads(text)
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not a JSON plan file (invalid JSON: {e})") from None
        try:
            if isinstance(d, Mapping) and "plan" in d and "format" not in d:
                if d["plan"] is None:
                    raise ValueError("the result has no plan")
                d = d["plan"]
            if not isinstance(d, Mapping):
                raise ValueError(f"a plan file holds a JSON object, got {type(d).__name__}")
            if "format" not in d:
                raise ValueError(f"not an ikswitch plan file (no \"format\": \"{FORMAT}\" entry)")
            _check_header(d)
            _keys(d, "plan file", _PLAN_KEYS, _PLAN_OPTIONAL)
            return cls.from_dict(d)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None


def _check_header(d: Mapping) -> None:
    if not isinstance(d, Mapping):
        raise ValueError(f"a plan is a mapping (JSON object), got {type(d).__name__}")
    if "format" in d and d["format"] != FORMAT:
        raise ValueError(f"'format' is {d['format']!r}, expected {FORMAT!r} (not an ikswitch plan)")
    if "version" in d:
        v = d["version"]
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise ValueError(f"'version' must be an integer, got {v!r}")
        if v == 1:
            raise ValueError(_V1_MESSAGE)
        if v != VERSION:
            newer = " (written by a newer ikswitch)" if v > VERSION else ""
            raise ValueError(f"plan format version {v} is not supported{newer}; this ikswitch reads version {VERSION}")
    if "task" in d and d["task"] is not None and not isinstance(d["task"], str):
        raise ValueError(f"'task' must be the task's name (a string), got {d['task']!r}")
