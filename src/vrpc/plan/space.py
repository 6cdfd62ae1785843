"""The product space of the workspace with a Büchi automaton: letters, guards and the edge rule.

This module is shared by the sampling planner (:mod:`vrpc.plan.tlrrt`), the exact roadmap baseline
(:mod:`vrpc.plan.product`) and the online layer. It builds the labelling function as bit masks
(:mod:`vrpc.plan.labels`: one bit per proposition), the automaton with its guards compiled into
mask pairs and its transitions pruned to those some free point of the workspace can enable
(:mod:`vrpc.plan.compiled`), and decides which product moves a straight segment allows.

**Product semantics.** A product node ``(x, q)`` means: the robot is at ``x`` and the automaton is
in ``q`` *after* reading the letter ``L(x)``. The start reads ``L(x0)`` from an initial state. A
straight
segment from ``x`` to ``x'`` is cut exactly (segment/polygon and segment/circle intersections) into
pieces of constant label: open intervals and the crossing points between them, then the end point
``x'``. A walker that samples the path every ``h <= min_piece_m`` (each vertex once) reads every
interval at least ``min_piece_m`` long one or more times, the shorter intervals and the crossing
points zero or more times, and the end point once. The move ``(x, q) → (x', q')`` is allowed when
``q'`` is reachable *whatever* such a walker reads: after an interval the state must self-loop on
it (it may be read again), and the alternatives opened by skippable pieces are all followed. So a
lasso made of allowed moves is accepted on the word of labels sampled along it at any step below
``min_piece_m``.

Targets whose class has no instance the robot knows of are handled optimistically: a *wildcard*
proposition may be taken true or false wherever a guard needs it (see
:class:`~vrpc.plan.labels.LabelField`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping
from dataclasses import dataclass

from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import polylabel

from vrpc.errors import PlanningError
from vrpc.ltl import Buchi
from vrpc.plan.compiled import CompiledBuchi
from vrpc.plan.labels import LabelField, Piece, both_ways
from vrpc.world.geometry import XY, CollisionChecker
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.labeling import Labeling


@dataclass
class ProductSpace:
    """Everything a planner needs: collision checker, labels, the compiled automaton.

    Build it with :func:`build_space`.

    Attributes:
        checker: Collision checker for the robot's radius.
        field: Label field.
        nba: Compiled, pruned automaton.
        free: The start's free component.
        min_piece_m: Shortest label piece that may carry a transition [m].
    """

    checker: CollisionChecker
    field: LabelField
    nba: CompiledBuchi
    free: BaseGeometry
    min_piece_m: float

    def __post_init__(self) -> None:
        self._seg: dict[tuple[XY, XY], tuple[Piece, ...] | None] = {}

    def pieces(self, a: XY, b: XY) -> tuple[Piece, ...] | None:
        """The pieces of the move a→b, or ``None`` when it collides (cached)."""
        key = (a, b)
        if key in self._seg:
            return self._seg[key]
        if not self.checker.segment_free(a, b):
            self._seg[key] = None
            self._seg[(b, a)] = None
            return None
        fwd, rev = both_ways(self.field, a, b, self.min_piece_m)
        self._seg[key] = fwd
        self._seg[(b, a)] = rev
        return fwd

    def move(self, a: XY, q: int, b: XY) -> int:
        """Bit set of states reachable by the move ``(a, q) → (b, ·)`` (0 when it collides)."""
        pcs = self.pieces(a, b)
        if pcs is None:
            return 0
        return self.nba.move(pcs, q)


def free_component(checker: CollisionChecker, start: XY) -> BaseGeometry:
    """The connected component of the free space that holds ``start``.

    Raises:
        PlanningError: the start is inside an obstacle (or closer than the radius to one).
    """
    if not checker.point_free(*start):
        raise PlanningError(
            f"start ({start[0]:g}, {start[1]:g}) is inside an obstacle (or closer than the "
            f"robot radius {checker.radius:g} m to one)")
    free = checker.free
    p = Point(start)
    geoms = list(getattr(free, "geoms", [free]))
    for g in geoms:
        if g.covers(p):
            return g
    return min(geoms, key=lambda g: g.distance(p))


def representative_point(area: BaseGeometry) -> XY:
    """A point deep inside ``area`` (the pole of inaccessibility of its largest part)."""
    geoms = [g for g in getattr(area, "geoms", [area]) if isinstance(g, Polygon)]
    if not geoms:
        c = area.representative_point()
        return (float(c.x), float(c.y))
    big = max(geoms, key=lambda g: g.area)
    scale = math.sqrt(max(big.area, 1e-12))
    c = polylabel(big, tolerance=scale * 0.01)
    return (float(c.x), float(c.y))


def planning_beliefs(
    labeling: Labeling, beliefs: Iterable[ObjectBelief], free: BaseGeometry
) -> tuple[list[ObjectBelief], list[str]]:
    """Beliefs to plan with and the wildcard propositions.

    A constrained target with no admissible instance gets one *virtual* instance per allowed
    region, at a point deep inside the region's reachable free part (id
    ``virtual:<class>@<region>``). An unconstrained target whose class has no instance at all is a
    wildcard (the online layer will search for it).

    Raises:
        PlanningError: an allowed region of a constrained target has no reachable free point.
    """
    out = list(beliefs)
    wild: list[str] = []
    for prop in sorted(labeling.targets):
        t = labeling.targets[prop]
        if labeling.instances(prop, out):
            continue
        if not t.regions:
            wild.append(prop)
            continue
        added = False
        for r in t.regions:
            area = labeling.map.regions[r].intersection(free)
            if area.is_empty or area.area <= 0:
                continue
            x, y = representative_point(area)
            out.append(ObjectBelief(f"virtual:{t.cls}@{r}", t.cls, (x, y), "prior", False))
            added = True
        if not added:
            raise PlanningError(f"{t.text}: none of its regions ({', '.join(t.regions)}) can be "
                                "reached from the start")
    return out, wild


def is_virtual(belief_id: str) -> bool:
    """Whether a belief id names a virtual (optimistic) placement."""
    return belief_id.startswith("virtual:")


def build_space(
    labeling: Labeling,
    buchi: Buchi,
    checker: CollisionChecker,
    start_xy: XY,
    beliefs: Iterable[ObjectBelief],
    min_piece_m: float | None = None,
) -> tuple[ProductSpace, list[ObjectBelief]]:
    """Build the product space for planning from ``start_xy`` with these beliefs.

    Args:
        labeling: The labelling function of the task.
        buchi: The task's automaton (any pruning already applied).
        checker: Collision checker for the robot's radius.
        start_xy: Where the robot is [m].
        beliefs: Object beliefs (prior and seen).
        min_piece_m: Shortest label piece that may carry a transition [m] (default: 1/1000 of
            the map's larger side).

    Returns:
        The space and the beliefs it plans with (including virtual placements).

    Raises:
        PlanningError: the start is not free, or a region target cannot be reached.
    """
    free = free_component(checker, start_xy)
    plan_beliefs, wild = planning_beliefs(labeling, beliefs, free)
    field = LabelField(labeling, plan_beliefs, wild)
    nba = CompiledBuchi(buchi, field, free)
    if min_piece_m is None:
        min_piece_m = 1e-3 * max(labeling.map.size)
    return ProductSpace(checker, field, nba, free, float(min_piece_m)), plan_beliefs


def diagnose_infeasible(space: ProductSpace, start_letter: int) -> str:
    """A sentence saying why no accepting lasso exists (which propositions cannot be reached)."""
    field = space.field
    missing = []
    for p in field.props:
        if field.wild & field.bit[p]:
            continue
        s = field.prop_set(p)
        if s.is_empty or s.intersection(space.free).is_empty:
            text = field.labeling.targets[p].text if p in field.labeling.targets else p
            missing.append(text)
    if missing:
        return ("cannot be reached from the start (walls or obstacles leave no way, or no "
                "known instance): " + ", ".join(missing))
    return "the task cannot be satisfied in this map (no accepting lasso in the product)"


def labels_mapping(field: LabelField, letter: int) -> Mapping[str, bool]:
    """A letter as a name → truth mapping (for display)."""
    return {p: bool(letter & b) for p, b in field.bit.items()}
