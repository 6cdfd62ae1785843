import numpy as np
import pytest

from vrpc.control.legs import A1_PARAMS, LegGeometry
from vrpc.errors import ControlError


def test_jacobian_matches_finite_differences():
    legs = LegGeometry()
    rng = np.random.default_rng(0)
    for leg in range(4):
        for _ in range(5):
            q = rng.uniform([-0.5, 0.0, -2.4], [0.5, 1.5, -1.0])
            j = legs.jacobian(q, leg)
            fd = np.zeros((3, 3))
            h = 1e-6
            for k in range(3):
                dq = np.zeros(3)
                dq[k] = h
                fd[:, k] = (legs.foot_in_body(q + dq, leg) - legs.foot_in_body(q - dq, leg)) / (
                    2 * h
                )
            assert np.allclose(j, fd, atol=1e-7)


def test_inverse_kinematics_round_trip_and_reach():
    legs = LegGeometry()
    rng = np.random.default_rng(1)
    for leg in range(4):
        for _ in range(10):
            q = rng.uniform([-0.6, -0.2, -2.5], [0.6, 1.8, -0.95])
            p = legs.foot_in_body(q, leg)
            q2 = legs.inverse_kinematics(p, leg)
            assert np.allclose(legs.foot_in_body(q2, leg), p, atol=1e-9)
    with pytest.raises(ControlError, match="reach"):
        legs.inverse_kinematics(np.array([0.1805, 0.13, -0.9]), 0)


def test_standing_pose_height_and_mass():
    legs = A1_PARAMS.legs
    q = np.asarray(A1_PARAMS.q_stand)
    z = [legs.foot_in_body(q, i)[2] for i in range(4)]
    assert np.allclose(z, z[0])
    assert 0.25 < -z[0] < 0.3
    # A1 URDF: trunk 4.713 + 4 x (hip 0.696 + thigh 1.013 + calf 0.166 + foot 0.06)
    assert A1_PARAMS.mass_kg == pytest.approx(4.713 + 4 * (0.696 + 1.013 + 0.166 + 0.06), abs=1e-3)


def test_feet_motion_is_the_per_leg_kinematics():
    legs = LegGeometry()
    rng = np.random.default_rng(3)
    q = rng.uniform(-1.0, 1.0, 12)
    qd = rng.uniform(-4.0, 4.0, 12)
    pos, vel, jac = legs.feet_motion(q, qd, jacobians=True)
    assert jac is not None
    for i in range(4):
        qi, qdi = q[3 * i : 3 * i + 3], qd[3 * i : 3 * i + 3]
        assert np.allclose(pos[i], legs.foot_in_body(qi, i), atol=1e-12)
        assert np.allclose(jac[i], legs.jacobian(qi, i), atol=1e-12)
        assert np.allclose(vel[i], legs.jacobian(qi, i) @ qdi, atol=1e-12)
    assert legs.feet_motion(q, qd)[2] is None
