"""Single-rigid-body (SRB) dynamics of a legged robot and its convex-MPC linearisation.

State ``x ∈ R^13`` (Di Carlo et al., IROS 2018): ``x = (Θ, p, ω, v, g)`` with ``Θ = (φ, θ, ψ)``
ZYX Euler angles (roll, pitch, yaw) [rad], ``p`` the CoM position in the world [m], ``ω`` the
angular velocity in the world frame [rad/s], ``v`` the CoM velocity [m/s] and ``g`` the constant
gravity magnitude [m/s²] carried as a state so that the model is linear, not affine.
Input ``u ∈ R^12``: the ground reaction forces on the robot at the four feet, world frame [N].

The rigid-body model is

    Θ̇ = E(Θ)⁻¹ ω,   ṗ = v,   ω̇ = I_w⁻¹ (Σ rᵢ × fᵢ − ω × I_w ω),   v̇ = Σ fᵢ / m − g e_z,

with ``I_w = R I_b Rᵀ`` and ``rᵢ`` the foot position relative to the CoM. The convex MPC drops the
gyroscopic term and assumes small roll and pitch, so that ``E(Θ)⁻¹ ≈ Rz(ψ)ᵀ``:

    ẋ = A_c(ψ) x + B_c(ψ, r) u.

Because ``A_c`` is nilpotent (``A_c³ = 0``), the zero-order-hold discretisation is exact and in
closed form: ``A_d = I + A_c Δt + A_c² Δt²/2`` and ``B_d = (I Δt + A_c Δt²/2 + A_c² Δt³/6) B_c``.
"""

from __future__ import annotations

import numpy as np
from numpy.typing import NDArray

from vrpc.control.rotation import (
    euler_rate_matrix,
    euler_zyx_to_matrix,
    matrix_to_euler_zyx,
    rot_x,
    rot_y,
    rot_z,
    skew,
)

NX = 13
"""State dimension."""
NU = 12
"""Input dimension (four 3-D forces)."""

FArray = NDArray[np.float64]


def srb_dynamics(x: FArray, u: FArray, feet: FArray, mass: float, inertia_body: FArray) -> FArray:
    """The exact single-rigid-body time derivative ``ẋ`` (see the module docstring).

    Args:
        x: State (13,).
        u: Foot forces (12,) [N], world frame.
        feet: Foot positions relative to the CoM, world frame, shape (4, 3) [m].
        mass: Mass [kg].
        inertia_body: Inertia about the CoM in the body frame (3, 3) [kg·m²].
    """
    rpy, omega, vel, g = x[0:3], x[6:9], x[9:12], float(x[12])
    r = euler_zyx_to_matrix(rpy)
    iw = r @ inertia_body @ r.T
    f = u.reshape(4, 3)
    torque = np.sum(np.cross(feet, f), axis=0)
    xd = np.zeros(NX)
    xd[0:3] = np.linalg.solve(euler_rate_matrix(rpy), omega)
    xd[3:6] = vel
    xd[6:9] = np.linalg.solve(iw, torque - np.cross(omega, iw @ omega))
    xd[9:12] = f.sum(axis=0) / mass - np.array([0.0, 0.0, g])
    return xd


def continuous_matrices(
    rpy: FArray, feet: FArray, mass: float, inertia_body: FArray
) -> tuple[FArray, FArray]:
    """The convex-MPC model ``(A_c, B_c)`` at attitude ``rpy`` with feet ``feet`` (4, 3).

    ``A_c`` uses only the yaw of ``rpy`` (small roll and pitch); ``B_c`` uses the full attitude
    for the world inertia ``I_w = R I_b Rᵀ``.
    """
    yaw = float(rpy[2])
    a = np.zeros((NX, NX))
    a[0:3, 6:9] = rot_z(yaw).T
    a[3:6, 9:12] = np.eye(3)
    a[11, 12] = -1.0
    r = euler_zyx_to_matrix(rpy)
    iw_inv = np.linalg.inv(r @ inertia_body @ r.T)
    b = np.zeros((NX, NU))
    for i in range(4):
        b[6:9, 3 * i : 3 * i + 3] = iw_inv @ skew(feet[i])
        b[9:12, 3 * i : 3 * i + 3] = np.eye(3) / mass
    return a, b


def discretize(a: FArray, b: FArray, dt: float) -> tuple[FArray, FArray]:
    """Exact zero-order-hold discretisation of ``ẋ = A x + B u`` for ``A`` with ``A³ = 0``."""
    a2 = a @ a
    ad = np.eye(NX) + a * dt + a2 * (dt * dt / 2.0)
    bd = (np.eye(NX) * dt + a * (dt * dt / 2.0) + a2 * (dt**3 / 6.0)) @ b
    return ad, bd


__all__ = [
    "NU",
    "NX",
    "continuous_matrices",
    "discretize",
    "euler_rate_matrix",
    "euler_zyx_to_matrix",
    "matrix_to_euler_zyx",
    "rot_x",
    "rot_y",
    "rot_z",
    "skew",
    "srb_dynamics",
]
