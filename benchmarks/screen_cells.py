"""Do a task's start and goal need its IK switches? The screening of the reference cells.

    python benchmarks/screen_cells.py ur5_bar panda_rod tri_plate [--limit0 20] [--seeds 3] [--runs 5]

For each task: (1) the straight closed-chain tracking from the start towards the goal
pose without switches must stop (a joint limit, a collision); (2) with IK-switch limit 0,
neither the IK-switch planner nor the OMPL constrained baseline (ProjectedStateSpace +
RRTConnect, range 0.3) may find a path in ``--limit0`` seconds (``--seeds`` seeds
each); (3) at the task's limit the IK-switch planner must solve it (``--runs`` seeds,
every plan validated). Prints one line per check and a verdict; nothing is written.

    python benchmarks/screen_cells.py ur5_bar --goal-combos [--limit0 8]

screens every collision-free IK combination at the goal pose instead, as the designated goal
configuration: both planners with IK-switch limit 0 for ``--limit0`` s each, and the IK-switch
planner at the task's limit; it prints the combinations that neither connects without a switch
(the candidates for ``goal_q``), best score first. This is how the cells' goal_q were chosen.
"""

from __future__ import annotations

import argparse
import time

import numpy as np


def screen(name, limit0, seeds, runs, timeout) -> bool:
    from ikswitch import _core, tasks, validate
    from ikswitch.planner import plan, system_of

    task = tasks.load(name)
    t0 = time.perf_counter()
    tr = _core.track(system_of(task), [np.asarray(q) for q in task.start_q], np.asarray(task.start_pose),
                     np.asarray(task.goal_pose), False)
    tracking_ok = tr["status"] != "reached"
    print(f"{task.name}: straight tracking: {tr['status']} {tr.get('reason', '')} "
          f"-> {'ok (stops)' if tracking_ok else 'REACHES THE GOAL'}", flush=True)
    limit0_ok = True
    for planner, kw in (("ikswitch", {}), ("ompl-projected", {"range": 0.3})):
        for seed in range(seeds):
            r = plan(task, seed=seed, timeout=limit0, max_regrasps=0, planner=planner, **kw)
            solved = r.success and validate(task, r).ok
            limit0_ok &= not solved
            print(f"  limit 0, {planner} seed {seed}: {r.status} ({r.stats.get('total_time', 0):.2f} s)"
                  + (" -> SOLVED WITHOUT A SWITCH" if solved else ""), flush=True)
    ok_runs, times, switches = 0, [], []
    for seed in range(runs):
        r = plan(task, seed=seed, timeout=timeout)
        valid = r.success and validate(task, r).ok
        ok_runs += valid
        if valid:
            times.append(r.stats["total_time"])
            switches.append(r.stats["regrasps"])
        print(f"  limit {task.max_regrasps}, seed {seed}: {r.summary()}{'' if valid or not r.success else ' INVALID'}",
              flush=True)
    switch_ok = ok_runs == runs
    verdict = tracking_ok and limit0_ok and switch_ok
    print(f"{task.name}: {'NEEDS ITS SWITCHES' if verdict else 'NOT SCREENED'}: tracking stops {tracking_ok}, "
          f"limit 0 unsolved {limit0_ok}, {ok_runs}/{runs} valid at limit {task.max_regrasps}"
          + (f" (mean {np.mean(times):.3f} s, switches {switches})" if times else "")
          + f" [{time.perf_counter() - t0:.0f} s]", flush=True)
    return verdict


def screen_goal_combinations(name, limit0, timeout) -> None:
    from ikswitch import tasks
    from ikswitch.planner import plan

    task = tasks.load(name)
    combos = task.ik_combinations()
    print(f"{task.name}: {len(combos)} collision-free goal combinations", flush=True)
    found = []
    for i, (qs, score) in enumerate(combos):
        t = task.replace(goal_q=[q.tolist() for q in qs])
        r0 = plan(t, seed=0, timeout=limit0, max_regrasps=0)
        b0 = plan(t, seed=0, timeout=limit0, max_regrasps=0, planner="ompl-projected", range=0.3)
        r1 = plan(t, seed=0, timeout=timeout) if not (r0.success or b0.success) else None
        ok = r1 is not None and r1.success
        print(f"  combination {i:2d} (score {score:.2f}): limit 0 ikswitch {r0.success}, baseline {b0.success}"
              + (f"; at limit {task.max_regrasps}: {r1.summary()}" if r1 is not None else ""), flush=True)
        if ok:
            found.append((i, qs))
    for i, qs in found:
        print(f"candidate {i}: goal_q: {[np.round(q, 12).tolist() for q in qs]}")


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("tasks", nargs="+")
    ap.add_argument("--limit0", type=float, default=20.0, help="seconds per limit-0 run (default 20)")
    ap.add_argument("--seeds", type=int, default=2, help="limit-0 seeds per planner (default 2)")
    ap.add_argument("--runs", type=int, default=5, help="runs at the task's limit (default 5)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per run at the limit (default 30)")
    ap.add_argument("--goal-combos", action="store_true", help="screen the goal pose's IK combinations as goal_q")
    args = ap.parse_args(argv)
    if args.goal_combos:
        for t in args.tasks:
            screen_goal_combinations(t, args.limit0, args.timeout)
        return 0
    results = [screen(t, args.limit0, args.seeds, args.runs, args.timeout) for t in args.tasks]
    return 0 if all(results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
