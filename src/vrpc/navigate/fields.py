"""Distance fields from a start cell, kept for reuse while their graph stands.

The executive ranks candidate goals by path length from the robot many times in one tick (each
subtask's sites, cut-offs, approach points), and the robot often stays in the same grid cell
for several ticks. A Dijkstra search depends only on the graph and its start cell, so the last
few results are kept, keyed by the graph object itself (graphs are rebuilt, never changed in
place) and the start cell. The fields handed out are read-only.
"""

from __future__ import annotations

from collections.abc import Callable

import numpy as np
from numpy.typing import NDArray
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra

from vrpc.navigate.grid import FreeGrid
from vrpc.world.geometry import XY


class FieldCache:
    """The last ``size`` single-source Dijkstra fields on a grid.

    Args:
        grid: The grid the graphs are built on.
        size: How many fields to keep (least recently used dropped first).
        line_ok: Which start cells count (see :meth:`FreeGrid.nearest_free`).
    """

    def __init__(self, grid: FreeGrid, size: int = 8,
                 line_ok: Callable[[XY, XY], bool] | None = None) -> None:
        self.grid = grid
        self.size = size
        self._line_ok = line_ok
        self._entries: list[tuple[csr_matrix, int, NDArray[np.float64]]] = []
        self.hits = 0
        self.misses = 0

    def field(self, free: NDArray[np.bool_], graph: csr_matrix, x: float,
              y: float) -> NDArray[np.float64]:
        """Path length [m, as weighted by the graph] from the free cell nearest ``(x, y)``.

        ``inf`` everywhere when no cell of ``free`` is near; the array has the grid's shape.
        """
        start = self.grid.nearest_free(free, x, y, line_ok=self._line_ok)
        if start is None:
            out = np.full(self.grid.shape, np.inf)
            out.setflags(write=False)
            return out
        index = start[0] * self.grid.shape[1] + start[1]
        for k, (g, i, d) in enumerate(self._entries):
            if g is graph and i == index:
                self.hits += 1
                if k:
                    self._entries.insert(0, self._entries.pop(k))
                return d
        self.misses += 1
        d = np.asarray(dijkstra(graph, indices=index)).reshape(self.grid.shape)
        d.setflags(write=False)
        self._entries.insert(0, (graph, index, d))
        del self._entries[self.size:]
        return d


__all__ = ["FieldCache"]
