"""What a benchmark writes: the summary, the table in the layout of Table I of
Xian et al. (RA-L 2017), the raw runs (CSV and JSON), box plots of the times,
the machine and build, and the Planner Arena log (:mod:`.planner_arena`).

Statistics of times, stage-2 failures, IK switches and plan lengths are over the
successful runs (planner success and a valid plan), as the paper's Table I
(whose runs all succeeded); ``median_total_censored_s`` counts a failure at the
timeout instead. ``stage2_failures_per_success`` counts the stage-2 failures of
every run, failed runs included, per successful run: what a success costs in
failed IK-switch plans, also when the planner collapses into failed switches
and times out.
"""

from __future__ import annotations

import csv
import json
import os
import platform
import statistics
import sys
from pathlib import Path

from ..peers.ompl import OMPL_PLANNERS

__all__ = ["PAPER", "summarize", "table_markdown", "machine_info", "write_outputs", "paper_row", "fmt"]

# Xian et al., RA-L 2017, Table I: 50 runs per task. The paper's total is
# global + IK-switch planning; it reports no success rate, medians or plan lengths.
PAPER = {
    "lshape": {"label": "Task 1 (L-shape)", "regrasp_limit": 1, "stage2_failures": 4.7, "global_time": 0.36,
               "regrasp_time": 2.43, "total_time": 2.79, "runs": 50},
    "chair": {"label": "Task 2 (chair)", "regrasp_limit": 3, "stage2_failures": 0.02, "global_time": 3.66,
              "regrasp_time": 12.15, "total_time": 15.81, "runs": 50},
}

RUN_FIELDS = ["seed", "status", "status_class", "planner_success", "valid", "success", "total_time", "global_time",
              "regrasp_time", "postprocess_time", "timing_time", "stage2_failures", "stage2_successes", "regrasps",
              "iterations", "plan_duration", "plan_scaling",
              "plan_waypoints", "plan_segments", "global_waypoints", "global_path_digest", "wall_time", "validate_time", "problems",
              "lost_workers", "path_length_joint", "path_length_object", "path_length_object_rotation", "grasp_changes",
              "setup_time", "planning_cpu_time", "configuration", "cpu_time"]


def _mean(v):
    return statistics.fmean(v) if v else None


def _median(v):
    return statistics.median(v) if v else None


def summarize(result) -> dict:
    """The summary of a :class:`~.runner.BenchResult` (what ``summary.json`` holds)."""
    cfg, recs = result.config, result.records
    ok = [r for r in recs if r["success"]]

    def col(key):
        return [r.get(key) for r in ok if r.get(key) is not None]

    invalid = [r for r in recs if r["planner_success"] and not r["valid"]]
    statuses = {}
    for r in recs:
        k = "invalid plan" if r in invalid else r["status_class"]
        statuses[k] = statuses.get(k, 0) + 1
    censored = [r["total_time"] if r["success"] else cfg.timeout for r in recs]
    out = {
        "task": result.task_name,
        "task_ref": cfg.task,
        "planner": cfg.planner,
        "params": cfg.planner_params(),
        "max_regrasps": result.switch_limit,
        "timeout_s": cfg.timeout,
        "seeds": [cfg.seed_start, cfg.seed_start + cfg.runs - 1],
        "jobs": cfg.jobs,
        "ray": cfg.ray,
        # Ray runs: seeds whose worker or node was lost and that were run again.
        "lost_workers": {str(r["seed"]): r["lost_workers"] for r in recs if r.get("lost_workers")},
        "runs": len(recs),
        "successes": len(ok),
        "planner_successes": sum(r["planner_success"] for r in recs),
        "invalid_plans": len(invalid),
        "invalid": [{"seed": r["seed"], "problems": r["problems"]} for r in invalid],
        "failed": [{"seed": r["seed"], "status": r["status"]} for r in recs if not r["planner_success"]],
        "success_rate": len(ok) / len(recs) if recs else None,
        "statuses": statuses,
        "stats_over": "successful runs",
    }
    for key, name in [("total_time", "total"), ("global_time", "global"), ("regrasp_time", "regrasp"),
                      ("postprocess_time", "postprocess"), ("timing_time", "timing")]:
        out[f"mean_{name}_s"] = _mean(col(key))
        out[f"median_{name}_s"] = _median(col(key))
    out["median_cpu_s"] = _median(col("cpu_time"))
    out["median_cpu_censored_s"] = _median([r.get("cpu_time") if r["success"] else cfg.timeout for r in recs
                                            if r.get("cpu_time") is not None or not r["success"]])
    out["median_total_censored_s"] = _median(censored)
    out["mean_total_censored_s"] = _mean(censored)
    for key in ("stage2_failures", "regrasps", "plan_waypoints", "path_length_joint", "path_length_object",
                "path_length_object_rotation"):
        out[f"mean_{key}"] = _mean(col(key))
        out[f"median_{key}"] = _median(col(key))
    for key in ("path_length_joint", "path_length_object", "path_length_object_rotation", "grasp_changes",
                "planning_cpu_time"):
        if any(r.get(key) is not None for r in ok):
            out[f"mean_{key}"] = _mean([r[key] for r in ok if r.get(key) is not None])
            out[f"median_{key}"] = _median([r[key] for r in ok if r.get(key) is not None])
    configs = sorted({r["configuration"] for r in recs if r.get("configuration")})
    if configs:
        out["configurations"] = configs
    out["mean_stage2_failures_all_runs"] = _mean([r["stage2_failures"] for r in recs])
    out["stage2_failures_per_success"] = (sum(r["stage2_failures"] for r in recs) / len(ok)) if ok else None
    out["mean_plan_duration_s"] = _mean(col("plan_duration"))
    out["median_plan_duration_s"] = _median(col("plan_duration"))
    scalings = sorted({tuple(r["plan_scaling"]) for r in ok if r.get("plan_scaling")})
    out["plan_scaling"] = [list(x) for x in scalings]
    out["wall_time_s"] = result.wall_time
    out["started"] = result.started
    out["load_average_1min"] = list(result.load_average)
    return out


def paper_row(summary: dict):
    """The paper's Table I row for this benchmark, when it is a reference task
    planned by the IK-switch planner at the paper's IK-switch limit; else None."""
    p = PAPER.get(summary["task"])
    if p is None or summary["planner"] != "ikswitch" or summary["max_regrasps"] != p["regrasp_limit"]:
        return None
    return p


def fmt(x, digits=3) -> str:
    """A number for a table ('-' for None)."""
    if x is None:
        return "-"
    if isinstance(x, int):
        return str(x)
    if x != 0 and abs(x) < 10 ** -digits:
        return f"{x:.1e}"
    return f"{x:.{digits}f}"


TABLE_HEADER = ("| | IK-switch limit | success | stage-2 failures | global planning (s) | IK-switch planning (s) "
                "| post-processing (s) | timing (s) | total (s) | plan duration (s) | plan waypoints | IK switches "
                "| stage-2 failures per success |\n"
                "|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def table_rows(s: dict, label: str | None = None) -> list:
    """Markdown rows (mean, median, and the paper's when it applies) of a summary."""
    label = label or f"{s['task']}, {s['planner']}"
    rate = f"{s['successes']}/{s['runs']}" + (f" ({s['invalid_plans']} invalid)" if s["invalid_plans"] else "")
    rows = []
    for stat in ("mean", "median"):
        dur = s.get(f"{stat}_plan_duration_s")
        rows.append(
            f"| {label}, {stat} | {s['max_regrasps'] if stat == 'mean' else ''} | {rate if stat == 'mean' else ''} "
            f"| {fmt(s[f'{stat}_stage2_failures'], 2)} | {fmt(s[f'{stat}_global_s'])} | {fmt(s[f'{stat}_regrasp_s'])} "
            f"| {fmt(s[f'{stat}_postprocess_s'])} | {fmt(s.get(f'{stat}_timing_s'))} | {fmt(s[f'{stat}_total_s'])} "
            f"| {fmt(dur, 2)} "
            f"| {fmt(s[f'{stat}_plan_waypoints'], 0)} | {fmt(s[f'{stat}_regrasps'], 2)} "
            f"| {fmt(s.get('stage2_failures_per_success'), 2) if stat == 'mean' else ''} |")
    p = paper_row(s)
    if p is not None:
        rows.append(f"| paper, {p['label']}, mean | {p['regrasp_limit']} | ({p['runs']} runs) "
                    f"| {p['stage2_failures']} | {p['global_time']} | {p['regrasp_time']} | - | - | {p['total_time']} "
                    f"| - | - | - | {p['stage2_failures']} |")
    return rows


def _execution(s: dict) -> str:
    """How the runs were spread: worker processes or Ray tasks."""
    ray = s.get("ray")
    if not ray:
        return f"{s['jobs']} job(s), "
    return "Ray tasks (" + ("a local Ray instance" if ray == "local" else f"the cluster at {ray}") + "), "


def table_markdown(s: dict, machine: dict | None = None) -> str:
    """The benchmark's table (Markdown), with its notes."""
    lines = [f"# {s['task']}: {s['planner']}, IK-switch limit {s['max_regrasps']}",
             "",
             f"{s['runs']} runs (seeds {s['seeds'][0]}-{s['seeds'][1]}), timeout {s['timeout_s']:g} s, "
             + _execution(s) + f"{s['wall_time_s']:.1f} s wall time.",
             "",
             TABLE_HEADER, *table_rows(s), ""]
    notes = ["Statistics over the successful runs (planner success and a plan that passes `ikswitch.validate`). "
             "Our total includes post-processing (the C++ planner's shortcuts) and timing (ikswitch.timing: "
             "TOPP-RA, smoothing, the closed chain at every knot); the paper's total is global + IK-switch "
             "planning. Stage-2 failures per success: the failed IK-switch plans of all runs, "
             "failed ones included, per successful run (the paper's runs all succeeded: its mean)."]
    if s.get("plan_scaling"):
        notes.append("Plan duration: the timed plan (transfers, transits, gripper actions) at "
                     + ", ".join(f"velocity_scaling {a:g}, acceleration_scaling {b:g}" for a, b in s["plan_scaling"])
                     + "; the paper reports no plan durations.")
    if s["planner"] == "hpp":
        from ..peers.hpp.report import table_notes

        notes += table_notes(s)
    if s["planner"] in OMPL_PLANNERS:
        notes.append("The OMPL peer plans one closed-chain path (no IK switches), timed by the timing stage "
                     "(ikswitch.timing) as the IK-switch planner's plans are (time_parameterize).")
    for c in s.get("configurations", []):
        notes.append(f"Configuration: `{c}`.")
    notes.append("Statuses: " + ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items())) + "; median "
                 f"total with failures counted at the timeout: {fmt(s['median_total_censored_s'])} s.")
    for inv in s["invalid"]:
        notes.append(f"INVALID plan, seed {inv['seed']}: " + "; ".join(inv["problems"][:2]))
    for seed, lost in sorted(s.get("lost_workers", {}).items(), key=lambda kv: int(kv[0])):
        notes.append(f"Seed {seed} lost its Ray worker {len(lost)} time(s) and was run again ({lost[-1]}).")
    if machine:
        b = machine.get("build", {})
        notes.append(f"Machine: {machine['cpu']}, {machine['cpus_usable']} usable CPU(s), {machine['os']}, Python "
                     f"{machine['python']}; ikswitch {b.get('version', '?')} ({b.get('build_type', '?')}, "
                     f"{b.get('compiler', '?')}), OMPL {b.get('ompl', '?')}, source "
                     f"{(machine.get('source') or {}).get('commit')}"
                     f"{' (uncommitted changes)' if (machine.get('source') or {}).get('dirty') else ''}; 1-min load average "
                     f"{fmt(s['load_average_1min'][0], 2)} before, {fmt(s['load_average_1min'][1], 2)} after.")
    lines += [f"- {n}" for n in notes]
    return "\n".join(lines) + "\n"


def _cpu_model() -> str:
    try:
        with open("/proc/cpuinfo") as f:
            for line in f:
                if line.lower().startswith("model name"):
                    return line.split(":", 1)[1].strip()
    except OSError:
        pass
    return platform.processor() or platform.machine() or "unknown"


def _source_revision() -> dict:
    """The git commit of the source tree the package was built from, and whether
    it had uncommitted changes (None outside a git checkout)."""
    import subprocess

    here = Path(__file__).resolve().parent
    try:
        def git(*a):
            return subprocess.run(["git", *a], cwd=here, capture_output=True, text=True, timeout=10)

        head = git("rev-parse", "--short=12", "HEAD")
        if head.returncode != 0:
            return {"commit": None, "dirty": None}
        dirty = git("status", "--porcelain", "--untracked-files=no")
        return {"commit": head.stdout.strip(), "dirty": bool(dirty.stdout.strip())}
    except (OSError, subprocess.SubprocessError):
        return {"commit": None, "dirty": None}


def machine_info() -> dict:
    """The machine, the OS, Python and the versions of the libraries used."""
    from .. import _core

    try:
        usable = len(os.sched_getaffinity(0))
    except (AttributeError, OSError):
        usable = os.cpu_count()
    from importlib import metadata

    versions = {"python": platform.python_version()}
    for dist in ("numpy", "matplotlib", "pybullet", "scipy", "PyYAML"):
        try:  # the installed distribution's version, without importing it
            versions[dist.lower()] = metadata.version(dist)
        except metadata.PackageNotFoundError:
            versions[dist.lower()] = None
    try:
        build = dict(_core.build_info())
    except Exception as e:  # an older extension without build_info
        build = {"error": str(e)}
    return {"hostname": platform.node(), "source": _source_revision(), "cpu": _cpu_model(), "cpus": os.cpu_count(), "cpus_usable": usable,
            "machine": platform.machine(), "os": platform.platform(), "python": platform.python_version(),
            "python_implementation": platform.python_implementation(), "build": build, "versions": versions,
            "argv": list(sys.argv)}


def _csv_value(v):
    if v is None:
        return ""
    if isinstance(v, list):
        return " | ".join(str(x) for x in v)
    return v


def write_runs(records, out: Path) -> None:
    with open(out / "runs.csv", "w", newline="") as f:
        w = csv.DictWriter(f, fieldnames=RUN_FIELDS)
        w.writeheader()
        for r in records:
            w.writerow({k: _csv_value(r.get(k)) for k in RUN_FIELDS})
    with open(out / "runs.json", "w") as f:
        json.dump(records, f, indent=1)


def plot_times(result, path: Path, title: str | None = None) -> bool:
    """Box plots of the times of the successful runs (PNG). False when matplotlib is missing."""
    try:
        import matplotlib

        matplotlib.use("Agg", force=True)
        import matplotlib.pyplot as plt
    except ImportError:
        return False
    ok = [r for r in result.records if r["success"]]
    keys = [("global_time", "global\nplanning"), ("regrasp_time", "IK-switch\nplanning"),
            ("postprocess_time", "post-\nprocessing"), ("total_time", "total")]
    data = [[r[k] for r in ok if r[k] is not None] for k, _ in keys]
    keys = [k for k, d in zip(keys, data) if d or not ok]   # a planner without stages (HPP) has no stage times
    data = [d for d in data if d or not ok]
    fig, ax = plt.subplots(figsize=(6.4, 4.2), dpi=110)
    if ok:
        ax.boxplot(data, showmeans=True)
        ax.set_xticks(range(1, len(keys) + 1), [name for _, name in keys])
        positive = [x for d in data for x in d if x > 0]
        if positive and max(positive) / min(positive) > 100:
            ax.set_yscale("log")
    else:
        ax.text(0.5, 0.5, "no successful run", ha="center", va="center", transform=ax.transAxes)
        ax.set_xticks([])
    ax.set_ylabel("time (s)")
    ax.grid(True, axis="y", alpha=0.4)
    s = result.config
    ax.set_title(title or f"{result.task_name}, {s.planner}, IK-switch limit {result.switch_limit}: "
                          f"{len(ok)}/{len(result.records)} solved", fontsize=10)
    fig.tight_layout()
    fig.savefig(path)
    plt.close(fig)
    return True


def write_outputs(result, out, machine: dict | None = None, command: str | None = None) -> dict:
    """Writes every file of a benchmark into ``out``; returns the summary."""
    from .planner_arena import write_ompl_log

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    machine = machine or machine_info()
    s = summarize(result)
    if command:
        s["command"] = command
    p = paper_row(s)
    if p is not None:
        s["paper"] = p
    s["machine"] = machine
    write_runs(result.records, out)
    table = table_markdown(s, machine)
    (out / "table.md").write_text(table)
    with open(out / "summary.json", "w") as f:
        json.dump(s, f, indent=1)
    with open(out / "machine.json", "w") as f:
        json.dump(machine, f, indent=1)
    write_ompl_log(result, out / "ompl_benchmark.log", machine)
    plot_times(result, out / "times.png")
    return s
