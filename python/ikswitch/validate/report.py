"""The result of a validation (:class:`ValidationReport`) and the collector of
its failure messages."""

from __future__ import annotations

from dataclasses import dataclass, field

__all__ = ["Failures", "ValidationReport", "small"]


@dataclass
class ValidationReport:
    """``ok``; ``failures``: one line per failed check, naming where (segment or
    transfer, and time or waypoint); ``checks``: what was measured (maxima,
    counts, the grid step). True when ok."""

    ok: bool
    failures: list = field(default_factory=list)
    checks: dict = field(default_factory=dict)

    def __bool__(self) -> bool:
        return self.ok

    def __str__(self) -> str:
        what = "plan" if self.checks.get("kind") == "plan" else "global path"
        summary = "; ".join(_summary(self.checks, what))
        if self.ok:
            return f"valid {what}: {summary}"
        lines = [f"INVALID {what}: {len(self.failures)} failure(s)" + (f" ({summary})" if summary else "")]
        lines += [f"  - {f}" for f in self.failures]
        return "\n".join(lines)


def _summary(c: dict, what: str) -> list:
    parts = []
    if what == "plan" and "segments" in c:
        parts.append(f"{c['segments']} segment(s): {c['transfers']} transfer(s), {c['ik_switches']} IK switch(es), "
                     f"{c['waypoints']} waypoints, {c['duration']:.3g} s")
        if "grid_step" in c:
            parts.append(f"checked every {1e3 * c['grid_step']:.3g} ms ({c['grid_samples']} samples)")
    elif "transfers" in c:
        parts.append(f"{c['transfers']} transfer(s), {c['switches']} IK switch(es), {c['waypoints']} waypoints")
    if "max_position_residual" in c:
        parts.append(f"max grasp residual {c['max_position_residual']:.2g} m, {c['max_rotation_residual']:.2g} rad")
    if "max_joint_speed_ratio" in c:
        parts.append(f"max joint speed {100 * c['max_joint_speed_ratio']:.0f}% of the limit")
    if "max_joint_acceleration_ratio" in c:
        parts.append(f"max joint acceleration {100 * c['max_joint_acceleration_ratio']:.0f}% of the limit")
    if "min_clearance" in c and c["min_clearance"] is not None:
        parts.append(f"min distance {1e3 * c['min_clearance']:.3g} mm (clearance {1e3 * c['clearance']:.3g} mm, "
                     f"{c['distance_queries']} distance queries)")
    if what == "plan" and "statics" in c:
        parts.append(f"statics: {c['statics']}")
    return parts


def small(x: float) -> str:
    """A residual for a message: 3 significant digits, 0 below 1e-9."""
    return "0" if abs(x) < 1e-9 else f"{x:.3g}"


class Failures:
    """Failure messages, at most ``limit`` listed per kind (the rest counted)."""

    def __init__(self, limit: int):
        self.limit = limit
        self.lines: list = []
        self.counts: dict = {}

    def add(self, kind: str, message: str) -> None:
        n = self.counts.get(kind, 0)
        self.counts[kind] = n + 1
        if n < self.limit:
            self.lines.append(message)

    def __bool__(self) -> bool:
        return bool(self.counts)

    def result(self) -> list:
        out = list(self.lines)
        for kind, n in self.counts.items():
            if n > self.limit:
                out.append(f"... and {n - self.limit} more {kind} failure(s) not listed")
        return out
