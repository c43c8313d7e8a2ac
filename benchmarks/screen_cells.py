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
(the candidates for ``goal_q``), best score first. This is how the cells' goal_q were first chosen
(a weak test: the IK-switch planner and the OMPL baseline only).

    python benchmarks/screen_cells.py chair --peers [--vary goal|start] [--short 10] [--confirm 60]
        [--confirm-seeds 2] [--runs 4] [--passes 1] [--peer NAME ...] [--out FILE]

screens candidate start / goal configurations against the strongest peers: the task as it is
first, then (``--vary goal``, the default) every collision-free IK combination at the goal pose
as its designated ``goal_q``, best score first (``--vary start``: every one at the start pose as
its ``start_q``); the poses stay. For each candidate, cheapest first: the IK-switch planner at the
task's regrasp limit must solve it (seed 0, ``--timeout`` s, the plan validated); then at regrasp
limit 0 each peer (``--peer``, default all of :data:`PEERS`: the tuned OMPL peer with the sweep's
best two-arm and three-arm configurations, HPP with its default algorithm and with M-RRT where it
is installed) gets seed 0 for ``--short`` s; a candidate that any peer connects is discarded (a
connection counts whether or not its path passes validation: it shows the two in one component;
HPP's search runs alone, its path neither converted nor validated, see :func:`_run_hpp`).
One that none connects gets each ``--confirm-peer`` (default: both OMPL configurations and HPP's
default) for ``--confirm`` s with ``--confirm-seeds`` seeds (100, 101, ...), and then the
IK-switch planner at the task's limit ``--runs`` more seeds (1, 2, ...), every plan validated. A
candidate passes when no peer connected it and every IK-switch run is valid; the screening stops
after ``--passes`` of them, and the task as it is, else the best-scoring candidate that passed, is
the choice. Every run (stage,
candidate, planner and configuration, seed, timeout, result, wall and CPU time, the 1-minute load
average) is written to ``--out`` (default ``python/ikswitch/tasks/screening/TASK.json``) as it
ends, so an interrupted screening keeps what it ran; ``--append --only K`` adds runs for candidate K (a peer more) to a record. The timeouts are wall clock: on a loaded
machine a planner gets less CPU than its budget, which is why the records hold both.
"""

from __future__ import annotations

import argparse
import datetime
import json
import os
import platform
import shlex
import sys
import time
from pathlib import Path

import numpy as np

ROOT = Path(__file__).resolve().parents[1]
SCREENING_DIR = ROOT / "python" / "ikswitch" / "tasks" / "screening"

#: The peers at regrasp limit 0: name -> (planner, parameters). ``ompl-tuned`` runs the sweep's best
#: configuration of a query class (python/ikswitch/peers/ompl_tuned.json): ``two-arm`` (projected
#: KPIECE1, range 0.3) and ``three-arm`` (tangent-bundle RRTConnect, range 0.3, partial extension);
#: HPP with its defaults (``auto``: the StatesPathFinder for one goal configuration, else M-RRT)
#: and with M-RRT (``manipulation``).
PEERS = {
    "ompl-tuned/two-arm": ("ompl-tuned", {"query_class": "two-arm"}),
    "ompl-tuned/three-arm": ("ompl-tuned", {"query_class": "three-arm"}),
    "hpp": ("hpp", {}),
    "hpp/m-rrt": ("hpp", {"algorithm": "manipulation"}),
}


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


def _rounded(qs):
    return [np.round(np.asarray(q, dtype=float), 12).tolist() for q in qs]


class Record:
    """The screening's JSON record, rewritten after every run."""

    def __init__(self, path: Path, task, argv, settings: dict):
        self.path = path
        self.data = {
            "task": task.name, "max_regrasps": task.max_regrasps,
            "command": shlex.join(["python", "benchmarks/screen_cells.py", *argv]),
            "started": datetime.datetime.now().isoformat(timespec="seconds"),
            "machine": {"cpus": os.cpu_count(), "python": platform.python_version()},
            "settings": settings,
            "note": "timeout, wall_time and planner_time are wall-clock seconds (the planners' timeouts are wall "
                    "clock); cpu_time is the planner's CPU time (this process's for ikswitch and OMPL, HPP's solve "
                    "in its worker); load_1min is the 1-minute load average when the run ended. A peer's run that "
                    "finds a path counts as a connection whether or not the path is valid; HPP's paths are not "
                    "converted or validated (valid null): its search alone runs",
            "candidates": [], "runs": [], "chosen": None}

    def add(self, kind: str, item: dict) -> None:
        self.data[kind].append(item)
        self.save()

    def save(self) -> None:
        self.path.parent.mkdir(parents=True, exist_ok=True)
        tmp = self.path.with_suffix(".tmp")
        tmp.write_text(json.dumps(self.data, indent=1) + "\n")
        tmp.replace(self.path)


def _run(record, stage, cand, peer, planner, params, task, seed, timeout, max_regrasps) -> dict:
    """One planner run, its plan validated; recorded and returned."""
    from ikswitch import validate
    from ikswitch.planner import plan

    run = {"stage": stage, "candidate": cand["id"], "peer": peer, "planner": planner, "params": dict(params),
           "seed": seed, "timeout": timeout, "max_regrasps": max_regrasps}
    c0, w0 = time.process_time(), time.perf_counter()
    if planner == "hpp":
        return _run_hpp(record, run, task, seed, timeout, max_regrasps, params, w0)
    try:
        r = plan(task, seed=seed, timeout=timeout, max_regrasps=max_regrasps, planner=planner, **params)
    except Exception as e:   # a peer that cannot model the task: recorded (not a connection)
        run.update(success=False, valid=None, status=f"error: {type(e).__name__}: {e}"[:300],
                   wall_time=time.perf_counter() - w0, cpu_time=time.process_time() - c0,
                   load_1min=os.getloadavg()[0])
        record.add("runs", run)
        print(f"    {stage:7s} {peer:20s} seed {seed:3d} ({timeout:g} s): ERROR {e}", flush=True)
        return run
    cpu, wall = time.process_time() - c0, time.perf_counter() - w0
    valid = None
    if r.success:
        rep = validate(task, r)
        valid = bool(rep.ok)
        if not valid:
            run["invalid"] = (rep.failures[0] if rep.failures else str(rep))[:300]
    run.update(configuration=r.stats.get("configuration") or r.stats.get("hpp_algorithm"), success=bool(r.success),
               valid=valid, status=r.status[:300], planner_time=r.stats.get("total_time"), wall_time=wall,
               cpu_time=cpu, regrasps=r.stats.get("regrasps") if r.success else None, load_1min=os.getloadavg()[0])
    record.add("runs", run)
    res = ("solved" + ("" if valid else " (INVALID plan)")) if r.success else r.status.split(";")[0][:70]
    cpu_text = "-" if cpu is None else f"{cpu:.2f}"
    print(f"    {stage:7s} {peer:20s} seed {seed:3d} ({timeout:g} s): {res}, {wall:.2f} s wall, {cpu_text} s CPU"
          + (f", {r.stats.get('regrasps')} regrasp(s)" if r.success else "") + f", load {run['load_1min']:.1f}",
          flush=True)
    return run


def _run_hpp(record, run, task, seed, timeout, max_regrasps, params, w0) -> dict:
    """HPP's search alone, in its worker, as ``plan(task, planner="hpp")`` runs it (the same
    problem, seed and timeout; a path found past the timeout is a timeout there too), without
    converting and timing its path: plan_hpp times HPP's path with the timing stage, which on
    the chair's limit-0 paths took over 25 s and 11 GB, while the screening needs only whether
    HPP connects start and goal. So its path is not validated (``valid`` None): a connection
    counts whether or not its path is valid anyway."""
    from ikswitch.peers import hpp

    spec = hpp.problem_spec(task, params)
    spec.update(max_regrasps=int(max_regrasps), clearance=hpp.clearance_of(task))
    answer = hpp.run_worker({"spec": spec, "seed": int(seed), "timeout": float(timeout)},
                            timeout=2.0 * float(timeout) + 120.0)
    st = answer.get("stats") or {}
    planning = st.get("planning_time")
    success = bool(answer.get("success")) and planning is not None and planning <= float(timeout)
    status = answer.get("status", "error: no answer")
    if answer.get("success") and not success:
        status = f"timeout: HPP's search ended {planning:.1f} s after its start, past the {timeout:g} s timeout"
    run.update(configuration=hpp.resolve_algorithm(hpp.check_params(params)["algorithm"], len(spec["goals"])),
               success=success, valid=None, status=str(status)[:300], planner_time=planning,
               wall_time=time.perf_counter() - w0, cpu_time=st.get("planning_cpu_time"),
               regrasps=None, nodes=st.get("nodes"), load_1min=os.getloadavg()[0])
    record.add("runs", run)
    cpu = run["cpu_time"]
    print(f"    {run['stage']:7s} {run['peer']:20s} seed {seed:3d} ({timeout:g} s): "
          f"{'solved (HPP search)' if success else str(status).split(';')[0][:70]}, "
          f"{run['wall_time']:.2f} s wall, {'-' if cpu is None else f'{cpu:.2f}'} s CPU, "
          f"load {run['load_1min']:.1f}", flush=True)
    return run


def _candidates(task, vary: str):
    """``(kind, task, score)``: the task as it is, then each collision-free IK combination at the goal
    (``vary="goal"``, as ``goal_q``) or start (``"start"``, as ``start_q``) pose that differs from the
    task's own, best score first."""
    yield "as is", task, None
    field, pose = ("goal_q", task.goal_pose) if vary == "goal" else ("start_q", task.start_pose)
    own = getattr(task, field)
    for i, (qs, score) in enumerate(task.ik_combinations(pose)):
        if own is not None and all(np.allclose(a, b, atol=1e-9) for a, b in zip(qs, own)):
            continue
        yield f"{vary} combination {i}", task.replace(**{field: [q.tolist() for q in qs]}), float(score)


def _verdict(runs, cand, confirm_peers, args) -> str:
    """A candidate's verdict over all the runs recorded for it (``--append``)."""
    mine = [r for r in runs if r["candidate"] == cand["id"]]
    hit = next((r for r in mine if r["max_regrasps"] == 0 and r["success"]), None)
    if hit is not None:
        return f"connected at regrasp limit 0 by {hit['peer']} in the {hit['timeout']:g} s runs"
    limit = [r for r in mine if r["planner"] == "ikswitch" and r["max_regrasps"] > 0]
    n_valid = sum(bool(r["valid"]) for r in limit)
    if n_valid < len(limit):
        return f"the IK-switch planner solved {n_valid}/{len(limit)} seeds at the task's limit"
    for peer in confirm_peers:
        n = len({r["seed"] for r in mine if r["peer"] == peer and r["timeout"] >= args.confirm})
        if n < args.confirm_seeds:
            return f"not screened to the end: {peer} ran {n} seed(s) of {args.confirm:g} s"
    if len(limit) < args.runs + 1:
        return f"not screened to the end: the IK-switch planner ran {len(limit)} seed(s) at the task's limit"
    return (f"PASSES: no peer connected it at regrasp limit 0; the IK-switch planner solved it within the limit "
            f"in {n_valid}/{n_valid} runs, every plan valid")


def _screen_candidate(record, cand, t, peers, confirm_peers, args) -> str:
    """Screens one candidate, cheapest runs first; returns its verdict."""
    if not _run(record, "limit", cand, "ikswitch", "ikswitch", {}, t, 0, args.timeout, t.max_regrasps)["valid"]:
        return "the IK-switch planner did not solve it at the task's limit (seed 0)"
    for peer in peers:
        planner, params = PEERS[peer]
        if _run(record, "short", cand, peer, planner, params, t, 0, args.short, 0)["success"]:
            return f"connected at regrasp limit 0 by {peer} in the {args.short:g} s screening"
    for peer in confirm_peers:
        planner, params = PEERS[peer]
        for s in range(args.confirm_seeds):
            if _run(record, "confirm", cand, peer, planner, params, t, 100 + s, args.confirm, 0)["success"]:
                return f"connected at regrasp limit 0 by {peer} in the {args.confirm:g} s runs"
    runs = [_run(record, "limit", cand, "ikswitch", "ikswitch", {}, t, s, args.timeout, t.max_regrasps)
            for s in range(1, args.runs + 1)]
    n_valid = 1 + sum(bool(r["valid"]) for r in runs)
    if n_valid < args.runs + 1:
        return f"the IK-switch planner solved {n_valid}/{args.runs + 1} seeds at the task's limit"
    return (f"PASSES: no peer connected it at regrasp limit 0; the IK-switch planner solved it within the limit "
            f"in {n_valid}/{n_valid} runs, every plan valid")


def screen_peers(name, args, argv) -> bool:
    """The ``--peers`` screening of one task (see the module's docstring); True when a candidate passes."""
    from ikswitch import tasks
    from ikswitch.peers import hpp as hpp_peer

    task = tasks.load(name)
    peers = list(args.peer or PEERS)
    confirm_peers = list(args.confirm_peer or [p for p in ("ompl-tuned/two-arm", "ompl-tuned/three-arm", "hpp")])
    if not hpp_peer.available():
        print("HPP is not installed (pip install '.[peers]'): screening against the OMPL peer only", flush=True)
        peers = [p for p in peers if PEERS[p][0] != "hpp"]
        confirm_peers = [p for p in confirm_peers if PEERS[p][0] != "hpp"]
    out = Path(args.out) if args.out else SCREENING_DIR / f"{task.name}.json"
    settings = {"vary": args.vary, "short": args.short, "confirm": args.confirm, "confirm_seeds": args.confirm_seeds,
                "runs": args.runs, "timeout": args.timeout, "passes": args.passes,
                "max_candidates": args.max_candidates, "short_peers": {p: PEERS[p] for p in peers},
                "confirm_peers": {p: PEERS[p] for p in confirm_peers}}
    record = Record(out, task, argv, settings)
    if args.append and out.exists():   # more runs for the same candidates: the earlier ones are kept
        old = json.loads(out.read_text())
        record.data["runs"] = old["runs"]
        record.data["earlier"] = old.get("earlier", []) + [{k: old[k] for k in ("command", "started", "settings")}]
        record.data["candidates"] = old["candidates"]
        # the peers confirmed: the earlier ones and these (the verdicts ask for all of them)
        record.data["settings"]["confirm_peers"] = {**old["settings"]["confirm_peers"], **settings["confirm_peers"]}
    print(f"{task.name}: screening {args.vary} configurations; short {args.short:g} s ({', '.join(peers)}), "
          f"confirm {args.confirm:g} s x {args.confirm_seeds} seeds ({', '.join(confirm_peers)}); record: {out}",
          flush=True)
    t0 = time.perf_counter()
    passed = []
    for k, (kind, t, score) in enumerate(_candidates(task, args.vary)):
        if k >= args.max_candidates or len(passed) >= args.passes:
            break
        if args.only is not None and k not in args.only:
            continue
        goal = "the goal pose (any collision-free IK combination)" if t.goal_q is None else "its goal_q"
        cand = {"id": k, "kind": kind, "score": score, "start_q": _rounded(t.start_q),
                "goal_q": None if t.goal_q is None else _rounded(t.goal_q), "goal": goal}
        record.data["candidates"] = [c for c in record.data["candidates"] if c["id"] != k]
        record.add("candidates", cand)
        print(f"  candidate {k} ({kind}" + (f", score {score:.2f}" if score is not None else "") + f"; {goal})",
              flush=True)
        cand["verdict"] = _screen_candidate(record, cand, t, peers, confirm_peers, args)
        record.save()
        if cand["verdict"].startswith("PASSES"):
            passed.append(cand)
    if args.append:   # the verdicts over every run recorded for each candidate
        for cand in record.data["candidates"]:
            cand["verdict"] = _verdict(record.data["runs"], cand, list(record.data["settings"]["confirm_peers"]), args)
        passed = [c for c in record.data["candidates"] if c["verdict"].startswith("PASSES")]
    if passed:
        best = passed[0] if passed[0]["kind"] == "as is" else max(passed, key=lambda c: c["score"])
        record.data["chosen"] = {k: best[k] for k in ("id", "kind", "score", "start_q", "goal_q")}
    record.data["elapsed_s"] = round(time.perf_counter() - t0, 1)
    record.save()
    print(f"{task.name}: {len(passed)} candidate(s) pass"
          + (f"; chosen: candidate {record.data['chosen']['id']} ({record.data['chosen']['kind']})" if passed else "")
          + f" [{time.perf_counter() - t0:.0f} s]", flush=True)
    for cand in record.data["candidates"]:
        print(f"  candidate {cand['id']} ({cand['kind']}): {cand.get('verdict', 'not screened to the end')}")
    return bool(passed)


def main(argv=None) -> int:
    ap = argparse.ArgumentParser(description=__doc__.split("\n\n")[0])
    ap.add_argument("tasks", nargs="+")
    ap.add_argument("--limit0", type=float, default=20.0, help="seconds per limit-0 run (default 20)")
    ap.add_argument("--seeds", type=int, default=2, help="limit-0 seeds per planner (default 2)")
    ap.add_argument("--runs", type=int, default=5, help="runs at the task's limit (default 5; --peers: more seeds)")
    ap.add_argument("--timeout", type=float, default=30.0, help="seconds per run at the limit (default 30)")
    ap.add_argument("--goal-combos", action="store_true", help="screen the goal pose's IK combinations as goal_q")
    ap.add_argument("--peers", action="store_true",
                    help="screen candidate configurations against the peers (OMPL tuned, HPP), recording every run")
    ap.add_argument("--vary", choices=("goal", "start"), default="goal", help="--peers: which configuration varies")
    ap.add_argument("--short", type=float, default=10.0, help="--peers: seconds per short run (default 10)")
    ap.add_argument("--confirm", type=float, default=60.0, help="--peers: seconds per confirming run (default 60)")
    ap.add_argument("--confirm-seeds", type=int, default=2, help="--peers: confirming seeds per peer (default 2)")
    ap.add_argument("--passes", type=int, default=1,
                    help="--peers: stop after this many candidates pass (default 1)")
    ap.add_argument("--max-candidates", type=int, default=1000, help="--peers: candidates screened at most")
    ap.add_argument("--peer", action="append", choices=sorted(PEERS), help="--peers: a short-run peer (repeatable)")
    ap.add_argument("--confirm-peer", action="append", choices=sorted(PEERS),
                    help="--peers: a confirming peer (repeatable)")
    ap.add_argument("--out", help="--peers: the JSON record (default python/ikswitch/tasks/screening/TASK.json)")
    ap.add_argument("--only", type=int, action="append", help="--peers: screen only this candidate (repeatable)")
    ap.add_argument("--append", action="store_true",
                    help="--peers: add the runs to the record's earlier ones (the verdicts then judge them all)")
    args = ap.parse_args(argv)
    if args.peers:
        if len(args.tasks) != 1 and args.out:
            raise SystemExit("--out takes one task")
        argv = sys.argv[1:] if argv is None else list(argv)
        return 0 if all([screen_peers(t, args, argv) for t in args.tasks]) else 1
    if args.goal_combos:
        for t in args.tasks:
            screen_goal_combinations(t, args.limit0, args.timeout)
        return 0
    results = [screen(t, args.limit0, args.seeds, args.runs, args.timeout) for t in args.tasks]
    return 0 if all(results) else 1


if __name__ == "__main__":
    raise SystemExit(main())
