"""A timeout or Ctrl-C stops planning promptly, in every phase (stage 1,
stage-2 transits, post-processing) and for both planners, and the process
stays usable.

The bound is 100 ms past the deadline (or past the signal), without any
allowance. The planners poll their stop condition every few milliseconds of
computation, so what they add is ~5-20 ms. On a loaded 2-core machine one
measurement can still take far longer for scheduling reasons alone (the same
seed and timeout measured 5 ms and 100 ms at a load average of 8), so a case
over the bound is measured twice more and its best run counts: an unpolled
loop is over the bound in every run, noise is not.
"""

import os
import signal
import threading
import time

import pytest

from ikswitch import tasks
from ikswitch.planner import goal_configurations, plan

BOUND = 0.1  # s past the deadline or the signal


def best_of_3(measure):
    """measure() -> (seconds, info); measured again (up to 3 runs in all) while
    over BOUND; the smallest run."""
    best = measure()
    for _ in range(2):
        if best[0] is not None and best[0] < BOUND:
            break
        again = measure()
        if again[0] is not None and (best[0] is None or again[0] < best[0]):
            best = again
    return best


def timeout_overshoot(task, planner, seed, timeout, **params):
    t0 = time.perf_counter()
    r = plan(task, seed=seed, timeout=timeout, planner=planner, **params)
    return time.perf_counter() - t0 - timeout, (seed, timeout, r.success, r.stats.get("switch_plans"))
PARAMS = {"ikswitch": {}, "ompl-projected": {"range": 0.3}}


@pytest.fixture(scope="module", params=["lshape", "chair"])
def task(request):
    t = tasks.load(request.param)
    goal_configurations(t)  # computed once per task (cached): not part of any measurement
    plan(t, seed=0, timeout=0.05)  # builds the system once
    return t


@pytest.mark.parametrize("planner", ["ikswitch", "ompl-projected"])
def test_timeout_overshoot(task, planner):
    """Plans with short timeouts end within BOUND of them, whether they fail or
    succeed (a success found just before the deadline skips its optional
    shortcuts instead of running past it). The chair's successes spend most of
    their time in stage 2 (placements, statics, RRTConnect transits)."""
    worst = max(best_of_3(lambda: timeout_overshoot(task, planner, seed, timeout, **PARAMS[planner]))
                for seed in range(4) for timeout in (0.05, 0.15, 0.3))
    assert worst[0] < BOUND, f"{planner} on {task.name}: {worst[0] * 1e3:.0f} ms past the timeout {worst[1]}"


def _interrupt_after(delay, run):
    """Sends SIGINT to this process `delay` s after the start of run(); returns
    (seconds from the signal to the KeyboardInterrupt, or None if run()
    returned before the signal)."""
    sent = {}

    def fire():
        sent["t"] = time.perf_counter()
        os.kill(os.getpid(), signal.SIGINT)

    timer = threading.Timer(delay, fire)
    timer.start()
    try:
        run()
    except KeyboardInterrupt:
        return time.perf_counter() - sent["t"]
    finally:
        timer.cancel()
    # Finished first: wait for a late signal here rather than in the next test.
    timer.join()
    if "t" in sent:
        try:
            time.sleep(0.2)
        except KeyboardInterrupt:
            pass
    return None


@pytest.mark.parametrize("planner", ["ikswitch", "ompl-projected"])
def test_sigint_latency(task, planner):
    """SIGINT at several moments of full plans (seeds x delays): the plan ends
    with KeyboardInterrupt within BOUND of the signal, and the next plan works.

    A full plan of the L-shape can end in 20-30 ms on an idle machine, before
    any signal; the same plans with IK-switch limit 0 cannot succeed (the tasks
    need an IK switch) and are certainly still searching when the signal comes.
    Their 3 s timeout is far beyond the latest signal (0.25 s), and bounds the
    test's time if a signal were lost."""
    latencies = []
    for limit in (None, 0):
        for seed in range(3):
            for delay in (0.03, 0.12, 0.25):
                lat = best_of_3(lambda: (_interrupt_after(delay, lambda: plan(
                    task, seed=seed, timeout=3, planner=planner, max_regrasps=limit, **PARAMS[planner])),
                    (seed, delay, limit)))
                if lat[0] is not None:
                    latencies.append(lat)
    assert len(latencies) >= 3, f"too few plans were still running when interrupted: {latencies}"
    worst = max(latencies, key=lambda x: x[0])
    assert worst[0] < BOUND, f"{planner} on {task.name}: {worst[0] * 1e3:.0f} ms from SIGINT to KeyboardInterrupt"
    # The process is still usable.
    r = plan(task, seed=1, timeout=0.5, planner=planner, **PARAMS[planner])
    assert r.status


def test_stage2_transits_are_interrupted():
    """Stage 2 of the chair: its RRTConnect transits get a 5 s budget each here,
    so a transit search that ignored the stop condition would show as seconds of
    delay. Timeouts and SIGINTs that fall into stage 2 end within BOUND."""
    t = tasks.load("chair")
    slow = {"transit_timeout": 5.0}
    over = [best_of_3(lambda: timeout_overshoot(t, "ikswitch", seed, timeout, **slow))
            for seed in range(4) for timeout in (0.2, 0.4)]
    assert any(o[1][3] for o in over), "no timed-out plan reached stage 2"
    assert max(over)[0] < BOUND, f"{max(over)[0] * 1e3:.0f} ms past the timeout {max(over)}"
    # A chair plan can end in 50 ms: signals at several moments, some of them inside stage 2.
    lat = [best_of_3(lambda: (_interrupt_after(delay, lambda: plan(t, seed=seed, timeout=3, **slow)), seed, delay))
           for seed in range(3) for delay in (0.02, 0.04, 0.08)]
    lat = [x for x in lat if x[0] is not None]
    assert lat, "every plan finished before the signal"
    assert max(lat)[0] < BOUND, f"{max(lat)[0] * 1e3:.0f} ms from SIGINT to KeyboardInterrupt {max(lat)}"
