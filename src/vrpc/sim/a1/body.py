"""``A1Body``: the simulated Unitree A1 as a :class:`vrpc.robot.Robot`.

Twist and gait in (:meth:`A1Body.act`), torques out at the physics rate: every physics step reads
the body's state, runs the :class:`~vrpc.control.locomotion.LocomotionController` and writes the
12 motor torques. :meth:`A1Body.sense` returns a :class:`~vrpc.robot.SensorFrame` with the base
pose, velocity, gait and fall flag, and the trunk camera's pose; it renders no images (camera
rendering in scenario worlds belongs to :mod:`vrpc.sim`'s renderer).
"""

from __future__ import annotations

import contextlib
import math
import time
from pathlib import Path
from typing import Any, Literal

import mujoco
import numpy as np
from numpy.typing import NDArray

from vrpc.control.legs import stand_feedforward
from vrpc.control.locomotion import LocomotionController
from vrpc.control.locomotion_types import LocomotionConfig
from vrpc.control.planner import ContactForcePlanner, RobotState
from vrpc.control.rotation import matrix_to_euler_zyx
from vrpc.control.swing import HeightMap, flat_ground
from vrpc.errors import SimulationError
from vrpc.events import Event
from vrpc.robot import CameraIntrinsics, GaitName, Pose2D, SensorFrame, Twist
from vrpc.sim.a1.model import CAMERA, FOOT_SITES, JOINT_NAMES, TRUNK, UNITREE_LEGS, robot_params
from vrpc.sim.a1.stack import Proprioception, StackConfig, make_planner, make_wbc
from vrpc.sim.a1.terrain import FlatGround, Ground, StairsGround, build_world
from vrpc.sim.a1.walklog import WalkLog

FArray = NDArray[np.float64]
TerrainName = Literal["flat", "stairs"]


class A1Body:
    """A Unitree A1 walking in its own MuJoCo world (flat floor or stairs).

    Args:
        terrain: ``"flat"``, ``"stairs"`` (6 steps of 0.08 m rise, 0.30 m run, up and down) or a
            ground object from :mod:`vrpc.sim.a1.terrain`.
        gait: Starting gait.
        start: Start ``(x, y, yaw)`` [m, m, rad].
        mjcf: A user's robot MJCF with vrpc's A1 joint names, instead of vrpc's A1.
        timestep_s: Physics step [s]; the controller runs at this rate.
        config: Controller settings.
        backend: QP backend of the convex MPC (``"proxsuite"`` or ``"osqp"``).
        start_lying: Spawn lying down and stand up first.
        intrinsics: Camera intrinsics reported in sensor frames.
        planner: A contact-force planner instead of the one ``stack`` names.
        blas_threads: BLAS threads allowed while stepping (``None``: leave as is). The MPC's small
            matrix products run far slower with several BLAS threads on a loaded machine.
        stack: The controller parts (planner, whole-body control, state source); the
            controller reads only the estimate with ``state="estimated"``, and so does
            :meth:`sense`. :meth:`state` stays the truth (for logs and the referee). On
            ``state="true"`` the estimator is not run (no drift is reported).
    """

    def __init__(
        self,
        terrain: TerrainName | Ground = "flat",
        gait: GaitName = "trot",
        start: tuple[float, float, float] = (0.0, 0.0, 0.0),
        mjcf: str | Path | None = None,
        timestep_s: float = 0.002,
        config: LocomotionConfig | None = None,
        backend: str = "proxsuite",
        start_lying: bool = False,
        intrinsics: CameraIntrinsics | None = None,
        blas_threads: int | None = 1,
        planner: ContactForcePlanner | None = None,
        stack: StackConfig | None = None,
    ) -> None:
        if isinstance(terrain, str):
            if terrain == "flat":
                ground: Ground = FlatGround()
            elif terrain == "stairs":
                ground = StairsGround()
            else:
                raise SimulationError(f"unknown terrain {terrain!r}; known: flat, stairs")
        else:
            ground = terrain
        self.ground: Ground | None = ground
        spec = build_world(ground, start=start, timestep_s=timestep_s, mjcf=mjcf)
        model = spec.compile()
        self._setup(
            model,
            mujoco.MjData(model),
            "",
            ground.height,
            gait,
            config,
            backend,
            start_lying,
            intrinsics,
            blas_threads,
            planner,
            stack,
            mjcf,
        )
        self._place(start, lying=start_lying)
        self._start_estimate()

    @classmethod
    def in_world(
        cls,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        prefix: str = "",
        terrain_height: HeightMap | None = None,
        gait: GaitName = "trot",
        config: LocomotionConfig | None = None,
        backend: str = "proxsuite",
        start_lying: bool = False,
        intrinsics: CameraIntrinsics | None = None,
        blas_threads: int | None = 1,
        start: tuple[float, float, float] | None = None,
        planner: ContactForcePlanner | None = None,
        stack: StackConfig | None = None,
        mjcf: str | Path | None = None,
    ) -> A1Body:
        """Drive an A1 that is part of another MuJoCo world (attached with :func:`attach_a1`).

        Args:
            model: The compiled world.
            data: Its data; :meth:`step` advances the whole world.
            prefix: The prefix the robot was attached with (e.g. ``"a1/"``).
            terrain_height: Ground height map for footholds and trunk height; default flat.
            gait: Starting gait.
            config: Controller settings.
            backend: QP backend.
            start_lying: Start from the folded pose and stand up.
            intrinsics: Camera intrinsics reported in sensor frames.
            blas_threads: See :class:`A1Body`.
            start: If given, place the robot at ``(x, y, yaw)`` standing (or lying) on the ground.
            planner: Contact-force planner instead of the one ``stack`` names.
            stack: The controller parts (see :class:`A1Body`).
            mjcf: The robot's MJCF, for the whole-body controller's and the NMPC's own model.
        """
        self = cls.__new__(cls)
        self.ground = None
        self._setup(
            model,
            data,
            prefix,
            terrain_height or flat_ground,
            gait,
            config,
            backend,
            start_lying,
            intrinsics,
            blas_threads,
            planner,
            stack,
            mjcf,
        )
        if start is not None:
            self._place(start, lying=start_lying)
        self._start_estimate()
        return self

    def _setup(
        self,
        model: mujoco.MjModel,
        data: mujoco.MjData,
        prefix: str,
        height: HeightMap,
        gait: GaitName,
        config: LocomotionConfig | None,
        backend: str,
        start_lying: bool,
        intrinsics: CameraIntrinsics | None,
        blas_threads: int | None,
        planner: ContactForcePlanner | None = None,
        stack: StackConfig | None = None,
        mjcf: str | Path | None = None,
    ) -> None:
        self.stack = stack or StackConfig()
        self.model = model
        self.data = data
        self.prefix = prefix
        self._height = height
        self.params = robot_params(model, prefix=prefix)
        cfg = config or LocomotionConfig()
        if planner is None:
            planner = make_planner(self.stack.planner, self.params, backend, cfg.mpc, mjcf)
        wbc = make_wbc(self.params, self.stack.wbc_config, mjcf) if self.stack.wbc else None
        self.controller = LocomotionController(
            self.params,
            cfg,
            planner=planner,
            terrain=height,
            gait=gait,
            mode="stand_up" if start_lying else "locomotion",
            wbc=wbc,
        )
        self.proprio = Proprioception(model, prefix, self.params, self.stack, height)
        self._calibrate_until = -math.inf
        self._hold_q = np.tile(np.asarray(self.params.q_stand, dtype=float), 4)
        self._hold_standing = True
        self.intrinsics = intrinsics or CameraIntrinsics.from_fov(320, 240, 70.0)
        self.recording = False
        self.log = WalkLog()
        self.events: list[Event] = []
        self._index()
        self.steps_taken = 0
        self.physics_s = 0.0
        self.wbc_times_ms: list[float] = []
        self._blas_threads = blas_threads
        self._blas: Any = None
        if blas_threads is not None:
            try:
                from threadpoolctl import ThreadpoolController

                self._blas = ThreadpoolController()
            except ImportError:  # threadpoolctl comes with scikit-learn; without it, no limit
                self._blas = None

    # ------------------------------------------------------------------ setup
    def _index(self) -> None:
        m, px = self.model, self.prefix
        self._trunk = m.body(px + TRUNK).id
        root = int(m.body_jntadr[self._trunk])
        self._qadr = int(m.jnt_qposadr[root])
        self._vadr = int(m.jnt_dofadr[root])
        joints = [m.joint(px + n) for n in JOINT_NAMES]
        self._jq = np.array([j.qposadr[0] for j in joints])
        self._jv = np.array([j.dofadr[0] for j in joints])
        self._act = np.full(12, -1)
        ids = [j.id for j in joints]
        for a in range(m.nu):
            if m.actuator_trntype[a] == mujoco.mjtTrn.mjTRN_JOINT:
                jid = int(m.actuator_trnid[a, 0])
                if jid in ids:
                    self._act[ids.index(jid)] = a
        self._motor = self._act >= 0
        self._all_motors = bool(self._motor.all())
        self._ctrl_idx = self._act[self._motor]  # actuators of the joints with a motor
        self._free_dof = self._jv[~self._motor]  # dofs of the joints without
        self._foot_geoms: list[set[int]] = []
        for leg in UNITREE_LEGS:
            body = m.body(f"{px}{leg}_foot").id
            self._foot_geoms.append({g for g in range(m.ngeom) if m.geom_bodyid[g] == body})
        self._foot_of_geom = np.full(m.ngeom, -1)  # the leg a geom belongs to, or -1
        for i, geoms in enumerate(self._foot_geoms):
            self._foot_of_geom[list(geoms)] = i
        self._feet_site = [m.site(px + s).id for s in FOOT_SITES]
        self._cam = int(mujoco.mj_name2id(m, mujoco.mjtObj.mjOBJ_CAMERA, px + CAMERA))

    def _place(self, start: tuple[float, float, float], lying: bool) -> None:
        p = self.params
        q_leg = np.asarray(p.q_lie if lying else p.q_stand, dtype=float)
        foot_z = min(float(p.legs.foot_in_body(q_leg, i)[2]) for i in range(4))
        z = self._height(start[0], start[1]) - foot_z + p.legs.foot_radius_m + 0.002
        self.data.qpos[self._qadr : self._qadr + 3] = (start[0], start[1], max(z, 0.06))
        yaw = start[2]
        self.data.qpos[self._qadr + 3 : self._qadr + 7] = (
            math.cos(yaw / 2),
            0.0,
            0.0,
            math.sin(yaw / 2),
        )
        self.data.qpos[self._jq] = np.tile(q_leg, 4)
        self.data.qvel[self._vadr : self._vadr + 6] = 0.0
        self.data.qvel[self._jv] = 0.0
        mujoco.mj_forward(self.model, self.data)

    # ------------------------------------------------------------------ Robot protocol
    @property
    def time_s(self) -> float:
        """Simulation time [s]."""
        return float(self.data.time)

    def act(self, twist: Twist, gait: GaitName) -> None:
        """Command a body-frame twist and a gait (clamped to the gait's limits, with a warning)."""
        self.controller.set_command(twist.vx, twist.vy, twist.wz, gait)

    def step(self, duration_s: float) -> None:
        """Advance physics and control by ``duration_s`` [s] (at least one physics step)."""
        n = max(1, round(duration_s / self.model.opt.timestep))
        ctx = (
            self._blas.limit(limits=self._blas_threads)
            if self._blas is not None
            else contextlib.nullcontext()
        )
        with ctx:
            for _ in range(n):
                self._tick()

    def sense(self) -> SensorFrame:
        """Base pose, velocity, gait and fall flag; the camera pose; no images.

        With ``stack.state="estimated"`` all of it is the estimate's (the camera pose too: the
        estimated trunk pose times the camera's mount), else the simulator's.
        """
        st = self.controller_state()
        rpy = matrix_to_euler_zyx(st.base_rot)
        vb = st.base_rot.T @ st.base_vel
        cam = None
        if self._cam >= 0:
            estimated = self.stack.state == "estimated"
            cam = self._camera_pose(st) if estimated else self.true_camera_pose()
        name = self.controller.gait.name
        return SensorFrame(
            t=self.time_s,
            pose=Pose2D(float(st.base_pos[0]), float(st.base_pos[1]), float(rpy[2])),
            intrinsics=self.intrinsics,
            base_height_m=float(st.base_pos[2]),
            velocity=Twist(float(vb[0]), float(vb[1]), float(st.base_omega[2])),
            camera_pose=cam,
            gait="walk" if name == "walk" else "trot",
            fallen=self.controller.recovering,
        )

    def true_camera_pose(self) -> FArray:
        """The head camera's true pose, map ← camera (OpenCV axes), 4 × 4 (for rendering)."""
        r = self.data.cam_xmat[self._cam].reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        cam = np.eye(4)
        cam[:3, :3] = r
        cam[:3, 3] = self.data.cam_xpos[self._cam]
        return cam

    def _camera_pose(self, st: RobotState) -> FArray:
        """The camera's pose for a trunk at ``st``: the trunk pose times the camera's mount."""
        m = self.model
        q = np.empty(9)
        mujoco.mju_quat2Mat(q, m.cam_quat[self._cam])
        cam = np.eye(4)
        cam[:3, :3] = st.base_rot @ q.reshape(3, 3) @ np.diag([1.0, -1.0, -1.0])
        cam[:3, 3] = st.base_pos + st.base_rot @ m.cam_pos[self._cam]
        return cam

    def controller_state(self) -> RobotState:
        """The state the controller acts on: the estimate, or the truth with ``state="true"``."""
        if self.stack.state == "estimated" and self.proprio.estimate is not None:
            return self.proprio.estimate
        return self.state()

    def drift(self, since_s: float = -math.inf) -> tuple[float, float, float]:
        """The estimator's drift against the truth (see :meth:`Proprioception.drift`)."""
        return self.proprio.drift(since_s)

    def begin_calibration(self, duration_s: float) -> None:
        """Hold the present pose for the next ``duration_s`` of stepping [s], commands ignored.

        The estimator learns its gyro bias while the body stands still (a real robot does this
        at boot); the walk and the mission call it with ``stack.calibration_s``.
        """
        st = self.controller_state()
        self._hold_q = st.q.copy()
        self._hold_standing = self.controller.mode == "locomotion"
        self._calibrate_until = self.time_s + duration_s

    def _start_estimate(self) -> None:
        """Start the estimate at the placed pose (the robot knows where it starts)."""
        mujoco.mj_forward(self.model, self.data)
        self.proprio.reset(self.data, self.time_s, self.state())

    # ------------------------------------------------------------------ body
    def state(self) -> RobotState:
        """The body's true state (the simulator is its own state estimator)."""
        d = self.data
        q = d.qpos[self._qadr : self._qadr + 7]
        rot = np.empty(9)
        mujoco.mju_quat2Mat(rot, q[3:7])
        r = rot.reshape(3, 3)
        v = d.qvel[self._vadr : self._vadr + 6]
        return RobotState(
            t=float(d.time),
            base_pos=np.array(q[0:3]),
            base_rot=r,
            base_vel=np.array(v[0:3]),
            base_omega=r @ v[3:6],
            q=np.array(d.qpos[self._jq]),
            qd=np.array(d.qvel[self._jv]),
            contact=self.foot_contacts(),
        )

    def foot_contacts(self) -> NDArray[np.bool_]:
        """Whether each foot (``LF, LH, RH, RF``) touches anything."""
        out = np.zeros(4, dtype=bool)
        d = self.data
        if d.ncon:
            legs = self._foot_of_geom[d.contact.geom[: d.ncon]]
            out[legs[legs >= 0]] = True
        return out

    def push(self, force_n: tuple[float, float, float], duration_s: float) -> None:
        """Apply a world-frame force at the trunk for ``duration_s`` [s] (then remove it)."""
        self.data.xfrc_applied[self._trunk, 0:3] = force_n
        self.step(duration_s)
        self.data.xfrc_applied[self._trunk, 0:3] = 0.0

    def stand_up(self) -> None:
        """Ask the controller to stand up."""
        self.controller.stand_up()

    def lie_down(self) -> None:
        """Ask the controller to lie down."""
        self.controller.lie_down()

    def _tick(self) -> None:
        d = self.data
        # positions, velocities, contacts and their sensors (encoders, gyro) at the present
        # time, then the estimate from them: after a whole mj_step the sensors would describe
        # the state one step before qpos (the swing feet 1-2 mm off); the accelerometer and the
        # foot pads are of the last step's dynamics, as a real IMU's and pad's readings are
        t0 = time.perf_counter()
        mujoco.mj_step1(self.model, d)
        self.physics_s += time.perf_counter() - t0
        estimated = self.stack.state == "estimated"
        if estimated:  # on the true state nothing reads the estimate: it is not run
            self.proprio.update(d, self.time_s)
        est = self.proprio.estimate if estimated else None
        # the truth only where it is read (the controller on state="true", the log, the drift)
        record_drift = estimated and self.steps_taken % 10 == 0
        need = est is None or self.recording or record_drift
        true_st = self.state() if need else None
        st = est if est is not None else self.state() if true_st is None else true_st
        planned = np.ones(4, dtype=bool)
        if self.time_s < self._calibrate_until:  # hold still: the estimator learns its biases
            cfg = self.controller.config
            tau = cfg.joint_kp * (self._hold_q - st.q) - cfg.joint_kd * st.qd
            if self._hold_standing:
                tau = tau + stand_feedforward(self.params, st.q, st.base_rot)
        else:
            out = self.controller.compute(st)
            tau, planned = out.tau, out.planned_contact
            if out.wbc_ms is not None:
                self.wbc_times_ms.append(out.wbc_ms)
        if self._all_motors:
            d.ctrl[self._ctrl_idx] = tau
        else:  # joints without a motor: the torque is applied as a generalised force
            d.qfrc_applied[self._jv] = 0.0
            d.ctrl[self._ctrl_idx] = tau[self._motor]
            d.qfrc_applied[self._free_dof] = tau[~self._motor]
        self._sync_events()
        if self.controller.needs_righting:
            self._right(self.state())
        if true_st is not None and self.recording:
            self.log.add(true_st, planned, self.controller.command, self.controller.gait.name)
        if true_st is not None and record_drift:
            self.proprio.record(true_st)
        t0 = time.perf_counter()
        mujoco.mj_step2(self.model, d)
        self.physics_s += time.perf_counter() - t0
        self.steps_taken += 1

    def _sync_events(self) -> None:
        ev = self.controller.events
        if len(ev) > len(self.events):
            self.events.extend(ev[len(self.events) :])

    def _right(self, st: RobotState) -> None:
        """Put a robot that fell on its side back on its belly (a simulator-only rescue)."""
        rpy = matrix_to_euler_zyx(st.base_rot)
        self._place((float(st.base_pos[0]), float(st.base_pos[1]), float(rpy[2])), lying=True)
        self.controller.events.append(Event(self.time_s, "righted", {"by": "simulator"}))
        self.controller.righted()
        self._sync_events()
        self._start_estimate()  # a rescued robot is told where it was put


__all__ = ["A1Body", "TerrainName", "WalkLog"]
