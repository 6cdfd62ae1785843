"""Synthetic RGB-D frames by numpy ray casting, for testing and benchmarking perception.

A :class:`SyntheticScene` holds analytic shapes (boxes, finite cylinders, spheres, the floor
``z = 0`` and stairs made of boxes); :func:`render_frame` casts one ray per pixel centre and returns
a :class:`vrpc.robot.SensorFrame` with depth (optionally noisy), an instance-segmentation image and
its class table, what a simulator would deliver. Nothing here reads or needs :mod:`vrpc.sim`.

Shapes are given in the map frame (z up). Objects (``cls`` not ``None``) get a segmentation index;
scenery (walls, floor, stairs) shows as :data:`vrpc.robot.NO_OBJECT`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np
from numpy.typing import NDArray

from vrpc.perceive.camera import pixel_rays
from vrpc.robot import NO_OBJECT, CameraIntrinsics, Pose2D, SensorFrame

FloatArray = NDArray[np.float64]
_INF = np.inf


def _rot_z(yaw: float) -> FloatArray:
    c, s = math.cos(yaw), math.sin(yaw)
    return np.array([[c, -s, 0.0], [s, c, 0.0], [0.0, 0.0, 1.0]])


@dataclass(frozen=True)
class Box:
    """An oriented box.

    Attributes:
        center: Centre ``(x, y, z)`` in the map frame [m].
        size: Full edge lengths ``(sx, sy, sz)`` in the box frame [m].
        yaw: Rotation about map z [rad].
        cls: Object class, or ``None`` for scenery.
    """

    center: tuple[float, float, float]
    size: tuple[float, float, float]
    yaw: float = 0.0
    cls: str | None = None

    def intersect(self, origin: FloatArray, dirs: FloatArray) -> FloatArray:
        """Ray parameter of the first hit (``inf`` for a miss) for rays ``origin + t · dirs``."""
        r = _rot_z(self.yaw)
        o = (origin - np.asarray(self.center)) @ r
        d = dirs @ r
        half = 0.5 * np.asarray(self.size)
        with np.errstate(divide="ignore", invalid="ignore"):
            inv = 1.0 / d
            t1 = (-half - o) * inv
            t2 = (half - o) * inv
        tmin = np.nanmax(np.minimum(t1, t2), axis=-1)
        tmax = np.nanmin(np.maximum(t1, t2), axis=-1)
        hit = (tmax >= tmin) & (tmax > 0)
        t = np.where(tmin > 0, tmin, tmax)
        return np.where(hit, t, _INF)


@dataclass(frozen=True)
class Cylinder:
    """A finite solid cylinder, vertical or (with ``axis`` horizontal) lying.

    Attributes:
        base: Centre of the bottom disc (map frame) [m].
        radius: Radius [m].
        height: Length along the axis [m].
        axis: Unit direction of the axis in the map frame (default vertical).
        cls: Object class, or ``None``.
    """

    base: tuple[float, float, float]
    radius: float
    height: float
    axis: tuple[float, float, float] = (0.0, 0.0, 1.0)
    cls: str | None = None

    def _frame(self) -> FloatArray:
        a = np.asarray(self.axis, dtype=np.float64)
        a /= np.linalg.norm(a)
        helper = np.array([1.0, 0.0, 0.0]) if abs(a[0]) < 0.9 else np.array([0.0, 1.0, 0.0])
        e1 = np.cross(a, helper)
        e1 /= np.linalg.norm(e1)
        e2 = np.cross(a, e1)
        return np.stack([e1, e2, a], axis=1)  # columns: local x, y, z in map

    def intersect(self, origin: FloatArray, dirs: FloatArray) -> FloatArray:
        """Ray parameter of the first hit (``inf`` for a miss)."""
        r = self._frame()
        o = (origin - np.asarray(self.base)) @ r
        d = dirs @ r
        a = d[..., 0] ** 2 + d[..., 1] ** 2
        b = 2.0 * (o[0] * d[..., 0] + o[1] * d[..., 1])
        c = o[0] ** 2 + o[1] ** 2 - self.radius**2
        disc = b * b - 4.0 * a * c
        best = np.full(d.shape[:-1], _INF)
        with np.errstate(divide="ignore", invalid="ignore"):
            sq = np.sqrt(np.maximum(disc, 0.0))
            for t in ((-b - sq) / (2.0 * a), (-b + sq) / (2.0 * a)):
                z = o[2] + t * d[..., 2]
                ok = (disc >= 0) & (a > 1e-12) & (t > 0) & (z >= 0) & (z <= self.height)
                best = np.where(ok & (t < best), t, best)
            for zc in (0.0, self.height):
                t = (zc - o[2]) / d[..., 2]
                x = o[0] + t * d[..., 0]
                y = o[1] + t * d[..., 1]
                ok = (t > 0) & (x * x + y * y <= self.radius**2)
                best = np.where(ok & (t < best), t, best)
        return best


@dataclass(frozen=True)
class Sphere:
    """A sphere (e.g. a person's head)."""

    center: tuple[float, float, float]
    radius: float
    cls: str | None = None

    def intersect(self, origin: FloatArray, dirs: FloatArray) -> FloatArray:
        """Ray parameter of the first hit (``inf`` for a miss)."""
        oc = origin - np.asarray(self.center)
        a = np.einsum("...i,...i->...", dirs, dirs)
        b = 2.0 * dirs @ oc
        c = float(oc @ oc) - self.radius**2
        disc = b * b - 4 * a * c
        sq = np.sqrt(np.maximum(disc, 0.0))
        t0 = (-b - sq) / (2 * a)
        t1 = (-b + sq) / (2 * a)
        t = np.where(t0 > 0, t0, t1)
        return np.where((disc >= 0) & (t > 0), t, _INF)


@dataclass(frozen=True)
class Floor:
    """The plane ``z = height`` (seen from above only)."""

    height: float = 0.0

    def intersect(self, origin: FloatArray, dirs: FloatArray) -> FloatArray:
        """Ray parameter of the hit (``inf`` for rays that do not go down to the plane)."""
        with np.errstate(divide="ignore", invalid="ignore"):
            t = (self.height - origin[2]) / dirs[..., 2]
        return np.where((t > 0) & (dirs[..., 2] < 0), t, _INF)


Shape = Box | Cylinder | Sphere | Floor


def person_shapes(
    x: float,
    y: float,
    cls: str = "person",
    posture: str = "standing",
    yaw: float = 0.0,
    height: float = 1.75,
    radius: float = 0.18,
) -> list[Shape]:
    """A person made of a body cylinder and a head sphere.

    Args:
        x: Position of the body axis (standing) or of the body centre (lying), map frame [m].
        y: See ``x``.
        cls: Class name.
        posture: ``"standing"`` or ``"lying"`` (on the floor).
        yaw: Direction of the body axis when lying [rad].
        height: Body length including the head [m].
        radius: Body radius [m].

    Returns:
        The shapes, all carrying ``cls`` (one object).
    """
    head_r = 0.11
    body_h = height - 2 * head_r
    if posture == "standing":
        return [
            Cylinder((x, y, 0.0), radius, body_h, cls=cls),
            Sphere((x, y, body_h + head_r), head_r, cls=cls),
        ]
    ax = (math.cos(yaw), math.sin(yaw), 0.0)
    half = 0.5 * height
    base = (x - ax[0] * half, y - ax[1] * half, radius)
    head = (x + ax[0] * (half - head_r), y + ax[1] * (half - head_r), radius)
    return [
        Cylinder(base, radius, body_h, axis=ax, cls=cls),
        Sphere(head, head_r, cls=cls),
    ]


def stairs_shapes(
    start: tuple[float, float],
    direction_yaw: float,
    steps: int = 5,
    rise: float = 0.1,
    run: float = 0.3,
    width: float = 1.2,
) -> list[Shape]:
    """Ascending stairs as solid boxes (scenery, no class).

    Args:
        start: Centre of the front edge of the first step (map frame) [m].
        direction_yaw: Direction of ascent [rad].
        steps: Number of steps.
        rise: Step height [m].
        run: Step depth [m].
        width: Stair width [m].

    Returns:
        The boxes, step ``i`` of height ``(i + 1) · rise``.
    """
    c, s = math.cos(direction_yaw), math.sin(direction_yaw)
    out: list[Shape] = []
    for i in range(steps):
        d = (i + 0.5) * run
        h = (i + 1) * rise
        out.append(Box((start[0] + c * d, start[1] + s * d, h / 2), (run, width, h), direction_yaw))
    return out


@dataclass
class SyntheticScene:
    """A list of shapes; objects with the same ``object_id`` form one instance.

    Attributes:
        shapes: ``(object_id or None, shape)`` pairs; ``None`` marks scenery.
        floor: Whether the plane ``z = 0`` is present.
    """

    shapes: list[tuple[str | None, Shape]] = field(default_factory=list)
    floor: bool = True

    def add(self, shape: Shape | list[Shape], object_id: str | None = None) -> SyntheticScene:
        """Add one shape or several under one object id; returns ``self`` for chaining."""
        for s in shape if isinstance(shape, list) else [shape]:
            self.shapes.append((object_id, s))
        return self

    def add_wall(
        self,
        p0: tuple[float, float],
        p1: tuple[float, float],
        thickness: float = 0.15,
        height: float = 2.5,
    ) -> SyntheticScene:
        """Add a wall segment from ``p0`` to ``p1`` (scenery)."""
        dx, dy = p1[0] - p0[0], p1[1] - p0[1]
        length = math.hypot(dx, dy)
        centre = ((p0[0] + p1[0]) / 2, (p0[1] + p1[1]) / 2, height / 2)
        return self.add(Box(centre, (length, thickness, height), math.atan2(dy, dx)))


def render_frame(
    scene: SyntheticScene,
    intrinsics: CameraIntrinsics,
    camera_pose: FloatArray,
    t: float = 0.0,
    depth_noise_m: float = 0.0,
    depth_noise_quadratic: float = 0.0,
    seed: int = 0,
    reported_camera_pose: FloatArray | None = None,
) -> SensorFrame:
    """Ray-cast ``scene`` into a depth and segmentation image.

    Args:
        scene: What to render.
        intrinsics: The camera.
        camera_pose: 4×4 map ← camera of the *true* camera.
        t: Frame time [s].
        depth_noise_m: Standard deviation of additive Gaussian depth noise [m].
        depth_noise_quadratic: Extra noise ``k · z²`` [m per m²] (structured-light-like).
        seed: Seed of the noise.
        reported_camera_pose: The pose put into the frame (a pose estimate with error, e.g. the
            jitter of a bumping body); defaults to ``camera_pose``.

    Returns:
        A frame with ``depth`` (float32, ``nan`` beyond range or on no hit), ``segmentation``
        (int32) and ``segmentation_classes``; ``pose`` is derived from the reported camera pose.
    """
    rays = pixel_rays(intrinsics)
    r = camera_pose[:3, :3]
    dirs = rays @ r.T
    origin = camera_pose[:3, 3]
    h, w = intrinsics.height, intrinsics.width
    best = np.full((h, w), _INF)
    owner = np.full((h, w), NO_OBJECT, dtype=np.int32)
    ids: dict[str, int] = {}
    classes: dict[int, str] = {}
    shapes: list[tuple[str | None, Shape]] = list(scene.shapes)
    if scene.floor:
        shapes.append((None, Floor(0.0)))
    for oid, shape in shapes:
        tt = shape.intersect(origin, dirs)
        closer = tt < best
        best = np.where(closer, tt, best)
        cls = getattr(shape, "cls", None)
        if oid is not None and cls is not None:
            if oid not in ids:
                ids[oid] = len(ids)
                classes[ids[oid]] = cls
            idx = ids[oid]
        else:
            idx = NO_OBJECT
        owner = np.where(closer, idx, owner)
    depth = best.copy()  # rays have z = 1 in the camera frame, so t is the optical depth
    if depth_noise_m > 0 or depth_noise_quadratic > 0:
        rng = np.random.default_rng(seed)
        finite = np.where(np.isfinite(depth), depth, 0.0)
        sigma = depth_noise_m + depth_noise_quadratic * finite**2
        depth = depth + rng.standard_normal(depth.shape) * sigma
    invalid = ~np.isfinite(depth) | (depth > intrinsics.range_m) | (depth < intrinsics.near_m)
    depth = np.where(invalid, np.nan, depth).astype(np.float32)
    pose_rep = camera_pose if reported_camera_pose is None else reported_camera_pose
    fwd = pose_rep[:3, 2]
    yaw = math.atan2(fwd[1], fwd[0])
    return SensorFrame(
        t=t,
        pose=Pose2D(float(pose_rep[0, 3]), float(pose_rep[1, 3]), yaw),
        intrinsics=intrinsics,
        base_height_m=0.0,
        camera_pose=np.array(pose_rep, dtype=np.float64),
        depth=depth,
        segmentation=owner,
        segmentation_classes=classes,
    )
