"""The open sides of flights of stairs, closed to the robot's centre like walls.

A flight that crosses an open hall (not wall to wall) has sides that drop by up to its whole
height. A legged robot walked off one falls; a path may cross a flight only at its ends.
"""

from __future__ import annotations

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import LineString

from vrpc.navigate.grid import FreeGrid
from vrpc.world.worldmap import WorldMap


def ledge_cells(grid: FreeGrid, world_map: WorldMap, clearance_m: float) -> NDArray[np.bool_]:
    """Cells whose centre is within ``clearance_m`` [m] of a flight's ledge (:meth:`Stairs.ledges`).

    Args:
        grid: The grid.
        world_map: Its map (the flights are its ``terrain``).
        clearance_m: The footprint's radius plus margin [m].
    """
    segments = [seg for st in world_map.terrain for seg in st.ledges()]
    if not segments:
        return np.zeros(grid.shape, dtype=bool)
    band = shapely.union_all([LineString(seg).buffer(clearance_m) for seg in segments])
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    inside = shapely.contains_xy(band, gx.ravel(), gy.ravel())
    return np.asarray(inside, dtype=bool).reshape(grid.shape)


def stairs_cells(grid: FreeGrid, world_map: WorldMap) -> NDArray[np.bool_]:
    """Cells whose centre lies on a flight of stairs (its footprint, steps and landing)."""
    if not world_map.terrain:
        return np.zeros(grid.shape, dtype=bool)
    gx, gy = np.meshgrid(grid.xs, grid.ys)
    xy = np.column_stack([gx.ravel(), gy.ravel()])
    on = np.zeros(len(xy), dtype=bool)
    for st in world_map.terrain:
        on |= shapely.contains_xy(st.shape, xy[:, 0], xy[:, 1])
    return on.reshape(grid.shape)


__all__ = ["ledge_cells", "stairs_cells"]
