"""The labelling function L(x): which of the task's propositions hold at a robot position.

Each plain proposition of a :class:`~vrpc.ltl.ConstrainedTask` is one of:

* a **region** proposition (a region's own name): true while the robot is inside that region;
* a **target** proposition (``class`` or ``class@(B | C)``): true where the robot is within
  ``reach_m`` of an instance of ``class`` whose position lies in one of the allowed regions
  (any position for an unconstrained target). This is the paper's ``L_X^B``.

A proposition that names neither a region nor an object class of the scenario is an error.
"""

from __future__ import annotations

import math
from collections.abc import Collection, Iterable, Mapping
from dataclasses import dataclass

from vrpc.errors import ScenarioError
from vrpc.ltl import ConstrainedTask, atoms, unsplit
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.worldmap import WorldMap


@dataclass(frozen=True)
class Target:
    """A target proposition: visit an instance of ``cls`` located in one of ``regions``.

    Attributes:
        prop: The plain proposition in the formula.
        cls: The object class.
        regions: Allowed regions (``()``: anywhere).
        text: Display form (``doctor@(RoomB|RoomC)``).
    """

    prop: str
    cls: str
    regions: tuple[str, ...]
    text: str

    def admits(self, world_map: WorldMap, position: XY) -> bool:
        """Whether an instance at ``position`` satisfies the position constraint."""
        return world_map.in_regions(position[0], position[1], self.regions)


class Labeling:
    """L(x) for one task on one map.

    Args:
        task: The parsed constrained task.
        world_map: The map (regions).
        classes: Object classes that exist in the scenario (known to the robot's detector).
        reach_m: Visit distance [m].

    Raises:
        ScenarioError: a proposition is neither a region nor a class, or a constraint names a
            region the map lacks.
    """

    def __init__(
        self,
        task: ConstrainedTask,
        world_map: WorldMap,
        classes: Collection[str],
        reach_m: float,
    ) -> None:
        self.task = task
        self.map = world_map
        self.reach_m = float(reach_m)
        self.region_props: tuple[str, ...] = ()
        targets: dict[str, Target] = {}
        regions = []
        for prop in sorted(atoms(task.formula)):
            if prop in task.bindings:
                b = task.bindings[prop]
                for r in b.regions:
                    if r not in world_map.regions:
                        raise ScenarioError("task.formula",
                                            f"{b.text}: the map has no region {r!r}")
                targets[prop] = Target(prop, b.cls, tuple(b.regions), b.text)
            elif prop in world_map.regions:
                regions.append(prop)
            elif prop in classes:
                targets[prop] = Target(prop, prop, (), prop)
            else:
                word = unsplit(task.text, prop)
                hint = f'; did you mean "{word}" (quoted)?' if word else ""
                raise ScenarioError(
                    "task.formula",
                    f"proposition {prop!r} is neither a region of the map "
                    f"({', '.join(sorted(world_map.regions)) or 'none'}) nor an object class "
                    f"({', '.join(sorted(classes)) or 'none'}){hint}",
                )
        self.region_props = tuple(regions)
        self.targets: Mapping[str, Target] = targets

    @property
    def props(self) -> tuple[str, ...]:
        """All propositions, regions first."""
        return (*self.region_props, *sorted(self.targets))

    def exclusions(self) -> list[frozenset[str]]:
        """Groups of region propositions that cannot hold together (disjoint regions)."""
        mine = set(self.region_props)
        return [p for p in self.map.disjoint_region_pairs() if p <= mine]

    def instances(self, prop: str, beliefs: Iterable[ObjectBelief],
                  confirmed_only: bool = False) -> list[ObjectBelief]:
        """Beliefs that can satisfy target ``prop`` (right class, allowed region)."""
        t = self.targets[prop]
        return [b for b in beliefs if b.cls == t.cls and (b.confirmed or not confirmed_only)
                and t.admits(self.map, b.position)]

    def label(self, x: float, y: float, beliefs: Iterable[ObjectBelief],
              confirmed_only: bool = False) -> frozenset[str]:
        """The set of propositions true with the robot at ``(x, y)``.

        Args:
            x: Robot position [m].
            y: Robot position [m].
            beliefs: Object beliefs to label with (prior and/or seen).
            confirmed_only: Count only camera-confirmed objects (the runtime gate).
        """
        here = self.map.regions_at(x, y)
        out = {p for p in self.region_props if p in here}
        blist = list(beliefs)
        for prop, t in self.targets.items():
            for b in blist:
                if b.cls != t.cls or (confirmed_only and not b.confirmed):
                    continue
                if math.hypot(b.position[0] - x, b.position[1] - y) <= self.reach_m and t.admits(
                    self.map, b.position
                ):
                    out.add(prop)
                    break
        return frozenset(out)
