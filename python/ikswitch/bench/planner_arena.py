"""A benchmark as an OMPL benchmark log, in the format that OMPL 1.5's
``ompl::tools::Benchmark::saveResultsToStream`` writes and that
``ompl_benchmark_statistics.py`` turns into the sqlite database Planner Arena
(plannerarena.org) shows::

    ompl_benchmark_statistics.py out/lshape/ompl_benchmark.log -d lshape.db

Layout (one experiment, one planner)::

    OMPL version 1.5.2
    Experiment <name without spaces>
    <k> experiment properties
    <name> <TYPE> = <value>                    (k lines)
    Running on <hostname>
    Starting at <date>
    <<<|
    <setup text>
    |>>>
    <<<|
    <cpu info>
    |>>>
    <seed> is the random seed
    <timeout> seconds per run
    <memory limit> MB per run                  (0: none is enforced)
    <runs> runs per planner
    <seconds> seconds spent to collect the data
    1 enum type
    status|Unknown status|Invalid start|...    (OMPL's PlannerStatus names, values 0..8)
    1 planners
    geometric_<planner>
    <c> common properties
    <name> = <value>                           (c lines)
    <p> properties for each run
    <name words> <TYPE>                        (p lines, sorted; TYPE REAL, INTEGER, BOOLEAN or ENUM)
    <runs> runs
    <v1>; <v2>; ...; <vp>;                     (one line per run; an empty value is NULL)
    .

The parser names a column by joining the words before the type with ``_``
("global planning time REAL" -> ``global_planning_time``). Runs are by seed
(``seed INTEGER``); the header's random seed is the first seed. ``time`` is the
planner's total time, ``solved`` a counted success (the plan passed
validation), ``correct solution`` the validation result, ``status`` the
planner's status mapped onto OMPL's PlannerStatus.
"""

from __future__ import annotations

import math
import subprocess
from pathlib import Path

__all__ = ["OMPL_STATUS_NAMES", "ompl_status", "write_ompl_log", "RUN_PROPERTIES"]

# ompl::base::PlannerStatus::asString() for the values 0 .. TYPE_COUNT - 1 of
# OMPL 1.5.2 (ABORT, 8, prints as "Unknown status" there).
OMPL_STATUS_NAMES = ["Unknown status", "Invalid start", "Invalid goal", "Unrecognized goal type", "Timeout",
                     "Approximate solution", "Exact solution", "Crash", "Unknown status"]
_STATUS_VALUE = {"solved": 6, "timeout": 4, "invalid start": 1, "invalid goal": 2, "approximate": 5,
                 "interrupted": 8, "stopped": 8, "error": 7}

# (log name with type, record key, kind)
RUN_PROPERTIES = [
    ("time REAL", "total_time", "real"),
    ("global planning time REAL", "global_time", "real"),
    ("regrasp planning time REAL", "regrasp_time", "real"),
    ("postprocess time REAL", "postprocess_time", "real"),
    ("timing time REAL", "timing_time", "real"),
    ("solved BOOLEAN", "success", "bool"),
    ("correct solution BOOLEAN", "valid", "bool"),
    ("planner solved BOOLEAN", "planner_success", "bool"),
    ("status ENUM", "status_class", "status"),
    ("stage2 failures INTEGER", "stage2_failures", "int"),
    ("regrasps INTEGER", "regrasps", "int"),
    ("iterations INTEGER", "iterations", "int"),
    ("plan duration REAL", "plan_duration", "real"),
    ("plan waypoints INTEGER", "plan_waypoints", "int"),
    ("plan segments INTEGER", "plan_segments", "int"),
    ("seed INTEGER", "seed", "int"),
    ("solution length REAL", "path_length_joint", "real"),
    ("object path length REAL", "path_length_object", "real"),
    ("object path rotation REAL", "path_length_object_rotation", "real"),
    ("grasp changes INTEGER", "grasp_changes", "int"),
    ("wall time REAL", "wall_time", "real"),
    ("validation time REAL", "validate_time", "real"),
]


def ompl_status(status_class: str) -> int:
    """The OMPL PlannerStatus value of a planner status kind."""
    if status_class.startswith("approximate"):
        return 5
    return _STATUS_VALUE.get(status_class, 0)


def _value(v, kind) -> str:
    if v is None:
        return ""
    if kind == "bool":
        return "1" if v else "0"
    if kind == "status":
        return str(ompl_status(v))
    if kind == "int":
        return str(int(v))
    v = float(v)
    return repr(v) if math.isfinite(v) else ""


def _one_line(s) -> str:
    return " ".join(str(s).split())


def _cpu_info(machine: dict) -> str:
    try:
        text = subprocess.run(["lscpu"], capture_output=True, text=True, timeout=5).stdout
        if text.strip():
            return text if text.endswith("\n") else text + "\n"
    except (OSError, subprocess.SubprocessError):
        pass
    return f"Model name: {machine.get('cpu')}\nCPU(s): {machine.get('cpus')}\n"


def write_ompl_log(result, path, machine: dict) -> None:
    """Writes a :class:`~.runner.BenchResult` as an OMPL 1.5 benchmark log."""
    import datetime

    cfg = result.config
    build = machine.get("build", {})
    name = f"ikswitch-{result.task_name}-{cfg.planner}-limit{result.switch_limit}".replace(" ", "_")
    exp_props = [
        ("task TEXT", result.task_name),
        ("task_ref TEXT", cfg.task),
        ("regrasp_limit INTEGER", result.switch_limit),
        ("seed_start INTEGER", cfg.seed_start),
        ("jobs INTEGER", cfg.jobs),
        ("ikswitch_version TEXT", build.get("version", "")),
        ("build_type TEXT", build.get("build_type", "")),
        ("compiler TEXT", build.get("compiler", "")),
    ]
    params = cfg.planner_params()
    setup = [f"ikswitch benchmark of task {result.task_name} ({cfg.task}) with the {cfg.planner} planner",
             f"IK-switch limit {result.switch_limit}, timeout {cfg.timeout:g} s per run, seeds {cfg.seed_start}"
             f"..{cfg.seed_start + cfg.runs - 1}, {cfg.jobs} job(s)",
             "planner parameters: " + (", ".join(f"{k}={v}" for k, v in sorted(params.items())) or "task defaults"),
             "every planner success is re-checked with ikswitch.validate; solved = planner success and valid plan",
             "library versions: " + ", ".join(f"{k} {v}" for k, v in sorted(build.items())),
             "python packages: " + ", ".join(f"{k} {v}" for k, v in sorted(machine.get("versions", {}).items())),
             f"os: {machine.get('os')}"]
    common = {"planner": cfg.planner, "max_regrasps": result.switch_limit, "timeout": cfg.timeout,
              **{k: params[k] for k in sorted(params)}}
    props = sorted(RUN_PROPERTIES, key=lambda p: p[0])
    started = datetime.datetime.fromisoformat(result.started) if result.started else datetime.datetime.now()
    lines = [f"OMPL version {build.get('ompl', '0.0.0')}",
             f"Experiment {name}",
             f"{len(exp_props)} experiment properties",
             *[f"{k} = {_one_line(v)}" for k, v in exp_props],
             f"Running on {machine.get('hostname') or 'UNKNOWN'}".replace("\n", " "),
             f"Starting at {started.isoformat(timespec='microseconds')}",
             "<<<|", *setup, "|>>>",
             "<<<|" + "\n" + _cpu_info(machine).rstrip("\n"), "|>>>",
             f"{cfg.seed_start} is the random seed",
             f"{cfg.timeout!r} seconds per run",
             "0 MB per run",
             f"{cfg.runs} runs per planner",
             f"{result.wall_time!r} seconds spent to collect the data",
             "1 enum type",
             "status|" + "|".join(OMPL_STATUS_NAMES),
             "1 planners",
             f"geometric_{cfg.planner}",
             f"{len(common)} common properties",
             *[f"{k} = {_one_line(v)}" for k, v in common.items()],
             f"{len(props)} properties for each run",
             *[p[0] for p in props],
             f"{len(result.records)} runs"]
    for rec in result.records:
        lines.append("".join(_value(rec.get(key), kind) + "; " for _, key, kind in props))
    lines.append(".")
    Path(path).write_text("\n".join(lines) + "\n")
