"""Values of the offline plan: product waypoints, the lasso plan, subtasks.

**Cost.** A lasso's cost is ``w_prefix · prefix_length + w_suffix · suffix_length``: the Euclidean
lengths [m] of the prefix polyline (start → first accepting waypoint) and of one loop of the suffix
polyline, weighted by the scenario's ``task.weights``.
"""

from __future__ import annotations

import itertools
import math
from collections.abc import Sequence
from dataclasses import dataclass
from typing import Literal

from vrpc.world.geometry import XY

Part = Literal["prefix", "suffix"]


@dataclass(frozen=True)
class Waypoint:
    """A product waypoint: a point and the automaton state after reading its label.

    Attributes:
        xy: Position [m].
        state: Automaton state (the original state number of the :class:`~vrpc.ltl.Buchi`).
    """

    xy: XY
    state: int


@dataclass(frozen=True)
class Transition:
    """Where along the plan the automaton changes state.

    Attributes:
        part: ``prefix`` or ``suffix``.
        segment: Index of the segment (waypoint ``segment`` → ``segment + 1`` of that part).
        point: The point where the transition's label starts to hold [m].
        source: State before.
        target: State after.
        props: The propositions true there (the letter that makes the move).
    """

    part: Part
    segment: int
    point: XY
    source: int
    target: int
    props: frozenset[str]


def polyline_length(points: Sequence[XY]) -> float:
    """Length of a polyline [m]."""
    return sum(math.dist(a, b) for a, b in itertools.pairwise(points))


@dataclass(frozen=True)
class LassoPlan:
    """A lasso path in the product: a prefix walked once, then a suffix loop walked forever.

    Attributes:
        prefix: Waypoints from the start to the accepting waypoint (inclusive).
        suffix: The loop: first waypoint = last waypoint = ``prefix[-1]``.
        transitions: Where the automaton changes state, in path order.
        w_prefix: Weight of the prefix length in the cost.
        w_suffix: Weight of the suffix length in the cost.
    """

    prefix: tuple[Waypoint, ...]
    suffix: tuple[Waypoint, ...]
    transitions: tuple[Transition, ...]
    w_prefix: float = 1.0
    w_suffix: float = 1.0

    @property
    def prefix_points(self) -> list[XY]:
        """Prefix polyline [m]."""
        return [w.xy for w in self.prefix]

    @property
    def suffix_points(self) -> list[XY]:
        """Suffix polyline [m] (closed)."""
        return [w.xy for w in self.suffix]

    @property
    def prefix_length(self) -> float:
        """Prefix length [m]."""
        return polyline_length(self.prefix_points)

    @property
    def suffix_length(self) -> float:
        """Length of one suffix loop [m]."""
        return polyline_length(self.suffix_points)

    @property
    def cost(self) -> float:
        """``w_prefix · prefix_length + w_suffix · suffix_length``."""
        return self.w_prefix * self.prefix_length + self.w_suffix * self.suffix_length


@dataclass(frozen=True)
class Subtask:
    """One goal-reaching subtask τ_i = □¬O ∧ ◇φ_gi of the decomposed plan.

    Attributes:
        prop: Display text of the goal proposition (``doctor@(RoomB|RoomC)``, ``can``, ``l4``).
        locate: Where the plan expects to satisfy it [m]: the instance's believed position for a
            target, the plan's point for a region; ``None`` for a target the prior map cannot place.
        bind: Allowed regions (empty for an unconstrained target; the region itself for a region
            proposition).
        nba_edge: The automaton transition ``(source, target)`` it enables.
        part: ``prefix`` or ``suffix``.
        plain: The plain proposition of the formula (``doctor`` for ``doctor@(RoomB|RoomC)``).
        object_id: The belief id planned with (``None`` for regions and unknown targets).
        point: The plan's waypoint where the transition happens [m].
    """

    prop: str
    locate: XY | None
    bind: tuple[str, ...]
    nba_edge: tuple[int, int]
    part: Part
    plain: str = ""
    object_id: str | None = None
    point: XY | None = None
