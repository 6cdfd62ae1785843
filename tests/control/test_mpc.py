import numpy as np
import pytest

from vrpc.control.gait import TROT, WALK
from vrpc.control.legs import A1_PARAMS
from vrpc.control.mpc import (
    ConvexMpc,
    MpcConfig,
    MpcProblem,
    OsqpBackend,
    ProxsuiteBackend,
    available_backends,
    build_qp,
    continuous_matrices,
    discretize,
    make_backend,
    srb_dynamics,
)
from vrpc.control.mpc.qp import condense, condense_reference
from vrpc.control.planner import PlannerRequest, RobotState
from vrpc.control.rotation import euler_zyx_to_matrix
from vrpc.control.scheduler import GaitScheduler
from vrpc.errors import ControlError

M = A1_PARAMS.mass_kg
I_B = A1_PARAMS.inertia_matrix()
FEET = np.array(
    [[0.18, 0.13, -0.27], [-0.18, 0.13, -0.27], [-0.18, -0.13, -0.27], [0.18, -0.13, -0.27]]
)


def _jac(f, x, h=1e-6):
    cols = []
    for k in range(len(x)):
        d = np.zeros(len(x))
        d[k] = h
        cols.append((f(x + d) - f(x - d)) / (2 * h))
    return np.stack(cols, axis=1)


@pytest.mark.parametrize("yaw", [0.0, 0.8, -2.5])
def test_linear_model_is_the_jacobian_of_the_rigid_body_model(yaw):
    # At zero roll/pitch, zero angular velocity and zero net torque the convex model's
    # approximations are exact, so A_c and B_c must equal the Jacobians of the true dynamics.
    x = np.r_[0.0, 0.0, yaw, 0.3, -0.2, 0.27, 0.0, 0.0, 0.0, 0.4, 0.1, 0.0, 9.81]
    u = np.tile([0.0, 0.0, M * 9.81 / 4], 4)
    a, b = continuous_matrices(x[0:3], FEET, M, I_B)
    ja = _jac(lambda xx: srb_dynamics(xx, u, FEET, M, I_B), x)
    jb = _jac(lambda uu: srb_dynamics(x, uu, FEET, M, I_B), u)
    assert np.allclose(a, ja, atol=1e-6)
    assert np.allclose(b, jb, atol=1e-6)


def _flow(x, u, dt, n=200):
    """The rigid-body state after ``dt`` with constant forces (RK4 of the nonlinear model)."""
    h = dt / n
    for _ in range(n):
        k1 = srb_dynamics(x, u, FEET, M, I_B)
        k2 = srb_dynamics(x + h / 2 * k1, u, FEET, M, I_B)
        k3 = srb_dynamics(x + h / 2 * k2, u, FEET, M, I_B)
        k4 = srb_dynamics(x + h * k3, u, FEET, M, I_B)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    return x


@pytest.mark.parametrize("yaw", [0.0, 1.1])
def test_discrete_model_matches_finite_differences_of_the_rigid_body_flow(yaw):
    # A_d = ∂x(Δt)/∂x(0) and B_d = ∂x(Δt)/∂u of the nonlinear rigid body, at the point the
    # convex model linearises about (level, not rotating, forces with zero net torque).
    dt = 0.03
    x = np.r_[0.0, 0.0, yaw, 0.1, 0.2, 0.27, 0.0, 0.0, 0.0, 0.3, -0.1, 0.0, 9.81]
    u = np.tile([0.0, 0.0, M * 9.81 / 4], 4)
    a, b = continuous_matrices(x[0:3], FEET, M, I_B)
    ad, bd = discretize(a, b, dt)
    ja = _jac(lambda xx: _flow(xx, u, dt, 40), x, h=1e-5)
    jb = _jac(lambda uu: _flow(x, uu, dt, 40), u, h=1e-3)
    assert np.allclose(ad, ja, atol=1e-6)
    assert np.allclose(bd, jb, atol=1e-6)


def test_input_matrix_is_exact_at_any_attitude():
    rng = np.random.default_rng(4)
    for _ in range(5):
        x = np.r_[
            rng.uniform(-0.3, 0.3, 3),
            rng.normal(size=3),
            rng.normal(size=3),
            rng.normal(size=3),
            9.81,
        ]
        u = rng.normal(0, 30, 12)
        _, b = continuous_matrices(x[0:3], FEET, M, I_B)
        jb = _jac(lambda uu, x=x: srb_dynamics(x, uu, FEET, M, I_B), u)
        assert np.allclose(b, jb, atol=1e-6)


def test_discretisation_is_exact_zero_order_hold():
    rng = np.random.default_rng(5)
    a, b = continuous_matrices(np.array([0.0, 0.0, 0.4]), FEET, M, I_B)
    x0 = np.r_[rng.normal(size=12) * 0.1, 9.81]
    u = rng.normal(0, 20, 12)
    dt = 0.03
    ad, bd = discretize(a, b, dt)
    x = x0.copy()
    n = 300
    h = dt / n
    for _ in range(n):  # RK4 of the continuous linear model
        f = lambda z: a @ z + b @ u  # noqa: E731
        k1 = f(x)
        k2 = f(x + h / 2 * k1)
        k3 = f(x + h / 2 * k2)
        k4 = f(x + h * k3)
        x = x + h / 6 * (k1 + 2 * k2 + 2 * k3 + k4)
    assert np.allclose(ad @ x0 + bd @ u, x, atol=1e-10)


def test_discrete_model_predicts_the_rigid_body_for_one_step():
    rng = np.random.default_rng(6)
    x0 = np.r_[0.02, -0.01, 0.3, 0.0, 0.0, 0.27, 0.05, -0.05, 0.1, 0.3, 0.0, 0.0, 9.81]
    u = np.tile([0.0, 0.0, M * 9.81 / 4], 4) + rng.normal(0, 5, 12)
    dt = 0.03
    a, b = continuous_matrices(x0[0:3], FEET, M, I_B)
    ad, bd = discretize(a, b, dt)
    x = x0.copy()
    h = dt / 300
    for _ in range(300):
        x = x + h * srb_dynamics(x, u, FEET, M, I_B)
    err = np.abs(ad @ x0 + bd @ u - x)
    assert err[3:6].max() < 1e-4 and err[9:12].max() < 1e-3  # translation: exact up to feet drift
    assert err[0:3].max() < 5e-3 and err[6:9].max() < 0.05  # rotation: small-angle model


def _problem(rng, n=10, contacts=None):
    x0 = np.r_[0.03, -0.02, 0.5, 0.0, 0.0, 0.26, 0.1, -0.1, 0.2, 0.3, 0.05, 0.0, 9.81]
    x_ref = np.tile(
        np.r_[0.0, 0.0, 0.5, 0.0, 0.0, 0.27, 0.0, 0.0, 0.0, 0.5, 0.0, 0.0, 9.81], (n, 1)
    )
    if contacts is None:
        g = GaitScheduler(WALK, phase=float(rng.uniform()))
        contacts = g.schedule(n, 0.03)
    feet = np.repeat(FEET[None], n, axis=0) + rng.normal(0, 0.01, (n, 4, 3))
    yaw = 0.5 + 0.02 * np.arange(n)
    return MpcProblem(x0, x_ref, contacts, feet, yaw)


def test_condensed_model_equals_step_by_step_rollout():
    rng = np.random.default_rng(7)
    p = _problem(rng)
    cfg = MpcConfig()
    a_qp, b_full = condense(p, cfg, A1_PARAMS)
    a_ref, b_ref = condense_reference(p, cfg, A1_PARAMS)
    assert np.allclose(a_qp, a_ref) and np.allclose(b_full, b_ref)
    qp = build_qp(p, cfg, A1_PARAMS)
    u = rng.normal(0, 20, qp.n)
    pred = qp.predict(u)
    forces = qp.forces(u)
    x = p.x0.copy()
    for k in range(cfg.horizon):
        rpy = np.array([p.x0[0], p.x0[1], p.yaw[k]])
        a, b = continuous_matrices(rpy, p.feet[k], M, I_B)
        ad, bd = discretize(a, b, cfg.dt_s)
        x = ad @ x + bd @ forces[k].reshape(-1)
        assert np.allclose(pred[k], x, atol=1e-9)


@pytest.mark.skipif(len(available_backends()) < 2, reason="needs proxsuite and osqp")
def test_proxsuite_and_osqp_agree_and_respect_the_friction_pyramid():
    rng = np.random.default_rng(8)
    cfg = MpcConfig()
    for _ in range(3):
        qp = build_qp(_problem(rng), cfg, A1_PARAMS)
        a = ProxsuiteBackend(eps_abs=1e-8).solve(qp)
        b = OsqpBackend(eps=1e-7).solve(qp)
        assert a.found and b.found
        obj = lambda x, qp=qp: 0.5 * x @ qp.H @ x + qp.g @ x  # noqa: E731
        assert abs(obj(a.x) - obj(b.x)) < 1e-4 * max(1.0, abs(obj(a.x)))
        assert np.abs(a.x - b.x).max() < 0.05  # newtons
        f = qp.forces(a.x)
        stance = qp.slots
        fz = f[stance[:, 0], stance[:, 1], 2]
        fxy = f[stance[:, 0], stance[:, 1], :2]
        assert np.all(fz >= cfg.fz_min_n - 1e-5) and np.all(fz <= cfg.fz_max_n + 1e-5)
        assert np.all(np.abs(fxy) <= cfg.mu * fz[:, None] + 1e-5)
        swing = ~qp_contacts(qp)
        assert np.all(f[swing] == 0.0)


def qp_contacts(qp):
    c = np.zeros((qp.horizon, 4), dtype=bool)
    c[qp.slots[:, 0], qp.slots[:, 1]] = True
    return c


def test_standing_still_carries_the_weight():
    n = 10
    x0 = np.r_[0.0, 0.0, 0.0, 0.0, 0.0, 0.27, np.zeros(6), 9.81]
    p = MpcProblem(
        x0,
        np.tile(x0, (n, 1)),
        np.ones((n, 4), dtype=bool),
        np.repeat(FEET[None], n, 0),
        np.zeros(n),
    )
    qp = build_qp(p, MpcConfig(), A1_PARAMS)
    res = make_backend("proxsuite").solve(qp)
    f = qp.forces(res.x)
    # the applied (early) steps carry the weight; the horizon's tail is cheap to leave short
    assert np.allclose(f[:5].sum(axis=1)[:, 2], M * 9.81, rtol=0.02)
    assert np.allclose(f[:5, :, :2], 0.0, atol=0.5)


def _state(t=0.0):
    return RobotState(
        t=t,
        base_pos=np.array([0.0, 0.0, 0.28]),
        base_rot=euler_zyx_to_matrix(np.array([0.01, -0.02, 0.1])),
        base_vel=np.array([0.2, 0.0, 0.0]),
        base_omega=np.zeros(3),
        q=np.tile([0.0, 0.8, -1.6], 4),
        qd=np.zeros(12),
        contact=np.ones(4, dtype=bool),
    )


def _request(t=0.0):
    g = GaitScheduler(TROT)
    n = 10
    feet = np.repeat((FEET + np.array([0.0, 0.0, 0.28]))[None], n, 0)
    return PlannerRequest(_state(t), (0.4, 0.0, 0.2), TROT, g.schedule(n, 0.03), 0.03, feet, 0.26)


def test_failed_qp_falls_back_to_previous_plan_and_is_counted():
    mpc = ConvexMpc(A1_PARAMS, MpcConfig())
    good = mpc.plan(_request(0.0))
    assert good.found and not good.fallback and mpc.failures == 0
    # an impossible force window makes every solve fail
    mpc.config = MpcConfig(fz_min_n=200.0, fz_max_n=100.0)
    bad = mpc.plan(_request(0.03))
    assert bad.fallback and not bad.found and mpc.failures == 1
    assert np.allclose(bad.forces[0], good.forces[1])  # the old plan, shifted by one step
    assert mpc.solves == 2


def test_warm_started_osqp_matches_cold_proxsuite():
    a = ConvexMpc(A1_PARAMS, backend="proxsuite")
    b = ConvexMpc(A1_PARAMS, backend="osqp")
    for k in range(3):
        ra, rb = a.plan(_request(0.03 * k)), b.plan(_request(0.03 * k))
        assert ra.found and rb.found
        assert np.abs(ra.forces - rb.forces).max() < 0.5
    with pytest.raises(ControlError):
        make_backend("cplex")
