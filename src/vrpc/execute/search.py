"""Where the robot can still look: the navigator's grid seen through the belief's coverage.

:class:`SearchMap` answers the executive's geometric questions about searching: which free cells
belong to a region (or to no region), which have been seen by the camera, how much of a region is
seen, where the cheapest cell of a cost field is, and how "unseen" a cell's neighbourhood is.
:class:`PathCosts` gives path lengths from the robot and between sites on the navigator's
grids, with the fields cached.
"""

from __future__ import annotations

import math
from collections.abc import Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.ndimage import uniform_filter

from vrpc.navigate import Navigator
from vrpc.navigate.evidence import SleeperGraphs, distances_past_sleepers
from vrpc.world.geometry import XY
from vrpc.world.knowledge import Knowledge
from vrpc.world.worldmap import WorldMap

BoolGrid = NDArray[np.bool_]
FloatGrid = NDArray[np.float64]


class SearchMap:
    """Region masks and coverage on the navigator's free-space grid.

    Args:
        navigator: Its grid is the one searched (cells the robot's centre may occupy).
        world_map: The map (its regions).
    """

    def __init__(self, navigator: Navigator, world_map: WorldMap) -> None:
        self.grid = navigator.grid
        self.map = world_map
        self._region_masks: dict[str, BoolGrid] = {}
        self._rest_mask: BoolGrid | None = None
        self.visited: BoolGrid = np.zeros(self.grid.shape, dtype=bool)
        """Cells the robot itself stood on (searched: its camera cannot see under itself)."""

    # ------------------------------------------------------------------ regions
    def region_mask(self, region: str) -> BoolGrid:
        """Free cells inside ``region`` (cached)."""
        mask = self._region_masks.get(region)
        if mask is None:
            gx, gy = np.meshgrid(self.grid.xs, self.grid.ys)
            poly = self.map.regions[region]
            mask = shapely.contains_xy(poly, gx, gy) & self.grid.free
            self._region_masks[region] = mask
        return mask

    def regions_mask(self, regions: Sequence[str]) -> BoolGrid:
        """Free cells inside any of ``regions`` (every free cell for ``()``)."""
        if not regions:
            return self.grid.free
        mask = np.zeros(self.grid.shape, dtype=bool)
        for r in regions:
            mask |= self.region_mask(r)
        return mask

    def rest_mask(self) -> BoolGrid:
        """Free cells that no region of the map covers (cached)."""
        if self._rest_mask is None:
            covered = self.regions_mask(list(self.map.regions)) \
                if self.map.regions else np.zeros(self.grid.shape, dtype=bool)
            self._rest_mask = self.grid.free & ~covered
        return self._rest_mask

    def region_size(self, region: str | None) -> float:
        """The longer side of a region's bounding box; the map's for ``None`` [m]."""
        if region is None:
            w, h = self.map.size
            return float(max(w, h))
        x0, y0, x1, y1 = self.map.regions[region].bounds
        return float(max(x1 - x0, y1 - y0))

    # ------------------------------------------------------------------ coverage
    def seen_mask(self, knowledge: Knowledge) -> BoolGrid:
        """Cells whose floor the camera has seen, and the cells the robot stood on.

        The camera's are the belief's coverage, resampled to the grid.
        """
        cov = knowledge.coverage
        ii = np.clip((self.grid.ys / knowledge.resolution).astype(int), 0, cov.shape[0] - 1)
        jj = np.clip((self.grid.xs / knowledge.resolution).astype(int), 0, cov.shape[1] - 1)
        return np.asarray(cov[np.ix_(ii, jj)]) | self.visited

    def visit(self, here: XY, radius_m: float = 0.45) -> None:
        """The robot stands at ``here``: nothing its size is within ``radius_m`` [m] of it."""
        self.visited |= self.disc(here, radius_m)

    def forget_visits(self) -> None:
        """A new search round: the places stood on are to be searched again."""
        self.visited[:] = False

    def seen_fraction(self, knowledge: Knowledge, region: str) -> float:
        """Fraction of a region's free cells that the camera has seen."""
        mask = self.region_mask(region)
        n = int(mask.sum())
        return float((mask & self.seen_mask(knowledge)).sum()) / n if n else 1.0

    def unseen_density(self, seen: BoolGrid, radius_m: float) -> FloatGrid:
        """Share of unseen free cells in a square of side ``2·radius_m`` around each cell."""
        window = max(1, round(2.0 * radius_m / self.grid.res) | 1)
        return np.asarray(uniform_filter((self.grid.free & ~seen).astype(np.float64),
                                         size=window, mode="constant"))

    def disc(self, centre: XY, radius_m: float) -> BoolGrid:
        """Cells whose centre lies within ``radius_m`` [m] of ``centre`` (free or not)."""
        gx = self.grid.xs[None, :]
        gy = self.grid.ys[:, None]
        return np.asarray(((gx - centre[0]) ** 2 + (gy - centre[1]) ** 2) <= radius_m**2)

    def cheapest(self, cost: FloatGrid) -> tuple[XY, float]:
        """Centre of the grid cell of least ``cost`` [m], and that cost."""
        k = np.unravel_index(int(np.argmin(cost)), cost.shape)
        return self.grid.center(int(k[0]), int(k[1])), float(cost[k])


class PathCosts:
    """Path lengths on the navigator's grids, with the distance fields cached.

    * :meth:`from_robot` and :meth:`robot_to`: on the current grid (with the obstacles seen),
      from where the robot is (recomputed when it has moved 0.3 m or the grid changed);
    * :meth:`between`: between two sites on the static map (fields cached per half-metre cell).

    Args:
        navigator: The navigator.
    """

    def __init__(self, navigator: Navigator) -> None:
        self.nav = navigator
        self._field_cache: dict[tuple[int, int], FloatGrid] = {}
        self._origin: XY | None = None
        self._field: FloatGrid | None = None
        self._version = -1
        self._static: tuple[XY, int, FloatGrid] | None = None
        self._sleepers: tuple[XY, int, FloatGrid] | None = None
        self._sleeper_graphs: SleeperGraphs = {}

    def from_robot(self, here: XY) -> FloatGrid:
        """Path length from ``here`` to every cell [m] (``inf``: unreachable now)."""
        if self._field is None or self._origin is None or math.dist(
                self._origin, here) > 0.3 or self._version != self.nav.version:
            self._field = self.nav.distances_from(*here)
            self._origin = here
            self._version = self.nav.version
        return self._field

    def from_robot_static(self, here: XY) -> FloatGrid:
        """Path length from ``here`` to every cell [m] as if the people stepped aside."""
        s = self._static
        if s is None or math.dist(s[0], here) > 0.3 or s[1] != self.nav.version:
            s = (here, self.nav.version, self.nav.distances_from(*here, people=False))
            self._static = s
        return s[2]

    def from_robot_past_sleepers(self, here: XY) -> FloatGrid:
        """Path length from ``here`` [m] as if the people stepped aside, but sleepers stay.

        What a search may wait to reach (:func:`vrpc.navigate.evidence.distances_past_sleepers`).
        """
        s = self._sleepers
        if s is None or math.dist(s[0], here) > 0.3 or s[1] != self.nav.version:
            s = (here, self.nav.version,
                 distances_past_sleepers(self.nav, *here, self._sleeper_graphs))
            self._sleepers = s
        return s[2]

    def robot_within(self, here: XY, point: XY, radius_m: float) -> float:
        """Path length from the robot to within ``radius_m`` of ``point`` [m]."""
        return self.nav.distance_within(self.from_robot(here), *point, radius_m)

    def between_within(self, a: XY, b: XY, radius_m: float) -> float:
        """Path length between a site and within ``radius_m`` of another, on the map [m]."""
        return self.nav.distance_within(self._static_field(a), *b, radius_m, static=True)

    def robot_to(self, here: XY, point: XY) -> float:
        """Path length from the robot at ``here`` to ``point`` [m]."""
        return self.nav.distance_at(self.from_robot(here), *point)

    def between(self, a: XY, b: XY) -> float:
        """Path length between two sites on the static map [m]."""
        return self.nav.distance_at(self._static_field(a), *b, static=True)

    def _static_field(self, a: XY) -> NDArray[np.float64]:
        """Path lengths on the map from ``a`` (cached per half-metre cell, at most 129 fields)."""
        key = (round(a[0] * 2), round(a[1] * 2))
        f = self._field_cache.get(key)
        if f is None:
            if len(self._field_cache) > 128:
                self._field_cache.clear()
            f = self.nav.distances_from(*a, static=True)
            self._field_cache[key] = f
        return f


__all__ = ["PathCosts", "SearchMap"]
