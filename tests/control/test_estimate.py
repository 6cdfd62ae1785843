"""The state estimator: exact on perfect sensors, converging from a wrong start, small drift."""

import math

import numpy as np
import pytest

from vrpc.control.estimate import StateEstimator, exp_so3, quat_to_matrix
from vrpc.control.rotation import euler_zyx_to_matrix
from vrpc.robot import Twist
from vrpc.sim.a1 import A1Body
from vrpc.sim.a1.sensors import NO_NOISE, A1Sensors, SensorNoise
from vrpc.sim.a1.stack import StackConfig


def _run(sim, est, sens, seconds, cmd, gait="trot"):
    """Walk ``sim`` on true-state control and feed ``est``; return (t, est - truth) records."""
    rows = []
    orig = sim._tick

    def tick():
        orig()
        imu, legs = sens.read(sim.data)
        e = est.update(sim.time_s, imu, legs)
        tr = sim.state()
        rows.append(
            np.concatenate(
                [
                    [sim.time_s],
                    e.base_pos - tr.base_pos,
                    e.base_vel - tr.base_vel,
                    e.rpy()[:2] - tr.rpy()[:2],
                    tr.base_pos,
                ]
            )
        )

    sim._tick = tick
    for _ in range(round(seconds / 0.05)):
        sim.act(Twist(*cmd), gait)
        sim.step(0.05)
    return np.asarray(rows)


def test_quaternion_and_exponential_agree_with_euler_rotations():
    r = euler_zyx_to_matrix(np.array([0.1, -0.2, 2.5]))
    w = np.array([0.3, -0.1, 0.2])
    assert np.allclose(exp_so3(w) @ exp_so3(-w), np.eye(3))
    q = np.empty(4)
    import mujoco

    mujoco.mju_mat2Quat(q, r.reshape(9))
    assert np.allclose(quat_to_matrix(q), r, atol=1e-12)


def test_stepping_in_place_with_perfect_sensors_is_estimated_closely():
    sim = A1Body()
    sens = A1Sensors(sim.model, noise=NO_NOISE)
    est = StateEstimator(sim.params)
    imu, legs = sens.read(sim.data)
    est.reset(sim.time_s, sim.state().base_pos, imu, legs)
    err = _run(sim, est, sens, 1.0, (0.0, 0.0, 0.0))
    late = err[-250:]
    assert np.abs(late[:, 1:4]).max() < 0.01
    speed_err = np.abs(late[:, 4:7])
    assert speed_err.mean() < 0.01 and np.percentile(speed_err, 99) < 0.05
    assert np.abs(late[:, 7:9]).max() < 0.005  # roll, pitch within 0.3°


def test_gyro_bias_is_learnt_while_standing_still():
    noise = SensorNoise(gyro_bias=math.radians(0.5))
    sim = A1Body(stack=StackConfig(state="estimated", noise=noise, seed=3))
    bias = sim.proprio.sensors.gyro_bias
    assert np.linalg.norm(bias) > 0.005
    sim.begin_calibration(2.0)
    sim.step(2.0)
    assert np.linalg.norm(sim.proprio.estimator.gyro_bias - bias) < 0.1 * np.linalg.norm(bias)


def test_estimator_converges_from_a_wrong_initial_state():
    sim = A1Body()
    sens = A1Sensors(sim.model, noise=SensorNoise(), seed=1)
    est = StateEstimator(sim.params)
    imu, legs = sens.read(sim.data)
    tr = sim.state()
    wrong_rot = tr.base_rot @ exp_so3(np.array([0.12, -0.1, 0.0]))
    est.reset(
        sim.time_s,
        tr.base_pos + np.array([0.0, 0.0, 0.08]),
        imu,
        legs,
        base_rot=wrong_rot,
        base_vel=np.array([0.5, -0.3, 0.2]),
    )
    err = _run(sim, est, sens, 3.0, (0.4, 0.0, 0.0))
    start = err[0]
    assert abs(start[3]) > 0.05 and np.linalg.norm(start[4:7]) > 0.3
    assert np.abs(start[7:9]).max() > 0.08
    late = err[err[:, 0] > err[-1, 0] - 0.5]
    assert np.abs(late[:, 3]).max() < 0.02  # height
    assert np.abs(late[:, 4:7].mean(axis=0)).max() < 0.05  # velocity
    assert np.abs(late[:, 7:9]).max() < 0.02  # roll, pitch


@pytest.mark.parametrize(("gait", "cmd"), [("trot", (0.5, 0.0, 0.0)), ("walk", (0.2, 0.0, 0.0))])
def test_leg_odometry_drifts_little_on_flat_ground(gait, cmd):
    sim = A1Body(gait=gait)
    sens = A1Sensors(sim.model, noise=SensorNoise(), seed=2)
    est = StateEstimator(sim.params)
    imu, legs = sens.read(sim.data)
    est.reset(sim.time_s, sim.state().base_pos, imu, legs)
    err = _run(sim, est, sens, 6.0, cmd, gait)
    dist = float(np.sum(np.linalg.norm(np.diff(err[:, 9:11], axis=0), axis=1)))
    drift = float(np.linalg.norm(err[-1, 1:3]))
    assert dist > 0.6
    assert drift < 0.03 * dist
