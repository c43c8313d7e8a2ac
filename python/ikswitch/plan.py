"""The complete plan of a task: timed segments of composite configurations.

A :class:`Plan` is what the planner returns as ``result.plan``: closed-chain
transfers and, for each IK switch, the release, transit and regrasp of each
switching arm (one arm at a time)::

    transfer, release(a), transit(a), regrasp(a), [release(b), transit(b), regrasp(b), ...] transfer, ...

Every segment is a sequence of m *full* composite configurations (every arm's
joint vector and the object pose) with a time each, so consecutive segments
join end to start and the whole plan can be played back (:meth:`Plan.sample`).

Segment kinds (:data:`KINDS`)
-----------------------------
``"transfer"``
    closed chain: every arm holds the object, which moves; ``arm`` is None.
``"release"``
    arm ``arm`` opens its gripper (m = 1); the object rests on a support (and/or
    is held by the other arms). ``contacts`` lists the support contacts and
    ``equilibrium`` the static-equilibrium forces with ``arm`` released.
``"transit"``
    arm ``arm`` moves alone (retreat along -TCP z, free motion, approach); the
    object and the other arms stay still.
``"regrasp"``
    arm ``arm`` closes its gripper again, at the same grasp (m = 1).

JSON file format (``Plan.save`` / ``Plan.load``)
------------------------------------------------
One JSON object; units are metres, radians, seconds, kilograms and newtons;
poses are 4x4 homogeneous matrices written as 4 rows of 4 numbers (world
frame, ``[[R, p], [0, 0, 0, 1]]``)::

    {
      "format": "ikswitch-plan",         # required: identifies the file
      "version": 1,                      # required: this format's version
      "task": "lshape",                  # required: Task.name the plan is for
      "stats": {...},                    # optional: planner statistics (free form)
      "segments": [                      # required: at least one segment, in order
        {
          "kind": "transfer",            # "transfer" | "release" | "transit" | "regrasp"
          "arm": null,                   # arm index (task.arms order); null for a transfer (-1 is read as null)
          "times": [0.0, 0.1, ...],      # (m,) s from the segment's start: first 0, non-decreasing
          "object_poses": [[[..4..], [..4..], [..4..], [..4..]], ...],   # (m, 4, 4) world
          "joints": [[[q_0 of arm 0], [q_1], ...], [[q_0 of arm 1], ...]],
                                         # one (m, n_i) list per arm, EVERY arm, in task.arms order
          "contacts": [                  # release only (else [] or absent): support contacts
            {"point": [x, y, z], "normal": [nx, ny, nz], "friction": 0.4}, ...
          ],                             # point world; normal unit, pointing into the object
          "equilibrium": {               # release only (else {} or absent), arm `arm` released:
            "feasible": true,
            "support_forces": [[fx, fy, fz], ...],   # N on the object, one per contact
            "finger_forces": [[fx, fy, fz], ...],    # N, 4 per holding arm (pad +y: x=+l, -l; pad -y: ...)
            "grip_forces": [s, ...],                 # N, the squeeze of each holding arm
            "reason": "..."                          # optional, why it is infeasible
          }
        }, ...
      ]
    }

Conventions: a release and a regrasp have exactly one waypoint (``times ==
[0]``); segment k+1 starts where segment k ends (the same configuration), so a
plan's duration is the sum of ``times[-1]`` over its segments. Keys other than
these are rejected (typos), except that ``equilibrium`` may carry extra
entries (``reason``, ``residual``, ...), kept as they are.

Loading checks the format and the structure (keys, types, array shapes and
counts) and raises ValueError saying what is wrong; whether the plan is
*valid* for its task (grasps, limits, collisions, statics, continuity, ...) is
:func:`ikswitch.validate`'s job, so that any plan, valid or not, can be held.
"""

from __future__ import annotations

import json
import math
import numbers
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Iterator, Mapping, NamedTuple

import numpy as np

from ._arrays import as_array as _array, waypoint_arrays
from .geometry import interpolate_pose

__all__ = ["FORMAT", "KINDS", "VERSION", "CompositeConfig", "Plan", "Segment"]

FORMAT = "ikswitch-plan"
VERSION = 1
KINDS = ("transfer", "release", "transit", "regrasp")
_SINGLE = ("release", "regrasp")     # kinds with exactly one waypoint

_SEGMENT_KEYS = ("kind", "arm", "object_poses", "joints", "times", "contacts", "equilibrium")
_PLAN_KEYS = ("format", "version", "task", "stats", "segments")


class CompositeConfig(NamedTuple):
    """Every arm's joint vector (a list, task.arms order) and the object pose (4x4)."""

    joints: list
    object_pose: np.ndarray


def _keys(d: Any, what: str, required, optional=()):
    if not isinstance(d, Mapping):
        raise ValueError(f"{what} must be a mapping (JSON object), got {type(d).__name__}")
    missing = [k for k in required if k not in d]
    if missing:
        raise ValueError(f"{what}: key {missing[0]!r} is missing")
    unknown = sorted(str(k) for k in set(d) - set(required) - set(optional))
    if unknown:
        raise ValueError(f"{what}: unknown key {unknown[0]!r} (known: {', '.join(list(required) + list(optional))})")


def _number(x, what) -> float:
    if isinstance(x, bool) or not isinstance(x, numbers.Real):
        raise ValueError(f"{what} must be a number, got {x!r}")
    return float(x)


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


@dataclass
class Segment:
    """One segment of a :class:`Plan`; see the module docstring.

    ``kind`` (one of :data:`KINDS`), ``arm`` (index; None for a transfer),
    ``object_poses`` (m, 4, 4), ``joints`` (one (m, n_i) array per arm, all
    arms), ``times`` (m,) s from the segment's start; for a release
    ``contacts`` (dicts with ``point``, ``normal``, ``friction``) and
    ``equilibrium`` (dict: ``feasible``, ``support_forces``, ``finger_forces``,
    ``grip_forces``). Construction checks the structure only.
    """

    kind: str
    arm: Any
    object_poses: np.ndarray
    joints: list
    times: np.ndarray
    contacts: list = field(default_factory=list)
    equilibrium: dict = field(default_factory=dict)

    def __post_init__(self):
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
        self.object_poses, self.joints, self.times = waypoint_arrays(what, self.object_poses, self.joints, self.times)
        m = len(self.object_poses)
        if self.kind in _SINGLE and m != 1:
            raise ValueError(f"{what}: a {self.kind} has exactly one waypoint, got {m}")
        if self.arm is not None and self.arm >= len(self.joints):
            raise ValueError(f"{what}: 'arm' = {self.arm}, but there are joints of {len(self.joints)} arms")
        contacts = [] if self.contacts is None else self.contacts
        if isinstance(contacts, (str, bytes, Mapping)):
            raise ValueError(f"{what}.contacts must be a list of contacts, got {type(contacts).__name__}")
        self.contacts = [_contact(c, f"{what}.contacts[{i}]") for i, c in enumerate(contacts)]
        self.equilibrium = _equilibrium(self.equilibrium, f"{what}.equilibrium")

    def __len__(self):
        return len(self.object_poses)

    @property
    def duration(self) -> float:
        """Seconds from the first waypoint to the last."""
        return float(self.times[-1] - self.times[0])

    def configuration(self, j: int) -> CompositeConfig:
        """The composite configuration at waypoint j."""
        return CompositeConfig([q[j] for q in self.joints], self.object_poses[j])

    def at(self, t: float) -> CompositeConfig:
        """The configuration ``t`` s after the segment's start (clamped to its ends):
        joints linearly and the object pose geodesically between the waypoints
        around t. At a repeated time the later waypoint is taken."""
        times = self.times
        j = int(np.searchsorted(times, t, side="right")) - 1
        if j < 0:
            return self.configuration(0)
        if j >= len(times) - 1:
            return self.configuration(len(times) - 1)
        t0, t1 = times[j], times[j + 1]
        s = 0.0 if t1 <= t0 else (t - t0) / (t1 - t0)
        qs = [q[j] + s * (q[j + 1] - q[j]) for q in self.joints]
        return CompositeConfig(qs, interpolate_pose(self.object_poses[j], self.object_poses[j + 1], s))

    def to_dict(self) -> dict:
        return {"kind": self.kind, "arm": self.arm, "times": self.times.tolist(),
                "object_poses": self.object_poses.tolist(), "joints": [q.tolist() for q in self.joints],
                "contacts": [{"point": c["point"].tolist(), "normal": c["normal"].tolist(),
                              "friction": float(c["friction"])} for c in self.contacts],
                "equilibrium": _plain(self.equilibrium)}

    @classmethod
    def from_dict(cls, d: Mapping) -> "Segment":
        _keys(d, "segment", ("kind", "object_poses", "joints", "times"), ("arm", "contacts", "equilibrium"))
        return cls(d["kind"], d.get("arm"), d["object_poses"], d["joints"], d["times"], d.get("contacts") or [],
                   d.get("equilibrium") or {})


@dataclass
class Plan:
    """A complete plan: ``segments`` (:class:`Segment`, in order), the ``task``
    name it is for and planner ``stats``. See the module docstring for the
    JSON format; construction checks the structure only (every segment has
    the same arms and joint counts)."""

    segments: list
    task: str = ""
    stats: dict = field(default_factory=dict)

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
        if self.task is None:
            self.task = ""
        if not isinstance(self.task, str):
            raise ValueError(f"Plan.task must be the task's name (a string), got {self.task!r}")
        if self.stats is None:
            self.stats = {}
        if not isinstance(self.stats, Mapping):
            raise ValueError(f"Plan.stats must be a mapping, got {type(self.stats).__name__}")
        self.stats = dict(self.stats)

    # -- queries ---------------------------------------------------------------

    def __len__(self):
        return len(self.segments)

    def __iter__(self):
        return iter(self.segments)

    @property
    def duration(self) -> float:
        """Total time (s): the sum of the segments' durations."""
        return float(sum(s.duration for s in self.segments))

    @property
    def num_regrasps(self) -> int:
        """The number of regrasp segments (one per arm per IK switch)."""
        return sum(1 for s in self.segments if s.kind == "regrasp")

    @property
    def num_waypoints(self) -> int:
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
        return np.concatenate([[0.0], np.cumsum([s.duration for s in self.segments])[:-1]])

    def at(self, t: float) -> tuple:
        """``(config, segment index)`` at time t (s, clamped to [0, duration]); at a
        boundary the segment that starts there (the last one at the very end)."""
        starts = self.start_times()
        k = int(np.searchsorted(starts, t, side="right")) - 1
        k = min(max(k, 0), len(self.segments) - 1)
        seg = self.segments[k]
        return seg.at(seg.times[0] + (t - starts[k])), k

    def sample(self, dt: float) -> Iterator[tuple]:
        """``(time, config, segment index)`` every ``dt`` s from 0, and the final
        configuration at ``duration`` (so playback ends at the goal): joints
        linearly, the object pose geodesically between waypoints. ``config`` is
        a :class:`CompositeConfig` ``(joints, object_pose)``."""
        if isinstance(dt, bool) or not isinstance(dt, numbers.Real) or not math.isfinite(dt) or dt <= 0:
            raise ValueError(f"Plan.sample: dt must be a positive number of seconds, got {dt!r}")
        total = self.duration
        i = 0
        while i * dt < total - 1e-9 * max(1.0, total):
            t = i * dt
            config, k = self.at(t)
            yield t, config, k
            i += 1
        yield total, self.final, len(self.segments) - 1

    # -- conversion ------------------------------------------------------------

    def to_dict(self) -> dict:
        """The JSON object of the file format (plain lists, floats and strings)."""
        return {"format": FORMAT, "version": VERSION, "task": self.task, "stats": _plain(self.stats),
                "segments": [s.to_dict() for s in self.segments]}

    @classmethod
    def from_dict(cls, d: Mapping, task: str | None = None, stats: Mapping | None = None) -> "Plan":
        """A plan from a dict: the file format (:meth:`to_dict`) or the planner's raw
        ``{"segments": [...]}`` (arrays as numpy or lists). ``format``, ``version``
        and ``task`` are optional here but checked when present; ``task`` and
        ``stats`` given as arguments override the dict's."""
        if isinstance(d, Mapping) and "plan" in d and "segments" not in d:
            d = d["plan"]
            if d is None:
                raise ValueError("the result has no plan")
        _keys(d, "plan", ("segments",), ("format", "version", "task", "stats"))
        _check_header(d)
        return cls(d["segments"], d.get("task", "") if task is None else task,
                   (d.get("stats") or {}) if stats is None else stats)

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
            for key in ("version", "task"):
                if key not in d:
                    raise ValueError(f"key {key!r} is missing")
            return cls.from_dict(d)
        except ValueError as e:
            raise ValueError(f"{path}: {e}") from None


def _check_header(d: Mapping) -> None:
    if "format" in d and d["format"] != FORMAT:
        raise ValueError(f"'format' is {d['format']!r}, expected {FORMAT!r} (not an ikswitch plan)")
    if "version" in d:
        v = d["version"]
        if isinstance(v, bool) or not isinstance(v, numbers.Integral):
            raise ValueError(f"'version' must be an integer, got {v!r}")
        if v != VERSION:
            newer = " (written by a newer ikswitch)" if v > VERSION else ""
            raise ValueError(f"plan format version {v} is not supported{newer}; this ikswitch reads version {VERSION}")
    if "task" in d and d["task"] is not None and not isinstance(d["task"], str):
        raise ValueError(f"'task' must be the task's name (a string), got {d['task']!r}")
