"""The top-level Python API: ``ikswitch.plan`` (the function), ``PlanResult``,
``execute`` and ``validate`` at the top level; ``plan()``'s typed, keyword-only
signature and its docstring, both kept equal to the parameter registry."""

import inspect
import subprocess
import sys
import typing

import pytest

import ikswitch
from ikswitch import planner as planner_module
from ikswitch.parameters import PARAMETERS
from ikswitch.planner import FROM_TASK, PHYSICAL_PARAMS, PLAN_KEYWORDS, PlanResult


def test_the_top_level_names_are_the_functions():
    assert callable(ikswitch.plan) and inspect.isfunction(ikswitch.plan)
    assert ikswitch.plan is planner_module.plan      # ikswitch.planner stays the module that holds it
    assert inspect.ismodule(ikswitch.planner)
    assert ikswitch.PlanResult is PlanResult
    # (ikswitch.sim.execute is the function too: the package re-exports it over its module's name)
    assert ikswitch.execute is sys.modules["ikswitch.sim.execute"].execute is ikswitch.sim.execute
    assert callable(ikswitch.validate)
    import ikswitch.plan_format as plan_format

    assert ikswitch.Plan is plan_format.Plan and ikswitch.Segment is plan_format.Segment
    for name in ("plan", "PlanResult", "execute", "validate", "Plan", "IKSwitch"):
        assert name in ikswitch.__all__


def test_import_does_not_import_pybullet():
    code = "import sys, ikswitch; print('pybullet' in sys.modules)"
    out = subprocess.run([sys.executable, "-c", code], capture_output=True, text=True, check=True).stdout
    assert out.strip() == "False"


def test_plan_keywords_are_the_registry():
    """After ``task`` every parameter is keyword-only; the registry's parameters
    (but ``max_regrasps``, a keyword of its own, and the hardware's) follow in the
    registry's order, typed as the registry declares them, defaulting to FROM_TASK (the
    task's value, else the registry's default)."""
    sig = inspect.signature(ikswitch.plan)
    params = list(sig.parameters.values())
    assert params[0].name == "task" and params[0].kind is inspect.Parameter.POSITIONAL_OR_KEYWORD
    assert params[-1].kind is inspect.Parameter.VAR_KEYWORD          # an OMPL peer's or HPP's options
    fixed = [(p.name, p.default) for p in params[1:5]]
    assert fixed == [("seed", 1), ("timeout", 10.0), ("max_regrasps", None), ("planner", "ikswitch")]
    assert all(p.kind is inspect.Parameter.KEYWORD_ONLY for p in params[1:-1])
    keywords = params[5:-1]
    expected = [n for n in PARAMETERS if n != "max_regrasps" and n not in PHYSICAL_PARAMS]
    assert [p.name for p in keywords] == expected == list(PLAN_KEYWORDS)
    hints = typing.get_type_hints(ikswitch.plan)
    for p in keywords:
        assert p.default is FROM_TASK, p.name
        assert hints[p.name] is PARAMETERS[p.name].type, p.name
    assert hints["return"] is PlanResult
    assert hints["task"] is ikswitch.Task


def test_plan_docstring_lists_every_keyword_with_unit_and_default():
    doc = ikswitch.plan.__doc__
    lines = {line.split("``")[1]: line for line in doc.splitlines() if line.startswith("* ``")}
    assert list(lines) == list(PLAN_KEYWORDS)
    for name in PLAN_KEYWORDS:
        p = PARAMETERS[name]
        line = lines[name]
        default = str(p.default).lower() if p.type is bool else f"{p.default:g}"
        assert f"({p.type.__name__}{', ' + p.unit if p.unit else ''}, default {default}," in line, line
        assert line.endswith(p.doc), line
    for name in ("seed", "timeout", "max_regrasps", "planner", "peer_options"):
        assert f"``{name}``" in doc
    assert "counts IK" in doc      # max_regrasps keeps its file-format name: the doc says what it counts


def test_plan_result_fields_are_typed_and_documented():
    hints = typing.get_type_hints(PlanResult)
    assert hints["plan"] == typing.Optional[ikswitch.Plan]
    assert hints["global_path"] == typing.Optional[ikswitch.GlobalPath]
    source = inspect.getsource(PlanResult)
    for name in hints:
        # every field has its "#:" comment (what pdoc and Sphinx show as its documentation)
        before = source.split(f"\n    {name}:")[0].rstrip().splitlines()[-1]
        assert before.strip().startswith("#:"), name


def test_an_unknown_keyword_is_an_error_naming_it():
    task = ikswitch.tasks.load("lshape")
    with pytest.raises(ValueError, match="'rnage'"):
        ikswitch.plan(task, rnage=0.3, timeout=1)
    with pytest.raises(TypeError):
        ikswitch.plan(task, 1)        # keyword-only after the task
    with pytest.raises(ValueError, match="'range' must be"):
        ikswitch.plan(task, range=-1.0, timeout=1)
