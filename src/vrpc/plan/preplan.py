"""The offline pre-planner: scenario → automaton → TL-RRT* lasso → subtasks.

:func:`plan_scenario` is what ``vrpc plan`` and the mission runner call; :func:`plan_from` plans
from any product state and belief (the ``replan`` executive calls it whenever knowledge changes).
"""

from __future__ import annotations

import itertools
import time
from collections.abc import Iterable, Mapping
from dataclasses import dataclass
from typing import Any

import numpy as np

from vrpc.errors import PlanningError
from vrpc.ltl import Buchi, ConstrainedTask, translate
from vrpc.plan.decompose import decompose
from vrpc.plan.lasso import LassoPlan, Subtask
from vrpc.plan.product import exact_lasso
from vrpc.plan.space import ProductSpace, build_space, diagnose_infeasible
from vrpc.plan.tlrrt import TLRRTParams, TLRRTStar
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.labeling import Labeling
from vrpc.world.scenario import Scenario


@dataclass(frozen=True, eq=False)
class PlanResult:
    """A pre-plan and what it was made from.

    Attributes:
        scenario: Scenario name (``""`` when planned from a state).
        seed: Seed of the episode and of the planner's random choices.
        plan: The TL-RRT* lasso.
        subtasks: Its decomposition.
        planning_time_s: Wall time of the whole planning call [s].
        first_solution_s: Time until TL-RRT* held its first lasso [s].
        optimal: The exact roadmap optimum, when asked for.
        beliefs: Beliefs planned with (prior map objects plus virtual placements).
        space: The product space (labels, pruned automaton, collision checker).
        buchi: The task automaton (exclusion-pruned).
        labeling: The labelling function.
    """

    scenario: str
    seed: int
    plan: LassoPlan
    subtasks: tuple[Subtask, ...]
    planning_time_s: float
    first_solution_s: float
    optimal: LassoPlan | None
    beliefs: tuple[ObjectBelief, ...]
    space: ProductSpace
    buchi: Buchi
    labeling: Labeling

    @property
    def cost(self) -> float:
        """The plan's cost ``w_prefix · prefix_length + w_suffix · suffix_length``."""
        return self.plan.cost

    def to_json(self) -> dict[str, Any]:
        """The ``Plan`` document of ``shared/DESIGN.md``.

        ``prefix_cost`` and ``suffix_cost`` are the weighted parts (``w_prefix · prefix_length``,
        ``w_suffix · suffix_length``); they add up to ``cost``.
        """
        p = self.plan

        def pts(ws: Iterable[XY]) -> list[list[float]]:
            return [[round(x, 6), round(y, 6)] for x, y in ws]

        return {
            "scenario": self.scenario,
            "seed": self.seed,
            "cost": round(p.cost, 6),
            "prefix_cost": round(p.w_prefix * p.prefix_length, 6),
            "suffix_cost": round(p.w_suffix * p.suffix_length, 6),
            "planning_time_s": round(self.planning_time_s, 4),
            "optimal_cost": None if self.optimal is None else round(self.optimal.cost, 6),
            "subtasks": [
                {"prop": s.prop,
                 "locate": None if s.locate is None else [round(s.locate[0], 6),
                                                          round(s.locate[1], 6)],
                 "bind": list(s.bind), "part": s.part}
                for s in self.subtasks
            ],
            "prefix": pts(p.prefix_points),
            "suffix": pts(p.suffix_points),
        }


def task_automaton(formula: str, labeling: Labeling) -> Buchi:
    """The task's automaton over plain propositions, pruned with the exclusion groups."""
    ct = ConstrainedTask.parse(formula)
    return translate(ct.formula).with_exclusions(labeling.exclusions())


def scenario_labeling(scenario: Scenario) -> Labeling:
    """The labelling function of a scenario's task."""
    ct = ConstrainedTask.parse(scenario.task.formula)
    return Labeling(ct, scenario.map, scenario.classes, scenario.task.reach_m)


def prior_beliefs(scenario: Scenario, seed: int = 0) -> list[ObjectBelief]:
    """The prior map M of an episode as beliefs."""
    return [ObjectBelief(p.id, p.cls, p.position, "prior", False)
            for p in scenario.episode(seed).prior]


def plan_scenario(
    scenario: Scenario,
    seed: int = 0,
    budget_s: float | None = None,
    exact: bool = False,
    params: TLRRTParams | None = None,
) -> PlanResult:
    """Pre-plan a scenario from the robot's start with the prior map M.

    Args:
        scenario: The scenario.
        seed: Episode seed (the prior map) and seed of the planner's random choices.
        budget_s: ``None``: first-solution mode; else anytime mode for this long [s].
        exact: Also compute the exact roadmap optimum (``PlanResult.optimal``).
        params: TL-RRT* tuning.

    Raises:
        PlanningError: no plan exists or none was found; the message names the propositions
            that cannot be reached.
    """
    labeling = scenario_labeling(scenario)
    buchi = task_automaton(scenario.task.formula, labeling)
    x, y, _ = scenario.robot.start
    res = plan_from(labeling, buchi, (x, y), prior_beliefs(scenario, seed),
                    radius_m=scenario.robot.radius_m, w_prefix=scenario.task.w_prefix,
                    w_suffix=scenario.task.w_suffix, budget_s=budget_s, exact=exact,
                    seed=seed, params=params)
    return PlanResult(scenario.name, seed, res.plan, res.subtasks, res.planning_time_s,
                      res.first_solution_s, res.optimal, res.beliefs, res.space, res.buchi,
                      res.labeling)


def plan_from(
    labeling: Labeling,
    buchi: Buchi,
    start_xy: XY,
    beliefs: Iterable[ObjectBelief],
    *,
    start_states: Iterable[int] | None = None,
    radius_m: float = 0.3,
    w_prefix: float = 1.0,
    w_suffix: float = 1.0,
    budget_s: float | None = None,
    exact: bool = False,
    seed: int = 0,
    rng: np.random.Generator | None = None,
    params: TLRRTParams | None = None,
) -> PlanResult:
    """Plan a lasso from a product state with the given beliefs.

    Args:
        labeling: The task's labelling function.
        buchi: The task automaton (as from :func:`task_automaton`).
        start_xy: The robot's position [m].
        beliefs: What the robot believes about the objects (prior and/or seen).
        start_states: Automaton states (of ``buchi``) the robot is in, *after* reading the label
            of ``start_xy``; ``None``: the initial states reading it.
        radius_m: Robot footprint radius [m].
        w_prefix: Prefix weight of the cost.
        w_suffix: Suffix weight of the cost.
        budget_s: ``None``: first solution; else anytime for this long [s].
        exact: Also compute the exact roadmap optimum.
        seed: Seed of the random choices (when ``rng`` is not given).
        rng: Random generator.
        params: TL-RRT* tuning.

    Raises:
        PlanningError: start inside an obstacle, empty language, unreachable propositions, or no
            lasso found (by TL-RRT* within its iterations, nor on the exact roadmap after it).
    """
    t0 = time.perf_counter()
    if buchi.is_empty():
        raise PlanningError("the task formula is unsatisfiable (its automaton accepts nothing)")
    checker = labeling.map.checker(radius_m)
    space, plan_beliefs = build_space(labeling, buchi, checker, start_xy, beliefs)
    letter0 = space.field.letter(*start_xy)
    if start_states is None:
        mask = space.nba.initial_states(letter0)
        states = [i for i in range(space.nba.n) if (mask >> i) & 1]
    else:
        index = {s: i for i, s in enumerate(space.nba.names)}
        states = [index[s] for s in start_states if s in index]
    if not states:
        raise PlanningError("the task is violated at the start position (no automaton state "
                            "accepts its label)")
    if not space.nba.accepting:
        raise PlanningError(diagnose_infeasible(space, letter0))
    gen = rng if rng is not None else np.random.default_rng(seed)
    planner = TLRRTStar(space, start_xy, states, gen, w_prefix, w_suffix, params)
    optimal = None
    try:
        plan = planner.solve(budget_s)
    except PlanningError as exc:
        # sampling is weak in narrow passages (doors in series round a forbidden room): the
        # exact roadmap decides, and its lasso is the plan; none there either: no lasso at all
        try:
            optimal = exact_lasso(space, start_xy, states, w_prefix, w_suffix).plan
        except PlanningError:
            raise exc from None
        plan = optimal
    first = planner.first_solution_s or time.perf_counter() - t0
    elapsed = time.perf_counter() - t0
    if exact and optimal is None:
        optimal = exact_lasso(space, start_xy, states, w_prefix, w_suffix).plan
    return PlanResult("", seed, plan, decompose(plan, space), elapsed, first, optimal,
                      tuple(plan_beliefs), space, buchi, labeling)


def word_along(space: ProductSpace, points: Iterable[XY], step_m: float) -> list[frozenset[str]]:
    """Labels sampled along a polyline every ``step_m`` [m], each vertex once (for checks)."""
    pts = list(points)
    out: list[frozenset[str]] = []
    if not pts:
        return out
    out.append(space.field.names(space.field.letter(*pts[0])))
    for a, b in itertools.pairwise(pts):
        n = int(np.ceil(np.hypot(b[0] - a[0], b[1] - a[1]) / step_m))
        for k in range(1, n):
            t = k / n
            out.append(space.field.names(space.field.letter(a[0] + t * (b[0] - a[0]),
                                                            a[1] + t * (b[1] - a[1]))))
        out.append(space.field.names(space.field.letter(*b)))
    return out


def beliefs_by_id(beliefs: Iterable[ObjectBelief]) -> Mapping[str, ObjectBelief]:
    """Beliefs keyed by id."""
    return {b.id: b for b in beliefs}
