"""Compiling a :class:`~vrpc.world.Scenario` and an :class:`~vrpc.world.Episode` into MuJoCo.

The model is built with :class:`mujoco.MjSpec`: a floor plane, walls extruded from their polylines
(one box per segment, lengthened by half the thickness where two segments meet so corners are
closed and doorways keep their drawn width), furniture boxes, stairs as solid treads (one box per
tread from the floor up to its height), and one body per object of the episode. People are capsule
figures (legs, torso, arms, head) standing, or lying on the floor along their heading; cylinders and
boxes stand on the floor. Objects that move are mocap bodies that :class:`~vrpc.sim.world.SimWorld`
places from their motion scripts at the simulation clock.

Every geom of object ``i`` (its index in ``episode.objects``) maps to ``i`` in
:attr:`CompiledWorld.geom_object`; all other geoms map to :data:`~vrpc.robot.NO_OBJECT`. The
segmentation image uses this table.

Hooks for other bodies: ``robot="kinematic"`` adds the kinematic base's mocap body; ``robot=None``
leaves the robot out, and ``extra(spec)`` may add anything (the legged A1) before compilation.
"""

from __future__ import annotations

import hashlib
import itertools
import math
from collections.abc import Callable, Mapping
from dataclasses import dataclass
from typing import Literal

import mujoco
import numpy as np
from numpy.typing import NDArray
from shapely.geometry import LineString, Point

from vrpc.errors import ScenarioError
from vrpc.robot import NO_OBJECT
from vrpc.world.objects import (
    BoxShape,
    CylinderShape,
    ObjectInstance,
    PatrolMotion,
    PersonShape,
    ScriptMotion,
)
from vrpc.world.scenario import Episode, Scenario

RobotBody = Literal["kinematic"]

ROBOT_CAMERA = "vrpc_robot_camera"
"""Name of the perspective camera that renders the robot's view (placed per frame)."""
VIEW_CAMERA = "vrpc_view_camera"
"""Name of the perspective camera used for third-person views (placed per frame)."""
TOP_CAMERA = "vrpc_top_camera"
"""Name of the orthographic camera used for top views (placed per frame)."""
ROBOT_BODY = "vrpc_robot"
"""Name of the kinematic base's mocap body."""

NEAR_M = 0.05
"""Near clipping distance of every camera [m]."""

WALL_RGBA = (0.82, 0.80, 0.74, 1.0)
FLOOR_RGBA = (0.45, 0.47, 0.50, 1.0)
FURNITURE_RGBA = (0.55, 0.38, 0.22, 1.0)
STAIRS_RGBA = (0.62, 0.62, 0.66, 1.0)
ROBOT_RGBA = (0.15, 0.15, 0.17, 1.0)

_CLASS_RGBA: dict[str, tuple[float, float, float, float]] = {
    "doctor": (0.95, 0.95, 0.95, 1.0),
    "nurse": (0.25, 0.45, 0.85, 1.0),
    "patient": (0.35, 0.70, 0.45, 1.0),
    "can": (0.20, 0.55, 0.25, 1.0),
}


def class_rgba(cls: str) -> tuple[float, float, float, float]:
    """A fixed colour per object class (a hash of the name for classes without a set colour)."""
    if cls in _CLASS_RGBA:
        return _CLASS_RGBA[cls]
    h = hashlib.sha256(cls.encode()).digest()
    return (0.25 + 0.7 * h[0] / 255, 0.25 + 0.7 * h[1] / 255, 0.25 + 0.7 * h[2] / 255, 1.0)


@dataclass(frozen=True)
class PersonFigure:
    """The capsule figure of a person of height ``h`` and shoulder radius ``r`` [m].

    Proportions (fractions of the height) follow common anthropometric tables (e.g. Drillis and
    Contini 1966: hip at 0.53 h, shoulder at 0.82 h, head 0.13 h tall).
    """

    height: float
    radius: float

    def parts(self) -> list[tuple[str, tuple[float, ...], float]]:
        """``(kind, points, radius)`` in the figure frame (z up, feet at z = 0, facing +x).

        ``kind`` is ``"capsule"`` with ``points = (x0, y0, z0, x1, y1, z1)`` or ``"sphere"`` with
        ``points = (x, y, z)``.
        """
        h, r = self.height, self.radius
        leg_r, arm_r, torso_r, head_r = 0.045 * h, 0.035 * h, 0.55 * r, 0.065 * h
        hip, shoulder = 0.53 * h, 0.80 * h
        leg_y, arm_y = 0.45 * torso_r, r - arm_r
        return [
            ("capsule", (0.0, leg_y, leg_r, 0.0, leg_y, hip), leg_r),
            ("capsule", (0.0, -leg_y, leg_r, 0.0, -leg_y, hip), leg_r),
            ("capsule", (0.0, 0.0, hip, 0.0, 0.0, shoulder), torso_r),
            ("capsule", (0.0, arm_y, shoulder, 0.0, arm_y, 0.52 * h), arm_r),
            ("capsule", (0.0, -arm_y, shoulder, 0.0, -arm_y, 0.52 * h), arm_r),
            ("sphere", (0.0, 0.0, h - head_r), head_r),
        ]


@dataclass(frozen=True, eq=False)
class CompiledWorld:
    """A scenario's episode compiled into a MuJoCo model.

    Attributes:
        scenario: The scenario.
        episode: The episode (objects present, their starts).
        model: The compiled model.
        geom_object: Geom id → object index (``NO_OBJECT`` for walls, floor, robot, ...).
        object_body: Object index → body id.
        object_mocap: Object index → mocap id, or -1 for static objects.
        object_z: Object index → height of the body frame above z = 0 [m] (terrain under it).
        classes: Object index → class name (the segmentation class table).
        robot_mocap: Mocap id of the kinematic base, or -1 when the robot was left out.
        camera_ids: ``{"robot": id, "view": id, "top": id}`` of the placed-per-frame cameras.
        far_m: Far clipping distance [m].
    """

    scenario: Scenario
    episode: Episode
    model: mujoco.MjModel
    geom_object: NDArray[np.int32]
    object_body: tuple[int, ...]
    object_mocap: tuple[int, ...]
    object_z: tuple[float, ...]
    classes: Mapping[int, str]
    robot_mocap: int
    camera_ids: Mapping[str, int]
    far_m: float

    @property
    def objects(self) -> tuple[ObjectInstance, ...]:
        """The episode's objects (index = segmentation id)."""
        return self.episode.objects


def _quat_z(yaw: float) -> list[float]:
    return [math.cos(yaw / 2.0), 0.0, 0.0, math.sin(yaw / 2.0)]


def _wall_boxes(points: tuple[tuple[float, float], ...], thickness: float
                ) -> list[tuple[float, float, float, float]]:
    """``(cx, cy, length, yaw)`` per segment; joined ends lengthened by ``thickness / 2``."""
    closed = len(points) > 2 and math.dist(points[0], points[-1]) < 1e-9
    n = len(points) - 1
    out = []
    for i in range(n):
        (x0, y0), (x1, y1) = points[i], points[i + 1]
        length = math.dist((x0, y0), (x1, y1))
        if length < 1e-9:
            continue
        ux, uy = (x1 - x0) / length, (y1 - y0) / length
        ext0 = thickness / 2.0 if (i > 0 or closed) else 0.0
        ext1 = thickness / 2.0 if (i < n - 1 or closed) else 0.0
        ax, ay = x0 - ux * ext0, y0 - uy * ext0
        bx, by = x1 + ux * ext1, y1 + uy * ext1
        out.append(((ax + bx) / 2.0, (ay + by) / 2.0, length + ext0 + ext1, math.atan2(uy, ux)))
    return out


def _check_objects(scenario: Scenario, episode: Episode) -> None:
    """No object may stand in, or walk its script through, a wall or furniture."""
    obstacles = scenario.map.checker(0.0).inflated
    index = {o.id: i for i, o in enumerate(scenario.objects)}
    for obj in episode.objects:
        path = f"objects[{index.get(obj.id, -1)}]"
        motion = obj.motion
        points: list[tuple[str, tuple[float, float]]]
        if isinstance(motion, PatrolMotion):
            points = [(f"{path}.motion.waypoints[{k}]", p) for k, p in enumerate(motion.waypoints)]
            legs = [(points[k], points[(k + 1) % len(points)]) for k in range(len(points))]
        elif isinstance(motion, ScriptMotion):
            points = [(f"{path}.motion.keyframes[{k}]", (kx, ky))
                      for k, (_, kx, ky) in enumerate(motion.keyframes)]
            legs = list(itertools.pairwise(points))
        else:
            points, legs = [(f"{path}.position", obj.start)], []
        for where, (x, y) in points:
            if obstacles.covers(Point(x, y)):
                raise ScenarioError(where, f"({x:g}, {y:g}) of {obj.id!r} is inside a wall or "
                                    "furniture", scenario.source)
        for (where, a), (_, b) in legs:
            if obstacles.intersects(LineString([a, b])):
                raise ScenarioError(where, f"{obj.id!r} would walk through a wall or furniture "
                                    f"from ({a[0]:g}, {a[1]:g}) to ({b[0]:g}, {b[1]:g})",
                                    scenario.source)


def compile_world(
    scenario: Scenario,
    episode: Episode | None = None,
    *,
    robot: RobotBody | None = "kinematic",
    extra: Callable[[mujoco.MjSpec], None] | None = None,
    max_render_size: tuple[int, int] = (1280, 960),
) -> CompiledWorld:
    """Build the MuJoCo model of one episode of ``scenario``.

    Args:
        scenario: The scenario.
        episode: The drawn episode; ``scenario.episode(0)`` when ``None``.
        robot: ``"kinematic"`` adds the kinematic base's mocap body (``vrpc_robot``); ``None``
            leaves the robot to ``extra``.
        extra: Called with the :class:`mujoco.MjSpec` before compilation, to add bodies (the A1).
        max_render_size: Largest image ``(width, height)`` [px] any renderer of this model draws.

    Raises:
        ScenarioError: when an object stands inside a wall or furniture.
    """
    episode = scenario.episode(0) if episode is None else episode
    _check_objects(scenario, episode)
    world = scenario.map
    spec = mujoco.MjSpec()
    spec.modelname = f"vrpc_{scenario.name}"
    cam = scenario.robot.camera
    width = max(max_render_size[0], cam.width)
    height = max(max_render_size[1], cam.height)
    spec.visual.global_.offwidth = width
    spec.visual.global_.offheight = height
    spec.visual.quality.offsamples = 0
    # Coarser tessellation of capsules and spheres (default 28 slices, 16 stacks): software
    # rasterisers spend most of a small frame on triangles.
    spec.visual.quality.numslices = 12
    spec.visual.quality.numstacks = 6
    spec.visual.global_.ipd = 0.0
    spec.visual.headlight.ambient = [0.45, 0.45, 0.45]
    spec.visual.headlight.diffuse = [0.35, 0.35, 0.35]
    spec.visual.headlight.specular = [0.0, 0.0, 0.0]
    w, h = world.size
    diag = math.hypot(w, h)
    far = max(2.0 * diag, 4.0 * cam.range_m, 60.0)
    spec.stat.extent = 1.0
    spec.stat.center = [w / 2.0, h / 2.0, 0.0]
    spec.visual.map.znear = NEAR_M
    spec.visual.map.zfar = far

    wb = spec.worldbody
    light = wb.add_light()
    light.pos = [w / 2.0, h / 2.0, 20.0]
    light.dir = [0.3, 0.2, -1.0]
    light.castshadow = False
    light.diffuse = [0.5, 0.5, 0.5]
    light.specular = [0.0, 0.0, 0.0]
    light.type = mujoco.mjtLightType.mjLIGHT_DIRECTIONAL

    floor = wb.add_geom()
    floor.name = "floor"
    floor.type = mujoco.mjtGeom.mjGEOM_PLANE
    # The third size is the spacing of the grid the plane is drawn with [m]: a fine grid costs
    # hundreds of thousands of triangles per frame.
    floor.size = [w / 2.0 + 5.0, h / 2.0 + 5.0, 2.0]
    floor.pos = [w / 2.0, h / 2.0, 0.0]
    floor.rgba = list(FLOOR_RGBA)

    for i, wall in enumerate(world.walls):
        for j, (cx, cy, length, yaw) in enumerate(_wall_boxes(wall.points, wall.thickness)):
            g = wb.add_geom()
            g.name = f"wall_{i}_{j}"
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = [length / 2.0, wall.thickness / 2.0, wall.height / 2.0]
            g.pos = [cx, cy, wall.height / 2.0]
            g.quat = _quat_z(yaw)
            g.rgba = list(WALL_RGBA)

    for i, f in enumerate(world.furniture):
        g = wb.add_geom()
        g.name = f"furniture_{i}"
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        g.size = [f.size[0] / 2.0, f.size[1] / 2.0, f.height / 2.0]
        g.pos = [f.center[0], f.center[1], f.height / 2.0]
        g.quat = _quat_z(f.yaw)
        g.rgba = list(FURNITURE_RGBA)

    for i, stairs in enumerate(world.terrain):
        for j, ((cx, cy), (run, across), yaw, th) in enumerate(stairs.tread_boxes()):
            g = wb.add_geom()
            g.name = f"stairs_{i}_{j}"
            g.type = mujoco.mjtGeom.mjGEOM_BOX
            g.size = [run / 2.0, across / 2.0, th / 2.0]
            g.pos = [cx, cy, th / 2.0]
            g.quat = _quat_z(yaw)
            shade = 0.9 + 0.1 * (j % 2)
            g.rgba = [STAIRS_RGBA[0] * shade, STAIRS_RGBA[1] * shade, STAIRS_RGBA[2] * shade, 1.0]

    object_geom_names: list[list[str]] = []
    object_bodies: list[str] = []
    object_z: list[float] = []
    for i, obj in enumerate(episode.objects):
        body = wb.add_body()
        body.name = f"object_{i}_{obj.id}"
        moving = not obj.is_static
        body.mocap = moving
        x, y = obj.start
        z = world.height_at(x, y)
        body.pos = [x, y, z]
        body.quat = _quat_z(obj.heading_at(0.0))
        object_z.append(z)
        object_bodies.append(body.name)
        object_geom_names.append(_add_object_geoms(body, obj, i))

    robot_body_name = None
    if robot == "kinematic":
        robot_body_name = ROBOT_BODY
        _add_kinematic_body(spec, scenario)
    elif robot is not None:
        raise ValueError(f"unknown robot body {robot!r}; known: 'kinematic', None")

    for name, ortho in ((ROBOT_CAMERA, False), (VIEW_CAMERA, False), (TOP_CAMERA, True)):
        c = wb.add_camera()
        c.name = name
        c.orthographic = ortho
        c.ipd = 0.0
        c.fovy = cam.fov_deg if name == ROBOT_CAMERA else (max(w, h) if ortho else 60.0)
        c.pos = [w / 2.0, h / 2.0, 10.0]

    if extra is not None:
        extra(spec)

    model = spec.compile()
    geom_object = np.full(model.ngeom, NO_OBJECT, dtype=np.int32)
    for i, names in enumerate(object_geom_names):
        for n in names:
            geom_object[model.geom(n).id] = i
    bodies = tuple(int(model.body(n).id) for n in object_bodies)
    mocap = tuple(int(model.body_mocapid[b]) for b in bodies)
    robot_mocap = int(model.body_mocapid[model.body(robot_body_name).id]) if robot_body_name else -1
    cams = {"robot": int(model.camera(ROBOT_CAMERA).id), "view": int(model.camera(VIEW_CAMERA).id),
            "top": int(model.camera(TOP_CAMERA).id)}
    classes = {i: o.cls for i, o in enumerate(episode.objects)}
    return CompiledWorld(scenario, episode, model, geom_object, bodies, mocap, tuple(object_z),
                         classes, robot_mocap, cams, far)


def _add_object_geoms(body: mujoco.MjsBody, obj: ObjectInstance, index: int) -> list[str]:
    rgba = list(class_rgba(obj.cls))
    names: list[str] = []

    def geom(suffix: str) -> mujoco.MjsGeom:
        g = body.add_geom()
        g.name = f"object_{index}_{suffix}"
        g.rgba = rgba
        names.append(g.name)
        return g

    shape = obj.shape
    if isinstance(shape, PersonShape):
        fig = PersonFigure(shape.height, shape.radius)
        parts = fig.parts()
        lying = obj.posture == "lying"
        # Lying: the figure's z axis along the body's x (heading), resting on the floor.
        rest = max(r for _, _, r in parts)

        def to_body(px: float, py: float, pz: float) -> list[float]:
            if lying:
                return [pz - shape.height / 2.0, py, rest - px]
            return [px, py, pz]

        for k, (kind, pts, r) in enumerate(parts):
            g = geom(f"part{k}")
            if kind == "capsule":
                g.type = mujoco.mjtGeom.mjGEOM_CAPSULE
                g.fromto = [*to_body(*pts[:3]), *to_body(*pts[3:])]
                g.size = [r, 0.0, 0.0]
            else:
                g.type = mujoco.mjtGeom.mjGEOM_SPHERE
                g.pos = to_body(*pts)
                g.size = [r, 0.0, 0.0]
            if k == len(parts) - 1:
                g.rgba = [0.85, 0.70, 0.58, 1.0]  # head: skin tone
    elif isinstance(shape, CylinderShape):
        g = geom("cylinder")
        g.type = mujoco.mjtGeom.mjGEOM_CYLINDER
        g.size = [shape.radius, shape.height / 2.0, 0.0]
        g.pos = [0.0, 0.0, shape.height / 2.0]
    elif isinstance(shape, BoxShape):
        g = geom("box")
        g.type = mujoco.mjtGeom.mjGEOM_BOX
        sx, sy, sz = shape.size
        g.size = [sx / 2.0, sy / 2.0, sz / 2.0]
        g.pos = [0.0, 0.0, sz / 2.0]
    else:  # pragma: no cover - the loader admits only the three shapes
        raise ScenarioError("objects", f"unknown shape {shape!r}")
    return names


def _add_kinematic_body(spec: mujoco.MjSpec, scenario: Scenario) -> None:
    """A mocap body with an A1-sized trunk (0.366 × 0.094 m plan, Unitree spec) and four legs."""
    x, y, yaw = scenario.robot.start
    body = spec.worldbody.add_body()
    body.name = ROBOT_BODY
    body.mocap = True
    body.pos = [x, y, 0.0]
    body.quat = _quat_z(yaw)
    trunk = body.add_geom()
    trunk.name = "vrpc_robot_trunk"
    trunk.type = mujoco.mjtGeom.mjGEOM_BOX
    trunk.size = [0.183, 0.094, 0.057]
    trunk.pos = [0.0, 0.0, 0.30]
    trunk.rgba = list(ROBOT_RGBA)
    trunk.contype = 0
    trunk.conaffinity = 0
    for k, (lx, ly) in enumerate(((0.18, 0.13), (0.18, -0.13), (-0.18, 0.13), (-0.18, -0.13))):
        leg = body.add_geom()
        leg.name = f"vrpc_robot_leg{k}"
        leg.type = mujoco.mjtGeom.mjGEOM_CAPSULE
        leg.fromto = [lx, ly, 0.27, lx, ly, 0.02]
        leg.size = [0.02, 0.0, 0.0]
        leg.rgba = list(ROBOT_RGBA)
        leg.contype = 0
        leg.conaffinity = 0
