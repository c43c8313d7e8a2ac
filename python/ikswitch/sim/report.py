"""The comparison of runs: the internal-force plot (PNG) and the report (JSON).

:func:`plot_internal_force` draws the internal force between the arms over
time for one or more :class:`~ikswitch.sim.execute.ExecutionResult` (e.g.
compliance on and off on the same plan and model error); :func:`make_report`
puts planning statistics and each run's metrics into one dict, which
:func:`write_report` saves as JSON.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

__all__ = ["make_report", "plot_internal_force", "write_report"]


def _label(result) -> str:
    return "compliance (leader-follower)" if result.compliance else "pure position control"


def plot_internal_force(results, path, title: str = "") -> Path:
    """Internal force (N, top) and torque (N m, bottom) over simulated time, one
    line per run (for k arms the largest over the holding arms); the spans where
    an arm is released are shaded."""
    import matplotlib

    matplotlib.use("Agg")            # files only, no display
    import matplotlib.pyplot as plt

    if not results:
        raise ValueError("plot_internal_force: no runs to plot")
    fig, (ax_f, ax_t) = plt.subplots(2, 1, figsize=(9, 5.5), sharex=True)
    for r in results:
        ax_f.plot(r.times, r.internal_force, lw=1.2, label=f"{_label(r)}: peak {r.peak_internal_force:.1f} N, "
                                                           f"RMS {r.rms_internal_force:.1f} N")
        ax_t.plot(r.times, r.internal_torque, lw=1.2, label=_label(r))
    holding = getattr(results[0], "holding", None)      # (n, arms); an arm released: shaded
    open_chain = ~holding.all(axis=1) if holding is not None and holding.size else ~results[0].closed
    t = results[0].times
    if len(t):
        edges = np.flatnonzero(np.diff(np.concatenate([[0], open_chain.astype(int), [0]])))
        for a, b in zip(edges[::2], edges[1::2]):
            for ax in (ax_f, ax_t):
                ax.axvspan(t[a], t[min(b, len(t) - 1)], color="0.9", lw=0)
    ax_f.set_ylabel("internal force (N)")
    ax_t.set_ylabel("internal torque (N m)")
    ax_t.set_xlabel("simulated time (s); shaded: an arm released")
    ax_f.legend(loc="upper right", fontsize=8)
    ax_f.set_ylim(bottom=0)
    ax_t.set_ylim(bottom=0)
    for ax in (ax_f, ax_t):
        ax.grid(alpha=0.3)
    if title:
        ax_f.set_title(title, fontsize=10)
    fig.tight_layout()
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def _finite(v):
    """JSON has no NaN or infinity: None instead."""
    if isinstance(v, float) and not math.isfinite(v):
        return None
    if isinstance(v, dict):
        return {k: _finite(x) for k, x in v.items()}
    if isinstance(v, (list, tuple)):
        return [_finite(x) for x in v]
    return v


def make_report(main, position_control=None, planning=None, extra=None) -> dict:
    """The report: ``main``'s metrics at the top level (``success``,
    ``peak_internal_force_n``, ``rms_internal_force_n``, ``max_object_error_m``,
    ``dropped``, ...), the position-control run's under ``position_control``,
    the planning statistics under ``planning`` and anything in ``extra``."""
    d = {}
    if planning is not None:
        d["planning"] = dict(planning)
    d.update(main.metrics_dict())
    if position_control is not None:
        d["position_control"] = position_control.metrics_dict()
        if position_control.peak_internal_force > 0:
            d["peak_internal_force_ratio"] = main.peak_internal_force / position_control.peak_internal_force
    if extra:
        d.update(extra)
    return _finite(d)


def write_report(report: dict, path) -> Path:
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    path.write_text(json.dumps(_finite(report), indent=2) + "\n")
    return path
