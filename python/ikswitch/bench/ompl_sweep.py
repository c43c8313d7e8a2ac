"""The sweep for the strongest OMPL configuration (``ikswitch bench ompl-sweep``).

Every same-component query (:mod:`ikswitch.tasks.queries`) is planned with the
OMPL peer (``planner="ompl"``) over a grid of configurations, in two stages:

1. structure: each constrained state space (projected, atlas, tangent-bundle) with
   each planner (RRTConnect, KPIECE1, BiTRRT, LazyPRM, PRM), the extension
   ``range`` (OMPL's default, 0.1, 0.3, 1.0 rad; the connection radius of LazyPRM;
   PRM has none) and, for the planners that extend by interpolation, partial
   extension off and on; OMPL's delta 0.05 and lambda 2;
2. refinement: the best ``refine`` configurations of each class from stage 1 with
   delta 0.02, 0.05, 0.1 and lambda 1.5, 2, 4.

Each configuration runs ``seeds`` seeds on every query of a class, until it has
failed ``max_failures`` runs of that class (then it ranks below every configuration
that failed less). Configurations are ranked per class by runs solved, then by the
median CPU time of a run (the process's CPU time of the whole plan() call: set-up,
search and the path's densification and checks, failures counted at the timeout),
which depends less on other work on the machine than the wall time (both are
recorded). A PRM run counts the CPU time of its two threads.

Outputs in ``out``: ``sweep.json`` (every run), ``sweep.md`` (per class the best
configurations and the stock one) and, with ``write_tuned``, the tuned table
``ikswitch/peers/ompl_tuned.json`` that ``planner="ompl-tuned"`` reads.
"""

from __future__ import annotations

import itertools
import json
import os
import statistics
import time
from dataclasses import asdict, dataclass, field
from pathlib import Path

__all__ = ["SweepConfig", "stage1_configurations", "refinements", "run_sweep", "config_label", "STOCK_LABEL"]

SPACES = ("projected", "atlas", "tangent-bundle")
PLANNERS = ("RRTConnect", "KPIECE1", "BiTRRT", "LazyPRM", "PRM")
RANGES = (None, 0.1, 0.3, 1.0)
DELTAS = (0.02, 0.05, 0.1)
LAMBDAS = (1.5, 2.0, 4.0)
INTERPOLATING = ("RRTConnect", "BiTRRT")

STOCK_LABEL = "projected RRTConnect (OMPL's defaults)"


def stage1_configurations() -> list:
    """The structural grid: one parameter dict per configuration."""
    out = []
    for space, planner in itertools.product(SPACES, PLANNERS):
        ranges = (None,) if planner == "PRM" else RANGES
        partials = (False, True) if planner in INTERPOLATING else (None,)
        for r, p in itertools.product(ranges, partials):
            c = {"space": space, "algorithm": planner}
            if r is not None:
                c["range"] = r
            if p is not None:
                c["partial_extension"] = p
            out.append(c)
    return out


def refinements(config: dict) -> list:
    """``config`` with every delta and lambda of the refinement grid."""
    return [{**config, "delta": d, "lambda": lam} for d, lam in itertools.product(DELTAS, LAMBDAS)]


def config_label(c: dict) -> str:
    """A short name: ``atlas RRTConnect range=0.3 partial delta=0.05 lambda=2``."""
    if not c:
        return STOCK_LABEL
    parts = [c.get("space", "projected"), c.get("algorithm", "RRTConnect")]
    if "range" in c:
        parts.append(f"range={c['range']:g}")
    elif c.get("algorithm", "RRTConnect") != "PRM":
        parts.append("range=default")
    if c.get("partial_extension"):
        parts.append("partial")
    for k in ("delta", "lambda"):
        if k in c:
            parts.append(f"{k}={c[k]:g}")
    return " ".join(parts)


def _key(c: dict) -> str:
    return json.dumps(c, sort_keys=True)


@dataclass(frozen=True)
class SweepConfig:
    seeds: int = 3
    timeout: float = 5.0
    max_failures: int = 2
    refine: int = 3
    seed_start: int = 0
    #: Query names (None: every query of :func:`ikswitch.tasks.queries.query_names`).
    queries: tuple | None = None
    #: Stage-1 configurations (None: :func:`stage1_configurations`).
    configurations: list | None = field(default=None, compare=False)


def _run(task, config: dict, seed: int, timeout: float) -> dict:
    from ..planner import plan

    c0, w0 = time.process_time(), time.perf_counter()
    r = plan(task, seed=seed, timeout=timeout, max_regrasps=0, planner="ompl", **config)
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    rec = {"seed": seed, "success": bool(r.success), "status": r.status.split(":", 1)[0], "cpu_time": cpu,
           "wall_time": wall, "total_time": float(r.stats.get("total_time", wall)),
           "global_time": float(r.stats.get("global_time") or 0.0)}
    if r.success:
        rec.update(r.global_path.path_lengths())
    return rec


def _summary(runs: list, timeout: float) -> dict:
    ok = [r for r in runs if r["success"]]
    censored = sorted(r["cpu_time"] if r["success"] else timeout for r in runs)
    return {"runs": len(runs), "solved": len(ok),
            "median_cpu_time": statistics.median(censored) if censored else None,
            "median_wall_time": statistics.median([r["wall_time"] if r["success"] else timeout for r in runs])
            if runs else None,
            "median_solved_cpu_time": statistics.median([r["cpu_time"] for r in ok]) if ok else None}


def _rank_key(s: dict):
    # Fewest failures first (a configuration stopped early has run fewer), then CPU time.
    return (s["runs"] - s["solved"], -s["solved"], s["median_cpu_time"] if s["median_cpu_time"] is not None else 1e9)


def run_sweep(cfg: SweepConfig, out, log=print) -> dict:
    """Runs the sweep into ``out``; returns ``{"classes": {class: ranking}, ...}``."""
    from ..tasks.queries import query_class, queries

    out = Path(out)
    out.mkdir(parents=True, exist_ok=True)
    names = list(cfg.queries) if cfg.queries is not None else None
    tasks = queries(names)
    by_class: dict = {}
    for name, task in tasks.items():
        by_class.setdefault(query_class(name), []).append((name, task))
    seeds = list(range(cfg.seed_start, cfg.seed_start + cfg.seeds))
    stage1 = cfg.configurations if cfg.configurations is not None else stage1_configurations()
    results: dict = {}   # class -> config key -> {"config", "stage", "runs": [...]}
    loads = []

    def evaluate(cls, config, stage):
        key = _key(config)
        if key in results.setdefault(cls, {}):
            return
        runs, failures = [], 0
        for (name, task), seed in itertools.product(by_class[cls], seeds):
            if failures >= cfg.max_failures:
                break
            try:
                rec = _run(task, config, seed, cfg.timeout)
            except ValueError as e:   # a configuration the peer rejects (none in the grid)
                rec = {"seed": seed, "success": False, "status": f"error: {e}", "cpu_time": cfg.timeout,
                       "wall_time": 0.0, "total_time": 0.0, "global_time": 0.0}
            rec["query"] = name
            runs.append(rec)
            failures += not rec["success"]
        results[cls][key] = {"config": config, "stage": stage, "records": runs, **_summary(runs, cfg.timeout)}

    t0 = time.perf_counter()
    configs_all = [{}] + stage1   # OMPL as shipped first
    for cls in by_class:
        for k, config in enumerate(configs_all):
            evaluate(cls, config, 0 if not config else 1)
            s = results[cls][_key(config)]
            loads.append(os.getloadavg()[0])
            log(f"[{cls} {k + 1}/{len(configs_all)}] {config_label(config)}: {s['solved']}/{s['runs']} solved, "
                f"median CPU {s['median_cpu_time']:.4f} s")
        ranked = sorted((v for v in results[cls].values() if v["stage"] == 1), key=_rank_key)
        for best in ranked[: cfg.refine]:
            for config in refinements(best["config"]):
                evaluate(cls, config, 2)
                s = results[cls][_key(config)]
                log(f"[{cls} refine] {config_label(config)}: {s['solved']}/{s['runs']} solved, "
                    f"median CPU {s['median_cpu_time']:.4f} s")
    wall = time.perf_counter() - t0
    classes = {}
    for cls, res in results.items():
        ranked = sorted((v for v in res.values() if v["config"]), key=_rank_key)
        classes[cls] = {"queries": [n for n, _ in by_class[cls]], "best": ranked[0] if ranked else None,
                        "ranking": ranked, "stock": res[_key({})]}
    sweep = {"config": {k: v for k, v in asdict(cfg).items() if k != "configurations"}, "wall_time_s": wall,
             "load_average_1min": [min(loads), max(loads)] if loads else None, "classes": classes}
    with open(out / "sweep.json", "w") as f:
        json.dump(sweep, f, indent=1)
    return sweep


def tuned_table(sweep: dict, command: str) -> dict:
    """The ``ompl_tuned.json`` contents from a sweep: per class the best configuration,
    plus ``two-arm`` (the best over every two-arm class together)."""
    import datetime

    classes = {}
    for cls, c in sweep["classes"].items():
        b = c["best"]
        classes[cls] = {"params": b["config"], "label": config_label(b["config"]), "solved": b["solved"],
                        "runs": b["runs"], "median_cpu_time_s": b["median_cpu_time"], "queries": c["queries"]}
    # Two-arm: the configuration with the fewest failures, then the least CPU time, over
    # every two-arm class's runs (configurations every class ran).
    two = [cls for cls in sweep["classes"] if cls != "three-arm"]
    pooled: dict = {}
    for cls in two:
        for v in sweep["classes"][cls]["ranking"]:
            pooled.setdefault(_key(v["config"]), {"config": v["config"], "records": []})["records"].append(
                v["records"])
    candidates = []
    for p in pooled.values():
        if len(p["records"]) == len(two):
            runs = [r for rs in p["records"] for r in rs]
            candidates.append((p["config"], _summary(runs, sweep["config"]["timeout"])))
    if candidates:
        config, s = min(candidates, key=lambda cs: _rank_key(cs[1]))
        classes["two-arm"] = {"params": config, "label": config_label(config), "solved": s["solved"],
                              "runs": s["runs"], "median_cpu_time_s": s["median_cpu_time"], "queries": two}
    return {"command": command, "date": datetime.date.today().isoformat(),
            "load_average_1min": sweep.get("load_average_1min"), "sweep": sweep["config"], "classes": classes}


def sweep_markdown(sweep: dict, command: str, top: int = 5) -> str:
    cfg = sweep["config"]
    L = ["# OMPL sweep", "", f"Made by `{command}` ({sweep['wall_time_s'] / 60:.1f} min"
         + (f", 1-minute load average {sweep['load_average_1min'][0]:.1f}-{sweep['load_average_1min'][1]:.1f}"
            if sweep.get("load_average_1min") else "") + ").", "",
         f"{cfg['seeds']} seeds per query, timeout {cfg['timeout']:g} s, a configuration stops on a class after "
         f"{cfg['max_failures']} failed runs. Time: median CPU time of a run (plan() call), failures at the "
         "timeout.", ""]
    for cls, c in sweep["classes"].items():
        L += [f"## {cls} ({', '.join(c['queries'])})", "",
              "| rank | configuration | solved | median CPU (s) | median wall (s) |", "|---|---|---|---|---|"]
        rows = [("stock", c["stock"])] + [(str(i + 1), v) for i, v in enumerate(c["ranking"][:top])]
        for rank, v in rows:
            L.append(f"| {rank} | {config_label(v['config'])} | {v['solved']}/{v['runs']} | "
                     f"{v['median_cpu_time']:.4f} | {v['median_wall_time']:.4f} |")
        L.append("")
    return "\n".join(L) + "\n"
