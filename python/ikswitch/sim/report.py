"""The comparison of runs: the internal-force plot (PNG) and the report (JSON).

:func:`plot_internal_force` draws the internal force of each arm (named, with
its role: leader or follower) over time for one or more :class:`~ikswitch.sim.execute.ExecutionResult` (e.g.
compliance on and off on the same plan and model error); :func:`make_report`
puts planning statistics and each run's metrics into one dict, which
:func:`write_report` saves as JSON.
"""

from __future__ import annotations

import json
import math
from pathlib import Path

import numpy as np

__all__ = ["internal_force_figure", "make_report", "plot_internal_force", "write_report"]


def _label(result) -> str:
    return "compliance (leader-follower)" if result.compliance else "pure position control"


def _arm_label(result, i) -> str:
    label = getattr(result, "arm_label", None)
    return label(i) if label is not None else f"arm {i}"


def _shade_released(axes, result) -> None:
    """Grey spans where an arm is released, the released arms' names at the top."""
    holding = getattr(result, "holding", None)      # (n, arms)
    t = result.times
    if holding is None or not holding.size or not len(t):
        return
    names = list(getattr(result, "arm_names", ())) or [str(i) for i in range(holding.shape[1])]
    open_chain = ~holding.all(axis=1)
    edges = np.flatnonzero(np.diff(np.concatenate([[0], open_chain.astype(int), [0]])))
    for a, b in zip(edges[::2], edges[1::2]):
        for ax in axes:
            ax.axvspan(t[a], t[min(b, len(t) - 1)], color="0.9", lw=0)
        away = [names[i] for i in np.flatnonzero(~holding[a:b].all(axis=0))]
        axes[0].text(0.5 * (t[a] + t[min(b, len(t) - 1)]), 1.0, ", ".join(away), transform=axes[0].get_xaxis_transform(),
                     ha="center", va="bottom", fontsize=7, color="0.35")


def plot_internal_force(results, path, title: str = "") -> Path:
    """Internal force (N, top: one line per arm, its deviation from the holding hands'
    mean, each run a line style) and torque (N m, bottom: the largest over the holding
    arms, one line per run) over simulated time; the legend names each arm and its
    role; the spans where an arm is released are shaded and name it. Written as PNG."""
    import matplotlib.pyplot as plt

    fig = internal_force_figure(results, title)
    path = Path(path)
    path.parent.mkdir(parents=True, exist_ok=True)
    fig.savefig(path, dpi=110)
    plt.close(fig)
    return path


def internal_force_figure(results, title: str = ""):
    """The matplotlib figure of :func:`plot_internal_force` (Agg backend: files only)."""
    import matplotlib

    matplotlib.use("Agg")            # files only, no display
    import matplotlib.pyplot as plt

    if not results:
        raise ValueError("plot_internal_force: no runs to plot")
    fig, (ax_f, ax_t) = plt.subplots(2, 1, figsize=(9, 6), sharex=True)
    styles = ["-", "--", ":", "-."]
    colours = plt.rcParams["axes.prop_cycle"].by_key()["color"]
    for k, r in enumerate(results):
        ls = styles[k % len(styles)]
        per_arm = getattr(r, "internal_force_per_arm", None)
        if per_arm is None:
            ax_f.plot(r.times, r.internal_force, ls, lw=1.1, label=_label(r))
        else:
            for i in range(per_arm.shape[1]):
                f = per_arm[:, i]
                peak = float(np.nanmax(f)) if np.isfinite(f).any() else 0.0
                ax_f.plot(r.times, f, ls, lw=1.1, color=colours[i % len(colours)],
                          label=f"{_arm_label(r, i)}, {_label(r)}: peak {peak:.1f} N")
        ax_t.plot(r.times, r.internal_torque, ls, lw=1.1, color="0.2" if k == 0 else "0.55",
                  label=f"{_label(r)}: peak {r.peak_internal_torque:.2f} N m")
    _shade_released((ax_f, ax_t), results[0])
    ax_f.set_ylabel("internal force per arm (N)")
    ax_t.set_ylabel("internal torque,\nlargest over the arms (N m)")
    ax_t.set_xlabel("simulated time (s); shaded: an arm released (named above)")
    ax_f.legend(loc="upper right", fontsize=7)
    ax_t.legend(loc="upper right", fontsize=7)
    ax_f.set_ylim(bottom=0)
    ax_t.set_ylim(bottom=0)
    for ax in (ax_f, ax_t):
        ax.grid(alpha=0.3)
    if title:
        fig.suptitle(title, fontsize=9)
    fig.tight_layout()
    return fig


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
