"""The parameter registry seen from Python: one table behind the task files, plan(),
the CLI and the README."""

import math
import re
from pathlib import Path

import pytest

import ikswitch
from ikswitch import _core
from ikswitch.parameters import PARAMETERS, cli_help, markdown_table
from ikswitch.planner import plan, system_of
from ikswitch.tasks import load as load_task

ROOT = Path(__file__).resolve().parents[2]


def test_the_readme_table_is_the_registry():
    text = (ROOT / "README.md").read_text()
    m = re.search(r"<!-- parameters:begin -->\n(.*?)<!-- parameters:end -->", text, re.S)
    assert m, "README.md has no parameters:begin/end block"
    assert m.group(1) == markdown_table(), "regenerate it: ikswitch parameters"


def test_every_registry_entry_is_in_the_table_and_the_cli_help():
    table, helptext = markdown_table(), cli_help()
    for name, p in PARAMETERS.items():
        assert f"| `{name}` |" in table
        assert f"{name}=" in helptext
        assert p.type in (float, int, bool) and p.doc


@pytest.mark.parametrize("name", ["chair", "lshape"])
def test_reference_tasks_use_only_declared_parameters(name):
    task = load_task(name)
    assert set(task.params) <= set(PARAMETERS)
    # The friction the planner uses for the fingers is the task's own.
    assert task.params["finger_friction"] == pytest.approx(0.5)


def test_check_follows_type_and_range():
    rng = PARAMETERS["range"]
    assert rng.check(0.3) == 0.3
    for bad in (0.0, -1.0, math.nan, math.inf, True, "0.3"):
        with pytest.raises(ValueError, match="'range'"):
            rng.check(bad)
    k = PARAMETERS["nearest_k"]
    assert k.check(3.0) == 3 and isinstance(k.check(3.0), int)
    for bad in (0, 2.5, k.upper + 1, False):
        with pytest.raises(ValueError, match="'nearest_k'"):
            k.check(bad)
    with pytest.raises(ValueError, match="true or false"):
        PARAMETERS["keep_partial"].check(1)


def test_plan_refuses_unknown_and_renamed_names():
    task = load_task("lshape")
    with pytest.raises(ikswitch.InvalidInputError, match=r"unknown planner parameter 'rnage' \(known: "):
        plan(task, rnage=0.3)
    with pytest.raises(ikswitch.InvalidInputError, match="'step_size' is called 'range'"):
        plan(task, step_size=0.3)


def test_track_takes_the_stage_1_parameters_only():
    task = load_task("lshape")
    system = system_of(task)
    q = [q for q in task.start_q]
    r = _core.track(system, q, task.start_pose, task.start_pose, velocity_scale=0.25)
    assert r["status"] == "reached"
    with pytest.raises(ikswitch.InvalidInputError, match="track: unknown planner parameter 'nearest_k'"):
        _core.track(system, q, task.start_pose, task.start_pose, nearest_k=3)


def test_the_cli_prints_the_table(capsys):
    from ikswitch.cli import main

    assert main(["parameters"]) == 0
    assert capsys.readouterr().out == markdown_table()
