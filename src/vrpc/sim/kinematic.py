"""The kinematic base: moves as commanded, within limits, and never through obstacles.

Each :meth:`KinematicBase.step` integrates the commanded twist in substeps of ``dt_s``. Per substep
the body velocity moves toward the command, clamped to the gait's velocity limits (the one table,
:data:`vrpc.control.gait.GAITS`), by at most the
gait's acceleration limits; the pose integrates it (midpoint yaw). A move is refused when the
new footprint (a disc of ``scenario.robot.radius_m``) would touch a wall, furniture or the map's
edge, or get closer to an object than before while overlapping it (objects: discs of their footprint
radius; boxes: their rectangle, turned to their heading; lying people: capsules along their
heading). A refused move is shortened by bisection to the
contact, the velocity drops to zero, and a contact starts: ``collisions`` counts contact onsets
and the next :class:`~vrpc.robot.SensorFrame` has ``bumped=True``. The base's height follows the
terrain under its centre (stairs up and down).

Camera frames: the camera runs at ``scenario.robot.camera.hz`` on the simulation clock. A
:meth:`KinematicBase.sense` call at or after a camera tick renders the channels configured (one
frame per tick, at the time of the call); between ticks frames carry no images (``camera_pose``,
``rgb``, ``depth``, ``segmentation`` are ``None``, ``dropped=False``). With fault injection
(:mod:`vrpc.sim.faults`, its own seeded stream) a due frame is dropped with probability
``drop_probability`` (``dropped=True``, no images), depth gets noise, and the reported pose (and the
camera pose it implies) gets noise on top of the odometry.

Pose: a frame's ``pose`` (and its ``camera_pose``) is the base's odometry, integrated from its
motion with a small drift (:mod:`vrpc.sim.odometry`, ``KinematicConfig.odometry``); the true pose
is :attr:`KinematicBase.pose`, for the referee only.
"""

from __future__ import annotations

import math
from collections.abc import Mapping
from dataclasses import dataclass, field

import numpy as np

from vrpc.control.gait import GAITS
from vrpc.errors import ControlError
from vrpc.robot import CameraIntrinsics, Channel, GaitName, Pose2D, SensorFrame, Twist
from vrpc.sim.camera import CameraMount, camera_pose
from vrpc.sim.compile import CompiledWorld, compile_world
from vrpc.sim.faults import FaultConfig, SensorFaults, moved_camera
from vrpc.sim.odometry import Odometry, OdometryConfig
from vrpc.sim.render import ALL_CHANNELS, Renderer
from vrpc.sim.world import SimWorld
from vrpc.world.geometry import XY
from vrpc.world.objects import BoxShape, PersonShape
from vrpc.world.scenario import Episode, Scenario


@dataclass(frozen=True)
class Accelerations:
    """How fast the kinematic base changes its velocity in one gait (its speeds are the gait's).

    Attributes:
        ax_max: Largest forward acceleration/deceleration [m/s²].
        ay_max: Largest sideways acceleration [m/s²].
        alpha_max: Largest yaw acceleration [rad/s²].
    """

    ax_max: float
    ay_max: float
    alpha_max: float


TROT_ACCEL = Accelerations(1.5, 1.0, 3.0)
"""Trot: brisk (the A1 trots up to about 1 m/s indoors under convex MPC, Di Carlo et al. 2018)."""
WALK_ACCEL = Accelerations(0.8, 0.5, 2.0)
"""Walk: slow and careful (crowds, stairs)."""


@dataclass(frozen=True)
class KinematicConfig:
    """Configuration of :class:`KinematicBase`.

    Attributes:
        accelerations: Acceleration limits per gait name (the velocity limits are the gait's
            own, :data:`vrpc.control.gait.GAITS`).
        dt_s: Integration substep [s].
        mount: Camera mounting on the base.
        channels: Camera channels rendered at each camera tick.
        faults: Fault injection.
        standing_height_m: Height of the trunk's centre above the floor (reported as
            ``base_height_m`` on top of the terrain height) [m].
        odometry: How the reported pose drifts from the truth
            (:meth:`OdometryConfig.exact` for none).
    """

    accelerations: Mapping[str, Accelerations] = field(
        default_factory=lambda: {"trot": TROT_ACCEL, "walk": WALK_ACCEL})
    dt_s: float = 0.01
    mount: CameraMount = field(default_factory=CameraMount)
    channels: tuple[Channel, ...] = ALL_CHANNELS
    faults: FaultConfig = field(default_factory=FaultConfig)
    standing_height_m: float = 0.30
    odometry: OdometryConfig = field(default_factory=OdometryConfig)


@dataclass(frozen=True)
class Contact:
    """One contact onset: time [s], what was touched (``"obstacle"`` or an object id), where."""

    t: float
    what: str
    position: XY


class KinematicBase:
    """A kinematic robot in a compiled MuJoCo world; implements :class:`~vrpc.robot.Robot`.

    Args:
        scenario: The scenario (map, robot block with start, radius and camera).
        seed: Episode seed (objects' positions and presence).
        config: Limits, substep, camera mounting, channels, faults.
        render: ``False`` skips creating the renderer (frames then carry no images).
        episode: An explicit episode instead of ``scenario.episode(seed)``.

    Attributes:
        compiled: The compiled world; ``world``: its state and clock (truth: reports, tests).
        renderer: The camera's renderer, or ``None``.
        odometry: The base's drifting pose estimate (what its frames report as ``pose``).
        collisions: Contact onsets so far (truth).
        contacts: Each contact onset (truth).
        min_person_distance_m: Smallest centre-to-centre distance to a person at any substep
            so far [m] (truth; ``inf`` before the first step or without people).

    Raises:
        RenderError: when ``render`` and no headless OpenGL backend works.
    """

    def __init__(self, scenario: Scenario, seed: int = 0, *,
                 config: KinematicConfig | None = None, render: bool = True,
                 episode: Episode | None = None) -> None:
        self.scenario = scenario
        self.config = config or KinematicConfig()
        cam = scenario.robot.camera
        self.compiled: CompiledWorld = compile_world(
            scenario, episode if episode is not None else scenario.episode(seed),
            robot="kinematic")
        self.world = SimWorld(self.compiled)
        self.intrinsics = CameraIntrinsics.from_fov(cam.width, cam.height, cam.fov_deg,
                                                    cam.range_m)
        self.renderer: Renderer | None = (Renderer(self.world, cam.width, cam.height)
                                          if render else None)
        self._checker = scenario.map.checker(scenario.robot.radius_m)
        self._radius = scenario.robot.radius_m
        x, y, yaw = scenario.robot.start
        self._x, self._y, self._yaw = float(x), float(y), float(yaw)
        self._v = np.zeros(3)
        self._cmd = Twist()
        self._gait: GaitName = "trot"
        self._t = 0.0
        self._next_frame_t = 0.0
        self._period = 1.0 / cam.hz
        self._bumped = False
        self._in_contact = False
        self.collisions = 0
        self.contacts: list[Contact] = []
        self.min_person_distance_m = math.inf
        self._faults = SensorFaults(self.config.faults)
        objs = self.compiled.objects
        self._obj_static = np.array([o.is_static for o in objs], dtype=bool)
        self._obj_radius = np.array([self._object_radius(i) for i in range(len(objs))])
        self._obj_lying = np.array([o.posture == "lying" and isinstance(o.shape, PersonShape)
                                    for o in objs], dtype=bool)
        self._obj_xy = np.array([o.start for o in objs], dtype=float).reshape(-1, 2)
        self._obj_person = np.array([isinstance(o.shape, PersonShape) for o in objs], dtype=bool)
        self._obj_heading = np.array([o.heading_at(0.0) for o in objs], dtype=float)
        self._obj_box = np.array([isinstance(o.shape, BoxShape) for o in objs], dtype=bool)
        self._obj_half = np.array([(o.shape.size[0] / 2.0, o.shape.size[1] / 2.0)
                                   if isinstance(o.shape, BoxShape) else (0.0, 0.0)
                                   for o in objs], dtype=float).reshape(-1, 2)
        self._lying_index = [int(i) for i in np.flatnonzero(self._obj_lying)]
        self._box_index = np.flatnonzero(self._obj_box)
        self.odometry = Odometry(self.pose, self.config.odometry)
        self._place()

    # -- Robot protocol
    @property
    def time_s(self) -> float:
        """The simulation clock [s]."""
        return self._t

    @property
    def pose(self) -> Pose2D:
        """The base's true pose (truth: the mind reads it only through a frame)."""
        return Pose2D(self._x, self._y, self._yaw)

    @property
    def velocity(self) -> Twist:
        """The body-frame velocity now."""
        return Twist(float(self._v[0]), float(self._v[1]), float(self._v[2]))

    @property
    def gait(self) -> GaitName:
        """The gait in use."""
        return self._gait

    def act(self, twist: Twist, gait: GaitName) -> None:
        """Set the command (clamped to the gait's limits while stepping).

        Raises:
            ControlError: for a gait this body has no limits for, or a non-finite command.
        """
        if gait not in GAITS or gait not in self.config.accelerations:
            raise ControlError(f"unknown gait {gait!r}; known: {', '.join(GAITS)}")
        if not all(math.isfinite(v) for v in twist.as_tuple()):
            raise ControlError(f"non-finite twist {twist}")
        self._cmd = twist
        self._gait = gait

    def step(self, duration_s: float) -> None:
        """Advance the clock, the people and the base by ``duration_s`` [s]."""
        if duration_s <= 0:
            return
        n = max(1, math.ceil(duration_s / self.config.dt_s - 1e-9))
        dt = duration_s / n
        cmd = np.array(GAITS[self._gait].limits.clamp(*self._cmd.as_tuple()))
        a = self.config.accelerations[self._gait]
        acc = np.array([a.ax_max, a.ay_max, a.alpha_max]) * dt
        t0 = self._t
        for k in range(n):
            t = t0 + (k + 1) * dt
            self._update_objects(t)
            self._v += np.clip(cmd - self._v, -acc, acc)
            before = self.pose
            touched = self._move(dt)
            self.odometry.integrate(before, self.pose)
            self._contact(touched, t)
            if self._obj_person.any():
                d = self._obj_xy[self._obj_person] - (self._x, self._y)
                self.min_person_distance_m = min(self.min_person_distance_m,
                                                 float(np.hypot(d[:, 0], d[:, 1]).min()))
        self._t = t0 + duration_s
        self.world.set_time(self._t)
        self._place()

    def sense(self) -> SensorFrame:
        """The frame now; images only at camera ticks (see the module docstring)."""
        t = self._t
        floor = self.scenario.map.height_at(self._x, self._y)
        est = self.odometry.pose
        rgb = depth = seg = None
        pose_cv = None
        dropped = False
        if t >= self._next_frame_t - 1e-9:
            self._next_frame_t = (math.floor(t / self._period + 1e-9) + 1) * self._period
            if self._faults.drop():
                dropped = True
            elif self.renderer is not None:
                true_cv = camera_pose(self._x, self._y, floor, self._yaw, self.config.mount)
                pose_cv = camera_pose(est.x, est.y, floor, est.yaw, self.config.mount)
                cam = self.scenario.robot.camera
                im = self.renderer.render(true_cv, cam.width, cam.height, fovy_deg=cam.fov_deg,
                                          channels=self.config.channels, range_m=cam.range_m,
                                          camera="robot")
                rgb, depth, seg = im.rgb, im.depth, im.segmentation
                depth = self._faults.depth(depth)
        bumped, self._bumped = self._bumped, False
        pose = self._faults.pose(est)
        pose_cv = moved_camera(pose_cv, est, pose)
        return SensorFrame(
            t=t, pose=pose, intrinsics=self.intrinsics,
            base_height_m=floor + self.config.standing_height_m, velocity=self.velocity,
            camera_pose=pose_cv, rgb=rgb, depth=depth, segmentation=seg,
            segmentation_classes=dict(self.compiled.classes) if seg is not None else None,
            gait=self._gait, bumped=bumped, dropped=dropped)

    # -- truth for reports and tests
    def truth_positions(self, t: float | None = None) -> dict[str, XY]:
        """Object id → true position at ``t`` [s] (default: now) [m]."""
        return self.world.truth_positions(t)

    def set_pose(self, x: float, y: float, yaw: float) -> None:
        """Teleport the base (tests, scripted starts); the velocity drops to zero.

        The odometry restarts from the new pose (the body is told where it is).
        """
        self._x, self._y, self._yaw = float(x), float(y), float(yaw)
        self._v[:] = 0.0
        self.odometry.reset(self.pose)
        self._place()

    def close(self) -> None:
        """Free the renderer (idempotent)."""
        if self.renderer is not None:
            self.renderer.close()
            self.renderer = None

    def __enter__(self) -> KinematicBase:
        return self

    def __exit__(self, *exc: object) -> None:
        self.close()

    # -- internals
    def _object_radius(self, i: int) -> float:
        o = self.compiled.objects[i]
        if o.posture == "lying" and isinstance(o.shape, PersonShape):
            return o.shape.radius
        if isinstance(o.shape, BoxShape):
            return 0.0  # its distance is to the rectangle itself
        return o.radius

    def _place(self) -> None:
        self.world.set_robot_pose(self._x, self._y, self.scenario.map.height_at(self._x, self._y),
                                  self._yaw)

    def _update_objects(self, t: float) -> None:
        self.world.walkers.advance(t, (self._x, self._y), self.scenario.robot.radius_m)
        for i in range(len(self.compiled.objects)):
            if not self._obj_static[i]:
                self._obj_xy[i] = self.world.object_xy(i, t)
                if self._obj_lying[i] or self._obj_box[i]:
                    self._obj_heading[i] = self.world.object_heading(i, t)

    def _object_clearance(self, x: float, y: float) -> tuple[float, int]:
        """Smallest gap between the footprint and any object [m] (negative: overlap), and which."""
        if len(self._obj_xy) == 0:
            return math.inf, -1
        d = self._obj_xy - (x, y)
        dist = np.hypot(d[:, 0], d[:, 1])
        if self._lying_index:
            for i in self._lying_index:
                o = self.compiled.objects[i]
                assert isinstance(o.shape, PersonShape)
                half = o.shape.height / 2.0 - o.shape.radius
                c, s = math.cos(self._obj_heading[i]), math.sin(self._obj_heading[i])
                along = max(-half, min(half, -(d[i, 0] * c + d[i, 1] * s)))
                qx, qy = self._obj_xy[i, 0] + along * c, self._obj_xy[i, 1] + along * s
                dist[i] = math.hypot(x - qx, y - qy)
        if len(self._box_index):  # signed distance to each box's rectangle, in its own frame
            b = self._box_index
            c, s = np.cos(self._obj_heading[b]), np.sin(self._obj_heading[b])
            db = d[b]
            ox = np.abs(db[:, 0] * c + db[:, 1] * s) - self._obj_half[b, 0]
            oy = np.abs(db[:, 0] * s - db[:, 1] * c) - self._obj_half[b, 1]
            dist[b] = np.hypot(np.maximum(ox, 0.0), np.maximum(oy, 0.0)) + np.minimum(
                np.maximum(ox, oy), 0.0)
        gap = dist - self._obj_radius - self._radius
        j = int(np.argmin(gap))
        return float(gap[j]), j

    def _pose_after(self, dt: float, f: float) -> tuple[float, float, float]:
        vx, vy, wz = (float(v) for v in self._v)
        mid = self._yaw + 0.5 * wz * dt * f
        c, s = math.cos(mid), math.sin(mid)
        return (self._x + (c * vx - s * vy) * dt * f, self._y + (s * vx + c * vy) * dt * f,
                self._yaw + wz * dt * f)

    def _move(self, dt: float) -> str | None:
        """Move by one substep; the name of what was touched, or ``None``.

        A pose is allowed when its centre is free of walls and it overlaps no object more than
        the pose it starts from does (so a robot already touching something may back out). The
        clearance at the start pose is needed only when the new pose overlaps, so it is
        computed only then.
        """
        start_gap: float | None = None

        def gap_now() -> float:
            nonlocal start_gap
            if start_gap is None:
                start_gap = self._object_clearance(self._x, self._y)[0]
            return start_gap

        def allowed(px: float, py: float) -> tuple[bool, str, float]:
            if not self._checker.point_free(px, py):
                return False, "obstacle", math.inf
            gap, j = self._object_clearance(px, py)
            if gap < 0 and gap < gap_now() - 1e-12:
                return False, self.compiled.objects[j].id, gap
            return True, (self.compiled.objects[j].id if gap < 0 else ""), gap

        x, y, yaw = self._pose_after(dt, 1.0)
        ok, what, gap = allowed(x, y)
        if ok:
            touched = what if gap < 0 and gap_now() < 0 else None
            self._x, self._y, self._yaw = x, y, _wrap(yaw)
            return touched
        lo, hi = 0.0, 1.0
        for _ in range(12):
            mid = 0.5 * (lo + hi)
            if allowed(*self._pose_after(dt, mid)[:2])[0]:
                lo = mid
            else:
                hi = mid
        x, y, yaw = self._pose_after(dt, lo)
        self._x, self._y, self._yaw = x, y, _wrap(yaw)
        self._v[:] = 0.0
        return what

    def _contact(self, touched: str | None, t: float) -> None:
        if touched is not None:
            self._bumped = True
            if not self._in_contact:
                self.collisions += 1
                self.contacts.append(Contact(t, touched, (self._x, self._y)))
        self._in_contact = touched is not None


def _wrap(a: float) -> float:
    return (a + math.pi) % (2.0 * math.pi) - math.pi
