"""The simulated Unitree A1: its MJCF, grounds, and the legged ``Robot`` alone or in a world.

:class:`A1Sim` walks on its own grounds; :class:`A1Robot` walks in a scenario's world.
"""

from vrpc.sim.a1.heightmap import FootholdHeightMap, HeightGridConfig
from vrpc.sim.a1.model import (
    A1_XML,
    JOINT_NAMES,
    a1_model,
    a1_spec,
    attach_a1,
    robot_params,
)
from vrpc.sim.a1.robot import A1Sim, WalkLog
from vrpc.sim.a1.scenario_robot import A1Robot, A1RobotConfig
from vrpc.sim.a1.terrain import FlatGround, StairsGround, build_world

__all__ = [
    "A1_XML",
    "JOINT_NAMES",
    "A1Robot",
    "A1RobotConfig",
    "A1Sim",
    "FlatGround",
    "FootholdHeightMap",
    "HeightGridConfig",
    "StairsGround",
    "WalkLog",
    "a1_model",
    "a1_spec",
    "attach_a1",
    "build_world",
    "robot_params",
]
