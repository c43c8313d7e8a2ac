"""The wrist force/torque sensor of a simulated arm: reading, tool-weight offset, filter.

PyBullet's ``enableJointForceTorqueSensor`` on the fixed ``ft_sensor_joint``
(between the sensor body and the gripper) gives the joint's reaction: the
wrench the sensor applies on the gripper, in the gripper's inertial frame,
the moment about the gripper's centre of mass. :class:`FTSensor` turns that
into what a calibrated real sensor with its tool offset removed gives:

1. the wrench at the sensor's own frame (the joint frame: the moment moved
   from the gripper's COM to the joint origin);
2. plus the tool's own weight (gripper body, fingers; mass and COM from the
   model, the way a real sensor's tool offset is identified), so that with
   the hand empty and at rest the reading is zero in every orientation --
   a fixed tare taken once would be wrong as soon as the wrist turns;
3. low-pass filtered (first order, :data:`CUTOFF_HZ`): the constraint solver's
   reaction forces carry step-to-step noise a real sensor's anti-aliasing
   filter would remove.

With the hand still, the result is the wrench **the hand applies on the
object** (the tool's inertia, about 1 kg at the moderate accelerations of a
plan, is neglected as on a real sensor). :meth:`FTSensor.wrench_world` gives
it in world axes with the moment about any point (the TCP, the object's COM).
"""

from __future__ import annotations

import math

import numpy as np

__all__ = ["CUTOFF_HZ", "FTSensor", "shift_wrench"]

#: Low-pass cut-off (Hz) of the sensor filter. 15 Hz keeps the lag at the
#: compliance loop's bandwidth (a few Hz) small (about 10 ms) and removes
#: the solver noise above it.
CUTOFF_HZ = 15.0

_GRAVITY = np.array([0.0, 0.0, -9.81])


def shift_wrench(w, from_point, to_point) -> np.ndarray:
    """The same wrench (force; moment about ``from_point``) with its moment about ``to_point``."""
    w = np.asarray(w, dtype=float)
    f = w[:3]
    return np.concatenate([f, w[3:] + np.cross(np.asarray(from_point) - np.asarray(to_point), f)])


class FTSensor:
    """The F/T sensor of arm ``i`` of a :class:`~ikswitch.sim.world.SimWorld`.

    Call :meth:`update` once per control cycle (``dt`` s apart); read the
    filtered, tool-compensated wrench with :meth:`wrench_sensor` (sensor
    frame) or :meth:`wrench_world`.
    """

    def __init__(self, world, i: int, dt: float, cutoff_hz: float = CUTOFF_HZ):
        if not (dt > 0 and math.isfinite(dt)):
            raise ValueError(f"FTSensor: dt must be a positive number of seconds, got {dt!r}")
        if not (cutoff_hz > 0 and math.isfinite(cutoff_hz)):
            raise ValueError(f"FTSensor: cutoff_hz must be a positive frequency, got {cutoff_hz!r}")
        self.world = world
        self.i = i
        self.dt = float(dt)
        # First-order low-pass y += a (x - y), a = dt / (dt + 1 / (2 pi fc)).
        self.alpha = self.dt / (self.dt + 1.0 / (2.0 * math.pi * cutoff_hz))
        self.tool_mass, self.tool_com = world.tool_mass_properties(i)   # COM in the sensor (hand link) frame
        arm = world.arms[i]
        # The hand's inertial frame in its link (= sensor joint) frame: where PyBullet reports the wrench.
        H = world.link_pose(i, arm.hand)
        Hc = world.link_com_pose(i, arm.hand)
        self._com_in_link = np.linalg.solve(H, Hc)
        self._filtered = None
        self._raw = np.zeros(6)

    def _compensated(self) -> np.ndarray:
        """The unfiltered tool-compensated wrench in the sensor frame (moment about its origin)."""
        raw = self.world.sensor_raw(self.i)
        R, c = self._com_in_link[:3, :3], self._com_in_link[:3, 3]
        w = shift_wrench(np.concatenate([R @ raw[:3], R @ raw[3:]]), c, np.zeros(3))
        # Tool weight in the sensor frame, moment about its origin.
        H = self.world.link_pose(self.i, self.world.arms[self.i].hand)
        g = H[:3, :3].T @ (self.tool_mass * _GRAVITY)
        return w + np.concatenate([g, np.cross(self.tool_com, g)])

    def update(self) -> np.ndarray:
        """Read the sensor and advance the filter; returns the filtered wrench (sensor frame)."""
        x = self._compensated()
        self._raw = x
        self._filtered = x if self._filtered is None else self._filtered + self.alpha * (x - self._filtered)
        return self._filtered.copy()

    def reset(self) -> None:
        """Forget the filter state (the next reading starts it afresh)."""
        self._filtered = None

    def wrench_sensor(self, filtered: bool = True) -> np.ndarray:
        """(force, moment) in the sensor frame, moment about the sensor origin."""
        if self._filtered is None:
            self.update()
        return (self._filtered if filtered else self._raw).copy()

    def wrench_world(self, point=None, filtered: bool = True) -> np.ndarray:
        """The wrench the hand applies on the object: world axes, moment about
        ``point`` (world; default the sensor origin)."""
        H = self.world.link_pose(self.i, self.world.arms[self.i].hand)
        w = self.wrench_sensor(filtered)
        R = H[:3, :3]
        ww = np.concatenate([R @ w[:3], R @ w[3:]])
        return ww if point is None else shift_wrench(ww, H[:3, 3], point)
