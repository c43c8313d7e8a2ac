"""Repeated planning in one process does not grow its memory
(benchmarks/bench_memory.py measures 200 plans; this is the light version)."""

import importlib.util
import pathlib
import sys

import pytest

BENCH = pathlib.Path(__file__).resolve().parents[2] / "benchmarks" / "bench_memory.py"


@pytest.mark.skipif(not sys.platform.startswith("linux"), reason="reads /proc/self/statm")
def test_forty_plans_do_not_grow_rss():
    spec = importlib.util.spec_from_file_location("bench_memory", BENCH)
    bench = importlib.util.module_from_spec(spec)
    spec.loader.exec_module(bench)
    m = bench.measure("lshape", plans=40, warmup=10)
    assert m["successes"] == 40
    # A complete lshape plan is tens of KiB: leaking one per call, or a planner's
    # trees, would pass 2 MiB in 40 plans. (200 plans measured +0.01 MiB.)
    assert m["growth"] < 2 * 2**20, f"RSS grew by {m['growth'] / 2**20:.2f} MiB over 40 plans"
