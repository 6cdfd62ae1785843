"""The stand-up's last stage on uneven ground (vrpc.control.stand)."""

import math

import numpy as np
import pytest

from vrpc.control.legs import A1_PARAMS
from vrpc.control.locomotion import LocomotionController
from vrpc.control.planner import RobotState
from vrpc.control.rotation import rot_y, rot_z
from vrpc.control.stand import level_pose, stand_from_here, uneven_under, weight_shares


def _square(x0: float = 0.0) -> np.ndarray:
    return np.array([[x0 + 0.18, 0.13, 0.02], [x0 - 0.18, 0.13, 0.02],
                     [x0 - 0.18, -0.13, 0.02], [x0 + 0.18, -0.13, 0.02]])


def test_weight_shares_follow_the_com():
    feet = _square()
    assert weight_shares(feet, np.zeros(3)) == pytest.approx([0.25] * 4)
    back = weight_shares(feet, np.array([-0.1, 0.0, 0.3]))  # over the hind feet
    assert back.sum() == pytest.approx(1.0)
    assert back[1] > back[0] and back[2] > back[3]
    d = feet[:, :2] - np.array([-0.1, 0.0])
    assert np.abs(back @ d).max() < 1e-9  # no moment about the CoM
    out = weight_shares(feet, np.array([-0.5, 0.0, 0.3]))  # behind the feet: clipped
    assert out.min() >= 0.0 and out.sum() == pytest.approx(1.0)


def test_level_pose_keeps_the_feet_and_centres_the_trunk_over_them():
    # feet on two treads of a flight (front 0.094 m higher), trunk pitched with it, yawed
    yaw = 0.4
    r0 = rot_z(yaw)
    feet = np.array([[0.17, 0.13, 0.0], [-0.16, 0.13, 0.0], [-0.16, -0.13, 0.0],
                     [0.17, -0.13, 0.0]])
    feet = (r0 @ feet.T).T + np.array([2.0, 1.0, 0.0])
    feet[[0, 3], 2] = 0.094 * 2 + 0.02
    feet[[1, 2], 2] = 0.094 + 0.02
    q = level_pose(A1_PARAMS, r0 @ rot_y(-0.33), feet, pitch_follow=0.7)
    assert q is not None
    legs = A1_PARAMS.legs
    pitch = -0.7 * math.atan2(0.094, 2 * abs(legs.hip_offsets[0][0]))
    r = rot_z(yaw) @ rot_y(pitch)
    # where the trunk is, given the angles and the first foot: the others must match
    pb = np.array([legs.foot_in_body(q[3 * i: 3 * i + 3], i) for i in range(4)])
    base = feet[0] - r @ pb[0]
    assert np.abs(base + (r @ pb.T).T - feet).max() < 1e-6
    com = base + r @ np.asarray(A1_PARAMS.com_offset_m)
    assert np.allclose(com[:2], feet[:, :2].mean(axis=0), atol=1e-6)
    assert base[2] - (feet[:, 2].mean() - legs.foot_radius_m) == pytest.approx(
        A1_PARAMS.stand_height_m)


def test_level_pose_out_of_reach_is_none():
    feet = _square()
    feet[0, :2] += 0.6
    assert level_pose(A1_PARAMS, np.eye(3), feet, 0.8) is None


def test_stand_from_here_only_upright_on_uneven_ground():
    down = np.array([True, True, True, False])
    assert stand_from_here(np.array([0.1, -0.2, 1.0]), down, True, 0.5)
    assert not stand_from_here(np.array([0.1, -0.2, 1.0]), down, False, 0.5)
    assert not stand_from_here(np.array([0.7, -0.2, 1.0]), down, True, 0.5)
    assert not stand_from_here(np.zeros(3), np.array([True, False, True, False]), True, 0.5)


def test_uneven_under():
    feet = _square()
    assert not uneven_under(lambda x, y: 0.0, feet, 0.02)
    assert uneven_under(lambda x, y: 0.09 if x > 0 else 0.0, feet, 0.02)


def _state_at(z: float) -> RobotState:
    return RobotState(0.0, np.array([0.0, 0.0, z]), np.eye(3), np.zeros(3), np.zeros(3),
                      np.tile(np.asarray(A1_PARAMS.q_stand), 4), np.zeros(12),
                      np.ones(4, dtype=bool))


@pytest.mark.parametrize(("z", "fallen"), [(0.30, False), (0.12, True)])
def test_standing_beside_a_ledge_is_no_fall(z, fallen):
    # a ledge 0.33 m high (the open side of a flight) under the left hips (y = 0.047), the
    # left feet (y = 0.131) down on the floor beside it: the ground under the hips alone puts
    # the trunk 0.135 m above its ground and read a fall each time the robot stood up there
    def ledge(x: float, y: float) -> float:
        return 0.33 if 0.02 < y < 0.1 else 0.0

    ctl = LocomotionController(A1_PARAMS, terrain=ledge)
    ctl.compute(_state_at(z))
    assert (ctl.mode == "fallen") == fallen
    assert any(e.kind == "fall" for e in ctl.events) == fallen
