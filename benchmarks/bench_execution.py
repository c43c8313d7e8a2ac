"""Plans of many seeds executed in simulation: every one with compliance, without a drop or a slip?

    python benchmarks/bench_execution.py [--tasks lshape chair] [--runs 50] [--jobs 2] [--timeout 30]
                                         [--base-error-mm 0] [--grasp-error-deg 0] [--out out/bench/execution]

For each task and seed: plan (the task's defaults: velocity_scaling 0.5,
acceleration_scaling 0.3, the object at most 0.25 m/s and 0.5 rad/s), validate,
execute the plan in PyBullet with the leader-follower compliance (no model
error unless given), and record the run's success, drops and slips, the
internal force, the object's and the joints' tracking errors. Prints one table
row per task (and writes ``runs.json``, ``summary.md`` to ``--out``). A run
takes about as long as the plan's duration (the simulation runs near real time
on one core); with ``--jobs 2`` the 50 + 50 runs of both tasks take some 25
minutes on the 2-core development machine.
"""

from __future__ import annotations

import argparse
import json
import math
import os
import statistics
import sys
import time
from concurrent.futures import ProcessPoolExecutor
from pathlib import Path


def run_one(args):
    task_name, seed, timeout, base_mm, grasp_deg = args
    from ikswitch import tasks, validate
    from ikswitch.planner import plan
    from ikswitch.sim import ModelError, execute

    task = tasks.load(task_name)
    t0 = time.perf_counter()
    r = plan(task, seed=seed, timeout=timeout)
    rec = {"task": task_name, "seed": seed, "planned": bool(r.success), "status": r.status,
           "planning_time": r.stats.get("total_time")}
    if not r.success:
        return rec
    rec["valid"] = bool(validate(task, r))
    rec["plan_duration"] = r.plan.duration
    e = execute(task, r.plan, compliance=True, model_error=ModelError.from_magnitudes(base_mm, grasp_deg))
    m = e.metrics_dict()
    rec.update(success=m["success"], reason=m["reason"], dropped=m["dropped"], slid=m["slid"],
               peak_internal_force=m["peak_internal_force_n"], rms_internal_force=m["rms_internal_force_n"],
               max_object_error=m["max_object_error_m"], max_joint_error=m["max_joint_tracking_error_rad"],
               max_grasp_slip=m["max_grasp_slip_m"], max_release_motion=m["max_release_motion_m"],
               sim_time=m["simulated_time_s"], wall_time=time.perf_counter() - t0)
    return rec


def summary_row(task, recs):
    ran = [r for r in recs if "success" in r]
    ok = [r for r in ran if r["success"]]

    def mx(key, scale=1.0):
        return max(r[key] for r in ran) * scale if ran else math.nan

    def mean(key, scale=1.0):
        return statistics.fmean(r[key] for r in ran) * scale if ran else math.nan

    return (f"| {task} | {len(recs)} | {sum(r['planned'] for r in recs)} | {sum(r.get('valid', False) for r in recs)} "
            f"| {len(ok)}/{len(ran)} | {sum(r['dropped'] for r in ran)} | {sum(r['slid'] for r in ran)} "
            f"| {mean('plan_duration'):.1f} | {mean('peak_internal_force'):.1f} / {mx('peak_internal_force'):.1f} "
            f"| {mx('max_object_error', 1000):.2f} | {mx('max_grasp_slip', 1000):.2f} "
            f"| {math.degrees(mx('max_joint_error')):.2f} | {sum(r['wall_time'] for r in ran) / 60:.1f} |")


HEADER = ("| task | seeds | planned | valid | executed with success | dropped | slid | plan duration (s, mean) "
          "| peak internal force (N, mean / max) | object error max (mm) | grasp slip max (mm) "
          "| joint tracking error max (deg) | run time (min, sum) |\n"
          "|---|---|---|---|---|---|---|---|---|---|---|---|---|")


def main(argv=None) -> int:
    p = argparse.ArgumentParser(description=__doc__.split("\n")[0])
    p.add_argument("--tasks", nargs="+", default=["lshape", "chair"])
    p.add_argument("--runs", type=int, default=50)
    p.add_argument("--seed-start", type=int, default=0)
    p.add_argument("--jobs", type=int, default=2)
    p.add_argument("--timeout", type=float, default=30.0)
    p.add_argument("--base-error-mm", type=float, default=0.0)
    p.add_argument("--grasp-error-deg", type=float, default=0.0)
    p.add_argument("--out", default="out/bench/execution")
    a = p.parse_args(argv)
    jobs = [(t, s, a.timeout, a.base_error_mm, a.grasp_error_deg) for t in a.tasks
            for s in range(a.seed_start, a.seed_start + a.runs)]
    t0 = time.perf_counter()
    load = os.getloadavg()[0]
    with ProcessPoolExecutor(max_workers=a.jobs) as pool:
        recs = list(pool.map(run_one, jobs))
    wall = time.perf_counter() - t0
    out = Path(a.out)
    out.mkdir(parents=True, exist_ok=True)
    (out / "runs.json").write_text(json.dumps(recs, indent=1))
    lines = [f"Executions with compliance, model error {a.base_error_mm:g} mm / {a.grasp_error_deg:g} deg, seeds "
             f"{a.seed_start}-{a.seed_start + a.runs - 1}, {a.jobs} job(s), {wall / 60:.1f} min wall time, 1-min "
             f"load average {load:.2f} before, {os.getloadavg()[0]:.2f} after.", "", HEADER]
    lines += [summary_row(t, [r for r in recs if r["task"] == t]) for t in a.tasks]
    for r in recs:
        if "success" in r and not r["success"]:
            lines.append(f"- {r['task']} seed {r['seed']}: {r['reason']}")
        elif not r["planned"]:
            lines.append(f"- {r['task']} seed {r['seed']}: not planned ({r['status']})")
    text = "\n".join(lines) + "\n"
    (out / "summary.md").write_text(text)
    print(text)
    return 0 if all(r.get("success") for r in recs) else 1


if __name__ == "__main__":
    sys.exit(main())
