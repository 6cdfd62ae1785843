"""Where each foot lands next: the footholds of the current swings and of each leg's next one.

Each leg's foothold is :func:`~vrpc.control.swing.raibert_foothold` under the hip's thigh
(the abduction offset included), at the leg's next touchdown: the remaining stance and the
coming swing for a stance leg, the rest of the swing for a swinging one. It is moved off step
edges (:func:`~vrpc.control.swing.safe_foothold`) and put on the believed terrain (the foot
sphere's centre, ``foot_radius_m`` above it). While a gait switch is pending the feet land where
the next gait's stance wants them. A swing, once started, lands on the tread it was lifted for:
when the wanted foothold moves to another tread mid-swing (the command ramping up as the robot
walks on from a standstill on a flight), the foot keeps its last target, and the change waits
for the leg's next swing.
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import LegGeometry
from vrpc.control.planner import RobotState
from vrpc.control.scheduler import GaitScheduler
from vrpc.control.swing import HeightMap, SwingConfig, raibert_foothold, safe_foothold

FArray = NDArray[np.float64]


def plan_footholds(
    st: RobotState,
    scheduler: GaitScheduler,
    legs: LegGeometry,
    command: FArray,
    height_m: float,
    terrain: HeightMap,
    swing: SwingConfig,
    previous: FArray | None = None,
) -> FArray:
    """Footholds, world frame (4, 3) [m], order ``LF, LH, RH, RF``.

    Args:
        st: The trunk's state (the estimate, or the truth on ``state="true"``).
        scheduler: The gait clock (its gait, a pending switch, each leg's phase).
        legs: The legs' geometry.
        command: The body-frame command ``(vx [m/s], vy [m/s], wz [rad/s])`` being tracked.
        height_m: The trunk's height above the ground [m].
        terrain: The ground the robot believes in.
        swing: Swing settings (largest offset, edge margin, tread hysteresis).
        previous: The last footholds (4, 3) [m]: a swinging foot lands on its target's tread,
            at the safe point there within 0.1 m of the wanted one, or where it last aimed if
            there is none (a started swing never changes tread); a standing leg's next foothold
            stays on its tread near an edge unless another is ``swing.tread_hysteresis_m``
            nearer.
    """
    gait = scheduler.gait
    vx, vy, wz = (float(v) for v in command)
    yaw = float(st.rpy()[2])
    c, s = math.cos(yaw), math.sin(yaw)
    v_des = np.array([c * vx - s * vy, s * vx + c * vy, 0.0])
    r = st.base_rot
    v = st.base_vel.copy()  # the trunk's measured velocity
    out = np.empty((4, 3))
    pending = scheduler.pending
    stance_s = pending.stance_s if pending is not None else gait.stance_s
    contacts, phases = scheduler.contacts(), scheduler.leg_phases()
    for i in range(4):
        hip = st.base_pos + r @ (
            legs.hip(i) + np.array([0.0, legs.side(i) * legs.abad_offset_m, 0.0])
        )
        if contacts[i]:
            t_td = (1.0 - phases[i]) * gait.period_s
        else:
            t_td = scheduler.time_to_touchdown(i)
        xy = raibert_foothold(hip, st.base_pos, v, v_des, wz, t_td, stance_s, height_m,
                              swing.max_offset_m)
        prefer = (None if previous is None else
                  terrain(float(previous[i, 0]), float(previous[i, 1])))
        # a swing keeps to the tread it left for (its target's); a stance leg's next
        # foothold changes tread only where the other is tread_hysteresis_m nearer
        band = swing.tread_hysteresis_m if contacts[i] else 0.1
        xy = safe_foothold(xy, terrain, swing.edge_margin_m, 0.1, prefer_z=prefer,
                           hysteresis_m=band)
        z = terrain(float(xy[0]), float(xy[1]))
        if previous is not None and prefer is not None and not contacts[i] \
                and abs(z - prefer) > 0.01:
            # a started swing never changes tread: its path was lifted for that tread, and
            # late in the swing another one sends the foot through the riser between them
            out[i] = previous[i]
            continue
        out[i] = (xy[0], xy[1], z + legs.foot_radius_m)
    return out


__all__ = ["plan_footholds"]
