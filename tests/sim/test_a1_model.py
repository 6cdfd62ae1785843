import mujoco
import numpy as np
import pytest

from vrpc.control.legs import A1_PARAMS
from vrpc.errors import SimulationError
from vrpc.robot import Twist
from vrpc.sim.a1 import JOINT_NAMES, A1Body, a1_model, a1_spec, attach_a1, robot_params
from vrpc.sim.a1.model import FOOT_SITES, UNITREE_LEGS


def test_model_loads_standalone_with_sensors_and_motors():
    m = mujoco.MjModel.from_xml_path(str(a1_model()))
    assert m.nu == 12 and m.nq == 19
    assert np.allclose(m.actuator_ctrlrange, [[-33.5, 33.5]] * 12)
    names = {m.sensor(i).name for i in range(m.nsensor)}
    assert {"imu_quat", "imu_gyro", "imu_acc"} <= names
    for leg in UNITREE_LEGS:
        g = m.geom(f"{leg}_foot")
        assert g.type[0] == mujoco.mjtGeom.mjGEOM_SPHERE and np.isclose(g.size[0], 0.02)
    assert sum(m.body_mass) == pytest.approx(A1_PARAMS.mass_kg, abs=1e-6)


def test_attach_into_another_world_at_a_pose():
    world = mujoco.MjSpec()
    world.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    world.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_BOX, pos=[3, 0, 0.5], size=[0.1, 0.1, 0.5])
    attach_a1(world, pos=(1.0, 2.0, 0.35), yaw=0.5, prefix="a1/")
    m = world.compile()
    d = mujoco.MjData(m)
    mujoco.mj_forward(m, d)
    trunk = m.body("a1/trunk").id
    assert np.allclose(d.xpos[trunk], [1.0, 2.0, 0.35])
    assert np.isclose(np.arctan2(d.xmat[trunk][3], d.xmat[trunk][0]), 0.5)
    assert all(m.joint("a1/" + n).id >= 0 for n in JOINT_NAMES)


def test_params_from_model_and_kinematics_match_mujoco():
    m = mujoco.MjModel.from_xml_path(str(a1_model()))
    p = robot_params(m)
    assert p.legs == A1_PARAMS.legs
    assert np.allclose(p.inertia, A1_PARAMS.inertia, atol=2e-3)
    assert np.allclose(p.com_offset_m, A1_PARAMS.com_offset_m, atol=1e-3)
    d = mujoco.MjData(m)
    rng = np.random.default_rng(2)
    d.qpos[:7] = [0.0, 0.0, 0.5, 1.0, 0.0, 0.0, 0.0]
    q = rng.uniform([-0.6, -0.5, -2.5], [0.6, 1.5, -1.0], (4, 3))
    for i, n in enumerate(JOINT_NAMES):
        d.qpos[m.joint(n).qposadr[0]] = q[i // 3, i % 3]
    mujoco.mj_forward(m, d)
    jac = np.zeros((3, m.nv))
    for leg, site in enumerate(FOOT_SITES):
        want = d.site_xpos[m.site(site).id] - d.qpos[:3]
        assert np.allclose(p.legs.foot_in_body(q[leg], leg), want, atol=1e-9)
        mujoco.mj_jacSite(m, d, jac, None, m.site(site).id)
        cols = [m.joint(JOINT_NAMES[3 * leg + k]).dofadr[0] for k in range(3)]
        assert np.allclose(p.legs.jacobian(q[leg], leg), jac[:, cols], atol=1e-9)


def test_user_mjcf_with_the_same_names(tmp_path):
    text = a1_model().read_text().replace('mass="4.713"', 'mass="6.0"')
    path = tmp_path / "heavy_a1.xml"
    path.write_text(text)
    sim = A1Body(mjcf=path)
    assert sim.params.mass_kg == pytest.approx(A1_PARAMS.mass_kg + 6.0 - 4.713)
    sim.step(1.0)
    assert sim.state().base_pos[2] > 0.22
    bad = tmp_path / "bad.xml"
    bad.write_text(text.replace("FL_hip_joint", "front_left_hip"))
    with pytest.raises(SimulationError, match="FL_hip_joint"):
        a1_spec(bad)


def test_drive_an_a1_attached_into_another_world():
    world = mujoco.MjSpec()
    world.option.timestep = 0.002
    world.worldbody.add_geom(type=mujoco.mjtGeom.mjGEOM_PLANE, size=[5, 5, 0.1])
    world.worldbody.add_geom(
        name="crate", type=mujoco.mjtGeom.mjGEOM_BOX, pos=[-2, 1, 0.2], size=[0.2, 0.2, 0.2]
    )
    attach_a1(world, pos=(0.5, -0.5, 0.4), prefix="a1/")
    m = world.compile()
    d = mujoco.MjData(m)
    sim = A1Body.in_world(m, d, prefix="a1/", start=(0.5, -0.5, 0.3))
    assert sim.sense().pose.yaw == pytest.approx(0.3, abs=1e-6)
    sim.act(Twist(0.3, 0.0, 0.0), "trot")
    sim.step(2.5)
    fr = sim.sense()
    assert not fr.fallen and fr.base_height_m > 0.24
    moved = np.hypot(fr.pose.x - 0.5, fr.pose.y + 0.5)
    assert 0.4 < moved < 0.9
