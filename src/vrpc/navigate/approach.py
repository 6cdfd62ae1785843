"""Where to stand to reach a target: the free cell in its reach disc nearest by path."""

from __future__ import annotations

import math

import numpy as np
from numpy.typing import NDArray

from vrpc.navigate.grid import FreeGrid
from vrpc.navigate.types import APPROACH_MIN_SLACK_M, APPROACH_SLACK_M
from vrpc.world.geometry import XY


def nearest_within_reach(grid: FreeGrid, field: NDArray[np.float64], free: NDArray[np.bool_],
                         target: XY, reach_m: float,
                         beyond: NDArray[np.bool_] | None = None) -> XY | None:
    """The free cell within reach of ``target`` with the smallest path length in ``field``.

    A cell ``APPROACH_SLACK_M`` inside the reach disc is preferred; where there is none (a bed's
    side), one ``APPROACH_MIN_SLACK_M`` inside it.

    Args:
        grid: The free-space grid the masks and the field are on.
        field: Path length [m] from the robot to every cell (``inf`` where unreachable).
        free: Cells the robot may stand on now.
        target: The target's position [m].
        reach_m: Reach radius [m].
        beyond: Cells free but for walking people: used only where ``free`` has no candidate in
            a disc (the robot then goes there and waits for a gap). ``None``: no walkers.

    Returns:
        The cell centre [m], or ``None`` when no cell in reach can be reached.
    """
    rows, cols = grid.shape
    r = math.ceil(reach_m / grid.res)
    i, j = grid.cell(*target)
    i0, i1 = max(0, i - r), min(rows, i + r + 1)
    j0, j1 = max(0, j - r), min(cols, j + r + 1)
    sub_field = field[i0:i1, j0:j1]
    reachable = np.isfinite(sub_field)
    gy = grid.ys[i0:i1, None]
    gx = grid.xs[None, j0:j1]
    d2 = (gx - target[0]) ** 2 + (gy - target[1]) ** 2
    open_ = free[i0:i1, j0:j1] & reachable
    wait_at = beyond[i0:i1, j0:j1] & reachable if beyond is not None else None
    for inner in (max(0.5 * reach_m, reach_m - APPROACH_SLACK_M), reach_m - APPROACH_MIN_SLACK_M):
        within = d2 <= inner**2
        cand = open_ & within
        if not cand.any() and wait_at is not None:
            cand = wait_at & within
        if cand.any():
            break
    else:
        return None
    sub = np.where(cand, sub_field, np.inf)
    k = np.unravel_index(int(np.argmin(sub)), sub.shape)
    return grid.center(int(k[0]) + i0, int(k[1]) + j0)
