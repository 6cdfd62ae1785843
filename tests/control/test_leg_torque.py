"""The float leg torques against their matrix formulas, and the kept feet kinematics."""

from __future__ import annotations

import numpy as np
import pytest

from vrpc.control.leg_torque import solve_sym3, stance_torque, swing_torque
from vrpc.control.legs import LegGeometry
from vrpc.control.rotation import exp_so3


def t(a: np.ndarray) -> tuple[float, float, float]:
    """A 3-vector as floats."""
    x, y, z = a.tolist()
    return x, y, z


def _setup(seed: int) -> tuple[np.ndarray, ...]:
    rng = np.random.default_rng(seed)
    rot = exp_so3(rng.normal(0.0, 0.5, 3))
    q = rng.normal(0.0, 0.6, 12) + np.tile([0.0, 0.8, -1.6], 4)
    qd = rng.normal(0.0, 2.0, 12)
    return rot, q, qd, rng.normal(0.0, 1.0, (8, 3))


@pytest.mark.parametrize("seed", range(5))
def test_stance_torque_is_minus_j_transpose_r_transpose_f(seed: int) -> None:
    rot, q, _, vecs = _setup(seed)
    jac = LegGeometry().jacobian(q[3:6], 1)
    f = 40.0 * vecs[0]
    want = -jac.T @ (rot.T @ f)
    got = stance_torque(t(f), rot.tolist(), jac.tolist())
    np.testing.assert_allclose(got, want, rtol=1e-12, atol=1e-12)


@pytest.mark.parametrize("seed", range(5))
def test_swing_torque_is_the_cartesian_pd_and_the_damped_joint_velocity(seed: int) -> None:
    rot, q, qd, v = _setup(seed)
    jac = LegGeometry().jacobian(q[6:9], 2)
    p_des, v_des, foot, foot_vel, base, base_vel, omega = v[0], v[1], v[2], v[3], v[4], v[5], v[6]
    kp, kd, kj, lam = 600.0, 15.0, 0.8, 1e-4
    force = kp * (p_des - foot) + kd * (v_des - foot_vel)
    v_rel = rot.T @ (v_des - base_vel - np.cross(omega, p_des - base))
    qd_des = np.linalg.solve(jac.T @ jac + lam * np.eye(3), jac.T @ v_rel)
    want = jac.T @ (rot.T @ force) + kj * (qd_des - qd[6:9])
    got = swing_torque(t(p_des), t(v_des), t(foot), t(foot_vel), t(base), t(base_vel), t(omega),
                       rot.tolist(), jac.tolist(), t(qd[6:9]), (kp, kd, kj, lam))
    np.testing.assert_allclose(got, want, rtol=1e-9, atol=1e-9)


def test_solve_sym3_solves_a_symmetric_positive_definite_system() -> None:
    rng = np.random.default_rng(3)
    m = rng.normal(size=(3, 3))
    a = m @ m.T + 0.1 * np.eye(3)
    b = rng.normal(size=3)
    x = solve_sym3(a[0, 0], a[0, 1], a[0, 2], a[1, 1], a[1, 2], a[2, 2], *b.tolist())
    np.testing.assert_allclose(a @ np.array(x), b, atol=1e-12)


def test_the_kept_feet_kinematics_follow_a_new_reading_and_are_read_only() -> None:
    legs = LegGeometry()
    _, q, qd, _ = _setup(7)
    pos, _, jac = legs.feet_motion(q, qd, jacobians=True)
    assert jac is not None and not pos.flags.writeable
    again = legs.feet_motion(q.copy(), qd.copy())  # the same reading: the same arrays
    assert again[0] is pos and again[2] is None
    q2 = q.copy()
    q2[4] += 0.1  # a new reading is computed anew
    pos2, _, jac2 = legs.feet_motion(q2, qd, jacobians=True)
    np.testing.assert_allclose(pos2[1], legs.foot_in_body(q2[3:6], 1), atol=1e-12)
    assert jac2 is not None
    np.testing.assert_allclose(jac2[1], legs.jacobian(q2[3:6], 1), atol=1e-12)
    np.testing.assert_array_equal(pos[0], pos2[0])
    with pytest.raises(ValueError):
        pos[0, 0] = 1.0
