"""Running a plan in PyBullet under leader-follower compliance, and its metrics.

:func:`execute` plays a :class:`~ikswitch.Plan` in a :class:`SimWorld` of its
task and returns an :class:`ExecutionResult`: time series (internal force and
torque between the arms, object tracking error, ...) and the metrics of the
run (peak and RMS internal force, largest object error, dropped / slid,
success).

Timeline
--------
* **start**: the arms stand at the plan's start, the object in the leader's
  hand; the follower's hand closes on it over ``settle_time`` (its fingers
  centre the object at the grasp, so a model error shows up here first).
* **transfer**: both arms hold the object; the leader follows the plan under
  position control, the follower follows ``q_t + q_c`` (compliance, see
  :mod:`ikswitch.sim.compliance`) or just ``q_t`` (``compliance=False``).
* **release** of arm a: its hand opens (the constraint is removed) and the
  world runs ``release_time`` s with every arm still, the object resting on
  the support and the other hand; how far the object moves from then until
  arm a's hand starts to close again is the run's ``max_release_motion_m``.
* **transit** of arm a: open chain, every arm position controlled.
* **regrasp** of arm a: its hand closes over ``grasp_time`` s (the approach
  ends at the planned grasp; a hand more than :data:`MISS_DISTANCE` off
  misses, and the run fails).

Reference
---------
Each moving segment is played through :class:`JointReference`: the planned
joints, smoothed (a 10 ms Gaussian) so that the servos are not jerked at
every waypoint, from 40 ms before the segment to 40 ms after it (rest to
rest at the planned end configurations). During a transfer the follower's
reference is put back on the leader's closed chain (:meth:`_Run.close_chain`:
two Newton steps of the planning model), so that without model error the
two references hold the object at the same pose to within microns.

Compliance runs whenever both arms hold the object (transfers and the
closing of a regrasp); while the leader is away the follower keeps its
margin ``q_c`` fixed (it holds the object alone on the support, an open
chain); while the follower is away its margin decays to zero over
``release_time`` s so that it approaches the plan's own grasp.

The ideal wrench of the follower (``f_i``) is an equal share of what the two
hands together apply on the object, ``f_i = (w_L + w_F) / 2`` from the two
sensors (moments about the same point): when the follower achieves it, the
internal wrench between the arms is zero, whatever part of the load the
support carries (a placement) or the motion needs (inertia). A fixed ideal
(half the object's weight) is wrong as soon as the object touches the
support: the follower then pushes against the leader's load and its margin
winds up. So ``f_e = f_i - w_F = (w_L - w_F) / 2``.

Internal wrench (from the two sensors, both as the wrench each hand applies
on the object, world axes, moments about the object's COM ``c``):
``w_int = (w_0 - w_1) / 2``; the run reports ``|f_int|`` (N) and
``|tau_int|`` (N m) while both arms hold the object. Their sum
``w_0 + w_1`` is what holds the object up (its weight, plus the support's
reaction when it rests there).
"""

from __future__ import annotations

import math
import numbers
import time
from dataclasses import dataclass, field
from pathlib import Path

import numpy as np

from ..geometry import inverse, pose_residual, rot_y, so3_log
from ..plan import Plan
from .compliance import ComplianceController, ComplianceGains, damped_inverse
from .ft_sensor import FTSensor, shift_wrench
from .world import SimWorld

__all__ = ["DEFAULT_ERROR_DIRECTION", "ExecutionConfig", "ExecutionResult", "ModelError", "execute", "load_plan"]

#: A regrasping hand farther than this (m) from the planned grasp misses the object.
MISS_DISTANCE = 0.02
#: Direction of the base offset when only a magnitude is given: a mix of
#: all three axes, so that the error is not hidden by a symmetry of the task.
DEFAULT_ERROR_DIRECTION = (1.0, 1.0, 1.0)
_G = 9.81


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
    leader: int = 0                 # arm index; the other arm is the follower
    gains: ComplianceGains = field(default_factory=ComplianceGains)
    settle_time: float = 0.5        # the follower's hand closes at the start
    sensor_warmup: float = 0.1      # no compliance before the sensor filters have settled
    release_time: float = 0.3       # a hand opens; every arm still
    grasp_time: float = 0.4         # a hand closes (over 75 % of it) and holds
    final_time: float = 0.3         # still at the goal before the final check
    goal_position_tolerance: float = 0.01     # m, success: object at the planned goal
    goal_rotation_tolerance: float = 0.05     # rad
    slide_tolerance: float = 0.005            # m: released object's motion, slip in a hand
    drop_distance: float = 0.05               # m off the plan: dropped (the run stops)

    def __post_init__(self):
        if not 0 <= self.sensor_warmup < self.settle_time:
            raise ValueError(f"ExecutionConfig.sensor_warmup must be >= 0 and below settle_time, "
                             f"got {self.sensor_warmup!r}")
        for name in ("settle_time", "release_time", "grasp_time", "final_time", "goal_position_tolerance",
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
    ``segments`` (segment index, -1 for the start), ``closed`` (both arms
    hold), ``internal_force`` (N) and ``internal_torque`` (N m; NaN when not
    closed), ``object_error`` (m) and ``object_rotation_error`` (rad) against
    the plan, ``wrenches`` (n, arms, 6) the hands apply on the object (world,
    moments about its COM), ``support_force`` (N, normal force of the
    environment on the object)."""

    task: str
    compliance: bool
    model_error: ModelError
    success: bool
    reason: str
    times: np.ndarray
    plan_times: np.ndarray
    segments: np.ndarray
    closed: np.ndarray
    internal_force: np.ndarray
    internal_torque: np.ndarray
    object_error: np.ndarray
    object_rotation_error: np.ndarray
    wrenches: np.ndarray
    support_force: np.ndarray
    final_object_error: float
    final_object_rotation_error: float
    dropped: bool
    slid: bool
    max_release_motion: float
    max_grasp_slip: float
    release_motions: list
    wall_time: float
    frames: list = field(default_factory=list, repr=False)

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
            "final_object_error_m": float(self.final_object_error),
            "final_object_rotation_error_rad": float(self.final_object_rotation_error),
            "dropped": bool(self.dropped),
            "slid": bool(self.slid),
            "max_release_motion_m": float(self.max_release_motion),
            "max_grasp_slip_m": float(self.max_grasp_slip),
            "simulated_time_s": float(self.times[-1]) if len(self.times) else 0.0,
            "wall_time_s": float(self.wall_time),
            "model_error": self.model_error.to_dict(),
        }

    def summary(self) -> str:
        m = self.metrics_dict()
        mode = "compliance" if self.compliance else "position control"
        line = (f"{self.task} ({mode}): {'SUCCESS' if self.success else 'FAILURE'}"
                + ("" if self.success else f" ({self.reason})")
                + f"; internal force peak {m['peak_internal_force_n']:.1f} N, RMS {m['rms_internal_force_n']:.1f} N"
                f"; internal torque peak {m['peak_internal_torque_nm']:.2f} N m"
                f"; object error max {m['max_object_error_m'] * 1000:.1f} mm, at the goal "
                f"{m['final_object_error_m'] * 1000:.1f} mm"
                f"; dropped {m['dropped']}, slid {m['slid']}")
        return line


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


#: Width (s, the standard deviation) of the Gaussian that smooths the joint reference.
REFERENCE_SMOOTHING = 0.01


class JointReference:
    """The servo reference along a plan segment: the planned joints, joined
    linearly between waypoints (:meth:`ikswitch.Segment.at`), sampled every
    control period and smoothed with a zero-phase Gaussian of
    :data:`REFERENCE_SMOOTHING` s; velocities and accelerations by central
    differences of the smoothed samples.

    Why: the waypoints are the planner's check points of a rest-to-rest object
    motion, unevenly spaced (from under a millisecond to tens of them). Joined
    linearly, the joint velocity jumps at every waypoint; an interpolating cubic
    turns those jumps into acceleration spikes of hundreds of rad/s^2 at closely
    spaced waypoints. A servo with inverse-dynamics feed-forward follows either
    with a jerk per waypoint, which the stiff closed chain turns into internal
    force that no model error caused. The Gaussian spreads each velocity jump
    over about 4 sigma; it moves the reference by well under a millimetre (the
    follower is then put back on the closed chain, see ``_Run.close_chain``), and
    both ends stay at rest at the planned end configurations' values (the
    samples are padded with them).

    ``ref(t)`` (s from the segment's start, clamped) gives ``(q, qd, qdd)``,
    each ``(arms, joints)``.
    """

    def __init__(self, seg, dt: float, sigma: float = REFERENCE_SMOOTHING):
        self.dt = float(dt)
        self.duration = float(seg.duration)
        half = max(1, int(math.ceil(4.0 * sigma / self.dt)))
        n = max(1, int(math.ceil(self.duration / self.dt - 1e-9)))
        #: Sample times (s from the segment's start): 4 sigma before it to 4 sigma after it.
        self.times = np.arange(-half, n + half + 1) * self.dt
        t0 = float(seg.times[0])
        Q = np.array([np.stack([np.asarray(q, dtype=float) for q in seg.at(t0 + min(max(t, 0.0), self.duration)).joints])
                      for t in self.times])
        self.shape = Q.shape[1:]
        flat = Q.reshape(len(self.times), -1)
        k = np.exp(-0.5 * ((np.arange(-half, half + 1) * self.dt) / sigma) ** 2)
        k /= k.sum()
        pad = half + 2
        padded = np.concatenate([np.repeat(flat[:1], pad, 0), flat, np.repeat(flat[-1:], pad, 0)])
        smooth = np.stack([np.convolve(padded[:, c], k, mode="same") for c in range(flat.shape[1])], axis=1)
        vel = np.gradient(smooth, self.dt, axis=0)
        acc = np.gradient(vel, self.dt, axis=0)
        sl = slice(pad, pad + len(self.times))
        self.q, self.qd, self.qdd = smooth[sl], vel[sl], acc[sl]
        # The first and last samples are the planned end configurations at rest (to rounding).
        self.q[0], self.q[-1] = flat[0], flat[-1]

    def __len__(self):
        return len(self.times)

    def sample(self, j: int):
        """``(t, q, qd, qdd)`` of sample j (t in s from the segment's start, may be
        outside [0, duration] by up to 4 sigma)."""
        return (float(self.times[j]),) + tuple(x[j].reshape(self.shape).copy() for x in (self.q, self.qd, self.qdd))


class _Run:
    """The state of one execution (see :func:`execute`)."""

    def __init__(self, task, plan, config, model_error, gui, recorder, progress):
        self.task, self.plan, self.cfg, self.err = task, plan, config, model_error
        n = task.num_arms
        if n != 2:
            raise ValueError(f"execution is leader-follower for two arms; task {task.name!r} has {n}")
        if config.leader >= n:
            raise ValueError(f"ExecutionConfig.leader is {config.leader}; the task has {n} arms")
        self.leader = config.leader
        self.follower = 1 - self.leader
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
        self.controller = ComplianceController(self.models[self.follower], self.dt, config.gains)
        self.recorder = recorder
        self.progress = progress
        self.total_time = (plan.duration + config.settle_time + config.final_time
                           + 8.0 * REFERENCE_SMOOTHING * sum(1 for s in plan.segments if s.duration > 0)
                           + sum(config.release_time for s in plan.segments if s.kind == "release")
                           + sum(config.grasp_time for s in plan.segments if s.kind == "regrasp"))
        self.mass = self.world.object_mass
        self.com = np.array(task.object.com, dtype=float)
        self.rows = []
        self.dropped = False
        self.failure = ""
        self.max_slip = 0.0
        self.release_motions = []
        self._release = None          # (arm, object pose at release, max motion so far)
        self.plan_time = 0.0
        self._last_progress = -1.0
        self.frames = []

    # -- one control cycle --------------------------------------------------

    def ideal_wrench(self, T_obj, point) -> np.ndarray:
        """A holding hand's share of the object's weight: half of it, applied at
        the object's COM, as the wrench on the object about ``point`` (world)."""
        c = (T_obj @ np.append(self.com, 1.0))[:3]
        return shift_wrench(np.array([0.0, 0.0, self.mass * _G / 2.0, 0.0, 0.0, 0.0]), c, point)

    def cycle(self, qs, vs, accs, plan_time, k, planned_object):
        w = self.world
        both = all(w.holding(i) for i in range(2))
        f = self.follower
        T_obj = w.object_pose()
        # The loop starts once the sensor filters have settled after the start (warm-up).
        if self.cfg.compliance and both and w.time >= self.cfg.sensor_warmup:
            tcp = w.tcp_pose(f)[:3, 3]
            measured = self.sensors[f].wrench_world(point=tcp)
            ideal = (measured + self.sensors[self.leader].wrench_world(point=tcp)) / 2.0
            self.controller.update(w.joint_positions(f), ideal - measured)
        elif not w.holding(f):
            self.controller.decay(self.dt / self.cfg.release_time)
        else:
            self.controller.hold()
        for i in range(2):
            q = qs[i] + (self.controller.q_c if i == f else 0.0)
            # Feed-forward of the servo: the arm's own inverse dynamics along the plan, and the
            # expected payload (its share of the object's weight) through the Jacobian transpose.
            tau = w.inverse_dynamics(i, q, vs[i], accs[i])
            if w.holding(i):
                tcp = self.models[i].fk(q)[:3, 3]
                tau = tau + self.models[i].jacobian(q).T @ self.ideal_wrench(planned_object, tcp)
            w.command(i, q, vs[i], accs[i], tau)
        w.step()
        for s in self.sensors:
            s.update()
        self.record(plan_time, k, planned_object)
        if self.recorder is not None:
            self.recorder.maybe_capture(w, len(self.rows) - 1)
        if self.gui:
            time.sleep(self.dt)

    def record(self, plan_time, k, planned_object):
        w = self.world
        T = w.object_pose()
        c = (T @ np.append(self.com, 1.0))[:3]
        wrenches = np.array([s.wrench_world(point=c) for s in self.sensors])
        closed = all(w.holding(i) for i in range(2))
        if closed:
            d = (wrenches[0] - wrenches[1]) / 2.0
            fi, ti = float(np.linalg.norm(d[:3])), float(np.linalg.norm(d[3:]))
        else:
            fi = ti = math.nan
        dp, dr = pose_residual(T, planned_object)
        support = 0.0
        for b in w.environment:
            for cp in w.client.getContactPoints(w.object, b):
                support += cp[9]
        self.rows.append((w.time, plan_time, k, closed, fi, ti, dp, dr, wrenches, support))
        for i in range(2):
            self.max_slip = max(self.max_slip, w.grasp_slip(i)[0])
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
            self.cycle(qs, zero, zero, plan_time, k, config.object_pose)
            if self.dropped:
                return

    def close_chain(self, q_leader, q_follower, iterations: int = 2) -> np.ndarray:
        """The follower's planned joints between waypoints, on the closed chain of the
        leader's: Newton steps (planning model, damped inverse) from the interpolated
        value to the hand pose that holds the object where the leader's planned joints
        put it. The joint interpolation alone leaves the two hands up to a few tenths of
        a millimetre apart between waypoints, which a stiff chain turns into newtons of
        internal force that no model error caused."""
        L, F = self.leader, self.follower
        target = self.models[L].fk(q_leader) @ inverse(self.task.grasps[L]) @ self.task.grasps[F]
        q = np.array(q_follower, dtype=float)
        for _ in range(iterations):
            T = self.models[F].fk(q)
            dx = np.concatenate([target[:3, 3] - T[:3, 3], so3_log(target[:3, :3] @ T[:3, :3].T)])
            q = q + damped_inverse(self.models[F].jacobian(q)) @ dx
        return q

    def move(self, seg, k, t0):
        ref = JointReference(seg, self.dt)
        for j in range(len(ref) - 1):
            # The servos get the reference at the start of the control period and move on along
            # it; the state is recorded at its end, against the plan at that time.
            _, q, v, acc = ref.sample(j)
            qs, vs, accs = ([x[i] for i in range(len(x))] for x in (q, v, acc))
            if seg.kind == "transfer":
                qs[self.follower] = self.close_chain(qs[self.leader], qs[self.follower])
            t = min(max(float(ref.times[j + 1]), 0.0), seg.duration)
            self.cycle(qs, vs, accs, t0 + t, k, seg.at(seg.times[0] + t).object_pose)
            if self.dropped:
                return

    # -- the whole plan -----------------------------------------------------

    def run(self):
        w, task, cfg = self.world, self.task, self.cfg
        start = self.plan.start
        for i in range(2):
            w.set_joint_positions(i, start.joints[i])
        # The object in the leader's hand (where the leader really holds it), then the follower closes.
        w.set_object_pose(w.tcp_pose(self.leader) @ inverse(self.grasps[self.leader]))
        w.grasp(self.leader, self.grasps[self.leader])
        self.sensors = [FTSensor(w, i, self.dt) for i in range(2)]
        w.grasp(self.follower, self.grasps[self.follower], closing_time=0.75 * cfg.settle_time)
        self.hold(cfg.settle_time, 0.0, -1, start)
        starts = self.plan.start_times()
        for k, seg in enumerate(self.plan.segments):
            if self.dropped or self.failure:
                break
            t0 = float(starts[k])
            if seg.kind in ("transfer", "transit"):
                self.move(seg, k, t0)
            elif seg.kind == "release":
                if not w.holding(seg.arm):
                    self.failure = f"segment {k}: release of arm {seg.arm}, which does not hold the object"
                    break
                w.release(seg.arm)
                self._release = (seg.arm, w.object_pose(), 0.0)
                self.hold(cfg.release_time, t0, k, seg.configuration(0))
            elif seg.kind == "regrasp":
                a = seg.arm
                if w.holding(a):
                    self.failure = f"segment {k}: regrasp by arm {a}, which already holds the object"
                    break
                found = inverse(w.object_pose()) @ w.tcp_pose(a)
                miss = pose_residual(found, self.grasps[a])[0]
                if miss > MISS_DISTANCE:
                    self.failure = (f"segment {k}: arm {task.arm_names[a]!r} reaches the object "
                                    f"{miss * 1000:.0f} mm from the grasp and misses it")
                    break
                # The released phase ends as the hand closes (closing centres the object in it).
                if self._release is not None:
                    self.release_motions.append(self._release[2])
                    self._release = None
                w.grasp(a, self.grasps[a], closing_time=0.75 * cfg.grasp_time)
                self.hold(cfg.grasp_time, t0, k, seg.configuration(0))
        if not (self.dropped or self.failure):
            self.hold(cfg.final_time, self.plan.duration, len(self.plan.segments) - 1, self.plan.final)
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
            closed=col(3, bool), internal_force=col(4), internal_torque=col(5), object_error=col(6),
            object_rotation_error=col(7), wrenches=np.array([r[8] for r in rows]).reshape(len(rows), 2, 6),
            support_force=col(9), final_object_error=dp, final_object_rotation_error=dr, dropped=self.dropped,
            slid=slid, max_release_motion=max_release, max_grasp_slip=self.max_slip,
            release_motions=list(self.release_motions), wall_time=wall_time,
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
