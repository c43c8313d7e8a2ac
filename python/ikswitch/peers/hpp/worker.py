"""The HPP worker: one planning run in a process of its own.

Run as a script (``python .../peers/hpp/worker.py``, never ``-m``: it must not
import the ``ikswitch`` package, whose C++ module links other versions of FCL
and Boost than HPP's wheels), with ``LD_LIBRARY_PATH`` holding the wheels'
``cmeel.prefix/lib`` (:func:`ikswitch.peers.hpp.worker_environment` sets it).
Reads one JSON request from the file named by its first argument::

    {"spec": {...problem spec...}, "seed": 3, "timeout": 60.0, "workdir": "...",
     "max_joint_step": 0.01, "max_translation_step": 0.005, "max_rotation_step": 0.01}

and writes one JSON answer into the file named by its second argument (not
stdout: HPP's libraries may print there)::

    {"success": true, "status": "solved", "stats": {...},
     "pieces": [{"state": "<HPP state containing the piece>", "configs": [[...], ...]}, ...]}

``pieces`` is HPP's solution path cut at its edges (a piece per top-level
sub-path, labelled with the state that contains its edge), each sampled
densely in configuration space: consecutive samples differ by at most
``max_joint_step`` rad in any joint and ``max_translation_step`` m /
``max_rotation_step`` rad in the object pose (bisection), both ends included.
"""

from __future__ import annotations

import collections
import json
import math
import sys
import time
import traceback

import numpy as np

import hpp_model as hmod  # noqa: E402  (the script's own folder is on sys.path)


def _rotation_angle(qa, qb) -> float:
    d = abs(float(np.dot(qa, qb)))
    return 2.0 * math.acos(min(1.0, d))


def _too_far(model, qa, qb, limits) -> bool:
    jmax, tmax, rmax = limits
    os_ = model.object_slice
    joints = np.concatenate([np.abs(qa[s] - qb[s]) for s in model.arm_slices])
    if joints.size and joints.max() > jmax:
        return True
    pa, pb = qa[os_][:3], qb[os_][:3]
    if np.linalg.norm(pa - pb) > tmax:
        return True
    return _rotation_angle(qa[os_][3:], qb[os_][3:]) > rmax


def sample_path(model, sub, limits, max_depth: int = 30):
    """Samples one sub-path densely: a list of configurations and the number of
    parameters at which HPP could not evaluate it (its projection failed)."""
    tr = sub.timeRange()
    t0, t1 = float(tr.first), float(tr.second)
    failures = 0

    def ev(t):
        nonlocal failures
        q, ok = sub(t)
        if not ok:
            failures += 1
        return np.array(q, dtype=float)

    n = max(2, int(math.ceil((t1 - t0) / 0.01)) + 1)
    ts = list(np.linspace(t0, t1, n))
    qs = [ev(t) for t in ts]
    out_t, out_q = [ts[0]], [qs[0]]
    stack = []
    for k in range(1, len(ts)):
        stack.append((ts[k - 1], qs[k - 1], ts[k], qs[k], 0))
        while stack:
            ta, qa, tb, qb, depth = stack.pop()
            if depth < max_depth and _too_far(model, qa, qb, limits):
                tm = 0.5 * (ta + tb)
                qm = ev(tm)
                stack.append((tm, qm, tb, qb, depth + 1))
                stack.append((ta, qa, tm, qm, depth + 1))
            else:
                out_t.append(tb)
                out_q.append(qb)
    return out_q, failures


def roadmap_summary(model) -> dict:
    """Nodes and connected components of the roadmap, and the nodes per state."""
    rm = model.planner.roadmap()
    nodes = rm.nodes()
    per_state = collections.Counter()
    for q in nodes:
        try:
            per_state[model.graph.getStateFromConfiguration(np.asarray(q))] += 1
        except Exception:  # a node HPP cannot place in a state
            per_state["(no state)"] += 1
    return {"nodes": len(nodes), "connected_components": int(rm.numberConnectedComponents()),
            "nodes_per_state": dict(per_state)}


def run(request: dict) -> dict:
    t_setup = time.perf_counter()
    model = hmod.build(request["spec"], request["workdir"])
    setup_time = time.perf_counter() - t_setup
    hmod.srand(int(request["seed"]))
    planner = model.planner
    planner.timeOut(float(request["timeout"]))
    stats = {"setup_time": setup_time, "hpp_params": model.params, "goal_configs": len(model.goals),
             "state_names": model.state_names}
    t0, c0 = time.perf_counter(), time.process_time()
    try:
        path = planner.solve()
        status, success = "solved", True
    except Exception as e:  # HPP ends a failed search with an exception (time out, max iterations)
        path, success = None, False
        msg = " ".join(str(e).split())
        status = ("timeout: " if "time out" in msg.lower() else "failure: ") + msg
    stats["planning_time"] = time.perf_counter() - t0
    stats["planning_cpu_time"] = time.process_time() - c0   # CPU time: less sensitive to a loaded machine
    stats.update(roadmap_summary(model))
    out = {"success": success, "status": status, "stats": stats, "pieces": []}
    if not success:
        return out
    stats["hpp_path_length_planned"] = float(path.length())
    stats["optimization_time"] = 0.0
    if model.params["optimizer"] == "random_shortcut":
        from pyhpp.manipulation import RandomShortcut

        t_opt = time.perf_counter()
        opt = RandomShortcut(model.problem)
        opt.maxIterations(int(model.params["optimizer_iterations"]))
        path = opt.optimize(path)
        stats["optimization_time"] = time.perf_counter() - t_opt
    limits = (float(request.get("max_joint_step", 0.01)), float(request.get("max_translation_step", 0.005)),
              float(request.get("max_rotation_step", 0.01)))
    t1 = time.perf_counter()
    failures = 0
    from pyhpp.core.path import Vector
    from pyhpp.manipulation import Graph

    # HPP's solution nests path vectors; flattened, each elementary path lies on one edge.
    flat = Vector(path.outputSize(), path.outputDerivativeSize())
    path.flatten(flat)
    t_acc = float(flat.timeRange().first)
    for i in range(flat.numberPaths()):
        sub = flat.pathAtRank(i)
        tr = sub.timeRange()
        duration = float(tr.second - tr.first)
        edge = Graph.transitionAtParam(flat, t_acc + 0.5 * duration)
        t_acc += duration
        state = model.graph.getContainingNode(edge)
        qs, f = sample_path(model, sub, limits)
        failures += f
        out["pieces"].append({"state": state, "edge": edge.name(), "length": duration,
                              "configs": [q.tolist() for q in qs]})
    stats["sampling_time"] = time.perf_counter() - t1
    stats["hpp_path_length"] = float(path.length())
    stats["hpp_eval_failures"] = failures
    stats["arm_slices"] = [[s.start, s.stop] for s in model.arm_slices]
    stats["object_slice"] = [model.object_slice.start, model.object_slice.stop]
    return out


def main() -> int:
    if len(sys.argv) != 3:
        print("usage: worker.py REQUEST.json ANSWER.json", file=sys.stderr)
        return 2
    with open(sys.argv[1]) as f:
        request = json.load(f)
    try:
        answer = run(request)
    except Exception as e:  # a model HPP cannot build: reported, not a crash
        answer = {"success": False, "status": f"error: {type(e).__name__}: {' '.join(str(e).split())}",
                  "stats": {}, "pieces": [], "traceback": traceback.format_exc()}
    with open(sys.argv[2], "w") as f:
        json.dump(answer, f)
    return 0


if __name__ == "__main__":
    sys.exit(main())
