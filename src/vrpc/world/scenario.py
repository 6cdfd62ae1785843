"""Scenarios as values: the validated contents of the YAML file of ``shared/DESIGN.md``.

A :class:`Scenario` holds the map, the object entries, the robot, the task and the limits (read and
validated by :func:`~vrpc.world.scenario_yaml.load_scenario`). :meth:`Scenario.episode` draws what
the file leaves to chance (``one_of``, ``in_region``, ``present``) from a seed, one independent
stream per object, so the same seed gives the same world.
"""

from __future__ import annotations

from dataclasses import dataclass, field, replace
from typing import Literal

import numpy as np

from vrpc.errors import ScenarioError
from vrpc.world.faults import Faults
from vrpc.world.geometry import XY
from vrpc.world.objects import (
    ObjectInstance,
    ObjectSpec,
    PatrolMotion,
    ScriptMotion,
    footprint_radius,
)
from vrpc.world.worldmap import WorldMap

RobotModel = Literal["kinematic", "a1"]

DEFAULT_RADIUS_M: dict[str, float] = {"kinematic": 0.3, "a1": 0.3}
"""Footprint radius per robot model [m] (A1: trunk 0.366 m × 0.094 m plus legs; Unitree spec)."""


@dataclass(frozen=True)
class CameraSpec:
    """The robot's RGB-D camera.

    Attributes:
        width: Image width [px].
        height: Image height [px].
        fov_deg: Vertical field of view [deg].
        hz: Frame rate [1/s].
        range_m: Largest valid depth [m].
    """

    width: int = 320
    height: int = 240
    fov_deg: float = 70.0
    hz: float = 10.0
    range_m: float = 8.0


@dataclass(frozen=True)
class RobotSpec:
    """The robot: model, start pose, footprint and camera.

    Attributes:
        model: ``kinematic`` or ``a1``.
        start: ``(x [m], y [m], yaw [rad])``.
        radius_m: Footprint radius for planning and collision checks [m].
        camera: Camera block.
    """

    model: RobotModel = "kinematic"
    start: tuple[float, float, float] = (0.0, 0.0, 0.0)
    radius_m: float = 0.3
    camera: CameraSpec = field(default_factory=CameraSpec)


@dataclass(frozen=True)
class TaskSpec:
    """The task: a constrained LTL formula and how success and cost are measured.

    Attributes:
        formula: Spot-syntax LTL with ``class@Region`` constraints.
        reach_m: A target counts as visited within this distance of the robot's centre [m].
        cycles: Suffix loops to complete for success (0: the prefix alone).
        w_prefix: Weight of the prefix length in the plan cost.
        w_suffix: Weight of the suffix length in the plan cost.
    """

    formula: str
    reach_m: float = 1.0
    cycles: int = 1
    w_prefix: float = 1.0
    w_suffix: float = 1.0


@dataclass(frozen=True)
class Limits:
    """Run limits: ``max_time_s`` of simulated time [s]."""

    max_time_s: float = 600.0


@dataclass(frozen=True)
class PriorObject:
    """What the prior map M says about one object: its id, class and believed position [m]."""

    id: str
    cls: str
    position: XY


@dataclass(frozen=True)
class Episode:
    """One drawn world: the truth the simulator shows and the prior map the robot starts with.

    Attributes:
        seed: The seed it was drawn from.
        objects: Objects present in this episode, with their start positions.
        prior: The prior map's objects (independent of whether they are really there).
    """

    seed: int
    objects: tuple[ObjectInstance, ...]
    prior: tuple[PriorObject, ...]


@dataclass(frozen=True, eq=False)
class Scenario:
    """A validated scenario.

    Attributes:
        name: Scenario name.
        map: The static map.
        objects: Object entries.
        robot: Robot block.
        task: Task block.
        limits: Limits block.
        source: The file it was read from, if any.
        faults: The ``faults:`` block: how imperfect the simulated robot's senses are.
        infeasible: Generated worlds only: why the task cannot be done (``"<subtask>:
            <why>"``), or ``None``.
    """

    name: str
    map: WorldMap
    objects: tuple[ObjectSpec, ...]
    robot: RobotSpec
    task: TaskSpec
    limits: Limits = field(default_factory=Limits)
    source: str | None = None
    faults: Faults = field(default_factory=Faults)
    infeasible: str | None = None

    @property
    def classes(self) -> frozenset[str]:
        """All object classes in the scenario."""
        return frozenset(o.cls for o in self.objects)

    def episode(self, seed: int) -> Episode:
        """Draw one episode (positions, presence) from ``seed``; the same seed, the same world."""
        instances: list[ObjectInstance] = []
        for index, spec in enumerate(self.objects):
            rng = np.random.default_rng(np.random.SeedSequence([int(seed), index]))
            present = rng.random() < spec.present if spec.present < 1.0 else True
            start = _draw_position(self, spec, rng, f"objects[{index}].position")
            if present:
                instances.append(
                    ObjectInstance(spec.id, spec.cls, spec.shape, spec.posture, start, spec.motion)
                )
        prior = tuple(
            PriorObject(o.id, o.cls, o.prior) for o in self.objects if o.prior is not None
        )
        return Episode(int(seed), tuple(instances), prior)

    def with_robot(self, model: RobotModel) -> Scenario:
        """The same scenario with another robot model (radius kept when it was given)."""
        robot = RobotSpec(model, self.robot.start, self.robot.radius_m, self.robot.camera)
        return replace(self, robot=robot)


def _draw_position(scn: Scenario, spec: ObjectSpec, rng: np.random.Generator, path: str) -> XY:
    pos = spec.position
    if isinstance(spec.motion, PatrolMotion):
        return spec.motion.waypoints[0]
    if isinstance(spec.motion, ScriptMotion):
        k = spec.motion.keyframes[0]
        return (k[1], k[2])
    if pos.fixed is not None:
        return pos.fixed
    if pos.one_of is not None:
        return pos.one_of[int(rng.integers(len(pos.one_of)))]
    assert pos.in_region is not None
    radius = footprint_radius(spec.shape, spec.posture)
    drawn = scn.map.sample_free_in(rng, scn.map.regions[pos.in_region], radius + 0.05)
    if drawn is None:
        raise ScenarioError(path, f"region {pos.in_region!r} has no free place", scn.source)
    return drawn
