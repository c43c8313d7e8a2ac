#!/usr/bin/env python3
"""The IK-switch planner on cases it was not tuned for, at every switch limit.

    python benchmarks/untuned_limits.py [--cases bar-a,tshape-a,...] [--limits 0,1,2,3,4]
                                        [--runs 20] [--timeout 10] [--seed-start 0] [--out DIR]

Runs ``ikswitch bench`` (every success validated) on each case of
``benchmarks/untuned/`` (task files written by ``benchmarks/untuned/generate.py``)
and each switch limit, and prints one table: success rate, mean planning time
of all runs (a failure counted at the timeout) and of the successes, stage-2
failures per success (the failed IK-switch plans of all runs per successful
run), the mean share of the time spent in stage 2, and the planner's own
counters. What it checks: a higher switch limit must not make planning slower
or rarer, and where a path without any switch exists (``bar-free``) the limit
must not matter. Each benchmark's own files go into ``--out/<case>-<limit>/``
(default ``out/bench/untuned``).
"""

from __future__ import annotations

import argparse
import json
import statistics
import sys
from pathlib import Path

HERE = Path(__file__).resolve().parent
CASES = ["bar-a", "bar-free", "tshape-a", "tshape-b", "lshape2-a", "lshape2-b"]


def main(argv=None) -> int:
    from ikswitch.bench.report import fmt, write_outputs
    from ikswitch.bench.runner import BenchConfig, run_benchmark

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--cases", default=",".join(CASES))
    ap.add_argument("--limits", default="0,1,2,3,4")
    ap.add_argument("--runs", type=int, default=20)
    ap.add_argument("--timeout", type=float, default=10.0)
    ap.add_argument("--seed-start", type=int, default=0)
    ap.add_argument("--out", default="out/bench/untuned")
    ap.add_argument("--param", action="append", default=[], metavar="KEY=VALUE",
                    help="planner parameter for every run (JSON value), e.g. stage1_share=0")
    args = ap.parse_args(argv)
    params = {}
    for item in args.param:
        key, _, value = item.partition("=")
        params[key] = json.loads(value)
    rows = []
    for case in args.cases.split(","):
        path = HERE / "untuned" / f"{case}.yaml"
        if not path.is_file():
            print(f"no case {case!r}: run benchmarks/untuned/generate.py first", file=sys.stderr)
            return 2
        for limit in (int(x) for x in args.limits.split(",")):
            cfg = BenchConfig(str(path), runs=args.runs, timeout=args.timeout, max_regrasps=limit,
                              seed_start=args.seed_start, params=params)
            result = run_benchmark(cfg, progress=False)
            s = write_outputs(result, Path(args.out) / f"{case}-{limit}")
            recs = result.records
            ok = [r for r in recs if r["success"]]
            per_success = sum(r["stage2_failures"] for r in recs) / len(ok) if ok else None
            share = [r["regrasp_time"] / r["total_time"] for r in recs if r["total_time"] and r["regrasp_time"] is not None]
            rows.append(f"| {case} | {limit} | {len(ok)}/{len(recs)} | {fmt(s['mean_total_censored_s'], 2)} "
                        f"| {fmt(s['mean_total_s'], 2)} | {fmt(per_success, 1)} "
                        f"| {fmt(statistics.fmean(share) if share else None, 2)} |")
            print(rows[-1], flush=True)
    print("\n| case | switch limit | success | mean time, all runs (s) | mean time, successes (s) "
          "| stage-2 failures per success | stage-2 share of the time |")
    print("|---|---|---|---|---|---|---|")
    print("\n".join(rows))
    return 0


if __name__ == "__main__":
    sys.exit(main())
