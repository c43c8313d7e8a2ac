"""What :func:`ikswitch.validate` is given, read into plain arrays: a plan (the
file format of plan version 2, read here from its JSON form, not through
:mod:`ikswitch.plan_format`) or a stage-1 :class:`ikswitch.paths.GlobalPath`.

Accepted: a planner result (its ``plan``, else its ``global_path``), a
:class:`ikswitch.Plan` (through ``to_dict()``), a :class:`GlobalPath`, a dict
of either (possibly under a ``"plan"`` or ``"global_path"`` key), or the path
of a JSON (or YAML, for a global path) file of one.

Plan format version 1 (no velocities or accelerations; joints linear between
waypoints; releases and v1's "regrasp" segments, grasps, of zero duration) is read through a
conversion, while the planner still writes it: each waypoint interval becomes
a rest-to-rest quintic (the same joint-space path as v1's straight lines),
timed as fast as the joint limits (times the task's scalings) allow, and each
release and grasp a gripper segment of
:data:`V1_GRIPPER_DURATION` s with the task's grip force. Such a plan is held
to what v1 promised: the closed chain at its waypoints (what the joints' straight
lines do between them is measured, ``checks["v1_max_residual_between_waypoints"]``,
not judged), no collision (clearance 0 unless the task sets one), no gripper
timing; everything else as for v2. The report says so
(``checks["converted_from_version"]``).
"""

from __future__ import annotations

import json
import math
import os
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any, Mapping

import numpy as np

from ..paths import GlobalPath

__all__ = ["Malformed", "PlanData", "SegmentData", "load"]

KINDS = ("transfer", "release", "transit", "grasp")
SEGMENT_KEYS = ("kind", "arm", "times", "joints", "velocities", "accelerations", "object_poses", "gripper", "contacts",
                "equilibrium")
V1_GRIPPER_DURATION = 0.5      # s, of a converted v1 release or regrasp (no settle time)


class Malformed(ValueError):
    """A malformed input; ``what`` is "plan" or "global path"."""

    def __init__(self, what: str, message: str):
        self.what = what
        super().__init__(message)


@dataclass
class SegmentData:
    kind: str
    arm: Any
    times: np.ndarray
    joints: list
    velocities: list
    accelerations: list
    object_poses: np.ndarray
    gripper: dict = field(default_factory=dict)
    contacts: list = field(default_factory=list)
    equilibrium: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(self.times[-1])


@dataclass
class PlanData:
    segments: list
    task: str = ""
    version: int = 2
    arms: Any = None
    stats: dict = field(default_factory=dict)

    @property
    def duration(self) -> float:
        return float(sum(s.duration for s in self.segments))

    def start_times(self) -> np.ndarray:
        return np.concatenate([[0.0], np.cumsum([s.duration for s in self.segments])[:-1]])


def _array(x, what, shape) -> np.ndarray:
    if isinstance(x, (str, bytes, Mapping)):
        raise Malformed("plan", f"{what} must be an array of numbers, got {type(x).__name__}")
    try:
        a = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise Malformed("plan", f"{what} must be an array of numbers") from None
    if a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape)):
        want = "(" + ", ".join("m" if s is None else str(s) for s in shape) + ")"
        raise Malformed("plan", f"{what} must have shape {want}, got {a.shape}")
    return a


def _per_arm(d, key, what, m) -> list:
    v = d.get(key)
    if isinstance(v, (str, bytes, Mapping)) or not isinstance(v, (list, tuple, np.ndarray)) or len(v) == 0:
        raise Malformed("plan", f"{what}: {key!r} must be a list of one (m, n) array per arm")
    out = [_array(q, f"{what}.{key}[{i}]", (m, None)) for i, q in enumerate(v)]
    return out


def _segment(d, k, version) -> SegmentData:
    what = f"segment {k}"
    if not isinstance(d, Mapping):
        raise Malformed("plan", f"{what} must be a mapping (JSON object), got {type(d).__name__}")
    need = ("kind", "times", "joints", "object_poses") + (("velocities", "accelerations") if version >= 2 else ())
    for key in need:
        if key not in d:
            raise Malformed("plan", f"{what}: key {key!r} is missing")
    kinds = KINDS if version >= 2 else ("transfer", "release", "transit", "regrasp")
    if d["kind"] not in kinds:
        raise Malformed("plan", f"{what}: kind must be one of {', '.join(kinds)}, got {d['kind']!r}")
    _check_keys(d, what, version)
    arm = d.get("arm")
    if arm == -1 and d["kind"] == "transfer":
        arm = None
    if (d["kind"] == "transfer") != (arm is None) or (arm is not None and (isinstance(arm, bool)
                                                                          or not isinstance(arm, int) or arm < 0)):
        want = "null for a transfer" if d["kind"] == "transfer" else f"the index of the {d['kind']} arm"
        raise Malformed("plan", f"{what} ({d['kind']}): 'arm' must be {want}, got {arm!r}")
    times = _array(d["times"], f"{what}.times", (None,))
    m = len(times)
    if m < (2 if version >= 2 else 1):
        raise Malformed("plan", f"{what}: a segment needs at least 2 points, got {m}")
    joints = _per_arm(d, "joints", what, m)
    if version >= 2:
        vel, acc = _per_arm(d, "velocities", what, m), _per_arm(d, "accelerations", what, m)
    else:
        vel = acc = [np.zeros_like(q) for q in joints]
    for name, arrays in (("velocities", vel), ("accelerations", acc)):
        if len(arrays) != len(joints) or any(a.shape != q.shape for a, q in zip(arrays, joints)):
            raise Malformed("plan", f"{what}: {name} must have the shapes of the joints")
    poses = _array(d["object_poses"], f"{what}.object_poses", (m, 4, 4))
    if arm is not None and arm >= len(joints):
        raise Malformed("plan", f"{what}: 'arm' = {arm}, but there are joints of {len(joints)} arms")
    gripper = d.get("gripper") or {}
    if not isinstance(gripper, Mapping):
        raise Malformed("plan", f"{what}: 'gripper' must be a mapping (action, force, duration, settle)")
    eq = d.get("equilibrium") or {}
    if not isinstance(eq, Mapping):
        raise Malformed("plan", f"{what}: 'equilibrium' must be a mapping")
    return SegmentData(d["kind"], arm, times, joints, vel, acc, poses, dict(gripper), _contacts(d, what), dict(eq))


def _contacts(d, what) -> list:
    """The recorded support contacts: each a point, a normal and a friction coefficient."""
    out = d.get("contacts") or []
    if isinstance(out, (str, bytes, Mapping)) or not isinstance(out, (list, tuple)):
        raise Malformed("plan", f"{what}: 'contacts' must be a list of contacts")
    for j, c in enumerate(out):
        where = f"{what}.contacts[{j}]"
        if not isinstance(c, Mapping):
            raise Malformed("plan", f"{where} must be a mapping (point, normal, friction)")
        for key in ("point", "normal", "friction"):
            if key not in c:
                raise Malformed("plan", f"{where}: key {key!r} is missing")
        _array(c["point"], f"{where}.point", (3,))
        _array(c["normal"], f"{where}.normal", (3,))
        f = c["friction"]
        if isinstance(f, bool) or not isinstance(f, (int, float)) or not math.isfinite(f) or f < 0:
            raise Malformed("plan", f"{where}.friction must be a number >= 0, got {f!r}")
    return list(out)


def _check_keys(d, what, version) -> None:
    """No key the format does not define for the segment's kind (a misspelt key would
    otherwise go unread): a gripper entry only in releases and grasps, contacts and
    an equilibrium only in releases."""
    allowed = SEGMENT_KEYS if version >= 2 else tuple(k for k in SEGMENT_KEYS
                                                      if k not in ("velocities", "accelerations", "gripper"))
    unknown = sorted(k for k in d if k not in allowed)
    if unknown:
        raise Malformed("plan", f"{what}: unknown key {unknown[0]!r} (a segment has {', '.join(allowed)})")
    kind = d["kind"]
    for key, kinds in (("gripper", ("release", "grasp")), ("contacts", ("release",)), ("equilibrium", ("release",))):
        if d.get(key) and kind not in kinds:
            raise Malformed("plan", f"{what} ({kind}): only a {' or a '.join(kinds)} has {key!r}")


def plan_from_dict(d: Mapping) -> PlanData:
    """A plan of format version 1 or 2 from its JSON object (or the planner's raw dict without a header)."""
    if "format" in d and d["format"] != "ikswitch-plan":
        raise Malformed("plan", f"'format' is {d['format']!r}, expected 'ikswitch-plan' (not an ikswitch plan)")
    version = d.get("version", 1 if any("velocities" not in s for s in d.get("segments") or [{}]) else 2)
    if isinstance(version, bool) or version not in (1, 2):
        raise Malformed("plan", f"plan format version {version!r} is not supported; this validator reads "
                                "versions 1 and 2")
    segs = d.get("segments")
    if isinstance(segs, (str, bytes, Mapping)) or not isinstance(segs, (list, tuple)) or not segs:
        raise Malformed("plan", "'segments' must be a list of at least one segment")
    task = d.get("task") or ""
    if not isinstance(task, str):
        raise Malformed("plan", f"'task' must be the task's name (a string), got {task!r}")
    segments = [_segment(s, k, version) for k, s in enumerate(segs)]
    dofs = [q.shape[1] for q in segments[0].joints]
    for k, s in enumerate(segments[1:], 1):
        if [q.shape[1] for q in s.joints] != dofs:
            raise Malformed("plan", f"segment {k}: joints of {len(s.joints)} arm(s) with "
                                    f"{[q.shape[1] for q in s.joints]} joints, but segment 0 has {dofs}")
    stats = d.get("stats") if isinstance(d.get("stats"), Mapping) else {}
    return PlanData(segments, task, int(version), d.get("arms"), dict(stats))


def _read_file(p: Path) -> Any:
    try:
        text = p.read_text()
    except OSError as e:
        raise FileNotFoundError(f"cannot read plan or global path file {str(p)!r}: {e.strerror or e}") from None
    try:
        return json.loads(text)
    except json.JSONDecodeError as e:
        if "ikswitch-plan" in text or '"segments"' in text:
            raise Malformed("plan", f"{str(p)!r} is not valid JSON: {e}") from None
        import yaml

        try:
            return yaml.safe_load(text)
        except yaml.YAMLError as e:
            raise Malformed("global path", f"{str(p)!r} is neither JSON nor YAML: {e}") from None


def _is_plan_mapping(x: Mapping) -> bool:
    return "segments" in x or "format" in x or x.get("plan") is not None


def load(x: Any):
    """A :class:`PlanData` or :class:`GlobalPath` from any accepted form; raises
    :class:`Malformed` (a ValueError) when malformed, TypeError for anything else."""
    given = x
    if isinstance(x, GlobalPath):
        return x
    if hasattr(x, "segments") and hasattr(x, "to_dict"):                 # an ikswitch.Plan
        return plan_from_dict(x.to_dict())
    if isinstance(x, (str, os.PathLike)):
        x = _read_file(Path(x))
    if isinstance(x, Mapping):
        if _is_plan_mapping(x):
            if "segments" not in x and "format" not in x:
                return load(x["plan"])
            return plan_from_dict(x)
        try:
            if "global_path" in x and "transfers" not in x:
                if x["global_path"] is None:
                    raise ValueError("the result has no global path")
                return load(x["global_path"])
            return GlobalPath.from_dict(dict(x))
        except Malformed:
            raise
        except ValueError as e:
            raise Malformed("global path", str(e)) from None
    if getattr(x, "plan", None) is not None:
        return load(x.plan)
    if hasattr(x, "global_path"):
        if x.global_path is None:
            raise Malformed("global path", "the result has no global path")
        return load(x.global_path)
    raise TypeError(f"validate: expected a result with .global_path or .plan, a GlobalPath, a Plan, a dict or a "
                    f"file path, got {type(given).__name__}")


# ---------------------------------------------------------------------------
# Version 1 plans
# ---------------------------------------------------------------------------

def _rest_to_rest(dq, vmax, amax) -> float:
    """Shortest duration of a rest-to-rest quintic over |dq| (per joint) within the
    limits: its peak speed is 15/8 |dq| / T and its peak acceleration
    10 / sqrt(3) |dq| / T^2."""
    dq = np.abs(dq)
    t_v = 1.875 * dq / vmax
    with np.errstate(divide="ignore", invalid="ignore"):
        t_a = np.where(np.isfinite(amax), np.sqrt(10.0 / math.sqrt(3.0) * dq / amax), 0.0)
    return float(max(t_v.max(initial=0.0), t_a.max(initial=0.0)))


def convert_v1(plan: PlanData, vmax: list, amax: list, grip_force: float) -> PlanData:
    """The v2 reading of a v1 plan (see the module docstring); ``vmax``/``amax``
    per arm, already scaled."""
    out = []
    for s in plan.segments:
        if s.kind in ("release", "regrasp"):
            kind = "grasp" if s.kind == "regrasp" else "release"
            j = [np.repeat(q[:1], 2, axis=0) for q in s.joints]
            out.append(SegmentData(kind, s.arm, np.array([0.0, V1_GRIPPER_DURATION]), j, [np.zeros_like(q) for q in j],
                                   [np.zeros_like(q) for q in j], np.repeat(s.object_poses[:1], 2, axis=0),
                                   {"action": "open" if kind == "release" else "close", "force": grip_force,
                                    "duration": V1_GRIPPER_DURATION, "settle": 0.0}, s.contacts, s.equilibrium))
            continue
        keep = [0]
        for j in range(1, len(s.times)):
            if max(float(np.abs(q[j] - q[keep[-1]]).max()) for q in s.joints) > 1e-12:
                keep.append(j)
        if len(keep) == 1:
            keep.append(len(s.times) - 1)
        times = [0.0]
        for a, b in zip(keep, keep[1:]):
            dt = max(_rest_to_rest(q[b] - q[a], v, ac) for q, v, ac in zip(s.joints, vmax, amax))
            times.append(times[-1] + max(dt, 1e-3))
        j = [q[keep] for q in s.joints]
        out.append(SegmentData(s.kind, s.arm, np.array(times), j, [np.zeros_like(q) for q in j],
                               [np.zeros_like(q) for q in j], s.object_poses[keep]))
    return PlanData(out, plan.task, 1, plan.arms, plan.stats)
