"""Geodesic distance fields on a free-space grid: how far, around walls, to a target set.

TL-RRT* uses them to aim its biased samples: instead of steering straight at a set behind a wall,
a biased sample lies one step ahead along the shortest grid path from the tree's frontier toward
the set that enables the next automaton transition.
"""

from __future__ import annotations

import math

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import coo_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry.base import BaseGeometry

from vrpc.world.geometry import XY, CollisionChecker


class FreeGrid:
    """An 8-connected grid of the free cells of a map.

    Args:
        checker: Collision checker (the robot's radius).
        free: The free region to grid (the start's component).
        cell: Cell size [m].
    """

    def __init__(self, checker: CollisionChecker, free: BaseGeometry, cell: float) -> None:
        xmin, ymin, xmax, ymax = checker.bounds
        self.cell = float(cell)
        self.x0, self.y0 = xmin, ymin
        self.nx = max(1, math.ceil((xmax - xmin) / cell))
        self.ny = max(1, math.ceil((ymax - ymin) / cell))
        gx, gy = np.meshgrid(xmin + (np.arange(self.nx) + 0.5) * cell,
                             ymin + (np.arange(self.ny) + 0.5) * cell)
        self.centers = np.column_stack([gx.ravel(), gy.ravel()])
        shapely.prepare(free)
        ok = shapely.intersects_xy(free, self.centers[:, 0], self.centers[:, 1])
        ok &= checker.points_free(self.centers)
        self.free = ok
        idx = np.arange(self.nx * self.ny).reshape(self.ny, self.nx)
        rows, cols, w = [], [], []
        for di, dj, cost in ((0, 1, 1.0), (1, 0, 1.0), (1, 1, math.sqrt(2)),
                             (1, -1, math.sqrt(2))):
            a = idx[max(0, -di):self.ny - max(0, di), max(0, -dj):self.nx - max(0, dj)]
            b = idx[max(0, -di) + di:self.ny - max(0, di) + di,
                    max(0, -dj) + dj:self.nx - max(0, dj) + dj]
            a, b = a.ravel(), b.ravel()
            m = ok[a] & ok[b]
            rows.append(a[m])
            cols.append(b[m])
            w.append(np.full(int(m.sum()), cost * cell))
        r = np.concatenate(rows)
        c = np.concatenate(cols)
        ww = np.concatenate(w)
        n = self.nx * self.ny
        self.graph = coo_matrix((np.concatenate([ww, ww]), (np.concatenate([r, c]),
                                                            np.concatenate([c, r]))),
                                shape=(n, n)).tocsr()
        # neighbour table for descents
        self._nbr = np.full((n, 8), -1, dtype=np.int64)
        k = 0
        for di in (-1, 0, 1):
            for dj in (-1, 0, 1):
                if di == 0 and dj == 0:
                    continue
                ii, jj = np.divmod(np.arange(n), self.nx)
                ti, tj = ii + di, jj + dj
                inside = (ti >= 0) & (ti < self.ny) & (tj >= 0) & (tj < self.nx)
                tgt = np.where(inside, ti * self.nx + tj, -1)
                self._nbr[:, k] = tgt
                k += 1

    def index(self, x: float, y: float) -> int:
        """The cell holding ``(x, y)`` (clamped to the grid)."""
        j = min(max(int((x - self.x0) / self.cell), 0), self.nx - 1)
        i = min(max(int((y - self.y0) / self.cell), 0), self.ny - 1)
        return i * self.nx + j

    def indices(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """Cells of N points."""
        j = np.clip(((xy[:, 0] - self.x0) / self.cell).astype(int), 0, self.nx - 1)
        i = np.clip(((xy[:, 1] - self.y0) / self.cell).astype(int), 0, self.ny - 1)
        return np.asarray(i * self.nx + j, dtype=np.int64)

    def field(self, targets: NDArray[np.float64]) -> GeodesicField:
        """The grid distance [m] from every cell to the nearest of the target points."""
        cells = np.unique(self.indices(np.asarray(targets).reshape(-1, 2)))
        cells = cells[self.free[cells]]
        if not len(cells):
            return GeodesicField(self, np.full(self.nx * self.ny, np.inf))
        d = dijkstra(self.graph, indices=cells, min_only=True)
        return GeodesicField(self, np.asarray(d))


class GeodesicField:
    """Distances to a target set over a :class:`FreeGrid`, with steepest-descent walks."""

    def __init__(self, grid: FreeGrid, dist: NDArray[np.float64]) -> None:
        self.grid = grid
        self.dist = dist
        nb = grid._nbr
        dn = np.where(nb >= 0, dist[np.maximum(nb, 0)], np.inf)
        best = np.argmin(dn, axis=1)
        nxt = nb[np.arange(len(dist)), best]
        better = dn[np.arange(len(dist)), best] < dist
        self.next = np.where(better, nxt, np.arange(len(dist)))

    def at(self, xy: NDArray[np.float64]) -> NDArray[np.float64]:
        """Distance [m] at N points (inf off the free grid)."""
        return np.asarray(self.dist[self.grid.indices(np.asarray(xy).reshape(-1, 2))])

    def walk(self, start: XY, step_m: float) -> list[XY]:
        """Cell centres along the steepest descent from ``start``, up to ``step_m`` [m] of it."""
        c = self.grid.index(*start)
        if not math.isfinite(self.dist[c]):
            return []
        steps = max(1, int(step_m / self.grid.cell))
        out = []
        for _ in range(steps):
            n = int(self.next[c])
            if n == c:
                break
            c = n
            p = self.grid.centers[c]
            out.append((float(p[0]), float(p[1])))
        return out
