"""Where the task forbids the robot to go: cells whose label would leave no live automaton run.

In automaton state ``q`` a place with letter ``L`` (the regions it lies in, and the targets
within reach of a believed instance there) is *forbidden* when no transition out of ``q`` that
holds on ``L`` leads to a live state (one from which acceptance is still reachable), the
self-loop included: entering it would violate the task (``G !WardD``; ``!b U a`` before ``a``).
:class:`SafetyMask` rasterises that on the navigator's grid, so paths, goals and searches stay
out of such places. Believed instances count whether confirmed or not: the camera may confirm
one the moment the robot is within reach of it.
"""

from __future__ import annotations

from collections.abc import Sequence

import numpy as np
import shapely
from numpy.typing import NDArray

from vrpc.ltl.automaton import Buchi
from vrpc.navigate import FreeGrid
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.labeling import Labeling

BoolGrid = NDArray[np.bool_]


class SafetyMask:
    """Forbidden cells per automaton state and belief.

    Args:
        buchi: The task's automaton.
        labeling: The labelling function.
        grid: The navigator's grid.
        dead: States from which no accepting state can be reached.
        margin_m: Extra distance kept from a forbidden target's reach disc [m] (path
            following is not exact).
    """

    def __init__(self, buchi: Buchi, labeling: Labeling, grid: FreeGrid, dead: frozenset[int],
                 margin_m: float = 0.3) -> None:
        self.buchi = buchi
        self.labeling = labeling
        self.grid = grid
        self.dead = dead
        self.margin_m = margin_m
        self.props = list(labeling.region_props) + sorted(labeling.targets)
        gx, gy = np.meshgrid(grid.xs, grid.ys)
        self._codes = np.zeros(grid.shape, dtype=np.int64)
        for k, r in enumerate(labeling.region_props):
            inside = shapely.contains_xy(labeling.map.regions[r], gx, gy)
            self._codes |= np.where(inside, 1 << k, 0)
        self._key: tuple[object, ...] | None = None
        self._mask: BoolGrid = np.zeros(grid.shape, dtype=bool)

    def allowed(self, q: int, letter: frozenset[str]) -> bool:
        """Whether the run may read ``letter`` in state ``q`` and stay alive."""
        return any(g.holds(letter) and d not in self.dead for g, d in
                   self.buchi.edges.get(q, ()))

    def mask(self, q: int, beliefs: Sequence[ObjectBelief]) -> BoolGrid:
        """The forbidden cells in state ``q`` with these beliefs (cached)."""
        targets = self.labeling.targets
        discs: list[tuple[int, tuple[float, float]]] = []
        for j, prop in enumerate(sorted(targets)):
            for b in self.labeling.instances(prop, beliefs):
                discs.append((j, (round(b.position[0], 1), round(b.position[1], 1))))
        key = (q, tuple(discs))
        if key == self._key:
            return self._mask
        codes = self._codes.copy()
        nr = len(self.labeling.region_props)
        reach = self.labeling.reach_m + self.margin_m
        for j, c in discs:
            codes |= np.where(self.grid.disc(c, reach), 1 << (nr + j), 0)
        mask = np.zeros(self.grid.shape, dtype=bool)
        for code in np.unique(codes):
            letter = frozenset(p for k, p in enumerate(self.props) if (int(code) >> k) & 1)
            if not self.allowed(q, letter):
                mask |= codes == code
        self._key, self._mask = key, mask
        return mask


__all__ = ["SafetyMask"]
