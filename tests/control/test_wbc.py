"""The whole-body QP: its solution satisfies MuJoCo's own inverse dynamics and its constraints."""

import mujoco
import numpy as np
import pytest

from vrpc.control.planner import RobotState
from vrpc.control.wbc import NV, WbcReference, consistent_contacts
from vrpc.sim.a1 import A1Body
from vrpc.sim.a1.stack import StackConfig, make_wbc


@pytest.fixture(scope="module")
def wbc():
    return make_wbc(A1Body().params)


def _state(rng, base_z=0.28):
    q = np.tile([0.0, 0.8, -1.6], 4) + 0.1 * rng.standard_normal(12)
    ang = 0.1 * rng.standard_normal(3)
    rot = np.empty(9)
    quat = np.empty(4)
    mujoco.mju_axisAngle2Quat(quat, ang / (np.linalg.norm(ang) + 1e-12), np.linalg.norm(ang))
    mujoco.mju_quat2Mat(rot, quat)
    return RobotState(
        t=0.0,
        base_pos=np.array([0.1, -0.2, base_z]),
        base_rot=rot.reshape(3, 3),
        base_vel=0.3 * rng.standard_normal(3),
        base_omega=0.5 * rng.standard_normal(3),
        q=q,
        qd=rng.standard_normal(12),
        contact=np.ones(4, dtype=bool),
    )


def _reference(st, contact, rng):
    forces = np.zeros((4, 3))
    ns = int(np.sum(contact))
    for i in range(4):
        if contact[i]:
            forces[i] = (rng.normal(0, 5), rng.normal(0, 5), 12.453 * 9.81 / ns)
    feet = np.array([st.base_pos + st.base_rot @ np.array([0.18 * s1, 0.13 * s2, -0.25])
                     for s1, s2 in ((1, 1), (-1, 1), (-1, -1), (1, -1))])
    return WbcReference(
        contact=np.asarray(contact, dtype=bool),
        forces=forces,
        foot_pos=feet,
        foot_vel=0.2 * rng.standard_normal((4, 3)),
        foot_acc=np.zeros((4, 3)),
        height_m=0.28,
        roll=0.0,
        pitch=0.0,
        omega=np.zeros(3),
    )


@pytest.mark.parametrize("contact", [(1, 0, 1, 0), (0, 1, 0, 1), (1, 1, 1, 0), (1, 1, 1, 1)])
def test_qp_solution_satisfies_mujoco_inverse_dynamics(wbc, contact):
    rng = np.random.default_rng(sum(contact) * 7 + contact[0])
    st = _state(rng)
    ref = _reference(st, contact, rng)
    sol = wbc.solve(st, ref)
    assert sol.found
    # MuJoCo's own inverse dynamics of the QP's accelerations (the controller's model has no
    # world, so no MuJoCo contact enters): qfrc_inverse = M q̈ + bias − passive
    m = wbc.model
    d = mujoco.MjData(m)
    d.qpos[:] = wbc.data.qpos
    d.qvel[:] = wbc.data.qvel
    d.qacc[:] = sol.qdd
    mujoco.mj_inverse(m, d)
    assert d.ncon == 0
    gen = np.zeros(NV)
    gen[wbc._jv] = sol.tau_ff
    for i in range(4):
        jac = np.zeros((3, NV))
        mujoco.mj_jac(m, d, jac, None, wbc.foot_point(i, True), wbc._feet[i])
        gen += jac.T @ sol.forces[i]
    scale = max(1.0, float(np.abs(d.qfrc_inverse).max()))
    assert np.abs(d.qfrc_inverse - gen).max() < 1e-5 * scale
    # constraints: swing feet carry nothing, stance forces in the pyramid, torques in limits
    mu = wbc.config.mu
    for i in range(4):
        f = sol.forces[i]
        if not contact[i]:
            assert np.abs(f).max() < 1e-6
        else:
            assert f[2] >= wbc.config.fz_min_n - 1e-5
            assert abs(f[0]) <= mu * f[2] + 1e-5 and abs(f[1]) <= mu * f[2] + 1e-5
            # the stance contact point does not accelerate beyond the velocity damping
            jac = np.zeros((3, NV))
            jd = np.zeros((3, NV))
            mujoco.mj_jac(m, d, jac, None, wbc.foot_point(i, True), wbc._feet[i])
            mujoco.mj_jacDot(m, d, jd, None, wbc.foot_point(i, True), wbc._feet[i])
            acc = jac @ sol.qdd + jd @ d.qvel
            assert np.allclose(acc, -wbc.config.k_contact * (jac @ d.qvel), atol=1e-5)
    assert np.all(np.abs(sol.tau_ff) <= 33.5 + 1e-6)


def test_torque_limits_bind_when_the_plan_asks_too_much(wbc):
    rng = np.random.default_rng(5)
    st = _state(rng)
    ref = _reference(st, (1, 0, 1, 0), rng)
    big = WbcReference(**{**ref.__dict__, "forces": ref.forces * 4.0})
    sol = wbc.solve(st, big)
    assert sol.found
    assert np.abs(sol.tau_ff).max() <= 33.5 + 1e-6
    assert np.abs(sol.tau_ff).max() > 30.0


def test_a1_trots_with_the_whole_body_controller():
    sim = A1Body(stack=StackConfig(wbc=True, state="true"))
    from vrpc.robot import Twist

    for _ in range(60):
        sim.act(Twist(0.4, 0.0, 0.0), "trot")
        sim.step(0.05)
    st = sim.state()
    assert not any(e.kind == "fall" for e in sim.events)
    assert st.base_pos[2] > 0.22
    assert 0.7 < st.base_pos[0] < 1.5
    assert sim.controller.wbc.failures <= 1


@pytest.mark.parametrize(
    ("planned", "measured", "progress", "held"),
    [
        ((1, 1, 1, 1), (1, 1, 1, 1), (0.3, 0.3, 0.3, 0.3), (1, 1, 1, 1)),
        # planned stance that does not touch yet (late): still held, its torques seek ground
        ((1, 1, 1, 0), (1, 0, 1, 0), (0.1, 0.1, 0.9, 0.5), (1, 1, 1, 0)),
        # a swing foot that does not touch is a swing foot at any progress
        ((1, 1, 1, 0), (1, 1, 1, 0), (0.1, 0.1, 0.9, 0.9), (1, 1, 1, 0)),
        # a swing foot that touches just after lift-off stays a swing foot; late in swing it is
        # an early touchdown and is held
        ((1, 0, 1, 0), (1, 1, 1, 1), (0.5, 0.1, 0.5, 0.8), (1, 0, 1, 1)),
    ],
)
def test_consistent_contacts_holds_planned_feet_and_early_touchdowns(
    planned, measured, progress, held
):
    out = consistent_contacts(
        np.array(planned, dtype=bool), np.array(measured, dtype=bool), np.array(progress), 0.5
    )
    assert out.dtype == bool
    assert tuple(int(x) for x in out) == held


def test_a_planned_foot_that_does_not_touch_leaves_its_share_to_the_others(wbc):
    # the plan gives all four feet a force, but the LF foot does not touch: the QP pushes
    # nothing there, and the three held feet carry (about) the plan's whole net force, not only
    # their own planned shares
    rng = np.random.default_rng(11)
    st = _state(rng)
    st = RobotState(**{**st.__dict__, "base_vel": np.zeros(3), "base_omega": np.zeros(3),
                       "qd": np.zeros(12)})
    ref = _reference(st, (1, 1, 1, 1), rng)
    held = np.array([False, True, True, True])
    late = WbcReference(**{**ref.__dict__, "contact": held})
    sol = wbc.solve(st, late)
    assert sol.found
    assert np.abs(sol.forces[0]).max() < 1e-6
    planned_fz = float(ref.forces[:, 2].sum())
    assert abs(float(sol.forces[:, 2].sum()) - planned_fz) < 0.1 * planned_fz
    # against a plan that simply lost that foot's force: the held feet then push less
    lost = WbcReference(**{**late.__dict__, "forces": ref.forces * held[:, None]})
    sol_lost = wbc.solve(st, lost)
    assert float(sol_lost.forces[:, 2].sum()) < float(sol.forces[:, 2].sum()) - 0.15 * planned_fz
