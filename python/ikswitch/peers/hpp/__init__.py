"""HPP, the Humanoid Path Planner's manipulation planner, on an ikswitch task.

``plan(task, planner="hpp", seed=..., timeout=..., **hpp_params)`` (and
``ikswitch bench TASK --planner hpp``) model the task in HPP
(:mod:`.hpp_model`: the same arms, grippers at the TCPs, handles at the
task's grasps, the object's convex-hull faces as contact surfaces on the
task's supports, the same start and goal) and plan it with HPP's
ManipulationPlanner (M-RRT) or StatesPathFinder, with the task's collision
clearance as HPP's security margins (which only the StatesPathFinder can use
in pyhpp 9.0.2, see :mod:`.hpp_model`). What HPP returns is converted
into an ikswitch :class:`~ikswitch.plan_format.Plan` (:mod:`.convert`), which the
caller validates like any other plan.

HPP is an optional extra: ``pip install 'ikswitch[peers]'`` (hpp-python,
hpp-manipulation, hpp-manipulation-urdf and their cmeel wheels, about 0.9 GB).
Its libraries live in the wheels' ``cmeel.prefix/lib``, which the dynamic
loader must find through ``LD_LIBRARY_PATH`` before the process starts; so HPP
runs in a worker process (:mod:`.worker`) started with that variable set:
nothing to set by hand. The worker also keeps HPP's libraries (its own FCL,
Boost, Pinocchio) out of the process that holds ikswitch's C++ module, and a
run's memory is returned when it ends.

Seeds: the worker seeds libc's ``rand()`` (HPP's random source) with the
run's seed, so a seed gives the same search (up to HPP's timing: a run that
ends at its timeout ends where the clock stops it).
"""

from __future__ import annotations

import importlib.util
import json
import os
import subprocess
import sys
import tempfile
import time
from pathlib import Path

import numpy as np

from .hpp_model import DEFAULT_PARAMS, check_effective, check_params, resolve_algorithm

__all__ = ["EXTRA", "MissingExtraError", "DEFAULT_PARAMS", "IKSWITCH_GOAL_CONFIGS", "available", "check_params",
           "hpp_library_dir", "plan_hpp", "problem_spec", "worker_environment"]

#: The optional extra that installs HPP.
EXTRA = "peers"
#: The distributions of that extra (pyproject.toml lists them).
DISTRIBUTIONS = ("hpp-python", "hpp-manipulation", "hpp-manipulation-urdf")
#: How many goal configurations the IK-switch planner roots at a goal pose when the
#: task designates none (its ``goal_configs``, default 4: the collision-free IK
#: combinations at the goal pose closest to the start). HPP gets the same ones.
IKSWITCH_GOAL_CONFIGS = 4
#: The worker script (run by path, see :mod:`.worker`).
WORKER = Path(__file__).resolve().with_name("worker.py")


class MissingExtraError(ImportError):
    """HPP is not installed: the message names the extra that installs it."""


def _find_pyhpp():
    """The folder of the ``pyhpp`` package, or None (nothing is imported)."""
    try:
        spec = importlib.util.find_spec("pyhpp")
    except (ImportError, ValueError):
        return None
    if spec is None or not spec.submodule_search_locations:
        return None
    return Path(list(spec.submodule_search_locations)[0])


def hpp_library_dir() -> Path:
    """The ``cmeel.prefix/lib`` folder of the HPP wheels; raises
    :class:`MissingExtraError` naming the extra when HPP is not installed."""
    pkg = _find_pyhpp()
    missing = []
    if pkg is None:
        missing.append("pyhpp (hpp-python)")
    else:
        for sub, dist in (("manipulation", "hpp-manipulation, hpp-python"),
                          ("manipulation/urdf", "hpp-manipulation-urdf")):
            if not any((pkg / sub).glob("bindings*.so")):
                missing.append(f"pyhpp.{sub.replace('/', '.')} ({dist})")
    lib = None if pkg is None else pkg.parents[2]   # .../cmeel.prefix/lib/python3.X/site-packages/pyhpp
    if lib is not None and not missing and not any(lib.glob("libhpp-manipulation.so*")):
        missing.append(f"libhpp-manipulation.so in {lib}")
    if missing:
        raise MissingExtraError(
            f"the HPP peer planner needs the optional extra '{EXTRA}': pip install 'ikswitch[{EXTRA}]' "
            f"(or pip install {' '.join(DISTRIBUTIONS)}); not found: {', '.join(missing)}")
    return lib


def available() -> bool:
    """Whether HPP is installed (the extra ``peers``)."""
    try:
        hpp_library_dir()
        return True
    except MissingExtraError:
        return False


def worker_environment(base=None) -> dict:
    """The environment of the worker process: ``base`` (default this process's)
    with the HPP wheels' library folder first on ``LD_LIBRARY_PATH``."""
    env = dict(os.environ if base is None else base)
    lib = str(hpp_library_dir())
    old = env.get("LD_LIBRARY_PATH", "")
    env["LD_LIBRARY_PATH"] = lib + (os.pathsep + old if old else "")
    # The graph factory keeps constraint names in Python sets: with string hashing
    # randomised, the constraints of a state would be added in another order each run.
    env["PYTHONHASHSEED"] = "0"
    return env


def clearance_of(task) -> float:
    """The clearance (m) HPP keeps: the task's ``params["clearance"]``, else 0, as the
    validator holds the IK-switch planner's plans (format v1, made without one) to."""
    value = (task.params or {}).get("clearance", 0.0)
    if isinstance(value, bool) or not isinstance(value, (int, float)) or not 0 <= value < 0.1:
        raise ValueError(f"task parameter 'clearance' must be a number of metres in [0, 0.1), got {value!r}")
    return float(value)


def _goal_list(task, n: int) -> list:
    from ...planner import goal_configurations

    goals = goal_configurations(task)
    if task.goal_q is None:
        goals = goals[:n]
    return goals


def problem_spec(task, params: dict) -> dict:
    """The plain description of ``task`` the worker builds HPP's problem from."""
    arms = task.make_arms()
    n_goals = params.get("goal_configs") or int((task.params or {}).get("goal_configs", IKSWITCH_GOAL_CONFIGS))
    goals = _goal_list(task, n_goals)
    if not goals:
        raise ValueError("invalid goal: no collision-free IK combination at the goal pose")
    L = lambda a: np.asarray(a, dtype=float).tolist()  # noqa: E731
    return {
        "arms": [{"name": spec.name, "urdf": spec.urdf, "base_pose": L(spec.base_pose), "tip_link": spec.tip_link,
                  "joint_names": list(arm.joint_names)} for spec, arm in zip(task.arms, arms)],
        "object": {"urdf": task.object.urdf},
        "environment": [{"urdf": e.urdf, "pose": L(e.pose)} for e in task.environment],
        "supports": [{"name": s.name, "pose": L(s.pose), "half_extents": L(s.half_extents)} for s in task.supports],
        "grasps": [L(G) for G in task.grasps],
        "start": {"q": [L(q) for q in task.start_q], "pose": L(task.start_pose)},
        "goals": [{"q": [L(q) for q in qs], "pose": L(task.goal_pose)} for qs in goals],
        "sampling_box": {"lower": L(task.sampling_box.lower), "upper": L(task.sampling_box.upper)},
        # the pregrasp distance: the IK-switch planner's retreat before and after a transit
        "retreat_distance": float((task.params or {}).get("retreat_distance", 0.05)),
        "max_regrasps": None,
        "params": {k: v for k, v in params.items()},
    }


_ADDR_NO_RANDOMIZE = 0x0040000   # personality(2) flag: no address-space layout randomisation


_PR_SET_PDEATHSIG = 1


def _worker_preexec() -> None:
    """In the worker, before exec: turn address-space randomisation off (HPP keeps
    connected components and nodes in sets ordered by pointer, so with the
    addresses random a seed would not give the same search twice), and have the
    worker killed when its parent dies (an interrupted benchmark leaves no HPP
    search running)."""
    import ctypes
    import signal

    libc = ctypes.CDLL(None, use_errno=True)
    current = libc.personality(ctypes.c_ulong(0xFFFFFFFF))   # 0xffffffff queries the persona
    if current != -1:
        libc.personality(ctypes.c_ulong(current | _ADDR_NO_RANDOMIZE))
    libc.prctl(_PR_SET_PDEATHSIG, signal.SIGKILL)


def run_worker(request: dict, timeout: float) -> dict:
    """Runs the worker on ``request``; returns its answer. A worker that dies or
    overruns ``timeout`` seconds (wall clock) is an error answer."""
    env = worker_environment()
    with tempfile.TemporaryDirectory(prefix="ikswitch-hpp-") as tmp:
        req_path, ans_path = Path(tmp) / "request.json", Path(tmp) / "answer.json"
        request = dict(request, workdir=str(Path(tmp) / "model"))
        req_path.write_text(json.dumps(request))
        proc = subprocess.Popen([sys.executable, str(WORKER), str(req_path), str(ans_path)], env=env,
                                stdout=subprocess.PIPE, stderr=subprocess.STDOUT, text=True,
                                preexec_fn=_worker_preexec if sys.platform.startswith("linux") else None)
        try:
            output, _ = proc.communicate(timeout=timeout)
        except subprocess.TimeoutExpired:
            proc.kill()
            output, _ = proc.communicate()
            return {"success": False, "status": f"error: the HPP worker ran over {timeout:.0f} s and was stopped",
                    "stats": {}, "pieces": [], "output": output[-2000:]}
        except BaseException:   # KeyboardInterrupt: stop the worker too
            proc.kill()
            proc.communicate()
            raise
        if proc.returncode != 0 or not ans_path.exists():
            tail = " ".join((output or "").split())[-300:]
            return {"success": False, "status": f"error: the HPP worker exited with status {proc.returncode}: {tail}",
                    "stats": {}, "pieces": [], "output": output[-2000:]}
        answer = json.loads(ans_path.read_text())
        answer["output"] = (output or "")[-2000:]
        return answer


def _describe_search(stats: dict) -> str:
    per = stats.get("nodes_per_state") or {}
    names = stats.get("state_names_short") or {}
    parts = ", ".join(f"{names.get(k, k)} {v}" for k, v in sorted(per.items(), key=lambda kv: -kv[1]))
    return (f"{stats.get('nodes', 0)} roadmap nodes in {stats.get('connected_components', 0)} connected "
            f"component(s); nodes per state: {parts or 'none'}")


def plan_hpp(task, seed: int = 1, timeout: float = 10.0, max_regrasps: int | None = None, *, timing=None, **params):
    """Plans ``task`` with HPP; returns a :class:`~ikswitch.planner.PlanResult`
    (``planner="hpp"``) whose ``plan`` is HPP's path as an ikswitch plan, timed by
    the timing stage with ``timing`` (:class:`~ikswitch.timing.TimingParameters`;
    default: the task's). A path the timing refuses (a body moving where it must be
    still) or cannot time is a failed run that says why.

    ``params`` are HPP's (:data:`DEFAULT_PARAMS`); an unknown one raises
    ValueError. ``max_regrasps`` bounds the StatesPathFinder's depth; the
    ManipulationPlanner has no such bound (a plan over the task's limit fails
    validation)."""
    from ...planner import PlanResult
    from ...timing import TimingError
    from .convert import plan_from_pieces

    hpp_library_dir()             # the missing extra is an error, not a failed run
    merged = check_params(params)
    limit = task.max_regrasps if max_regrasps is None else int(max_regrasps)
    spec = problem_spec(task, params)
    spec["max_regrasps"] = limit
    spec["clearance"] = clearance_of(task)
    # a parameter set away from its default that would do nothing here is an error (the benchmarks pass
    # the whole configuration, defaults included, so that their outputs say what HPP ran with)
    changed = {k: v for k, v in merged.items() if v != DEFAULT_PARAMS[k] and k in params}
    check_effective(changed, merged, resolve_algorithm(merged["algorithm"], len(spec["goals"])))
    if resolve_algorithm(merged["algorithm"], len(spec["goals"])) == "states" and len(spec["goals"]) != 1:
        raise ValueError(f"HPP's StatesPathFinder takes one goal configuration; task {task.name!r} has "
                         f"{len(spec['goals'])} at its goal pose: give the HPP parameter goal_configs=1 (the one "
                         "closest to the start) or a task with a designated goal_q")
    t0 = time.perf_counter()
    answer = run_worker({"spec": spec, "seed": int(seed), "timeout": float(timeout)},
                        timeout=2.0 * float(timeout) + 120.0)
    wall = time.perf_counter() - t0
    st = dict(answer.get("stats") or {})
    names = st.get("state_names") or {}
    st["state_names_short"] = {v: ("both arms" if k == "both" else f"{k} arm only") for k, v in names.items()}
    planning = float(st.get("planning_time", wall))
    st["hpp_algorithm"] = resolve_algorithm(merged["algorithm"], len(spec["goals"]))
    stats = {"clearance": spec["clearance"], "total_time": planning, "global_time": None, "regrasp_time": None, "postprocess_time": 0.0,
             "regrasps": 0, "grasp_changes": 0, "stage2_failures": 0, "tree_states": int(st.get("nodes", 0)),
             "worker_wall_time": wall, **st}
    status = answer.get("status", "error: no answer")
    if answer.get("success") and planning > float(timeout):
        # HPP checks its timeout between steps, and a step can take seconds: a solution
        # found past the timeout is a timeout, as for the other planners
        answer["success"] = False
        status = f"timeout: HPP's search ended {planning:.1f} s after its start (solved in its last step), past the " \
                 f"{float(timeout):g} s timeout"
    if not answer.get("success"):
        if not status.startswith("error"):
            status = f"{status}; {_describe_search(st)}"
        return PlanResult(success=False, status=status, stats=stats, global_path=None, planner="hpp",
                          task=task.name, seed=int(seed), params=merged)
    t1 = time.perf_counter()
    try:
        full = plan_from_pieces(task, answer["pieces"], names, st["arm_slices"], st["object_slice"], stats=None,
                                timing=timing)
    except (TimingError, ValueError) as e:
        return PlanResult(success=False, status=f"HPP's path is not a plan the timing stage can time: {e}",
                          stats=stats, global_path=None, planner="hpp", task=task.name, seed=int(seed), params=merged)
    # post-processing: HPP's path optimizer (when chosen), sampling, conversion and timing
    post = time.perf_counter() - t1 + float(st.get("sampling_time", 0.0)) + float(st.get("optimization_time", 0.0))
    switches = sum(1 for k, s in enumerate(full.segments) if s.kind == "release"
                   and (k == 0 or full.segments[k - 1].kind == "transfer"))
    stats.update(postprocess_time=post, total_time=planning + post, regrasps=switches,
                 grasp_changes=sum(1 for s in full.segments if s.kind == "release"),
                 hpp_snap=full.stats["hpp_snap"], timing=full.stats["timing"], timing_time=full.stats["timing_time"],
                 duration=full.duration)
    full.stats = dict(stats)
    return PlanResult(success=True, status="solved", stats=stats, global_path=None, planner="hpp", task=task.name,
                      seed=int(seed), params=merged, plan=full)
