"""Memory of repeated planning in one process: resident set size (RSS, from
/proc/self/statm) after a warm-up and after N more plans.

    python benchmarks/bench_memory.py [--plans 200] [--task lshape] [--planner ikswitch]

Prints the RSS after the warm-up, after the plans, and the growth per plan.
Linux only (/proc). tests/python/test_memory.py runs a lighter version.
"""

from __future__ import annotations

import argparse
import gc
import os
import time


def rss_bytes() -> int:
    # /proc/self/statm: size resident shared ... in pages. (No third-party
    # dependency such as psutil needed for one number.)
    with open("/proc/self/statm") as f:
        return int(f.read().split()[1]) * os.sysconf("SC_PAGE_SIZE")


def measure(task_name="lshape", plans=200, warmup=20, planner="ikswitch", timeout=10.0):
    """Returns a dict: rss after warm-up, after the plans, growth, successes, time."""
    from ikswitch import tasks
    from ikswitch.planner import plan

    params = {"range": 0.3} if planner == "ompl-projected" else {}
    task = tasks.load(task_name)
    for k in range(warmup):
        plan(task, seed=k, timeout=timeout, planner=planner, **params)
    gc.collect()
    before = rss_bytes()
    ok = 0
    t0 = time.perf_counter()
    for k in range(plans):
        r = plan(task, seed=warmup + k, timeout=timeout, planner=planner, **params)
        ok += r.success
        del r
    elapsed = time.perf_counter() - t0
    gc.collect()
    after = rss_bytes()
    return {"task": task_name, "planner": planner, "plans": plans, "successes": ok, "rss_before": before,
            "rss_after": after, "growth": after - before, "seconds": elapsed}


def main(argv=None):
    ap = argparse.ArgumentParser(description=__doc__.splitlines()[0])
    ap.add_argument("--plans", type=int, default=200)
    ap.add_argument("--warmup", type=int, default=20)
    ap.add_argument("--task", default="lshape")
    ap.add_argument("--planner", default="ikswitch", choices=["ikswitch", "ompl-projected"])
    ap.add_argument("--timeout", type=float, default=10.0)
    a = ap.parse_args(argv)
    m = measure(a.task, a.plans, a.warmup, a.planner, a.timeout)
    mib = 1 << 20
    print(f"{m['task']} / {m['planner']}: {m['plans']} plans ({m['successes']} solved) in {m['seconds']:.1f} s")
    print(f"RSS after {a.warmup} warm-up plans: {m['rss_before'] / mib:.1f} MiB; after {m['plans']} more: "
          f"{m['rss_after'] / mib:.1f} MiB; growth {m['growth'] / mib:+.2f} MiB "
          f"({m['growth'] / max(1, m['plans']) / 1024:+.1f} KiB per plan)")


if __name__ == "__main__":
    main()
