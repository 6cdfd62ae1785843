"""The locomotion controller's values: its settings, modes, per-tick output and clamp warning.

:class:`LocomotionConfig` sets up :class:`~vrpc.control.locomotion.LocomotionController`
(planner, swing legs, recovery timings, fall thresholds); :data:`Mode` names its modes;
:class:`ControlOutput` is what one control tick gives back; :class:`CommandClampedWarning` is
warned when a velocity command is beyond the gait's limits.
"""

from __future__ import annotations

from dataclasses import dataclass, field
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.control.mpc.qp import MpcConfig
from vrpc.control.swing import SwingConfig
from vrpc.control.wbc import WbcReference

FArray = NDArray[np.float64]
Mode = Literal["passive", "stand_up", "locomotion", "lie_down", "lying", "fallen"]


class CommandClampedWarning(UserWarning):
    """A velocity command beyond the gait's limits was clamped."""


@dataclass(frozen=True)
class LocomotionConfig:
    """Controller settings.

    Attributes:
        mpc: Convex-MPC settings (used when no planner is passed in).
        swing: Swing-leg settings.
        mpc_period_s: Replanning period [s].
        accel_limit: Largest change rate of the commanded planar speed [m/s²].
        yaw_accel_limit: Largest change rate of the commanded yaw rate [rad/s²].
        joint_kp: Joint stiffness for standing up, lying down and holding [N·m/rad].
        joint_kd: Joint damping for those modes [N·m·s/rad].
        swing_joint_kd: Joint damping of swing legs about the joint velocity that moves the foot
            along its path [N·m·s/rad].
        stand_up_s: Duration of standing up [s].
        lie_down_s: Duration of lying down [s].
        fall_height_m: Trunk height above the ground under which the robot has fallen [m].
        fall_tilt_rad: Roll or pitch beyond which the robot has fallen [rad].
        fallen_wait_s: Time spent limp after a fall before lying down [s].
        recover: Stand up again after a fall.
        height_filter_s: Time constant of the trunk-height reference on uneven ground [s].
        uneven_m: Feet whose heights differ by more than this after a stand-up stand on uneven
            ground (a flight of stairs): the trunk is then moved over them
            (:func:`vrpc.control.stand.level_pose`) before walking [m].
        pitch_follow: Share of the ground's slope between the front and the hind hips that the
            trunk's pitch reference follows. At 0.5, on a 0.10/0.22 m flight, the legs at the low
            end reached 4 cm further down than on the flat and those at the high end 4 cm less;
            at 1.0 the reference tilts by the whole ``atan(rise / 0.36 m)`` at once as each pair
            of hips passes a riser. Both fell on the generator's steepest flights; 0.8 and 0.9
            did not (``benchmarks/flights.py``).
    """

    mpc: MpcConfig = field(default_factory=MpcConfig)
    swing: SwingConfig = field(default_factory=SwingConfig)
    mpc_period_s: float = 0.02
    accel_limit: float = 1.0
    yaw_accel_limit: float = 2.0
    joint_kp: float = 60.0
    joint_kd: float = 2.0
    swing_joint_kd: float = 0.8
    stand_up_s: float = 1.2
    lie_down_s: float = 1.0
    fall_height_m: float = 0.18
    fall_tilt_rad: float = 0.5
    fallen_wait_s: float = 0.5
    recover: bool = True
    height_filter_s: float = 0.15
    uneven_m: float = 0.02
    pitch_follow: float = 0.8


@dataclass(frozen=True, eq=False)
class ControlOutput:
    """One control tick's result.

    Attributes:
        tau: Joint torques (12,) [N·m], order ``LF, LH, RH, RF`` × (hip, thigh, calf).
        mode: The controller's mode.
        planned_contact: Scheduled contact of each leg (4,) (all true outside locomotion).
        foot_targets: Swing targets (or current positions of stance feet), world (4, 3) [m].
        reference: What a whole-body controller tracks (locomotion mode only), else ``None``.
        wbc_ms: Time of the whole-body QP this tick [ms], or ``None`` without one.
    """

    tau: FArray
    mode: Mode
    planned_contact: NDArray[np.bool_]
    foot_targets: FArray
    reference: WbcReference | None = None
    wbc_ms: float | None = None
