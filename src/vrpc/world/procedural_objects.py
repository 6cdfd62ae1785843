"""Objects of generated worlds: targets, what the prior map says of them, people, obstacles.

Each target instance of a task's class gets one of the prior-map statuses

* ``known``: the prior map places it where it is;
* ``stale``: the prior map places it elsewhere in its allowed rooms (it was moved);
* ``unknown``: the prior map does not know it;

and a class may also have a *ghost*: an instance the prior map believes in that is not there
(``present: 0``). Bystanders stand in rooms, patrol corridors and halls, or cross a corridor
from one room into the room opposite; crates stand in blocked doorways, and a bin may stand
near a route.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
from shapely.geometry import Point, Polygon, box
from shapely.geometry.base import BaseGeometry

from vrpc.world.geometry import XY
from vrpc.world.procedural_fill import Site, cells_of, crossing, in_cell, patrol_along
from vrpc.world.procedural_layout import Cell
from vrpc.world.procedural_task import BYSTANDERS, OBSTACLES, ClassSpec

STATUS_P = {"known": 0.45, "stale": 0.2, "unknown": 0.35}
"""Probabilities of the prior-map statuses of a target instance."""
GHOST_P = 0.15
"""Probability that a target class also has a ghost (believed, not there)."""


@dataclass
class Objects:
    """The object entries being built, with counters for ids.

    Attributes:
        entries: YAML object entries.
        bodies: Placed instance → footprint polygon (for approach checks).
        needed: For each needed target class, the ids of its reachable instances.
    """

    entries: list[dict[str, Any]] = field(default_factory=list)
    bodies: dict[str, BaseGeometry] = field(default_factory=dict)
    needed: dict[str, list[str]] = field(default_factory=dict)
    _count: dict[str, int] = field(default_factory=dict)

    def new_id(self, cls: str) -> str:
        """A fresh id ``cls_N``."""
        n = self._count.get(cls, 0) + 1
        self._count[cls] = n
        return f"{cls}_{n}"


def footprint(spec: ClassSpec, at: XY) -> BaseGeometry:
    """The footprint of an instance of ``spec`` at ``at`` (a lying person along x)."""
    x, y = at
    if spec.person:
        if spec.posture == "lying":
            return box(x - 0.875, y - 0.22, x + 0.875, y + 0.22)
        return Point(x, y).buffer(0.22)
    shape = spec.shape
    if "cylinder" in shape:
        return Point(x, y).buffer(float(shape["cylinder"][0]))
    sx, sy = float(shape["box"][0]), float(shape["box"][1])
    return box(x - sx / 2, y - sy / 2, x + sx / 2, y + sy / 2)


def _size(spec: ClassSpec) -> tuple[float, float]:
    b = footprint(spec, (0.0, 0.0)).bounds
    return (b[2] - b[0], b[3] - b[1])


def place_instance(site: Site, spec: ClassSpec, cells: Sequence[Cell],
                   far_from: Sequence[XY] = (), far_m: float = 0.0) -> XY | None:
    """A free place for an instance of ``spec`` in one of ``cells``.

    The instance keeps 0.6 m from walls and furniture (a person 0.8 m, so that the robot can
    stand beside them) and 1.2 m from other placed objects.
    """
    rng = site.rng
    clear = 0.8 if spec.person else 0.6
    for _ in range(8):
        cell = cells[int(rng.integers(len(cells)))]
        area = in_cell(cell, 0.3)
        p = site.free_point(area, clear, spacing_m=1.2, footprint=_size(spec), tries=60)
        if p is None:
            continue
        if any(math.dist(p, q) < far_m for q in far_from):
            continue
        return p
    return None


def add_target(site: Site, objs: Objects, spec: ClassSpec, at: XY, *, prior: XY | None,
               present: bool = True, patrol: Sequence[XY] | None = None) -> str:
    """Add a target instance entry (and its footprint to the site)."""
    oid = objs.new_id(spec.name)
    entry: dict[str, Any] = {"id": oid, "class": spec.name, "shape": spec.shape}
    if spec.posture == "lying":
        entry["posture"] = "lying"
    if patrol is not None:
        entry["motion"] = {"type": "patrol", "waypoints": [list(p) for p in patrol],
                           "speed": round(float(site.rng.uniform(0.3, 0.6)), 2),
                           "pause": round(float(site.rng.uniform(3.0, 8.0)), 1)}
    else:
        entry["position"] = [at[0], at[1]]
    if not present:
        entry["present"] = 0.0
    if prior is not None:
        entry["prior"] = {"position": [prior[0], prior[1]]}
    objs.entries.append(entry)
    if present:
        body = footprint(spec, at)
        objs.bodies[oid] = body
        site.extra.append(body if patrol is None else Point(at).buffer(0.3))
    return oid


def room_patrol(site: Site, cell: Cell, start: XY) -> list[XY] | None:
    """A short back-and-forth walk inside a room, from ``start``."""
    rng = site.rng
    from shapely.geometry import LineString

    obst = site.obstacles(False)
    for _ in range(20):
        q = site.free_point(in_cell(cell, 0.8), 0.8, tries=20)
        if q is None or math.dist(q, start) < 1.5:
            continue
        if obst.distance(LineString([start, q])) < 0.7:
            continue
        return [start, q] if rng.random() < 0.5 else [start, q, start]
    return None


def status(rng: np.random.Generator) -> str:
    """A prior-map status drawn with :data:`STATUS_P`."""
    keys = list(STATUS_P)
    p = np.asarray([STATUS_P[k] for k in keys])
    return keys[int(rng.choice(len(keys), p=p / p.sum()))]


def prior_for(site: Site, spec: ClassSpec, st: str, at: XY, cells: Sequence[Cell]) -> XY | None:
    """The prior map's position for an instance of status ``st`` at ``at``."""
    if st == "known":
        return at
    if st == "unknown":
        return None
    for _ in range(10):
        cell = cells[int(site.rng.integers(len(cells)))]
        p = site.free_point(in_cell(cell, 0.3), 0.6, footprint=_size(spec), tries=40)
        if p is not None and math.dist(p, at) > 2.0:
            return p
    return None


def bystanders(site: Site, objs: Objects, family: str, avoid: Sequence[XY],
               banned: Sequence[str] = ()) -> list[str]:
    """0–3 people who are nobody's target: standing, patrolling, crossing. Returns notes."""
    rng = site.rng
    cls = BYSTANDERS[family]
    notes: list[str] = []
    ways = cells_of(site.layout, ("corridor", "hall"))
    rooms = [c for c in cells_of(site.layout, ("room",)) if c.name not in banned]
    for _ in range(int(rng.integers(0, 4))):
        kind = rng.choice(["stand", "patrol", "cross"], p=[0.35, 0.45, 0.2])
        entry: dict[str, Any] = {"id": objs.new_id(cls), "class": cls, "shape": "person"}
        if kind == "cross" and family == "hospital":
            walk = crossing(site, ways[0])
            if walk is None:
                continue
            entry["motion"] = {"type": "patrol", "waypoints": [list(p) for p in walk],
                               "speed": round(float(rng.uniform(0.5, 0.9)), 2),
                               "pause": round(float(rng.uniform(3.0, 8.0)), 1)}
            notes.append("a visitor crosses the corridor")
        elif kind == "patrol" and ways:
            cell = ways[int(rng.integers(len(ways)))]
            axis = "x" if cell.width >= cell.height else "y"
            walk = patrol_along(site, cell, axis)
            if walk is None:
                continue
            entry["motion"] = {"type": "patrol", "waypoints": [list(p) for p in walk],
                               "speed": round(float(rng.uniform(0.4, 1.0)), 2),
                               "pause": round(float(rng.uniform(2.0, 6.0)), 1)}
            notes.append(f"a {cls} patrols {cell.name}")
        else:
            if not rooms:
                continue
            cell = rooms[int(rng.integers(len(rooms)))]
            p = site.free_point(in_cell(cell, 1.2), 1.3, spacing_m=1.5, tries=60)
            if p is None or any(math.dist(p, q) < 2.5 for q in avoid):
                continue
            entry["position"] = [p[0], p[1]]
            site.extra.append(Point(p).buffer(0.75))
            notes.append(f"a {cls} stands in {cell.name}")
        objs.entries.append(entry)
    return notes


def crate_in(site: Site, objs: Objects, door_index: int) -> None:
    """A crate in a doorway (the door is ``blocked``): a true obstacle the prior map lacks."""
    d = site.layout.doors[door_index]
    along = round(min(d.width - 0.1, 0.9), 2)
    size = [along, 0.5, 0.9] if d.along == "x" else [0.5, along, 0.9]
    spec = OBSTACLES["crate"]
    objs.entries.append({"id": objs.new_id(spec.name), "class": spec.name,
                         "shape": {"box": size}, "position": [d.center[0], d.center[1]]})
    site.extra.append(d.gap(0.6))


def bin_near_route(site: Site, objs: Objects) -> str | None:
    """A bin the prior map does not know, against a corridor's or hall's wall."""
    rng = site.rng
    ways = cells_of(site.layout, ("corridor", "hall"))
    if not ways:
        return None
    cell = ways[int(rng.integers(len(ways)))]
    spec = OBSTACLES["bin"]
    r = float(spec.shape["cylinder"][0])
    g = 0.075 + r + 0.08
    band: Polygon
    if cell.width >= cell.height:
        side = cell.y0 + g if rng.random() < 0.5 else cell.y1 - g
        band = box(cell.x0 + 1.0, side - 0.01, cell.x1 - 1.0, side + 0.01)
    else:
        side = cell.x0 + g if rng.random() < 0.5 else cell.x1 - g
        band = box(side - 0.01, cell.y0 + 1.0, side + 0.01, cell.y1 - 1.0)
    p = site.free_point(band, r + 0.02, spacing_m=1.5, tries=60)
    if p is None:
        return None
    objs.entries.append({"id": objs.new_id(spec.name), "class": spec.name,
                         "shape": spec.shape, "position": [p[0], p[1]]})
    site.extra.append(Point(p).buffer(r))
    return f"an unknown bin stands in {cell.name}"


__all__ = ["GHOST_P", "STATUS_P", "Objects", "add_target", "bin_near_route", "bystanders",
           "crate_in", "footprint", "place_instance", "prior_for", "room_patrol", "status"]
