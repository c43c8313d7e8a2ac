#!/usr/bin/env python3
"""The reference tasks over many seeds, in the layout of Table I of Xian et al.
(RA-L 2017): regrasp limit, stage-2 failures, global planning, regrasp planning
and total time (mean and median), success rate. Every success is validated
from scratch (ikswitch.validate on the complete plan); an invalid plan counts as
a failure.

    python benchmarks/bench_tasks.py [--runs 50] [--timeout 30] [--tasks lshape chair]
"""

from __future__ import annotations

import argparse
import statistics

import ikswitch
from ikswitch import tasks
from ikswitch.planner import plan

PAPER = {"lshape": (1, 4.7, 0.36, 2.43, 2.79), "chair": (3, 0.02, 3.66, 12.15, 15.81)}


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--runs", type=int, default=50)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--tasks", nargs="+", default=["lshape", "chair"])
    args = ap.parse_args()
    print(f"ikswitch {ikswitch.__version__}: {args.runs} seeds per task, timeout {args.timeout:g} s")
    header = (f"{'task':8s} {'limit':>5s} {'success':>8s} {'invalid':>7s} {'s2 fail':>8s} "
              f"{'global s':>17s} {'regrasp s':>17s} {'total s':>17s} {'regrasps':>8s}")
    print(header + "\n" + " " * 41 + "   mean / median" * 3)
    for name in args.tasks:
        task = tasks.load(name)
        rows, invalid = [], 0
        for seed in range(args.runs):
            r = plan(task, seed=seed, timeout=args.timeout)
            if r.success and not ikswitch.validate(task, r).ok:
                invalid += 1
                continue
            if r.success:
                rows.append(r.stats)

        def col(key):
            v = [s[key] for s in rows]
            return f"{statistics.mean(v):7.3f} / {statistics.median(v):7.3f}" if v else "      - /       -"

        fails = statistics.mean([s["stage2_failures"] for s in rows]) if rows else float("nan")
        regr = statistics.mean([s["regrasps"] for s in rows]) if rows else float("nan")
        print(f"{name:8s} {task.max_regrasps:5d} {len(rows):4d}/{args.runs:<3d} {invalid:7d} {fails:8.2f} "
              f"{col('global_time')} {col('regrasp_time')} {col('total_time')} {regr:8.2f}")
        p = PAPER.get(name)
        if p:
            print(f"{'  paper':8s} {p[0]:5d} {'50/50':>8s} {'':7s} {p[1]:8.2f} {p[2]:7.2f}{'':10s} "
                  f"{p[3]:7.2f}{'':10s} {p[4]:7.2f}")


if __name__ == "__main__":
    main()
