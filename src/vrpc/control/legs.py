"""Leg kinematics of a three-joint quadruped leg (hip abduction, hip pitch, knee) and robot numbers.

Each leg has an abduction joint about the body x axis at the hip, then a lateral offset to the
thigh, a hip-pitch joint and a knee joint, both about y. In the leg's hip frame (axes of the body,
origin at the abduction axis), with ``q = (q1, q2, q3)``, ``l_off`` the signed lateral offset,
``l1``, ``l2`` the thigh and calf lengths:

    p = Rx(q1) · (−l1 sin q2 − l2 sin(q2 + q3),  l_off,  −l1 cos q2 − l2 cos(q2 + q3))

The A1 numbers are Unitree's published ``a1_description`` URDF (unitree_ros): hips at
(±0.1805, ±0.047, 0) m from the trunk origin, 0.0838 m thigh offset, 0.2 m thigh and calf,
0.02 m foot spheres, 33.5 N·m motor torque limits, joint ranges hip ±0.802851 rad,
thigh −1.0472…4.18879 rad, calf −2.69653…−0.916298 rad.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from numpy.typing import NDArray

from vrpc.control.gait import LEGS
from vrpc.errors import ControlError

Vec3 = tuple[float, float, float]
Mat3 = tuple[Vec3, Vec3, Vec3]


@dataclass(frozen=True)
class LegGeometry:
    """Geometry and limits of the four legs.

    Attributes:
        hip_offsets: Abduction-axis origin of each leg in the body frame [m],
            order ``LF, LH, RH, RF``.
        abad_offset_m: Unsigned lateral offset from the abduction axis to the thigh [m]
            (positive to the left for left legs, to the right for right legs).
        thigh_m: Thigh length [m].
        calf_m: Calf length (knee to foot centre) [m].
        foot_radius_m: Radius of the foot sphere [m].
        q_min: Lower joint limits (hip, thigh, calf) [rad].
        q_max: Upper joint limits [rad].
        torque_limit: Motor torque limits (hip, thigh, calf) [N·m].
    """

    hip_offsets: tuple[Vec3, Vec3, Vec3, Vec3] = (
        (0.1805, 0.047, 0.0),
        (-0.1805, 0.047, 0.0),
        (-0.1805, -0.047, 0.0),
        (0.1805, -0.047, 0.0),
    )
    abad_offset_m: float = 0.0838
    thigh_m: float = 0.2
    calf_m: float = 0.2
    foot_radius_m: float = 0.02
    q_min: Vec3 = (-0.802851, -1.0472, -2.69653)
    q_max: Vec3 = (0.802851, 4.18879, -0.916298)
    torque_limit: Vec3 = (33.5, 33.5, 33.5)
    _memo: list[Any] = field(default_factory=list, init=False, repr=False, compare=False)

    def side(self, leg: int) -> float:
        """+1 for a left leg, −1 for a right leg."""
        return 1.0 if self.hip_offsets[leg][1] > 0.0 else -1.0

    def hip(self, leg: int) -> NDArray[np.float64]:
        """The abduction-axis origin of ``leg`` in the body frame [m]."""
        return np.asarray(self.hip_offsets[leg], dtype=float)

    def foot_in_hip(self, q: NDArray[np.float64], leg: int) -> NDArray[np.float64]:
        """Foot-centre position in the hip frame for joint angles ``q`` (3,) [m]."""
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        l1, l2, lo = self.thigh_m, self.calf_m, self.side(leg) * self.abad_offset_m
        x = -l1 * math.sin(q2) - l2 * math.sin(q2 + q3)
        z = -l1 * math.cos(q2) - l2 * math.cos(q2 + q3)
        c, s = math.cos(q1), math.sin(q1)
        return np.array([x, lo * c - z * s, lo * s + z * c])

    def foot_in_body(self, q: NDArray[np.float64], leg: int) -> NDArray[np.float64]:
        """Foot-centre position in the body frame [m]."""
        return self.hip(leg) + self.foot_in_hip(q, leg)

    def jacobian(self, q: NDArray[np.float64], leg: int) -> NDArray[np.float64]:
        """∂(foot position in the body frame)/∂q, shape (3, 3) [m/rad]."""
        q1, q2, q3 = float(q[0]), float(q[1]), float(q[2])
        l1, l2, lo = self.thigh_m, self.calf_m, self.side(leg) * self.abad_offset_m
        s2, c2 = math.sin(q2), math.cos(q2)
        s23, c23 = math.sin(q2 + q3), math.cos(q2 + q3)
        z = -l1 * c2 - l2 * c23
        c, s = math.cos(q1), math.sin(q1)
        dx2, dz2 = -l1 * c2 - l2 * c23, l1 * s2 + l2 * s23
        dx3, dz3 = -l2 * c23, l2 * s23
        return np.array(
            [
                [0.0, dx2, dx3],
                [-lo * s - z * c, -dz2 * s, -dz3 * s],
                [lo * c - z * s, dz2 * c, dz3 * c],
            ]
        )

    def all_feet(self, q: NDArray[np.float64]) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """All four feet at once: body-frame positions (4, 3) [m] and Jacobians (4, 3, 3).

        The same formulas as :meth:`foot_in_body` and :meth:`jacobian`, vectorised over legs.
        """
        qq = np.asarray(q, dtype=float).reshape(4, 3)
        q1, q2, q3 = qq[:, 0], qq[:, 1], qq[:, 2]
        l1, l2 = self.thigh_m, self.calf_m
        lo = np.array([self.side(i) for i in range(4)]) * self.abad_offset_m
        s2, c2 = np.sin(q2), np.cos(q2)
        s23, c23 = np.sin(q2 + q3), np.cos(q2 + q3)
        x = -l1 * s2 - l2 * s23
        z = -l1 * c2 - l2 * c23
        c, s = np.cos(q1), np.sin(q1)
        pos = np.stack([x, lo * c - z * s, lo * s + z * c], axis=1)
        pos += np.asarray(self.hip_offsets, dtype=float)
        dx2, dz2 = -l1 * c2 - l2 * c23, l1 * s2 + l2 * s23
        dx3, dz3 = -l2 * c23, l2 * s23
        jac = np.zeros((4, 3, 3))
        jac[:, 0, 1], jac[:, 0, 2] = dx2, dx3
        jac[:, 1, 0], jac[:, 1, 1], jac[:, 1, 2] = -lo * s - z * c, -dz2 * s, -dz3 * s
        jac[:, 2, 0], jac[:, 2, 1], jac[:, 2, 2] = lo * c - z * s, dz2 * c, dz3 * c
        return pos, jac

    def feet_motion(
        self, q: NDArray[np.float64], qd: NDArray[np.float64], jacobians: bool = False
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
        """All four feet at once, on plain floats: positions, velocities, Jacobians.

        Returns body-frame positions (4, 3) [m], velocities ``J q̇`` (4, 3) [m/s] and, if asked,
        the Jacobians (4, 3, 3) [m/rad] (else ``None``). The formulas of :meth:`all_feet`; the
        controller and the state estimator call this every physics step, and for 4 legs plain
        floats are several times faster than numpy on 4-vectors. The last answer is kept: the
        estimator and the controller ask for the same encoder reading in each tick, and get the
        same (read-only) arrays.
        """
        qa, qda = np.asarray(q, dtype=float), np.asarray(qd, dtype=float)
        key = qa.tobytes() + qda.tobytes()
        memo = self._memo
        if memo and memo[0] == key and (memo[1][2] is not None or not jacobians):
            got: tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]
            got = memo[1]
            return got if jacobians else (got[0], got[1], None)
        out = self._feet_motion(qa.tolist(), qda.tolist(), jacobians)
        for a in out:
            if a is not None:
                a.flags.writeable = False
        memo[:] = [key, out]
        return out

    def _feet_motion(
        self, qs: list[float], qds: list[float], jacobians: bool
    ) -> tuple[NDArray[np.float64], NDArray[np.float64], NDArray[np.float64] | None]:
        l1, l2, lo0 = self.thigh_m, self.calf_m, self.abad_offset_m
        pos: list[list[float]] = []
        vel: list[list[float]] = []
        jac: list[list[list[float]]] = []
        sin, cos = math.sin, math.cos
        for i in range(4):
            hx, hy, hz = self.hip_offsets[i]
            lo = lo0 if hy > 0.0 else -lo0
            q1, q2, q3 = qs[3 * i : 3 * i + 3]
            w1, w2, w3 = qds[3 * i : 3 * i + 3]
            s2, c2, s23, c23 = sin(q2), cos(q2), sin(q2 + q3), cos(q2 + q3)
            x = -l1 * s2 - l2 * s23
            z = -l1 * c2 - l2 * c23
            c, s = cos(q1), sin(q1)
            pos.append([x + hx, lo * c - z * s + hy, lo * s + z * c + hz])
            dz2, dz3 = l1 * s2 + l2 * s23, l2 * s23  # ∂(−z)/∂q₂, ∂(−z)/∂q₃
            j10, j20 = -lo * s - z * c, lo * c - z * s
            u = dz2 * w2 + dz3 * w3
            vel.append([z * w2 - l2 * c23 * w3, j10 * w1 - s * u, j20 * w1 + c * u])
            if jacobians:
                jac.append([[0.0, z, -l2 * c23], [j10, -dz2 * s, -dz3 * s],
                            [j20, dz2 * c, dz3 * c]])
        return np.array(pos), np.array(vel), np.array(jac) if jacobians else None

    def inverse_kinematics(self, p_body: NDArray[np.float64], leg: int) -> NDArray[np.float64]:
        """Joint angles (knee bent backwards, ``q3 < 0``) that put the foot at ``p_body`` [rad].

        Raises:
            ControlError: The point is out of the leg's reach.
        """
        p = np.asarray(p_body, dtype=float) - self.hip(leg)
        l1, l2, lo = self.thigh_m, self.calf_m, self.side(leg) * self.abad_offset_m
        r2 = p[1] ** 2 + p[2] ** 2
        if r2 < lo**2:
            raise ControlError(f"foot target {p_body} is inside the {LEGS[leg]} hip offset")
        zs = -math.sqrt(r2 - lo**2)
        q1 = math.atan2(p[2], p[1]) - math.atan2(zs, lo)
        q1 = (q1 + math.pi) % (2.0 * math.pi) - math.pi
        x = float(p[0])
        d = (x * x + zs * zs - l1 * l1 - l2 * l2) / (2.0 * l1 * l2)
        if d > 1.0 + 1e-9 or d < -1.0 - 1e-9:
            raise ControlError(f"foot target {p_body} is out of the {LEGS[leg]} leg's reach")
        q3 = -math.acos(min(1.0, max(-1.0, d)))
        a, b = l1 + l2 * math.cos(q3), l2 * math.sin(q3)
        s2 = a * (-x) - b * (-zs)
        c2 = b * (-x) + a * (-zs)
        q2 = math.atan2(s2, c2)
        return np.array([q1, q2, q3])


def _default_inertia() -> Mat3:
    # Composite inertia about the whole robot's CoM of vrpc's A1 MJCF in its standing pose
    # (computed with MuJoCo from the URDF link inertias; see vrpc.sim.a1.model.robot_params).
    return ((0.153, 0.0, -0.011), (0.0, 0.389, 0.0), (-0.011, 0.0, 0.409))


@dataclass(frozen=True)
class RobotParams:
    """What the controller knows about the body.

    Attributes:
        mass_kg: Total mass [kg] (A1 URDF: trunk 4.713 + 4 × (0.696 + 1.013 + 0.166 + 0.06)).
        inertia: Composite rotational inertia about the CoM in the body frame [kg·m²].
        com_offset_m: CoM position in the body frame [m].
        legs: Leg geometry.
        stand_height_m: Nominal trunk height above the ground while walking [m].
        q_stand: Joint angles (hip, thigh, calf) of the standing pose [rad].
        q_lie: Joint angles of the folded, lying pose [rad].
    """

    mass_kg: float = 12.453
    inertia: Mat3 = field(default_factory=_default_inertia)
    com_offset_m: Vec3 = (-0.0056, 0.0008, -0.0218)
    legs: LegGeometry = field(default_factory=LegGeometry)
    stand_height_m: float = 0.28
    q_stand: Vec3 = (0.0, 0.8, -1.6)
    q_lie: Vec3 = (0.0, 1.2, -2.65)

    def inertia_matrix(self) -> NDArray[np.float64]:
        """The inertia as a 3×3 array [kg·m²]."""
        return np.asarray(self.inertia, dtype=float)


def stand_feedforward(
    params: RobotParams, q: NDArray[np.float64], base_rot: NDArray[np.float64]
) -> NDArray[np.float64]:
    """Each leg's share of the weight as joint torques, ``τ = −Jᵀ Rᵀ (0, 0, m g / 4)`` [N·m]."""
    tau = np.zeros(12)
    f = np.array([0.0, 0.0, params.mass_kg * 9.81 / 4.0])
    for i in range(4):
        j = params.legs.jacobian(q[3 * i : 3 * i + 3], i)
        tau[3 * i : 3 * i + 3] = -j.T @ (base_rot.T @ f)
    return tau


A1_PARAMS = RobotParams()
"""Unitree A1 numbers (see the module docstring for the source)."""

__all__ = ["A1_PARAMS", "LegGeometry", "RobotParams", "stand_feedforward"]
