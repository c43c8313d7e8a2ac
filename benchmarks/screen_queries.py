"""Chooses the harder same-component queries and writes python/ikswitch/tasks/harder_queries.json.

    python benchmarks/screen_queries.py [--per-class 3] [--timeout 2] [--seeds 2] [--candidates 40]

How a query is chosen (OMPL plays no part):

1. A start: a reference task's start, or its goal pose with its designated (chair) or
   best-scoring (L-shape) goal configuration; the three-arm L-shape's start.
2. A goal pose drawn at random for the class until one has a collision-free IK
   combination (the generator's seed and the number of draws are recorded; the
   first ``long`` goal is the chair's reference goal pose, the first ``three-arm`` one
   a 5 mm lift), rotated about a near-vertical axis (``long``, ``obstacle``) or any axis:
   ``long``: 0.4-0.7 m away, rotated by 90-160 deg; ``obstacle``: 0.3-0.6 m, up to
   120 deg; ``near-limits``: 0.15-0.5 m, up to 120 deg; ``three-arm``: 0.05-0.3 m, up
   to 60 deg. The pose must lie in the task's sampling box, at least 0.12 m above the
   board. Obstacles are placed in the L-shape's cell only (the 0.9 m chair collides
   with a post under its path at the start already).
3. Its collision-free IK combinations, closest to the start in joint space first; for
   ``near-limits`` only those with a joint within 0.05 rad of its limit (unless the
   start has one).
4. The IK-switch planner at IK-switch limit 0 from the start to each of the first
   ``--combos`` combinations in turn (that combination designated; every combination
   of the chair's goal pose), ``--seeds`` seeds of ``--timeout`` s. The first
   combination a run connects is the query's goal; the run (planner, seed, timeout,
   time) is recorded.
5. ``obstacle``: on such a connected move, a post (``post.urdf``) or a shelf
   (``shelf.urdf``, its long side across the move) on the board under the point 0.5
   (else 0.4, 0.6, 0.3, 0.7) of the way along the object's straight path; kept when start and
   goal stay collision free, the tracker's straight line from start to goal runs into
   it (trapped by a collision, which it was not without it) and the screening of
   step 4 connects the move around it (the run is recorded).

Each class takes the first ``--per-class`` queries admitted, from at most
``--candidates`` goal poses. The file also records, per class, how many goal poses
and combinations were tried.
"""

from __future__ import annotations

import argparse
import datetime
import json
import shlex
import subprocess
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]

NEAR_LIMIT = 0.05   # rad: a joint this close to a limit is "near" it
FRACTIONS = (0.5, 0.4, 0.6, 0.3, 0.7)   # where along the straight path an obstacle is tried
LONG_DISTANCE = 0.4
LONG_ROTATION = np.pi / 2


def random_rotation(rng, lo, hi, tilt):
    """A rotation by an angle uniform in [lo, hi] (either sense) about an axis that is
    vertical plus a Gaussian tilt of size ``tilt`` (inf: uniform on the sphere)."""
    from scipy.spatial.transform import Rotation

    axis = rng.normal(size=3) if not np.isfinite(tilt) else np.array([0.0, 0.0, 1.0]) + tilt * rng.normal(size=3)
    axis /= np.linalg.norm(axis)
    return Rotation.from_rotvec(axis * rng.uniform(lo, hi) * rng.choice([-1.0, 1.0])).as_matrix()


def random_goal(rng, task, start_pose, dist, rot, tilt, accept, tries=5000):
    """A pose ``dist`` (m, range) away from ``start_pose``, rotated by ``rot`` (rad, range)
    about a near-vertical axis (``tilt``), in the task's sampling box and at least 0.12 m
    above the board, whose IK combinations (closest to the start first) ``accept``
    filters to a non-empty list: ``(pose, combinations, draws)``, or None after ``tries``."""
    from ikswitch.planner import system_of

    S = np.asarray(start_pose)
    lo, hi = np.asarray(task.sampling_box.lower), np.asarray(task.sampling_box.upper)
    system, ref = system_of(task), [np.asarray(q) for q in task.start_q]
    for n in range(1, tries + 1):
        d = rng.normal(size=3)
        d[2] *= 0.5
        d *= rng.uniform(*dist) / np.linalg.norm(d)
        G = np.array(S)
        G[:3, :3] = random_rotation(rng, *rot, tilt) @ S[:3, :3]
        G[:3, 3] = S[:3, 3] + d
        if not (np.all(G[:3, 3] >= lo) and np.all(G[:3, 3] <= hi) and G[2, 3] >= 0.12):
            continue
        combos = accept(system.ik_combinations(G, ref))
        if combos:
            return G, combos, n
    return None


def joint_margin(task, qs) -> float:
    """The smallest distance (rad) of any joint to its limits."""
    out = np.inf
    for arm, q in zip(task.make_arms(), qs):
        q = np.asarray(q)
        out = min(out, float(np.min(np.minimum(q - arm.lower, arm.upper - q))))
    return out


def starts():
    """``[(base name, task at that start)]``: the starts the goal poses are drawn around."""
    from ikswitch import tasks
    from ikswitch.tasks.queries import three_arm_lshape

    out = []
    for name in ("lshape", "chair"):
        t = tasks.load(name)
        out.append((name, t))
        goal_q = t.goal_q if t.goal_q is not None else t.ik_combinations(np.asarray(t.goal_pose))[0][0]
        out.append((name, t.replace(start_pose=t.goal_pose, start_q=[np.asarray(q) for q in goal_q],
                                    goal_pose=t.start_pose, name=name)))
    return out, [("lshape3", three_arm_lshape())]


def straight_line(task, goal_pose) -> str:
    from ikswitch import _core
    from ikswitch.planner import system_of

    r = _core.track(system_of(task), [np.asarray(q) for q in task.start_q], np.asarray(task.start_pose),
                    np.asarray(goal_pose), allow_regrasp=False)
    return r["status"] if r["status"] == "reached" else f"{r['status']}: {r.get('reason', '')}"


def obstacle_at(task, goal_pose, kind, fraction):
    """The obstacle on the board under the point ``fraction`` of the way along the
    object's straight path (a shelf's long side across the move)."""
    S, G = np.asarray(task.start_pose), np.asarray(goal_pose)
    mid = S[:3, 3] + fraction * (G[:3, 3] - S[:3, 3])
    d = G[:3, 3] - S[:3, 3]
    yaw = np.arctan2(d[1], d[0]) + np.pi / 2   # the shelf's long side (x) across the move
    T = np.eye(4)
    T[:2, :2] = [[np.cos(yaw), -np.sin(yaw)], [np.sin(yaw), np.cos(yaw)]]
    T[:3, 3] = (mid[0], mid[1], 0.0)
    return {"urdf": kind, "pose": T.tolist()}


def screen(task, goal_pose, combos, args, log, limit=True):
    """The first combination the IK-switch planner connects: (combination, witness, tried)."""
    from ikswitch.planner import plan

    tried = 0
    for ci, qs in enumerate(combos[: args.combos] if limit else combos):
        try:
            q = task.replace(goal_pose=goal_pose, goal_q=[np.asarray(x) for x in qs], max_regrasps=0)
        except ValueError as e:
            log(f"      combination {ci}: not a valid goal ({e})")
            continue
        tried += 1
        for seed in range(args.seeds):
            r = plan(q, seed=seed, timeout=args.timeout, max_regrasps=0)
            if r.success:
                w = {"planner": "ikswitch", "seed": seed, "timeout": args.timeout, "max_regrasps": 0,
                     "total_time": round(float(r.stats["total_time"]), 4),
                     "global_time": round(float(r.stats["global_time"]), 4), "combination": ci}
                return qs, w, tried
    return None, None, tried


def record(name, cls, base, start, G, qs, witness, line, k, obstacles=None, free_line=None):
    from ikswitch.tasks.queries import rotation_angle

    dist = float(np.linalg.norm(G[:3, 3] - np.asarray(start.start_pose)[:3, 3]))
    rec = {"name": name, "class": cls, "base": base, "obstacles": obstacles,
           "start_q": [np.asarray(q).tolist() for q in start.start_q],
           "start_pose": np.asarray(start.start_pose).tolist(), "goal_pose": np.asarray(G).tolist(),
           "goal_q": [np.asarray(q).tolist() for q in qs],
           "move": {"distance_m": round(dist, 4),
                    "rotation_deg": round(float(np.degrees(rotation_angle(start.start_pose, G))), 2)},
           "joint_margin_rad": {"start": round(joint_margin(start, start.start_q), 4),
                                "goal": round(joint_margin(start, qs), 4)},
           "straight_line": line, "witness": witness, "candidate": k}
    if free_line is not None:
        rec["straight_line_without_obstacle"] = free_line
    return rec


def main(argv=None) -> int:
    from ikswitch.planner import system_of
    from ikswitch.tasks.queries import HARDER_QUERIES_FILE, with_obstacles

    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("--per-class", type=int, default=3)
    ap.add_argument("--candidates", type=int, default=40, help="goal poses per class at most")
    ap.add_argument("--combos", type=int, default=6, help="IK combinations tried per goal pose")
    ap.add_argument("--timeout", type=float, default=2.0, help="s per screening run")
    ap.add_argument("--seeds", type=int, default=2, help="screening seeds per combination")
    ap.add_argument("--seed", type=int, default=0, help="seed of the goal-pose generator")
    ap.add_argument("--classes", nargs="*", default=["long", "obstacle", "near-limits", "three-arm"])
    ap.add_argument("--out", default=str(HARDER_QUERIES_FILE))
    args = ap.parse_args(argv)
    log = lambda m: print(m, file=sys.stderr, flush=True)  # noqa: E731

    two_arm, three_arm = starts()
    # (distance range m, rotation range rad, axis tilt) of the goal poses per class.
    specs = {"long": ((LONG_DISTANCE, 0.7), (LONG_ROTATION, np.radians(160)), 0.3),
             "obstacle": ((0.3, 0.6), (0.0, np.radians(120)), 0.3),
             "near-limits": ((0.15, 0.5), (0.0, np.radians(120)), np.inf),
             "three-arm": ((0.05, 0.3), (0.0, np.radians(60)), np.inf)}
    records, screening = [], {}
    t0 = time.perf_counter()
    for cls in args.classes:
        rng = np.random.default_rng([args.seed, args.classes.index(cls)])
        # Obstacles go into the L-shape's cell: the chair (0.9 m tall) collides with a post
        # under its path already at the start.
        pool = three_arm if cls == "three-arm" else [p for p in two_arm if cls != "obstacle" or p[0] == "lshape"]
        admitted, poses, combos_tried, draws = [], 0, 0, 0
        t_cls = time.perf_counter()
        # The first long candidate is the chair's reference goal pose (a 178 deg flip,
        # 0.91 m; every combination tried), the first three-arm one a 5 mm lift.
        fixed = []
        if cls == "long":
            chair = next(t for b, t in pool if b == "chair")
            fixed = [("chair", chair, np.asarray(chair.goal_pose))]
        elif cls == "three-arm":
            lift = np.array(pool[0][1].start_pose)
            lift[2, 3] += 0.005
            fixed = [("lshape3", pool[0][1], lift)]
        for k in range(args.candidates):
            if len(admitted) >= args.per_class:
                break
            if k < len(fixed):
                base, start, G = fixed[k]
                combos = system_of(start).ik_combinations(G, [np.asarray(q) for q in start.start_q])
            else:
                base, start = pool[rng.integers(len(pool))]
                near = cls == "near-limits" and joint_margin(start, start.start_q) >= NEAR_LIMIT
                accept = (lambda cs: [c for c in cs if joint_margin(start, c) < NEAR_LIMIT]) if near else list
                drawn = random_goal(rng, start, start.start_pose, *specs[cls], accept)
                if drawn is None:
                    continue
                G, combos, n = drawn
                draws += n
            poses += 1
            line = straight_line(start, G)
            log(f"  {cls} candidate {k} ({base}): {np.linalg.norm(G[:3, 3] - start.start_pose[:3, 3]):.2f} m, "
                f"{len(combos)} combinations; straight line: {line}")
            qs, witness, tried = screen(start, G, combos, args, log, limit=k >= len(fixed))
            combos_tried += tried
            if qs is None:
                continue
            if cls != "obstacle":
                rec = record(f"{cls}-{len(admitted) + 1}", cls, base, start, G, qs, witness, line, k)
                admitted.append(rec)
                log(f"    admitted as {rec['name']}: {witness}")
                continue
            # A connected move: an obstacle on its straight path, then screened again.
            kinds = ("post", "shelf") if len(admitted) % 2 == 0 else ("shelf", "post")
            for kind, fraction in [(kd, f) for kd in kinds for f in FRACTIONS]:
                obstacles = [obstacle_at(start, G, kind, fraction)]
                try:
                    blocked = with_obstacles(start.replace(goal_pose=G, goal_q=[np.asarray(q) for q in qs]),
                                             obstacles)
                except ValueError as e:   # start or goal collides with it
                    log(f"    the {kind} at {fraction:g} of the way collides with start or goal ({str(e)[:70]})")
                    continue
                oline = straight_line(blocked, G)
                if oline != "trapped: collision" or line == "trapped: collision":
                    log(f"    the {kind} at {fraction:g}: the straight line does not run into it ({oline})")
                    continue
                bqs, bwitness, btried = screen(blocked, G, [qs], args, log)
                combos_tried += btried
                if bqs is None:
                    log(f"    the {kind} at {fraction:g}: not connected around it in the screening")
                    continue
                rec = record(f"{cls}-{len(admitted) + 1}", cls, base, blocked, G, bqs, bwitness, oline, k,
                             obstacles=obstacles, free_line=line)
                admitted.append(rec)
                log(f"    admitted as {rec['name']} ({kind} at {fraction:g}): {bwitness}")
                break
        screening[cls] = {"goal_poses_drawn": draws, "goal_poses_screened": poses, "combinations_tried": combos_tried,
                          "admitted": len(admitted), "wall_time_s": round(time.perf_counter() - t_cls, 1)}
        records += admitted
    try:
        commit = subprocess.run(["git", "-C", str(ROOT), "rev-parse", "--short=12", "HEAD"], capture_output=True,
                                text=True).stdout.strip() or None
    except OSError:
        commit = None
    out = {"command": "python benchmarks/screen_queries.py " + shlex.join(argv if argv is not None else sys.argv[1:]),
           "date": datetime.date.today().isoformat(), "source_commit": commit,
           "criteria": {"long": f">= {LONG_DISTANCE} m and >= 90 deg",
                        "near-limits": f"a joint within {NEAR_LIMIT} rad of a limit at the start or the goal",
                        "obstacle": "a post or a shelf on the straight path, which the straight line runs into "
                                    "(it does not without the obstacle)"},
           "screening": screening, "wall_time_s": round(time.perf_counter() - t0, 1), "queries": records}
    Path(args.out).write_text(json.dumps(out, indent=1) + "\n")
    log(f"wrote {len(records)} queries to {args.out}: " + ", ".join(f"{c} {s['admitted']}" for c, s in screening.items()))
    return 0


if __name__ == "__main__":
    sys.exit(main())
