"""Running a planner over seeds: :func:`run_benchmark`.

Every run is one call of :func:`ikswitch.planner.plan` with its own seed; a
run the planner reports as solved is re-checked with :func:`ikswitch.validate`
and counts as a success only when that check passes. Runs go serially, in
``jobs`` worker processes (each loads the task once), or as Ray tasks on a
local Ray instance or a cluster (``ray``, :mod:`.ray_runner`); the records come
back ordered by seed in every case.
"""

from __future__ import annotations

import math
import multiprocessing
import os
import sys
import time
from concurrent.futures import ProcessPoolExecutor, as_completed
from dataclasses import asdict, dataclass, field

from ..peers.ompl import OMPL_PLANNERS
from ..planner import PLANNERS

__all__ = ["BenchConfig", "BenchResult", "resolve_task", "run_benchmark", "run_one", "QUERY_PREFIX"]

QUERY_PREFIX = "query:"

# How many validation problems of an invalid plan a record keeps.
MAX_PROBLEMS = 5


def resolve_task(ref: str):
    """The task a benchmark names: a built-in task (``lshape``, ``chair``), a
    YAML task file, or ``query:NAME`` for a same-component query of any class
    (:mod:`ikswitch.tasks.queries`)."""
    from .. import tasks

    ref = str(ref)
    if ref.startswith(QUERY_PREFIX):
        from ..tasks.queries import queries, query_names

        name = ref[len(QUERY_PREFIX):]
        if name not in query_names():
            raise ValueError(f"no same-component query {name!r}; queries: "
                             + ", ".join(QUERY_PREFIX + n for n in query_names()))
        return queries([name])[name]
    return tasks.load(ref)


def _is_int(x) -> bool:
    return isinstance(x, int) and not isinstance(x, bool)


@dataclass(frozen=True)
class BenchConfig:
    """What to benchmark. ``task`` is a reference for :func:`resolve_task`;
    ``max_regrasps`` None means the task's limit (the baseline plans without
    IK switches: 0); ``params`` override planner parameters."""

    task: str
    planner: str = "ikswitch"
    runs: int = 50
    timeout: float = 30.0
    max_regrasps: int | None = None
    seed_start: int = 0
    jobs: int = 1
    params: dict = field(default_factory=dict)
    #: Run the seeds as Ray tasks: None (no Ray), ``"local"`` (a local Ray instance
    #: started for the benchmark) or a cluster address (``auto``, ``HOST:PORT``,
    #: ``ray://HOST:PORT``); see :mod:`.ray_runner`.
    ray: str | None = None
    #: With Ray: how many times a seed whose worker or node was lost is run again
    #: (None: 2).
    ray_retries: int | None = None

    def check(self) -> None:
        """Raises ValueError naming the first bad field (MissingExtraError, an
        ImportError, when the planner's optional extra is not installed)."""
        if self.planner not in PLANNERS:
            raise ValueError(f"unknown planner {self.planner!r}; choose one of {', '.join(PLANNERS)}")
        if self.planner == "hpp":
            from ..peers.hpp import hpp_library_dir

            hpp_library_dir()
        if not _is_int(self.runs) or self.runs < 1:
            raise ValueError(f"runs must be a positive integer, got {self.runs!r}")
        if (isinstance(self.timeout, bool) or not isinstance(self.timeout, (int, float))
                or not math.isfinite(self.timeout) or self.timeout <= 0):
            raise ValueError(f"timeout must be a positive number of seconds, got {self.timeout!r}")
        if self.max_regrasps is not None and (not _is_int(self.max_regrasps) or self.max_regrasps < 0):
            raise ValueError(f"max_regrasps must be a non-negative integer, got {self.max_regrasps!r}")
        if self.planner in OMPL_PLANNERS and self.max_regrasps not in (None, 0):
            raise ValueError(f"the OMPL peer ({self.planner}) plans without regrasps: max_regrasps must be 0 or "
                             f"omitted, got {self.max_regrasps}")
        if not _is_int(self.seed_start) or self.seed_start < 0:
            raise ValueError(f"seed_start must be a non-negative integer, got {self.seed_start!r}")
        if not _is_int(self.jobs) or self.jobs < 1:
            raise ValueError(f"jobs must be a positive integer, got {self.jobs!r}")
        if not isinstance(self.params, dict):
            raise ValueError(f"params must be a dict, got {type(self.params).__name__}")
        if self.ray is not None and (not isinstance(self.ray, str) or not self.ray.strip()):
            raise ValueError(f"ray must be 'local' or a Ray cluster address, got {self.ray!r}")
        if self.ray is not None and self.jobs != 1:
            raise ValueError("jobs runs seeds in worker processes of this machine; with ray, Ray schedules them "
                             "on its CPUs (a local instance: all of this machine's): give one or the other")
        if self.ray_retries is not None:
            if self.ray is None:
                raise ValueError("ray_retries applies to Ray runs only: give ray too")
            if not _is_int(self.ray_retries) or self.ray_retries < 0:
                raise ValueError(f"ray_retries must be a non-negative integer, got {self.ray_retries!r}")

    @property
    def seeds(self) -> list:
        return list(range(self.seed_start, self.seed_start + self.runs))

    def planner_params(self) -> dict:
        """The parameters passed to plan() (an OMPL planner's configuration is
        completed by :func:`ikswitch.peers.ompl.configuration_for`; each record's
        ``configuration`` says what ran; HPP's whole configuration is given here)."""
        if self.planner == "hpp":   # the whole configuration, so that the outputs say what HPP ran with
            from ..peers.hpp import DEFAULT_PARAMS

            return {**DEFAULT_PARAMS, **self.params}
        return dict(self.params)

    def switch_limit(self, task) -> int:
        """The largest number of IK switches of a run (the task's, or ``max_regrasps``; the OMPL peer: 0)."""
        if self.planner in OMPL_PLANNERS:
            return 0
        return task.max_regrasps if self.max_regrasps is None else self.max_regrasps


@dataclass
class BenchResult:
    """``config``, ``task_name``, ``switch_limit`` (the largest number of IK
    switches of its runs; ``"regrasp_limit"`` in the result file, whose key it
    keeps), ``records`` (one dict per seed, ordered by seed), ``wall_time`` (s),
    ``started`` (ISO date), ``load_average`` (1-minute load before and after)."""

    config: BenchConfig
    task_name: str
    switch_limit: int
    records: list
    wall_time: float
    started: str
    load_average: tuple = (None, None)

    def to_dict(self) -> dict:
        # "regrasp_limit": the result file's key (a file format), which counts IK switches
        return {"config": asdict(self.config), "task_name": self.task_name, "regrasp_limit": self.switch_limit,
                "wall_time": self.wall_time, "started": self.started, "load_average": list(self.load_average),
                "records": self.records}


def _status_class(status: str) -> str:
    """The kind of a planner status: the text before its first colon."""
    return status.split(":", 1)[0].strip() or "unknown"


def validate_plan(task, result):
    """The check of every success: :func:`ikswitch.validate` (a hook for tests)."""
    from ..validate import validate

    return validate(task, result)


def path_digest(gp) -> str:
    """A fingerprint of a global path (every transfer's poses and joints, every
    IK switch), equal for equal paths: what the seed determines."""
    import hashlib

    import numpy as np

    h = hashlib.sha1()
    for t in gp.transfers:
        h.update(np.ascontiguousarray(t.object_poses, dtype=float).tobytes())
        for q in t.joints:
            h.update(np.ascontiguousarray(q, dtype=float).tobytes())
    for g in gp.switches:
        h.update(repr(sorted(g.arms)).encode())
        for a in [g.object_pose, *g.before, *g.after]:
            h.update(np.ascontiguousarray(a, dtype=float).tobytes())
    return h.hexdigest()[:16]


def run_one(task, cfg: BenchConfig, seed: int) -> dict:
    """Plans ``task`` with one seed and validates a success. Returns the run's record."""
    from ..planner import plan

    limit = cfg.switch_limit(task)
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        r = plan(task, seed=seed, timeout=cfg.timeout, max_regrasps=limit, planner=cfg.planner,
                 **cfg.planner_params())
    except ValueError:  # bad input (a parameter): the benchmark stops with its message
        raise
    except Exception as e:  # the planner failed on this seed: a failed run, as OMPL's "Crash"
        r = failed_result(task.name, cfg, seed, f"error: {type(e).__name__}: {e}", time.perf_counter() - t0)
    cpu = time.process_time() - c0
    rec = record_of(task, r, seed, time.perf_counter() - t0)
    # A peer planning in a worker process (HPP) reports that process's CPU time.
    rec["cpu_time"] = rec["planning_cpu_time"] if rec.get("planning_cpu_time") is not None else cpu
    return rec


def failed_result(task_name: str, cfg: BenchConfig, seed: int, status: str, total_time: float):
    """The PlanResult of a run that ended without the planner's own answer (an
    exception, a lost worker): a failure with ``status``."""
    from ..planner import PlanResult

    return PlanResult(success=False, status=status, stats={"total_time": total_time}, global_path=None,
                      planner=cfg.planner, task=task_name, seed=int(seed))


def record_of(task, r, seed: int, wall: float) -> dict:
    """The record of one run from its PlanResult ``r``; a success is validated here."""
    s = r.stats
    rec = {
        "seed": int(seed),
        "status": r.status,
        "status_class": _status_class(r.status),
        "planner_success": bool(r.success),
        "valid": None,
        "success": False,
        "total_time": float(s["total_time"]),
        "global_time": None if s.get("global_time") is None else float(s["global_time"]),
        "regrasp_time": None if s.get("regrasp_time") is None else float(s["regrasp_time"]),
        "postprocess_time": float(s.get("postprocess_time", 0.0)),
        "timing_time": float(s.get("timing_time", 0.0)),
        "stage2_failures": int(s.get("stage2_failures", 0)),
        "stage2_successes": int(s.get("stage2_successes", 0)),
        "regrasps": int(s.get("regrasps", 0)),
        "iterations": int(s.get("iterations", s.get("tree_states", 0))),
        "plan_duration": None,
        "plan_scaling": None,
        "plan_waypoints": None,
        "plan_segments": None,
        "global_waypoints": None,
        "global_path_digest": None,
        "wall_time": wall,
        "validate_time": None,
        "problems": [],
        "configuration": s.get("configuration"),
        "path_length_joint": None,
        "path_length_object": None,
        "path_length_object_rotation": None,
        "cpu_time": None,
    }
    if r.global_path is not None:
        rec["global_waypoints"] = int(sum(len(t) for t in r.global_path.transfers))
        rec["global_path_digest"] = path_digest(r.global_path)
    for key in ("grasp_changes", "setup_time", "planning_cpu_time"):   # a peer's extra figures (ikswitch.peers.hpp)
        if s.get(key) is not None:
            rec[key] = s[key]
    if r.plan is None and r.global_path is not None:   # a geometric path (the OMPL peer): its lengths
        rec.update(r.global_path.path_lengths())
    if r.plan is not None:
        from .metrics import plan_path_lengths

        rec.update(plan_path_lengths(r.plan))
        rec["plan_duration"] = float(r.plan.duration)
        rec["plan_scaling"] = [r.plan.stats["timing"]["velocity_scaling"], r.plan.stats["timing"]["acceleration_scaling"]]
        rec["plan_waypoints"] = int(r.plan.num_waypoints)
        rec["plan_segments"] = len(r.plan.segments)
    elif r.global_path is not None:  # the baseline: a geometric path without a time law
        rec["plan_waypoints"] = int(sum(len(t) for t in r.global_path.transfers))
        rec["plan_segments"] = len(r.global_path.transfers) + len(r.global_path.switches)
    if r.success:
        t1 = time.perf_counter()
        try:
            report = validate_plan(task, r)
            ok, problems = bool(report.ok), list(report.failures)
        except Exception as e:  # a validator that cannot read the plan: the plan is not valid
            ok, problems = False, [f"validation raised {type(e).__name__}: {e}"]
        rec["validate_time"] = time.perf_counter() - t1
        rec["valid"] = ok
        rec["success"] = ok
        if not ok:
            rec["problems"] = [str(p) for p in problems[:MAX_PROBLEMS]] or ["validation failed (no message)"]
    return rec


# --- worker processes -------------------------------------------------------

_worker_task = None
_worker_cfg = None


def _init_worker(cfg: BenchConfig) -> None:
    global _worker_task, _worker_cfg
    _worker_cfg = cfg
    _worker_task = resolve_task(cfg.task)


def _run_in_worker(seed: int) -> dict:
    return run_one(_worker_task, _worker_cfg, seed)


def _mp_context():
    # fork: workers share the parent's already imported (and built) extension,
    # so no worker re-imports, and so rebuilds, the editable install mid-run.
    methods = multiprocessing.get_all_start_methods()
    return multiprocessing.get_context("fork" if "fork" in methods else "spawn")


class Progress:
    """A progress bar on a stream (stderr): redrawn in place on a terminal, one
    line per tenth of the runs otherwise."""

    def __init__(self, total: int, label: str, stream=None, enabled: bool = True):
        self.total, self.label, self.done, self.ok = total, label, 0, 0
        self.stream = stream if stream is not None else sys.stderr
        self.enabled = enabled
        self.tty = enabled and hasattr(self.stream, "isatty") and self.stream.isatty()
        self.t0 = time.perf_counter()
        self._last_line = -1

    def update(self, rec: dict) -> None:
        self.done += 1
        self.ok += bool(rec["success"])
        if not self.enabled:
            return
        elapsed = time.perf_counter() - self.t0
        eta = elapsed / self.done * (self.total - self.done)
        width = 30
        fill = int(width * self.done / self.total)
        mark = "ok" if rec["success"] else ("INVALID" if rec["planner_success"] else rec["status_class"])
        line = (f"{self.label} [{'#' * fill}{'.' * (width - fill)}] {self.done}/{self.total} "
                f"({self.ok} ok) seed {rec['seed']}: {mark} {rec['total_time']:.3f} s; "
                f"elapsed {elapsed:.0f} s, ETA {eta:.0f} s")
        if self.tty:
            self.stream.write("\r\033[K" + line)
            if self.done == self.total:
                self.stream.write("\n")
        else:
            tenth = self.done * 10 // self.total
            if tenth != self._last_line or self.done == self.total:
                self._last_line = tenth
                self.stream.write(line + "\n")
        self.stream.flush()


def _load():
    try:
        return os.getloadavg()[0]
    except (OSError, AttributeError):
        return None


def run_benchmark(cfg: BenchConfig, progress: bool = True, label: str | None = None) -> BenchResult:
    """Runs ``cfg.runs`` seeds from ``cfg.seed_start``; returns a :class:`BenchResult`.

    Raises ValueError for a bad configuration (before any run) or a bad
    planner parameter (at the first run).
    """
    import datetime

    cfg.check()
    task = resolve_task(cfg.task)
    limit = cfg.switch_limit(task)
    seeds = cfg.seeds
    bar = Progress(len(seeds), label or f"{task.name} {cfg.planner}", enabled=progress)
    started = datetime.datetime.now().isoformat(timespec="seconds")
    load0 = _load()
    t0 = time.perf_counter()
    records = {}
    if cfg.ray is not None:
        from .ray_runner import run_seeds_on_ray

        records = run_seeds_on_ray(cfg, seeds, bar.update, address=cfg.ray,
                                   retries=2 if cfg.ray_retries is None else cfg.ray_retries)
    elif cfg.jobs == 1 or len(seeds) == 1:
        for seed in seeds:
            rec = run_one(task, cfg, seed)
            records[seed] = rec
            bar.update(rec)
    else:
        with ProcessPoolExecutor(max_workers=min(cfg.jobs, len(seeds)), mp_context=_mp_context(),
                                 initializer=_init_worker, initargs=(cfg,)) as pool:
            futures = {pool.submit(_run_in_worker, seed): seed for seed in seeds}
            try:
                for fut in as_completed(futures):
                    rec = fut.result()
                    records[rec["seed"]] = rec
                    bar.update(rec)
            except BaseException:
                for f in futures:
                    f.cancel()
                raise
    wall = time.perf_counter() - t0
    return BenchResult(config=cfg, task_name=task.name, switch_limit=limit,
                       records=[records[s] for s in seeds], wall_time=wall, started=started,
                       load_average=(load0, _load()))
