#!/usr/bin/env python3
"""IK-switch planner (regrasp limit 0) against the OMPL constrained baseline
(ProjectedStateSpace + RRTConnect, range 0.3) on the same-component queries
(ikswitch.tasks.queries), both measured in this one run.

    python benchmarks/bench_same_component.py [--seeds 20] [--timeout 30]

Prints per query: successes, median and mean planning time of each planner,
and the ratio of the medians.
"""

from __future__ import annotations

import argparse
import platform
import statistics

import ikswitch
from ikswitch.planner import plan
from ikswitch.tasks.queries import same_component_queries


def main():
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--seeds", type=int, default=20)
    ap.add_argument("--timeout", type=float, default=30.0)
    ap.add_argument("--baseline-range", type=float, default=0.3)
    args = ap.parse_args()
    print(f"ikswitch {ikswitch.__version__}, {platform.processor() or platform.machine()}, "
          f"{args.seeds} seeds, timeout {args.timeout:g} s, baseline range {args.baseline_range}")
    print(f"{'query':10s} {'planner':15s} {'solved':>7s} {'median s':>10s} {'mean s':>10s} {'invalid':>8s}")
    for name, task in same_component_queries().items():
        medians = {}
        for planner, params in [("ikswitch", {}), ("ompl-projected", {"range": args.baseline_range})]:
            times, solved, invalid = [], 0, 0
            for seed in range(args.seeds):
                r = plan(task, seed=seed, timeout=args.timeout, planner=planner, **params)
                ok = r.success and ikswitch.validate(task, r).ok
                solved += ok
                invalid += r.success and not ok
                # a failure counts at the timeout (censored)
                times.append(r.stats["total_time"] if ok else args.timeout)
            medians[planner] = statistics.median(times)
            print(f"{name:10s} {planner:15s} {solved:4d}/{args.seeds:<2d} {medians[planner]:10.4f} "
                  f"{statistics.mean(times):10.4f} {invalid:8d}")
        print(f"{name:10s} speed-up of the medians: {medians['ompl-projected'] / medians['ikswitch']:.0f}x")


if __name__ == "__main__":
    main()
