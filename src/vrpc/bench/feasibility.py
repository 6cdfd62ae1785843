"""The generator's feasibility claim, checked by the exact planner on the omniscient map.

The *omniscient map* of a world is its map with every true static obstacle added as furniture
(the crates in blocked doorways, bins, standing bystanders), and the true positions of every
target instance present as the beliefs (no wildcards: a class with no instance has none).
:func:`check_world` runs the exact product planner (:func:`vrpc.plan.exact_lasso`) on it: a
world claimed feasible must have an accepting lasso, a world claimed infeasible must have none.
"""

from __future__ import annotations

import dataclasses
import time
from dataclasses import dataclass

from vrpc.errors import PlanningError
from vrpc.plan import exact_lasso, task_automaton
from vrpc.plan.compiled import CompiledBuchi
from vrpc.plan.labels import LabelField
from vrpc.plan.preplan import scenario_labeling
from vrpc.plan.space import ProductSpace, free_component
from vrpc.world.classes import is_person
from vrpc.world.geometry import Furniture
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.objects import BoxShape, footprint_radius
from vrpc.world.scenario import Scenario
from vrpc.world.worldmap import WorldMap


@dataclass(frozen=True)
class FeasibilityCheck:
    """The exact planner's answer for one world.

    Attributes:
        name: The world's name.
        claimed_feasible: What the generator says.
        plan_found: Whether the exact planner found an accepting lasso.
        cost: The optimal lasso's cost [m] (``None`` without one).
        detail: The planner's reason when there is none.
        seconds: Wall time of the check [s].
    """

    name: str
    claimed_feasible: bool
    plan_found: bool
    cost: float | None
    detail: str
    seconds: float

    @property
    def agrees(self) -> bool:
        """Whether the claim and the planner agree."""
        return self.claimed_feasible == self.plan_found


def omniscient_map(scn: Scenario, seed: int = 0) -> WorldMap:
    """The map with every true static obstacle that is not a target added as furniture."""
    targets = scenario_labeling(scn).targets
    target_classes = {t.cls for t in targets.values()}
    extra = []
    for o in scn.episode(seed).objects:
        if o.cls in target_classes or not o.is_static:
            continue
        if isinstance(o.shape, BoxShape):
            size = (o.shape.size[0], o.shape.size[1])
        else:
            r = footprint_radius(o.shape, o.posture)
            if is_person(o.cls):  # the robot keeps its distance from a bystander
                r = max(r, 0.7)
            size = (2.0 * r, 2.0 * r)
        extra.append(Furniture(o.start, size, 1.0))
    return dataclasses.replace(scn.map, furniture=scn.map.furniture + tuple(extra))


def check_world(scn: Scenario, seed: int = 0, resolution_m: float = 1.0) -> FeasibilityCheck:
    """Run the exact planner on the omniscient map of ``scn`` (see the module doc).

    Args:
        scn: The world.
        seed: Its episode seed.
        resolution_m: The roadmap's boundary sampling step [m] (the planner's default is
            1/66 of the map's larger side; a coarser roadmap finds a lasso where the claim is
            true in a fraction of the time, the corners of every obstacle stay in it).
    """
    t0 = time.perf_counter()
    wm = omniscient_map(scn, seed)
    omni = dataclasses.replace(scn, map=wm)
    labeling = scenario_labeling(omni)
    buchi = task_automaton(scn.task.formula, labeling)
    targets = {t.cls for t in labeling.targets.values()}
    beliefs = [ObjectBelief(o.id, o.cls, o.start, "prior", False)
               for o in scn.episode(seed).objects if o.cls in targets]
    x, y, _ = scn.robot.start
    found, cost, detail = False, None, ""
    try:
        checker = wm.checker(scn.robot.radius_m)
        free = free_component(checker, (x, y))
        field = LabelField(labeling, beliefs, ())
        nba = CompiledBuchi(buchi, field, free)
        space = ProductSpace(checker, field, nba, free, 1e-3 * max(wm.size))
        mask = nba.initial_states(field.letter(x, y))
        states = [i for i in range(nba.n) if (mask >> i) & 1]
        if not states or not nba.accepting:
            raise PlanningError("no accepting state can be reached")
        res = exact_lasso(space, (x, y), states, scn.task.w_prefix, scn.task.w_suffix,
                          resolution_m=resolution_m)
        found, cost = True, float(res.plan.cost)
    except PlanningError as exc:
        detail = str(exc)
    return FeasibilityCheck(scn.name, scn.infeasible is None, found, cost, detail,
                            time.perf_counter() - t0)


__all__ = ["FeasibilityCheck", "check_world", "omniscient_map"]
