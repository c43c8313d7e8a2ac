"""Planners in several Python threads: the same results as one after the other
(one seed, one plan), and they run in parallel (the C++ planner releases the GIL)."""

import threading
import time

import numpy as np
import pytest

from ikswitch import tasks
from ikswitch.planner import goal_configurations, plan
from ikswitch.tasks.queries import same_component_queries

# Chair seeds whose plans take ~0.15-0.35 s each on an idle core.
CHAIR_SEEDS = (1, 4, 8, 9, 10, 11)


@pytest.fixture(scope="module")
def chair():
    t = tasks.load("chair")
    goal_configurations(t)
    plan(t, seed=0, timeout=0.05)  # builds and caches the system
    return t


def fingerprint(r):
    """Everything a plan is made of, as nested tuples of bytes."""
    out = [r.success, r.status, r.stats.get("iterations"), r.stats.get("regrasps")]
    if r.global_path is not None:
        for t in r.global_path.transfers:
            out.append(np.asarray(t.object_poses).tobytes())
    if r.plan is not None:
        for s in r.plan.segments:
            out.append((s.kind, np.asarray(s.times).tobytes(), tuple(np.asarray(j).tobytes() for j in s.joints)))
    return tuple(out)


def run_in_threads(jobs, n_threads):
    """Runs the callables of `jobs` on n_threads threads (round robin); returns
    (results in job order, wall time)."""
    results = [None] * len(jobs)
    errors = []

    def work(indices):
        try:
            for i in indices:
                results[i] = jobs[i]()
        except BaseException as e:  # noqa: BLE001 - reported below
            errors.append(e)

    threads = [threading.Thread(target=work, args=(range(k, len(jobs), n_threads),)) for k in range(n_threads)]
    t0 = time.perf_counter()
    for th in threads:
        th.start()
    for th in threads:
        th.join()
    wall = time.perf_counter() - t0
    assert not errors, errors
    return results, wall


@pytest.mark.parametrize("planner,name,seeds,params", [
    ("ikswitch", "chair", CHAIR_SEEDS, {}),
    ("ikswitch", "lshape", range(6), {}),
])
def test_concurrent_plans_equal_serial_ones(planner, name, seeds, params, chair):
    task = chair if name == "chair" else tasks.load(name)
    jobs = [lambda s=s: plan(task, seed=s, timeout=30, planner=planner, **params) for s in seeds]
    serial, _ = run_in_threads(jobs, 1)
    assert all(r.success for r in serial), [r.status for r in serial]
    for n_threads in (2, 3):
        concurrent, _ = run_in_threads(jobs, n_threads)
        for s, a, b in zip(seeds, serial, concurrent):
            assert fingerprint(a) == fingerprint(b), f"seed {s}: {n_threads} threads gave another plan"


def test_baseline_in_threads_is_deterministic():
    """ompl-projected in two threads at once (an lshape query it solves without a
    regrasp): the plans are those of the same seeds run one after the other."""
    q = same_component_queries()["lshape-a"]
    jobs = [lambda s=s: plan(q, seed=s, timeout=30, planner="ompl-projected", range=0.3) for s in range(4)]
    serial, _ = run_in_threads(jobs, 1)
    assert all(r.success for r in serial), [r.status for r in serial]
    concurrent, _ = run_in_threads(jobs, 2)
    for s, a, b in zip(range(4), serial, concurrent):
        assert fingerprint(a) == fingerprint(b), f"seed {s}"


def test_two_threads_are_never_serialised(chair):
    """Two threads planning at once are both runnable nearly all the time: no
    lock (the GIL, a mutex in the library) makes one wait for the other. Read
    from the threads' scheduler states (/proc/self/task/<tid>/stat: R runnable,
    S waiting), so the result does not depend on how busy the machine is."""
    tids, done = [], []

    def work(seeds):
        tids.append(threading.get_native_id())
        for s in seeds:
            plan(chair, seed=s, timeout=30)
        done.append(1)

    threads = [threading.Thread(target=work, args=(CHAIR_SEEDS[k::2],)) for k in range(2)]
    for th in threads:
        th.start()
    both = samples = 0
    while not done:
        if len(tids) == 2:
            states = []
            for tid in tids:
                try:
                    with open(f"/proc/self/task/{tid}/stat") as f:
                        states.append(f.read().rsplit(")", 1)[1].split()[0])
                except FileNotFoundError:  # the thread just ended
                    states.append("X")
            samples += 1
            both += states == ["R", "R"]
        time.sleep(0.002)
    for th in threads:
        th.join()
    assert samples >= 20, samples
    assert both >= 0.8 * samples, f"both threads runnable in {both} of {samples} samples"


def test_two_threads_take_less_wall_time(chair):
    """Six chair plans on two threads take clearly less wall time than on one
    (< 0.8x; ideal 0.5x on 2 cores), best of 3 rounds. Meaningful only with a
    core free for the second thread: skipped (with the figures) when other
    processes keep the machine busy, which test_two_threads_are_never_serialised
    does not depend on."""
    import os

    load = os.getloadavg()[0]
    jobs = [lambda s=s: plan(chair, seed=s, timeout=30) for s in CHAIR_SEEDS]
    ratios = []
    for _ in range(3):
        _, serial = run_in_threads(jobs, 1)
        _, parallel = run_in_threads(jobs, 2)
        ratios.append(parallel / serial)
        if ratios[-1] < 0.8:
            break
    figures = f"two threads / one thread wall time: {[round(r, 2) for r in ratios]}, load average {load:.1f}"
    if min(ratios) >= 0.8 and (load > 1.5 or (os.cpu_count() or 1) < 2):
        pytest.skip(f"no free core for the second thread ({figures})")
    assert min(ratios) < 0.8, figures


def test_gil_is_released_while_planning(chair):
    """While a plan runs in another thread, this thread keeps running Python code
    (independent of the number of cores)."""
    done = threading.Event()
    result = {}

    def work():
        result["r"] = plan(chair, seed=4, timeout=30)
        done.set()

    th = threading.Thread(target=work)
    t0 = time.perf_counter()
    th.start()
    ticks = 0
    while not done.is_set():
        ticks += 1
        time.sleep(0.001)
    th.join()
    elapsed = time.perf_counter() - t0
    assert result["r"].success
    # With the GIL held by the planner this loop would barely run (one tick per
    # Python switch interval of 5 ms at best, none while C++ holds the GIL).
    assert ticks > 0.1 * elapsed / 0.001, f"{ticks} ticks of 1 ms in {elapsed:.2f} s"
