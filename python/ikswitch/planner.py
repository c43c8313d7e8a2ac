"""Planning entry point: :func:`plan` runs the IK-switch planner (or the OMPL
constrained baseline) on a :class:`~ikswitch.tasks.Task`.

The pipeline: the C++ planner (stage 1 and stage 2, with shortcuts) returns a
geometric plan; :func:`ikswitch.timing.time_plan` times it (its time is part of
``stats["total_time"]``, as ``stats["timing_time"]``).

The C++ planner releases the GIL while it runs; Ctrl-C stops it within a few
tens of milliseconds (KeyboardInterrupt). A planning failure is a result with
``success = False`` and a ``status`` saying why, not an exception; bad input
(an unknown parameter, a negative timeout) raises ValueError.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from . import _core
from .parameters import CORE_PARAMETERS, PARAMETERS
from .paths import GlobalPath
from .timing.parameters import TIMING_PARAMETERS

__all__ = ["plan", "PlanResult", "PLANNERS", "system_of", "goal_configurations"]

# The OMPL peer under three names (ikswitch.peers.ompl): any configuration (stock
# OMPL by default), the project's baseline, and the sweep's best per query class;
# "hpp": HPP's manipulation planner, an optional peer (ikswitch.peers.hpp; pip
# install 'ikswitch[peers]').
PLANNERS = ("ikswitch", "ompl", "ompl-projected", "ompl-tuned", "hpp")

#: s: the IK-switch planner's search stops this much (at most a quarter of the
#: timeout) before the timeout, so that the timing of a plan found at the last
#: moment (tens of milliseconds for the reference tasks) ends near the timeout
#: rather than past it.
TIMING_RESERVE = 0.05

# Task parameters that describe the hardware and the cell, not the search: the
# grip-force bound and the finger friction of the grasps in the static-equilibrium
# check, and the clearance kept between arms, object and environment. They are
# read from the task only (task.replace(params=...) changes them), so that
# validate(task, plan) judges a plan under the physics it was planned for.
PHYSICAL_PARAMS = ("max_grip_force", "finger_friction", "clearance")


@dataclass
class PlanResult:
    """What :func:`plan` returns.

    ``success``, ``status`` ("solved" or why not), ``stats`` (``total_time``,
    ``global_time``, ``regrasp_time``, ``postprocess_time`` in seconds,
    ``iterations``, tree sizes, ``regrasps``, ``stage2_failures``), the stage-1
    ``global_path`` (closed-chain transfers separated by IK-switch requests) and
    the complete timed ``plan`` (:class:`ikswitch.Plan`; None on failure or with
    ``plan_regrasps=False``).
    """

    success: bool
    status: str
    stats: dict
    global_path: GlobalPath | None
    planner: str
    task: str
    seed: int
    params: dict = field(default_factory=dict)
    plan: object = None

    def summary(self) -> str:
        s = self.stats
        line = (f"{self.task}: {self.planner} seed {self.seed}: {'SUCCESS' if self.success else 'FAILURE'} "
                f"in {s.get('total_time', 0.0):.3f} s")
        if self.success:
            line += f", {s.get('regrasps', 0)} regrasp(s)"
            if self.plan is not None:
                line += f", {len(self.plan.segments)} segments, {self.plan.duration:.1f} s of motion"
                if s.get("global_time") is not None:   # a planner with two stages
                    line += (f" (stage 1 {s.get('global_time', 0):.3f} s, "
                             f"stage 2 {s.get('regrasp_time') or 0:.3f} s)")
        else:
            line += f" ({self.status})"
        return line

    def to_dict(self) -> dict:
        return {"success": self.success, "status": self.status, "stats": dict(self.stats), "planner": self.planner,
                "task": self.task, "seed": self.seed, "params": dict(self.params),
                "global_path": self.global_path.to_dict() if self.global_path is not None else None,
                "plan": self.plan.to_dict() if self.plan is not None else None}


def system_of(task) -> _core.ClosedChainSystem:
    """The C++ closed-chain system of a task (built once per task object)."""
    cached = getattr(task, "_ikswitch_system", None)
    if cached is not None:
        return cached
    arms = task.make_arms()
    obj = task.object
    system = _core.ClosedChainSystem(
        arms, obj.make_body(), [np.asarray(G) for G in task.grasps],
        environment=[(e.make_body(), np.asarray(e.pose)) for e in task.environment],
        supports=[{"name": s.name, "pose": np.asarray(s.pose), "half_extents": np.asarray(s.half_extents),
                   "friction": float(s.friction)} for s in task.supports],
        arm_names=[a.name for a in task.arms],
        object_mass=None if obj.mass is None else float(obj.mass),
        object_com=None if obj.com is None else np.asarray(obj.com),
        clearance=clearance_of(task))
    object.__setattr__(task, "_ikswitch_system", system)  # tasks are immutable: cache it
    return system


def clearance_of(task) -> float:
    """The clearance (m) the planner keeps: the task's ``clearance`` parameter, or
    its declared default (:data:`ikswitch.parameters.PARAMETERS`)."""
    p = PARAMETERS["clearance"]
    return p.check((task.params or {}).get("clearance", p.default))


def goal_configurations(task) -> list:
    """The task's designated goal configuration (``task.goal_q``) when it has one,
    as a list of one. Otherwise the collision-free IK combinations at the goal pose, closest to the start in
    joint space first (the C++ ClosedChainSystem.ik_combinations): the goal
    configurations the IK-switch planner roots its goal tree with (the first
    ``goal_configs``), and the baseline's goals (all of them, unless its
    ``goal_configs`` says fewer). Computed once per task object
    (tasks are immutable) and returned as a new list of copies."""
    if task.goal_q is not None:
        return [[np.array(q) for q in task.goal_q]]
    cached = getattr(task, "_ikswitch_goal_configs", None)
    if cached is None:
        margin = (task.params or {}).get("limit_margin")
        kw = {} if margin is None else {"limit_margin": float(margin)}
        cached = system_of(task).ik_combinations(np.asarray(task.goal_pose),
                                                 [np.asarray(q) for q in task.start_q], **kw)
        object.__setattr__(task, "_ikswitch_goal_configs", cached)
    return [[q.copy() for q in qs] for qs in cached]


def _check_number(name, value, positive=True):
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not math.isfinite(value) or (
            positive and value <= 0):
        raise ValueError(f"{name} must be a positive number, got {value!r}")


def plan(task, seed: int = 1, timeout: float = 10.0, max_regrasps: int | None = None, planner: str = "ikswitch",
         **params) -> PlanResult:
    """Plans the task: returns a :class:`PlanResult`.

    ``timeout`` (s) bounds the whole call: the search, then the timing of its plan
    (:data:`TIMING_RESERVE`). ``max_regrasps`` defaults to the task's limit. ``params``
    override the task's planner parameters (:data:`ikswitch.parameters.PARAMETERS`:
    ``range``, ``nearest_k``, ``goal_configs``, ``velocity_scale``, ...) and timing
    parameters (``velocity_scaling``, ``acceleration_scaling``,
    ``object_speed_limit``, ...: the stage "timing" of the registry); an unknown
    one raises ValueError naming it.
    A timing parameter where nothing is timed is an error too (``plan_regrasps=False``
    returns a global path only; so does an OMPL peer with ``time_parameterize=False``).
    """
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}")
    _check_number("timeout", timeout)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    for name in PHYSICAL_PARAMS:
        if name in params:
            raise _core.InvalidInputError(
                f"planner parameter {name!r} describes the hardware, not the planner: set it in the task "
                f"(task.replace(params={{..., {name!r}: value}}) or the task file's params) so that "
                f"validate() checks the plan under the same physics")
    timing_overrides = {}
    for name in TIMING_PARAMETERS:
        if name in params:
            timing_overrides[name] = PARAMETERS[name].check(params.pop(name))
    if timing_overrides:
        # A timing parameter of a call that times nothing would do nothing: an error.
        name = next(iter(timing_overrides))
        if planner.startswith("ompl") and params.get("time_parameterize", True) is False:
            raise _core.InvalidInputError(
                f"planner parameter {name!r} times a complete plan, and with time_parameterize=False the {planner} "
                f"planner returns a global path only (no plan to time)")
        plans = params.get("plan_regrasps", (task.params or {}).get("plan_regrasps", True))
        if not plans:
            raise _core.InvalidInputError(
                f"planner parameter {name!r} times a complete plan, and with plan_regrasps=False the planner "
                f"returns a global path only (no plan to time)")
    if max_regrasps is None:
        max_regrasps = task.max_regrasps
    if isinstance(max_regrasps, bool) or not isinstance(max_regrasps, (int, np.integer)) or max_regrasps < 0:
        raise ValueError(f"max_regrasps must be a non-negative integer, got {max_regrasps!r}")
    if planner == "hpp":
        from .peers.hpp import plan_hpp
        from .timing import timing_parameters

        r = plan_hpp(task, seed=int(seed), timeout=float(timeout), max_regrasps=int(max_regrasps),
                     timing=timing_parameters(task.params, timing_overrides), **params)
        r.params.update(timing_overrides)
        return r
    system = system_of(task)
    start_q = [np.asarray(q) for q in task.start_q]
    start_pose = np.asarray(task.start_pose)
    goal_pose = np.asarray(task.goal_pose)

    if planner == "ikswitch":
        merged = {k: v for k, v in (task.params or {}).items() if k in CORE_PARAMETERS}
        merged.update(params)
        # A designated goal configuration roots the goal tree; else the C++ planner takes the pose's IK combinations.
        designated = {} if task.goal_q is None else {"goal_q": goal_configurations(task)}
        # The search leaves the timing stage its share of the timeout (see TIMING_RESERVE).
        search = float(timeout) - min(TIMING_RESERVE, 0.25 * float(timeout))
        raw = _core.plan_ikswitch(system, start_q, start_pose, goal_pose, np.asarray(task.sampling_box.lower),
                                  np.asarray(task.sampling_box.upper), timeout=search, seed=int(seed),
                                  max_regrasps=int(max_regrasps), **merged, **designated)
    else:
        from .peers.ompl import configuration_for

        merged, label = configuration_for(planner, task, params)
        # The path timed by the timing stage, as the IK-switch planner's plans, so that plan durations compare.
        merged.setdefault("time_parameterize", True)
        # The OMPL peer's goal: the designated goal configuration, else every
        # collision-free IK combination at the goal pose (OMPL GoalStates), or the
        # first goal_configs of them.
        n_goals = merged.pop("goal_configs", None)
        if n_goals is not None and (isinstance(n_goals, bool) or not isinstance(n_goals, (int, np.integer))
                                    or n_goals < 1):
            raise _core.InvalidInputError(f"planner parameter 'goal_configs' must be an integer >= 1, got {n_goals!r}")
        goals = goal_configurations(task)[:n_goals]
        if not goals:
            raw = {"success": False, "status": "invalid goal: no collision-free IK combination at the goal pose",
                   "stats": {"total_time": 0.0, "global_time": 0.0, "regrasp_time": 0.0, "regrasps": 0,
                             "stage2_failures": 0}, "global_path": None}
        else:
            raw = _core.plan_constrained(system, start_q, start_pose, goals, goal_pose, timeout=float(timeout),
                                         seed=int(seed), **merged)
            raw["stats"]["configuration"] = f"{label}: {raw['configuration']}"
        if n_goals is not None:
            merged["goal_configs"] = n_goals
    success, status, stats = bool(raw["success"]), raw["status"], dict(raw["stats"])
    gp = GlobalPath.from_dict(raw["global_path"]) if success else None
    full = None
    if success and raw.get("plan") is not None:
        from .timing import TimingError, time_plan, timing_parameters

        try:
            full = time_plan(task, raw["plan"], timing_parameters(task.params, timing_overrides), stats=stats)
        except TimingError as e:
            success, status, gp = False, f"timing failed: {e}", None
            stats["timing_time"] = 0.0
        else:
            stats["timing_time"] = full.stats["timing_time"]
            stats["total_time"] += stats["timing_time"]
            stats["duration"] = full.duration
            full.stats.update(total_time=stats["total_time"])
    merged.update(timing_overrides)
    return PlanResult(success=success, status=status, stats=stats, global_path=gp,
                      planner=planner, task=task.name, seed=int(seed), params=merged, plan=full)

