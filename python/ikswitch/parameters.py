"""Every parameter a task file's ``params`` or :func:`ikswitch.plan` accepts, in one table.

The planner's parameters are declared once, in C++ (``planner_parameters.hpp``:
name, type, default, range, unit, one line of documentation); this module reads
that registry through ``_core.planner_parameters()``. The timing stage's
parameters and the collision clearance are declared once too, in the same layout,
where they are used (:data:`ikswitch.timing.parameters.DECLARED`: the timing of a
plan is a Python stage, the clearance configures the collision world a task
builds). The task files' checks,
``plan()``'s keyword checks, the CLI's ``--param`` help and the README's parameter
table (:func:`markdown_table`) are all generated from :data:`PARAMETERS`, so they
cannot disagree. An unknown name is an error that names it.
"""

from __future__ import annotations

import math
from dataclasses import dataclass
from typing import Any, Mapping

import numpy as np

from . import _core
from .timing.parameters import DECLARED as _STAGE_DECLARED

__all__ = ["CORE_PARAMETERS", "Parameter", "PARAMETERS", "RENAMED", "check_parameters", "cli_help", "keyword_list",
           "markdown_table"]


@dataclass(frozen=True)
class Parameter:
    """One declared parameter. ``type`` is ``float``, ``int`` or ``bool``; a value
    must lie in ``[lower, upper]`` (``(lower, upper]`` when ``lower_open``)."""

    name: str
    type: type
    stage: str
    default: Any
    lower: float
    upper: float
    lower_open: bool
    unit: str
    doc: str

    @property
    def range_text(self) -> str:
        if self.type is bool:
            return "true or false"
        lo = "(" if self.lower_open else "["
        hi = ")" if math.isinf(self.upper) else "]"
        return f"{lo}{_fmt(self.lower)}, {_fmt(self.upper)}{hi}"

    def problem(self, value: Any) -> str | None:
        """What is wrong with ``value`` ("must be in (0, inf), got -0.3"), or None."""
        if isinstance(value, np.generic):
            value = value.item()
        if self.type is bool:
            return None if isinstance(value, bool) else f"must be true or false, got {value!r}"
        if isinstance(value, bool) or not isinstance(value, (int, float)):
            return f"must be {'an integer' if self.type is int else 'a number'}, got {value!r}"
        if self.type is int and (not math.isfinite(value) or value != int(value)):
            return f"must be an integer, got {value!r}"
        below = value <= self.lower if self.lower_open else value < self.lower
        if not math.isfinite(value) or below or value > self.upper:
            return f"must be in {self.range_text}, got {value!r}"
        return None

    def check(self, value: Any, where: str | None = None) -> Any:
        """``value`` converted to the parameter's type; ValueError naming ``where``
        (default: the parameter's name) when it is of the wrong type or out of range."""
        problem = self.problem(value)
        if problem:
            raise ValueError(f"{where or f'parameter {self.name!r}'} {problem}")
        if isinstance(value, np.generic):
            value = value.item()
        return self.type(value)


def _fmt(x: float) -> str:
    return "inf" if math.isinf(x) else f"{x:g}"


_TYPES = {"float": float, "int": int, "bool": bool}

#: Every parameter, by name: the C++ planner's in its registry's order, then the
#: timing stage's and the clearance.
PARAMETERS: dict[str, Parameter] = {
    d["name"]: Parameter(name=d["name"], type=_TYPES[d["type"]], stage=d["stage"], default=d["default"],
                         lower=d["lower"], upper=d["upper"], lower_open=d["lower_open"], unit=d["unit"], doc=d["doc"])
    for d in list(_core.planner_parameters()) + list(_STAGE_DECLARED)}

#: The names the C++ planner takes (its registry); the others are read in Python.
CORE_PARAMETERS = frozenset(d["name"] for d in _core.planner_parameters())

#: Names that used to be accepted, and what to write instead.
RENAMED = {
    "step_size": "range (the extension step, OMPL's name for it)",
    "friction": "finger_friction (the finger pads' friction; a support's friction is its 'friction' field)",
}


def unknown_message(name: str) -> str:
    """Why ``name`` is not a parameter, with what to write instead."""
    if name in RENAMED:
        return f"is not a parameter; write {RENAMED[name]}"
    return f"is not a parameter (known: {', '.join(PARAMETERS)})"


def check_parameters(values: Mapping[str, Any], where: str = "params") -> dict:
    """``values`` checked against the registry (types, ranges, names): a new dict;
    ValueError naming ``where.NAME`` for the first bad one."""
    out = {}
    for name, value in values.items():
        p = PARAMETERS.get(name)
        if p is None:
            raise ValueError(f"{where}.{name} {unknown_message(name)}")
        out[name] = p.check(value, f"{where}.{name}")
    return out


def markdown_table() -> str:
    """The README's parameter table (a test keeps the README equal to it)."""
    rows = ["| parameter | stage | type | default | range | unit | meaning |",
            "|---|---|---|---|---|---|---|"]
    for p in PARAMETERS.values():
        default = str(p.default).lower() if p.type is bool else f"{p.default:g}"
        rows.append(f"| `{p.name}` | {p.stage} | {p.type.__name__} | {default} | {p.range_text} | {p.unit} | {p.doc} |")
    return "\n".join(rows) + "\n"


def keyword_line(p: Parameter) -> str:
    """One parameter as :func:`ikswitch.plan`'s docstring lists it: name, type,
    unit, default, range and meaning."""
    unit = f", {p.unit}" if p.unit else ""
    return (f"* ``{p.name}`` ({p.type.__name__}{unit}, default {_default_text(p)}, {p.range_text}): "
            f"{p.doc}")


def keyword_list(names) -> str:
    """The docstring list of the parameters ``names`` (:func:`keyword_line` each),
    grouped by stage in the registry's order."""
    lines, stage = [], None
    for name in names:
        p = PARAMETERS[name]
        if p.stage != stage:
            stage = p.stage
            lines += ["", f"Stage {stage!r}:", ""] if lines else [f"Stage {stage!r}:", ""]
        lines.append(keyword_line(p))
    return "\n".join(lines)


def _default_text(p: Parameter) -> str:
    return str(p.default).lower() if p.type is bool else f"{p.default:g}"


def cli_help() -> str:
    """The CLI's ``--param`` help: every name with its default."""
    return "planner parameter (repeatable), one of: " + ", ".join(
        f"{p.name}={str(p.default).lower() if p.type is bool else f'{p.default:g}'}" for p in PARAMETERS.values())
