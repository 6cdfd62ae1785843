"""The static map of a world: walls, named regions, terrain and furniture."""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass, field
from functools import cached_property

import numpy as np
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon
from shapely.prepared import PreparedGeometry, prep

from vrpc.world.geometry import XY, CollisionChecker, Furniture, Wall
from vrpc.world.terrain import Stairs


@dataclass(frozen=True, eq=False)
class WorldMap:
    """Walls, regions, terrain and furniture of a rectangular map with its origin at (0, 0).

    Attributes:
        size: ``(width, height)`` of the map [m].
        walls: Wall polylines.
        regions: Named polygons (rooms, corridors, areas).
        terrain: Flights of stairs.
        furniture: Boxes on the floor (obstacles).
    """

    size: XY
    walls: tuple[Wall, ...] = ()
    regions: Mapping[str, Polygon] = field(default_factory=dict)
    terrain: tuple[Stairs, ...] = ()
    furniture: tuple[Furniture, ...] = ()

    @property
    def bounds(self) -> tuple[float, float, float, float]:
        """``(xmin, ymin, xmax, ymax)`` [m]."""
        return (0.0, 0.0, float(self.size[0]), float(self.size[1]))

    @cached_property
    def obstacles(self) -> tuple[Polygon, ...]:
        """Footprints of walls and furniture (not inflated)."""
        return tuple(w.polygon() for w in self.walls) + tuple(f.polygon() for f in self.furniture)

    @cached_property
    def _prepared_regions(self) -> dict[str, PreparedGeometry]:
        return {name: prep(poly) for name, poly in self.regions.items()}

    def checker(self, radius: float) -> CollisionChecker:
        """A collision checker for a robot of footprint radius ``radius`` [m] (cached)."""
        cache = self.__dict__.setdefault("_checkers", {})
        key = round(float(radius), 6)
        if key not in cache:
            cache[key] = CollisionChecker(self.obstacles, self.bounds, key)
        return cache[key]

    def regions_at(self, x: float, y: float) -> frozenset[str]:
        """Names of the regions that contain ``(x, y)`` (boundary included)."""
        p = Point(x, y)
        return frozenset(n for n, g in self._prepared_regions.items() if g.covers(p))

    def in_regions(self, x: float, y: float, names: tuple[str, ...]) -> bool:
        """Whether ``(x, y)`` lies in any of the named regions (``()`` means anywhere)."""
        if not names:
            return True
        p = Point(x, y)
        return any(self._prepared_regions[n].covers(p) for n in names if n in self.regions)

    def height_at(self, x: float, y: float) -> float:
        """Floor height at ``(x, y)`` [m] (stairs raise it; 0 elsewhere)."""
        for s in self.terrain:
            h = s.height_at(x, y)
            if h:
                return h
        return 0.0

    def heights_at(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """Vectorised :meth:`height_at` over an N×2 array of points [m]."""
        xy = np.asarray(xy, dtype=float).reshape(-1, 2)
        out = np.zeros(len(xy))
        for s in self.terrain:
            x0, y0, x1, y1 = s.shape.bounds
            inside = (xy[:, 0] >= x0) & (xy[:, 0] <= x1) & (xy[:, 1] >= y0) & (xy[:, 1] <= y1)
            inside &= out == 0.0  # the first flight that raises a point is its floor
            if inside.any():
                out[inside] = s.heights_at(xy.compress(inside, axis=0))  # not xy[inside]: slow
        return out

    def stairs_at(self, x: float, y: float, margin: float = 0.0) -> Stairs | None:
        """The flight of stairs within ``margin`` [m] of ``(x, y)``, if any."""
        p = Point(x, y)
        for s in self.terrain:
            if s.shape.distance(p) <= margin:
                return s
        return None

    def disjoint_region_pairs(self) -> list[frozenset[str]]:
        """Pairs of regions that do not overlap (their propositions exclude each other)."""
        names = sorted(self.regions)
        out = []
        for i, a in enumerate(names):
            for b in names[i + 1:]:
                inter = self.regions[a].intersection(self.regions[b])
                if inter.area <= 1e-9:
                    out.append(frozenset((a, b)))
        return out

    def sample_free_in(
        self, rng: np.random.Generator, region: Polygon, radius: float, tries: int = 500
    ) -> XY | None:
        """A uniformly drawn free point of ``region`` for a disc of ``radius`` [m], or ``None``."""
        checker = self.checker(radius)
        area = region.intersection(checker.free)
        if area.is_empty:
            return None
        xmin, ymin, xmax, ymax = area.bounds
        prepared = prep(area)
        for _ in range(tries):
            x, y = rng.uniform(xmin, xmax), rng.uniform(ymin, ymax)
            if prepared.contains(Point(x, y)):
                return (float(x), float(y))
        return None

    def grid(self, resolution: float) -> tuple[NDArray[np.float64], NDArray[np.float64]]:
        """Cell centres ``(xs, ys)`` of a grid of the map at ``resolution`` [m]."""
        w, h = self.size
        xs = np.arange(resolution / 2.0, w, resolution)
        ys = np.arange(resolution / 2.0, h, resolution)
        return xs, ys
