"""Command line of ikswitch: ``ikswitch demo | plan | check | validate | export | bench | execute``.

* ``demo``: FK, IK and collision checks on the two-arm workcell, then the chair
  flip planned, validated and executed in PyBullet (compliance and pure position
  control, with a small model error), with the animation, the internal-force plot
  and ``report.json`` written to ``--out`` (default ``out/``);
* ``plan``, ``validate``: plan a task, re-check a saved result;
* ``check``: is a task file sound (:mod:`ikswitch.tasks.check`);
* ``export``: a saved plan's trajectories for a controller (ROS JointTrajectory
  layout as YAML or JSON, or CSV at a chosen rate; :mod:`ikswitch.export`);
* ``bench``: the planning benchmarks (:mod:`ikswitch.bench.cli`);
* ``execute``: run a saved plan in PyBullet (:mod:`ikswitch.sim.commands`).
"""

from __future__ import annotations

import argparse
import sys
import time

import numpy as np


def _demo(args) -> int:
    if args.task is not None:
        return _demo_task(args.task, args.seed, args.out)
    from .workcell import Workcell, translation

    cell = Workcell(object="lshape")
    left, right = cell.arms
    rng = np.random.default_rng(args.seed)
    print(f"ikswitch demo: the two-arm {left.name} workcell ({left.dof} joints per arm, "
          f"analytic IK: {left.has_analytic_ik})")

    q = rng.uniform(left.lower, left.upper)
    T = left.fk(q)
    print("\nleft arm, random q (rad):", np.array2string(q, precision=3))
    print("TCP pose:\n" + np.array2string(T, precision=4, suppress_small=True))
    t0 = time.perf_counter()
    sols = left.ik(T)
    dt = time.perf_counter() - t0
    res = max(np.abs(left.fk(s) - T).max() for s in sols)
    has_q = any(np.abs(s - q).max() < 1e-7 for s in sols)
    print(f"IK: {len(sols)} solutions within limits in {dt * 1e6:.0f} us (Python call), "
          f"worst FK residual {res:.1e}, the original q among them: {has_q}")
    for s in sols:
        print("  ", np.array2string(s, precision=3), f" score {left.ik_score(s):6.2f}")

    print("\ncollision checks (object held in the left gripper):")
    zero = np.zeros(6)
    cases = {
        "both arms upright": ([zero, zero], None),
        "left arm reaching into the support surface": ([np.radians([0, 120, 0, 0, 0, 0]), zero], None),
        "arms reaching into each other": ([np.radians([90, 90, 0, 0, 0, 0]), np.radians([-90, 90, 0, 0, 0, 0])], None),
    }
    q_hold = np.radians([10, 40, 60, 0, 80, 0])
    cases["object in the left gripper"] = ([q_hold, zero], left.fk(q_hold))
    for name, (qs, obj) in cases.items():
        obj = obj if obj is not None else translation(0.6, 0.0, 0.5)  # parked in free space
        hits = cell.world.collisions(qs, object_pose=obj, holding=[True, False])
        d, a, b, _ = cell.world.distance(qs, object_pose=obj, holding=[True, False])
        status = "COLLISION " + ", ".join(f"{x}-{y}" for x, y, _ in hits[:3]) if hits else "free"
        print(f"  {name:45s} {status}; closest {a} - {b}: {d * 1000:.1f} mm")

    print("\nplanning the chair-frame flip (reference Task 2, at most 3 IK switches):")
    return _demo_task("chair", args.seed, args.out, quiet_header=True)


def _demo_task(name, seed, out_dir, quiet_header: bool = False) -> int:
    """The demo's planning and execution part on any task: plan, validate, save the
    plan, execute it in PyBullet (compliance and position control)."""
    from pathlib import Path

    from . import tasks
    from .planner import plan
    from .validate import validate

    task = tasks.load(name)
    if not quiet_header:
        print(f"ikswitch demo: task {task.name!r}, {task.num_arms} arms ({', '.join(task.arm_names)}), "
              f"at most {task.max_regrasps} IK switches")
    result = plan(task, seed=seed, timeout=30)
    print("  " + result.summary())
    if not result.success:
        return 1
    report = validate(task, result)
    print(f"  independent validation: {'OK' if report.ok else 'FAILED'}")
    timing = result.plan.stats["timing"]
    print(f"  timed at {timing['velocity_scaling']:g} of the joint velocity limits and "
          f"{timing['acceleration_scaling']:g} of the acceleration limits, the object at most "
          f"{timing['object_speed_limit']:g} m/s and {timing['object_angular_speed_limit']:g} rad/s; knots every "
          f"{timing['knot_period'] * 1000:g} ms or less; {result.plan.duration:.1f} s in all:")
    for k, seg in enumerate(result.plan.segments):
        arm = "" if seg.arm is None else f" ({task.arm_names[seg.arm]} arm)"
        grip = "" if seg.gripper is None else (f"  gripper {seg.gripper['action']}s ({seg.gripper['force']:g} N, "
                                               f"{seg.gripper['duration']:g} s + {seg.gripper['settle']:g} s)")
        print(f"    {k:2d} {seg.kind:9s}{arm:12s} {len(seg.times):5d} knots {seg.duration:6.2f} s{grip}")
    out = Path(out_dir)
    out.mkdir(parents=True, exist_ok=True)
    result.plan.save(out / f"{task.name}_plan.json")
    from .export import write_ros

    write_ros(result.plan, out / f"{task.name}_trajectory.yaml")
    print(f"  plan written to {out / (task.name + '_plan.json')}, its trajectories (ROS JointTrajectory layout) to "
          f"{out / (task.name + '_trajectory.yaml')}")
    if not report.ok:
        return 1
    from .sim.commands import demo_execution

    executed = demo_execution(task, result, out)
    return 0 if executed else 1


def _plan(args) -> int:
    import json

    from . import tasks
    from .planner import plan
    from .validate import validate

    task = tasks.load(args.task)
    params = {}
    for item in args.param or []:
        key, _, value = item.partition("=")
        if not _:
            raise ValueError(f"--param expects KEY=VALUE, got {item!r}")
        params[key] = json.loads(value) if value.strip()[:1] in "-0123456789.tf[{" else value
    result = plan(task, seed=args.seed, timeout=args.timeout, max_regrasps=args.max_regrasps,
                  planner=args.planner, **params)
    line = result.summary()
    if result.success:
        report = validate(task, result)
        line += "; validated" if report.ok else f"; VALIDATION FAILED ({len(report.failures)} problems)"
        if not report.ok:
            print(report, file=sys.stderr)
    print(line)
    if args.out:
        with open(args.out, "w") as f:
            json.dump(result.to_dict(), f)
    return 0 if result.success else 1


def _validate(args) -> int:
    from . import tasks
    from .validate import validate

    report = validate(tasks.load(args.task), args.path)
    print(report)
    return 0 if report.ok else 1


def _parameters(args) -> int:
    from .parameters import markdown_table

    print(markdown_table(), end="")
    return 0


def _export(args) -> int:
    from pathlib import Path

    from .export import write_csv, write_ros
    from .plan_format import Plan

    plan = Plan.load(args.plan)
    if args.rate is not None and args.format != "csv":
        raise ValueError("--rate applies to --format csv (the ros format writes the plan's own knots)")
    out = args.out
    if out is None:
        stem = Path(args.plan).with_suffix("")
        out = f"{stem}_trajectory.{'csv' if args.format == 'csv' else 'yaml'}"
    if args.format == "csv":
        rate = 100.0 if args.rate is None else args.rate
        write_csv(plan, out, rate=rate)
        print(f"{out}: {plan.duration:.2f} s of {len(plan.arms)} arm(s) at {rate:g} Hz")
    else:
        write_ros(plan, out)
        print(f"{out}: {len(plan.arms)} JointTrajectory ({plan.num_waypoints - len(plan.segments) + 1} points each, "
              f"{plan.duration:.2f} s) and {len(plan.gripper_events())} gripper event(s)")
    return 0


def _positive_rate(text):
    import argparse
    import math

    try:
        v = float(text)
    except ValueError:
        raise argparse.ArgumentTypeError(f"expected a rate in Hz, got {text!r}") from None
    if not math.isfinite(v) or v <= 0:
        raise argparse.ArgumentTypeError(f"the rate must be a positive number of samples per second, got {text}")
    return v


def _check(args) -> int:
    from pathlib import Path

    from . import tasks

    out = Path(args.out)
    try:
        task = tasks.load(args.task)
    except ValueError as e:
        # the task does not even build: that is the report (the message names the field)
        out.mkdir(parents=True, exist_ok=True)
        text = f"task {args.task!r}: check FAILED: it does not load\n  error: {e}"
        print(text)
        (out / f"{Path(args.task).stem}_check.txt").write_text(text + "\n")
        return 1
    report = task.check(budget=args.budget, out_dir=out, seed=args.seed, render=not args.no_render)
    print(report)
    print(f"report: {out / (task.name + '_check.txt')} (and .json)")
    return 0 if report.ok else 1


def main(argv=None) -> int:
    from .parameters import cli_help
    from .planner import PLANNERS

    parser = argparse.ArgumentParser(prog="ikswitch", description="Closed-chain multi-arm manipulation planning")
    sub = parser.add_subparsers(dest="command", required=True)
    demo = sub.add_parser("demo", help="FK, IK and collision checks on the two-arm workcell, then plan, validate "
                                       "and execute the chair flip in PyBullet (report, plot, animation in --out)")
    demo.add_argument("--seed", type=int, default=0)
    demo.add_argument("--out", default="out", help="folder for the demo's files (default: out)")
    demo.add_argument("--task", default=None, help="plan, validate and execute this task instead of the chair "
                                                   "(a built-in name such as ur5_trio, or a YAML file)")
    demo.set_defaults(func=_demo)
    pa = sub.add_parser("parameters", help="every planner parameter: type, default, range, unit, meaning (the "
                                           "README's table, in Markdown)")
    pa.set_defaults(func=_parameters)
    p = sub.add_parser("plan", help="plan a task (a built-in name such as chair, lshape, or a YAML file)")
    p.add_argument("task")
    p.add_argument("--seed", type=int, default=1)
    p.add_argument("--timeout", type=float, default=10.0, help="seconds (default 10)")
    p.add_argument("--max-regrasps", type=int, default=None,
                   help="the largest number of IK switches (release, transit, grasp) in the plan; default: the task's "
                        "max_regrasps")
    p.add_argument("--planner", choices=list(PLANNERS), default="ikswitch",
                   help="ompl, ompl-projected: the OMPL peer (ikswitch.peers.ompl); hpp: HPP's manipulation "
                        "planner (needs 'pip install ikswitch[peers]')")
    p.add_argument("--param", action="append", metavar="KEY=VALUE", help=cli_help())
    p.add_argument("--out", help="write the result (stats and path) as JSON")
    p.set_defaults(func=_plan)
    c = sub.add_parser("check", help="is a task sound? reachability, IK combinations, nearest pairs, mass, "
                                     "placements, connectivity, pictures of start and goal (into --out)")
    c.add_argument("task", help="a built-in task name or a YAML task file")
    c.add_argument("--budget", type=float, default=20.0,
                   help="seconds for the connectivity screening (default 20; 0 skips it)")
    c.add_argument("--out", default="out/check", help="folder for the report and the pictures (default out/check)")
    c.add_argument("--seed", type=int, default=0)
    c.add_argument("--no-render", action="store_true", help="no pictures")
    c.set_defaults(func=_check)
    v = sub.add_parser("validate", help="re-check a saved result, plan or path from scratch")
    v.add_argument("task")
    v.add_argument("path", help="JSON written by 'ikswitch plan --out', Plan.save or GlobalPath.save "
                                "(the format is detected)")
    v.set_defaults(func=_validate)
    x = sub.add_parser("export", help="write a plan's trajectories for a controller: ROS JointTrajectory layout "
                                      "(YAML or JSON) with the gripper events, or CSV at a chosen rate")
    x.add_argument("plan", help="plan JSON (ikswitch plan --out, Plan.save)")
    x.add_argument("--format", choices=["ros", "csv"], default="ros",
                   help="ros: each arm's trajectory_msgs/JointTrajectory (the plan's knots) and the gripper events; "
                        "csv: samples at --rate (default ros)")
    x.add_argument("--rate", type=_positive_rate, default=None, help="samples per second of --format csv (default 100)")
    x.add_argument("--out", help="output file (ros: .yaml/.yml for YAML, else JSON; default: beside the plan)")
    x.set_defaults(func=_export)
    from .bench.cli import add_parser as add_bench_parser

    add_bench_parser(sub)
    from .sim.commands import add_execute_parser

    add_execute_parser(sub)
    args = parser.parse_args(argv)
    from .peers.hpp import MissingExtraError

    try:
        return args.func(args)
    except (ValueError, FileNotFoundError, MissingExtraError) as e:
        print(f"ikswitch: error: {e}", file=sys.stderr)
        return 2


if __name__ == "__main__":
    sys.exit(main())
