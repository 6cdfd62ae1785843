"""Foxglove's well-known messages built from vrpc's values (map, beliefs, paths, detections).

Pure functions: each takes vrpc values and a time stamp and returns a ``foxglove.messages``
object, which :class:`~vrpc.mission.mcaplog.FoxgloveLog` logs. Frames: ``map`` (x east, y north,
z up [m]), ``base_link`` (the robot's trunk: x forward, y left, z up) and ``camera`` (OpenCV
optical axes: x right, y down, z forward), so Foxglove's 3D and Image panels can place everything.
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from typing import Any

import numpy as np
from foxglove.messages import (
    CameraCalibration,
    Color,
    CubePrimitive,
    CylinderPrimitive,
    FrameTransform,
    ImageAnnotations,
    JointState,
    JointStates,
    LinePrimitive,
    LinePrimitiveLineType,
    Log,
    LogLevel,
    Point2,
    Point3,
    PointsAnnotation,
    PointsAnnotationType,
    Pose,
    PoseInFrame,
    Quaternion,
    SceneEntity,
    SceneEntityDeletion,
    SceneEntityDeletionType,
    SceneUpdate,
    SpherePrimitive,
    TextAnnotation,
    TextPrimitive,
    Timestamp,
    Vector3,
)
from numpy.typing import NDArray

from vrpc.robot import CameraIntrinsics
from vrpc.world.classes import PERSON_CLASSES
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.worldmap import WorldMap

EPOCH_S = 946_684_800
"""The log's time base: simulation time 0 is 2000-01-01T00:00:00Z (Unix time 946684800 s)."""

MAP, BASE, CAMERA = "map", "base_link", "camera"
"""The frame ids."""

_REGION_COLOURS = ("#1f77b4", "#2ca02c", "#9467bd", "#8c564b", "#e377c2", "#17becf",
                   "#bcbd22", "#ff7f0e")
_LEVELS = {"gate": LogLevel.Warning, "unreachable": LogLevel.Warning, "stuck": LogLevel.Warning,
           "give_up": LogLevel.Error, "collision": LogLevel.Error, "fall": LogLevel.Error,
           "detector_fault": LogLevel.Error, "interrupted": LogLevel.Warning}


def stamp(t: float) -> Timestamp:
    """The time stamp of simulation time ``t`` [s] (see :data:`EPOCH_S`)."""
    ns = EPOCH_S * 1_000_000_000 + round(max(t, 0.0) * 1e9)
    return Timestamp(ns // 1_000_000_000, ns % 1_000_000_000)


def stamp_ns(t: float) -> int:
    """:func:`stamp` as integer nanoseconds (MCAP log time)."""
    return EPOCH_S * 1_000_000_000 + round(max(t, 0.0) * 1e9)


def colour(hex_rgb: str, alpha: float = 1.0) -> Color:
    """A colour from ``#rrggbb`` and an opacity in [0, 1]."""
    v = hex_rgb.lstrip("#")
    r, g, b = (int(v[k:k + 2], 16) / 255.0 for k in (0, 2, 4))
    return Color(r=r, g=g, b=b, a=alpha)


def quaternion(roll: float = 0.0, pitch: float = 0.0, yaw: float = 0.0) -> Quaternion:
    """The unit quaternion of ZYX Euler angles [rad] (yaw about z, then pitch, then roll)."""
    cr, sr = math.cos(roll / 2), math.sin(roll / 2)
    cp, sp = math.cos(pitch / 2), math.sin(pitch / 2)
    cy, sy = math.cos(yaw / 2), math.sin(yaw / 2)
    return Quaternion(x=sr * cp * cy - cr * sp * sy, y=cr * sp * cy + sr * cp * sy,
                      z=cr * cp * sy - sr * sp * cy, w=cr * cp * cy + sr * sp * sy)


def matrix_quaternion(r: NDArray[np.float64]) -> Quaternion:
    """The unit quaternion of a 3×3 rotation matrix (Shepperd's method)."""
    m = np.asarray(r, dtype=float)
    tr = float(np.trace(m))
    if tr > 0:
        s = 2.0 * math.sqrt(tr + 1.0)
        return Quaternion(x=(m[2, 1] - m[1, 2]) / s, y=(m[0, 2] - m[2, 0]) / s,
                          z=(m[1, 0] - m[0, 1]) / s, w=0.25 * s)
    i = int(np.argmax(np.diag(m)))
    j, k = (i + 1) % 3, (i + 2) % 3
    s = 2.0 * math.sqrt(max(1.0 + m[i, i] - m[j, j] - m[k, k], 1e-12))
    q = [0.0, 0.0, 0.0]
    q[i] = 0.25 * s
    q[j] = (m[j, i] + m[i, j]) / s
    q[k] = (m[k, i] + m[i, k]) / s
    return Quaternion(x=q[0], y=q[1], z=q[2], w=(m[k, j] - m[j, k]) / s)


def _pose(x: float, y: float, z: float = 0.0, yaw: float = 0.0) -> Pose:
    return Pose(position=Vector3(x=x, y=y, z=z), orientation=quaternion(yaw=yaw))


def base_transform(t: float, x: float, y: float, z: float, roll: float, pitch: float,
                   yaw: float) -> FrameTransform:
    """``map`` → ``base_link``: the trunk at ``(x, y, z)`` [m] with attitude [rad]."""
    return FrameTransform(timestamp=stamp(t), parent_frame_id=MAP, child_frame_id=BASE,
                          translation=Vector3(x=x, y=y, z=z),
                          rotation=quaternion(roll, pitch, yaw))


def camera_transform(t: float, base: NDArray[np.float64],
                     camera: NDArray[np.float64]) -> FrameTransform:
    """``base_link`` → ``camera`` from the 4×4 poses map ← base and map ← camera."""
    rel: NDArray[np.float64] = np.linalg.solve(base, camera).astype(np.float64)
    return FrameTransform(timestamp=stamp(t), parent_frame_id=BASE, child_frame_id=CAMERA,
                          translation=Vector3(x=float(rel[0, 3]), y=float(rel[1, 3]),
                                              z=float(rel[2, 3])),
                          rotation=matrix_quaternion(rel[:3, :3]))


def base_matrix(x: float, y: float, z: float, roll: float, pitch: float,
                yaw: float) -> NDArray[np.float64]:
    """The 4×4 pose map ← base of a trunk pose (ZYX Euler angles [rad])."""
    cr, sr, cp, sp = math.cos(roll), math.sin(roll), math.cos(pitch), math.sin(pitch)
    cy, sy = math.cos(yaw), math.sin(yaw)
    m = np.eye(4)
    m[:3, :3] = np.array([[cy, -sy, 0], [sy, cy, 0], [0, 0, 1]]) @ np.array(
        [[cp, 0, sp], [0, 1, 0], [-sp, 0, cp]]) @ np.array([[1, 0, 0], [0, cr, -sr], [0, sr, cr]])
    m[:3, 3] = (x, y, z)
    return m


def pose_in_map(t: float, x: float, y: float, z: float, yaw: float) -> PoseInFrame:
    """The robot's pose estimate in the ``map`` frame."""
    return PoseInFrame(timestamp=stamp(t), frame_id=MAP, pose=_pose(x, y, z, yaw))


def map_scene(world_map: WorldMap, t: float = 0.0) -> SceneUpdate:
    """Walls, regions (outline and name), furniture and stairs, in the ``map`` frame."""
    ts = stamp(t)
    walls = []
    for w in world_map.walls:
        for (x0, y0), (x1, y1) in w.segments():
            length = math.hypot(x1 - x0, y1 - y0)
            walls.append(CubePrimitive(
                pose=_pose((x0 + x1) / 2, (y0 + y1) / 2, w.height / 2,
                           math.atan2(y1 - y0, x1 - x0)),
                size=Vector3(x=length + w.thickness, y=w.thickness, z=w.height),
                color=colour("#9a9a9a", 0.55)))
    lines, texts = [], []
    for k, (name, poly) in enumerate(world_map.regions.items()):
        c = _REGION_COLOURS[k % len(_REGION_COLOURS)]
        pts = [Point3(x=float(x), y=float(y), z=0.02) for x, y in poly.exterior.coords]
        lines.append(LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=0.05,
                                   points=pts, color=colour(c, 0.9)))
        cx, cy = poly.representative_point().coords[0]
        texts.append(TextPrimitive(pose=_pose(cx, cy, 0.3), billboard=True, font_size=0.6,
                                   color=colour(c), text=name))
    furniture = [CubePrimitive(pose=_pose(f.center[0], f.center[1], f.height / 2, f.yaw),
                               size=Vector3(x=f.size[0], y=f.size[1], z=f.height),
                               color=colour("#8c6d46", 0.8)) for f in world_map.furniture]
    stairs = [CubePrimitive(pose=_pose(c[0], c[1], h / 2, yaw),
                            size=Vector3(x=size[0], y=size[1], z=max(h, 0.01)),
                            color=colour("#d4b483", 0.9))
              for s in world_map.terrain for c, size, yaw, h in s.tread_boxes()]
    width, height = world_map.size
    floor = CubePrimitive(pose=_pose(width / 2, height / 2, -0.01),
                          size=Vector3(x=width, y=height, z=0.02),
                          color=colour("#f2f2f2", 1.0))
    return SceneUpdate(entities=[
        SceneEntity(timestamp=ts, frame_id=MAP, id="floor", cubes=[floor]),
        SceneEntity(timestamp=ts, frame_id=MAP, id="walls", cubes=walls),
        SceneEntity(timestamp=ts, frame_id=MAP, id="regions", lines=lines, texts=texts),
        SceneEntity(timestamp=ts, frame_id=MAP, id="furniture", cubes=furniture),
        SceneEntity(timestamp=ts, frame_id=MAP, id="stairs", cubes=stairs),
    ])


def robot_scene(radius_m: float, height_m: float, t: float = 0.0) -> SceneUpdate:
    """The robot's footprint to scale, locked to ``base_link`` (a box and a heading arrow)."""
    body = CubePrimitive(pose=_pose(0.0, 0.0, 0.0),
                         size=Vector3(x=2 * radius_m, y=1.2 * radius_m, z=max(height_m, 0.1)),
                         color=colour("#ff7f0e", 0.85))
    nose = SpherePrimitive(pose=_pose(radius_m, 0.0, 0.0),
                           size=Vector3(x=0.12, y=0.12, z=0.12), color=colour("#d62728"))
    return SceneUpdate(entities=[SceneEntity(timestamp=stamp(t), frame_id=BASE, id="robot",
                                             frame_locked=True, cubes=[body],
                                             spheres=[nose])])


def belief_scene(beliefs: Iterable[ObjectBelief], t: float) -> SceneUpdate:
    """What the robot believes: one cylinder and label per object (replaces the last update).

    Confidence is drawn as opacity and said in the label: a prior belief never seen is faint
    (``prior``), one the camera confirmed is solid (``seen``, with its age).
    """
    ts = stamp(t)
    entities = []
    for b in beliefs:
        person = b.cls in PERSON_CLASSES
        dx, dy, dz = b.size or ((0.5, 0.5, 1.7) if person else (0.5, 0.5, 0.8))
        lying = b.posture == "lying"
        height = 0.4 if lying else dz
        c = "#2ca02c" if b.confirmed else "#7f7f7f"
        if b.moving:
            c = "#ff7f0e"
        alpha = 0.9 if b.confirmed else 0.35
        state = "prior" if not b.confirmed else (
            "seen" if b.last_seen_s is None else f"seen {max(t - b.last_seen_s, 0.0):.0f} s ago")
        label = f"{b.cls} · {state}" + (" · moving" if b.moving else "")
        cyl = CylinderPrimitive(pose=_pose(b.position[0], b.position[1], height / 2),
                                size=Vector3(x=max(dx, 0.2), y=max(dy, 0.2), z=height),
                                bottom_scale=1.0, top_scale=1.0, color=colour(c, alpha))
        text = TextPrimitive(pose=_pose(b.position[0], b.position[1], height + 0.35),
                             billboard=True, font_size=0.4, color=colour(c), text=label)
        entities.append(SceneEntity(timestamp=ts, frame_id=MAP, id=f"belief/{b.id}",
                                    cylinders=[cyl], texts=[text]))
    return SceneUpdate(deletions=[SceneEntityDeletion(timestamp=ts,
                                                      type=SceneEntityDeletionType.All)],
                       entities=entities)


def _strip(points: Sequence[XY], hex_rgb: str, alpha: float, width: float,
           z: float) -> LinePrimitive:
    return LinePrimitive(type=LinePrimitiveLineType.LineStrip, thickness=width,
                         points=[Point3(x=float(x), y=float(y), z=z) for x, y in points],
                         color=colour(hex_rgb, alpha))


def plan_scene(prefix: Sequence[XY], suffix: Sequence[XY], t: float = 0.0) -> SceneUpdate:
    """The offline pre-plan: the prefix (grey) and the suffix loop (purple)."""
    lines = [_strip(p, c, 0.8, 0.06, 0.05) for p, c in ((prefix, "#555555"), (suffix, "#9467bd"))
             if len(p) >= 2]
    return SceneUpdate(entities=[SceneEntity(timestamp=stamp(t), frame_id=MAP, id="preplan",
                                             lines=lines)])


def route_scene(path: Sequence[XY], goal: XY | None, trail: Sequence[XY],
                t: float) -> SceneUpdate:
    """The navigator's current path (blue), its goal (red) and the trail walked so far."""
    ts = stamp(t)
    lines = [_strip(path, "#1f77b4", 0.95, 0.08, 0.08)] if len(path) >= 2 else []
    trail_lines = [_strip(trail, "#ff7f0e", 0.7, 0.05, 0.04)] if len(trail) >= 2 else []
    spheres = [] if goal is None else [SpherePrimitive(
        pose=_pose(goal[0], goal[1], 0.25), size=Vector3(x=0.35, y=0.35, z=0.35),
        color=colour("#d62728", 0.9))]
    return SceneUpdate(entities=[
        SceneEntity(timestamp=ts, frame_id=MAP, id="route", lines=lines, spheres=spheres),
        SceneEntity(timestamp=ts, frame_id=MAP, id="trail", lines=trail_lines),
    ])


def calibration(intrinsics: CameraIntrinsics, t: float) -> CameraCalibration:
    """The pinhole calibration of the camera (no distortion)."""
    k = intrinsics
    return CameraCalibration(
        timestamp=stamp(t), frame_id=CAMERA, width=k.width, height=k.height,
        distortion_model="plumb_bob", D=[0.0] * 5,
        K=[k.fx, 0.0, k.cx, 0.0, k.fy, k.cy, 0.0, 0.0, 1.0],
        R=[1.0, 0.0, 0.0, 0.0, 1.0, 0.0, 0.0, 0.0, 1.0],
        P=[k.fx, 0.0, k.cx, 0.0, 0.0, k.fy, k.cy, 0.0, 0.0, 0.0, 1.0, 0.0])


def detections_annotations(detections: Iterable[Any], t: float) -> ImageAnnotations:
    """2-D detections as boxes with ``class score`` labels, in image pixels."""
    ts = stamp(t)
    boxes, labels = [], []
    for d in detections:
        x0, y0, x1, y1 = (float(v) for v in d.box_xyxy)
        boxes.append(PointsAnnotation(
            timestamp=ts, type=PointsAnnotationType.LineLoop, thickness=2.0,
            points=[Point2(x=x0, y=y0), Point2(x=x1, y=y0), Point2(x=x1, y=y1),
                    Point2(x=x0, y=y1)],
            outline_color=colour("#00ff00")))
        labels.append(TextAnnotation(timestamp=ts, position=Point2(x=x0, y=max(y0 - 2.0, 8.0)),
                                     text=f"{d.cls} {float(d.score):.2f}", font_size=11.0,
                                     text_color=colour("#000000"),
                                     background_color=colour("#00ff00", 0.8)))
    return ImageAnnotations(timestamp=ts, points=boxes, texts=labels)


def event_log(t: float, kind: str, detail: dict[str, Any]) -> Log:
    """A mission event as a Foxglove ``Log`` line (``kind: key=value ...``)."""
    text = " ".join(f"{k}={v}" for k, v in detail.items())
    return Log(timestamp=stamp(t), level=_LEVELS.get(kind, LogLevel.Info),
               message=f"{kind}: {text}" if text else kind, name="vrpc.mission")


def joint_states(t: float, names: Sequence[str], q: Sequence[float],
                 qd: Sequence[float]) -> JointStates:
    """Joint angles [rad] and speeds [rad/s] by name."""
    return JointStates(timestamp=stamp(t), joints=[
        JointState(name=n, position=float(a), velocity=float(v))
        for n, a, v in zip(names, q, qd, strict=True)])


__all__ = [
    "BASE",
    "CAMERA",
    "EPOCH_S",
    "MAP",
    "base_matrix",
    "base_transform",
    "belief_scene",
    "calibration",
    "camera_transform",
    "detections_annotations",
    "event_log",
    "joint_states",
    "map_scene",
    "plan_scene",
    "pose_in_map",
    "quaternion",
    "robot_scene",
    "route_scene",
    "stamp",
    "stamp_ns",
]
