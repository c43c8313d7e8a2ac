"""Every parameter a task file's ``params`` or :func:`ikswitch.plan` accepts, in one table.

The planner's parameters are declared once, in C++ (``planner_parameters.hpp``:
name, type, default, range, unit, one line of documentation); this module reads
that registry through ``_core.planner_parameters()`` and adds the parameters of
the stages written in Python (timing, gripper segments, clearance). The task files' checks,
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

__all__ = ["Parameter", "PARAMETERS", "PLANNER_PARAMETERS", "RENAMED", "check_parameters", "markdown_table", "cli_help"]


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

def _timing(name, default, lower, upper, unit, doc, lower_open=True):
    return Parameter(name=name, type=float, stage="timing", default=default, lower=lower, upper=upper,
                     lower_open=lower_open, unit=unit, doc=doc)


# The parameters of the stages after the C++ planner (the timing's limits and the
# clearance a plan keeps), declared here as the planner's are in C++; the validator
# judges a plan against them.
_PYTHON_DECLARED = (
    _timing("velocity_scaling", 0.5, 0.0, 1.0, "", "fraction of every joint velocity limit a timed plan may use"),
    _timing("acceleration_scaling", 0.3, 0.0, 1.0, "",
            "fraction of every joint acceleration limit a timed plan may use"),
    _timing("object_speed_limit", 0.25, 0.0, 10.0, "m/s",
            "largest speed of the object frame's origin in a closed-chain transfer"),
    _timing("object_angular_speed_limit", 0.5, 0.0, 20.0, "rad/s",
            "largest angular speed of the object in a closed-chain transfer"),
    _timing("clearance", 0.003, 0.0, 0.1, "m",
            "least distance between arms, object and environment (but the support a placed object rests on)",
            lower_open=False),
)

#: The C++ planner's parameters (its registry), by name.
PLANNER_PARAMETERS: frozenset = frozenset(d["name"] for d in _core.planner_parameters())

#: Every parameter, by name: the C++ registry's, then the later stages'.
PARAMETERS: dict[str, Parameter] = {
    **{d["name"]: Parameter(name=d["name"], type=_TYPES[d["type"]], stage=d["stage"], default=d["default"],
                            lower=d["lower"], upper=d["upper"], lower_open=d["lower_open"], unit=d["unit"],
                            doc=d["doc"])
       for d in _core.planner_parameters()},
    **{p.name: p for p in _PYTHON_DECLARED}}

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


def cli_help() -> str:
    """The CLI's ``--param`` help: every name with its default."""
    return "planner parameter (repeatable), one of: " + ", ".join(
        f"{p.name}={str(p.default).lower() if p.type is bool else f'{p.default:g}'}" for p in PARAMETERS.values())
