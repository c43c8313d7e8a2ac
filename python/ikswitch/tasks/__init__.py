"""Closed-chain manipulation tasks: the built-in reference tasks and task files.

::

    import ikswitch
    ikswitch.tasks.names()                        # ['chair', 'lshape']
    task = ikswitch.tasks.load("lshape")          # or the path of a YAML task file
    arms, world = task.make_arms(), task.make_world()
    task2 = task.replace(goal_pose=T, max_regrasps=2)
    task2.save("my_task.yaml")

A task file (YAML) holds the fields of :class:`Task`; see ``lshape.yaml`` and
``chair.yaml`` in this folder. URDF references are ``package://ikswitch/urdf/<file>``,
a bundled model name (``denso_vs060``) or a path relative to the YAML file. Poses are
``{R: [[..], [..], [..]], p: [x, y, z]}`` (rows of R), ``{rpy: [r, p, y], p: [..]}``
(URDF convention, radians) or a 4x4 list of rows; a rotation given with a few
decimals is snapped to the nearest rotation matrix (SVD).

The file format (reading and checking the fields, :class:`FieldError`) is
:mod:`ikswitch.tasks.task_file`; the model (:class:`Task`, its parts and what it
builds) is :mod:`ikswitch.tasks.task`.
"""

from __future__ import annotations

from pathlib import Path


from ..geometry import translation
from .task import ArmSpec, EnvironmentSpec, ObjectSpec, SamplingBox, SupportSurface, Task, best_ik_combination, \
    ik_combinations
from .task_file import FieldError, _parse_pose, load_yaml, resolve_urdf

__all__ = [
    "ArmSpec",
    "EnvironmentSpec",
    "FieldError",
    "ObjectSpec",
    "SamplingBox",
    "SupportSurface",
    "Task",
    "best_ik_combination",
    "builtin_path",
    "ik_combinations",
    "load",
    "load_yaml",
    "names",
    "resolve_urdf",
    "workcell_task",
]

_HERE = Path(__file__).resolve().parent


def names() -> list:
    """Names of the built-in tasks."""
    return sorted(p.stem for p in _HERE.glob("*.yaml"))


def builtin_path(name: str) -> Path:
    """The YAML file of a built-in task."""
    if name not in names():
        raise ValueError(f"no built-in task {name!r}; built-in tasks: {', '.join(names())}")
    return _HERE / f"{name}.yaml"


def load(name_or_path) -> Task:
    """A built-in task by name (see :func:`names`) or a task from a YAML file."""
    s = str(name_or_path)
    if s in names() and not Path(s).is_file():
        path = builtin_path(s)
    else:
        path = Path(s)
        if not path.is_file():
            raise ValueError(f"no built-in task or task file {s!r}; built-in tasks: {', '.join(names())}")
    return Task.from_dict(load_yaml(path), base_dir=path.resolve().parent, name=path.stem)


def workcell_task(name, object, grasps, start_pose, goal_pose, sampling_box, max_regrasps, start_q=None,
                  params=None, base_distance: float = 1.072, friction: float = 0.4, description: str = "") -> Task:
    """A task in the reference two-arm VS060 workcell (arms "left" at
    (0, -base_distance/2, 0) and "right" at (0, +base_distance/2, 0), facing +x;
    environment ``workcell.urdf``; support: the board top z = 0, x -0.75..0.95,
    y -1..1, with Coulomb ``friction``).

    ``object`` is a bundled model name, a URDF path or an :class:`ObjectSpec`;
    ``grasps`` one object -> TCP pose per arm (left, right). When ``start_q`` is
    None it is the collision-free IK combination at ``start_pose`` (object held
    by both arms) with the largest summed ``ik_score`` (as for every task
    without a ``start_q``).
    """
    arms = [ArmSpec("left", "denso_vs060", base_pose=translation(0.0, -base_distance / 2, 0.0)),
            ArmSpec("right", "denso_vs060", base_pose=translation(0.0, base_distance / 2, 0.0))]
    obj = object if isinstance(object, ObjectSpec) else ObjectSpec(object)
    environment = [EnvironmentSpec("workcell")]
    supports = [SupportSurface("board", translation(0.10, 0.0, 0.0), [0.85, 1.0], friction)]
    return Task(name=name, description=description, arms=arms, object=obj, environment=environment,
                supports=supports, grasps=list(grasps), start_q=None if start_q is None else list(start_q), start_pose=start_pose,
                goal_pose=goal_pose, sampling_box=sampling_box, max_regrasps=max_regrasps, params=params)
