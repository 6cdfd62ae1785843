"""Rotations and ZYX Euler angles (roll φ, pitch θ, yaw ψ; ``R = Rz(ψ) Ry(θ) Rx(φ)``).

Also quaternions to matrices, the SO(3) exponential (Rodrigues), and the 3-vector cross
product (:func:`cross`) next to its matrix (:func:`skew`).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

FArray = NDArray[np.float64]


def skew(a: FArray) -> FArray:
    """The matrix ``[a]×`` with ``[a]× b = a × b``."""
    return np.array([[0.0, -a[2], a[1]], [a[2], 0.0, -a[0]], [-a[1], a[0], 0.0]])


def cross(a: FArray, b: FArray) -> FArray:
    """``a × b`` for 3-vectors (faster than ``np.cross`` for single vectors)."""
    return np.array(
        [a[1] * b[2] - a[2] * b[1], a[2] * b[0] - a[0] * b[2], a[0] * b[1] - a[1] * b[0]]
    )


def rot_x(a: float) -> FArray:
    """Rotation about x by ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[1.0, 0.0, 0.0], [0.0, c, -s], [0.0, s, c]])


def rot_y(a: float) -> FArray:
    """Rotation about y by ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, 0.0, s], [0.0, 1.0, 0.0], [-s, 0.0, c]])


def rot_z(a: float) -> FArray:
    """Rotation about z by ``a`` [rad]."""
    c, s = math.cos(a), math.sin(a)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


def euler_zyx_to_matrix(rpy: FArray) -> FArray:
    """``R = Rz(ψ) Ry(θ) Rx(φ)`` for ``rpy = (φ, θ, ψ)``."""
    return rot_z(float(rpy[2])) @ rot_y(float(rpy[1])) @ rot_x(float(rpy[0]))


def matrix_to_euler_zyx(r: FArray) -> FArray:
    """ZYX Euler angles ``(φ, θ, ψ)`` of a rotation matrix (θ in [−π/2, π/2])."""
    pitch = math.asin(max(-1.0, min(1.0, -float(r[2, 0]))))
    roll = math.atan2(float(r[2, 1]), float(r[2, 2]))
    yaw = math.atan2(float(r[1, 0]), float(r[0, 0]))
    return np.array([roll, pitch, yaw])


def euler_rate_matrix(rpy: FArray) -> FArray:
    """``E(Θ)`` with ``ω_world = E(Θ) Θ̇`` for ZYX Euler angles."""
    _, th, ps = float(rpy[0]), float(rpy[1]), float(rpy[2])
    ct, st, cp, sp = math.cos(th), math.sin(th), math.cos(ps), math.sin(ps)
    return np.array([[cp * ct, -sp, 0.0], [sp * ct, cp, 0.0], [-st, 0.0, 1.0]])


def quat_to_matrix(q: FArray) -> FArray:
    """Rotation matrix of a unit quaternion ``(w, x, y, z)``."""
    w, x, y, z = (float(v) for v in q / np.linalg.norm(q))
    return np.array(
        [
            [1 - 2 * (y * y + z * z), 2 * (x * y - w * z), 2 * (x * z + w * y)],
            [2 * (x * y + w * z), 1 - 2 * (x * x + z * z), 2 * (y * z - w * x)],
            [2 * (x * z - w * y), 2 * (y * z + w * x), 1 - 2 * (x * x + y * y)],
        ]
    )


def exp_so3(w: FArray) -> FArray:
    """Rotation ``exp([w]×)`` of a rotation vector ``w`` [rad] (Rodrigues)."""
    x, y, z = (float(v) for v in w)
    return exp_so3_xyz(x, y, z)


def exp_so3_xyz(x: float, y: float, z: float) -> FArray:
    """:func:`exp_so3` of ``w = (x, y, z)`` [rad]: ``I + a [w]× + b [w]×²`` written out."""
    xx, yy, zz = x * x, y * y, z * z
    th2 = xx + yy + zz
    if th2 < 1e-18:
        a, b = 1.0, 0.0
    else:
        th = math.sqrt(th2)
        a, b = math.sin(th) / th, (1.0 - math.cos(th)) / th2
    bxy, bxz, byz = b * x * y, b * x * z, b * y * z
    return np.array(
        [
            [1.0 - b * (yy + zz), bxy - a * z, bxz + a * y],
            [bxy + a * z, 1.0 - b * (xx + zz), byz - a * x],
            [bxz - a * y, byz + a * x, 1.0 - b * (xx + yy)],
        ]
    )


def orthonormal(r: FArray) -> FArray:
    """The rotation nearest ``r`` (its polar factor, by SVD)."""
    u, _, vt = np.linalg.svd(r)
    return np.asarray(u @ vt)


__all__ = [
    "cross",
    "euler_rate_matrix",
    "euler_zyx_to_matrix",
    "exp_so3",
    "exp_so3_xyz",
    "matrix_to_euler_zyx",
    "orthonormal",
    "quat_to_matrix",
    "rot_x",
    "rot_y",
    "rot_z",
    "skew",
]
