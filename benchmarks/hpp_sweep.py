"""Sweep of HPP's main parameters on the reference tasks, to choose the
configuration ``ikswitch bench TASK --planner hpp`` uses (needs the extra:
``pip install 'ikswitch[peers]'``).

    python benchmarks/hpp_sweep.py [--tasks lshape chair] [--seeds 1000 1001 1002] [--timeout 30]
                                   [--out out/bench/hpp_sweep]

One parameter at a time is changed from the base configuration
(:data:`ikswitch.peers.hpp.DEFAULT_PARAMS` with the ManipulationPlanner, M-RRT;
the sweep made "auto" the default algorithm: StatesPathFinder when the problem
has one goal configuration, as the chair's designated goal_q); each configuration runs on seeds
that are not the benchmark's (the benchmark uses 0-49). Every HPP solution is
converted into an ikswitch plan and checked with ``ikswitch.validate``: a run
counts as solved only when its plan is valid. Writes ``sweep.json`` (every
run) and ``sweep.md`` (one row per task and configuration: valid solutions,
median planning time with a failure counted at the timeout, the solve's CPU
time, regrasps, roadmap nodes) into ``--out``, and prints the table.
"""

from __future__ import annotations

import argparse
import json
import os
import shlex
import statistics
import sys
import time
from pathlib import Path

# The base configuration: HPP's defaults here with the ManipulationPlanner.
BASE = {"algorithm": "manipulation"}

# (name, parameters changed from the base configuration)
CONFIGS = [
    ("base", {}),
    ("StatesPathFinder", {"algorithm": "states", "goal_configs": 1}),
    ("StatesPathFinder, inner timeout 2 s (HPP's default)", {"algorithm": "states", "goal_configs": 1,
                                                            "spf_inner_timeout": 2.0}),
    ("M-RRT, 1 goal configuration", {"goal_configs": 1}),
    ("error threshold 1e-4", {"error_threshold": 1e-4}),
    ("projector step 0.02", {"projector_step": 0.02}),
    ("projector step 0.1", {"projector_step": 0.1}),
    ("progressive path validation", {"path_validation": "progressive"}),
    ("progressive path validation, tolerance 0.0005", {"path_validation": "progressive",
                                                       "validation_tolerance": 0.0005}),
    ("StatesPathFinder, 2 mm more security margin", {"algorithm": "states", "goal_configs": 1, "margin_extra": 0.002}),
    ("StatesPathFinder, 3 mm more security margin", {"algorithm": "states", "goal_configs": 1, "margin_extra": 0.003}),
    ("extend step 1 (HPP's default)", {"extend_step": 1.0}),
    ("extend step 0.2", {"extend_step": 0.2}),
    ("projection iterations 20", {"projection_iterations": 20}),
    ("projection iterations 80", {"projection_iterations": 80}),
    ("two-arm loop edge weight 1", {"two_arm_loop_weight": 1}),
    ("random shortcut", {"optimizer": "random_shortcut"}),
]


def run_one(task, name, params, seed, timeout):
    from ikswitch import validate
    from ikswitch.planner import plan

    t0 = time.perf_counter()
    r = plan(task, seed=seed, timeout=timeout, planner="hpp", **params)
    wall = time.perf_counter() - t0
    rec = {"task": task.name, "config": name, "params": params, "seed": seed, "planner_success": r.success,
           "status": r.status, "planning_time": r.stats.get("planning_time"), "total_time": r.stats.get("total_time"),
           "planning_cpu_time": r.stats.get("planning_cpu_time"),
           "postprocess_time": r.stats.get("postprocess_time"), "nodes": r.stats.get("nodes"),
           "nodes_per_state": r.stats.get("nodes_per_state"), "regrasps": r.stats.get("regrasps"),
           "grasp_changes": r.stats.get("grasp_changes"), "hpp_path_length": r.stats.get("hpp_path_length"),
           "plan_duration": None if r.plan is None else r.plan.duration, "wall_time": wall, "valid": None,
           "problems": []}
    if r.success and r.plan is None:   # HPP's path is not a plan of the task (the status says why)
        rec["valid"], rec["problems"] = False, [r.status]
    elif r.success:
        rep = validate(task, r)
        rec["valid"] = bool(rep.ok)
        rec["problems"] = [str(p) for p in list(rep.failures)[:3]]
    rec["success"] = bool(r.success and rec["valid"])
    return rec


def summarize(records, timeout):
    rows = {}
    for r in records:
        rows.setdefault((r["task"], r["config"]), []).append(r)
    out = []
    for (task, name), rs in rows.items():
        ok = [r for r in rs if r["success"]]
        censored = [r["planning_time"] if r["success"] else timeout for r in rs]
        out.append({"task": task, "config": name, "params": rs[0]["params"], "runs": len(rs), "valid": len(ok),
                    "invalid": sum(1 for r in rs if r["planner_success"] and not r["valid"]),
                    "median_planning_time_censored": statistics.median(censored),
                    "median_planning_time_solved": statistics.median([r["planning_time"] for r in ok]) if ok else None,
                    "median_cpu_time_solved": statistics.median([r["planning_cpu_time"] for r in ok]) if ok else None,
                    "mean_regrasps": statistics.fmean([r["regrasps"] for r in ok]) if ok else None,
                    "median_nodes": statistics.median([r["nodes"] or 0 for r in rs]),
                    "median_plan_duration": statistics.median([r["plan_duration"] for r in ok]) if ok else None})
    return out


def table(rows, timeout):
    lines = ["| task | configuration | valid / runs | invalid | median planning time (s), failures at "
             f"{timeout:g} s | median over the solved (s) | median solve CPU time over the solved (s) "
             "| mean regrasps | median roadmap nodes | median plan duration (s) |",
             "|---|---|---|---|---|---|---|---|---|---|"]
    f = lambda x, d=2: "-" if x is None else f"{x:.{d}f}"  # noqa: E731
    for r in rows:
        lines.append(f"| {r['task']} | {r['config']} | {r['valid']}/{r['runs']} | {r['invalid']} "
                     f"| {f(r['median_planning_time_censored'])} | {f(r['median_planning_time_solved'])} "
                     f"| {f(r['median_cpu_time_solved'])} "
                     f"| {f(r['mean_regrasps'])} | {f(r['median_nodes'], 0)} | {f(r['median_plan_duration'], 1)} |")
    return "\n".join(lines) + "\n"


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", nargs="+", default=["lshape", "chair"])
    ap.add_argument("--seeds", nargs="+", type=int, default=[1000, 1001, 1002])
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--configs", nargs="+", default=None, help="names of the configurations to run (default all)")
    ap.add_argument("--out", default="out/bench/hpp_sweep")
    args = ap.parse_args(argv)
    from ikswitch import tasks
    from ikswitch.peers.hpp import DEFAULT_PARAMS, hpp_library_dir

    hpp_library_dir()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    command = shlex.join(["python", "benchmarks/hpp_sweep.py", *(argv if argv is not None else sys.argv[1:])])
    configs = [c for c in CONFIGS if args.configs is None or c[0] in args.configs]
    records = []
    loads = [os.getloadavg()[0]]
    t_start = time.perf_counter()
    for tname in args.tasks:
        task = tasks.load(tname)
        for name, params in configs:
            for seed in args.seeds:
                rec = run_one(task, name, {**BASE, **params}, seed, args.timeout)
                records.append(rec)
                loads.append(os.getloadavg()[0])
                print(f"{tname} | {name} | seed {seed}: {'valid' if rec['success'] else rec['status'][:120]} "
                      f"{rec['planning_time'] or 0:.2f} s, regrasps {rec['regrasps']}, nodes {rec['nodes']}",
                      file=sys.stderr, flush=True)
                (out / "sweep.json").write_text(json.dumps({"command": command, "base": {**DEFAULT_PARAMS, **BASE},
                                                            "timeout": args.timeout, "records": records}, indent=1))
    rows = summarize(records, args.timeout)
    text = (f"Made by `{command}`. Base configuration: {json.dumps({**DEFAULT_PARAMS, **BASE})}. Seeds {args.seeds}, "
            f"timeout {args.timeout:g} s; a run is solved when its plan passes `ikswitch.validate`. 1-minute load "
            f"average {min(loads):.2f}-{max(loads):.2f} (after each run), {(time.perf_counter() - t_start) / 60:.0f} "
            "min.\n\n"
            + table(rows, args.timeout))
    (out / "sweep.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
