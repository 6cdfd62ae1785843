"""One free-space grid: the map rasterised for a robot footprint, with grid shortest paths.

:class:`FreeGrid` is an 8-connected raster of cells whose centres the robot's footprint may
occupy. Its :meth:`~FreeGrid.graph` weights each move by its length, optionally times a per-cell
cost (the navigator's wall-clearance penalty), and optionally forbids cutting the corner of a
blocked cell; shortest paths are Dijkstra on that graph (:func:`scipy.sparse.csgraph.dijkstra`,
C speed). The navigator ranks goals and follows paths on it; TL-RRT* aims its biased samples down
a :class:`GeodesicField` (distance to a target set around walls) on it.
"""

from __future__ import annotations

import math
from collections.abc import Callable, Sequence

import numpy as np
import shapely
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry.base import BaseGeometry

from vrpc.world.geometry import XY, CollisionChecker
from vrpc.world.worldmap import WorldMap

NEIGHBOURS: tuple[tuple[int, int], ...] = (
    (-1, -1), (-1, 0), (-1, 1), (0, -1), (0, 1), (1, -1), (1, 0), (1, 1))
"""Row and column offsets of the 8 neighbours of a cell (in increasing flat-index order)."""
_OFFSET_I = np.array([di for di, _ in NEIGHBOURS], dtype=np.int64)
_OFFSET_J = np.array([dj for _, dj in NEIGHBOURS], dtype=np.int64)
_STEP = np.array([math.hypot(di, dj) for di, dj in NEIGHBOURS])


class FreeGrid:
    """The free cells of a map on a regular grid.

    Cells are addressed ``(i, j)`` (row along y, column along x) or by flat index
    ``i * cols + j``.

    Args:
        xs: Cell-centre x coordinates [m], increasing, regularly spaced by ``res``.
        ys: Cell-centre y coordinates [m], likewise.
        res: Cell size [m].
        free: ``(len(ys), len(xs))`` mask of the cells the robot's centre may occupy.
        origin: The grid's lower-left corner [m] (default: half a cell below the first centre).
    """

    def __init__(self, xs: NDArray[np.floating], ys: NDArray[np.floating], res: float,
                 free: NDArray[np.bool_], origin: XY | None = None) -> None:
        self.xs = np.asarray(xs, dtype=float)
        self.ys = np.asarray(ys, dtype=float)
        self.res = float(res)
        self.shape: tuple[int, int] = (len(self.ys), len(self.xs))
        if free.shape != self.shape:
            raise ValueError(f"free mask of shape {free.shape}, grid of shape {self.shape}")
        self.free: NDArray[np.bool_] = free
        self.x0, self.y0 = origin if origin is not None else (
            float(self.xs[0] - 0.5 * self.res), float(self.ys[0] - 0.5 * self.res))

    # ------------------------------------------------------------------ construction
    @classmethod
    def for_robot(cls, world_map: WorldMap, radius_m: float, res: float) -> FreeGrid:
        """The map's grid (origin at its lower-left corner) for a footprint of ``radius_m``."""
        xs, ys = world_map.grid(res)
        gx, gy = np.meshgrid(xs, ys)
        checker = world_map.checker(radius_m)
        free = checker.points_free(np.column_stack([gx.ravel(), gy.ravel()]))
        return cls(xs, ys, res, free.reshape(len(ys), len(xs)), origin=(0.0, 0.0))

    @classmethod
    def within(cls, checker: CollisionChecker, area: BaseGeometry, res: float) -> FreeGrid:
        """The grid of the checker's bounds, free where a centre is in ``area`` and collision-free.

        Args:
            checker: Collision checker for the robot's footprint.
            area: The region to grid (e.g. the start's free component).
            res: Cell size [m].
        """
        xmin, ymin, xmax, ymax = checker.bounds
        nx = max(1, math.ceil((xmax - xmin) / res))
        ny = max(1, math.ceil((ymax - ymin) / res))
        xs = xmin + (np.arange(nx) + 0.5) * res
        ys = ymin + (np.arange(ny) + 0.5) * res
        gx, gy = np.meshgrid(xs, ys)
        centers = np.column_stack([gx.ravel(), gy.ravel()])
        shapely.prepare(area)
        ok = shapely.intersects_xy(area, centers[:, 0], centers[:, 1])
        ok &= checker.points_free(centers)
        return cls(xs, ys, res, ok.reshape(ny, nx), origin=(xmin, ymin))

    # ------------------------------------------------------------------ addressing
    @property
    def size(self) -> int:
        """Number of cells."""
        return self.shape[0] * self.shape[1]

    def cell(self, x: float, y: float) -> tuple[int, int]:
        """Row and column of the cell holding ``(x, y)`` (clamped to the grid)."""
        j = min(max(math.floor((x - self.x0) / self.res), 0), self.shape[1] - 1)
        i = min(max(math.floor((y - self.y0) / self.res), 0), self.shape[0] - 1)
        return int(i), int(j)

    def index(self, x: float, y: float) -> int:
        """Flat index of the cell holding ``(x, y)`` (clamped)."""
        i, j = self.cell(x, y)
        return i * self.shape[1] + j

    def indices(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """Flat indices of the cells holding N points ``(N, 2)`` (clamped)."""
        j = np.clip(np.floor((xy[:, 0] - self.x0) / self.res).astype(int), 0, self.shape[1] - 1)
        i = np.clip(np.floor((xy[:, 1] - self.y0) / self.res).astype(int), 0, self.shape[0] - 1)
        return np.asarray(i * self.shape[1] + j, dtype=np.int64)

    def center(self, i: int, j: int) -> XY:
        """Centre of cell ``(i, j)`` [m]."""
        return (float(self.xs[j]), float(self.ys[i]))

    def center_of(self, k: int) -> XY:
        """Centre of the cell of flat index ``k`` [m]."""
        return self.center(k // self.shape[1], k % self.shape[1])

    def disc(self, c: XY, r: float) -> NDArray[np.bool_]:
        """Mask of the cells whose centre is within ``r`` [m] of ``c``."""
        mask = np.zeros(self.shape, dtype=bool)
        i0, j0 = self.cell(c[0] - r, c[1] - r)
        i1, j1 = self.cell(c[0] + r, c[1] + r)
        gx = self.xs[None, j0:j1 + 1]
        gy = self.ys[i0:i1 + 1, None]
        mask[i0:i1 + 1, j0:j1 + 1] = ((gx - c[0]) ** 2 + (gy - c[1]) ** 2) <= r * r
        return mask

    # ------------------------------------------------------------------ graphs and fields
    def graph(self, free: NDArray[np.bool_] | None = None,
              cost: NDArray[np.float64] | None = None,
              corner_cutting: bool = True) -> csr_matrix:
        """The 8-connected graph over ``free`` cells (default: the grid's own).

        A move between neighbours ``a`` and ``b`` weighs its length times
        ``(cost[a] + cost[b]) / 2`` (1 without ``cost``). Without ``corner_cutting`` a diagonal
        move needs both cells beside it free. The graph is symmetric (every move has its
        reverse, of the same weight): search it directed (``dijkstra(..., directed=True)``, the
        default), which gives the undirected result without scipy transposing it each time.
        """
        free = self.free if free is None else free
        rows, cols = self.shape
        n = rows * cols
        # Built straight in CSR form: for each cell (row-major) its neighbours in the order of
        # NEIGHBOURS, which is increasing flat index, so each row's columns come out sorted.
        pad = np.zeros((rows + 2, cols + 2), dtype=bool)
        pad[1:-1, 1:-1] = free
        ok = np.empty((rows, cols, len(NEIGHBOURS)), dtype=bool)
        for m, (di, dj) in enumerate(NEIGHBOURS):
            np.logical_and(free, pad[1 + di:1 + di + rows, 1 + dj:1 + dj + cols], out=ok[:, :, m])
            if di and dj and not corner_cutting:
                ok[:, :, m] &= (pad[1 + di:1 + di + rows, 1:1 + cols]
                                & pad[1:1 + rows, 1 + dj:1 + dj + cols])
        flat = np.flatnonzero(ok)
        src = flat // len(NEIGHBOURS)
        which = flat - len(NEIGHBOURS) * src
        dst = src + (_OFFSET_I[which] * cols + _OFFSET_J[which])
        steps = self.res * _STEP[which]
        if cost is None:
            weight = steps
        else:
            c = cost.ravel()
            weight = steps * (0.5 * (c[src] + c[dst]))
        indptr = np.zeros(n + 1, dtype=np.int64)
        np.cumsum(np.bincount(src, minlength=n), out=indptr[1:])
        return csr_matrix((weight, dst, indptr), shape=(n, n))

    def nearest_free(self, free: NDArray[np.bool_], x: float, y: float,
                     max_m: float = 1.5,
                     line_ok: Callable[[XY, XY], bool] | None = None) -> tuple[int, int] | None:
        """The cell of ``free`` nearest to ``(x, y)`` within ``max_m`` [m], or ``None``.

        ``line_ok(from, to)``: only a cell whose centre passes it counts (for a robot's start,
        that the straight way there crosses no wall: the nearest free cell may lie beyond one).
        """
        i, j = self.cell(x, y)
        if free[i, j]:
            return i, j
        r = math.ceil(max_m / self.res)
        i0, i1 = max(0, i - r), min(self.shape[0], i + r + 1)
        j0, j1 = max(0, j - r), min(self.shape[1], j + r + 1)
        sub = free[i0:i1, j0:j1]
        if not sub.any():
            return None
        ii, jj = np.nonzero(sub)
        d = (self.ys[ii + i0] - y) ** 2 + (self.xs[jj + j0] - x) ** 2
        for k in np.argsort(d, kind="stable") if line_ok is not None else [int(np.argmin(d))]:
            if d[k] > max_m**2:
                return None
            c = (int(ii[k] + i0), int(jj[k] + j0))
            if line_ok is None or line_ok((x, y), self.center(*c)):
                return c
        return None

    def geodesic(self, targets: NDArray[np.float64] | Sequence[XY],
                 graph: csr_matrix | None = None) -> GeodesicField:
        """The grid distance [m] from every cell to the nearest of the target points."""
        cells = np.unique(self.indices(np.asarray(targets, dtype=float).reshape(-1, 2)))
        cells = cells[self.free.ravel()[cells]]
        if not len(cells):
            return GeodesicField(self, np.full(self.size, np.inf))
        d = dijkstra(self.graph() if graph is None else graph, indices=cells, min_only=True)
        return GeodesicField(self, np.asarray(d))


def wall_free_line(world_map: WorldMap) -> Callable[[XY, XY], bool]:
    """``line(a, b)``: whether the straight way from ``a`` to ``b`` [m] misses the map's obstacles.

    For the robot's centre (radius 0), walls and furniture; always true from a point inside one.
    """
    chk = world_map.checker(0.0)
    return lambda a, b: chk.segment_free(a, b) or not chk.point_free(*a)


class GeodesicField:
    """Distances to a target set over a :class:`FreeGrid`, with steepest-descent walks.

    Args:
        grid: The grid.
        dist: Flat distances [m] (``inf``: no path).
    """

    def __init__(self, grid: FreeGrid, dist: NDArray[np.float64]) -> None:
        self.grid = grid
        self.dist = dist
        nb = _neighbour_table(grid)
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
        steps = max(1, int(step_m / self.grid.res))
        out = []
        for _ in range(steps):
            n = int(self.next[c])
            if n == c:
                break
            c = n
            out.append(self.grid.center_of(c))
        return out


def _neighbour_table(grid: FreeGrid) -> NDArray[np.int64]:
    """``(cells, 8)`` flat indices of each cell's neighbours (-1 off the grid), in row order."""
    rows, cols = grid.shape
    n = rows * cols
    table = np.full((n, 8), -1, dtype=np.int64)
    ii, jj = np.divmod(np.arange(n), cols)
    k = 0
    for di in (-1, 0, 1):
        for dj in (-1, 0, 1):
            if di == 0 and dj == 0:
                continue
            ti, tj = ii + di, jj + dj
            inside = (ti >= 0) & (ti < rows) & (tj >= 0) & (tj < cols)
            table[:, k] = np.where(inside, ti * cols + tj, -1)
            k += 1
    return table


__all__ = ["NEIGHBOURS", "FreeGrid", "GeodesicField"]
