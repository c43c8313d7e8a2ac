"""The benchmark suite (``ikswitch bench suite``): every benchmark of issue 6
in one run, each part in its own folder of ``out``, plus ``out/RESULTS.md``
(all tables, the command and the machine) and ``out/suite.json``.

Parts:

1. ``reference/<task>``: the reference tasks (lshape, chair) with the
   IK-switch planner at their IK-switch limits (Table I of Xian et al. 2017);
2. ``limit0/<task>-<planner>``: both tasks with IK-switch limit 0, the IK-switch
   planner and the tuned OMPL peer (``ompl-tuned``, its two-arm configuration):
   neither should succeed, since the tasks need IK switches;
3. ``queries/<query>-<variant>``: every same-component query
   (:mod:`ikswitch.tasks.queries`, every class) with four variants measured in
   this run: the IK-switch planner with and without its path post-processing
   (``ikswitch``: shortcuts; ``ikswitch-raw``: ``shortcut_attempts=0``) and the
   tuned OMPL peer without and with OMPL's PathSimplifier (``ompl-tuned``,
   ``ompl-tuned-simplified``). The comparison is like with like: the raw
   variants against each other and the post-processed ones against each other,
   stage-1 (search) and total times, path lengths and plan durations; the
   speed-up is the ratio of the OMPL median to the IK-switch median (a failure
   counted at the timeout).
"""

from __future__ import annotations

import json
import time
from dataclasses import dataclass
from pathlib import Path

from .report import TABLE_HEADER, fmt, machine_info, table_rows, write_outputs
from .runner import BenchConfig, run_benchmark

__all__ = ["SuiteConfig", "run_suite", "REFERENCE_TASKS"]

REFERENCE_TASKS = ("lshape", "chair")

#: The variants of a same-component query: (folder suffix, planner, parameters,
#: post-processing). Raw against raw, post-processed against post-processed.
QUERY_VARIANTS = (
    ("ikswitch-raw", "ikswitch", {"shortcut_attempts": 0}, "none"),
    ("ompl-tuned", "ompl-tuned", {}, "none"),
    ("ikswitch", "ikswitch", {}, "own"),
    ("ompl-tuned-simplified", "ompl-tuned", {"simplify": True}, "own"),
)
LIMIT0_PLANNERS = ("ikswitch", "ompl-tuned")


@dataclass(frozen=True)
class SuiteConfig:
    runs: int = 50
    timeout: float = 30.0
    runs_limit0: int = 5
    timeout_limit0: float = 60.0
    query_runs: int = 20
    query_timeout: float = 30.0
    jobs: int = 1
    seed_start: int = 0
    #: Same-component queries to run (None: every query of every class).
    queries: tuple | None = None

    def parts(self) -> list:
        """(folder, BenchConfig) of every part, in the order they run."""
        from ..tasks.queries import query_names

        common = {"jobs": self.jobs, "seed_start": self.seed_start}
        out = [(f"reference/{t}", BenchConfig(t, runs=self.runs, timeout=self.timeout, **common))
               for t in REFERENCE_TASKS]
        for t in REFERENCE_TASKS:
            for planner in LIMIT0_PLANNERS:
                out.append((f"limit0/{t}-{planner}", BenchConfig(t, planner=planner, runs=self.runs_limit0,
                                                                 timeout=self.timeout_limit0, max_regrasps=0,
                                                                 **common)))
        for q in (query_names() if self.queries is None else self.queries):
            for suffix, planner, params, _ in QUERY_VARIANTS:
                out.append((f"queries/{q}-{suffix}", BenchConfig(f"query:{q}", planner=planner, runs=self.query_runs,
                                                                 timeout=self.query_timeout, max_regrasps=0,
                                                                 params=dict(params), **common)))
        return out

    def check(self) -> None:
        for _, cfg in self.parts():
            cfg.check()


def _ratio(a, b):
    return a / b if a is not None and b else None


def _source(machine: dict) -> str:
    src = machine.get("source") or {}
    if not src.get("commit"):
        return "not a git checkout"
    return f"commit {src['commit']}" + (" with uncommitted changes" if src.get("dirty") else "")


def results_markdown(cfg: SuiteConfig, summaries: dict, machine: dict, command: str, wall: float) -> str:
    b = machine.get("build", {})
    loads = [x for s in summaries.values() for x in s["load_average_1min"] if x is not None]
    L = ["# ikswitch benchmark results", "",
         f"Made by `{command}` ({wall / 60:.1f} min wall time, started {next(iter(summaries.values()))['started']}).",
         "",
         f"Machine: {machine['cpu']}, {machine['cpus_usable']} usable CPU(s) of {machine['cpus']}, {machine['os']}, "
         f"Python {machine['python']}, numpy {machine['versions'].get('numpy')}. Build: ikswitch "
         f"{b.get('version')} {b.get('build_type')} ({b.get('compiler')}), OMPL {b.get('ompl')}, FCL {b.get('fcl')}, "
         f"KDL {b.get('kdl')}, Eigen {b.get('eigen')}, Clp {b.get('clp')}; source {_source(machine)}. "
         f"{cfg.jobs} job(s)"
         + (f"; 1-minute load average {min(loads):.1f}-{max(loads):.1f} during the run." if loads else "."),
         "",
         "Every planner success is re-checked with `ikswitch.validate`; a plan that fails it counts as a failure. "
         "Time statistics are over the successful runs; our total includes post-processing (shortcuts and time "
         "parameterisation), the paper's total is global + IK-switch planning. Each part's folder holds its "
         "table, raw runs (CSV, JSON), box plots, machine and Planner Arena log.",
         "",
         f"## Reference tasks (Table I of Xian et al., RA-L 2017): {cfg.runs} runs, timeout {cfg.timeout:g} s",
         "", TABLE_HEADER]
    for t in REFERENCE_TASKS:
        L += table_rows(summaries[f"reference/{t}"], label=t)
    L += ["", f"## IK-switch limit 0: {cfg.runs_limit0} runs, timeout {cfg.timeout_limit0:g} s", "",
          "Each planner from the task's start to its goal without an IK switch: the L-shape's goal is its goal pose "
          "(any collision-free IK combination there), the chair's its designated goal configuration. A success "
          "is a path that needs no IK switch, validated.", "",
          "| task | planner | solved | invalid | statuses | mean time (s) |", "|---|---|---|---|---|---|"]
    for t in REFERENCE_TASKS:
        for planner in LIMIT0_PLANNERS:
            s = summaries[f"limit0/{t}-{planner}"]
            st = ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items()))
            L.append(f"| {t} | {planner} | {s['successes']}/{s['runs']} | {s['invalid_plans']} | {st} "
                     f"| {fmt(s['mean_total_censored_s'], 2)} |")
    L += ["", f"## Same-component queries: {cfg.query_runs} runs, timeout {cfg.query_timeout:g} s, IK-switch limit 0",
          ""] + query_tables(summaries)
    invalid = [(k, inv) for k, s in summaries.items() for inv in s["invalid"]]
    L += ["", "## Invalid plans", ""]
    if invalid:
        L += [f"- {k}, seed {inv['seed']}: " + "; ".join(inv["problems"][:2]) for k, inv in invalid]
    else:
        L.append(f"None: every one of the {sum(s['planner_successes'] for s in summaries.values())} planner "
                 "successes passed validation.")
    return "\n".join(L) + "\n"


def _speedup(x) -> str:
    """A ratio as a speed-up: 12x, 1.5x, 0.31x (the OMPL peer faster)."""
    if x is None:
        return "-"
    return f"{x:.0f}x" if x >= 10 else f"{x:.2g}x"


def _med(s, key):
    return s.get(f"median_{key}")


def query_tables(summaries: dict) -> list:
    """The same-component query tables (Markdown lines): per query and post-processing,
    the IK-switch planner beside the tuned OMPL peer, and per class the medians."""
    from ..tasks.queries import query_class, query_names

    L = ["Every query designates its goal configuration; both planners plan from the same start to it. "
         "Stage 1: the search (the IK-switch planner's stage 1; OMPL's solve()); total: the whole plan() call "
         "(set-up, search, the path's post-processing: the IK-switch planner's shortcuts and time "
         "parameterisation, OMPL's simplification and the densified, re-checked path). Raw: no path "
         "shortening on either side (`ikswitch-raw`: `shortcut_attempts=0`; OMPL without PathSimplifier); "
         "post-processed: each planner's own shortening (the IK-switch planner's re-tracked shortcuts; OMPL's "
         "PathSimplifier). Medians over the successful runs; CPU: the process's CPU time of the plan() call "
         "(less sensitive than the wall-clock times to other work on the machine); speed-up: OMPL median / "
         "IK-switch median of the total and of the CPU time, failures counted at the timeout. Path lengths: "
         "joint space (all arms' joints stacked, rad), "
         "the object's travel (m) and rotation (deg). Plan duration: both planners' paths timed by the "
         "same timing stage (ikswitch.timing: TOPP-RA within the scaled joint limits and the object speed "
         "limits; part of the total).", "",
         "| query | class | post-processing | planner | solved | stage 1 (s) | total (s) | CPU (s) "
         "| speed-up (total / CPU) | joint path (rad) | object path (m / deg) | plan duration (s) |",
         "|---|---|---|---|---|---|---|---|---|---|---|---|"]
    per_class: dict = {}
    for q in query_names():
        cls = query_class(q)
        for post, (a_key, o_key) in (("none", ("ikswitch-raw", "ompl-tuned")),
                                     ("own", ("ikswitch", "ompl-tuned-simplified"))):
            a, o = summaries.get(f"queries/{q}-{a_key}"), summaries.get(f"queries/{q}-{o_key}")
            if a is None or o is None:
                continue
            ratio = _ratio(o["median_total_censored_s"], a["median_total_censored_s"])
            cpu_ratio = _ratio(o.get("median_cpu_censored_s"), a.get("median_cpu_censored_s"))
            per_class.setdefault((cls, post), []).append((a, o, ratio, cpu_ratio))
            for label, s in (("ikswitch", a), ("ompl-tuned", o)):
                rot = _med(s, "path_length_object_rotation")
                L.append(f"| {q} | {cls} | {'raw' if post == 'none' else 'post-processed'} | {label} "
                         f"| {s['successes']}/{s['runs']} | {fmt(_med(s, 'global_s'), 4)} | {fmt(_med(s, 'total_s'), 4)} "
                         f"| {fmt(_med(s, 'cpu_s'), 4)} "
                         f"| {_speedup(ratio) + ' / ' + _speedup(cpu_ratio) if label == 'ikswitch' else ''} "
                         f"| {fmt(_med(s, 'path_length_joint'), 2)} | {fmt(_med(s, 'path_length_object'), 3)} / "
                         f"{fmt(None if rot is None else rot * 57.29577951308232, 1)} "
                         f"| {fmt(s.get('median_plan_duration_s'), 2)} |")
    L += ["", "Per class (medians over the queries of the class of each query's median; solved: runs over all "
          "queries):", "",
          "| class | post-processing | ikswitch solved | OMPL tuned solved | ikswitch stage 1 / total / CPU (s) "
          "| OMPL tuned stage 1 / total / CPU (s) | speed-up (total / CPU, median of the queries) |",
          "|---|---|---|---|---|---|---|"]
    import statistics

    def mid(v):
        v = [x for x in v if x is not None]
        return statistics.median(v) if v else None

    for (cls, post), rows in per_class.items():
        a_ok = sum(r[0]["successes"] for r in rows)
        o_ok = sum(r[1]["successes"] for r in rows)
        n = sum(r[0]["runs"] for r in rows)

        def three(i):
            return " / ".join(fmt(mid([_med(r[i], k) for r in rows]), 4) for k in ("global_s", "total_s", "cpu_s"))

        L.append(f"| {cls} | {'raw' if post == 'none' else 'post-processed'} | {a_ok}/{n} | {o_ok}/{n} "
                 f"| {three(0)} | {three(1)} "
                 f"| {_speedup(mid([r[2] for r in rows]))} / {_speedup(mid([r[3] for r in rows]))} |")
    configs = sorted({c for k, s in summaries.items() if k.startswith("queries/") and "ompl" in k
                      for c in s.get("configurations", [])})
    if configs:
        L += ["", "OMPL configurations run (`ompl-tuned`, from `ikswitch/peers/ompl_tuned.json`):", ""]
        L += [f"- `{c}`" for c in configs]
    return L


def run_suite(cfg: SuiteConfig, out, command: str, progress: bool = True, log=print) -> dict:
    """Runs every part into ``out``; returns ``{part: summary}``."""
    cfg.check()
    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    machine = machine_info()
    summaries = {}
    t0 = time.perf_counter()
    parts = cfg.parts()
    for k, (folder, bc) in enumerate(parts):
        log(f"[{k + 1}/{len(parts)}] {folder}: {bc.planner}, {bc.runs} runs, timeout {bc.timeout:g} s")
        result = run_benchmark(bc, progress=progress, label=folder)
        s = write_outputs(result, out / folder, machine, command=command)
        summaries[folder] = s
        log(f"    {s['successes']}/{s['runs']} solved, {s['invalid_plans']} invalid, mean total "
            f"{fmt(s['mean_total_s'])} s, median {fmt(s['median_total_s'])} s")
    wall = time.perf_counter() - t0
    page = results_markdown(cfg, summaries, machine, command, wall)
    (out / "RESULTS.md").write_text(page)
    compact = {k: {key: v for key, v in s.items() if key != "machine"} for k, s in summaries.items()}
    with open(out / "suite.json", "w") as f:
        json.dump({"command": command, "wall_time_s": wall, "machine": machine, "parts": compact,
                   "config": cfg.__dict__}, f, indent=1)
    return summaries
