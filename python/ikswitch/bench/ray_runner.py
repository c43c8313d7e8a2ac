"""Benchmark seeds as Ray tasks: ``ikswitch bench TASK --ray [ADDRESS]``.

Each seed is one Ray task that runs :func:`ikswitch.bench.runner.run_one`, the
same function a serial run calls, so a seed gives the same plan (and the same
record, but for the times) on a laptop, in worker processes or on a cluster.

* Without an address, a local Ray instance is started for the benchmark (with
  ``num_cpus`` CPUs, all of the machine's by default) and shut down after it.
* With an address (``auto``, ``HOST:PORT`` or ``ray://HOST:PORT``), the seeds
  run on that cluster. Every node must have the same ikswitch installed
  (its Python environment imports ``ikswitch``); the driver ships nothing.

Records come back in seed order; progress is reported as runs finish. A seed
whose worker dies or whose node is lost (``WorkerCrashedError``,
``NodeDiedError``, ...) is submitted again, up to ``retries`` times: the record
then lists every lost attempt under ``lost_workers`` and the benchmark's
summary counts them. Ray's own task retries are off (``max_retries=0``) so that
each re-run is seen and reported here. A bad planner parameter (ValueError in
the task) stops the benchmark, as in a serial run.

Ray is an optional dependency (``pip install ikswitch[ray]``).
"""

from __future__ import annotations

__all__ = ["RAY_LOCAL", "run_seeds_on_ray"]

#: The address meaning "start a local Ray instance" (``--ray`` without an address).
RAY_LOCAL = "local"

# Per worker process: the tasks already resolved, by reference (a task is
# loaded and checked once per worker, as in the process pool).
_TASKS: dict = {}


def _import_ray():
    try:
        import ray
    except ImportError:
        raise ValueError("--ray needs the 'ray' package: pip install 'ikswitch[ray]' (or pip install ray)") from None
    return ray


def _run_seed(cfg, seed: int, crash_hook=None) -> dict:
    """The body of one Ray task (in a worker process)."""
    from .runner import resolve_task, run_one

    if crash_hook is not None:  # tests: lose this worker (see tests/python/test_bench_ray.py)
        crash_hook(seed)
    task = _TASKS.get(cfg.task)
    if task is None:
        task = _TASKS[cfg.task] = resolve_task(cfg.task)
    return run_one(task, cfg, seed)


def _lost_worker_errors(ray) -> tuple:
    """The exceptions that mean the worker or its node went away (not an error of the run)."""
    ex = ray.exceptions
    names = ("WorkerCrashedError", "NodeDiedError", "LocalRayletDiedError", "OwnerDiedError", "ObjectLostError",
             "ObjectReconstructionFailedError", "ActorDiedError")
    return tuple(getattr(ex, n) for n in names if hasattr(ex, n))


def run_seeds_on_ray(cfg, seeds, on_record, address: str = RAY_LOCAL, num_cpus: int | None = None,
                     retries: int = 2, crash_hook=None) -> dict:
    """Runs ``seeds`` of ``cfg`` as Ray tasks; calls ``on_record(record)`` as each
    finishes and returns ``{seed: record}``.

    ``address``: :data:`RAY_LOCAL` starts a local instance with ``num_cpus``
    CPUs (None: all of them); anything else connects to that cluster
    (``num_cpus`` must then be None: a cluster has the CPUs it has).
    ``retries``: how many times a seed whose worker was lost is submitted again.
    """
    ray = _import_ray()
    if address != RAY_LOCAL and num_cpus is not None:
        raise ValueError("--jobs sets the CPUs of a local Ray instance; a cluster (--ray ADDRESS) runs as many "
                         "seeds at once as it has CPUs: drop --jobs")
    if not isinstance(retries, int) or isinstance(retries, bool) or retries < 0:
        raise ValueError(f"retries must be a non-negative integer, got {retries!r}")
    started_here = not ray.is_initialized()
    if started_here:
        kw = {"address": "local", "num_cpus": num_cpus} if address == RAY_LOCAL else {"address": address}
        ray.init(include_dashboard=False, log_to_driver=False, logging_level="ERROR", **kw)
    lost_errors = _lost_worker_errors(ray)
    remote = ray.remote(num_cpus=1, max_retries=0, retry_exceptions=False)(_run_seed)
    try:
        pending = {remote.remote(cfg, seed, crash_hook): seed for seed in seeds}
        lost = {seed: [] for seed in seeds}
        records = {}
        while pending:
            ready, _ = ray.wait(list(pending), num_returns=1)
            ref = ready[0]
            seed = pending.pop(ref)
            try:
                rec = ray.get(ref)
            except lost_errors as e:
                lost[seed].append(f"{type(e).__name__}: {str(e).splitlines()[0] if str(e) else ''}".strip())
                if len(lost[seed]) <= retries:
                    pending[remote.remote(cfg, seed, crash_hook)] = seed
                    continue
                rec = _lost_record(cfg, seed, lost[seed])
            except ray.exceptions.RayTaskError as e:
                cause = e.as_instanceof_cause() if hasattr(e, "as_instanceof_cause") else e
                if isinstance(cause, ValueError):  # bad input: stop, as a serial run does
                    raise ValueError(str(getattr(e, "cause", None) or cause)) from None
                raise
            rec["lost_workers"] = lost[seed]
            records[seed] = rec
            on_record(rec)
        return records
    finally:
        if started_here:
            ray.shutdown()


def _lost_record(cfg, seed: int, reasons: list) -> dict:
    """The record of a seed that lost its worker on every attempt: a failed run."""
    from .runner import failed_result, record_of

    status = f"error: worker lost {len(reasons)} times (last: {reasons[-1]})"
    return record_of(None, failed_result(cfg.task, cfg, seed, status, float("nan")), seed, float("nan"))
