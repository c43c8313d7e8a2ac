"""Rigid-transform helpers (numpy only): building, checking, comparing and
interpolating 4x4 poses.

Conventions: a pose is a 4x4 homogeneous matrix ``[[R, p], [0, 0, 0, 1]]``;
``rpy`` is the URDF convention ``R = Rz(yaw) @ Ry(pitch) @ Rx(roll)`` in radians.
"""

from __future__ import annotations

import math
from typing import Any

import numpy as np

__all__ = [
    "ORTHONORMAL_TOLERANCE",
    "as_pose",
    "inverse",
    "interpolate_pose",
    "matrix_to_rpy",
    "nearest_rotation",
    "pose",
    "pose_residual",
    "rot_x",
    "rot_y",
    "rot_z",
    "rotation_angle",
    "rpy_to_matrix",
    "so3_exp",
    "so3_log",
    "translation",
]

#: A rotation block whose ``R^T R`` differs from the identity by at most this
#: much (e.g. a rotation printed with 4 decimals) is snapped to the nearest
#: rotation; a larger deviation is an error.
ORTHONORMAL_TOLERANCE = 1e-3


def translation(x: float, y: float, z: float) -> np.ndarray:
    """A 4x4 pose with identity rotation."""
    T = np.eye(4)
    T[:3, 3] = (x, y, z)
    return T


def _rot(axis: int, angle: float) -> np.ndarray:
    c, s = math.cos(angle), math.sin(angle)
    i, j = [(1, 2), (2, 0), (0, 1)][axis]
    T = np.eye(4)
    T[i, i] = T[j, j] = c
    T[i, j], T[j, i] = -s, s
    return T


def rot_x(angle: float) -> np.ndarray:
    """A 4x4 pose rotating by ``angle`` (rad) about x."""
    return _rot(0, angle)


def rot_y(angle: float) -> np.ndarray:
    """A 4x4 pose rotating by ``angle`` (rad) about y."""
    return _rot(1, angle)


def rot_z(angle: float) -> np.ndarray:
    """A 4x4 pose rotating by ``angle`` (rad) about z."""
    return _rot(2, angle)


def pose(R=None, p=None) -> np.ndarray:
    """A 4x4 pose from a 3x3 rotation (default identity) and a translation (default zero)."""
    T = np.eye(4)
    if R is not None:
        T[:3, :3] = np.asarray(R, dtype=float)
    if p is not None:
        T[:3, 3] = np.asarray(p, dtype=float)
    return T


def rpy_to_matrix(rpy) -> np.ndarray:
    """3x3 rotation of URDF roll-pitch-yaw angles: ``Rz(yaw) @ Ry(pitch) @ Rx(roll)``."""
    r, p, y = (float(v) for v in rpy)
    return (rot_z(y) @ rot_y(p) @ rot_x(r))[:3, :3]


def matrix_to_rpy(R) -> np.ndarray:
    """Inverse of :func:`rpy_to_matrix` (pitch in [-pi/2, pi/2])."""
    R = np.asarray(R, dtype=float)[:3, :3]
    pitch = math.atan2(-R[2, 0], math.hypot(R[0, 0], R[1, 0]))
    if abs(math.cos(pitch)) < 1e-9:  # gimbal lock: put everything into yaw
        return np.array([0.0, pitch, math.atan2(-R[0, 1], R[1, 1])])
    return np.array([math.atan2(R[2, 1], R[2, 2]), pitch, math.atan2(R[1, 0], R[0, 0])])


def nearest_rotation(R) -> np.ndarray:
    """The rotation matrix nearest to a 3x3 matrix (Frobenius norm), via SVD."""
    U, _, Vt = np.linalg.svd(np.asarray(R, dtype=float))
    D = np.diag([1.0, 1.0, np.sign(np.linalg.det(U @ Vt)) or 1.0])
    return U @ D @ Vt


def as_pose(T: Any, what: str = "pose", snap_tolerance: float = ORTHONORMAL_TOLERANCE) -> np.ndarray:
    """Check that ``T`` is a rigid transform and return it as a new float 4x4 array.

    Raises ValueError, naming ``what``, when T is not 4x4, holds NaN/inf, has a
    last row other than (0, 0, 0, 1), or a rotation block that is not a proper
    rotation. A rotation within ``snap_tolerance`` of orthonormal (rounded
    numbers) is replaced by the nearest rotation.
    """
    try:
        A = np.array(T, dtype=float)
    except (TypeError, ValueError):
        raise ValueError(f"{what} must be a 4x4 rigid transform, got {T!r}") from None
    if A.shape != (4, 4):
        raise ValueError(f"{what} must be a 4x4 rigid transform, got an array of shape {A.shape}")
    if not np.all(np.isfinite(A)):
        raise ValueError(f"{what} holds NaN or infinite values")
    if np.abs(A[3] - (0.0, 0.0, 0.0, 1.0)).max() > 1e-9:
        raise ValueError(f"{what}: the last row must be (0, 0, 0, 1), got {A[3].tolist()}")
    R = A[:3, :3]
    dev = float(np.abs(R.T @ R - np.eye(3)).max())
    det = float(np.linalg.det(R))
    if dev > snap_tolerance or det <= 0:
        reason = f"R^T R differs from I by {dev:.3g}" if dev > snap_tolerance else f"det(R) = {det:.3g}"
        raise ValueError(f"{what}: the rotation block is not a rotation matrix ({reason})")
    if dev > 1e-12:
        A[:3, :3] = nearest_rotation(R)
    A[3] = (0.0, 0.0, 0.0, 1.0)
    return A


def inverse(T) -> np.ndarray:
    """Inverse of a rigid transform."""
    T = np.asarray(T, dtype=float)
    out = np.eye(4)
    out[:3, :3] = T[:3, :3].T
    out[:3, 3] = -T[:3, :3].T @ T[:3, 3]
    return out


def rotation_angle(R) -> float:
    """Geodesic angle (rad, in [0, pi]) of a rotation matrix."""
    R = np.asarray(R, dtype=float)[:3, :3]
    # atan2 of |axis * sin| and cos is accurate near 0 and pi, unlike acos.
    s = 0.5 * np.linalg.norm([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    c = 0.5 * (np.trace(R) - 1.0)
    return float(math.atan2(s, c))


def pose_residual(A, B) -> tuple[float, float]:
    """(translation distance in m, rotation angle in rad) between two poses."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    return (float(np.linalg.norm(A[:3, 3] - B[:3, 3])), rotation_angle(A[:3, :3].T @ B[:3, :3]))


def so3_exp(w) -> np.ndarray:
    """Rotation matrix of a rotation vector (axis * angle)."""
    w = np.asarray(w, dtype=float)
    th = float(np.linalg.norm(w))
    K = np.array([[0.0, -w[2], w[1]], [w[2], 0.0, -w[0]], [-w[1], w[0], 0.0]])
    if th < 1e-12:
        return np.eye(3) + K
    return np.eye(3) + math.sin(th) / th * K + (1.0 - math.cos(th)) / th ** 2 * (K @ K)


def so3_log(R) -> np.ndarray:
    """Rotation vector (axis * angle, angle in [0, pi]) of a rotation matrix."""
    R = np.asarray(R, dtype=float)[:3, :3]
    th = rotation_angle(R)
    v = np.array([R[2, 1] - R[1, 2], R[0, 2] - R[2, 0], R[1, 0] - R[0, 1]])
    if th < 1e-9:
        return 0.5 * v
    if th < math.pi - 1e-6:
        return th / (2.0 * math.sin(th)) * v
    # Near pi: the axis from the symmetric part, R + I = 2 a a^T (+ a small skew part).
    S = 0.5 * (R + R.T) + np.eye(3)
    i = int(np.argmax(np.diag(S)))
    a = S[:, i] / math.sqrt(max(S[i, i], 1e-300))
    a /= np.linalg.norm(a)
    if np.dot(a, v) < 0:
        a = -a
    return th * a


def interpolate_pose(A, B, s: float) -> np.ndarray:
    """The pose a fraction ``s`` of the way from A to B: the rotation along the
    geodesic (slerp, ``R_A exp(s log(R_A^T R_B))``), the position linearly."""
    A = np.asarray(A, dtype=float)
    B = np.asarray(B, dtype=float)
    T = np.eye(4)
    T[:3, :3] = A[:3, :3] @ so3_exp(s * so3_log(A[:3, :3].T @ B[:3, :3]))
    T[:3, 3] = (1.0 - s) * A[:3, 3] + s * B[:3, 3]
    return T
