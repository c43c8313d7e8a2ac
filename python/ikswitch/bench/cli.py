"""``ikswitch bench``: the command line of the benchmarks (registered by
:func:`add_parser` in :mod:`ikswitch.cli`).

    ikswitch bench TASK [--runs 50] [--timeout 30] [--planner ikswitch|ompl|ompl-projected|ompl-tuned|hpp]
                        [--max-regrasps R]
                        [--param KEY=VALUE] [--jobs N | --ray [ADDRESS]] [--out DIR] [--seed-start S]
    ikswitch bench suite [--runs 50] [--timeout 30] [--runs-limit0 5] [--timeout-limit0 60]
                         [--query-runs 20] [--query-timeout 30] [--jobs N] [--out DIR] [--seed-start S]
    ikswitch bench ompl-sweep [--sweep-seeds 3] [--timeout 5] [--max-failures 2] [--refine 3]
                              [--queries NAME ...] [--out DIR] [--seed-start S] [--write-tuned]

Exit status: 0 when the benchmark ran and every planner success passed
validation, 1 when some plan failed validation (counted as a failure and
reported), 2 for bad arguments, 130 when interrupted.
"""

from __future__ import annotations

import argparse
import json
import math
import re
import shlex
import sys
from pathlib import Path

from ..planner import PLANNERS

__all__ = ["add_parser", "run"]

SUITE_DEFAULTS = {"runs_limit0": 5, "timeout_limit0": 60.0, "query_runs": 20}


def _int_at_least(minimum: int, what: str):
    """An argparse type: an integer >= minimum, else the error 'must be WHAT'."""
    def parse(text):
        try:
            v = int(text)
        except ValueError:
            v = None
        if v is None or v < minimum:
            raise argparse.ArgumentTypeError(f"must be {what}, got {text!r}") from None
        return v
    return parse


_positive_int = _int_at_least(1, "a positive integer")
_nonneg_int = _int_at_least(0, "a non-negative integer")


def _positive_seconds(text):
    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"must be a positive number of seconds, got {text!r}")
    return v


def _param(item):
    key, eq, value = item.partition("=")
    if not eq or not key.strip():
        raise argparse.ArgumentTypeError(f"expects KEY=VALUE, got {item!r}")
    value = value.strip()
    try:
        parsed = json.loads(value)
    except json.JSONDecodeError:
        parsed = value
    return key.strip(), parsed


def add_parser(sub) -> argparse.ArgumentParser:
    """Adds the ``bench`` subcommand to an argparse subparsers object."""
    p = sub.add_parser(
        "bench", help="benchmark a planner on a task over many seeds, or run the whole suite ('bench suite')",
        description="Runs a planner on TASK over --runs seeds (every success validated) and writes into --out: "
                    "table.md (the layout of Table I of Xian et al. 2017, the paper's row beside ours for the "
                    "reference tasks), summary.json, runs.csv and runs.json, times.png (box plots), machine.json and "
                    "ompl_benchmark.log (for ompl_benchmark_statistics.py / Planner Arena). 'bench suite' runs the "
                    "reference tasks, both with IK-switch limit 0 for both planners, and the same-component queries, "
                    "each into a folder of --out, and writes RESULTS.md.",
        epilog="TASK: a built-in task (lshape, chair), a YAML task file, or query:NAME for a same-component query "
               "(query:lshape-a, query:lshape-b, query:chair-a, query:chair-b). Exit status 1 when a plan failed "
               "validation, 2 for bad arguments.")
    p.add_argument("task", metavar="TASK|suite|ompl-sweep")
    p.add_argument("--runs", type=_positive_int, default=50, help="seeds per benchmark (default 50)")
    p.add_argument("--timeout", type=_positive_seconds, default=None,
                   help="seconds per run (default 30; ompl-sweep: 5)")
    p.add_argument("--jobs", type=_positive_int, default=1, help="worker processes (default 1)")
    p.add_argument("--ray", nargs="?", const="local", default=None, metavar="ADDRESS",
                   help="run the seeds as Ray tasks (needs 'pip install ikswitch[ray]'): on a local Ray instance "
                        "started for the benchmark, or on the cluster at ADDRESS (auto, HOST:PORT, ray://HOST:PORT; "
                        "every node must have ikswitch installed); a lost worker's seed is run again and reported")
    p.add_argument("--ray-retries", type=_nonneg_int, default=None,
                   help="with --ray: times a seed whose worker or node was lost is run again (default 2)")
    p.add_argument("--out", help="output folder (default out/bench/<task>-<planner>, or out/bench/suite)")
    p.add_argument("--seed-start", type=_nonneg_int, default=0, help="first seed (default 0)")
    p.add_argument("--quiet", action="store_true", help="no progress bar")
    t = p.add_argument_group("single benchmark")
    t.add_argument("--planner", choices=list(PLANNERS), default=None,
                   help="default ikswitch; ompl: OMPL's constrained planning configured by --param (stock OMPL "
                        "without), ompl-projected: the project's OMPL baseline, ompl-tuned: the best OMPL "
                        "configuration of the sweep for the query's class (ikswitch.peers.ompl); hpp: HPP's "
                        "manipulation planner (needs 'pip install ikswitch[peers]'), --param sets its parameters "
                        "(ikswitch.peers.hpp.DEFAULT_PARAMS)")
    t.add_argument("--max-regrasps", type=_nonneg_int, default=None,
                   help="the largest number of IK switches of a run (default: the task's max_regrasps; "
                        "the OMPL peer: 0)")
    t.add_argument("--param", type=_param, action="append", metavar="KEY=VALUE",
                   help="planner parameter (repeatable); for the OMPL peer see ikswitch.peers.ompl.PARAMETERS")
    s = p.add_argument_group("suite")
    s.add_argument("--runs-limit0", type=_positive_int, default=None,
                   help=f"runs of the IK-switch-limit-0 parts (default {SUITE_DEFAULTS['runs_limit0']})")
    s.add_argument("--timeout-limit0", type=_positive_seconds, default=None,
                   help=f"timeout of the IK-switch-limit-0 parts (default {SUITE_DEFAULTS['timeout_limit0']:g} s)")
    s.add_argument("--query-runs", type=_positive_int, default=None,
                   help=f"runs per same-component query and planner (default {SUITE_DEFAULTS['query_runs']})")
    s.add_argument("--query-timeout", type=_positive_seconds, default=None,
                   help="timeout of the same-component queries (default: --timeout)")
    w = p.add_argument_group("ompl-sweep (the strongest OMPL configuration per query class, "
                             "ikswitch.bench.ompl_sweep)")
    w.add_argument("--sweep-seeds", type=_positive_int, default=None, help="seeds per query and configuration "
                   "(default 3)")
    w.add_argument("--max-failures", type=_positive_int, default=None,
                   help="failed runs after which a configuration stops on a class (default 2)")
    w.add_argument("--refine", type=_nonneg_int, default=None,
                   help="best configurations per class refined over delta and lambda (default 3)")
    w.add_argument("--queries", nargs="+", default=None, metavar="NAME",
                   help="same-component queries to sweep or, for 'suite', to benchmark (default all)")
    w.add_argument("--write-tuned", action="store_true",
                   help="write the best configuration per class to ikswitch/peers/ompl_tuned.json "
                        "(what --planner ompl-tuned reads)")
    p.set_defaults(func=run)
    return p


def _slug(ref: str) -> str:
    return re.sub(r"[^A-Za-z0-9_.-]+", "-", Path(ref).stem if ref.endswith((".yaml", ".yml")) else ref).strip("-")


def _fail(msg: str) -> int:
    print(f"ikswitch bench: error: {msg}", file=sys.stderr)
    return 2


def run(args) -> int:
    from ..peers.hpp import MissingExtraError

    if args.timeout is None and args.task != "ompl-sweep":
        args.timeout = 30.0
    try:
        if args.task == "suite":
            return _run_suite(args)
        if args.task == "ompl-sweep":
            return _run_sweep(args)
        return _run_task(args)
    except KeyboardInterrupt:
        print("\nikswitch bench: interrupted", file=sys.stderr)
        return 130
    except (ValueError, OSError, RuntimeError, MissingExtraError) as e:
        return _fail(str(e))


SWEEP_OPTIONS = ("sweep_seeds", "max_failures", "refine", "queries")


def _sweep_only(args) -> list:
    return [f"--{k.replace('_', '-')}" for k in SWEEP_OPTIONS if getattr(args, k) is not None] + (
        ["--write-tuned"] if args.write_tuned else [])


def _run_sweep(args) -> int:
    from .ompl_sweep import SweepConfig, run_sweep, sweep_markdown, tuned_table

    other = [flag for flag, v in (("--planner", args.planner), ("--max-regrasps", args.max_regrasps),
                                  ("--param", args.param), ("--ray", args.ray), ("--ray-retries", args.ray_retries))
             if v is not None] + [f"--{k.replace('_', '-')}" for k in ("runs_limit0", "timeout_limit0",
                                                                          "query_runs", "query_timeout")
                                  if getattr(args, k) is not None]
    if other or args.jobs != 1 or args.runs != 50:
        flags = other + (["--jobs"] if args.jobs != 1 else []) + (["--runs"] if args.runs != 50 else [])
        return _fail(f"{', '.join(flags)}: not for 'ikswitch bench ompl-sweep' (it runs the OMPL peer serially; "
                     "--sweep-seeds sets the seeds per query)")
    from ..tasks.queries import query_names

    if args.queries is not None:
        unknown = [q for q in args.queries if q not in query_names()]
        if unknown:
            return _fail(f"no same-component query {unknown[0]!r}; queries: {', '.join(query_names())}")
    timeout = 5.0 if args.timeout is None else args.timeout
    cfg = SweepConfig(seeds=args.sweep_seeds or 3, timeout=timeout, max_failures=args.max_failures or 2,
                      refine=3 if args.refine is None else args.refine, seed_start=args.seed_start,
                      queries=None if args.queries is None else tuple(args.queries))
    out = Path(args.out or "out/bench/ompl-sweep")
    cmd = ["ikswitch", "bench", "ompl-sweep", "--sweep-seeds", str(cfg.seeds), "--timeout", f"{cfg.timeout:g}",
           "--max-failures", str(cfg.max_failures), "--refine", str(cfg.refine), "--seed-start", str(cfg.seed_start)]
    if cfg.queries is not None:
        cmd += ["--queries", *cfg.queries]
    cmd += ["--out", str(out)] + (["--write-tuned"] if args.write_tuned else [])
    command = shlex.join(cmd)
    log = (lambda m: None) if args.quiet else (lambda m: print(m, file=sys.stderr, flush=True))
    sweep = run_sweep(cfg, out, log=log)
    page = sweep_markdown(sweep, command)
    (out / "sweep.md").write_text(page)
    print(page)
    if args.write_tuned:
        from ..peers.ompl import TUNED_FILE

        TUNED_FILE.write_text(json.dumps(tuned_table(sweep, command), indent=1) + "\n")
        print(f"wrote {TUNED_FILE}")
    print(f"written to {out}/: sweep.md sweep.json")
    return 0


def _run_task(args) -> int:
    from .report import write_outputs
    from .runner import BenchConfig, run_benchmark

    suite_only = [f"--{k.replace('_', '-')}" for k in ("runs_limit0", "timeout_limit0", "query_runs", "query_timeout")
                  if getattr(args, k) is not None] + _sweep_only(args)
    if suite_only:
        return _fail(f"{', '.join(suite_only)}: only for 'ikswitch bench suite' or 'ompl-sweep'")
    planner = args.planner or "ikswitch"
    params = dict(args.param or [])
    if args.ray_retries is not None and args.ray is None:
        return _fail("--ray-retries: only with --ray")
    ray_kw = {} if args.ray is None else {"ray": args.ray, "ray_retries": args.ray_retries}
    cfg = BenchConfig(args.task, planner=planner, runs=args.runs, timeout=args.timeout,
                      max_regrasps=args.max_regrasps, seed_start=args.seed_start, jobs=args.jobs, params=params,
                      **ray_kw)
    cfg.check()
    out = Path(args.out or f"out/bench/{_slug(args.task)}-{planner}")
    cmd = ["ikswitch", "bench", args.task, "--planner", planner, "--runs", str(args.runs), "--timeout",
           f"{args.timeout:g}", "--seed-start", str(args.seed_start)]
    cmd += ["--jobs", str(args.jobs)] if cfg.ray is None else (
        ["--ray"] + ([] if cfg.ray == "local" else [cfg.ray])
        + ([] if cfg.ray_retries is None else ["--ray-retries", str(cfg.ray_retries)]))
    if args.max_regrasps is not None:
        cmd += ["--max-regrasps", str(args.max_regrasps)]
    for k, v in params.items():
        cmd += ["--param", f"{k}={json.dumps(v)}"]
    cmd += ["--out", str(out)]
    command = shlex.join(cmd)
    result = run_benchmark(cfg, progress=not args.quiet)
    s = write_outputs(result, out, command=command)
    print((out / "table.md").read_text())
    print(f"written to {out}/: table.md summary.json runs.csv runs.json times.png machine.json ompl_benchmark.log")
    if s["invalid_plans"]:
        print(f"ikswitch bench: {s['invalid_plans']} plan(s) failed validation (seeds "
              f"{', '.join(str(i['seed']) for i in s['invalid'])}); counted as failures", file=sys.stderr)
        return 1
    return 0


def _run_suite(args) -> int:
    from .suite import SuiteConfig, run_suite

    single = [flag for flag, v in (("--planner", args.planner), ("--max-regrasps", args.max_regrasps),
                                   ("--param", args.param), ("--ray", args.ray), ("--ray-retries", args.ray_retries))
              if v is not None]
    single += [f for f in _sweep_only(args) if f != "--queries"]
    if single:
        return _fail(f"{', '.join(single)}: not for 'ikswitch bench suite' (it runs both planners at the "
                     "IK-switch limits it lists)")
    get = lambda k: getattr(args, k) if getattr(args, k) is not None else SUITE_DEFAULTS.get(k)  # noqa: E731
    cfg = SuiteConfig(runs=args.runs, timeout=args.timeout, runs_limit0=get("runs_limit0"),
                      timeout_limit0=get("timeout_limit0"), query_runs=get("query_runs"),
                      query_timeout=args.query_timeout if args.query_timeout is not None else args.timeout,
                      jobs=args.jobs, seed_start=args.seed_start,
                      queries=None if args.queries is None else tuple(args.queries))
    from ..tasks.queries import query_names

    unknown = [q for q in (args.queries or []) if q not in query_names()]
    if unknown:
        return _fail(f"no same-component query {unknown[0]!r}; queries: {', '.join(query_names())}")
    out = Path(args.out or "out/bench/suite")
    command = shlex.join(["ikswitch", "bench", "suite", "--runs", str(cfg.runs), "--timeout", f"{cfg.timeout:g}",
                          "--runs-limit0", str(cfg.runs_limit0), "--timeout-limit0", f"{cfg.timeout_limit0:g}",
                          "--query-runs", str(cfg.query_runs), "--query-timeout", f"{cfg.query_timeout:g}",
                          "--seed-start", str(cfg.seed_start), "--jobs", str(cfg.jobs), "--out", str(out)]
                         + ([] if cfg.queries is None else ["--queries", *cfg.queries]))
    summaries = run_suite(cfg, out, command, progress=not args.quiet,
                          log=lambda m: print(m, file=sys.stderr, flush=True))
    print((out / "RESULTS.md").read_text())
    print(f"written to {out}/: RESULTS.md, suite.json and one folder per part")
    invalid = sum(s["invalid_plans"] for s in summaries.values())
    if invalid:
        print(f"ikswitch bench: {invalid} plan(s) failed validation; see {out / 'RESULTS.md'}", file=sys.stderr)
        return 1
    return 0
