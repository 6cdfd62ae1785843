"""The direct mapping's leg torques for one control tick, on plain floats.

A stance leg pushes with the planned ground force ``f`` (world frame): the ground pushes the
foot with ``f``, so the leg applies ``−f`` and ``τ = −Jᵀ Rᵀ f``. A swing leg tracks its path
``(p_des, v_des)`` with a Cartesian PD, ``F = kp (p_des − p) + kd (v_des − v)``, mapped by
``τ = Jᵀ Rᵀ F``, plus joint damping about the joint velocity that moves the foot along the path,
``q̇_des = (JᵀJ + λ I)⁻¹ Jᵀ Rᵀ (v_des − v_base − ω × (p_des − p_base))`` (damped least squares).

``J`` is a leg's body-frame foot Jacobian (3 × 3, :meth:`~vrpc.control.legs.LegGeometry.
feet_motion`), ``R`` the trunk's rotation (world ← body). The controller calls these 500 times a
second for four legs; on 3-vectors plain floats are several times faster than numpy, and the
formulas are the ones above, written out.
"""

from __future__ import annotations

from collections.abc import Sequence

Vec3 = tuple[float, float, float]
Mat3 = list[list[float]]
"""A 3 × 3 matrix as nested lists, row-major (``ndarray.tolist()``)."""


def stance_torque(force: Sequence[float], rot: Mat3, jac: Mat3) -> Vec3:
    """``τ = −Jᵀ Rᵀ f`` [N·m] for the world-frame ground force ``f`` [N] on a stance foot."""
    fx, fy, fz = force
    # b = Rᵀ f (the force in the body frame)
    bx = rot[0][0] * fx + rot[1][0] * fy + rot[2][0] * fz
    by = rot[0][1] * fx + rot[1][1] * fy + rot[2][1] * fz
    bz = rot[0][2] * fx + rot[1][2] * fy + rot[2][2] * fz
    j0, j1, j2 = jac
    return (
        -(j0[0] * bx + j1[0] * by + j2[0] * bz),
        -(j0[1] * bx + j1[1] * by + j2[1] * bz),
        -(j0[2] * bx + j1[2] * by + j2[2] * bz),
    )


def swing_torque(
    p_des: Vec3,
    v_des: Vec3,
    foot: Vec3,
    foot_vel: Vec3,
    base: Vec3,
    base_vel: Vec3,
    omega: Vec3,
    rot: Mat3,
    jac: Mat3,
    qd: Vec3,
    gains: tuple[float, float, float, float],
) -> Vec3:
    """Torque [N·m] of a swing leg tracking ``(p_des, v_des)`` (world, [m], [m/s]).

    Args:
        p_des: Desired foot position, world [m].
        v_des: Desired foot velocity, world [m/s].
        foot: Foot position now, world [m].
        foot_vel: Foot velocity now, world [m/s].
        base: Trunk position [m].
        base_vel: Trunk velocity, world [m/s].
        omega: Trunk angular velocity, world [rad/s].
        rot: Trunk rotation, world ← body.
        jac: The leg's body-frame foot Jacobian [m/rad].
        qd: The leg's joint velocities [rad/s].
        gains: ``(kp [N/m], kd [N·s/m], joint damping [N·m·s/rad], λ [m²/rad²])``.
    """
    kp, kd, kj, lam = gains
    r0, r1, r2 = rot
    j0, j1, j2 = jac
    # Cartesian PD force, world, then in the body frame
    fx = kp * (p_des[0] - foot[0]) + kd * (v_des[0] - foot_vel[0])
    fy = kp * (p_des[1] - foot[1]) + kd * (v_des[1] - foot_vel[1])
    fz = kp * (p_des[2] - foot[2]) + kd * (v_des[2] - foot_vel[2])
    bx = r0[0] * fx + r1[0] * fy + r2[0] * fz
    by = r0[1] * fx + r1[1] * fy + r2[1] * fz
    bz = r0[2] * fx + r1[2] * fy + r2[2] * fz
    # the path's velocity relative to the hip, in the body frame: Rᵀ (v_des − v − ω × rel)
    ex, ey, ez = p_des[0] - base[0], p_des[1] - base[1], p_des[2] - base[2]
    ox, oy, oz = omega
    wx = v_des[0] - base_vel[0] - (oy * ez - oz * ey)
    wy = v_des[1] - base_vel[1] - (oz * ex - ox * ez)
    wz = v_des[2] - base_vel[2] - (ox * ey - oy * ex)
    ux = r0[0] * wx + r1[0] * wy + r2[0] * wz
    uy = r0[1] * wx + r1[1] * wy + r2[1] * wz
    uz = r0[2] * wx + r1[2] * wy + r2[2] * wz
    # damped least squares: (JᵀJ + λI) q̇ = Jᵀ u, a symmetric 3 × 3 system
    a00 = j0[0] * j0[0] + j1[0] * j1[0] + j2[0] * j2[0] + lam
    a01 = j0[0] * j0[1] + j1[0] * j1[1] + j2[0] * j2[1]
    a02 = j0[0] * j0[2] + j1[0] * j1[2] + j2[0] * j2[2]
    a11 = j0[1] * j0[1] + j1[1] * j1[1] + j2[1] * j2[1] + lam
    a12 = j0[1] * j0[2] + j1[1] * j1[2] + j2[1] * j2[2]
    a22 = j0[2] * j0[2] + j1[2] * j1[2] + j2[2] * j2[2] + lam
    c0 = j0[0] * ux + j1[0] * uy + j2[0] * uz
    c1 = j0[1] * ux + j1[1] * uy + j2[1] * uz
    c2 = j0[2] * ux + j1[2] * uy + j2[2] * uz
    q0, q1, q2 = solve_sym3(a00, a01, a02, a11, a12, a22, c0, c1, c2)
    return (
        j0[0] * bx + j1[0] * by + j2[0] * bz + kj * (q0 - qd[0]),
        j0[1] * bx + j1[1] * by + j2[1] * bz + kj * (q1 - qd[1]),
        j0[2] * bx + j1[2] * by + j2[2] * bz + kj * (q2 - qd[2]),
    )


def solve_sym3(
    a00: float, a01: float, a02: float, a11: float, a12: float, a22: float,
    b0: float, b1: float, b2: float,
) -> Vec3:
    """``x`` with ``A x = b`` for a symmetric positive definite 3 × 3 ``A`` (by Cholesky)."""
    l00 = a00**0.5
    l10 = a01 / l00
    l20 = a02 / l00
    l11 = (a11 - l10 * l10) ** 0.5
    l21 = (a12 - l20 * l10) / l11
    l22 = (a22 - l20 * l20 - l21 * l21) ** 0.5
    y0 = b0 / l00
    y1 = (b1 - l10 * y0) / l11
    y2 = (b2 - l20 * y0 - l21 * y1) / l22
    x2 = y2 / l22
    x1 = (y1 - l21 * x2) / l11
    x0 = (y0 - l10 * x1 - l20 * x2) / l00
    return x0, x1, x2


__all__ = ["solve_sym3", "stance_torque", "swing_torque"]
