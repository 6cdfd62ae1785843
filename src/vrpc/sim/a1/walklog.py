"""The A1 body's per-physics-step walk records (kept while ``A1Body.recording`` is on)."""

from __future__ import annotations

from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vrpc.control.planner import RobotState
from vrpc.control.rotation import matrix_to_euler_zyx

FArray = NDArray[np.float64]


@dataclass
class WalkLog:
    """Per-physics-step records kept while :attr:`A1Body.recording` is on.

    Attributes:
        t: Time [s].
        contact: Measured foot contacts, ``LF, LH, RH, RF``.
        planned: Scheduled contacts.
        velocity: Body-frame ``(vx, vy, wz)`` [m/s, m/s, rad/s].
        command: Commanded ``(vx, vy, wz)`` after clamping.
        position: Trunk ``(x, y, z)`` [m].
        rpy: Trunk roll, pitch, yaw [rad].
        gait: Gait name in use.
    """

    t: list[float] = field(default_factory=list)
    contact: list[NDArray[np.bool_]] = field(default_factory=list)
    planned: list[NDArray[np.bool_]] = field(default_factory=list)
    velocity: list[FArray] = field(default_factory=list)
    command: list[tuple[float, float, float]] = field(default_factory=list)
    position: list[FArray] = field(default_factory=list)
    rpy: list[FArray] = field(default_factory=list)
    gait: list[str] = field(default_factory=list)

    def add(self, st: RobotState, planned: NDArray[np.bool_],
            command: tuple[float, float, float], gait: str) -> None:
        """Record one physics step of the true state ``st``."""
        self.t.append(st.t)
        self.contact.append(st.contact)
        self.planned.append(planned)
        vb = st.base_rot.T @ st.base_vel
        self.velocity.append(np.array([vb[0], vb[1], st.base_omega[2]]))
        self.command.append(command)
        self.position.append(st.base_pos)
        self.rpy.append(matrix_to_euler_zyx(st.base_rot))
        self.gait.append(gait)


__all__ = ["WalkLog"]
