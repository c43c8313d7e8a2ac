"""What a benchmark of the HPP peer says besides the common table (notes of
``table.md``, from the summary of :func:`ikswitch.bench.report.summarize`)."""

from __future__ import annotations

from .convert import TIMING

__all__ = ["table_notes", "configuration_text"]

MAX_LISTED_FAILURES = 5


NAMES = {"manipulation": "ManipulationPlanner (M-RRT)", "states": "StatesPathFinder"}


def configuration_text(params: dict, n_goals: int | None = None) -> str:
    """HPP's configuration in one line (``n_goals``: the problem's goal
    configurations, which decide what algorithm "auto" runs): the parameters
    that act in it (:data:`~.hpp_model.ONLY_WITH`)."""
    from .hpp_model import ONLY_WITH, resolve_algorithm

    algo = params.get("algorithm")
    resolved = resolve_algorithm(algo, n_goals) if (algo != "auto" or n_goals) else None
    if algo == "auto":
        algo = (f"auto: {NAMES[resolved]} ({n_goals} goal configuration{'' if n_goals == 1 else 's'})" if n_goals
                else "auto (StatesPathFinder for one goal configuration, else M-RRT)")
    else:
        algo = NAMES.get(algo, algo)

    def acts(k):
        if k not in ONLY_WITH:
            return True
        key, value = ONLY_WITH[k]
        actual = resolved if key == "algorithm" else params.get(key)
        return actual is None or actual == value

    shown = {k: v for k, v in params.items() if k != "algorithm" and acts(k)}
    rest = ", ".join(f"{k} {v:g}" if isinstance(v, float) else f"{k} {v}" for k, v in sorted(shown.items()))
    if params.get("goal_configs") == 0:
        rest = rest.replace("goal_configs 0", "goal_configs 0 (the IK-switch planner's: the designated goal_q, else "
                                              "the 4 IK combinations at the goal pose closest to the start)")
    return f"{algo}; {rest}"


def _fmt(x, digits=2):
    return "-" if x is None else f"{x:.{digits}f}"


def goal_count(task_ref: str, params: dict):
    """How many goal configurations HPP gets for a task (None when the task cannot be read)."""
    try:
        from ...bench.runner import resolve_task
        from . import problem_spec

        return len(problem_spec(resolve_task(task_ref), params)["goals"])
    except Exception:  # a note, not a check: the benchmark has run
        return None


def table_notes(s: dict) -> list:
    n_goals = goal_count(s["task_ref"], s.get("params") or {})
    notes = [f"HPP configuration: {configuration_text(s.get('params') or {}, n_goals)}. Graph: the object is in the air only "
             "when both arms hold it; a state where one arm holds it requires the placement on a support (no IK switch "
             "in the air); no state without a grasp. Collision and joint-bound validation, progressive path "
             "validation and projector set explicitly; libc rand() seeded with the run's seed.",
             "HPP does not split its planning into stages: the total is its solve time plus post-processing (HPP's "
             "path optimizer when chosen, dense sampling of its path, conversion into an ikswitch plan, timing); "
             "building the HPP model (device, graph) is not counted. The regrasps column counts IK switches (placements); "
             f"grasp changes (arms released, mean {_fmt(s.get('mean_grasp_changes'))}) count each arm.",
             f"Path length over the valid plans, mean / median: joint space {_fmt(s.get('mean_path_length_joint'))} / "
             f"{_fmt(s.get('median_path_length_joint'))} rad, object {_fmt(s.get('mean_path_length_object'))} / "
             f"{_fmt(s.get('median_path_length_object'))} m and {_fmt(s.get('mean_path_length_object_rotation'))} / "
             f"{_fmt(s.get('median_path_length_object_rotation'))} rad.",
             f"HPP's CPU time in its solve (the process's, less sensitive to other load than the wall-clock "
             f"times of the table), mean / median: {_fmt(s.get('mean_planning_cpu_time'), 3)} / "
             f"{_fmt(s.get('median_planning_cpu_time'), 3)} s.",
             f"Plan timing: {TIMING}."]
    failed = s.get("failed") or []
    for f in failed[:MAX_LISTED_FAILURES]:
        notes.append(f"Seed {f['seed']}: {f['status']}")
    if len(failed) > MAX_LISTED_FAILURES:
        notes.append(f"... and {len(failed) - MAX_LISTED_FAILURES} more failed run(s) (runs.csv).")
    return notes
