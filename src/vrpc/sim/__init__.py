"""The simulator: MuJoCo worlds compiled from scenarios, a rendered RGB-D camera, kinematic robots.

Importing :mod:`vrpc.sim` has no side effect: the headless OpenGL backend (EGL, else OSMesa) is
chosen when the first :class:`Renderer` is made; see :mod:`vrpc.sim.gl`.

Public names:
    * :func:`compile_world` → :class:`CompiledWorld` (the MuJoCo model of one episode),
      :class:`SimWorld` (its data and clock; truth for reports and tests).
    * :class:`Renderer` → :class:`Images` (RGB, depth, segmentation; only the channels asked for).
    * :class:`KinematicBase` (a :class:`~vrpc.robot.Robot`) with :class:`KinematicConfig`,
      :class:`Accelerations`, :class:`FaultConfig`; its drifting pose estimate
      :class:`Odometry` with :class:`OdometryConfig`.
    * Views: :func:`render_view`, :func:`snapshot`; camera poses: :func:`camera_pose`,
      :func:`top_view`, :func:`third_person_pose`, :func:`look_at`, :func:`project`.
"""

from vrpc.sim.camera import (
    CameraMount,
    TopView,
    camera_pose,
    look_at,
    project,
    third_person_pose,
    top_view,
)
from vrpc.sim.compile import CompiledWorld, PersonFigure, compile_world
from vrpc.sim.kinematic import (
    TROT_ACCEL,
    WALK_ACCEL,
    Accelerations,
    Contact,
    FaultConfig,
    KinematicBase,
    KinematicConfig,
)
from vrpc.sim.odometry import Odometry, OdometryConfig
from vrpc.sim.png import write_png
from vrpc.sim.render import ALL_CHANNELS, Images, Renderer
from vrpc.sim.views import render_view, snapshot
from vrpc.sim.world import SimWorld

__all__ = [
    "ALL_CHANNELS",
    "TROT_ACCEL",
    "WALK_ACCEL",
    "Accelerations",
    "CameraMount",
    "CompiledWorld",
    "Contact",
    "FaultConfig",
    "Images",
    "KinematicBase",
    "KinematicConfig",
    "Odometry",
    "OdometryConfig",
    "PersonFigure",
    "Renderer",
    "SimWorld",
    "TopView",
    "camera_pose",
    "compile_world",
    "look_at",
    "project",
    "render_view",
    "snapshot",
    "third_person_pose",
    "top_view",
    "write_png",
]
