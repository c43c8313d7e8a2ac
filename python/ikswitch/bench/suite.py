"""The benchmark suite (``ikswitch bench suite``): every benchmark of issue 6
in one run, each part in its own folder of ``out``, plus ``out/RESULTS.md``
(all tables, the command and the machine) and ``out/suite.json``.

Parts:

1. ``reference/<task>``: the reference tasks (lshape, chair) with the
   IK-switch planner at their regrasp limits (Table I of Xian et al. 2017);
2. ``limit0/<task>-<planner>``: both tasks with regrasp limit 0, the IK-switch
   planner and the OMPL baseline (ProjectedStateSpace + RRTConnect): neither
   should succeed, since the tasks need regrasps;
3. ``queries/<query>-<planner>``: the same-component queries
   (:mod:`ikswitch.tasks.queries`), both planners measured in this run, and
   the speed-up (ratio of the baseline's to the IK-switch planner's median
   total time, a failure counted at the timeout).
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

    def parts(self) -> list:
        """(folder, BenchConfig) of every part, in the order they run."""
        from ..tasks.queries import SAME_COMPONENT_MOVES

        common = {"jobs": self.jobs, "seed_start": self.seed_start}
        out = [(f"reference/{t}", BenchConfig(t, runs=self.runs, timeout=self.timeout, **common))
               for t in REFERENCE_TASKS]
        for t in REFERENCE_TASKS:
            for planner in ("ikswitch", "ompl-projected"):
                out.append((f"limit0/{t}-{planner}", BenchConfig(t, planner=planner, runs=self.runs_limit0,
                                                                 timeout=self.timeout_limit0, max_regrasps=0,
                                                                 **common)))
        for q in SAME_COMPONENT_MOVES:
            for planner in ("ikswitch", "ompl-projected"):
                out.append((f"queries/{q}-{planner}", BenchConfig(f"query:{q}", planner=planner, runs=self.query_runs,
                                                                  timeout=self.query_timeout, max_regrasps=0,
                                                                  **common)))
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
         "parameterisation), the paper's total is global + regrasp planning. Each part's folder holds its "
         "table, raw runs (CSV, JSON), box plots, machine and Planner Arena log.",
         "",
         f"## Reference tasks (Table I of Xian et al., RA-L 2017): {cfg.runs} runs, timeout {cfg.timeout:g} s",
         "", TABLE_HEADER]
    for t in REFERENCE_TASKS:
        L += table_rows(summaries[f"reference/{t}"], label=t)
    L += ["", f"## Regrasp limit 0: {cfg.runs_limit0} runs, timeout {cfg.timeout_limit0:g} s", "",
          "Both tasks need regrasps: with none allowed, neither planner should connect start and goal.", "",
          "| task | planner | solved | invalid | statuses | mean time (s) |", "|---|---|---|---|---|---|"]
    for t in REFERENCE_TASKS:
        for planner in ("ikswitch", "ompl-projected"):
            s = summaries[f"limit0/{t}-{planner}"]
            st = ", ".join(f"{k} {v}" for k, v in sorted(s["statuses"].items()))
            L.append(f"| {t} | {planner} | {s['successes']}/{s['runs']} | {s['invalid_plans']} | {st} "
                     f"| {fmt(s['mean_total_censored_s'], 2)} |")
    L += ["", f"## Same-component queries: {cfg.query_runs} runs, timeout {cfg.query_timeout:g} s, regrasp limit 0",
          "",
          "IK-switch planner (the complete plan: stage 1, no regrasp, post-processing) against the OMPL baseline "
          "(ProjectedStateSpace + RRTConnect, range 0.3; a geometric path without time law), both measured in "
          "this run. Speed-up: baseline median / IK-switch median of the total time, failures counted at the "
          "timeout.", "",
          "| query | ikswitch solved | ikswitch median / mean (s) | baseline solved | baseline median / mean (s) "
          "| speed-up (medians) | speed-up (means) |", "|---|---|---|---|---|---|---|"]
    from ..tasks.queries import SAME_COMPONENT_MOVES

    for q in SAME_COMPONENT_MOVES:
        a, o = summaries[f"queries/{q}-ikswitch"], summaries[f"queries/{q}-ompl-projected"]
        rm = _ratio(o["median_total_censored_s"], a["median_total_censored_s"])
        ra = _ratio(o["mean_total_censored_s"], a["mean_total_censored_s"])
        L.append(f"| {q} | {a['successes']}/{a['runs']} | {fmt(a['median_total_censored_s'], 4)} / "
                 f"{fmt(a['mean_total_censored_s'], 4)} | {o['successes']}/{o['runs']} | "
                 f"{fmt(o['median_total_censored_s'], 3)} / {fmt(o['mean_total_censored_s'], 3)} | "
                 f"{fmt(rm, 0)}x | {fmt(ra, 0)}x |")
    invalid = [(k, inv) for k, s in summaries.items() for inv in s["invalid"]]
    L += ["", "## Invalid plans", ""]
    if invalid:
        L += [f"- {k}, seed {inv['seed']}: " + "; ".join(inv["problems"][:2]) for k, inv in invalid]
    else:
        L.append(f"None: every one of the {sum(s['planner_successes'] for s in summaries.values())} planner "
                 "successes passed validation.")
    return "\n".join(L) + "\n"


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
