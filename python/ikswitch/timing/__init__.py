"""Timing: the pipeline stage after planning. The C++ planner returns a
*geometric* plan (collision-checked waypoints of closed-chain transfers and free
transits, and the releases and grasps between them); :func:`time_plan` turns it
into the timed plan of format v2 (:mod:`ikswitch.plan_format`) that a controller runs.

Why TOPP-RA (``toppra``) and not Ruckig: see :mod:`ikswitch.timing.time_law`.

For each moving segment (C++ ``ikswitch::timeSegment``,
``cpp/include/ikswitch/timing/segment_timing.hpp``, which calls back into
:func:`~ikswitch.timing.time_law.solve` for TOPP-RA):

1. the waypoints of all moving arms are split at corners into rest-to-rest pieces,
   a cubic spline each (C2 inside a piece; ``timing/joint_path.hpp``);
2. TOPP-RA over the segment within the joint velocity and acceleration limits
   scaled by ``velocity_scaling`` and ``acceleration_scaling``, and in a transfer
   the object's speed limits, with a stop at every piece boundary (``toppra``
   solves the problem ``timing/time_law.hpp`` states); each piece's law is then
   averaged over :data:`~ikswitch.timing.time_law.SMOOTHING_TIME`, which makes it
   C2 with bounded jerk;
3. knots every :data:`KNOT_PERIOD` s at most (equal intervals per piece), with
   positions, velocities and accelerations; in a transfer the followers are
   re-solved on the leader's closed chain at every knot, with exact velocities
   and accelerations (C++ ``ikswitch::followLeader``);
4. the limits are measured on the trajectory a controller plays, the quintic
   through the knots (the joints' exactly, the object's speed at the knots and
   inside every interval), and a piece that exceeds one is slowed down uniformly
   by the factor it needs.

Why the numerics are C++: a plan has thousands of knots, and the per-segment
work in numpy (many small arrays) cost several times the planning itself.

The trajectory is C2: inside a piece s(t) is C2 and the spline is C2; at a piece
boundary and at a segment's ends the motion is at rest with zero acceleration.
Its jerk is bounded (the spline's third derivative and 2 |s''| / SMOOTHING_TIME).
A release or a grasp is the gripper action at rest: ``gripper_time`` to open or
close with the task's ``max_grip_force``, then ``gripper_settle_time``.

Acceleration limits come from ``<urdf stem>_limits.json`` beside an arm's URDF;
an arm without one gets :data:`ikswitch.kinematics.DEFAULT_ACCELERATION_TIME`
(see :class:`ikswitch.Arm`).
"""

from .parameters import DECLARED, TIMING_PARAMETERS, TimingParameters, timing_parameters
from .plan_timing import KNOT_PERIOD, LIMIT_TARGET, time_plan
from .time_law import SMOOTHING_TIME, TimingError

__all__ = ["DECLARED", "KNOT_PERIOD", "LIMIT_TARGET", "SMOOTHING_TIME", "TIMING_PARAMETERS", "TimingError",
           "TimingParameters", "time_plan", "timing_parameters"]
