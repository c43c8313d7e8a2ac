"""The stage-1 global path: closed-chain transfers joined by IK switches.

A :class:`GlobalPath` alternates transfers and IK switches::

    transfers[0], switches[0], transfers[1], ..., switches[R-1], transfers[R]

* :class:`Transfer`: a closed-chain motion sampled at m waypoints: the object
  pose, every arm's joint vector and the time (s, the first is 0) of each.
* :class:`IKSwitch`: an IK switch at one object pose (the object rests on a
  support): the listed arms release, move to another IK solution of the same
  grasp and grasp again; ``before``/``after`` hold every arm's joint vector.

The path file (JSON, and the C++ planner's dict) keeps the key ``"regrasps"``
for the list of IK switches (a file format: files written before keep reading).

Construction checks only the structure (array shapes and counts) so that any
path, valid or not, can be represented; :func:`ikswitch.validate` checks the
rest. ``to_dict``/``from_dict`` convert to and from plain lists (JSON).
"""

from __future__ import annotations

import json
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import numpy as np

from ._arrays import as_array as _array, waypoint_arrays

__all__ = ["GlobalPath", "IKSwitch", "Transfer", "path_lengths"]


def path_lengths(pieces) -> dict:
    """Lengths of a path given as pieces with ``joints`` (one (m, n_i) array per arm)
    and ``object_poses`` (m, 4, 4): global-path transfers or plan segments (a transit
    adds its arm's motion, a release or grasp nothing). ``path_length_joint`` (rad,
    every arm's joints stacked: the sum of the Euclidean norms of the steps between
    waypoints), ``path_length_object`` (m, the object frame's travel) and
    ``path_length_object_rotation`` (rad, the sum of the angles between consecutive
    orientations)."""
    joint = trans = rot = 0.0
    for t in pieces:
        P = np.asarray(t.object_poses, dtype=float)
        if len(P) < 2:
            continue
        Q = np.hstack([np.asarray(q, dtype=float) for q in t.joints])
        joint += float(np.linalg.norm(np.diff(Q, axis=0), axis=1).sum())
        trans += float(np.linalg.norm(np.diff(P[:, :3, 3], axis=0), axis=1).sum())
        cos = (np.einsum("kij,kij->k", P[:-1, :3, :3], P[1:, :3, :3]) - 1.0) / 2.0   # (trace(R0^T R1) - 1) / 2
        rot += float(np.arccos(np.clip(cos, -1.0, 1.0)).sum())
    return {"path_length_joint": joint, "path_length_object": trans, "path_length_object_rotation": rot}


def _poses(x, what, many):
    a = _array(x, what)
    shape = a.shape[-2:] if a.ndim >= 2 else a.shape
    if shape != (4, 4) or a.ndim != (3 if many else 2):
        want = "(m, 4, 4)" if many else "(4, 4)"
        raise ValueError(f"{what} must be an array of shape {want}, got {a.shape}")
    return a


@dataclass
class Transfer:
    """A closed-chain motion: ``object_poses`` (m, 4, 4), ``joints`` (one (m, n_i)
    array per arm) and ``times`` (m,) in seconds, the first 0."""

    object_poses: np.ndarray
    joints: list
    times: np.ndarray

    def __post_init__(self):
        self.object_poses, self.joints, self.times = waypoint_arrays("Transfer", self.object_poses, self.joints,
                                                                     self.times)

    def __len__(self):
        return len(self.object_poses)

    @property
    def duration(self) -> float:
        return float(self.times[-1] - self.times[0])

    def configuration(self, j: int) -> list:
        """Every arm's joint vector at waypoint j."""
        return [q[j] for q in self.joints]

    def to_dict(self) -> dict:
        return {"object_poses": self.object_poses.tolist(),
                "joints": [q.tolist() for q in self.joints],
                "times": self.times.tolist()}

    @classmethod
    def from_dict(cls, d: dict) -> "Transfer":
        _keys(d, "Transfer", ("object_poses", "joints", "times"))
        return cls(d["object_poses"], d["joints"], d["times"])


@dataclass
class IKSwitch:
    """An IK switch of the arms with indices ``arms`` at ``object_pose``: every
    arm's joint vector ``before`` and ``after`` (only the listed arms move)."""

    arms: list
    object_pose: np.ndarray
    before: list
    after: list

    def __post_init__(self):
        try:
            arms = [int(a) for a in self.arms]
        except (TypeError, ValueError):
            raise ValueError(f"IKSwitch.arms must be a list of arm indices, got {self.arms!r}") from None
        if any(a != b for a, b in zip(arms, self.arms)):
            raise ValueError(f"IKSwitch.arms must be a list of arm indices, got {self.arms!r}")
        self.arms = arms
        self.object_pose = _poses(self.object_pose, "IKSwitch.object_pose", many=False)
        self.before = [_array(q, f"IKSwitch.before[{i}]", ndim=1) for i, q in enumerate(self.before)]
        self.after = [_array(q, f"IKSwitch.after[{i}]", ndim=1) for i, q in enumerate(self.after)]
        if len(self.before) != len(self.after):
            raise ValueError(f"IKSwitch: 'before' has {len(self.before)} joint vectors, 'after' {len(self.after)}")

    def to_dict(self) -> dict:
        return {"arms": list(self.arms), "object_pose": self.object_pose.tolist(),
                "before": [q.tolist() for q in self.before], "after": [q.tolist() for q in self.after]}

    @classmethod
    def from_dict(cls, d: dict) -> "IKSwitch":
        _keys(d, "IKSwitch", ("arms", "object_pose", "before", "after"))
        return cls(d["arms"], d["object_pose"], d["before"], d["after"])


@dataclass
class GlobalPath:
    """``transfers`` joined by IK ``switches`` (``len(switches) == len(transfers) - 1``)."""

    transfers: list
    switches: list = field(default_factory=list)

    def __post_init__(self):
        self.transfers = [t if isinstance(t, Transfer) else Transfer.from_dict(t) for t in self.transfers]
        self.switches = [r if isinstance(r, IKSwitch) else IKSwitch.from_dict(r) for r in self.switches]
        if not self.transfers:
            raise ValueError("GlobalPath: a path needs at least one transfer")
        if len(self.switches) != len(self.transfers) - 1:
            raise ValueError(f"GlobalPath: {len(self.transfers)} transfers need {len(self.transfers) - 1} "
                             f"IK switches between them, got {len(self.switches)}")

    @property
    def num_switches(self) -> int:
        """The number of IK switches (what a task's ``max_regrasps`` bounds)."""
        return len(self.switches)

    @property
    def start_pose(self) -> np.ndarray:
        return self.transfers[0].object_poses[0]

    @property
    def final_pose(self) -> np.ndarray:
        return self.transfers[-1].object_poses[-1]

    def path_lengths(self) -> dict:
        """:func:`path_lengths` of the transfers (a global path holds no transits)."""
        return path_lengths(self.transfers)

    def to_dict(self) -> dict:
        return {"transfers": [t.to_dict() for t in self.transfers],
                "regrasps": [r.to_dict() for r in self.switches]}   # the file format's key

    @classmethod
    def from_dict(cls, d: dict) -> "GlobalPath":
        if isinstance(d, dict) and "global_path" in d and "transfers" not in d:
            d = d["global_path"]
        _keys(d, "GlobalPath", ("transfers",), optional=("regrasps",))
        return cls(list(d["transfers"]), list(d.get("regrasps") or []))

    def save(self, path) -> None:
        """Write the path as JSON."""
        Path(path).write_text(json.dumps(self.to_dict()))

    @classmethod
    def load(cls, path) -> "GlobalPath":
        """Read a path written by :meth:`save` (or a JSON object with a ``global_path`` entry)."""
        try:
            d = json.loads(Path(path).read_text())
        except json.JSONDecodeError as e:
            raise ValueError(f"{path}: not a JSON global path ({e})") from None
        return cls.from_dict(d)


def _keys(d: Any, what: str, required, optional=()):
    if not isinstance(d, dict):
        raise ValueError(f"{what} must be a mapping, got {type(d).__name__}")
    missing = [k for k in required if k not in d]
    if missing:
        raise ValueError(f"{what}: field {missing[0]!r} is missing")
    unknown = sorted(set(d) - set(required) - set(optional))
    if unknown:
        raise ValueError(f"{what}: unknown field {unknown[0]!r}")
