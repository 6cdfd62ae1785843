"""The world model: geometry, maps, objects, scenarios, the robot's belief and the labelling.

Public names are re-exported here; each lives in its own module.
"""

from vrpc.world.geometry import XY, CollisionChecker, Furniture, Wall, box_polygon
from vrpc.world.knowledge import Knowledge, KnowledgeChange, ObjectBelief
from vrpc.world.objects import (
    BoxShape,
    CylinderShape,
    Motion,
    ObjectInstance,
    ObjectSpec,
    PatrolMotion,
    PersonShape,
    ScriptMotion,
    Shape,
    StaticMotion,
)
from vrpc.world.scenario import (
    CameraSpec,
    Episode,
    Limits,
    PriorObject,
    RobotSpec,
    Scenario,
    TaskSpec,
)
from vrpc.world.scenario_yaml import (
    bundled_scenarios,
    load_scenario,
    scenario_from_dict,
    scenario_path,
)
from vrpc.world.terrain import Stairs
from vrpc.world.worldmap import WorldMap

__all__ = [
    "XY",
    "BoxShape",
    "CameraSpec",
    "CollisionChecker",
    "CylinderShape",
    "Episode",
    "Furniture",
    "Knowledge",
    "KnowledgeChange",
    "Limits",
    "Motion",
    "ObjectBelief",
    "ObjectInstance",
    "ObjectSpec",
    "PatrolMotion",
    "PersonShape",
    "PriorObject",
    "RobotSpec",
    "Scenario",
    "ScriptMotion",
    "Shape",
    "Stairs",
    "StaticMotion",
    "TaskSpec",
    "Wall",
    "WorldMap",
    "box_polygon",
    "bundled_scenarios",
    "load_scenario",
    "scenario_from_dict",
    "scenario_path",
]
