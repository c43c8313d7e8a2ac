"""The parameters of the timing stage and the collision clearance, declared once
each (name, type, default, range, unit and what it does) in :data:`DECLARED`; the
registry :data:`ikswitch.parameters.PARAMETERS` holds them beside the C++
planner's, so that a task file, :func:`ikswitch.planner.plan`, the CLI and the
README read them the same way.

Timing (:mod:`ikswitch.timing`):

* ``velocity_scaling``, ``acceleration_scaling`` (0 < s <= 1, as MoveIt's
  ``max_velocity_scaling_factor`` / ``max_acceleration_scaling_factor``): every
  joint stays within s times its velocity / acceleration limit. Defaults 0.5
  and 0.3: two arms squeezing one object form a stiff closed chain, whose
  internal force grows with the arms' tracking error, which grows with speed
  and acceleration; a lab runs such a plan well below the arms' ratings (the
  VS060's accelerations are 17-34 rad/s^2: at 0.3, 5-10 rad/s^2).
* ``object_speed_limit`` (m/s, default 0.25) and ``object_angular_speed_limit``
  (rad/s, default 0.5): the object's frame origin and its rotation in a
  closed-chain transfer, the speeds the tracker of the paper's setup used
  (0.5 m/s and 1 rad/s at velocity_scale 0.5).

Gripper segments (release and grasp):

* ``gripper_time`` (s, default 0.5): the gripper opens or closes in this time
  (a 2F-85 class gripper closes its 85 mm stroke in about 0.6 s at full speed,
  the 55 mm onto the reference objects' bars in about 0.4 s).
* ``gripper_settle_time`` (s, default 0.2): rest after the gripper has opened
  or closed, before the next motion (the grip force builds up, the object
  settles on its support).
* the grip force is the task's ``max_grip_force`` (N): the force the gripper
  closes with is the bound the static-equilibrium check allows (a parallel
  grip's squeeze is an internal force, so squeezing with the bound holds
  whatever a smaller squeeze holds).

Collision clearance (the planner's collision world):

* ``clearance`` (m, default 0.003): every pair of bodies of different
  groups (two arms, an arm and the object, an arm or the object and the
  environment) stays at least this far apart; the object touches only the
  support it is placed on, from the last ``clearance`` + 1 mm of its descent
  to its lift-off. Links of one arm must not touch (the validator checks them
  for contact).
* ``clearance_margin`` (m, default 0.0005): the planner checks with
  ``clearance`` + ``clearance_margin``. Its motions (tracking and descent steps,
  retreats, transit lines) are checked as motions, not only at their states:
  conservative advancement with bounds of how far each body moves on the straight
  joint-space line between two states (``CollisionWorld::motionInCollision``), so
  that line keeps the checked clearance everywhere (links of one arm, which only
  must not touch, are checked at the states: ``ikswitch.planner.SELF_CLEARANCE``,
  0.01 mm). The margin covers what the timed trajectory does beside those lines:
  its spline through the waypoints and the followers re-solved on the leader's
  chain leave them by micrometres. The validator checks ``clearance`` alone on
  its dense time grid and decides.
"""

from __future__ import annotations

import math
import numbers
from dataclasses import dataclass
from typing import Mapping

__all__ = ["DECLARED", "TIMING_PARAMETERS", "TimingParameters", "timing_parameters"]

_INF = math.inf


def _entry(name, stage, default, lower, upper, lower_open, unit, doc):
    return {"name": name, "type": "float", "stage": stage, "default": default, "lower": lower, "upper": upper,
            "lower_open": lower_open, "unit": unit, "doc": doc}


#: The declarations, in the registry's entry layout (as ``_core.planner_parameters()``).
DECLARED = (
    _entry("velocity_scaling", "timing", 0.5, 0.0, 1.0, True, "",
           "fraction of every joint velocity limit the timed plan may use (MoveIt's velocity scaling)"),
    _entry("acceleration_scaling", "timing", 0.3, 0.0, 1.0, True, "",
           "fraction of every joint acceleration limit the timed plan may use (MoveIt's acceleration scaling)"),
    _entry("object_speed_limit", "timing", 0.25, 0.0, 10.0, True, "m/s",
           "largest speed of the object frame's origin in a closed-chain transfer"),
    _entry("object_angular_speed_limit", "timing", 0.5, 0.0, 20.0, True, "rad/s",
           "largest angular speed of the object in a closed-chain transfer"),
    _entry("gripper_time", "timing", 0.5, 0.0, 10.0, True, "s", "time the gripper takes to open or to close"),
    _entry("gripper_settle_time", "timing", 0.2, 0.0, 10.0, False, "s",
           "rest after the gripper has opened or closed, before the next motion"),
    _entry("clearance", "collision", 0.003, 0.0, 0.1, False, "m",
           "least distance between arms, object and environment; only a placed object may touch its support "
           "(hardware)"),
    _entry("clearance_margin", "collision", 0.0005, 0.0, 0.01, False, "m",
           "distance the planner keeps above the clearance on the motions it checks, for the timed trajectory's "
           "departure from them (the validator checks the clearance alone, on its dense grid)"),
)

#: The parameters :func:`ikswitch.timing.time_plan` reads (the rest configure the planner).
TIMING_PARAMETERS = tuple(d["name"] for d in DECLARED if d["stage"] == "timing")

DEFAULT_MAX_GRIP_FORCE = 100.0   # N: the planner's default bound (SwitchOptions::max_grip_force)


def _default(name):
    return next(d["default"] for d in DECLARED if d["name"] == name)


@dataclass(frozen=True)
class TimingParameters:
    """The resolved timing parameters (see the module docstring)."""

    velocity_scaling: float = _default("velocity_scaling")
    acceleration_scaling: float = _default("acceleration_scaling")
    object_speed_limit: float = _default("object_speed_limit")
    object_angular_speed_limit: float = _default("object_angular_speed_limit")
    gripper_time: float = _default("gripper_time")
    gripper_settle_time: float = _default("gripper_settle_time")
    grip_force: float = DEFAULT_MAX_GRIP_FORCE

    def __post_init__(self):
        from ..parameters import PARAMETERS

        for name in TIMING_PARAMETERS:
            object.__setattr__(self, name, PARAMETERS[name].check(getattr(self, name)))
        if isinstance(self.grip_force, bool) or not isinstance(self.grip_force, numbers.Real) or not (
                math.isfinite(self.grip_force) and self.grip_force > 0):
            raise ValueError(f"the grip force (the task's max_grip_force) must be a positive number of newtons, "
                             f"got {self.grip_force!r}")
        object.__setattr__(self, "grip_force", float(self.grip_force))

    def to_dict(self) -> dict:
        return {name: getattr(self, name) for name in TIMING_PARAMETERS + ("grip_force",)}


def timing_parameters(task_params: Mapping | None = None, overrides: Mapping | None = None) -> TimingParameters:
    """The timing parameters of a task's ``params`` with ``overrides`` (e.g. the
    keywords of :func:`ikswitch.planner.plan`) on top; the rest of either is ignored."""
    merged = dict(task_params or {})
    merged.update(overrides or {})
    kw = {name: merged[name] for name in TIMING_PARAMETERS if name in merged}
    return TimingParameters(grip_force=merged.get("max_grip_force", DEFAULT_MAX_GRIP_FORCE), **kw)
