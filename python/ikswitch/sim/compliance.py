"""The follower's position-based force (admittance) controller, after section V-C of the paper.

The leader arm is position controlled on the plan. The follower's joint
target at control cycle k (every ``dt`` s) is ``q[k] = q_t[k] + q_c[k]``: the
planned joints plus a compliance margin that accumulates joint perturbations
computed from the wrist F/T sensor::

    f_e[k] = f_i[k] - f_r[k]                        ideal minus measured wrench
    x_f[k] = k_p f_e[k] + k_v (f_e[k] - f_e[k-1]) / dt
    q_f[k] = J^-1 x_f[k]                            (damped near singularities)
    q_c[k] = q_c[k-1] + q_f[k],   q_c[0] = 0

Wrenches are 6-vectors (force N; moment N m) the hand applies on the object,
in world axes with the moment about the TCP; ``x_f`` is a TCP displacement
(m; rotation vector, rad) in world axes, so ``J`` is the follower's TCP
Jacobian (world axes, rows v then w) of the planning model. Because ``q_c``
accumulates, ``k_p`` acts as an integral gain: a constant force error ``e``
moves the TCP at ``k_p e / dt`` m/s until the error is gone.

Gains (:class:`ComplianceGains`, defaults at the 240 Hz control rate). They
are set against the measured stiffness of the closed chain (both arms
position-controlled holding the L-shape at its start; the 6 x 6 map from a
follower TCP displacement to the change of ``f_e``): 1.0e4 to 4.9e4 N/m in
translation, 250 to 600 N m/rad in rotation. A loop ``q_c += J^-1 k_p f_e``
against a stiffness ``S`` removes the fraction ``S k_p`` of the error per
cycle; that must stay well below 1, because the sensor filter (15 Hz) and
the servos lag the TCP by several cycles.

* ``kp_force`` 5e-6 m/N per cycle (1.2 mm/s of TCP correction per newton):
  0.25 of the error per cycle in the stiffest direction (about 59 1/s),
  0.05 in the softest.
* ``kp_torque`` 4e-4 rad/(N m) per cycle: 0.24 per cycle in the stiffest
  rotation.
* ``kv_force`` 1e-8 m s/N and ``kv_torque`` 1e-6 rad s/(N m). Because ``q_c``
  accumulates, the ``k_v`` term adds ``k_v / dt`` times the force error to the
  TCP position at once (a proportional admittance: 2.4e-6 m/N and 2.4e-4
  rad/(N m), half of ``k_p``), on top of the integral action of ``k_p``.
  Measured on the chair flip with 3 mm / 1 deg of model error, it neither
  helps nor harms at this size; three times more doubles the peak internal
  torque (sensor noise fed through it), so it stays small.
* ``max_step`` 0.5 mm and 0.005 rad per cycle: a clamp on ``x_f`` (a safety
  limit as on a real robot; 12 cm/s of correction).

Earlier values (``kp_force`` 1.2e-5, ``kp_torque`` 2.4e-3) were 0.6 and 1.4 of
the error per cycle: the loop oscillated at about 20 Hz.

The damped inverse is ``J^T (J J^T + lambda^2 I)^-1`` through the SVD, with
``lambda^2 = lambda_max^2 (1 - (sigma_min / epsilon)^2)`` when the smallest
singular value ``sigma_min`` is below ``epsilon`` and 0 otherwise
(Nakamura's damped least squares with Maciejewski's variable damping): the
exact inverse away from singularities, bounded joint steps near them.
"""

from __future__ import annotations

import math
from dataclasses import dataclass

import numpy as np

__all__ = ["ComplianceController", "ComplianceGains", "damped_inverse"]


@dataclass(frozen=True)
class ComplianceGains:
    """Gains of :class:`ComplianceController`; see the module docstring for units and values."""

    kp_force: float = 5.0e-6      # m / N per cycle
    kp_torque: float = 4.0e-4     # rad / (N m) per cycle
    kv_force: float = 1.0e-8      # m / (N / s)
    kv_torque: float = 1.0e-6     # rad / (N m / s)
    max_step: float = 5.0e-4      # m per cycle
    max_rotation_step: float = 5.0e-3   # rad per cycle
    epsilon: float = 0.04         # singular value below which the inverse is damped
    lambda_max: float = 0.04      # the largest damping

    def __post_init__(self):
        for name in ("kp_force", "kp_torque", "kv_force", "kv_torque"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v < 0:
                raise ValueError(f"ComplianceGains.{name} must be a finite number >= 0, got {v!r}")
        for name in ("max_step", "max_rotation_step", "epsilon", "lambda_max"):
            v = getattr(self, name)
            if isinstance(v, bool) or not isinstance(v, (int, float)) or not math.isfinite(v) or v <= 0:
                raise ValueError(f"ComplianceGains.{name} must be a positive number, got {v!r}")


def damped_inverse(J, epsilon: float = 0.04, lambda_max: float = 0.04) -> np.ndarray:
    """``J^T (J J^T + lambda^2 I)^-1`` with the variable damping of the module docstring."""
    U, s, Vt = np.linalg.svd(np.asarray(J, dtype=float), full_matrices=False)
    smin = s[-1]
    lam2 = 0.0 if smin >= epsilon else lambda_max ** 2 * (1.0 - (smin / epsilon) ** 2)
    return (Vt.T * (s / (s * s + lam2))) @ U.T


class ComplianceController:
    """The follower's compliance margin ``q_c``.

    ``arm``: the follower's planning model (:class:`ikswitch.Arm`, for its
    Jacobian); ``dt``: the control period (s).
    """

    def __init__(self, arm, dt: float, gains: ComplianceGains | None = None):
        if not (isinstance(dt, (int, float)) and math.isfinite(dt) and dt > 0):
            raise ValueError(f"ComplianceController: dt must be a positive number of seconds, got {dt!r}")
        self.arm = arm
        self.dt = float(dt)
        self.gains = ComplianceGains() if gains is None else gains
        self.q_c = np.zeros(arm.dof)
        self._prev = None

    def reset(self) -> None:
        """Zero the margin and forget the previous error (q_c[0] = 0)."""
        self.q_c = np.zeros(self.arm.dof)
        self._prev = None

    def hold(self) -> None:
        """Keep ``q_c`` but restart the error derivative (after a pause of the loop)."""
        self._prev = None

    def decay(self, fraction: float) -> None:
        """Shrink the margin by ``fraction`` (0..1) of itself: to hand a released
        follower back to the plan smoothly."""
        self.q_c *= 1.0 - min(1.0, max(0.0, fraction))
        self._prev = None

    def update(self, q, wrench_error) -> np.ndarray:
        """One cycle: ``q`` the follower's joints (for the Jacobian), ``wrench_error``
        ``f_e = f_i - f_r`` (6,); returns the new ``q_c``."""
        g = self.gains
        fe = np.asarray(wrench_error, dtype=float)
        kp = np.array([g.kp_force] * 3 + [g.kp_torque] * 3)
        kv = np.array([g.kv_force] * 3 + [g.kv_torque] * 3)
        x = kp * fe
        if self._prev is not None:
            x += kv * (fe - self._prev) / self.dt
        self._prev = fe
        # Safety clamp of the per-cycle TCP displacement.
        for sl, lim in ((slice(0, 3), g.max_step), (slice(3, 6), g.max_rotation_step)):
            n = np.linalg.norm(x[sl])
            if n > lim:
                x[sl] *= lim / n
        J = self.arm.jacobian(np.asarray(q, dtype=float))
        self.q_c = self.q_c + damped_inverse(J, g.epsilon, g.lambda_max) @ x
        return self.q_c.copy()
