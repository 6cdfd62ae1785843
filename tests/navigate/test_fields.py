"""Distance fields are reused only for the same graph and start cell, and are read-only."""

import numpy as np
import pytest
from scipy.sparse.csgraph import dijkstra

from tests.navigate.test_navigate import corridor_map
from vrpc.navigate import DynamicObstacle, Navigator
from vrpc.navigate.fields import FieldCache


def test_a_field_is_the_search_from_its_start_cell_and_is_reused():
    nav = Navigator(corridor_map(), 0.3)
    cache = FieldCache(nav.grid, size=2)
    g = nav.static_graph
    a = cache.field(nav.grid.free, g, 2.0, 1.0)
    i, j = nav.grid.nearest_free(nav.grid.free, 2.0, 1.0)
    expect = dijkstra(g, directed=False, indices=i * nav.grid.shape[1] + j)
    assert np.array_equal(a.ravel(), expect)
    # the same start cell (a point a few cm away) is the same field
    assert cache.field(nav.grid.free, g, 2.02, 1.01) is a
    assert (cache.hits, cache.misses) == (1, 1)
    with pytest.raises(ValueError):
        a[0, 0] = 0.0  # handed out read-only: no caller can spoil another's field
    # another start: a new search; the oldest entry is dropped beyond the cache's size
    b = cache.field(nav.grid.free, g, 8.0, 1.0)
    cache.field(nav.grid.free, g, 8.0, 5.0)
    assert b is not a and cache.misses == 3
    again = cache.field(nav.grid.free, g, 2.0, 1.0)
    assert again is not a and np.array_equal(again, a) and cache.misses == 4


def test_a_rebuilt_graph_gets_a_new_field():
    nav = Navigator(corridor_map(), 0.3)
    before = nav.distances_from(2.0, 1.0)
    assert nav.distances_from(2.0, 1.0) is before
    # a box in the doorway: the graph is rebuilt, the far room is now out of reach
    nav.set_obstacles([DynamicObstacle((5.0, 5.0), 0.6, 100.0, kind="object")], 0.0)
    after = nav.distances_from(2.0, 1.0)
    assert after is not before
    assert np.isfinite(nav.distance_at(before, 8.0, 1.0))
    assert not np.isfinite(nav.distance_at(after, 8.0, 1.0))


@pytest.mark.parametrize("corner_cutting", [True, False])
def test_the_grid_graph_is_symmetric_so_its_directed_search_is_the_undirected_one(
        corner_cutting):
    rng = np.random.default_rng(3)
    nav = Navigator(corridor_map(), 0.3)
    free = nav.grid.free & (rng.random(nav.grid.shape) > 0.2)
    cost = 1.0 + 3.0 * rng.random(nav.grid.shape)
    g = nav.grid.graph(free, cost=cost, corner_cutting=corner_cutting)
    assert (g != g.T).nnz == 0
    cols = nav.grid.shape[1]
    k = int(np.flatnonzero(free)[free.sum() // 2])
    # a move's weight is its length times the mean cost of its two cells
    for n in g.indices[g.indptr[k]:g.indptr[k + 1]]:
        di, dj = n // cols - k // cols, n % cols - k % cols
        step = nav.grid.res * np.hypot(di, dj)
        assert g[k, n] == pytest.approx(step * 0.5 * (cost.flat[k] + cost.flat[n]))
        if di and dj and not corner_cutting:
            assert free.flat[k + di * cols] and free.flat[k + dj]
    d1, p1 = dijkstra(g, directed=False, indices=k, return_predecessors=True)
    d2, p2 = dijkstra(g, directed=True, indices=k, return_predecessors=True)
    assert np.array_equal(d1, d2) and np.array_equal(p1, p2)
    assert np.isfinite(d1).sum() > 1


@pytest.mark.parametrize("corner_cutting", [True, False])
def test_the_grid_graph_has_every_allowed_move_once_with_sorted_rows(corner_cutting):
    from vrpc.navigate.grid import NEIGHBOURS, FreeGrid

    rng = np.random.default_rng(5)
    rows, cols, res = 9, 13, 0.2
    free = rng.random((rows, cols)) > 0.3
    cost = 1.0 + rng.random((rows, cols))
    grid = FreeGrid((np.arange(cols) + 0.5) * res, (np.arange(rows) + 0.5) * res, res, free)
    g = grid.graph(free, cost=cost, corner_cutting=corner_cutting)
    want = {}
    for i in range(rows):
        for j in range(cols):
            for di, dj in NEIGHBOURS:
                a, b = i + di, j + dj
                if not (0 <= a < rows and 0 <= b < cols and free[i, j] and free[a, b]):
                    continue
                if di and dj and not corner_cutting and not (free[a, j] and free[i, b]):
                    continue
                want[(i * cols + j, a * cols + b)] = res * np.hypot(di, dj) * (
                    0.5 * (cost[i, j] + cost[a, b]))
    coo = g.tocoo()
    got = {(int(r), int(c)): float(v) for r, c, v in zip(coo.row, coo.col, coo.data,
                                                         strict=True)}
    assert got.keys() == want.keys()
    assert all(got[k] == pytest.approx(v, rel=1e-15) for k, v in want.items())
    assert g.has_sorted_indices and g.nnz == len(want)  # no duplicate, each row in order
    unweighted = grid.graph(free, corner_cutting=corner_cutting)
    assert np.array_equal(unweighted.indices, g.indices)
    src = np.repeat(np.arange(rows * cols), np.diff(unweighted.indptr))
    di, dj = unweighted.indices // cols - src // cols, unweighted.indices % cols - src % cols
    assert np.array_equal(unweighted.data, res * np.hypot(di, dj))  # a move's own length
