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
from typing import Any

import numpy as np

from . import _core
from .parameters import CORE_PARAMETERS, PARAMETERS, keyword_list
from .paths import GlobalPath
from .plan_format import Plan
from .tasks import Task
from .timing.parameters import TIMING_PARAMETERS

__all__ = ["plan", "PlanResult", "FROM_TASK", "PLANNERS", "PLAN_KEYWORDS", "system_of", "goal_configurations"]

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
# check, and the clearance kept between arms, object and environment (with the
# planner's margin above it, which configures the same collision world). They are
# read from the task only (task.replace(params=...) changes them), so that
# validate(task, plan) judges a plan under the physics it was planned for.
PHYSICAL_PARAMS = ("max_grip_force", "finger_friction", "clearance", "clearance_margin")


@dataclass
class PlanResult:
    """What :func:`plan` returns: the outcome of one planning call.

    A failed run is a result too (``success`` False, ``status`` saying why), so
    that benchmarks count failures rather than catch exceptions.
    """

    #: Whether a plan (or, with ``plan_regrasps=False`` or an untimed OMPL peer, a
    #: global path) was found within the timeout.
    success: bool
    #: ``"solved"``, or why not (``"timeout"``, ``"timing failed: ..."``, an invalid goal, ...).
    status: str
    #: Figures of the run: ``total_time``, ``global_time`` (stage 1),
    #: ``regrasp_time`` (stage 2: planning the IK switches), ``postprocess_time``,
    #: ``timing_time`` (all in seconds),
    #: ``iterations``, tree sizes, ``regrasps`` (the number of IK switches in the
    #: path), ``stage2_failures``; ``duration`` (s of motion) when a plan was timed.
    #: The keys are those of the C++ planner and of the benchmark records (a file
    #: format): ``regrasp`` in a key counts IK switches.
    stats: dict
    #: The stage-1 global path: closed-chain transfers separated by IK switches
    #: (None on failure and for HPP, which returns a plan only).
    global_path: GlobalPath | None
    #: The planner that ran (one of :data:`PLANNERS`).
    planner: str
    #: The task's name.
    task: str
    #: The seed it ran with.
    seed: int
    #: The parameters it ran with: the task's, overridden by the call's keywords
    #: (an OMPL peer's: its whole configuration).
    params: dict = field(default_factory=dict)
    #: The complete timed plan (format v2), which :func:`ikswitch.validate` checks
    #: and :func:`ikswitch.execute` runs; None on failure or with ``plan_regrasps=False``.
    plan: Plan | None = None

    def summary(self) -> str:
        """One line: the outcome, the time, the IK switches and the plan's size."""
        s = self.stats
        line = (f"{self.task}: {self.planner} seed {self.seed}: {'SUCCESS' if self.success else 'FAILURE'} "
                f"in {s.get('total_time', 0.0):.3f} s")
        if self.success:
            line += f", {s.get('regrasps', 0)} IK switch(es)"
            if self.plan is not None:
                line += f", {len(self.plan.segments)} segments, {self.plan.duration:.1f} s of motion"
                if s.get("global_time") is not None:   # a planner with two stages
                    line += (f" (stage 1 {s.get('global_time', 0):.3f} s, "
                             f"stage 2 {s.get('regrasp_time') or 0:.3f} s)")
        else:
            line += f" ({self.status})"
        return line

    def to_dict(self) -> dict:
        """Plain lists, numbers and strings (JSON), the plan and path by their own ``to_dict``."""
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
        clearance=planning_clearance(task), self_clearance=self_clearance_of(task))
    object.__setattr__(task, "_ikswitch_system", system)  # tasks are immutable: cache it
    return system


def clearance_of(task) -> float:
    """The clearance (m) the planner keeps: the task's ``clearance`` parameter, or
    its declared default (:data:`ikswitch.parameters.PARAMETERS`)."""
    p = PARAMETERS["clearance"]
    return p.check((task.params or {}).get("clearance", p.default))


def planning_clearance(task) -> float:
    """The clearance (m) the planner's collision world checks its states with: the
    task's clearance plus its ``clearance_margin`` (see
    :mod:`ikswitch.timing.parameters`), so that the clearance holds between them."""
    p = PARAMETERS["clearance_margin"]
    return clearance_of(task) + p.check((task.params or {}).get("clearance_margin", p.default))


#: m: the distance the planner keeps between two links of one arm at its checked
#: states (they must not touch; the validator checks them for contact). Chosen from
#: measurements: with none, ``ur5_bar`` seed 44 touched its forearm to its wrist
#: between two checked states, 0.0006 mm deep (one of 250 plans of the five cells);
#: with 0.01 mm its plans validate. The clearance margin's 0.5 mm made ``ur5_trio``,
#: whose task passes close to that forearm-wrist contact, 1.6 times slower (50
#: seeds at its IK-switch limit: 1.02 -> 1.68 s mean; 1.05 s at 0.01 mm).
SELF_CLEARANCE = 1e-5


def self_clearance_of(task) -> float:
    """The distance (m) the planner keeps between two links of one arm at its checked
    states: :data:`SELF_CLEARANCE` (the same for every task)."""
    return SELF_CLEARANCE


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


#: The registry's parameters :func:`plan` takes as keywords, in the registry's
#: order: all but ``max_regrasps`` (a keyword of its own) and the hardware's
#: :data:`PHYSICAL_PARAMS` (the task's). ``tests/python/test_api.py`` keeps
#: :func:`plan`'s signature equal to this list.
PLAN_KEYWORDS = tuple(name for name in PARAMETERS if name != "max_regrasps" and name not in PHYSICAL_PARAMS)


class _FromTask:
    """The default of :func:`plan`'s parameter keywords: not given, so the task's
    ``params`` decide, else the registry's default (None is a value, and an error)."""

    def __repr__(self) -> str:
        return "FROM_TASK"


#: The default of :func:`plan`'s parameter keywords (see :class:`_FromTask`).
FROM_TASK: Any = _FromTask()


def plan(task: Task, *, seed: int = 1, timeout: float = 10.0, max_regrasps: int | None = None,
         planner: str = "ikswitch",
         range: float = FROM_TASK, nearest_k: int = FROM_TASK, goal_configs: int = FROM_TASK,
         keep_partial: bool = FROM_TASK, regrasp_penalty: float = FROM_TASK,
         blacklist_radius: float = FROM_TASK, stage1_share: float = FROM_TASK,
         plan_regrasps: bool = FROM_TASK, rotation_weight: float = FROM_TASK,
         velocity_scale: float = FROM_TASK, check_period: float = FROM_TASK,
         max_object_speed: float = FROM_TASK, max_object_angular_speed: float = FROM_TASK,
         max_step_translation: float = FROM_TASK, max_step_rotation: float = FROM_TASK,
         diff_ik_iterations: int = FROM_TASK, diff_ik_tolerance_sq: float = FROM_TASK,
         limit_margin: float = FROM_TASK, regrasp_backoff: float = FROM_TASK,
         placement_tries: int = FROM_TASK, candidates_per_try: int = FROM_TASK,
         switch_family_failures: int = FROM_TASK, switch_family_tolerance: float = FROM_TASK,
         placement_features: int = FROM_TASK,
         placement_perturbation: float = FROM_TASK, retreat_distance: float = FROM_TASK,
         transit_timeout: float = FROM_TASK, statics_safety_factor: float = FROM_TASK,
         shortcut_attempts: int = FROM_TASK,
         velocity_scaling: float = FROM_TASK, acceleration_scaling: float = FROM_TASK,
         object_speed_limit: float = FROM_TASK, object_angular_speed_limit: float = FROM_TASK,
         gripper_time: float = FROM_TASK, gripper_settle_time: float = FROM_TASK,
         **peer_options: Any) -> PlanResult:
    # The docstring is _PLAN_DOC with the registry's list of keywords (set below).
    # The keywords given (FROM_TASK: the task's value, else the registry's default).
    given = {name: value for name, value in locals().items() if name in PLAN_KEYWORDS and value is not FROM_TASK}
    if planner not in PLANNERS:
        raise ValueError(f"unknown planner {planner!r}; choose one of {', '.join(PLANNERS)}")
    _check_number("timeout", timeout)
    if isinstance(seed, bool) or not isinstance(seed, (int, np.integer)) or seed < 0:
        raise ValueError(f"seed must be a non-negative integer, got {seed!r}")
    # The C++ planner (or the peer) checks every name and value; an unknown one is an error naming it.
    params = {**given, **peer_options}
    _refuse_physical(params)
    timing_overrides = _timing_overrides(task, planner, params)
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
    if planner == "ikswitch":
        raw, merged = _run_ikswitch(task, int(seed), float(timeout), int(max_regrasps), params)
    else:
        raw, merged = _run_ompl(task, planner, int(seed), float(timeout), params)
    success, status, stats = bool(raw["success"]), raw["status"], dict(raw["stats"])
    gp = GlobalPath.from_dict(raw["global_path"]) if success else None
    full = None
    if success and raw.get("plan") is not None:
        full, why = _time(task, raw["plan"], timing_overrides, stats)
        if full is None:
            success, status, gp = False, why, None
    merged.update(timing_overrides)
    return PlanResult(success=success, status=status, stats=stats, global_path=gp,
                      planner=planner, task=task.name, seed=int(seed), params=merged, plan=full)


_PLAN_DOC = """Plans ``task`` (a :class:`~ikswitch.tasks.Task`): returns a :class:`PlanResult`.

A planning failure is a result with ``success = False`` and a ``status``
saying why; bad input (an unknown parameter, a value out of its range, a
negative timeout) raises ``ValueError`` (``ikswitch.InvalidInputError`` from
the C++ checks) naming it. The same seed gives the same plan.

``seed``: the planner's random seed (a non-negative integer).

``timeout`` (s): bounds the whole call: the search, then the timing of its
plan (the search stops :data:`TIMING_RESERVE` before it).

``max_regrasps``: the largest number of IK switches in the plan (the task
file's field and the CLI's ``--max-regrasps`` keep this name; it counts IK
switches, not grasp segments); default: the task's.

``planner``: one of :data:`PLANNERS`: ``"ikswitch"`` (the IK-switch planner),
``"ompl"``, ``"ompl-projected"``, ``"ompl-tuned"`` (the OMPL peer,
:mod:`ikswitch.peers.ompl`) or ``"hpp"`` (HPP, :mod:`ikswitch.peers.hpp`).

The planner and timing parameters (:data:`ikswitch.parameters.PARAMETERS`);
each one not given (:data:`FROM_TASK`) is the task's ``params``, else the
registry's default shown.
A timing parameter where nothing is timed is an error too
(``plan_regrasps=False`` returns a global path only; so does an OMPL peer with
``time_parameterize=False``). The task's hardware parameters
(:data:`PHYSICAL_PARAMS`) are not keywords: ``validate`` judges a plan under
the physics of its task.

{parameters}

``peer_options``: an OMPL peer's or HPP's own options (``space``,
``algorithm``, ``time_parameterize``, ``query_class``, ...; see
:mod:`ikswitch.peers.ompl` and :mod:`ikswitch.peers.hpp`); with the IK-switch
planner any other keyword is an error naming it.
"""

plan.__doc__ = _PLAN_DOC.format(parameters=keyword_list(PLAN_KEYWORDS))


def _refuse_physical(params: dict) -> None:
    for name in PHYSICAL_PARAMS:
        if name in params:
            what = ("configures the task's collision world (built once per task)" if name == "clearance_margin"
                    else "describes the hardware, not the planner")
            raise _core.InvalidInputError(
                f"planner parameter {name!r} {what}: set it in the task "
                f"(task.replace(params={{..., {name!r}: value}}) or the task file's params) so that "
                f"validate() checks the plan under the same physics")


def _timing_overrides(task, planner: str, params: dict) -> dict:
    """The timing keywords, checked and taken out of ``params``; a timing keyword of
    a call that times nothing would do nothing: an error."""
    overrides = {}
    for name in TIMING_PARAMETERS:
        if name in params:
            overrides[name] = PARAMETERS[name].check(params.pop(name))
    if overrides:
        name = next(iter(overrides))
        if planner.startswith("ompl") and params.get("time_parameterize", True) is False:
            raise _core.InvalidInputError(
                f"planner parameter {name!r} times a complete plan, and with time_parameterize=False the {planner} "
                f"planner returns a global path only (no plan to time)")
        plans = params.get("plan_regrasps", (task.params or {}).get("plan_regrasps", True))
        if not plans:
            raise _core.InvalidInputError(
                f"planner parameter {name!r} times a complete plan, and with plan_regrasps=False the planner "
                f"returns a global path only (no plan to time)")
    return overrides


def _run_ikswitch(task, seed: int, timeout: float, max_regrasps: int, params: dict) -> tuple:
    """The C++ IK-switch planner's raw result, and the parameters it ran with."""
    system = system_of(task)
    merged = {k: v for k, v in (task.params or {}).items() if k in CORE_PARAMETERS}
    merged.update(params)
    # A designated goal configuration roots the goal tree; else the C++ planner takes the pose's IK combinations.
    designated = {} if task.goal_q is None else {"goal_q": goal_configurations(task)}
    # The search leaves the timing stage its share of the timeout (see TIMING_RESERVE).
    search = timeout - min(TIMING_RESERVE, 0.25 * timeout)
    raw = _core.plan_ikswitch(system, [np.asarray(q) for q in task.start_q], np.asarray(task.start_pose),
                              np.asarray(task.goal_pose), np.asarray(task.sampling_box.lower),
                              np.asarray(task.sampling_box.upper), timeout=search, seed=seed,
                              max_regrasps=max_regrasps, **merged, **designated)
    return raw, merged


def _run_ompl(task, planner: str, seed: int, timeout: float, params: dict) -> tuple:
    """The OMPL peer's raw result, and the configuration it ran with."""
    from .peers.ompl import configuration_for

    system = system_of(task)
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
        raw = _core.plan_constrained(system, [np.asarray(q) for q in task.start_q], np.asarray(task.start_pose),
                                     goals, np.asarray(task.goal_pose), timeout=timeout, seed=seed, **merged)
        raw["stats"]["configuration"] = f"{label}: {raw['configuration']}"
    if n_goals is not None:
        merged["goal_configs"] = n_goals
    return raw, merged


def _time(task, geometric: dict, overrides: dict, stats: dict) -> tuple:
    """``(timed plan, None)`` of a geometric plan, ``(None, why)`` when the timing
    fails; ``stats`` gains the timing's time and the plan's duration."""
    from .timing import TimingError, time_plan, timing_parameters

    try:
        full = time_plan(task, geometric, timing_parameters(task.params, overrides), stats=stats)
    except TimingError as e:
        stats["timing_time"] = 0.0
        return None, f"timing failed: {e}"
    stats["timing_time"] = full.stats["timing_time"]
    stats["total_time"] += stats["timing_time"]
    stats["duration"] = full.duration
    full.stats.update(total_time=stats["total_time"])
    return full, None
