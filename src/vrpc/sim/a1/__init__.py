"""The simulated Unitree A1: its MJCF, grounds, and the legged body alone or in a world.

:class:`A1Body` is the A1 in MuJoCo with its locomotion controller, on its own grounds
(:class:`FlatGround`, :class:`StairsGround`) or inside another model; :class:`A1Robot` is the A1
in a scenario's world, a :class:`vrpc.robot.Robot`.
"""

from vrpc.sim.a1.body import A1Body, WalkLog
from vrpc.sim.a1.model import (
    A1_XML,
    JOINT_NAMES,
    a1_model,
    a1_spec,
    attach_a1,
    robot_params,
)
from vrpc.sim.a1.robot import A1Robot, A1RobotConfig
from vrpc.sim.a1.terrain import FlatGround, StairsGround, build_world

__all__ = [
    "A1_XML",
    "JOINT_NAMES",
    "A1Body",
    "A1Robot",
    "A1RobotConfig",
    "FlatGround",
    "StairsGround",
    "WalkLog",
    "a1_model",
    "a1_spec",
    "attach_a1",
    "build_world",
    "robot_params",
]
