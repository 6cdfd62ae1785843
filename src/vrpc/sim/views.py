"""Views of a scenario for reports and video: the robot's camera, a top view, a chase view."""

from __future__ import annotations

import math
from collections.abc import Collection
from pathlib import Path
from typing import Literal

import numpy as np
from numpy.typing import NDArray

from vrpc.robot import Channel, Pose2D
from vrpc.sim.camera import CameraMount, camera_pose, third_person_pose, top_view
from vrpc.sim.compile import compile_world
from vrpc.sim.png import write_png
from vrpc.sim.render import Images, Renderer
from vrpc.sim.world import SimWorld
from vrpc.world.scenario import Scenario

ViewName = Literal["robot", "top", "third"]
_RGB: tuple[Channel, ...] = ("rgb",)


def render_view(
    renderer: Renderer,
    view: ViewName,
    robot: Pose2D,
    *,
    height_px: int | None = None,
    channels: Collection[Channel] = _RGB,
    mount: CameraMount | None = None,
) -> Images:
    """Render one view of ``renderer.world`` with the robot at ``robot``.

    Args:
        renderer: The renderer (its maximum size bounds the image).
        view: ``"robot"`` (the scenario's camera block), ``"top"`` (orthographic, whole map,
            north up) or ``"third"`` (chase camera behind the robot, 60° vertical field of view).
        robot: The robot's pose (camera placement).
        height_px: Image height for ``top`` and ``third`` [px] (default: the renderer's maximum;
            ``third`` uses a 4:3 image).
        channels: Channels to render.
        mount: Camera mounting for the ``robot`` view.
    """
    world: SimWorld = renderer.world
    scn = world.compiled.scenario
    floor = scn.map.height_at(robot.x, robot.y)
    if view == "robot":
        cam = scn.robot.camera
        pose = camera_pose(robot.x, robot.y, floor, robot.yaw, mount or CameraMount())
        return renderer.render(pose, cam.width, cam.height, fovy_deg=cam.fov_deg,
                               channels=channels, range_m=cam.range_m, camera="robot")
    if view == "top":
        h = height_px or renderer.max_height
        tv = top_view(scn.map, h)
        if tv.width > renderer.max_width:
            tv = top_view(scn.map, max(8, h * renderer.max_width // tv.width))
        return renderer.render(tv.pose, tv.width, tv.height, channels=channels, camera="top",
                               ortho_extent_m=tv.extent_m)
    if view == "third":
        h = min(height_px or renderer.max_height, renderer.max_height,
                renderer.max_width * 3 // 4)
        pose = third_person_pose(robot.x, robot.y, robot.yaw, floor,
                                 back_m=_clear_back_distance(scn, robot, 3.0))
        return renderer.render(pose, h * 4 // 3, h, fovy_deg=60.0, channels=channels,
                               camera="view")
    raise ValueError(f"unknown view {view!r}; known: robot, top, third")


def snapshot(
    scenario: Scenario,
    view: ViewName = "robot",
    *,
    t: float = 0.0,
    seed: int = 0,
    robot: Pose2D | None = None,
    height_px: int = 480,
    png: str | Path | None = None,
) -> NDArray[np.uint8]:
    """An RGB picture of one episode of ``scenario`` at time ``t`` [s].

    People stand where their scripts put them at ``t``; the kinematic robot at ``robot`` (default:
    the scenario's start).

    Args:
        scenario: The scenario.
        view: ``"robot"``, ``"top"`` or ``"third"``.
        t: Simulation time [s].
        seed: Episode seed.
        robot: The robot's pose.
        height_px: Image height for ``top`` and ``third`` [px].
        png: Also write the picture to this PNG file.

    Raises:
        RenderError: when no headless OpenGL backend works.
        ValueError: for an unknown view.
    """
    if view not in ("robot", "top", "third"):
        raise ValueError(f"unknown view {view!r}; known: robot, top, third")
    compiled = compile_world(scenario, scenario.episode(seed),
                             max_render_size=(max(1280, 2 * height_px), max(960, height_px)))
    world = SimWorld(compiled)
    world.set_time(t)
    pose = robot or Pose2D(*scenario.robot.start)
    world.set_robot_pose(pose.x, pose.y, scenario.map.height_at(pose.x, pose.y), pose.yaw)
    cam = scenario.robot.camera
    with Renderer(world, max(cam.width, 2 * height_px), max(cam.height, height_px)) as r:
        images = render_view(r, view, pose, height_px=height_px, channels=_RGB)
    assert images.rgb is not None
    if png is not None:
        write_png(png, images.rgb)
    return images.rgb


def _clear_back_distance(scn: Scenario, robot: Pose2D, wanted_m: float) -> float:
    """The largest distance up to ``wanted_m`` [m] behind the robot with a clear line of sight."""
    checker = scn.map.checker(0.15)
    c, s = math.cos(robot.yaw), math.sin(robot.yaw)
    back = wanted_m
    while back > 0.3:
        eye = (robot.x - back * c, robot.y - back * s)
        if checker.segment_free((robot.x, robot.y), eye):
            return back
        back -= 0.1
    return 0.3
