"""The centroidal NMPC: its model against MuJoCo's rigid-body model, its exact derivatives
against finite differences, and its plans."""

import mujoco
import numpy as np
import pytest

from vrpc.control.gait import TROT
from vrpc.control.mpc.centroidal import NU, NX, CentroidalModel, tree_from_mujoco
from vrpc.control.mpc.nmpc import CentroidalNmpc, NmpcConfig
from vrpc.control.planner import PlannerRequest
from vrpc.control.rotation import euler_zyx_to_matrix
from vrpc.robot import Twist
from vrpc.sim.a1 import A1Body
from vrpc.sim.a1.model import JOINT_NAMES, TRUNK, UNITREE_LEGS, a1_spec
from vrpc.sim.a1.stack import StackConfig

FEET = [f"{leg}_foot" for leg in UNITREE_LEGS]
Q_STAND = np.tile([0.0, 0.8, -1.6], 4)


@pytest.fixture(scope="module")
def mj():
    return a1_spec().compile()


@pytest.fixture(scope="module")
def tree(mj):
    return tree_from_mujoco(mj, TRUNK, JOINT_NAMES, FEET)


@pytest.fixture(scope="module")
def model(tree):
    return CentroidalModel(tree, 0.03, 4, "centroidal")


def _random_xu(rng):
    x = np.zeros(NX)
    x[0:6] = 0.3 * rng.standard_normal(6)
    x[6:9] = (0.1, -0.2, 0.28)
    x[9:12] = 0.2 * rng.standard_normal(3)
    x[12:24] = Q_STAND + 0.2 * rng.standard_normal(12)
    u = np.zeros(NU)
    u[0:12] = np.tile([0.0, 0.0, 30.0], 4) + 5.0 * rng.standard_normal(12)
    u[12:24] = rng.standard_normal(12)
    return x, u


def _mujoco_state(mj, x, qd, v_base, omega):
    d = mujoco.MjData(mj)
    d.qpos[0:3] = x[6:9]
    q = np.empty(4)
    mujoco.mju_mat2Quat(q, euler_zyx_to_matrix(x[9:12]).reshape(9))
    d.qpos[3:7] = q
    d.qpos[7:19] = x[12:24]
    d.qvel[0:3] = v_base
    d.qvel[3:6] = euler_zyx_to_matrix(x[9:12]).T @ omega
    d.qvel[6:18] = qd
    mujoco.mj_forward(mj, d)
    mujoco.mj_subtreeVel(mj, d)
    return d


def test_tree_has_the_whole_mass(tree, mj):
    assert tree.mass == pytest.approx(float(mj.body_subtreemass[mj.body(TRUNK).id]))
    assert len(tree.links) == 16


@pytest.mark.parametrize("seed", [0, 1, 2])
def test_centroidal_momentum_matches_mujoco(mj, model, seed):
    rng = np.random.default_rng(seed)
    x, _ = _random_xu(rng)
    qd, v_base, omega = rng.standard_normal(12), rng.standard_normal(3), rng.standard_normal(3)
    d = _mujoco_state(mj, x, qd, v_base, omega)
    trunk = mj.body(TRUNK).id
    mass = float(mj.body_subtreemass[trunk])
    h = model.momentum(x, qd, v_base, omega)
    assert np.allclose(h[0:3], d.subtree_linvel[trunk], atol=1e-9)
    assert np.allclose(h[3:6], d.subtree_angmom[trunk] / mass, atol=1e-9)
    com, _ = model.com_fn(x)
    assert np.allclose(np.asarray(com).ravel(), d.subtree_com[trunk], atol=1e-9)
    feet = model.feet_positions(x)
    for i, name in enumerate(FEET):
        assert np.allclose(feet[i], d.xpos[mj.body(name).id], atol=1e-9)


def test_base_velocity_is_recovered_from_the_momentum(tree):
    """The step inverts the centroidal momentum matrix: with no force and a tiny step, the base
    moves with the velocity that produced the momentum."""
    rng = np.random.default_rng(4)
    m = CentroidalModel(tree, 1e-7, 1, "centroidal", compile="vm")
    x, u = _random_xu(rng)
    qd, v_base, omega = rng.standard_normal(12), rng.standard_normal(3), rng.standard_normal(3)
    x[0:6] = m.momentum(x, qd, v_base, omega)
    u[0:12] = 0.0
    u[12:24] = qd
    xn = m.linearise(x[None], u[None])[0][0]
    assert np.allclose((xn[6:9] - x[6:9]) / 1e-7, v_base, atol=1e-4)
    from vrpc.control.rotation import euler_rate_matrix

    rate = (xn[9:12] - x[9:12]) / 1e-7
    assert np.allclose(euler_rate_matrix(x[9:12]) @ rate, omega, atol=1e-4)
    assert np.allclose((xn[12:24] - x[12:24]) / 1e-7, qd, atol=1e-6)
    v = m.linearise(x[None], u[None])[3][0]
    d = None
    del d
    # foot velocities: v_base + ω × r + R J q̇ against MuJoCo's Jacobians
    mj = a1_spec().compile()
    dd = _mujoco_state(mj, x, qd, v_base, omega)
    for i, name in enumerate(FEET):
        jac = np.zeros((3, 18))
        b = mj.body(name).id
        mujoco.mj_jac(mj, dd, jac, None, dd.xpos[b], b)
        assert np.allclose(v[3 * i : 3 * i + 3], jac @ dd.qvel, atol=1e-6)


@pytest.mark.parametrize("kind", ["centroidal", "srbd"])
def test_linearisation_matches_finite_differences(tree, kind):
    rng = np.random.default_rng(11)
    n = 3
    m = CentroidalModel(tree, 0.03, n, kind, Q_STAND)
    xs, us = zip(*[_random_xu(rng) for _ in range(n)], strict=True)
    xs, us = np.array(xs), np.array(us)
    xn, a, b, v, gx, gu = m.linearise(xs, us)
    ref = CentroidalModel(tree, 0.03, 1, kind, Q_STAND, compile="vm")

    def f(x, u):
        out = ref.linearise(x[None], u[None])
        return np.concatenate([out[0][0], out[3][0]])

    eps = 1e-6
    for k in range(n):
        x, u = xs[k], us[k]
        assert np.allclose(f(x, u)[:NX], xn[k], atol=1e-12)
        assert np.allclose(f(x, u)[NX:], v[k], atol=1e-12)
        jx = np.stack([(f(x + eps * e, u) - f(x - eps * e, u)) / (2 * eps) for e in np.eye(NX)], 1)
        ju = np.stack([(f(x, u + eps * e) - f(x, u - eps * e)) / (2 * eps) for e in np.eye(NU)], 1)
        for exact, fd in ((a[k], jx[:NX]), (b[k], ju[:NX]), (gx[k], jx[NX:]), (gu[k], ju[NX:])):
            scale = max(1.0, float(np.abs(fd).max()))
            assert np.abs(exact - fd).max() < 1e-6 * scale


def _standing_request(sim, contacts):
    st = sim.state()
    n = contacts.shape[0]
    feet = np.array([sim.data.xpos[sim.model.body(f).id] for f in FEET])
    return PlannerRequest(
        state=st,
        command=(0.0, 0.0, 0.0),
        gait=TROT,
        contacts=contacts,
        dt_s=0.03,
        feet=np.repeat(feet[None], n, axis=0),
        com_height_m=float(st.base_pos[2]) + sim.params.com_offset_m[2],
    )


def test_standing_plan_carries_the_weight_within_the_friction_cone(tree):
    sim = A1Body()
    nmpc = CentroidalNmpc(sim.params, tree, NmpcConfig(horizon=6))
    sol = nmpc.plan(_standing_request(sim, np.ones((6, 4), dtype=bool)))
    assert sol.found and not sol.fallback
    total = sol.forces.sum(axis=1)
    assert np.allclose(total[:, 2], tree.mass * 9.81, rtol=0.1)
    f = sol.forces.reshape(-1, 3)
    assert np.all(f[:, 2] >= 2.0 - 1e-4)
    assert np.all(np.abs(f[:, :2]) <= 0.6 * f[:, 2:3] + 1e-4)
    # a swing leg in the schedule gets no force
    sched = np.ones((6, 4), dtype=bool)
    sched[:, 1] = False
    sol2 = CentroidalNmpc(sim.params, tree, NmpcConfig(horizon=6)).plan(
        _standing_request(sim, sched)
    )
    assert sol2.found and np.abs(sol2.forces[:, 1]).max() < 1e-6


def test_a1_trots_with_the_nmpc():
    sim = A1Body(stack=StackConfig(planner="nmpc", state="true"))
    for _ in range(50):
        sim.act(Twist(0.4, 0.0, 0.0), "trot")
        sim.step(0.05)
    st = sim.state()
    assert not any(e.kind == "fall" for e in sim.events)
    assert st.base_pos[2] > 0.22
    assert 0.5 < st.base_pos[0] < 1.3
    assert sim.controller.qp_failures == 0
