"""ikswitch bench --ray: seeds as Ray tasks on a local Ray instance give the
records of a serial run (the seed determines the plan), and a seed whose worker
dies is run again and reported."""

from __future__ import annotations

import json
import os
import sys
from pathlib import Path

import pytest

ray = pytest.importorskip("ray")

from ikswitch import cli  # noqa: E402
from ikswitch.bench.ray_runner import RAY_LOCAL, run_seeds_on_ray  # noqa: E402
from ikswitch.bench.runner import BenchConfig, run_benchmark  # noqa: E402

# What the seed determines (the times are the machine's).
SAME = ("seed", "status", "planner_success", "valid", "success", "regrasps", "stage2_failures", "iterations",
        "global_path_digest", "plan_segments", "plan_waypoints")
CFG = BenchConfig("lshape", runs=3, timeout=30.0, seed_start=0)


@pytest.fixture(scope="module")
def serial():
    return run_benchmark(CFG, progress=False).records


def _same(a: dict, b: dict) -> dict:
    return {k: (a[k], b[k]) for k in SAME if a[k] != b[k]}


def test_local_ray_instance_matches_the_serial_run(serial, tmp_path):
    out = tmp_path / "bench"
    assert cli.main(["bench", "lshape", "--runs", "3", "--timeout", "30", "--ray", "--quiet",
                     "--out", str(out)]) == 0
    records = json.loads((out / "runs.json").read_text())
    assert [r["seed"] for r in records] == [0, 1, 2]
    for r, s in zip(records, serial):
        assert s["success"], s["status"]
        assert not _same(r, s), _same(r, s)
        assert r["lost_workers"] == []
    summary = json.loads((out / "summary.json").read_text())
    assert summary["ray"] == RAY_LOCAL and summary["successes"] == 3 and summary["lost_workers"] == {}
    assert "Ray tasks (a local Ray instance)" in (out / "table.md").read_text()


class CrashOnce:
    """Kills the worker process running ``seed`` the first time only (a marker
    file remembers it): a lost worker, as a crashed node would be."""

    def __init__(self, seed: int, marker: Path):
        self.seed, self.marker = seed, str(marker)

    def __call__(self, seed: int) -> None:
        if seed == self.seed and not os.path.exists(self.marker):
            Path(self.marker).write_text("crashed")
            os._exit(1)


def test_a_lost_worker_reruns_its_seed_and_is_reported(serial, tmp_path):
    # The hook travels by value to the workers (they cannot import this test module).
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])
    seen = []
    records = run_seeds_on_ray(CFG, CFG.seeds, seen.append, address=RAY_LOCAL, retries=1,
                               crash_hook=CrashOnce(1, tmp_path / "crashed"))
    assert (tmp_path / "crashed").is_file()
    assert sorted(r["seed"] for r in seen) == [0, 1, 2]       # progress for every seed, as each finished
    assert len(records[1]["lost_workers"]) == 1 and "WorkerCrashedError" in records[1]["lost_workers"][0]
    assert records[0]["lost_workers"] == records[2]["lost_workers"] == []
    for seed, s in zip(CFG.seeds, serial):
        assert not _same(records[seed], s), _same(records[seed], s)


def test_a_seed_that_loses_every_worker_is_a_failed_run(tmp_path):
    ray.cloudpickle.register_pickle_by_value(sys.modules[__name__])

    class CrashAlways(CrashOnce):
        def __call__(self, seed):
            if seed == self.seed:
                os._exit(1)

    cfg = BenchConfig("lshape", runs=1, timeout=30.0, seed_start=4)
    records = run_seeds_on_ray(cfg, cfg.seeds, lambda r: None, address=RAY_LOCAL, retries=1,
                               crash_hook=CrashAlways(4, tmp_path / "unused"))
    rec = records[4]
    assert not rec["success"] and rec["status_class"] == "error"
    assert len(rec["lost_workers"]) == 2 and "worker lost 2 times" in rec["status"]


@pytest.mark.parametrize("args, message", [
    (["--ray", "--jobs", "2"], "give one or the other"),
    (["--ray-retries", "1"], "--ray-retries: only with --ray"),
])
def test_bad_ray_arguments(args, message, capsys):
    assert cli.main(["bench", "lshape", "--runs", "1", *args]) == 2
    assert message in capsys.readouterr().err
