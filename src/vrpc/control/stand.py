"""The standing pose over the feet where they are: the last stage of a stand-up on uneven ground.

The joints' standing pose (:attr:`~vrpc.control.legs.RobotParams.q_stand`) puts the trunk where
the legs' angles say, level with the feet's plane. On a flight of stairs the feet stand on treads
of different heights, so after it the trunk is pitched with the flight and its centre of mass
lies behind the feet's centre (towards the lower treads), outside the support triangle of the
walk gait's first swing: the robot tips over backwards as it starts to walk. :func:`level_pose`
gives the joint angles that keep the feet where they are and put the trunk in the pose the
locomotion controller wants there: its centre of mass over the feet's centroid, its height
``stand_height_m`` above their mean ground, its pitch the share of the feet's slope that the
controller's own pitch reference follows (``LocomotionConfig.pitch_follow``) and level in
roll. While the joints move there, :func:`weight_feedforward` gives each leg the share of the
weight that it carries where the centre of mass is (the legs under it carry the most: an equal
share lets those legs sag and the trunk tip towards them).
"""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import LegGeometry, RobotParams
from vrpc.control.rotation import matrix_to_euler_zyx, rot_y, rot_z
from vrpc.control.swing import HeightMap
from vrpc.errors import ControlError

FArray = NDArray[np.float64]


def slope_pitch(front_m: float, hind_m: float, legs: LegGeometry, share: float) -> float:
    """Trunk pitch [rad] following ``share`` of the ground's slope between the hips.

    The slope rises from the hind ground ``hind_m`` to the front ground ``front_m`` [m] over the
    hips' spacing; positive pitch is nose down.
    """
    return -share * math.atan2(front_m - hind_m, 2.0 * abs(legs.hip_offsets[0][0]))


def level_pose(
    params: RobotParams, base_rot: FArray, feet: FArray, pitch_follow: float
) -> FArray | None:
    """Joint angles (12,) [rad] for the trunk's wanted pose over the feet ``feet``.

    Args:
        params: The robot.
        base_rot: The trunk's orientation now (its yaw is kept).
        feet: Foot (sphere centre) positions in the world (4, 3) [m], order ``LF, LH, RH, RF``.
        pitch_follow: Share of the feet's slope (front pair against hind pair) the trunk's
            pitch follows.

    Returns:
        The angles, or ``None`` where a foot is out of its leg's reach from that pose.
    """
    legs = params.legs
    ground = feet[:, 2] - legs.foot_radius_m
    front, hind = 0.5 * (ground[0] + ground[3]), 0.5 * (ground[1] + ground[2])
    pitch = slope_pitch(front, hind, legs, pitch_follow)
    yaw = float(matrix_to_euler_zyx(base_rot)[2])
    r = rot_z(yaw) @ rot_y(pitch)
    com = r @ np.asarray(params.com_offset_m, dtype=float)
    base = np.empty(3)
    base[:2] = feet[:, :2].mean(axis=0) - com[:2]
    base[2] = float(ground.mean()) + params.stand_height_m
    q = np.empty(12)
    try:
        for i in range(4):
            q[3 * i : 3 * i + 3] = legs.inverse_kinematics(r.T @ (feet[i] - base), i)
    except ControlError:
        return None
    return q


def uneven_under(terrain: HeightMap, feet: FArray, threshold_m: float) -> bool:
    """Whether the ground under the feet ``feet`` (4, 3) differs by more than ``threshold_m``."""
    hs = [terrain(float(p[0]), float(p[1])) for p in feet]
    return max(hs) - min(hs) > threshold_m


def stand_from_here(rpy: FArray, contact: NDArray[np.bool_], uneven: bool,
                    tilt_rad: float) -> bool:
    """After a fall: stand up where it is instead of lying down first.

    Folding the legs on a flight of stairs leaves the trunk lying across treads of different
    heights, from where the joints' stand-up tips it over; a robot still upright (roll and pitch
    within ``tilt_rad``) with three or more feet down on uneven ground stands up from there.
    """
    upright = abs(float(rpy[0])) < tilt_rad and abs(float(rpy[1])) < tilt_rad
    return bool(uneven and upright and int(np.count_nonzero(contact)) >= 3)


def weight_shares(feet: FArray, com: FArray) -> FArray:
    """The vertical loads (4,) that hold the weight with no moment about the CoM, summing to 1.

    The least-squares shares ``f`` with ``Σ f = 1`` and ``Σ f_i (p_i − c) = 0`` in the plane,
    negative ones clipped (the CoM outside the feet's polygon) and the rest renormalised.
    """
    d = feet[:, :2] - com[:2]
    a = np.vstack([np.ones(4), d[:, 0], d[:, 1]])
    f = a.T @ np.linalg.lstsq(a @ a.T, np.array([1.0, 0.0, 0.0]), rcond=None)[0]
    f = np.maximum(f, 0.0)
    total = float(f.sum())
    return f / total if total > 1e-9 else np.full(4, 0.25)


def weight_feedforward(params: RobotParams, q: FArray, base_pos: FArray, base_rot: FArray,
                       feet: FArray) -> FArray:
    """Joint torques (12,) [N·m] that push each foot down with its :func:`weight_shares` load."""
    com = base_pos + base_rot @ np.asarray(params.com_offset_m, dtype=float)
    shares = weight_shares(feet, com) * params.mass_kg * 9.81
    tau = np.zeros(12)
    for i in range(4):
        j = params.legs.jacobian(q[3 * i : 3 * i + 3], i)
        tau[3 * i : 3 * i + 3] = -j.T @ (base_rot.T @ np.array([0.0, 0.0, shares[i]]))
    return tau


__all__ = ["level_pose", "slope_pitch", "stand_from_here", "uneven_under", "weight_feedforward",
           "weight_shares"]
