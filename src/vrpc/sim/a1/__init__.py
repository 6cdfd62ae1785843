"""The simulated Unitree A1: its MJCF, standalone grounds, and the legged ``Robot``."""

from vrpc.sim.a1.model import (
    A1_XML,
    JOINT_NAMES,
    a1_model,
    a1_spec,
    attach_a1,
    robot_params,
)
from vrpc.sim.a1.robot import A1Sim, WalkLog
from vrpc.sim.a1.terrain import FlatGround, StairsGround, build_world

__all__ = [
    "A1_XML",
    "JOINT_NAMES",
    "A1Sim",
    "FlatGround",
    "StairsGround",
    "WalkLog",
    "a1_model",
    "a1_spec",
    "attach_a1",
    "build_world",
    "robot_params",
]
