"""The Unitree A1 model: load it, attach it into another MuJoCo world, read its numbers.

``a1.xml`` beside this module is vrpc's own MJCF of the A1 written from Unitree's published
numbers (the source is named in the file). A user may pass their own MJCF instead, provided it
uses the same joint names (``FL_hip_joint`` … ``FR_calf_joint``), a free-jointed body ``trunk``,
foot sites ``FL_foot`` … and one torque (motor) actuator per leg joint.
"""

from __future__ import annotations

import math
from pathlib import Path

import mujoco
import numpy as np

from vrpc.control.legs import LegGeometry, RobotParams
from vrpc.errors import SimulationError

A1_XML = Path(__file__).with_name("a1.xml")
"""Path of vrpc's A1 MJCF."""

UNITREE_LEGS: tuple[str, str, str, str] = ("FL", "RL", "RR", "FR")
"""Unitree's leg prefixes in vrpc's leg order ``LF, LH, RH, RF``."""

JOINT_NAMES: tuple[str, ...] = tuple(
    f"{leg}_{j}_joint" for leg in UNITREE_LEGS for j in ("hip", "thigh", "calf")
)
"""The 12 joint names in controller order."""

FOOT_SITES: tuple[str, ...] = tuple(f"{leg}_foot" for leg in UNITREE_LEGS)
"""Foot site names in controller order."""

TRUNK = "trunk"
"""Name of the free-jointed base body."""

CAMERA = "head_camera"
"""Name of the trunk camera."""


def a1_model() -> Path:
    """The path of vrpc's A1 MJCF (``mujoco.MjModel.from_xml_path`` loads it standalone)."""
    return A1_XML


def a1_spec(mjcf: str | Path | None = None) -> mujoco.MjSpec:
    """The A1 (or a user's MJCF with the same names) as an editable ``MjSpec``.

    Raises:
        SimulationError: The file cannot be read or lacks the expected names.
    """
    path = Path(mjcf) if mjcf is not None else A1_XML
    try:
        spec = mujoco.MjSpec.from_file(str(path))
    except Exception as exc:  # mujoco raises ValueError with the parser's message
        raise SimulationError(f"{path}: cannot load the robot MJCF: {exc}") from exc
    names = {j.name for j in spec.joints}
    missing = [n for n in JOINT_NAMES if n not in names]
    if missing or spec.body(TRUNK) is None:
        what = ", ".join(missing) if missing else f"body {TRUNK!r}"
        raise SimulationError(f"{path}: the robot MJCF lacks {what}")
    return spec


def attach_a1(
    world: mujoco.MjSpec,
    pos: tuple[float, float, float] = (0.0, 0.0, 0.3),
    yaw: float = 0.0,
    prefix: str = "",
    mjcf: str | Path | None = None,
) -> mujoco.MjsBody:
    """Attach the A1 into another ``MjSpec`` world with its trunk at ``pos`` [m] and ``yaw`` [rad].

    Args:
        world: The spec to attach into (modified in place).
        pos: Initial trunk position in the world [m].
        yaw: Initial heading [rad].
        prefix: Prefix for all the robot's names (e.g. ``"a1/"``); empty keeps the plain names.
        mjcf: A user's robot MJCF instead of vrpc's A1.

    Returns:
        The attached trunk body.
    """
    child = a1_spec(mjcf)
    frame = world.worldbody.add_frame()
    world.attach(child, prefix=prefix, frame=frame)
    trunk = world.body(prefix + TRUNK)
    if trunk is None:  # pragma: no cover - a1_spec checked the name
        raise SimulationError("attaching the robot lost its trunk body")
    trunk.pos = list(pos)
    trunk.quat = [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]
    return trunk


def robot_params(
    model: mujoco.MjModel,
    prefix: str = "",
    q_stand: tuple[float, float, float] = (0.0, 0.8, -1.6),
    stand_height_m: float = 0.28,
) -> RobotParams:
    """The controller's :class:`~vrpc.control.legs.RobotParams` read from a compiled model.

    Hip offsets, link lengths, foot radius, joint ranges, torque limits, total mass, CoM offset
    and the composite inertia about the CoM in the standing pose ``q_stand``.
    """
    data = mujoco.MjData(model)
    trunk = model.body(prefix + TRUNK).id
    root = model.body_jntadr[trunk]
    qadr = model.jnt_qposadr[root]
    data.qpos[qadr : qadr + 7] = (0.0, 0.0, 1.0, 1.0, 0.0, 0.0, 0.0)
    for i, name in enumerate(JOINT_NAMES):
        data.qpos[model.joint(prefix + name).qposadr[0]] = q_stand[i % 3]
    mujoco.mj_forward(model, data)
    hips: list[tuple[float, float, float]] = []
    for leg in UNITREE_LEGS:
        b = model.body(prefix + f"{leg}_hip").id
        bp = model.body_pos[b]
        hips.append((float(bp[0]), float(bp[1]), float(bp[2])))
    thigh = model.body(prefix + "FL_thigh").id
    calf = model.body(prefix + "FL_calf").id
    foot = model.body(prefix + "FL_foot").id
    abad = abs(float(model.body_pos[thigh][1]))
    l1 = float(np.linalg.norm(model.body_pos[calf]))
    l2 = float(np.linalg.norm(model.body_pos[foot]))
    foot_geom = model.geom(prefix + "FL_foot").id if _has_geom(model, prefix + "FL_foot") else -1
    radius = float(model.geom_size[foot_geom][0]) if foot_geom >= 0 else 0.02
    lo, hi, lim = [], [], []
    for name in JOINT_NAMES[:3]:
        j = model.joint(prefix + name)
        lo.append(float(j.range[0]))
        hi.append(float(j.range[1]))
        lim.append(_torque_limit(model, j.id))
    bodies = [b for b in range(model.nbody) if _in_subtree(model, b, trunk)]
    mass = float(sum(model.body_mass[b] for b in bodies))
    com = sum(model.body_mass[b] * data.xipos[b] for b in bodies) / mass
    inertia = np.zeros((3, 3))
    for b in bodies:
        r = data.ximat[b].reshape(3, 3)
        ib = r @ np.diag(model.body_inertia[b]) @ r.T
        d = data.xipos[b] - com
        inertia += ib + model.body_mass[b] * (d @ d * np.eye(3) - np.outer(d, d))
    base = data.xpos[trunk]
    rot = data.xmat[trunk].reshape(3, 3)
    com_b = rot.T @ (com - base)
    inertia_b = rot.T @ inertia @ rot
    legs = LegGeometry(
        hip_offsets=(hips[0], hips[1], hips[2], hips[3]),
        abad_offset_m=abad,
        thigh_m=l1,
        calf_m=l2,
        foot_radius_m=radius,
        q_min=(lo[0], lo[1], lo[2]),
        q_max=(hi[0], hi[1], hi[2]),
        torque_limit=(lim[0], lim[1], lim[2]),
    )
    rows = tuple(tuple(float(round(v, 5)) for v in row) for row in inertia_b)
    return RobotParams(
        mass_kg=mass,
        inertia=(rows[0], rows[1], rows[2]),  # type: ignore[arg-type]
        com_offset_m=(float(com_b[0]), float(com_b[1]), float(com_b[2])),
        legs=legs,
        stand_height_m=stand_height_m,
        q_stand=q_stand,
    )


def _has_geom(model: mujoco.MjModel, name: str) -> bool:
    return int(mujoco.mj_name2id(model, mujoco.mjtObj.mjOBJ_GEOM, name)) >= 0


def _in_subtree(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return root == 0


def _torque_limit(model: mujoco.MjModel, joint: int) -> float:
    for a in range(model.nu):
        if (
            model.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT
            and model.actuator_trnid[a, 0] == joint
        ):
            if model.actuator_ctrllimited[a]:
                return float(
                    max(abs(model.actuator_ctrlrange[a, 0]), abs(model.actuator_ctrlrange[a, 1]))
                )
    return 33.5


__all__ = [
    "A1_XML",
    "CAMERA",
    "FOOT_SITES",
    "JOINT_NAMES",
    "TRUNK",
    "UNITREE_LEGS",
    "a1_model",
    "a1_spec",
    "attach_a1",
    "robot_params",
]
