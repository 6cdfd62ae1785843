"""``A1Robot``: the legged Unitree A1 in a scenario's world, as a :class:`vrpc.robot.Robot`.

The scenario's episode is compiled into MuJoCo (:func:`~vrpc.sim.compile.compile_world`) with the
A1 attached (prefix ``a1/``) in place of the kinematic base; :class:`~vrpc.sim.a1.body.A1Body`
drives it with the locomotion controller (the planner, gait scheduler, swing legs, whole-body
control and state estimator that ``config.stack`` names). The robot walks
on the world's floor and stairs and touches its walls, furniture and people physically.

* :meth:`A1Robot.act` passes the twist (clamped to the gait's limits, and to the next gait's while
  a switch is pending) and the gait name to the controller, whose scheduler switches gait on the
  move at a safe phase.
* :meth:`A1Robot.step` advances physics (2 ms steps) in chunks of ``people_dt_s``; before each
  chunk the moving people are put where their scripts say (mocap bodies).
* :meth:`A1Robot.sense` returns the body's pose, velocity, gait and fall flag and, at the camera's
  rate (``scenario.robot.camera.hz`` on the simulation clock), depth and segmentation (and RGB when
  asked) rendered from the A1's head camera, which moves with the trunk (bobbing, pitching on the
  stairs). With ``faults`` (:class:`~vrpc.sim.faults.FaultConfig`, its own seeded stream) a due
  frame is dropped, depth gets noise (before the foothold map sees it) and the reported pose (with
  the camera pose it implies) gets noise; ``camera_drop`` alone sets the drop probability.
* Footholds and the trunk's height follow :class:`~vrpc.perceive.elevation.ElevationMap`: the
  prior map's terrain, and the depth camera's elevation grid where the map is silent.

Truth for the referee (never for the mind): :attr:`A1Robot.pose`, :meth:`A1Robot.truth_positions`,
:attr:`A1Robot.collisions`, :attr:`A1Robot.min_person_distance_m`, :attr:`A1Robot.falls`.
"""

from __future__ import annotations

import contextlib
import math
import time
from collections.abc import Mapping
from dataclasses import dataclass, field
from pathlib import Path
from typing import Any

import mujoco
import numpy as np

from vrpc.control.gait import get_gait
from vrpc.control.locomotion import LocomotionController
from vrpc.control.locomotion_types import LocomotionConfig
from vrpc.errors import ControlError
from vrpc.perceive.elevation import ElevationConfig, ElevationMap
from vrpc.robot import CameraIntrinsics, Channel, GaitName, Pose2D, SensorFrame, Twist
from vrpc.sim.a1.body import A1Body
from vrpc.sim.a1.model import TRUNK, attach_a1
from vrpc.sim.a1.stack import StackConfig
from vrpc.sim.compile import CompiledWorld, compile_world
from vrpc.sim.faults import FaultConfig, SensorFaults, moved_camera
from vrpc.sim.kinematic import Contact
from vrpc.sim.render import Renderer
from vrpc.sim.world import SimWorld
from vrpc.world.geometry import XY
from vrpc.world.objects import PersonShape
from vrpc.world.scenario import Episode, Scenario

PREFIX = "a1/"
"""Name prefix of the A1's bodies, joints and geoms in the scenario world."""

STAND_TRUNK_Z_M = 0.30
"""Trunk height above the floor at the start [m] (the controller settles it to its stand height)."""


@dataclass(frozen=True)
class A1RobotConfig:
    """Settings of :class:`A1Robot`.

    Attributes:
        channels: Camera channels rendered at each camera tick.
        locomotion: Controller settings.
        backend: QP backend of the convex MPC.
        people_dt_s: Period at which moving people are placed and contacts checked [s].
        depth_footholds: Fold depth frames into the foothold height map.
        elevation: The depth elevation grid's settings.
        settle_s: Time the robot steps in place at the start, before the first frame [s] (after
            the stack's standing calibration, ``stack.calibration_s``).
        mjcf: A user's robot MJCF with vrpc's A1 names instead of vrpc's A1.
        stack: The controller parts: planner, whole-body control, estimated or true state
            (:class:`~vrpc.sim.a1.stack.StackConfig`).
    """

    channels: tuple[Channel, ...] = ("depth", "segmentation")
    locomotion: LocomotionConfig = field(default_factory=LocomotionConfig)
    backend: str = "proxsuite"
    people_dt_s: float = 0.01
    depth_footholds: bool = True
    elevation: ElevationConfig = field(default_factory=ElevationConfig)
    settle_s: float = 0.3
    mjcf: str | Path | None = None
    stack: StackConfig = field(default_factory=StackConfig)


class A1Robot:
    """The legged A1 in a compiled scenario world; implements :class:`~vrpc.robot.Robot`.

    Args:
        scenario: The scenario (map, objects, robot block with start and camera).
        seed: Episode seed (objects' positions and presence; the camera-drop stream).
        video: Also render RGB at camera ticks (the mission video needs it).
        camera_drop: Probability that a due camera frame is dropped (when ``faults`` is not
            given).
        faults: Sensor faults: lost frames, depth noise, pose noise (overrides
            ``camera_drop``).
        config: Further settings.
        render: ``False`` creates no renderer (frames then carry no images).
        episode: An explicit episode instead of ``scenario.episode(seed)``.

    Attributes:
        compiled: The compiled world; ``world``: its state and clock.
        sim: The A1's simulation and controller (``sim.controller``, ``sim.events``).
        elevation: The foothold elevation map (prior map + depth).
        renderer: The camera's renderer (also draws the video's views), or ``None``.
        collisions: Contact onsets with walls, furniture or objects so far (truth).
        contacts: Each contact onset (truth).
        min_person_distance_m: Smallest centre-to-centre distance to a person so far [m] (truth).
        timing_s: Wall time spent per stage: ``render``, ``physics`` (MuJoCo), ``control``
            (controller without the planner), ``mpc`` (the contact-force planner), ``wbc`` (the
            whole-body QP), ``estimate`` (sensors and state estimator), ``elevation``.

    Raises:
        RenderError: when ``render`` and no headless OpenGL backend works.
    """

    def __init__(self, scenario: Scenario, seed: int = 0, *, video: bool = False,
                 camera_drop: float = 0.0, faults: FaultConfig | None = None,
                 config: A1RobotConfig | None = None, render: bool = True,
                 episode: Episode | None = None) -> None:
        cfg = config or A1RobotConfig()
        if video and "rgb" not in cfg.channels:
            cfg = A1RobotConfig(**{**cfg.__dict__, "channels": ("rgb", *cfg.channels)})
        self.config = cfg
        self.scenario = scenario
        x, y, yaw = (float(v) for v in scenario.robot.start)
        z0 = scenario.map.height_at(x, y) + STAND_TRUNK_Z_M

        def add_a1(spec: mujoco.MjSpec) -> None:
            spec.option.timestep = 0.002
            spec.option.integrator = mujoco.mjtIntegrator.mjINT_IMPLICITFAST
            attach_a1(spec, pos=(x, y, z0), yaw=yaw, prefix=PREFIX, mjcf=cfg.mjcf)

        self.compiled: CompiledWorld = compile_world(
            scenario, episode if episode is not None else scenario.episode(seed), robot=None,
            extra=add_a1)
        self.world = SimWorld(self.compiled)
        model, data = self.compiled.model, self.world.data
        cam = scenario.robot.camera
        self.intrinsics = CameraIntrinsics.from_fov(cam.width, cam.height, cam.fov_deg,
                                                    cam.range_m)
        self.elevation = ElevationMap(scenario.map, cfg.elevation,
                                           use_depth=cfg.depth_footholds)
        self.sim = A1Body.in_world(model, data, PREFIX, terrain_height=self.elevation,
                                  gait="trot", config=cfg.locomotion, backend=cfg.backend,
                                  intrinsics=self.intrinsics, start=(x, y, yaw),
                                  blas_threads=None, stack=cfg.stack, mjcf=cfg.mjcf)
        self._blas = _blas_limiter()
        self.renderer: Renderer | None = (Renderer(self.world, max(640, cam.width),
                                                   max(480, cam.height)) if render else None)
        self._period = 1.0 / cam.hz
        self._next_frame_t = 0.0
        self._faults = SensorFaults(faults if faults is not None else FaultConfig(
            drop_probability=float(camera_drop), seed=seed + 7919))
        self._gait: GaitName = "trot"
        self.collisions = 0
        self.contacts: list[Contact] = []
        self.min_person_distance_m = math.inf
        self._bumped = False
        self._in_contact = False
        self.timing_s: dict[str, float] = {"render": 0.0, "physics": 0.0, "control": 0.0,
                                           "mpc": 0.0, "wbc": 0.0, "estimate": 0.0,
                                           "elevation": 0.0}
        self._wbc_ms_seen = 0
        self._index_geoms()
        objs = self.compiled.objects
        self._people = [i for i, o in enumerate(objs) if isinstance(o.shape, PersonShape)]
        self._mpc_ms_seen = 0
        # the body's clock (and the people's scripts) start after the settling
        self._time0 = float(data.time)
        settle = cfg.settle_s + cfg.stack.calibration_s
        self.sim.begin_calibration(cfg.stack.calibration_s)
        if settle > 0:
            self._time0 += round(settle / model.opt.timestep) * float(model.opt.timestep)
            self._advance(self._time0 - float(data.time))
        self.world.set_time(self.time_s)

    # -- geometry tables
    def _index_geoms(self) -> None:
        m = self.compiled.model
        trunk = m.body(PREFIX + TRUNK).id
        robot_bodies = {b for b in range(m.nbody) if _under(m, b, trunk)}
        self._robot_geom = np.array([int(m.geom_bodyid[g]) in robot_bodies
                                     for g in range(m.ngeom)], dtype=bool)
        ground = np.zeros(m.ngeom, dtype=bool)
        for g in range(m.ngeom):
            name = m.geom(g).name
            if name == "floor" or name.startswith("stairs_"):
                ground[g] = True
        self._ground_geom = ground

    # -- Robot protocol
    @property
    def time_s(self) -> float:
        """The body's clock [s] (zero after the initial settling)."""
        return float(self.world.data.time) - self._time0

    @property
    def t0_s(self) -> float:
        """Physics time at which the body's clock starts [s] (``sim.events`` carry physics time)."""
        return self._time0

    @property
    def pose(self) -> Pose2D:
        """The trunk's true planar pose (truth: the mind reads it only through a frame)."""
        st = self.sim.state()
        r = st.base_rot
        return Pose2D(float(st.base_pos[0]), float(st.base_pos[1]),
                      math.atan2(float(r[1, 0]), float(r[0, 0])))

    @property
    def gait(self) -> GaitName:
        """The gait the scheduler is running now."""
        return "walk" if self.sim.controller.gait.name == "walk" else "trot"

    @property
    def falls(self) -> int:
        """Fall events of the controller so far (truth)."""
        return sum(1 for e in self.sim.events if e.kind == "fall")

    def act(self, twist: Twist, gait: GaitName) -> None:
        """Set the command: the twist within the gait's limits and the gait to switch to.

        The planar velocity ``(vx, vy)`` is scaled down as a whole into the limits of the gait
        asked for and of the gait running (a pending switch), keeping its direction; the yaw
        rate is clamped. (How fast to go on stairs is the gait policy's decision.)

        Raises:
            ControlError: for an unknown gait or a non-finite twist.
        """
        if not all(math.isfinite(v) for v in twist.as_tuple()):
            raise ControlError(f"non-finite twist {twist}")
        vx, vy, wz = twist.as_tuple()
        for lim in (get_gait(gait).limits, self.sim.controller.gait.limits):
            # scale the planar velocity as a whole, so a side-step keeps its direction
            vx, vy, wz = lim.fit(Twist(vx, vy, wz)).as_tuple()
        self._gait = gait
        self.sim.controller.set_command(vx, vy, wz, gait)

    def step(self, duration_s: float) -> None:
        """Advance physics, control and the people by ``duration_s`` [s]."""
        if duration_s > 0:
            self._advance(duration_s)

    def sense(self) -> SensorFrame:
        """The frame now; images only at camera ticks (see the module docstring)."""
        base = self.sim.sense()
        t = self.time_s
        rgb = depth = seg = None
        pose_cv = None
        dropped = False
        if t >= self._next_frame_t - 1e-9:
            self._next_frame_t = (math.floor(t / self._period + 1e-9) + 1) * self._period
            if self._faults.drop():
                dropped = True
            elif self.renderer is not None and base.camera_pose is not None:
                pose_cv = base.camera_pose  # what the robot believes (the estimate's)
                cam = self.scenario.robot.camera
                t0 = time.perf_counter()
                self.world.mark_dirty()
                # the images are taken where the camera truly is
                im = self.renderer.render(self.sim.true_camera_pose(), cam.width, cam.height,
                                          fovy_deg=cam.fov_deg, channels=self.config.channels,
                                          range_m=cam.range_m, camera="robot")
                t1 = time.perf_counter()
                rgb, depth, seg = im.rgb, im.depth, im.segmentation
                depth = self._faults.depth(depth)
                if depth is not None and self.config.depth_footholds:
                    self.elevation.update(depth, self.intrinsics, pose_cv, base.pose.xy)
                self.timing_s["render"] += t1 - t0
                self.timing_s["elevation"] += time.perf_counter() - t1
        bumped, self._bumped = self._bumped, False
        classes: Mapping[int, str] | None = dict(self.compiled.classes) if seg is not None \
            else None
        pose = self._faults.pose(base.pose)
        pose_cv = moved_camera(pose_cv, base.pose, pose)
        return SensorFrame(
            t=t, pose=pose, intrinsics=self.intrinsics, base_height_m=base.base_height_m,
            velocity=base.velocity, camera_pose=pose_cv, rgb=rgb, depth=depth, segmentation=seg,
            segmentation_classes=classes, gait=base.gait, bumped=bumped, fallen=base.fallen,
            dropped=dropped)

    # -- truth and helpers
    def truth_positions(self, t: float | None = None) -> dict[str, XY]:
        """Object id → true position at ``t`` [s] on the body's clock (default: now) [m]."""
        return self.world.truth_positions(t)

    def push(self, force_n: tuple[float, float, float], duration_s: float) -> None:
        """Push the trunk with a world-frame force [N] for ``duration_s`` [s] (then let go)."""
        d = self.world.data
        trunk = self.compiled.model.body(PREFIX + TRUNK).id
        d.xfrc_applied[trunk, 0:3] = force_n
        try:
            self._advance(duration_s)
        finally:
            d.xfrc_applied[trunk, 0:3] = 0.0

    def close(self) -> None:
        """Free the renderer (idempotent)."""
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    def __enter__(self) -> A1Robot:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    def _advance(self, duration_s: float) -> None:
        dt_phys = float(self.compiled.model.opt.timestep)
        n_total = max(1, round(duration_s / dt_phys))
        chunk = max(1, round(self.config.people_dt_s / dt_phys))
        ctrl = self.sim.controller
        done = 0
        with self._blas.limit(limits=1) if self._blas is not None else contextlib.nullcontext():
            while done < n_total:
                done += self._chunk(min(chunk, n_total - done), dt_phys, ctrl)
        self.world.mark_dirty()

    def _chunk(self, k: int, dt_phys: float, ctrl: LocomotionController) -> int:
        """``k`` physics steps with the people placed at their end; contacts and distances."""
        d = self.world.data
        p = self.pose  # the walkers see the robot where the chunk starts
        self.world.advance_people(max(0.0, float(d.time) + k * dt_phys - self._time0), p.xy,
                                  self.scenario.robot.radius_m)
        t0 = time.perf_counter()
        phys0 = self.sim.physics_s
        est0 = self.sim.proprio.wall_s
        self.sim.step(k * dt_phys)
        wall = time.perf_counter() - t0
        phys = self.sim.physics_s - phys0
        mpc_ms = ctrl.mpc_times_ms
        new = mpc_ms[self._mpc_ms_seen:]
        self._mpc_ms_seen = len(mpc_ms)
        mpc = 1e-3 * float(sum(new))
        wbc_ms = self.sim.wbc_times_ms
        wbc = 1e-3 * float(sum(wbc_ms[self._wbc_ms_seen:]))
        self._wbc_ms_seen = len(wbc_ms)
        est = self.sim.proprio.wall_s - est0
        self.timing_s["mpc"] += mpc
        self.timing_s["wbc"] += wbc
        self.timing_s["estimate"] += est
        self.timing_s["physics"] += phys
        self.timing_s["control"] += max(0.0, wall - phys - mpc - wbc - est)
        self._check_contacts()
        self._track_people()
        return k

    def _check_contacts(self) -> None:
        d = self.world.data
        touched: str | None = None
        for k in range(d.ncon):
            c = d.contact[k]
            g1, g2 = int(c.geom1), int(c.geom2)
            if self._robot_geom[g1] == self._robot_geom[g2]:
                continue
            other = g2 if self._robot_geom[g1] else g1
            if self._ground_geom[other]:
                continue
            obj = int(self.compiled.geom_object[other])
            touched = self.compiled.objects[obj].id if obj >= 0 else "obstacle"
            break
        if touched is not None:
            self._bumped = True
            if not self._in_contact:
                self.collisions += 1
                p = self.pose
                self.contacts.append(Contact(self.time_s, touched, (p.x, p.y)))
        self._in_contact = touched is not None

    def _track_people(self) -> None:
        if not self._people:
            return
        truth = self.world.truth_positions()
        p = self.pose
        objs = self.compiled.objects
        dmin = min(math.dist(p.xy, truth[objs[i].id]) for i in self._people)
        self.min_person_distance_m = min(self.min_person_distance_m, dmin)


def _blas_limiter() -> Any:
    """A threadpoolctl controller (BLAS pinned to one thread while stepping), or ``None``."""
    try:
        from threadpoolctl import ThreadpoolController
    except ImportError:  # threadpoolctl comes with scikit-learn; without it, no limit
        return None
    return ThreadpoolController()


def _under(model: mujoco.MjModel, body: int, root: int) -> bool:
    while body > 0:
        if body == root:
            return True
        body = int(model.body_parentid[body])
    return False


__all__ = ["PREFIX", "A1Robot", "A1RobotConfig"]
