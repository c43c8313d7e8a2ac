"""Benchmarks of the planners: ``ikswitch bench TASK`` (one task and planner
over many seeds) and ``ikswitch bench suite`` (every benchmark of the project).

::

    from ikswitch.bench import BenchConfig, run_benchmark, write_outputs
    result = run_benchmark(BenchConfig("lshape", runs=10, timeout=5, jobs=2))
    summary = write_outputs(result, "out/bench/lshape")   # table.md, summary.json, runs.csv/.json,
                                                          # times.png, machine.json, ompl_benchmark.log
"""

from .planner_arena import write_ompl_log
from .report import PAPER, machine_info, summarize, table_markdown, write_outputs
from .runner import BenchConfig, BenchResult, resolve_task, run_benchmark, run_one
from .suite import SuiteConfig, run_suite

__all__ = ["BenchConfig", "BenchResult", "PAPER", "SuiteConfig", "machine_info", "resolve_task", "run_benchmark",
           "run_one", "run_suite", "summarize", "table_markdown", "write_ompl_log", "write_outputs"]
