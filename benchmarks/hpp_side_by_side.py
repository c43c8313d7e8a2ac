"""HPP side by side with the IK-switch planner on the reference tasks, in one run
(needs the extra: ``pip install 'ikswitch[peers]'``).

    python benchmarks/hpp_side_by_side.py [--runs 50] [--timeout 30] [--runs-limit0 5] [--timeout-limit0 60]
                                          [--param KEY=VALUE ...] [--out out/bench/hpp]

For each task (lshape, chair): the IK-switch planner and HPP at the task's
IK-switch limit with the same seeds (0 ..) and timeout, then HPP with regrasp
limit 0 (a graph with the two-arm state only: can HPP connect start and goal
without any regrasp?). Each benchmark is the same as ``ikswitch bench TASK
--planner P`` and writes its usual folder into ``--out``; ``side_by_side.md``
(printed too) puts the rows together, each saying what the planner ran with,
and for HPP's failed runs what HPP did (roadmap nodes per graph state, where it
stopped).
"""

from __future__ import annotations

import argparse
import json
import shlex
import sys
from pathlib import Path


def _param(item):
    key, _, value = item.partition("=")
    try:
        return key, json.loads(value)
    except json.JSONDecodeError:
        return key, value


def _f(x, d=3):
    return "-" if x is None else (f"{x:.1e}" if 0 < abs(x) < 10 ** -d else f"{x:.{d}f}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--tasks", nargs="+", default=["lshape", "chair"])
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--runs-limit0", type=int, default=5)
    ap.add_argument("--timeout-limit0", type=float, default=60.0)
    ap.add_argument("--param", type=_param, action="append", default=[], metavar="KEY=VALUE",
                    help="HPP parameter (repeatable)")
    ap.add_argument("--out", default="out/bench/hpp")
    args = ap.parse_args(argv)

    from ikswitch.bench.report import machine_info, write_outputs
    from ikswitch.bench.runner import BenchConfig, run_benchmark
    from ikswitch.peers.hpp import hpp_library_dir
    from ikswitch.peers.hpp.report import configuration_text, goal_count

    hpp_library_dir()
    out = Path(args.out)
    out.mkdir(parents=True, exist_ok=True)
    command = shlex.join(["python", "benchmarks/hpp_side_by_side.py",
                          *(argv if argv is not None else sys.argv[1:])])
    hpp_params = dict(args.param)
    machine = machine_info()
    parts = []
    for t in args.tasks:
        parts.append((f"{t}-ikswitch", BenchConfig(t, planner="ikswitch", runs=args.runs, timeout=args.timeout)))
        parts.append((f"{t}-hpp", BenchConfig(t, planner="hpp", runs=args.runs, timeout=args.timeout,
                                               params=hpp_params)))
        parts.append((f"{t}-hpp-limit0", BenchConfig(t, planner="hpp", runs=args.runs_limit0,
                                                      timeout=args.timeout_limit0, max_regrasps=0,
                                                      params=hpp_params)))
    summaries = {}
    for folder, cfg in parts:
        print(f"== {folder}", file=sys.stderr, flush=True)
        result = run_benchmark(cfg, progress=True, label=folder)
        summaries[folder] = write_outputs(result, out / folder, machine=machine, command=command)
        (out / "side_by_side.json").write_text(json.dumps(summaries, indent=1, default=str))

    lines = [f"Made by `{command}`.", "",
             "| task | planner | IK-switch limit | runs, timeout | valid / runs | total time (s) mean / median "
             "| median, failures at the timeout (s) | regrasps (mean) | grasp changes (mean) "
             "| joint path length (rad, median) | object path (m, median) | plan duration (s, median) "
             "| HPP solve CPU time (s, median) |",
             "|---|---|---|---|---|---|---|---|---|---|---|---|---|"]
    for folder, s in summaries.items():
        rate = f"{s['successes']}/{s['runs']}" + (f" ({s['invalid_plans']} invalid)" if s["invalid_plans"] else "")
        lines.append(f"| {s['task']} | {s['planner']} | {s['max_regrasps']} | {s['runs']}, {s['timeout_s']:g} s "
                     f"| {rate} | {_f(s['mean_total_s'])} / {_f(s['median_total_s'])} "
                     f"| {_f(s['median_total_censored_s'])} | {_f(s['mean_regrasps'], 2)} "
                     f"| {_f(s.get('mean_grasp_changes'), 2)} | {_f(s.get('median_path_length_joint'), 2)} "
                     f"| {_f(s.get('median_path_length_object'), 2)} | {_f(s['median_plan_duration_s'], 2)} "
                     f"| {_f(s.get('median_planning_cpu_time'))} |")
    lines.append("")
    lines.append("Configurations:")
    for folder, s in summaries.items():
        if s["planner"] == "hpp":
            what = "HPP " + configuration_text(s["params"], goal_count(s["task_ref"], s["params"]))
        else:
            what = "IK-switch planner with the task's parameters (" + (
                ", ".join(f"{k}={v}" for k, v in sorted(s["params"].items())) or "task file") + ")"
        lines.append(f"- {folder}: {what}.")
    lines.append("")
    lines.append("What HPP did in its failed runs:")
    for folder, s in summaries.items():
        for f in s.get("failed", [])[:5]:
            lines.append(f"- {folder}, seed {f['seed']}: {f['status']}")
        if len(s.get("failed", [])) > 5:
            lines.append(f"- {folder}: ... and {len(s['failed']) - 5} more (runs.csv).")
        for inv in s.get("invalid", [])[:5]:
            lines.append(f"- {folder}, seed {inv['seed']}: INVALID plan: {'; '.join(inv['problems'][:2])}")
    loads = [x for s in summaries.values() for x in s["load_average_1min"] if x is not None]
    lines.append("")
    lines.append(f"Machine: {machine['cpu']}, {machine['cpus_usable']} usable CPU(s); 1-minute load average "
                 f"{min(loads):.2f}-{max(loads):.2f} at the starts and ends of the parts; wall time "
                 f"{sum(s['wall_time_s'] for s in summaries.values()) / 60:.1f} min." if loads else "")
    text = "\n".join(lines) + "\n"
    (out / "side_by_side.md").write_text(text)
    print(text)
    return 0


if __name__ == "__main__":
    sys.exit(main())
