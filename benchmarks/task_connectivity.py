"""Which start configurations of a task are connected to its goal without an IK switch?

    python benchmarks/task_connectivity.py chair [--timeout 15] [--seeds 1] [--confirm 60]

For every collision-free IK combination at the task's start pose (one IK
solution per arm, the arms holding the object), runs the OMPL constrained
baseline (`ompl-projected`: ProjectedStateSpace + RRTConnect, range 0.3, partial
extension) from it towards the
task's goal with IK-switch limit 0, for ``--timeout`` seconds and ``--seeds``
seeds. The goal is the task's designated goal configuration (``goal_q``) when
it has one, else every collision-free IK combination at the goal pose (OMPL
GoalStates). A combination the baseline connects is in the goal's component.
The others are then run with ``--confirm`` seconds (the reference's 60 s) and,
with the IK-switch planner, at the task's IK-switch limit (they must stay
solvable).

This checks that a task's start and goal are "essentially mutually
disconnected" (reference data, section 5). It showed that the chair's goal
pose alone is not: each start combination run long enough (six of them)
reached some of its IK combinations without an IK switch, which is why
chair.yaml designates its goal configuration.

Prints one line per combination and a summary; nothing is written.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def main(argv=None) -> int:
    from ikswitch import tasks, validate
    from ikswitch.planner import goal_configurations, plan, system_of

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("task")
    ap.add_argument("--timeout", type=float, default=15.0, help="screening time per combination and seed (s)")
    ap.add_argument("--seeds", type=int, default=1, help="screening seeds per combination")
    ap.add_argument("--confirm", type=float, default=60.0,
                    help="baseline time for the combinations the screening did not connect (s; 0 skips)")
    ap.add_argument("--confirm-seeds", type=int, default=2)
    ap.add_argument("--only", type=int, nargs="*", help="combination indices to run (default all)")
    args = ap.parse_args(argv)

    task = tasks.load(args.task)
    system = system_of(task)
    combos = system.ik_combinations(np.asarray(task.start_pose), [np.asarray(q) for q in task.start_q])
    goals = goal_configurations(task)
    current = [np.asarray(q) for q in task.start_q]
    print(f"{task.name}: {len(combos)} collision-free start combinations, {len(goals)} goal combinations; "
          f"screening {args.timeout:g} s x {args.seeds} seed(s)")
    disconnected = []
    for i, qs in enumerate(combos):
        if args.only is not None and i not in args.only:
            continue
        mark = " (the task's start_q)" if all(np.allclose(a, b) for a, b in zip(qs, current)) else ""
        t_task = task.replace(start_q=[q.tolist() for q in qs])
        times = []
        for seed in range(args.seeds):
            r = plan(t_task, seed=seed, timeout=args.timeout, max_regrasps=0, planner="ompl-projected", range=0.3)
            if r.success and not validate(t_task, r).ok:
                print(f"  combination {i}: seed {seed}: baseline path INVALID")
                continue
            times.append(r.stats["total_time"] if r.success else None)
            if r.success:
                break
        solved = [t for t in times if t is not None]
        q6 = " ".join(f"{np.degrees(q[5]):7.1f}" for q in qs)
        q4 = " ".join(f"{np.degrees(q[3]):7.1f}" for q in qs)
        print(f"  combination {i:2d}{mark}: J4 {q4} deg, J6 {q6} deg: "
              + (f"connected in {solved[0]:.2f} s" if solved else "not connected"), flush=True)
        if not solved:
            disconnected.append((i, qs, t_task))
    print(f"{len(disconnected)} combination(s) not connected in the screening: {[i for i, _, _ in disconnected]}")
    if args.confirm <= 0:
        return 0
    for i, qs, t_task in disconnected:
        t0 = time.perf_counter()
        base = [plan(t_task, seed=100 + s, timeout=args.confirm, max_regrasps=0, planner="ompl-projected", range=0.3)
                for s in range(args.confirm_seeds)]
        lim0 = plan(t_task, seed=100, timeout=args.confirm, max_regrasps=0)
        full = [plan(t_task, seed=s, timeout=30) for s in range(5)]
        ok_full = [r for r in full if r.success and validate(t_task, r).ok]
        print(f"  combination {i}: baseline {args.confirm:g} s: "
              f"{sum(r.success for r in base)}/{len(base)} solved; ikswitch limit 0: {lim0.status}; "
              f"ikswitch limit {t_task.max_regrasps}: {len(ok_full)}/5 valid, regrasps "
              f"{[r.stats['regrasps'] for r in ok_full]}, mean total "
              f"{np.mean([r.stats['total_time'] for r in ok_full]) if ok_full else float('nan'):.3f} s "
              f"({time.perf_counter() - t0:.0f} s); start_q: {[np.round(q, 12).tolist() for q in qs]}", flush=True)
    return 0


if __name__ == "__main__":
    raise SystemExit(main())
