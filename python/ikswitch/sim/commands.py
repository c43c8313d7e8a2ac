"""Command-line front of the simulation: ``ikswitch execute`` and the demo's execution part.

``ikswitch execute TASK PLAN.json`` runs one plan in PyBullet (compliance on
by default, ``--no-compliance`` for pure position control, ``--compare`` for
both on the same plan and model error) and prints the metrics;
:func:`demo_execution` is the execution part of ``ikswitch demo``: both modes
on the planned task (any number of arms: one leader, the others compliant
followers) with a small model error (:data:`DEMO_BASE_ERROR_MM`,
:data:`DEMO_GRASP_ERROR_DEG`), writing the animation of the compliant run, the
force plot of both and ``report.json``.
"""

from __future__ import annotations

import json
import sys
import time
from pathlib import Path

__all__ = ["DEMO_BASE_ERROR_MM", "DEMO_GRASP_ERROR_DEG", "add_execute_parser", "demo_execution", "run_execute"]

#: The demo's model error: the follower's base 3 mm off (along (1, 1, 1)) and
#: the object 1 degree off in its hand.
DEMO_BASE_ERROR_MM = 3.0
DEMO_GRASP_ERROR_DEG = 1.0


def _progress(label: str):
    """A one-line progress display on stderr ("\\r"-updated on a terminal)."""
    tty = sys.stderr.isatty()
    state = {"last": -1}

    def show(frac: float):
        pct = int(frac * 100)
        if tty:
            print(f"\r  {label}: {pct:3d}%", end="" if pct < 100 else "\n", file=sys.stderr, flush=True)
        elif pct // 25 != state["last"] // 25 or pct == 100 and state["last"] != 100:
            print(f"  {label}: {pct}%", file=sys.stderr, flush=True)
        state["last"] = pct

    return show


def _nonnegative(text: str) -> float:
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a number, got {text!r}") from None
    if not math.isfinite(v) or v < 0:
        raise argparse.ArgumentTypeError(f"must be a finite number >= 0, got {text}")
    return v


def _direction(text: str):
    import argparse

    try:
        v = [float(x) for x in text.split(",")]
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected three numbers x,y,z, got {text!r}") from None
    if len(v) != 3:
        raise argparse.ArgumentTypeError(f"expected three numbers x,y,z, got {text!r}")
    return tuple(v)


def add_execute_parser(sub) -> None:
    """Register ``ikswitch execute`` on an argparse sub-parser set."""
    from .execute import DEFAULT_ERROR_DIRECTION

    e = sub.add_parser("execute", help="execute a plan in PyBullet (leader-follower compliance) and report "
                                       "internal forces and tracking")
    e.add_argument("task", help="the task the plan is for (chair, lshape or a YAML file)")
    e.add_argument("plan", help="plan JSON (ikswitch plan --out, Plan.save)")
    e.add_argument("--no-compliance", action="store_true", help="pure position control of every arm")
    e.add_argument("--compare", action="store_true",
                   help="run both modes on the same plan and model error and compare them")
    e.add_argument("--base-error-mm", type=_nonnegative, default=0.0,
                   help="offset of the first follower's base in the simulation, mm (default 0)")
    e.add_argument("--base-error-dir", type=_direction, default=DEFAULT_ERROR_DIRECTION, metavar="X,Y,Z",
                   help="direction of that offset (default 1,1,1)")
    e.add_argument("--grasp-error-deg", type=_nonnegative, default=0.0,
                   help="rotation of the object in the first follower's hand, degrees (default 0)")
    e.add_argument("--leader", default=None, help="the position-controlled arm (name or index; default the first)")
    e.add_argument("--gui", action="store_true", help="show PyBullet's window (needs a display), in real time")
    e.add_argument("--record", metavar="FILE", help="write an animation of the run (GIF)")
    e.add_argument("--out", metavar="DIR", help="write report.json and internal_force.png there")
    e.set_defaults(func=run_execute)


def _leader_index(task, leader) -> int:
    if leader is None:
        return 0
    if leader in task.arm_names:
        return task.arm_names.index(leader)
    try:
        i = int(leader)
    except ValueError:
        raise ValueError(f"--leader: no arm {leader!r} in task {task.name!r} (arms: "
                         f"{', '.join(task.arm_names)})") from None
    if not 0 <= i < task.num_arms:
        raise ValueError(f"--leader: arm index {i} is out of range (task {task.name!r} has {task.num_arms} arms)")
    return i


def run_execute(args) -> int:
    from .. import tasks
    from .execute import ExecutionConfig, ModelError, execute, load_plan
    from .render import Recorder, save_gif
    from .report import make_report, plot_internal_force, write_report

    task = tasks.load(args.task)
    plan = load_plan(task, args.plan)
    error = ModelError.from_magnitudes(args.base_error_mm, args.grasp_error_deg, direction=args.base_error_dir)
    config = ExecutionConfig(leader=_leader_index(task, args.leader))
    if args.gui and args.compare:
        raise ValueError("--gui shows one run; leave out --compare")
    modes = [True, False] if args.compare else [not args.no_compliance]
    results = []
    for k, compliance in enumerate(modes):
        recorder = Recorder.for_task(task) if args.record and k == 0 else None
        name = "compliance" if compliance else "position control"
        r = execute(task, plan, compliance=compliance, model_error=error, config=config, gui=args.gui,
                    recorder=recorder, progress=None if args.gui else _progress(f"executing ({name})"))
        print(r.summary())
        for line in r.arms_summary():
            print("  " + line)
        results.append(r)
        if recorder is not None:
            save_gif(recorder.frames, args.record, fps=recorder.fps)
            print(f"  animation written to {args.record} ({len(recorder.frames)} frames)")
    if args.out:
        out = Path(args.out)
        main = results[0]
        pc = next((r for r in results if not r.compliance), None) if main.compliance else None
        report = make_report(main, pc, planning=plan.stats, extra={"task": task.name})
        write_report(report, out / "report.json")
        plot_internal_force(results, out / "internal_force.png", title=_plot_title(task, results[0], error))
        print(f"  report and plot written to {out / 'report.json'}, {out / 'internal_force.png'}")
    return 0 if all(r.success for r in results) else 1


def _plot_title(task, run, error) -> str:
    """The force plot's title: the task, its arms (leader and followers) and the model error."""
    followers = [task.arm_names[i] for i in range(task.num_arms) if i != run.leader]
    # The model error's arm: its own, or the first follower (as execute() applies it).
    err_arm = task.arm_names[error.arm if error.arm is not None else
                             next(i for i in range(task.num_arms) if i != run.leader)]
    return (f"{task.name}: internal force of {task.num_arms} arms (leader {task.arm_names[run.leader]}, followers "
            f"{', '.join(followers)}); model error: {err_arm}'s base {error.base_error_mm:g} mm off, grasp "
            f"{error.grasp_error_deg:g} deg")


def demo_execution(task, result, out, base_error_mm: float = DEMO_BASE_ERROR_MM,
                   grasp_error_deg: float = DEMO_GRASP_ERROR_DEG) -> bool:
    """The demo's execution part: the plan of ``result`` in PyBullet with compliance
    (recorded) and with pure position control, same model error; writes
    ``chair_flip.gif``, ``internal_force.png`` and ``report.json`` to ``out``.
    Returns whether the compliant run succeeded."""
    from .execute import ModelError, execute
    from .render import Recorder, save_gif
    from .report import make_report, plot_internal_force, write_report

    out = Path(out)
    error = ModelError.from_magnitudes(base_error_mm, grasp_error_deg)
    names = task.arm_names
    print(f"\nexecuting the plan in PyBullet (headless), {task.num_arms} arms: leader {names[0]}, compliant "
          f"followers {', '.join(names[1:])}; model error: {names[1]}'s base {error.base_error_mm:g} mm off, "
          f"the object {error.grasp_error_deg:g} deg off in its hand")
    t0 = time.perf_counter()
    recorder = Recorder.for_task(task)
    runs = []
    for compliance, label in ((True, "compliance (leader-follower)"), (False, "pure position control")):
        r = execute(task, result.plan, compliance=compliance, model_error=error,
                    recorder=recorder if compliance else None, progress=_progress(label))
        print("  " + r.summary())
        for line in r.arms_summary():
            print("    " + line)
        runs.append(r)
    comp, pos = runs
    gif = save_gif(recorder.frames, out / f"{task.name}_flip.gif" if task.name == "chair" else
                   out / f"{task.name}.gif", fps=recorder.fps)
    png = plot_internal_force([comp, pos], out / "internal_force.png", title=_plot_title(task, comp, error))
    planning = dict(result.stats)
    planning.update({"seed": result.seed, "planner": result.planner, "segments": len(result.plan.segments),
                     "plan_duration_s": result.plan.duration, "regrasps": result.plan.num_switches})
    report = make_report(comp, pos, planning=planning,
                         extra={"task": task.name, "execution_wall_time_s": time.perf_counter() - t0})
    write_report(report, out / "report.json")
    ratio = pos.peak_internal_force / max(comp.peak_internal_force, 1e-9)
    print(f"  peak internal force: {comp.peak_internal_force:.1f} N with compliance, "
          f"{pos.peak_internal_force:.1f} N with position control ({ratio:.0f}x)")
    print(f"  written: {gif} ({len(recorder.frames)} frames), {png}, {out / 'report.json'}")
    return comp.success
