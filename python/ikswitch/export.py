"""Export of a timed plan for a controller: ROS ``JointTrajectory`` layout and CSV.

:func:`to_joint_trajectory` gives, per arm, a dict in the layout of ROS
``trajectory_msgs/JointTrajectory`` (what ``ros2 topic pub`` and rosbag YAML
use)::

    {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
     "joint_names": ["joint1", ...],
     "points": [{"positions": [...], "velocities": [...], "accelerations": [...],
                 "effort": [], "time_from_start": {"sec": 1, "nanosec": 250000000}}, ...]}

The points are the plan's knots, all segments in one time line (a segment's
first knot, the previous one's last, is written once); a controller that gets
positions, velocities and accelerations interpolates quintics between them,
which is the plan's own trajectory (:meth:`ikswitch.Plan.sample`). The gripper
actions go beside them as events ({"arm", "action": "open" | "close", "force"
(N), "duration", "settle" (s), "time_from_start"}): the gripper starts to move
at ``time_from_start``, finishes ``duration`` s later, and the arms rest for
``settle`` s more (they are still all along).

:func:`write_ros` writes that dict as YAML (``.yaml``/``.yml``) or JSON,
:func:`write_csv` samples the trajectory at a chosen rate: one row per sample,
``time``, then per arm and joint the position, the velocity and the
acceleration, then per arm the gripper command (1 closed, 0 open, changing when
an action starts) and its force (N). :func:`read_ros` and :func:`read_csv` read
them back; ``ikswitch export PLAN --format ros|csv`` is the command line.
"""

from __future__ import annotations

import csv
import json
import math
import numbers
from pathlib import Path

import numpy as np

from . import _quintic

__all__ = ["FORMATS", "TrajectoryPlayer", "read_csv", "read_ros", "time_from_start", "to_joint_trajectory",
           "write_csv", "write_ros"]

FORMATS = ("ros", "csv")
EXPORT_FORMAT = "ikswitch-joint-trajectories"


def time_from_start(t: float) -> dict:
    """ROS duration {"sec", "nanosec"} of t seconds (nanoseconds rounded)."""
    ns = int(round(float(t) * 1e9))
    return {"sec": ns // 1_000_000_000, "nanosec": ns % 1_000_000_000}


def _seconds(d) -> float:
    return d["sec"] + d["nanosec"] * 1e-9


def _arm_knots(plan):
    """Per arm: times (M,), positions, velocities, accelerations (M, n) over the whole plan."""
    starts = plan.start_times()
    times = [np.array([0.0])]
    per_arm = [[[s.joints[i][:1], s.velocities[i][:1], s.accelerations[i][:1]] for i in range(plan.num_arms)]
               for s in plan.segments[:1]][0]
    for k, seg in enumerate(plan.segments):
        times.append(starts[k] + seg.times[1:])
        for i in range(plan.num_arms):
            per_arm[i][0] = np.vstack([per_arm[i][0], seg.joints[i][1:]])
            per_arm[i][1] = np.vstack([per_arm[i][1], seg.velocities[i][1:]])
            per_arm[i][2] = np.vstack([per_arm[i][2], seg.accelerations[i][1:]])
    return np.concatenate(times), per_arm


def to_joint_trajectory(plan) -> dict:
    """The plan's trajectories in ROS layout: ``{"format", "task", "duration",
    "arms": {name: JointTrajectory dict}, "gripper_events": [...]}`` (see the module
    docstring)."""
    t, per_arm = _arm_knots(plan)
    stamps = [time_from_start(x) for x in t]
    arms = {}
    for i, a in enumerate(plan.arms):
        Q, V, A = per_arm[i]
        points = [{"positions": Q[k].tolist(), "velocities": V[k].tolist(), "accelerations": A[k].tolist(),
                   "effort": [], "time_from_start": dict(stamps[k])} for k in range(len(t))]   # own dicts: no YAML aliases
        arms[a["name"]] = {"header": {"stamp": {"sec": 0, "nanosec": 0}, "frame_id": ""},
                           "joint_names": list(a["joint_names"]), "points": points}
    events = [{"arm": e["arm_name"], "action": e["action"], "force": e["force"], "duration": e["duration"],
               "settle": e["settle"], "time_from_start": time_from_start(e["time"])} for e in plan.gripper_events()]
    return {"format": EXPORT_FORMAT, "task": plan.task, "duration": plan.duration, "arms": arms,
            "gripper_events": events}


def _yaml():
    import yaml

    return yaml, getattr(yaml, "CSafeDumper", yaml.SafeDumper), getattr(yaml, "CSafeLoader", yaml.SafeLoader)


def write_ros(plan, path) -> Path:
    """Write :func:`to_joint_trajectory` to ``path``: YAML for ``.yaml``/``.yml``, else JSON."""
    path = Path(path)
    d = to_joint_trajectory(plan)
    if path.suffix.lower() in (".yaml", ".yml"):
        yaml, dumper, _ = _yaml()
        path.write_text(yaml.dump(d, Dumper=dumper, sort_keys=False, default_flow_style=None, width=200))
    else:
        path.write_text(json.dumps(d))
    return path


def read_ros(path) -> dict:
    """Read a file written by :func:`write_ros` (YAML or JSON); ValueError if it is not one."""
    path = Path(path)
    text = path.read_text()
    try:
        if path.suffix.lower() in (".yaml", ".yml"):
            yaml, _, loader = _yaml()
            d = yaml.load(text, Loader=loader)
        else:
            d = json.loads(text)
    except Exception as e:
        raise ValueError(f"{path}: not a trajectory file ({e})") from None
    if not isinstance(d, dict) or d.get("format") != EXPORT_FORMAT:
        raise ValueError(f"{path}: not an ikswitch trajectory export (no \"format\": \"{EXPORT_FORMAT}\")")
    return d


class TrajectoryPlayer:
    """Plays an export (the dict of :func:`to_joint_trajectory` or :func:`read_ros`) the
    way a JointTrajectory controller does: quintics between the points.
    ``sample(t)`` gives per arm (positions, velocities, accelerations); ``holding(i, t)``
    whether arm i's gripper is closed (or closing) at t by the gripper events."""

    def __init__(self, export: dict):
        self.names = list(export["arms"])
        self._arms = []
        for name in self.names:
            pts = export["arms"][name]["points"]
            t = np.array([_seconds(p["time_from_start"]) for p in pts])
            Q = np.array([p["positions"] for p in pts], dtype=float)
            V = np.array([p["velocities"] for p in pts], dtype=float)
            A = np.array([p["accelerations"] for p in pts], dtype=float)
            self._arms.append((t, Q, V, A))
        self.duration = float(export["duration"])
        self.events = sorted(({**e, "time": _seconds(e["time_from_start"])} for e in export["gripper_events"]),
                             key=lambda e: e["time"])

    def sample(self, t) -> list:
        out = []
        for times, Q, V, A in self._arms:
            q, v, a, _ = _quintic.evaluate(times, Q, V, A, t)
            out.append((q, v, a))
        return out


def write_csv(plan, path, rate: float = 100.0) -> Path:
    """Sample the plan at ``rate`` Hz (and at its end) into a CSV file (see the module docstring)."""
    if isinstance(rate, bool) or not isinstance(rate, numbers.Real) or not math.isfinite(rate) or rate <= 0:
        raise ValueError(f"the CSV rate must be a positive number of samples per second, got {rate!r}")
    path = Path(path)
    t = plan.uniform_times(1.0 / float(rate))
    s = plan.sample(t)
    header = ["time"]
    cols = [t[:, None]]
    for i, a in enumerate(plan.arms):
        header += [f"{a['name']}/{j}/position" for j in a["joint_names"]]
        header += [f"{a['name']}/{j}/velocity" for j in a["joint_names"]]
        header += [f"{a['name']}/{j}/acceleration" for j in a["joint_names"]]
        cols += [s.joints[i], s.velocities[i], s.accelerations[i]]
    closed = np.ones((len(t), plan.num_arms))
    force = np.full((len(t), plan.num_arms), np.nan)
    for e in plan.gripper_events():
        after = t >= e["time"] - 1e-12
        closed[after, e["arm"]] = 1.0 if e["action"] == "close" else 0.0
        force[after, e["arm"]] = e["force"] if e["action"] == "close" else 0.0
    grip = plan.stats.get("timing", {}).get("grip_force", math.nan) if isinstance(plan.stats, dict) else math.nan
    force = np.where(np.isnan(force), grip, force)
    for i, a in enumerate(plan.arms):
        header += [f"{a['name']}/gripper", f"{a['name']}/grip_force"]
        cols += [closed[:, i:i + 1], force[:, i:i + 1]]
    data = np.hstack(cols)
    with open(path, "w", newline="") as f:
        w = csv.writer(f)
        w.writerow(header)
        for row in data:
            w.writerow([repr(float(x)) for x in row])
    return path


def read_csv(path) -> tuple:
    """(header list, data array) of a file written by :func:`write_csv`."""
    with open(path, newline="") as f:
        rows = list(csv.reader(f))
    if not rows or rows[0][:1] != ["time"]:
        raise ValueError(f"{path}: not an ikswitch trajectory CSV (first column 'time')")
    return rows[0], np.array([[float(x) for x in r] for r in rows[1:]])
