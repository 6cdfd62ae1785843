"""The interface between the locomotion controller and a contact-force planner.

:class:`~vrpc.control.locomotion.LocomotionController` asks a :class:`ContactForcePlanner` for the
ground reaction forces of the stance legs over a horizon, given the measured state, the command
and the contact schedule. The convex MPC (:class:`vrpc.control.mpc.ConvexMpc`) is one; the
paper's centroidal NMPC (state: normalised centroidal momentum, base pose, joint positions;
input: contact forces and joint velocities) can be another: it receives the full
:class:`RobotState` (joint positions included) and may return joint-velocity references in
:attr:`ForcePlan.joint_velocities` for a whole-body controller to track.
"""

from __future__ import annotations

from dataclasses import dataclass
from typing import Protocol, runtime_checkable

import numpy as np
from numpy.typing import NDArray

from vrpc.control.gait import Gait
from vrpc.control.rotation import matrix_to_euler_zyx

FArray = NDArray[np.float64]


@dataclass(frozen=True, eq=False)
class RobotState:
    """The measured (or estimated) state of a legged body.

    Attributes:
        t: Time [s].
        base_pos: Trunk origin in the world [m].
        base_rot: Rotation world ← body (3, 3).
        base_vel: Linear velocity of the trunk origin, world frame [m/s].
        base_omega: Angular velocity, world frame [rad/s].
        q: Joint angles (12,) [rad], legs ``LF, LH, RH, RF``, joints hip, thigh, calf.
        qd: Joint velocities (12,) [rad/s].
        contact: Measured foot contact (4,).
    """

    t: float
    base_pos: FArray
    base_rot: FArray
    base_vel: FArray
    base_omega: FArray
    q: FArray
    qd: FArray
    contact: NDArray[np.bool_]

    def rpy(self) -> FArray:
        """ZYX Euler angles (roll, pitch, yaw) [rad]."""
        return matrix_to_euler_zyx(self.base_rot)

    def com(self, com_offset_body: FArray) -> FArray:
        """CoM position for a CoM at ``com_offset_body`` in the body frame [m]."""
        return self.base_pos + self.base_rot @ com_offset_body

    def com_vel(self, com_offset_body: FArray) -> FArray:
        """CoM velocity (rigid-body approximation) [m/s]."""
        w, r = self.base_omega, self.base_rot @ com_offset_body
        return self.base_vel + np.array(
            [w[1] * r[2] - w[2] * r[1], w[2] * r[0] - w[0] * r[2], w[0] * r[1] - w[1] * r[0]]
        )

    def body_velocity(self) -> FArray:
        """Trunk linear velocity in the body frame [m/s]."""
        return self.base_rot.T @ self.base_vel


@dataclass(frozen=True, eq=False)
class PlannerRequest:
    """Everything a contact-force planner is given at one replanning instant.

    Attributes:
        state: The measured state.
        command: Desired body-frame ``(vx, vy, wz)`` [m/s, m/s, rad/s].
        gait: The gait in use.
        contacts: Scheduled contacts for each planning step, shape (N, 4).
        dt_s: Planning step [s].
        feet: World position of each foot during each step (current foot for a stance leg, its
            planned foothold once a swinging leg lands), shape (N, 4, 3) [m].
        com_height_m: Desired CoM height in the world [m].
        pitch_ref: Desired trunk pitch [rad] (e.g. along a slope or flight of stairs).
    """

    state: RobotState
    command: tuple[float, float, float]
    gait: Gait
    contacts: NDArray[np.bool_]
    dt_s: float
    feet: FArray
    com_height_m: float
    pitch_ref: float = 0.0


class ForcePlan(Protocol):
    """Planned ground reaction forces."""

    @property
    def forces(self) -> FArray:
        """Forces on the robot at each foot, world frame, shape (N, 4, 3) [N]."""
        ...

    @property
    def t0(self) -> float:
        """Time of the first step [s]."""
        ...

    @property
    def total_ms(self) -> float:
        """Wall time the planner took for this plan [ms]."""
        ...

    @property
    def dt_s(self) -> float:
        """Step length [s]."""
        ...

    @property
    def joint_velocities(self) -> FArray | None:
        """Joint-velocity references (12,) [rad/s] from planners that plan them, else ``None``."""
        ...


@runtime_checkable
class ContactForcePlanner(Protocol):
    """Plans stance forces from a :class:`PlannerRequest` (convex MPC now, NMPC later)."""

    @property
    def failures(self) -> int:
        """Number of solves that failed and fell back to the previous plan."""
        ...

    @property
    def horizon(self) -> int:
        """Number of planning steps the request's schedule should cover."""
        ...

    @property
    def step_s(self) -> float:
        """Planning step [s]."""
        ...

    def plan(self, request: PlannerRequest) -> ForcePlan:
        """Plan the forces; never raises for a solver failure (falls back instead)."""
        ...


def forces_at(plan: ForcePlan, t: float) -> FArray:
    """The four legs' planned forces at ``t``, (4, 3) [N] (the step covering ``t``, clamped)."""
    n = plan.forces.shape[0]
    k = int((t - plan.t0) / plan.dt_s) if plan.dt_s > 0 else 0
    return np.asarray(plan.forces[min(max(k, 0), n - 1)], dtype=float)


def force_at(plan: ForcePlan, t: float, leg: int) -> FArray:
    """The planned force of ``leg`` at time ``t`` (see :func:`forces_at`) [N]."""
    return forces_at(plan, t)[leg]


__all__ = ["ContactForcePlanner", "ForcePlan", "PlannerRequest", "RobotState", "force_at",
           "forces_at"]
