"""Filling a generated floor plan: furniture, stairs, free places, people's walks.

:class:`Site` keeps the geometry of a world being generated (walls, furniture, stairs, the
crates in blocked doorways and the objects placed so far) and answers the placement questions:
where in a cell something of a given size fits (:meth:`Site.free_point`), and whether the robot
can stand within reach of a point and get there from the start (:meth:`Site.approachable`), on
the *true* world (the crates the prior map does not know included).

The family furnishers (:func:`furnish`) put beds, desks, shelves and racks against walls and in
rows, never in front of a doorway; :func:`place_stairs` lays flights across corridors and
aisles. All draws come from the random generator passed in.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry import Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from vrpc.world.geometry import XY
from vrpc.world.procedural_layout import WALL_M, Cell, Door, Layout

ROBOT_RADIUS_M = 0.3
"""Footprint radius of the robots the worlds are made for [m]."""
DOOR_ZONE_M = 1.4
"""Depth in front of a doorway (each side) kept free of furniture and standing objects [m]."""


class Retry(Exception):
    """A draw that does not fit: the generator draws the world again from its next stream."""


@dataclass
class Site:
    """The geometry of a world being generated.

    Args:
        layout: The floor plan.
        rng: The generator's random stream.

    Attributes:
        furniture: YAML furniture entries (``{box, height, yaw}``).
        stairs: YAML terrain entries.
        solids: Footprints of walls, leaves and furniture (the map's obstacles).
        boxes: Footprints of the furniture alone.
        extra: Footprints of true obstacles the map lacks (crates) and of placed objects.
        keep_free: Areas nothing may stand in (door zones, stairs).
    """

    layout: Layout
    rng: np.random.Generator
    furniture: list[dict[str, Any]] = field(default_factory=list)
    stairs: list[dict[str, Any]] = field(default_factory=list)
    solids: list[BaseGeometry] = field(default_factory=list)
    boxes: list[BaseGeometry] = field(default_factory=list)
    extra: list[BaseGeometry] = field(default_factory=list)
    keep_free: list[BaseGeometry] = field(default_factory=list)

    def __post_init__(self) -> None:
        from shapely.geometry import LineString

        for pts in self.layout.walls():
            self.solids.append(LineString(pts).buffer(0.5 * WALL_M, cap_style="flat",
                                                      join_style="mitre"))
        for pts in self.layout.leaves():
            self.solids.append(LineString(pts).buffer(0.03, cap_style="flat"))
        for d in self.layout.doors:
            self.keep_free.append(door_zone(d))

    # ------------------------------------------------------------------ geometry
    def obstacles(self, with_extra: bool = True) -> BaseGeometry:
        """The union of the obstacles (with the unknown ones and placed objects)."""
        parts = self.solids + (self.extra if with_extra else [])
        return shapely.union_all(parts) if parts else Polygon()

    def free_point(self, area: BaseGeometry, clearance_m: float, *, spacing_m: float = 0.0,
                   tries: int = 300, keep_free: bool = True,
                   footprint: tuple[float, float] | None = None) -> XY | None:
        """A random point of ``area`` at least ``clearance_m`` from every obstacle.

        Args:
            area: Where to draw from.
            clearance_m: Least distance to walls, furniture and placed objects [m] (from the
                point, or from the footprint box's edge when ``footprint`` is given).
            spacing_m: Extra distance kept from objects already placed [m].
            tries: Draws before giving up.
            keep_free: Also stay out of door zones and stairs.
            footprint: ``(sx, sy)`` of a box centred on the point [m] (default: a point).
        """
        obst = shapely.union_all(self.solids) if self.solids else Polygon()
        placed = shapely.union_all(self.extra) if self.extra else Polygon()
        banned = shapely.union_all(self.keep_free) if keep_free and self.keep_free else Polygon()
        shapely.prepare(obst)
        x0, y0, x1, y1 = area.bounds
        for _ in range(tries):
            x = round(float(self.rng.uniform(x0, x1)), 2)
            y = round(float(self.rng.uniform(y0, y1)), 2)
            shape: BaseGeometry = Point(x, y) if footprint is None else box(
                x - footprint[0] / 2, y - footprint[1] / 2, x + footprint[0] / 2,
                y + footprint[1] / 2)
            if not area.contains(Point(x, y)):
                continue
            if obst.distance(shape) < clearance_m:
                continue
            if not placed.is_empty and placed.distance(shape) < clearance_m + spacing_m:
                continue
            if not banned.is_empty and banned.intersects(shape.buffer(0.2)):
                continue
            return (x, y)
        return None

    def robot_free(self, radius_m: float = ROBOT_RADIUS_M + 0.05,
                   with_extra: bool = True) -> BaseGeometry:
        """Where the robot's centre may be on the true world (unknown crates included)."""
        w, h = self.layout.size
        inner = box(radius_m, radius_m, w - radius_m, h - radius_m)
        return inner.difference(self.obstacles(with_extra).buffer(radius_m, quad_segs=8))

    def component(self, start: XY, radius_m: float = ROBOT_RADIUS_M + 0.05) -> BaseGeometry:
        """The free space reachable from ``start`` (one polygon), or empty."""
        free = self.robot_free(radius_m)
        p = Point(start)
        for g in getattr(free, "geoms", [free]):
            if g.covers(p):
                return g
        return Polygon()

    @staticmethod
    def approachable(component: BaseGeometry, target: XY, reach_m: float,
                     body: BaseGeometry | None = None) -> bool:
        """Whether the robot can stand within ``reach_m`` of ``target`` in ``component``.

        A quarter of the reach is kept as slack for the robot's tracking; ``body`` is the
        target's own footprint, which the robot keeps clear of.
        """
        disc = Point(target).buffer(max(0.1, reach_m - 0.3))
        spot = component.intersection(disc)
        if body is not None:
            spot = spot.difference(body.buffer(ROBOT_RADIUS_M + 0.05))
        return bool(spot.area > 0.04)

    # ------------------------------------------------------------------ furniture
    def add_box(self, center: XY, size: XY, height: float, known: bool = True) -> None:
        """Add a furniture box (``known``: on the map; else only a true obstacle)."""
        poly = box(center[0] - size[0] / 2, center[1] - size[1] / 2, center[0] + size[0] / 2,
                   center[1] + size[1] / 2)
        if known:
            self.furniture.append({"box": [round(center[0], 3), round(center[1], 3),
                                           round(size[0], 3), round(size[1], 3)],
                                   "height": round(height, 2)})
            self.solids.append(poly)
            self.boxes.append(poly)
        else:
            self.extra.append(poly)

    def fits(self, poly: Polygon, cell: Cell, gap_m: float = 0.8) -> bool:
        """Whether a furniture footprint fits in ``cell`` clear of doors, stairs and others."""
        inner = cell.polygon.buffer(-0.5 * WALL_M - 0.02, join_style="mitre")
        if not inner.contains(poly):
            return False
        if any(z.intersects(poly) for z in self.keep_free):
            return False
        return all(o.distance(poly) >= gap_m for o in self.boxes)

    def against_wall(self, cell: Cell, size: XY, height: float, tries: int = 20) -> bool:
        """Put a box of ``size`` (along the wall, depth) against a random wall of ``cell``."""
        g = 0.5 * WALL_M + 0.05
        for _ in range(tries):
            side = int(self.rng.integers(4))
            along, depth = size
            if side in (0, 1):  # south, north: the long side along x
                sx, sy = along, depth
                if cell.width < sx + 1.0:
                    continue
                x = float(self.rng.uniform(cell.x0 + g + sx / 2, cell.x1 - g - sx / 2))
                y = cell.y0 + g + sy / 2 if side == 0 else cell.y1 - g - sy / 2
            else:
                sx, sy = depth, along
                if cell.height < sy + 1.0:
                    continue
                y = float(self.rng.uniform(cell.y0 + g + sy / 2, cell.y1 - g - sy / 2))
                x = cell.x0 + g + sx / 2 if side == 2 else cell.x1 - g - sx / 2
            x, y = round(x, 2), round(y, 2)
            poly = box(x - sx / 2, y - sy / 2, x + sx / 2, y + sy / 2)
            if self.fits(poly, cell):
                self.add_box((x, y), (sx, sy), height)
                return True
        return False


def door_zone(door: Door, depth_m: float = DOOR_ZONE_M) -> Polygon:
    """The area in front of a doorway on both sides, kept free."""
    cx, cy = door.center
    hw = 0.5 * door.width + 0.3
    if door.along == "x":
        return box(cx - hw, cy - depth_m, cx + hw, cy + depth_m)
    return box(cx - depth_m, cy - hw, cx + depth_m, cy + hw)


# ---------------------------------------------------------------------------------------------
# furnishing by family


FURNITURE: dict[str, tuple[tuple[float, float], float]] = {
    "bed": ((2.0, 1.0), 0.6),
    "desk": ((1.4, 0.7), 0.75),
    "shelf": ((2.4, 0.6), 1.8),
    "cabinet": ((0.8, 0.5), 1.2),
    "bench": ((3.0, 0.8), 0.9),
    "counter": ((2.5, 0.9), 1.0),
}
"""Furniture kinds: footprint (along the wall, depth) [m] and height [m]."""


def furnish(site: Site, family: str) -> None:
    """Furniture for every room of the family's kinds (beds in wards, desks in offices, ...)."""
    rng = site.rng
    for cell in site.layout.cells:
        if cell.kind == "corridor":
            continue
        if cell.kind == "hall":
            continue
        kinds: list[str]
        if family == "hospital":
            if cell.name.startswith("Ward"):
                kinds = ["bed"] * int(rng.integers(1, 4))
            elif cell.name in ("Lab", "Kitchen"):
                kinds = ["bench", "cabinet"]
            elif cell.name in ("Storage", "Pharmacy", "Radiology"):
                kinds = ["shelf", "counter"][: int(rng.integers(1, 3))]
            else:
                kinds = ["desk"] * int(rng.integers(1, 3))
        elif family == "office":
            kinds = ["desk"] * int(rng.integers(1, 4)) + (["cabinet"] if rng.random() < 0.5
                                                          else [])
        else:
            kinds = ["shelf", "desk", "cabinet"][: int(rng.integers(1, 4))]
        for k in kinds:
            size, height = FURNITURE[k]
            site.against_wall(cell, size, height)
    if family == "warehouse":
        _racks(site)


def _racks(site: Site) -> None:
    """Rows of shelf racks in the hall, with aisles and cross aisles."""
    rng = site.rng
    halls = [c for c in site.layout.cells if c.kind == "hall"]
    x0, x1 = min(c.x0 for c in halls), max(c.x1 for c in halls)
    y0, y1 = min(c.y0 for c in halls), max(c.y1 for c in halls)
    lane_s = float(rng.uniform(2.6, 3.4))   # front lane along the side rooms' doors
    lane_n = float(rng.uniform(1.6, 2.4))
    aisle = float(rng.uniform(1.8, 2.6))
    depth = 0.8
    y = y0 + lane_s
    rows = []
    while y + depth <= y1 - lane_n:
        rows.append(y)
        y += depth + aisle
    cross = float(rng.uniform(1.8, 2.4))
    for ry in rows:
        x = x0 + float(rng.uniform(1.8, 2.6))
        while True:
            length = float(rng.uniform(4.0, 8.0))
            if x + length > x1 - 1.8:
                length = x1 - 1.8 - x
            if length < 2.0:
                break
            cx, cy = round(x + length / 2, 2), round(ry + depth / 2, 2)
            poly = box(x, ry, x + length, ry + depth)
            if not any(z.intersects(poly) for z in site.keep_free):
                site.add_box((cx, cy), (round(length, 2), depth), 2.0)
            x += length + cross


# ---------------------------------------------------------------------------------------------
# stairs


def _flight(x0: float, y0: float, x1: float, y1: float, steps: int, rise: float,
            direction: XY, profile: str) -> dict[str, Any]:
    return {"type": "stairs",
            "polygon": [[round(x0, 3), round(y0, 3)], [round(x1, 3), round(y0, 3)],
                        [round(x1, 3), round(y1, 3)], [round(x0, 3), round(y1, 3)]],
            "steps": int(steps), "rise": round(rise, 3), "direction": [direction[0],
                                                                        direction[1]],
            "profile": profile}


def stairs_across(site: Site, cell: Cell, axis: str, end_m: float = 2.0) -> bool:
    """A flight across ``cell`` (a corridor along ``axis``), clear of its doorways.

    Half of the flights are ``up_down`` (rise, landing, descend), the others two ``up``
    flights back to back (rise to a ridge, then descend the other one).
    """
    rng = site.rng
    steps = int(rng.integers(3, 7))
    rise = round(float(rng.uniform(0.05, 0.10)), 3)
    run = float(rng.uniform(0.22, 0.30))
    pair = rng.random() < 0.5
    length = run * (2 * steps if pair else 2 * steps + 1)
    g = 0.5 * WALL_M + 0.05
    lo, hi = (cell.x0, cell.x1) if axis == "x" else (cell.y0, cell.y1)
    if hi - lo < length + 2.0 * end_m:
        return False
    for _ in range(30):
        s = round(float(rng.uniform(lo + end_m, hi - end_m - length)), 2)
        if axis == "x":
            rect = box(s, cell.y0 + g, s + length, cell.y1 - g)
        else:
            rect = box(cell.x0 + g, s, cell.x1 - g, s + length)
        # not in front of a doorway (0.3 m from its gap): a room is entered on the flat
        if any(d.gap(0.3).intersects(rect.buffer(0.3)) for d in site.layout.doors):
            continue
        if site.obstacles(False).intersection(rect.buffer(-0.01)).area > 1e-6:
            continue
        a0, b0, a1, b1 = rect.bounds
        d_up: XY = (1.0, 0.0) if axis == "x" else (0.0, 1.0)
        d_dn: XY = (-1.0, 0.0) if axis == "x" else (0.0, -1.0)
        if not pair:
            site.stairs.append(_flight(a0, b0, a1, b1, steps, rise, d_up, "up_down"))
        elif axis == "x":
            mid = round(0.5 * (a0 + a1), 3)
            site.stairs.append(_flight(a0, b0, mid, b1, steps, rise, d_up, "up"))
            site.stairs.append(_flight(mid, b0, a1, b1, steps, rise, d_dn, "up"))
        else:
            mid = round(0.5 * (b0 + b1), 3)
            site.stairs.append(_flight(a0, b0, a1, mid, steps, rise, d_up, "up"))
            site.stairs.append(_flight(a0, mid, a1, b1, steps, rise, d_dn, "up"))
        site.keep_free.append(rect.buffer(0.3))
        return True
    return False


def place_stairs(site: Site, family: str) -> int:
    """Flights of stairs on some routes; returns how many.

    Across the corridor (hospital, p 0.5), across the hall's front lane (warehouse, p 0.5),
    across an area (office, p 0.3); a flight keeps 0.3 m from every doorway.
    """
    rng = site.rng
    p = {"hospital": 0.5, "warehouse": 0.5, "office": 0.3}[family]
    if rng.random() >= p:
        return 0
    if family == "hospital":
        cells = [c for c in site.layout.cells if c.kind == "corridor"]
        return int(any(stairs_across(site, c, "x") for c in cells))
    if family == "warehouse":
        halls = [c for c in site.layout.cells if c.kind == "hall"]
        c = halls[int(rng.integers(len(halls)))]
        lane = Cell(c.name, "corridor", c.x0, c.y0, c.x1, c.y0 + 2.4)
        return int(stairs_across(site, lane, "x"))
    rooms = [c for c in site.layout.cells if c.kind == "room"]
    c = rooms[int(rng.integers(len(rooms)))]
    return int(stairs_across(site, c, "x" if c.width >= c.height else "y", end_m=0.6))


# ---------------------------------------------------------------------------------------------
# people's walks


def patrol_along(site: Site, cell: Cell, axis: str) -> list[XY] | None:
    """Two waypoints along the middle of a corridor or hall, clear of stairs."""
    rng = site.rng
    stairs = shapely.union_all([Polygon(s["polygon"]) for s in site.stairs]) \
        if site.stairs else Polygon()
    for _ in range(30):
        if axis == "x":
            y = round(float(cell.center[1] + rng.uniform(-0.3, 0.3)), 2)
            a = round(float(rng.uniform(cell.x0 + 1.0, cell.x1 - 1.0)), 2)
            b = round(float(rng.uniform(cell.x0 + 1.0, cell.x1 - 1.0)), 2)
            pts = [(a, y), (b, y)]
        else:
            x = round(float(cell.center[0] + rng.uniform(-0.3, 0.3)), 2)
            a = round(float(rng.uniform(cell.y0 + 1.0, cell.y1 - 1.0)), 2)
            b = round(float(rng.uniform(cell.y0 + 1.0, cell.y1 - 1.0)), 2)
            pts = [(x, a), (x, b)]
        if math.dist(*pts) < 3.0:
            continue
        from shapely.geometry import LineString

        line = LineString(pts)
        if not stairs.is_empty and line.buffer(0.5).intersects(stairs):
            continue
        if site.obstacles().distance(line) < 0.5:
            continue
        return pts
    return None


def crossing(site: Site, corridor: Cell) -> list[XY] | None:
    """An out-and-back walk from one room, across the corridor, into a room opposite."""
    rng = site.rng
    doors = [d for d in site.layout.doors if d.state == "open" and d.joins(corridor.name)
             and d.along == "x"]
    south = [d for d in doors if d.center[1] <= corridor.y0 + 1e-6]
    north = [d for d in doors if d.center[1] >= corridor.y1 - 1e-6]
    if not south or not north:
        return None
    ds = south[int(rng.integers(len(south)))]
    dn = north[int(rng.integers(len(north)))]
    pa, pb = (ds.center[0], ds.center[1] - 1.2), (dn.center[0], dn.center[1] + 1.2)
    obst = site.obstacles()
    if obst.distance(Point(pa)) < 0.5 or obst.distance(Point(pb)) < 0.5:
        return None
    walk = [pa, ds.center, dn.center, pb, dn.center, ds.center]
    solids = site.obstacles(False)  # the walls and furniture the scenario's loader checks
    if not _walk_clear(solids, walk):
        # doors far apart along the corridor: the straight line from door to door clips the
        # jambs, so go through each door square to the wall and cross inside the corridor
        inset = min(0.6, 0.5 * (corridor.y1 - corridor.y0))
        sa, sn = (ds.center[0], corridor.y0 + inset), (dn.center[0], corridor.y1 - inset)
        walk = [pa, ds.center, sa, sn, dn.center, pb, dn.center, sn, sa, ds.center]
        if not _walk_clear(solids, walk):
            return None
    return [(round(x, 2), round(y, 2)) for x, y in walk]


def _walk_clear(obstacles: BaseGeometry, walk: Sequence[XY]) -> bool:
    """Whether a closed walk (the last point back to the first) keeps off every obstacle."""
    from shapely.geometry import LineString

    legs = zip(walk, [*walk[1:], walk[0]], strict=True)
    return not any(a != b and obstacles.intersects(LineString([a, b])) for a, b in legs)


def in_cell(cell: Cell, margin_m: float) -> Polygon:
    """The cell's rectangle shrunk by ``margin_m`` [m]."""
    return box(cell.x0 + margin_m, cell.y0 + margin_m, cell.x1 - margin_m, cell.y1 - margin_m)


def cells_of(layout: Layout, kinds: Sequence[str]) -> list[Cell]:
    """The cells of the given kinds."""
    return [c for c in layout.cells if c.kind in kinds]


__all__ = [
    "FURNITURE",
    "ROBOT_RADIUS_M",
    "Retry",
    "Site",
    "cells_of",
    "crossing",
    "door_zone",
    "furnish",
    "in_cell",
    "patrol_along",
    "place_stairs",
    "stairs_across",
]
