"""Execution of the reference cells with robots from PyPI and of k = 3 arms (ikswitch.sim):
one leader, k - 1 compliant followers; the sensors against the object's weight, the
internal wrench against the recorded wrenches, compliance against position control with
a model error, an arm released while the two others hold the object on the support."""

import math

import numpy as np
import pytest

from ikswitch import tasks
from ikswitch.cli import main
from ikswitch.planner import plan
from ikswitch.sim import ExecutionConfig, ModelError, execute

pytest.importorskip("pybullet")
pytest.importorskip("pybullet_data")
if "example-robot-data" not in __import__("ikswitch.models", fromlist=["x"]).installed_packages():
    pytest.skip("example-robot-data is not installed", allow_module_level=True)

BASE_ERROR = ModelError.from_magnitudes(3.0, 0.0)      # a follower's base 3 mm off


def _solved(task, seeds=range(4), timeout=30.0):
    for s in seeds:
        r = plan(task, seed=s, timeout=timeout)
        if r.success:
            return r
    pytest.fail(f"{task.name}: no plan in {len(seeds)} seeds")


@pytest.fixture(scope="module")
def trio():
    return tasks.load("ur5_trio")


@pytest.fixture(scope="module")
def trio_plan(trio):
    r = _solved(trio)
    assert r.plan.num_regrasps >= 1
    return r.plan


@pytest.fixture(scope="module")
def trio_runs(trio, trio_plan):
    return (execute(trio, trio_plan, compliance=True, model_error=BASE_ERROR),
            execute(trio, trio_plan, compliance=False, model_error=BASE_ERROR))


def test_three_arms_execute_to_the_goal_with_two_followers(trio_runs, trio):
    comp, _ = trio_runs
    assert comp.success, comp.reason
    assert comp.wrenches.shape[1:] == (3, 6) and comp.holding.shape[1] == 3
    # The internal wrench is each holding hand's deviation from the holding hands' mean.
    for j in np.flatnonzero(comp.closed)[::50]:
        h = comp.holding[j]
        d = comp.wrenches[j, h, :3] - comp.wrenches[j, h, :3].mean(axis=0)
        assert np.linalg.norm(d, axis=1).max() == pytest.approx(comp.internal_force[j], rel=1e-9, abs=1e-12)


def test_three_sensors_carry_the_object_weight(trio_runs, trio):
    comp, _ = trio_runs
    all_hold = comp.holding.all(axis=1) & (comp.support_force == 0) & (comp.segments == -1)
    j = np.flatnonzero(all_hold)[-1]
    weight = trio.object.mass * 9.81
    total = comp.wrenches[j, :, :3].sum(axis=0)
    assert np.abs(total - [0, 0, weight]).max() < 0.05 * weight, total


def test_one_arm_released_while_two_hold_on_the_support(trio_runs, trio_plan):
    comp, _ = trio_runs
    kinds = [s.kind for s in trio_plan.segments]
    k = kinds.index("release")
    a = trio_plan.segments[k].arm
    transit = np.flatnonzero(comp.segments == k + 1)
    assert len(transit)
    # while arm a is away the two others hold (a closed chain through the object) ...
    assert not comp.holding[transit, a].any()
    assert comp.holding[transit][:, [i for i in range(3) if i != a]].all()
    assert comp.closed[transit].all()
    # ... the support carries part of the load and the object stays put
    assert np.median(comp.support_force[transit]) > 0.5
    assert max(comp.release_motions) < 0.003


def test_compliance_of_two_followers_lowers_the_internal_force(trio_runs):
    comp, pos = trio_runs
    assert pos.rms_internal_force > 5.0           # the 3 mm error squeezes the three-arm chain
    assert comp.peak_internal_force < 0.5 * pos.peak_internal_force
    assert comp.rms_internal_force < 0.35 * pos.rms_internal_force


def test_any_arm_may_lead(trio, trio_plan):
    r = execute(trio, trio_plan, compliance=True, config=ExecutionConfig(leader=2))
    assert r.success, r.reason


@pytest.mark.parametrize("name", ["ur5_bar", "panda_rod"])
def test_two_arm_cells_of_pypi_robots_execute(name):
    task = tasks.load(name)
    r = _solved(task)
    run = execute(task, r.plan, compliance=True, model_error=BASE_ERROR)
    assert run.success, run.reason
    assert run.max_object_error < 0.01
    assert not run.dropped and not run.slid


def test_demo_of_a_task(tmp_path):
    assert main(["demo", "--task", "ur5_trio", "--out", str(tmp_path)]) == 0
    assert (tmp_path / "ur5_trio.gif").stat().st_size > 10_000
    assert (tmp_path / "internal_force.png").is_file() and (tmp_path / "report.json").is_file()
    assert math.isfinite(__import__("json").loads((tmp_path / "report.json").read_text())["peak_internal_force_n"])
