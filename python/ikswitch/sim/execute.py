"""Running a plan in PyBullet under leader-follower compliance, and its metrics.

:func:`execute` plays a :class:`~ikswitch.Plan` in a :class:`SimWorld` of its
task and returns an :class:`ExecutionResult`: time series (internal force and
torque between the arms, object and joint tracking errors, ...) and the
metrics of the run (peak and RMS internal force, largest object and joint
tracking error, dropped / slid, success).

What is executed
----------------
The exported trajectory, as it is: :meth:`ikswitch.Plan.to_joint_trajectory`
(each arm's points with positions, velocities and accelerations, as a ROS
``JointTrajectory``) played the way a joint-trajectory controller plays it,
quintics between the points (:class:`ikswitch.export.TrajectoryPlayer`), and
its gripper events. Every control period the servos get the reference at the
period's start (position, velocity, acceleration; they move on along it within
the period) and the state is compared with the plan at its end: the joint
tracking error (planned minus measured joints, every arm) and the object's
distance from its planned pose. There is no smoothing of the reference and no
correction of the follower's reference: the plan's knots are already on the
closed chain.

Timeline
--------
* **start**: the arms stand at the plan's start, the object in the leader's
  hand; the follower's hand closes on it over ``settle_time`` (its fingers
  centre the object at the grasp, so a model error shows up here first).
* then the plan's time line. While both arms hold the object the leader follows
  the plan under position control, the follower ``q_t + q_c`` (compliance, see
  :mod:`ikswitch.sim.compliance`) or just ``q_t`` (``compliance=False``).
* a gripper event ``open`` of arm a (a release): its grip force ramps down to 0
  over the event's duration, then the hand lets go, and the arms rest for its
  settle time; how far the object moves from the release until arm a's hand
  closes again is the run's ``max_release_motion_m``.
* a gripper event ``close`` of arm a (a grasp): the hand closes over the event's
  duration with the event's force (the approach ends at the planned grasp; a
  hand more than :data:`MISS_DISTANCE` off misses, and the run fails).

The grasps hold what the planner's grasp model holds (:mod:`ikswitch.sim.world`):
a plan whose statics are wrong, or a grip force too small for the object,
slips or drops it.

Any number of arms k >= 2: one leader (``ExecutionConfig.leader``) under
position control, the k - 1 others compliant followers, each with its own
controller. A follower complies whenever it and at least one other arm hold
the object (transfers, the closing of a grasp, and for k >= 3 the IK switches
of another arm, where the others hold the object on the support); holding it
alone (with k = 2, while the leader is away) it keeps its margin ``q_c``
fixed; while it is away its margin decays to zero over ``margin_decay_time``
s so that it approaches the plan's own grasp.

The ideal wrench of a follower (``f_i``) is its share of what the holding
hands together apply on the object (their sensors' sum), in the load
distribution of :func:`load_shares` (the grasp matrix's pseudo-inverse, moments
weighted by the finger pads' lever): when every follower achieves it, the
internal wrenches between the arms are zero, whatever part of the load the
support carries (a placement) or the motion needs (inertia). A fixed ideal (a
share of the object's weight) is wrong as soon as the object touches the
support: the followers then push against the leader's load and their margins
wind up. An equal share of the sum (the mean of the hands' wrenches about one
point, the two-arm ``f_e = (w_L - w_F) / 2``) is right for hands placed
symmetrically about the centre of mass, but with a hand at the centre of a bar
and another at its end (three arms, one away) it asks the end hand for a moment
its pinch grasp cannot hold, and the bar turns in it.

Internal wrench (from the sensors, each as the wrench its hand applies on the
object, world axes, moment about its TCP): per holding arm what it applies
beyond its share (:func:`internal_wrenches`); the run reports the largest
``|f_int|`` (N) and ``|tau_int|`` (N m) over the holding arms while at least
two hold the object, and each arm's own (``internal_force_per_arm``). The sum
of the holding wrenches is what holds the object up (its weight, plus the
support's reaction when it rests there). The servos' payload feed-forward is
each holding arm's share of the object's weight in the same distribution.
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..export import TrajectoryPlayer
from ..geometry import inverse, pose_residual, rot_y
from ..plan_format import Plan
from .compliance import ComplianceController, ComplianceGains
from .ft_sensor import FTSensor, shift_wrench
from .world import SimWorld

__all__ = ["DEFAULT_ERROR_DIRECTION", "ExecutionConfig", "ExecutionResult", "ModelError", "execute", "internal_wrenches",
           "load_plan", "load_shares"]

#: A hand that closes (a grasp segment) farther than this (m) from its planned grasp misses the object.
MISS_DISTANCE = 0.02
#: Direction of the base offset when only a magnitude is given: a mix of
#: all three axes, so that the error is not hidden by a symmetry of the task.
DEFAULT_ERROR_DIRECTION = (1.0, 1.0, 1.0)
_G = 9.81
#: m: the lever that weighs a hand's moments against its forces in the load sharing
#: (moments over this lever count as forces): a finger pad's half length, 1 cm
#: (chosen; the reference hands' pads, 8.7-10 mm).
_MOMENT_LEVER = 0.01


def _real(x, what, minimum=None, strict=False) -> float:
    if isinstance(x, bool) or not isinstance(x, numbers.Real) or not math.isfinite(float(x)):
        raise ValueError(f"{what} must be a finite number, got {x!r}")
    x = float(x)
    if minimum is not None and (x <= minimum if strict else x < minimum):
        raise ValueError(f"{what} must be {'>' if strict else '>='} {minimum:g}, got {x:g}")
    return x


@dataclass(frozen=True)
class ModelError:
    """How the simulated world differs from the planning model (one arm).

    ``base_offset``: (3,) m added to that arm's base position; ``grasp_rotation``:
    rad, the object sits in that arm's hand rotated by this much about the
    gripper's closing axis (TCP y; the axis a parallel gripper holds least
    firmly), at every grasp. ``arm``: the arm's index; None means the
    follower.
    """

    base_offset: tuple = (0.0, 0.0, 0.0)
    grasp_rotation: float = 0.0
    arm: int | None = None

    def __post_init__(self):
        try:
            v = np.array(self.base_offset, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"ModelError.base_offset must be 3 numbers (m), got {self.base_offset!r}") from None
        if v.shape != (3,) or not np.all(np.isfinite(v)):
            raise ValueError(f"ModelError.base_offset must be 3 finite numbers (m), got {self.base_offset!r}")
        object.__setattr__(self, "base_offset", tuple(float(x) for x in v))
        object.__setattr__(self, "grasp_rotation", _real(self.grasp_rotation, "ModelError.grasp_rotation (rad)"))
        if self.arm is not None and (isinstance(self.arm, bool) or not isinstance(self.arm, numbers.Integral)
                                     or self.arm < 0):
            raise ValueError(f"ModelError.arm must be an arm index (>= 0) or None (the follower), got {self.arm!r}")

    @classmethod
    def from_magnitudes(cls, base_error_mm: float = 0.0, grasp_error_deg: float = 0.0,
                        direction=DEFAULT_ERROR_DIRECTION, arm: int | None = None) -> "ModelError":
        """From the command line's magnitudes: ``base_error_mm`` (mm, >= 0) along
        ``direction`` (normalised), ``grasp_error_deg`` (degrees, >= 0)."""
        mm = _real(base_error_mm, "the base error (mm)", 0.0)
        deg = _real(grasp_error_deg, "the grasp error (degrees)", 0.0)
        try:
            d = np.array(direction, dtype=float)
        except (TypeError, ValueError):
            raise ValueError(f"the base error direction must be 3 numbers, got {direction!r}") from None
        if d.shape != (3,) or not np.all(np.isfinite(d)) or np.linalg.norm(d) < 1e-9:
            raise ValueError(f"the base error direction must be 3 finite numbers, not all zero, got {direction!r}")
        return cls(tuple(d / np.linalg.norm(d) * mm / 1000.0), math.radians(deg), arm)

    @property
    def base_error_mm(self) -> float:
        return float(np.linalg.norm(self.base_offset) * 1000.0)

    @property
    def grasp_error_deg(self) -> float:
        return math.degrees(self.grasp_rotation)

    def to_dict(self) -> dict:
        return {"base_offset_m": list(self.base_offset), "base_error_mm": self.base_error_mm,
                "grasp_error_deg": self.grasp_error_deg, "arm": self.arm}


@dataclass(frozen=True)
class ExecutionConfig:
    """Settings of :func:`execute` (times in s, distances in m)."""

    compliance: bool = True
    leader: int = 0                 # arm index; every other arm is a compliant follower
    gains: ComplianceGains = field(default_factory=ComplianceGains)
    settle_time: float = 0.5        # the follower's hand closes at the start
    sensor_warmup: float = 0.1      # no compliance before the sensor filters have settled
    margin_decay_time: float = 0.3  # the released follower's compliance margin returns to 0
    final_time: float = 0.3         # still at the goal before the final check
    goal_position_tolerance: float = 0.01     # m, success: object at the planned goal
    goal_rotation_tolerance: float = 0.05     # rad
    slide_tolerance: float = 0.005            # m: released object's motion, slip in a hand
    drop_distance: float = 0.05               # m off the plan: dropped (the run stops)

    def __post_init__(self):
        if not 0 <= self.sensor_warmup < self.settle_time:
            raise ValueError(f"ExecutionConfig.sensor_warmup must be >= 0 and below settle_time, "
                             f"got {self.sensor_warmup!r}")
        for name in ("settle_time", "margin_decay_time", "final_time", "goal_position_tolerance",
                     "goal_rotation_tolerance", "slide_tolerance", "drop_distance"):
            _real(getattr(self, name), f"ExecutionConfig.{name}", 0.0, strict=name != "final_time")
        if isinstance(self.leader, bool) or not isinstance(self.leader, numbers.Integral) or self.leader < 0:
            raise ValueError(f"ExecutionConfig.leader must be an arm index, got {self.leader!r}")
        if not isinstance(self.gains, ComplianceGains):
            raise ValueError("ExecutionConfig.gains must be a ComplianceGains")


@dataclass
class ExecutionResult:
    """What :func:`execute` returns: ``metrics`` (a flat dict, see
    :meth:`metrics_dict`) and the time series, one entry per control cycle:
    ``times`` (s of simulation), ``plan_times`` (s of the plan),
    ``segments`` (segment index, -1 for the start), ``closed`` (at least two
    arms hold), ``holding`` (n, arms: which arms hold), ``internal_force`` (N)
    and ``internal_torque`` (N m; the largest over the holding arms, NaN when not
    closed), ``object_error`` (m) and ``object_rotation_error`` (rad) against
    the plan, ``joint_error`` (n, arms): per arm the largest |planned -
    measured| joint (rad), ``wrenches`` (n, arms, 6) the hands apply on the
    object (world, moments about its COM), ``support_force`` (N, normal force of
    the environment on the object), ``object_poses`` (n, 4, 4) the object's
    simulated pose (its URDF frame, world), ``joint_positions`` (per arm an (n,
    dof) array: its measured joints), ``tcp_positions`` (n, arms, 3: world).
    ``arm_names`` and ``leader`` name the arms
    (every arm but the leader is a compliant follower)."""

    task: str
    compliance: bool
    model_error: ModelError
    success: bool
    reason: str
    times: np.ndarray
    plan_times: np.ndarray
    segments: np.ndarray
    closed: np.ndarray
    holding: np.ndarray
    internal_force: np.ndarray
    internal_torque: np.ndarray
    object_error: np.ndarray
    object_rotation_error: np.ndarray
    wrenches: np.ndarray
    support_force: np.ndarray
    joint_error: np.ndarray
    final_object_error: float
    final_object_rotation_error: float
    dropped: bool
    slid: bool
    max_release_motion: float
    max_grasp_slip: float
    release_motions: list
    wall_time: float
    arm_names: tuple = ()
    leader: int = 0
    object_poses: np.ndarray = field(default=None, repr=False)
    joint_positions: list = field(default_factory=list, repr=False)
    max_grasp_slip_per_arm: tuple = ()
    internal_force_arms: np.ndarray = field(default=None, repr=False)
    tcp_positions: np.ndarray = field(default=None, repr=False)
    frames: list = field(default_factory=list, repr=False)

    def role(self, i: int) -> str:
        """``"leader"`` or ``"follower"`` (``"position controlled"`` without compliance)."""
        if i == self.leader:
            return "leader"
        return "follower" if self.compliance else "position controlled"

    def arm_label(self, i: int) -> str:
        """The arm's name and role, e.g. ``"right (follower)"``."""
        name = self.arm_names[i] if i < len(self.arm_names) else f"arm {i}"
        return f"{name} ({self.role(i)})"

    @property
    def internal_force_per_arm(self) -> np.ndarray:
        """(n, arms) N: each holding arm's internal force (beyond its share of the load,
        :func:`internal_wrenches`) while at least two hold the object, NaN otherwise; the
        largest over the arms is ``internal_force``."""
        return self.internal_force_arms

    def _closed_values(self, x):
        v = x[self.closed]
        return v[np.isfinite(v)]

    @property
    def peak_internal_force(self) -> float:
        v = self._closed_values(self.internal_force)
        return float(v.max()) if len(v) else 0.0

    @property
    def rms_internal_force(self) -> float:
        v = self._closed_values(self.internal_force)
        return float(np.sqrt(np.mean(v ** 2))) if len(v) else 0.0

    @property
    def peak_internal_torque(self) -> float:
        v = self._closed_values(self.internal_torque)
        return float(v.max()) if len(v) else 0.0

    @property
    def rms_internal_torque(self) -> float:
        v = self._closed_values(self.internal_torque)
        return float(np.sqrt(np.mean(v ** 2))) if len(v) else 0.0

    @property
    def max_object_error(self) -> float:
        return float(np.max(self.object_error)) if len(self.object_error) else 0.0

    @property
    def max_joint_error(self) -> float:
        """rad: the largest |planned - measured| joint of any arm over the plan."""
        v = self.joint_error[self.segments >= 0]
        return float(v.max()) if v.size else 0.0

    @property
    def rms_joint_error(self) -> float:
        """rad: the RMS over the plan's cycles of each cycle's largest joint error."""
        v = self.joint_error[self.segments >= 0]
        return float(np.sqrt(np.mean(v.max(axis=1) ** 2))) if v.size else 0.0

    def metrics_dict(self) -> dict:
        """The run's metrics as plain numbers (the report's entries)."""
        return {
            "success": bool(self.success),
            "reason": self.reason,
            "compliance": bool(self.compliance),
            "peak_internal_force_n": self.peak_internal_force,
            "rms_internal_force_n": self.rms_internal_force,
            "peak_internal_torque_nm": self.peak_internal_torque,
            "rms_internal_torque_nm": self.rms_internal_torque,
            "max_object_error_m": self.max_object_error,
            "max_object_rotation_error_rad": float(np.max(self.object_rotation_error, initial=0.0)),
            "max_joint_tracking_error_rad": self.max_joint_error,
            "rms_joint_tracking_error_rad": self.rms_joint_error,
            "final_object_error_m": float(self.final_object_error),
            "final_object_rotation_error_rad": float(self.final_object_rotation_error),
            "dropped": bool(self.dropped),
            "slid": bool(self.slid),
            "max_release_motion_m": float(self.max_release_motion),
            "max_grasp_slip_m": float(self.max_grasp_slip),
            "simulated_time_s": float(self.times[-1]) if len(self.times) else 0.0,
            "wall_time_s": float(self.wall_time),
            "model_error": self.model_error.to_dict(),
            "leader": self.arm_names[self.leader] if self.arm_names else self.leader,
            "arms": self.arms_dict(),
        }

    def arms_dict(self) -> list:
        """Per arm: its name, role and own figures (peak internal force while it holds
        in a closed chain, joint tracking error, grasp slip)."""
        per_arm = self.internal_force_per_arm
        on_plan = self.segments >= 0
        out = []
        for i in range(self.holding.shape[1]):
            f = per_arm[:, i]
            f = f[np.isfinite(f)]
            e = self.joint_error[on_plan, i]
            out.append({"name": self.arm_names[i] if i < len(self.arm_names) else str(i), "role": self.role(i),
                        "peak_internal_force_n": float(f.max()) if f.size else 0.0,
                        "rms_internal_force_n": float(np.sqrt(np.mean(f ** 2))) if f.size else 0.0,
                        "max_joint_tracking_error_rad": float(e.max()) if e.size else 0.0,
                        "max_grasp_slip_m": float(self.max_grasp_slip_per_arm[i])
                        if i < len(self.max_grasp_slip_per_arm) else 0.0,
                        "held_fraction": float(self.holding[:, i].mean()) if len(self.holding) else 0.0})
        return out

    def summary(self) -> str:
        m = self.metrics_dict()
        names = list(self.arm_names) or [str(i) for i in range(self.holding.shape[1])]
        others = ", ".join(n for i, n in enumerate(names) if i != self.leader)
        mode = (f"compliance: leader {names[self.leader]}, followers {others}" if self.compliance
                else f"position control of {', '.join(names)}")
        held = "the grasps held (no drop, no slip)" if not (m["dropped"] or m["slid"]) else "the grasp failed"
        line = (f"{self.task} ({mode}): {'SUCCESS' if self.success else 'FAILURE'}"
                + ("" if self.success else f" ({self.reason})")
                + f"; internal force peak {m['peak_internal_force_n']:.1f} N, RMS {m['rms_internal_force_n']:.1f} N"
                f"; internal torque peak {m['peak_internal_torque_nm']:.2f} N m"
                f"; object error max {m['max_object_error_m'] * 1000:.1f} mm, at the goal "
                f"{m['final_object_error_m'] * 1000:.1f} mm"
                f"; joint tracking error max {math.degrees(m['max_joint_tracking_error_rad']):.2f} deg"
                f"; {held}: dropped {m['dropped']}, slid {m['slid']} (grasp slip max "
                f"{m['max_grasp_slip_m'] * 1000:.2f} mm, object motion while released max "
                f"{m['max_release_motion_m'] * 1000:.2f} mm)")
        return line

    def arms_summary(self) -> list:
        """One line per arm: its role and figures."""
        return [f"{d['name']} ({d['role']}): internal force peak {d['peak_internal_force_n']:.1f} N, RMS "
                f"{d['rms_internal_force_n']:.1f} N; joint tracking error max "
                f"{math.degrees(d['max_joint_tracking_error_rad']):.2f} deg; grasp slip max "
                f"{d['max_grasp_slip_m'] * 1000:.2f} mm; holding {d['held_fraction'] * 100:.0f} % of the run"
                for d in self.arms_dict()]


def load_plan(task, plan) -> Plan:
    """The plan to execute for ``task``: a :class:`Plan`, a planning result
    (``.plan``), a dict or a JSON file; raises ValueError when it does not fit
    the task (another task's plan, other arms or joint counts)."""
    if isinstance(plan, (str, Path)):
        path = Path(plan)
        if not path.is_file():
            raise ValueError(f"plan file {str(path)!r} does not exist")
        plan = Plan.load(path)
    elif hasattr(plan, "plan") and not isinstance(plan, Plan):
        if plan.plan is None:
            raise ValueError("the planning result has no plan (planning failed or plan_regrasps was off)")
        plan = plan.plan
    elif isinstance(plan, dict):
        plan = Plan.from_dict(plan)
    if not isinstance(plan, Plan):
        raise ValueError(f"expected an ikswitch.Plan, a planning result or a plan file, got {type(plan).__name__}")
    if plan.task and plan.task != task.name:
        raise ValueError(f"the plan is for task {plan.task!r}, not for {task.name!r}")
    if plan.num_arms != task.num_arms:
        raise ValueError(f"the plan moves {plan.num_arms} arm(s), task {task.name!r} has {task.num_arms}")
    arms = task.make_arms()
    for i, (q, arm) in enumerate(zip(plan.segments[0].joints, arms)):
        if q.shape[1] != arm.dof:
            raise ValueError(f"the plan gives arm {i} {q.shape[1]} joints, task {task.name!r}'s arm "
                             f"{task.arm_names[i]!r} has {arm.dof}")
    for k, seg in enumerate(plan.segments):
        for i, q in enumerate(seg.joints):
            if not np.all(np.isfinite(q)):
                raise ValueError(f"plan segment {k} ({seg.kind}): joints of arm {i} hold NaN or infinite values")
        if seg.arm is not None and seg.arm >= task.num_arms:
            raise ValueError(f"plan segment {k} ({seg.kind}) names arm {seg.arm}; the task has {task.num_arms}")
    return plan


def load_shares(points, c, W) -> list:
    """The internal-force-free load distribution of k hands: each holding hand's share
    of the object wrench ``W`` (force; moment about the point ``c``, world) as the wrench
    it applies on the object (force; moment about its own TCP ``points[h]``, world).

    The grasp matrix's weighted pseudo-inverse: the shares w_h = L A_h^T (sum_j A_j L
    A_j^T)^-1 W add up to W (A_h moves a wrench from hand h's TCP to ``c``) with the
    least sum of |f_h|^2 + |tau_h|^2 / l^2, l = the finger pads' half length: a moment
    costs the pad forces it needs, so the load is carried by forces where the hands'
    spread allows, not by moments a pinch grasp holds poorly. What a hand applies beyond
    its share is its internal wrench (the shares' deviations add up to zero). Why not
    the equal share W / k about ``c`` (the mean): with hands on either side of the
    centre of mass it asks each for a moment, opposite couples that only bend the
    object, and past the grip's torque turn it in the hands; one hand at the centre of
    mass of a bar and another at its end must not share its weight equally."""
    L = np.diag([1.0] * 3 + [_MOMENT_LEVER ** 2] * 3)
    A = []
    for p in points:
        a = np.eye(6)
        r = np.asarray(p, dtype=float) - np.asarray(c, dtype=float)
        a[3:, :3] = [[0.0, -r[2], r[1]], [r[2], 0.0, -r[0]], [-r[1], r[0], 0.0]]   # tau_c = tau + r x f
        A.append(a)
    y = np.linalg.solve(sum(a @ L @ a.T for a in A), np.asarray(W, dtype=float))
    return [L @ a.T @ y for a in A]


def internal_wrenches(points, wrenches) -> list:
    """Each holding hand's internal wrench: what it applies on the object (``wrenches``,
    force and moment about its own TCP ``points[h]``, world) beyond its share of their
    sum in :func:`load_shares` (the shares do not depend on the point the sum is taken
    about)."""
    c = np.zeros(3)
    W = sum(shift_wrench(w, p, c) for w, p in zip(wrenches, points))
    return [np.asarray(w, dtype=float) - s for w, s in zip(wrenches, load_shares(points, c, W))]


class _Run:
    """The state of one execution (see :func:`execute`)."""

    def __init__(self, task, plan, config, model_error, gui, recorder, progress):
        self.task, self.plan, self.cfg, self.err = task, plan, config, model_error
        n = task.num_arms
        if n < 2:
            raise ValueError(f"execution is leader-follower for two or more arms; task {task.name!r} has {n}")
        if config.leader >= n:
            raise ValueError(f"ExecutionConfig.leader is {config.leader}; the task has {n} arms")
        self.n = n
        self.leader = config.leader
        self.followers = [i for i in range(n) if i != self.leader]
        self.follower = self.followers[0]      # the arm a model error applies to by default
        err_arm = self.follower if model_error.arm is None else model_error.arm
        if err_arm >= n:
            raise ValueError(f"ModelError.arm is {err_arm}; the task has {n} arms")
        offsets = [np.zeros(3) for _ in range(n)]
        offsets[err_arm] = np.array(model_error.base_offset)
        # Where the object really sits in each hand: the grasp, with the rotation error for one arm.
        self.grasps = [np.array(G, dtype=float) for G in task.grasps]
        self.grasps[err_arm] = self.grasps[err_arm] @ rot_y(model_error.grasp_rotation)
        self.world = SimWorld(task, base_offsets=offsets, gui=gui)
        self.gui = gui
        self.dt = self.world.time_step
        self.models = task.make_arms()
        self.controllers = {f: ComplianceController(self.models[f], self.dt, config.gains) for f in self.followers}
        self.recorder = recorder
        self.progress = progress
        # What is executed: the export of the plan, as a controller gets it.
        self.trajectory = TrajectoryPlayer(plan.to_joint_trajectory())
        self.total_time = plan.duration + config.settle_time + config.final_time
        self.mass = self.world.object_mass
        self.com = np.array(task.object.com, dtype=float)
        self.rows = []
        self.dropped = False
        self.failure = ""
        self.max_slip = 0.0
        self.max_slip_arm = [0.0] * n
        self.release_motions = []
        self._release = None          # (arm, object pose at release, max motion so far)
        self._last_progress = -1.0
        self.frames = []

    # -- one control cycle --------------------------------------------------

    def cycle(self, qs, vs, accs, plan_time, k, planned_object, planned_end):
        """One control period from the reference (qs, vs, accs); ``planned_end``: every
        arm's planned joints at the period's end, against which the state is recorded."""
        w = self.world
        holding = [w.holding(i) for i in range(self.n)]
        holders = [i for i in range(self.n) if holding[i]]
        for f, ctrl in self.controllers.items():
            # The loop starts once the sensor filters have settled after the start (warm-up).
            if self.cfg.compliance and holding[f] and len(holders) >= 2 and w.time >= self.cfg.sensor_warmup:
                # The ideal wrench: the follower's share of what the holding hands apply together.
                tcps = [w.tcp_pose(h)[:3, 3] for h in holders]
                d = internal_wrenches(tcps, [self.sensors[h].wrench_world(point=p) for h, p in zip(holders, tcps)])
                ctrl.update(w.joint_positions(f), -d[holders.index(f)])
            elif not holding[f]:
                ctrl.decay(self.dt / self.cfg.margin_decay_time)
            else:
                ctrl.hold()
        q_cmd = [qs[i] + (self.controllers[i].q_c if i in self.controllers else 0.0) for i in range(self.n)]
        # The payload's expected shares: the object's weight at its planned COM.
        c = (planned_object @ np.append(self.com, 1.0))[:3]
        weight = np.array([0.0, 0.0, self.mass * _G, 0.0, 0.0, 0.0])
        shares = dict(zip(holders, load_shares([self.models[h].fk(q_cmd[h])[:3, 3] for h in holders], c,
                                               weight))) if holders else {}
        for i in range(self.n):
            q = q_cmd[i]
            # Feed-forward of the servo: the arm's own inverse dynamics along the plan, and the
            # expected payload (its share of the object's weight) through the Jacobian transpose.
            tau = w.inverse_dynamics(i, q, vs[i], accs[i])
            if holding[i]:
                tau = tau + self.models[i].jacobian(q).T @ shares[i]
            w.command(i, q, vs[i], accs[i], tau)
        w.step()
        for s in self.sensors:
            s.update()
        errors = [float(np.abs(np.asarray(planned_end[i]) - w.joint_positions(i)).max()) for i in range(self.n)]
        self.record(plan_time, k, planned_object, errors)
        if self.recorder is not None:
            self.recorder.maybe_capture(w, len(self.rows) - 1)
        if self.gui:
            time.sleep(self.dt)

    def record(self, plan_time, k, planned_object, joint_errors):
        w = self.world
        T = w.object_pose()
        c = (T @ np.append(self.com, 1.0))[:3]
        wrenches = np.array([s.wrench_world(point=c) for s in self.sensors])
        holding = np.array([w.holding(i) for i in range(self.n)])
        closed = int(holding.sum()) >= 2
        f_arm = np.full(self.n, math.nan)
        tcp_positions = np.array([w.tcp_pose(i)[:3, 3] for i in range(self.n)])
        fi = ti = math.nan
        if closed:
            h = np.flatnonzero(holding)
            tcps = [tcp_positions[i] for i in h]
            d = np.array(internal_wrenches(tcps, [shift_wrench(wrenches[i], c, p) for i, p in zip(h, tcps)]))
            f_arm[h] = np.linalg.norm(d[:, :3], axis=1)
            fi = float(f_arm[h].max())
            ti = float(np.linalg.norm(d[:, 3:], axis=1).max())
        dp, dr = pose_residual(T, planned_object)
        support = 0.0
        for b in w.environment:
            for cp in w.client.getContactPoints(w.object, b):
                support += cp[9]
        qs = [w.joint_positions(i) for i in range(self.n)]
        self.rows.append((w.time, plan_time, k, closed, fi, ti, dp, dr, wrenches, support, joint_errors, holding,
                          T, qs, f_arm, tcp_positions))
        for i in range(self.n):
            self.max_slip_arm[i] = max(self.max_slip_arm[i], w.grasp_slip(i)[0])
        self.max_slip = max(self.max_slip_arm)
        if self._release is not None:
            arm, T0, m = self._release
            self._release = (arm, T0, max(m, pose_residual(T, T0)[0]))
        if dp > self.cfg.drop_distance:
            self.dropped = True
            self.failure = (f"the object left the plan by {dp * 1000:.0f} mm at t = {w.time:.2f} s "
                            f"(segment {k}): dropped")
        if self.progress is not None:
            frac = min(1.0, w.time / self.total_time)
            if frac - self._last_progress >= 0.02 or frac >= 1.0:
                self._last_progress = frac
                self.progress(frac)

    def hold(self, duration, plan_time, k, config):
        qs = [np.asarray(q, dtype=float) for q in config.joints]
        zero = [np.zeros_like(q) for q in qs]
        for _ in range(max(1, int(round(duration / self.dt)))):
            self.cycle(qs, zero, zero, plan_time, k, config.object_pose, qs)
            if self.dropped:
                return

    def gripper_event(self, e) -> None:
        """Start a gripper action of the export (at its time_from_start)."""
        w, a = self.world, self.task.arm_names.index(e["arm"])
        if e["action"] == "open":
            if not w.holding(a):
                self.failure = f"t = {e['time']:.2f} s: release of arm {e['arm']!r}, which does not hold the object"
                return
            w.release(a, opening_time=e["duration"])
            self._release = (a, w.object_pose(), 0.0)
            return
        if w.holding(a):
            self.failure = f"t = {e['time']:.2f} s: grasp by arm {e['arm']!r}, which already holds the object"
            return
        found = inverse(w.object_pose()) @ w.tcp_pose(a)
        miss = pose_residual(found, self.grasps[a])[0]
        if miss > MISS_DISTANCE:
            self.failure = (f"t = {e['time']:.2f} s: arm {e['arm']!r} reaches the object {miss * 1000:.0f} mm from "
                            f"the grasp and misses it")
            return
        # The released phase ends as the hand closes (closing centres the object in it).
        if self._release is not None:
            self.release_motions.append(self._release[2])
            self._release = None
        w.grasp(a, self.grasps[a], closing_time=e["duration"], force=e["force"])

    # -- the whole plan -----------------------------------------------------

    def run(self):
        w, cfg, plan = self.world, self.cfg, self.plan
        start = plan.start
        for i in range(self.n):
            w.set_joint_positions(i, start.joints[i])
        # The object in the leader's hand (where the leader really holds it), then the followers close.
        w.set_object_pose(w.tcp_pose(self.leader) @ inverse(self.grasps[self.leader]))
        w.grasp(self.leader, self.grasps[self.leader])
        self.sensors = [FTSensor(w, i, self.dt) for i in range(self.n)]
        for f in self.followers:
            w.grasp(f, self.grasps[f], closing_time=0.75 * cfg.settle_time)
        self.hold(cfg.settle_time, 0.0, -1, start)
        events = list(self.trajectory.events)
        T = plan.duration
        n = max(1, int(math.ceil(T / self.dt - 1e-9)))
        ref = self.trajectory.sample(0.0)
        for j in range(n):
            if self.dropped or self.failure:
                break
            t0, t1 = j * self.dt, min((j + 1) * self.dt, T)
            while events and events[0]["time"] <= t0 + 1e-9:
                self.gripper_event(events.pop(0))
                if self.failure:
                    break
            if self.failure:
                break
            end = self.trajectory.sample(t1)
            planned = plan.sample(t1)
            self.cycle([r[0] for r in ref], [r[1] for r in ref], [r[2] for r in ref], t1, int(planned.segment),
                       planned.object_pose, [e[0] for e in end])
            ref = end
        if not (self.dropped or self.failure):
            self.hold(cfg.final_time, plan.duration, len(plan.segments) - 1, plan.final)
        if self._release is not None:
            self.release_motions.append(self._release[2])

    def result(self, wall_time) -> ExecutionResult:
        rows = self.rows
        col = lambda j, dtype=float: np.array([r[j] for r in rows], dtype=dtype)
        final = self.world.object_pose()
        dp, dr = pose_residual(final, self.plan.final.object_pose)
        max_release = max(self.release_motions, default=0.0)
        slid = max_release > self.cfg.slide_tolerance or self.max_slip > self.cfg.slide_tolerance
        reached = dp <= self.cfg.goal_position_tolerance and dr <= self.cfg.goal_rotation_tolerance
        reason = self.failure
        if not reason and not reached:
            reason = (f"the object ends {dp * 1000:.1f} mm and {math.degrees(dr):.2f} deg from the planned goal "
                      f"(tolerance {self.cfg.goal_position_tolerance * 1000:g} mm, "
                      f"{math.degrees(self.cfg.goal_rotation_tolerance):g} deg)")
        if not reason and slid:
            reason = (f"the object slid: {max_release * 1000:.1f} mm while released, {self.max_slip * 1000:.1f} mm "
                      f"in a hand (tolerance {self.cfg.slide_tolerance * 1000:g} mm)")
        success = not reason
        return ExecutionResult(
            task=self.task.name, compliance=self.cfg.compliance, model_error=self.err, success=success,
            reason=reason or "reached the goal", times=col(0), plan_times=col(1), segments=col(2, int),
            closed=col(3, bool), holding=np.array([r[11] for r in rows], dtype=bool).reshape(len(rows), self.n),
            internal_force=col(4), internal_torque=col(5), object_error=col(6),
            object_rotation_error=col(7), wrenches=np.array([r[8] for r in rows]).reshape(len(rows), self.n, 6),
            support_force=col(9), joint_error=np.array([r[10] for r in rows]).reshape(len(rows), self.n),
            final_object_error=dp, final_object_rotation_error=dr, dropped=self.dropped,
            slid=slid, max_release_motion=max_release, max_grasp_slip=self.max_slip,
            release_motions=list(self.release_motions), wall_time=wall_time,
            arm_names=tuple(self.task.arm_names), leader=self.leader,
            object_poses=np.array([r[12] for r in rows]).reshape(len(rows), 4, 4),
            joint_positions=[np.array([r[13][i] for r in rows]).reshape(len(rows), self.models[i].dof)
                             for i in range(self.n)],
            max_grasp_slip_per_arm=tuple(self.max_slip_arm),
            internal_force_arms=np.array([r[14] for r in rows]).reshape(len(rows), self.n),
            tcp_positions=np.array([r[15] for r in rows]).reshape(len(rows), self.n, 3),
            frames=self.recorder.frames if self.recorder is not None else [])


def execute(task, plan, compliance: bool = True, model_error: ModelError | None = None,
            config: ExecutionConfig | None = None, gui: bool = False, recorder=None, progress=None) -> ExecutionResult:
    """Execute ``plan`` (a :class:`Plan`, planning result, dict or JSON file) for
    ``task`` in PyBullet.

    ``compliance``: the follower's force compliance on (the paper's controller)
    or off (pure position control of both arms); it overrides ``config``'s.
    ``model_error``: :class:`ModelError` of the simulated world (none by
    default). ``gui``: PyBullet's window, in real time. ``recorder``: a
    :class:`ikswitch.sim.render.Recorder` for frames. ``progress``: called
    with the fraction done (0..1) now and then.
    """
    from ..tasks import Task

    if not isinstance(task, Task):
        raise ValueError(f"execute: task must be an ikswitch.Task, got {type(task).__name__}")
    plan = load_plan(task, plan)
    model_error = ModelError() if model_error is None else model_error
    if not isinstance(model_error, ModelError):
        raise ValueError(f"execute: model_error must be an ikswitch.sim.ModelError, got {type(model_error).__name__}")
    config = ExecutionConfig() if config is None else config
    if not isinstance(config, ExecutionConfig):
        raise ValueError(f"execute: config must be an ExecutionConfig, got {type(config).__name__}")
    if not isinstance(compliance, (bool, np.bool_)):
        raise ValueError(f"execute: compliance must be True or False, got {compliance!r}")
    config = ExecutionConfig(**{**{f: getattr(config, f) for f in config.__dataclass_fields__},
                                "compliance": bool(compliance)})
    t0 = time.perf_counter()
    run = _Run(task, plan, config, model_error, gui, recorder, progress)
    try:
        run.run()
        return run.result(time.perf_counter() - t0)
    finally:
        run.world.close()
