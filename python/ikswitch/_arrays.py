"""Array checks shared by the path and plan containers (:mod:`ikswitch.paths`,
:mod:`ikswitch.plan_format`): conversion with a message that names the field, and the
waypoint arrays of a timed motion (object poses, every arm's joints, times)."""

from __future__ import annotations

from collections.abc import Mapping  # isinstance() on it: typing.Mapping adds a slow wrapper

import numpy as np


def as_array(x, what: str, ndim: int | None = None, shape: tuple | None = None) -> np.ndarray:
    """``x`` as a float array; ValueError naming ``what`` if it is not numbers, has
    another number of dimensions, or another ``shape`` (None entries: any size)."""
    if isinstance(x, (str, bytes, Mapping)):
        raise ValueError(f"{what} must be an array of numbers, got {type(x).__name__}")
    try:
        a = np.array(x, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be an array of numbers") from None
    if ndim is not None and a.ndim != ndim:
        raise ValueError(f"{what} must have {ndim} dimension(s), got shape {a.shape}")
    if shape is not None and (a.ndim != len(shape) or any(s is not None and s != d for s, d in zip(shape, a.shape))):
        want = "(" + ", ".join("m" if s is None else str(s) for s in shape) + ")"
        raise ValueError(f"{what} must have shape {want}, got {a.shape}")
    return a


def waypoint_arrays(what: str, object_poses, joints, times):
    """The arrays of a timed motion of m waypoints: object poses (m, 4, 4), one
    (m, n_i) joint array per arm, times (m,). Returns them converted; raises
    ValueError naming ``what`` and the field on a wrong type, shape or count."""
    poses = as_array(object_poses, f"{what}.object_poses", shape=(None, 4, 4))
    m = len(poses)
    if m == 0:
        raise ValueError(f"{what}: at least one waypoint is needed")
    if isinstance(joints, np.ndarray) and joints.ndim == 3:
        joints = list(joints)
    if isinstance(joints, (str, bytes, Mapping)) or not hasattr(joints, "__len__") or not len(joints):
        raise ValueError(f"{what}.joints must be a list of one (m, n) joint array per arm")
    joints = [as_array(q, f"{what}.joints[{i}]", ndim=2) for i, q in enumerate(joints)]
    for i, q in enumerate(joints):
        if len(q) != m:
            raise ValueError(f"{what}.joints[{i}] has {len(q)} rows, but there are {m} object poses")
    times = as_array(times, f"{what}.times", ndim=1)
    if len(times) != m:
        raise ValueError(f"{what}.times has {len(times)} entries, but there are {m} object poses")
    return poses, joints, times
