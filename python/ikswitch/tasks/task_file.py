"""The task file format: reading and checking a YAML task's fields.

A task file (YAML) holds the fields of :class:`ikswitch.tasks.Task`. This
module turns its plain values into checked ones (poses, vectors, counts,
names, URDF references, package folders, parameters) and back, and raises
:class:`FieldError` naming the field for a bad one; :func:`task_from_dict`,
:func:`task_to_dict`, :func:`load_yaml` and :func:`save_task` read and write a
whole task. The model it builds (the arms, the object, the collision world and
the checks of the start and the goal) is :mod:`ikswitch.tasks.task`.
"""

from __future__ import annotations

import math
import numbers
import os
import types
from pathlib import Path
from typing import Any, Mapping, Sequence

import numpy as np

from .. import _core
from ..geometry import as_pose, rpy_to_matrix
from ..models import urdf_dir, urdf_path
from ..parameters import PARAMETERS, unknown_message

__all__ = ["FieldError", "load_yaml", "parse_params", "resolve_urdf", "save_task", "search_packages",
           "task_from_dict", "task_to_dict"]

PACKAGE_PREFIX = "package://ikswitch/urdf/"

#: A task's fields: those a task file must give, and those it may.
REQUIRED = ("name", "arms", "object", "grasps", "start_pose", "goal_pose", "sampling_box", "max_regrasps")
OPTIONAL = ("start_q", "description", "environment", "supports", "params", "goal_q", "packages")
#: The parts whose models read ``package://`` URIs (they take the task's ``packages``).
MODEL_PARTS = ("ArmSpec", "ObjectSpec", "EnvironmentSpec")

class FieldError(ValueError):
    """A bad field: ``field`` is its name (a dotted path), ``problem`` what is wrong."""

    def __init__(self, field_name: str, problem: str, owner: str = ""):
        self.field = field_name
        self.problem = problem
        super().__init__(f"{owner + ': ' if owner else ''}field {field_name!r} {problem}")


# ---------------------------------------------------------------------------
# Field conversions; each raises FieldError(field, problem).
# ---------------------------------------------------------------------------

def _readonly(a: np.ndarray) -> np.ndarray:
    a = np.array(a, dtype=float, copy=True)
    a.setflags(write=False)
    return a


def _parse_pose(value: Any, name: str) -> np.ndarray:
    """A 4x4 pose from an array, a 4x4 nested list, ``{R: rows, p: xyz}`` or ``{rpy: ..., p: xyz}``."""
    if isinstance(value, Mapping):
        unknown = sorted(set(value) - {"R", "rpy", "p"})
        if unknown:
            raise FieldError(name, f"has an unknown key {unknown[0]!r} (a pose is {{R: 3x3 rows, p: [x, y, z]}}, "
                                   "{rpy: [roll, pitch, yaw], p: [x, y, z]} or a 4x4 matrix)")
        if "R" in value and "rpy" in value:
            raise FieldError(name, "gives both 'R' and 'rpy'; give one")
        T = np.eye(4)
        try:
            if "R" in value:
                R = np.array(value["R"], dtype=float)
                if R.shape != (3, 3):
                    raise FieldError(name, f"'R' must be 3 rows of 3 numbers, got shape {R.shape}")
                T[:3, :3] = R
            elif "rpy" in value:
                rpy = np.array(value["rpy"], dtype=float)
                if rpy.shape != (3,) or not np.all(np.isfinite(rpy)):
                    raise FieldError(name, f"'rpy' must be 3 finite angles (rad), got {value['rpy']!r}")
                T[:3, :3] = rpy_to_matrix(rpy)
            if "p" in value:
                p = np.array(value["p"], dtype=float)
                if p.shape != (3,):
                    raise FieldError(name, f"'p' must be 3 numbers, got {value['p']!r}")
                T[:3, 3] = p
        except (TypeError, ValueError) as e:
            if isinstance(e, FieldError):
                raise
            raise FieldError(name, f"is not a pose: {e}") from None
        value = T
    if isinstance(value, (str, bytes)) or value is None:
        raise FieldError(name, f"must be a pose (4x4, {{R, p}} or {{rpy, p}}), got {value!r}")
    try:
        return _readonly(as_pose(value, "x"))
    except ValueError as e:
        msg = str(e)[1:].lstrip(":").strip()   # drop the "x" label
        raise FieldError(name, f"is not a rigid 4x4 transform ({msg})") from None


def _parse_vector(value: Any, name: str, size: int | None = None) -> np.ndarray:
    if isinstance(value, (str, bytes, Mapping)) or value is None:
        raise FieldError(name, f"must be a list of numbers, got {value!r}")
    try:
        v = np.array(value, dtype=float)
    except (TypeError, ValueError):
        raise FieldError(name, f"must be a list of numbers, got {value!r}") from None
    if v.ndim != 1:
        raise FieldError(name, f"must be a list of numbers, got an array of shape {v.shape}")
    if size is not None and len(v) != size:
        raise FieldError(name, f"must have {size} numbers, got {len(v)}")
    if not np.all(np.isfinite(v)):
        raise FieldError(name, f"holds NaN or infinite values: {v.tolist()}")
    return _readonly(v)


def _parse_number(value: Any, name: str, minimum: float | None = None, strict: bool = False) -> float:
    if isinstance(value, bool) or not isinstance(value, numbers.Real) or not math.isfinite(float(value)):
        raise FieldError(name, f"must be a finite number, got {value!r}")
    value = float(value)
    if minimum is not None and (value <= minimum if strict else value < minimum):
        raise FieldError(name, f"must be {'>' if strict else '>='} {minimum:g}, got {value:g}")
    return value


def _parse_count(value: Any, name: str, positive: bool = False) -> int:
    kind = "a positive integer" if positive else "a non-negative integer"
    ok = isinstance(value, numbers.Integral) and not isinstance(value, bool)
    if isinstance(value, float) and value.is_integer():
        ok = True
    if not ok or int(value) < (1 if positive else 0):
        raise FieldError(name, f"must be {kind}, got {value!r}")
    return int(value)


def _parse_name(value: Any, name: str) -> str:
    if not isinstance(value, str) or not value.strip():
        raise FieldError(name, f"must be a non-empty string, got {value!r}")
    return value


def _parse_redundancy(value: Any, name: str) -> Mapping:
    """A redundancy mapping ``{joint, samples | values}`` (7-joint arms)."""
    if not isinstance(value, Mapping):
        raise FieldError(name, f"must be a mapping {{joint, samples}} or {{joint, values}}, got {value!r}")
    _check_keys(value, name, (), ("joint", "samples", "values"))
    out = {}
    if "joint" in value:
        out["joint"] = _parse_name(value["joint"], f"{name}.joint")
    if "samples" in value and "values" in value:
        raise FieldError(name, "gives both 'samples' and 'values'; give one")
    if "samples" in value:
        out["samples"] = _parse_count(value["samples"], f"{name}.samples", positive=True)
    if "values" in value:
        v = _parse_vector(value["values"], f"{name}.values")
        if len(v) == 0:
            raise FieldError(f"{name}.values", "must hold at least one value")
        out["values"] = [float(x) for x in v]
    return out


def resolve_urdf(ref: Any, base_dir: str | os.PathLike | None = None, name: str = "urdf",
                 packages: Mapping | None = None) -> str:
    """Absolute path of a URDF reference.

    ``package://ikswitch/urdf/<file>`` and a bare model name (``"chair"``,
    ``"denso_vs060.urdf"``) refer to the bundled models (:func:`ikswitch.urdf_path`);
    any other ``package://NAME/...`` or ``file://`` URI resolves as the meshes
    of a URDF do (:func:`ikswitch.resolve_resource`: ``packages``, the search
    path IKSWITCH_PACKAGE_PATH / ROS_PACKAGE_PATH, ``base_dir`` and its
    ancestors); anything else is a file path, relative to ``base_dir`` (default:
    the current directory). A bare ``<name>.urdf`` that exists in ``base_dir``
    wins over the bundled model of that name.
    """
    if isinstance(ref, os.PathLike):
        ref = os.fspath(ref)
    if not isinstance(ref, str) or not ref.strip():
        raise FieldError(name, f"must be a URDF file or bundled model name, got {ref!r}")
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    if ref.startswith(PACKAGE_PREFIX):
        p = urdf_dir() / ref[len(PACKAGE_PREFIX):]
        if not p.is_file():
            raise FieldError(name, f"{ref!r}: no such bundled model")
        return str(p)
    if ref.startswith("package://") or ref.startswith("file://"):
        try:
            return _core.resolve_resource(ref, base_dir=str(base), packages=search_packages(packages))
        except ValueError as e:
            raise FieldError(name, str(e).replace("resolve_resource: ", "", 1)) from None
    if "/" not in ref and os.sep not in ref:
        local = base / ref
        if ref.endswith(".urdf") and local.is_file():
            return str(local.resolve())
        try:
            return urdf_path(ref)
        except ValueError as e:
            if not ref.endswith(".urdf"):
                raise FieldError(name, str(e)) from None
    p = Path(ref)
    p = p if p.is_absolute() else base / p
    if not p.is_file():
        raise FieldError(name, f"no such URDF file: {str(p)!r}")
    return str(p.resolve())


def _urdf_ref(path: str, relative_to: str | os.PathLike | None) -> str:
    """How a URDF path is written into a task file."""
    p = Path(path).resolve()
    try:
        return PACKAGE_PREFIX + p.relative_to(urdf_dir().resolve()).as_posix()
    except ValueError:
        pass
    if relative_to is not None:
        try:
            return p.relative_to(Path(relative_to).resolve()).as_posix()
        except ValueError:
            pass
    return str(p)


_MESH_COLLISION = ("bvh", "convex")


def _parse_mesh_collision(value: Any, name: str = "mesh_collision"):
    if value is None:
        return None
    if value not in _MESH_COLLISION:
        raise FieldError(name, f"must be 'bvh' (meshes as given) or 'convex' (one convex hull per mesh), got {value!r}")
    return str(value)


def _parse_packages(value: Any, base_dir=None, name: str = "packages"):
    """``{package name: folder}``, folders relative to ``base_dir`` made absolute; a read-only mapping."""
    if value is None:
        return types.MappingProxyType({})
    if not isinstance(value, Mapping):
        raise FieldError(name, f"must be a mapping of package names to folders, got {value!r}")
    base = Path(base_dir) if base_dir is not None else Path.cwd()
    out = {}
    for k, v in value.items():
        if not isinstance(k, str) or not k or "/" in k:
            raise FieldError(name, f"has a bad package name {k!r} (the NAME of package://NAME/...)")
        if isinstance(v, os.PathLike):
            v = os.fspath(v)
        if not isinstance(v, str) or not v.strip():
            raise FieldError(f"{name}.{k}", f"must be a folder, got {v!r}")
        folder = Path(v) if Path(v).is_absolute() else base / v
        if not folder.is_dir():
            raise FieldError(f"{name}.{k}", f"is not a folder: {str(folder)!r}")
        out[k] = str(folder.resolve())
    return types.MappingProxyType(out)


def search_packages(packages=None) -> dict:
    """The package map a model is read with: the PyPI robot descriptions that are
    installed (:func:`ikswitch.models.installed_packages`), then ``packages`` over them."""
    from ..models import installed_packages

    return {**installed_packages(), **dict(packages or {})}


def _parse_joint_positions(value: Any, name: str = "joint_positions"):
    if value is None:
        return None
    if not isinstance(value, Mapping):
        raise FieldError(name, f"must be a mapping of joint names to positions, got {value!r}")
    out = {}
    for k, v in value.items():
        if not isinstance(k, str):
            raise FieldError(name, f"has a non-string joint name {k!r}")
        out[k] = _parse_number(v, f"{name}.{k}")
    return types.MappingProxyType(out)


def _folder_ref(folder: str, relative_to) -> str:
    """A package folder as written into a task file: relative to ``relative_to`` when inside it."""
    if relative_to is not None:
        try:
            return Path(folder).resolve().relative_to(Path(relative_to).resolve()).as_posix() or "."
        except ValueError:
            pass
    return str(folder)


def _pose_dict(T: np.ndarray) -> dict:
    return {"R": [[float(v) for v in row] for row in T[:3, :3]], "p": [float(v) for v in T[:3, 3]]}


def _plain(m):
    return None if m is None else dict(m)


def _check_keys(d: Any, name: str, required: Sequence[str], optional: Sequence[str] = ()) -> None:
    if not isinstance(d, Mapping):
        raise FieldError(name, f"must be a mapping with keys {', '.join(required)}, got {d!r}")
    for k in required:
        if k not in d:
            raise FieldError(f"{name}.{k}" if name else k, "is missing")
    unknown = sorted(str(k) for k in set(d) - set(required) - set(optional))
    if unknown:
        where = f"{name}.{unknown[0]}" if name else unknown[0]
        raise FieldError(where, f"is not a known field (known: {', '.join(list(required) + list(optional))})")


def parse_params(value) -> Mapping:
    """A task's ``params``: every name declared in the registry
    (:data:`ikswitch.parameters.PARAMETERS`), every value of its type and in its
    range; a read-only mapping. ``max_regrasps`` is a task field, not a parameter."""
    if value is None:
        value = {}
    if not isinstance(value, Mapping):
        raise FieldError("params", f"must be a mapping of parameter names to values, got {value!r}")
    out = {}
    for k, v in value.items():
        if not isinstance(k, str):
            raise FieldError("params", f"has a non-string key {k!r}")
        where = f"params.{k}"
        declared = PARAMETERS.get(k)
        if k == "max_regrasps":
            raise FieldError(where, "is the task's own field max_regrasps, not one of its params")
        if declared is None:
            raise FieldError(where, unknown_message(k))
        problem = declared.problem(v)
        if problem:
            raise FieldError(where, problem)
        v = declared.type(v.item() if isinstance(v, np.generic) else v)
        out[k] = v
    return types.MappingProxyType(out)


# ---------------------------------------------------------------------------
# Whole tasks.
# ---------------------------------------------------------------------------

def task_to_dict(task, relative_to=None) -> dict:
    """A task's fields as plain lists, floats and strings (YAML/JSON). URDFs are
    written as ``package://ikswitch/urdf/...`` when bundled, else relative to
    ``relative_to`` when inside it, else absolute."""
    d = {"name": task.name}
    if task.description:
        d["description"] = task.description
    d["arms"] = [a.to_dict(relative_to) for a in task.arms]
    d["object"] = task.object.to_dict(relative_to)
    d["environment"] = [e.to_dict(relative_to) for e in task.environment]
    d["supports"] = [s.to_dict(relative_to) for s in task.supports]
    d["grasps"] = [_pose_dict(G) for G in task.grasps]
    if not task.start_q_chosen:   # a chosen start_q is not written: it is chosen again on reading
        d["start_q"] = [[float(v) for v in q] for q in task.start_q]
    d["start_pose"] = _pose_dict(task.start_pose)
    d["goal_pose"] = _pose_dict(task.goal_pose)
    if task.goal_q_chosen:
        d["goal_q"] = "best"
    elif task.goal_q is not None:
        d["goal_q"] = [[float(v) for v in q] for q in task.goal_q]
    d["sampling_box"] = task.sampling_box.to_dict()
    d["max_regrasps"] = task.max_regrasps
    d["params"] = {k: list(v) if isinstance(v, tuple) else v for k, v in task.params.items()}
    if task.packages:
        d["packages"] = {k: _folder_ref(v, relative_to) for k, v in task.packages.items()}
    return d


def task_from_dict(cls, d: Mapping, base_dir=None, name: str | None = None):
    """A ``cls`` (:class:`~ikswitch.tasks.Task`) from a dict as :func:`task_to_dict`
    writes it (or as read from YAML): the fields checked, the parts read with
    their own ``from_dict``. Relative URDF paths are relative to ``base_dir``;
    ``name`` labels error messages when the dict has no name."""
    # The parts are the model's classes (ikswitch.tasks.task imports this module).
    from .task import ArmSpec, EnvironmentSpec, ObjectSpec, SupportSurface

    label = d.get("name") if isinstance(d, Mapping) and isinstance(d.get("name"), str) else (name or "<unnamed>")

    def fail(field_name, problem):
        raise ValueError(f"task {label!r}: field {field_name!r} {problem}") from None

    if not isinstance(d, Mapping):
        raise ValueError(f"task {label!r}: a task must be a mapping of fields, got {type(d).__name__}")
    for k in REQUIRED:
        if k not in d:
            fail(k, "is missing")
    unknown = sorted(str(k) for k in set(d) - set(REQUIRED) - set(OPTIONAL))
    if unknown:
        fail(unknown[0], f"is not a task field (fields: {', '.join(REQUIRED + OPTIONAL)})")
    kw = dict(d)
    try:
        packages = _parse_packages(d.get("packages"), base_dir)
    except FieldError as e:
        fail(e.field, e.problem)
    kw["packages"] = packages
    read = _PartReader(d, base_dir, packages, fail)
    kw["arms"] = read.parts("arms", ArmSpec)
    kw["object"] = read.part("object", ObjectSpec)
    kw["environment"] = read.parts("environment", EnvironmentSpec)
    kw["supports"] = read.parts("supports", SupportSurface)
    if "name" not in d or d["name"] is None:
        kw["name"] = label
    if kw.get("description") is None:
        kw.pop("description", None)
    return cls(**kw)


class _PartReader:
    """Reads the parts of a task dict, a bad one failing with its dotted field name."""

    def __init__(self, d, base_dir, packages, fail):
        self.d, self.base_dir, self.packages, self.fail = d, base_dir, packages, fail

    def _read(self, part_cls, value, where):
        extra = {"packages": self.packages} if part_cls.__name__ in MODEL_PARTS else {}
        try:
            return part_cls.from_dict(value, self.base_dir, **extra)
        except FieldError as e:
            self.fail(f"{where}.{e.field}" if e.field else where, e.problem)

    def part(self, key, part_cls):
        return self._read(part_cls, self.d.get(key), key)

    def parts(self, key, part_cls):
        value = self.d.get(key)
        if value is None:
            value = ()     # an empty YAML entry
        if isinstance(value, (str, bytes, Mapping)) or not isinstance(value, Sequence):
            self.fail(key, f"must be a list, got {value!r}")
        return [self._read(part_cls, v, f"{key}[{i}]") for i, v in enumerate(value)]


def load_yaml(path) -> dict:
    """The raw dict of a YAML task file."""
    import yaml

    path = Path(path)
    try:
        text = path.read_text()
    except OSError as e:
        raise ValueError(f"cannot read task file {str(path)!r}: {e.strerror or e}") from None
    try:
        d = yaml.safe_load(text)
    except yaml.YAMLError as e:
        raise ValueError(f"task file {str(path)!r} is not valid YAML: {e}") from None
    if not isinstance(d, dict):
        raise ValueError(f"task file {str(path)!r} must hold a mapping of task fields, got {type(d).__name__}")
    return d


def save_task(task, path) -> None:
    """Write ``task`` as YAML (URDFs relative to the file's folder when inside it)."""
    import yaml

    path = Path(path)
    text = yaml.safe_dump(task_to_dict(task, relative_to=path.parent), sort_keys=False, default_flow_style=None,
                          width=120)
    path.write_text(f"# ikswitch task {task.name!r}\n" + text)
