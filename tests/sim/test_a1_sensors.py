"""The A1's proprioceptive sensors and the stack that reads only them."""

import mujoco
import numpy as np
import pytest

from vrpc.control.estimate import EstimatorConfig, quat_to_matrix
from vrpc.errors import ControlError
from vrpc.robot import Twist
from vrpc.sim.a1 import A1Body
from vrpc.sim.a1.sensors import NO_NOISE, A1Sensors, SensorNoise
from vrpc.sim.a1.stack import StackConfig


def test_perfect_sensors_read_the_simulator_state():
    sim = A1Body()
    sim.act(Twist(0.3, 0.0, 0.0), "trot")
    sim.step(0.3)
    mujoco.mj_forward(sim.model, sim.data)
    imu, legs = A1Sensors(sim.model, noise=NO_NOISE).read(sim.data)
    st = sim.state()
    assert np.allclose(legs.q, st.q, atol=1e-12)
    assert np.allclose(legs.qd, st.qd, atol=1e-12)
    assert np.allclose(quat_to_matrix(imu.quat), st.base_rot, atol=1e-9)
    assert np.allclose(st.base_rot @ imu.gyro, st.base_omega, atol=1e-9)
    assert np.array_equal(legs.contact, st.contact)


def test_noise_is_seeded_and_biased():
    sim = A1Body()
    a = A1Sensors(sim.model, noise=SensorNoise(), seed=4)
    b = A1Sensors(sim.model, noise=SensorNoise(), seed=4)
    c = A1Sensors(sim.model, noise=SensorNoise(), seed=5)
    assert np.array_equal(a.gyro_bias, b.gyro_bias)
    assert not np.array_equal(a.gyro_bias, c.gyro_bias)
    ia, _ = a.read(sim.data)
    ib, _ = b.read(sim.data)
    assert np.array_equal(ia.gyro, ib.gyro)
    # at rest the mean gyro reading is its bias
    reads = np.array([a.read(sim.data)[0].gyro for _ in range(2000)])
    assert np.allclose(reads.mean(axis=0), a.gyro_bias, atol=3e-4)


def test_a1_trots_on_its_own_estimate_with_little_drift():
    sim = A1Body(stack=StackConfig(state="estimated", seed=1))
    sim.begin_calibration(1.0)
    sim.step(1.0)
    for _ in range(80):
        sim.act(Twist(0.5, 0.0, 0.0), "trot")
        sim.step(0.05)
    assert not any(e.kind == "fall" for e in sim.events)
    dist, per10, yaw_per_min = sim.drift()
    assert dist > 1.5
    assert per10 < 0.3  # under 3 % of the distance
    assert yaw_per_min < 6.0
    # the controller acted on the estimate, not the truth
    est, true = sim.controller_state(), sim.state()
    assert not np.array_equal(est.base_pos, true.base_pos)


def test_the_controller_acts_on_the_present_readings():
    # the encoders are read after the physics step's position stage, not one step stale
    sim = A1Body(stack=StackConfig(state="estimated", noise=NO_NOISE))
    seen = []
    compute = sim.controller.compute

    def spy(st):
        seen.append((st.t, st.q, st.qd, sim.state()))
        return compute(st)

    sim.controller.compute = spy
    sim.act(Twist(0.4, 0.0, 0.0), "trot")
    sim.step(0.4)
    t, q, qd, true = seen[-1]
    assert np.abs(true.qd).max() > 0.5  # the legs are moving
    assert t == true.t
    assert np.allclose(q, true.q, atol=1e-12) and np.allclose(qd, true.qd, atol=1e-12)


@pytest.mark.parametrize(("compliance", "low", "high"), [(None, 0.0, 6e-4), (0.0, 1e-3, 3e-3)])
def test_loaded_feet_sink_into_the_ground(compliance, low, high):
    # standing, each foot carries ~30 N and sinks ~1.5 mm into MuJoCo's soft contact: with the
    # pads' force the estimate reads the trunk's height, without it that much too high
    est_cfg = EstimatorConfig() if compliance is None else EstimatorConfig(
        foot_compliance_m_per_n=compliance)
    sim = A1Body(stack=StackConfig(state="estimated", noise=NO_NOISE, estimator=est_cfg))
    sim.begin_calibration(1.5)
    sim.step(1.5)
    err = abs(float(sim.controller_state().base_pos[2] - sim.state().base_pos[2]))
    assert low <= err < high


def test_trotting_on_the_estimate_keeps_its_tilt_unbiased():
    sim = A1Body(stack=StackConfig(state="estimated", seed=2))
    sim.begin_calibration(1.0)
    sim.step(1.0)
    errs = []
    for k in range(60):
        sim.act(Twist(0.5, 0.0, 0.0), "trot")
        sim.step(0.05)
        if k >= 20:
            errs.append(sim.controller_state().rpy()[:2] - sim.state().rpy()[:2])
    # an accelerometer bias b tilts the estimate by (b_y / g, -b_x / g) (unobservable); beyond
    # that the mean roll and pitch errors stay under 0.15° (filtering the accelerometer and the
    # velocity's derivative with different lags left a 0.4-0.6° pitch bias, and the front feet
    # landed early)
    b = sim.proprio.sensors.accel_bias / 9.81
    assert np.abs(b).max() > 0.003  # this seed's bias is sizeable
    assert np.abs(np.mean(errs, axis=0) - (b[1], -b[0])).max() < 0.0025


def test_stack_names_are_checked():
    with pytest.raises(ControlError, match="planner"):
        StackConfig(planner="acados")  # type: ignore[arg-type]
    with pytest.raises(ControlError, match="state"):
        StackConfig(state="oracle")  # type: ignore[arg-type]
