"""Floor plans for generated worlds: rectangular cells (rooms, corridors, halls) and their doors.

A :class:`Layout` tiles the building's rectangle with axis-aligned :class:`Cell` values; two cells
that share a wall may be joined by a :class:`Door`. The walls are every cell boundary, cut open at
the doors that are ``open`` or ``blocked`` (a crate stands in the gap; the prior map does not know
it); a ``closed`` door keeps a thin door leaf in its gap (a wall the map knows). The family
functions (:func:`hospital_layout`, :func:`office_layout`, :func:`warehouse_layout`) draw a plan
from a random generator: every draw comes from it, so a seed gives one plan.

All lengths are metres; cell corners lie on a 0.5 m lattice, door centres on a 0.05 m one.
"""

from __future__ import annotations

import math
from collections.abc import Sequence
from dataclasses import dataclass, replace
from typing import Literal

import numpy as np
import shapely
from shapely.geometry import LineString, Polygon, box
from shapely.ops import linemerge

from vrpc.world.geometry import XY

CellKind = Literal["room", "corridor", "hall"]
DoorState = Literal["open", "closed", "blocked"]

DOOR_WIDTH_M = (0.9, 1.6)
"""Range of door widths [m] (gap between the wall faces)."""
DOOR_CORNER_M = 0.5
"""Least distance from a door's edge to the end of its wall [m]."""
WALL_M = 0.15
"""Wall thickness [m]."""
LEAF_M = 0.05
"""Thickness of a closed door's leaf [m]."""


@dataclass(frozen=True)
class Cell:
    """A rectangular room, corridor or hall.

    Attributes:
        name: Region name (an identifier).
        kind: ``room``, ``corridor`` or ``hall``.
        x0: Left edge [m].
        y0: Bottom edge [m].
        x1: Right edge [m].
        y1: Top edge [m].
    """

    name: str
    kind: CellKind
    x0: float
    y0: float
    x1: float
    y1: float

    @property
    def polygon(self) -> Polygon:
        """The cell's rectangle."""
        return box(self.x0, self.y0, self.x1, self.y1)

    @property
    def center(self) -> XY:
        """Centre of the rectangle [m]."""
        return (0.5 * (self.x0 + self.x1), 0.5 * (self.y0 + self.y1))

    @property
    def width(self) -> float:
        """Extent along x [m]."""
        return self.x1 - self.x0

    @property
    def height(self) -> float:
        """Extent along y [m]."""
        return self.y1 - self.y0

    def corners(self) -> list[list[float]]:
        """The rectangle as a YAML polygon (counter-clockwise)."""
        return [[self.x0, self.y0], [self.x1, self.y0], [self.x1, self.y1], [self.x0, self.y1]]


@dataclass(frozen=True)
class Door:
    """A doorway between two cells.

    Attributes:
        a: One cell's name.
        b: The other cell's name.
        center: Centre of the gap, on the wall's centre line [m].
        width: Gap between the wall faces [m].
        along: The axis the wall runs along (``x``: a horizontal wall, the gap spans x).
        state: ``open``, ``closed`` (a leaf in the gap, on the map) or ``blocked`` (a crate in
            the gap that the prior map does not know).
    """

    a: str
    b: str
    center: XY
    width: float
    along: Literal["x", "y"]
    state: DoorState = "open"

    def joins(self, name: str) -> bool:
        """Whether the door opens into cell ``name``."""
        return name in (self.a, self.b)

    def other(self, name: str) -> str:
        """The cell on the other side from ``name``."""
        return self.b if name == self.a else self.a

    def gap(self, depth_m: float = 0.6) -> Polygon:
        """The gap as a rectangle ``width`` along the wall and ``depth_m`` across it."""
        cx, cy = self.center
        hw, hd = 0.5 * self.width, 0.5 * depth_m
        if self.along == "x":
            return box(cx - hw, cy - hd, cx + hw, cy + hd)
        return box(cx - hd, cy - hw, cx + hd, cy + hw)

    def fronts(self, offset_m: float) -> tuple[XY, XY]:
        """The two points ``offset_m`` in front of the gap, one in each cell [m]."""
        cx, cy = self.center
        if self.along == "x":
            return (cx, cy - offset_m), (cx, cy + offset_m)
        return (cx - offset_m, cy), (cx + offset_m, cy)


@dataclass(frozen=True)
class Layout:
    """A building: its size, cells and doors.

    Attributes:
        size: ``(width, height)`` [m].
        cells: The cells, tiling the rectangle.
        doors: The doors.
        open_pairs: Pairs of cells with no wall between them (one open space, two regions).
    """

    size: XY
    cells: tuple[Cell, ...]
    doors: tuple[Door, ...]
    open_pairs: tuple[tuple[str, str], ...] = ()

    def cell(self, name: str) -> Cell:
        """The cell called ``name``."""
        for c in self.cells:
            if c.name == name:
                return c
        raise KeyError(name)

    def passable(self, closed: Sequence[str] = ("closed", "blocked")) -> dict[str, set[str]]:
        """Cell adjacency through the doors whose state is not in ``closed``."""
        graph: dict[str, set[str]] = {c.name: set() for c in self.cells}
        for d in self.doors:
            if d.state not in closed:
                graph[d.a].add(d.b)
                graph[d.b].add(d.a)
        for a, b in self.open_pairs:
            graph[a].add(b)
            graph[b].add(a)
        return graph

    def reachable_cells(self, start: str, closed: Sequence[str] = ("closed", "blocked"),
                        without: Sequence[str] = ()) -> set[str]:
        """Cells reachable from ``start`` through passable doors, never entering ``without``."""
        graph = self.passable(closed)
        seen = {start}
        todo = [start]
        while todo:
            c = todo.pop()
            for n in sorted(graph[c]):
                if n not in seen and n not in without:
                    seen.add(n)
                    todo.append(n)
        return seen

    def with_door_state(self, index: int, state: DoorState) -> Layout:
        """The same layout with door ``index`` in another state."""
        doors = list(self.doors)
        doors[index] = replace(doors[index], state=state)
        return replace(self, doors=tuple(doors))

    def walls(self) -> list[list[list[float]]]:
        """Wall polylines: every cell boundary, cut open at the doors (YAML ``map.walls``)."""
        lines = [c.polygon.exterior for c in self.cells]
        union = shapely.union_all([LineString(ln.coords) for ln in lines])
        for a, b in self.open_pairs:
            edge = shared_edge(self.cell(a), self.cell(b))
            if edge is not None:
                along, fixed, s0, s1 = edge
                seg = [(s0, fixed), (s1, fixed)] if along == "x" else [(fixed, s0), (fixed, s1)]
                union = union.difference(LineString(seg))
        gaps = [d.gap(2.0 * WALL_M) for d in self.doors]
        cut = union.difference(shapely.union_all(gaps)) if gaps else union
        merged = linemerge(cut) if cut.geom_type != "LineString" else cut
        out = []
        for g in getattr(merged, "geoms", [merged]):
            coords = [[round(float(x), 3), round(float(y), 3)] for x, y in g.coords]
            if len(coords) >= 2 and LineString(coords).length > 1e-6:
                out.append(coords)
        out.sort()
        return out

    def leaves(self) -> list[list[list[float]]]:
        """The leaves of the closed doors as thin wall segments (YAML wall points)."""
        out = []
        for d in self.doors:
            if d.state != "closed":
                continue
            cx, cy = d.center
            h = 0.5 * d.width + 0.5 * WALL_M
            seg = ([[cx - h, cy], [cx + h, cy]] if d.along == "x"
                   else [[cx, cy - h], [cx, cy + h]])
            out.append([[round(x, 3), round(y, 3)] for x, y in seg])
        return out


# ---------------------------------------------------------------------------------------------
# shared edges and doors


def shared_edge(a: Cell, b: Cell) -> tuple[Literal["x", "y"], float, float, float] | None:
    """The wall two cells share: ``(along, fixed coordinate, start, end)``, or ``None``.

    ``along="x"`` is a horizontal wall at ``y = fixed`` from ``x = start`` to ``x = end``.
    """
    eps = 1e-6
    if abs(a.y1 - b.y0) < eps or abs(b.y1 - a.y0) < eps:
        y = a.y1 if abs(a.y1 - b.y0) < eps else a.y0
        s0, s1 = max(a.x0, b.x0), min(a.x1, b.x1)
        if s1 - s0 > eps:
            return "x", y, s0, s1
    if abs(a.x1 - b.x0) < eps or abs(b.x1 - a.x0) < eps:
        x = a.x1 if abs(a.x1 - b.x0) < eps else a.x0
        s0, s1 = max(a.y0, b.y0), min(a.y1, b.y1)
        if s1 - s0 > eps:
            return "y", x, s0, s1
    return None


def draw_door(rng: np.random.Generator, a: Cell, b: Cell,
              width_range: tuple[float, float] = DOOR_WIDTH_M) -> Door | None:
    """A door of random width and place in the wall ``a`` and ``b`` share (``None``: no room)."""
    edge = shared_edge(a, b)
    if edge is None:
        return None
    along, fixed, s0, s1 = edge
    lo, hi = width_range
    span = s1 - s0 - 2.0 * DOOR_CORNER_M
    if span < lo:
        return None
    w = round(float(rng.uniform(lo, min(hi, span))) / 0.05) * 0.05
    w = min(max(w, lo), min(hi, span))
    c_lo, c_hi = s0 + DOOR_CORNER_M + 0.5 * w, s1 - DOOR_CORNER_M - 0.5 * w
    c = round(float(rng.uniform(c_lo, c_hi)) / 0.05) * 0.05
    c = min(max(c, c_lo), c_hi)
    center = (c, fixed) if along == "x" else (fixed, c)
    return Door(a.name, b.name, (round(center[0], 3), round(center[1], 3)), round(w, 3), along)


def connect(rng: np.random.Generator, cells: Sequence[Cell], root: str, extra_p: float,
            prefer: Sequence[str] = ()) -> list[Door]:
    """Doors that join every cell to ``root``: a random spanning tree plus extra doors.

    The tree grows from ``root``; an edge into a cell in ``prefer`` (corridors, halls) is taken
    before others, so rooms open onto corridors. Each other shared wall gets a door with
    probability ``extra_p``.
    """
    by_name = {c.name: c for c in cells}
    pairs = [(a.name, b.name) for i, a in enumerate(cells) for b in cells[i + 1:]
             if shared_edge(a, b) is not None]
    doors: list[Door] = []
    joined = {root}
    used: set[frozenset[str]] = set()
    while len(joined) < len(cells):
        frontier = [(a, b) for a, b in pairs if (a in joined) != (b in joined)]
        if not frontier:
            break
        weights = np.array([3.0 if (a in prefer or b in prefer) else 1.0 for a, b in frontier])
        order = rng.permutation(len(frontier))
        weights = weights[order]
        pick = order[int(rng.choice(len(order), p=weights / weights.sum()))]
        a, b = frontier[int(pick)]
        door = draw_door(rng, by_name[a], by_name[b])
        used.add(frozenset((a, b)))
        if door is None:
            pairs = [p for p in pairs if frozenset(p) != frozenset((a, b))]
            continue
        doors.append(door)
        joined |= {a, b}
    for a, b in pairs:
        if frozenset((a, b)) in used or rng.random() >= extra_p:
            continue
        door = draw_door(rng, by_name[a], by_name[b])
        if door is not None:
            doors.append(door)
    return doors


def partition(rng: np.random.Generator, length: float, lo: float, hi: float) -> list[float]:
    """Split ``length`` into parts in ``[lo, hi]`` on a 0.5 m lattice.

    The last part takes the rest, so it may be off the lattice.
    """
    n_min, n_max = max(1, math.ceil(length / hi - 1e-9)), max(1, math.floor(length / lo + 1e-9))
    n = int(rng.integers(n_min, max(n_min, n_max) + 1))
    mean = length / n
    for _ in range(20):
        raw = mean + rng.uniform(-0.35, 0.35, n) * min(mean - lo, hi - mean, 2.0)
        parts = [round(float(p) * 2.0) / 2.0 for p in raw[:-1]]
        parts.append(round(length - sum(parts), 3))
        if all(lo - 1e-9 <= p <= hi + 1e-9 for p in parts):
            return parts
    return [round(mean, 3)] * (n - 1) + [round(length - round(mean, 3) * (n - 1), 3)]


def _row(y0: float, y1: float, widths: Sequence[float], names: list[str],
         kind: CellKind = "room") -> list[Cell]:
    cells, x = [], 0.0
    for w in widths:
        cells.append(Cell(names.pop(0), kind, round(x, 3), y0, round(x + w, 3), y1))
        x += w
    return cells


def _half(rng: np.random.Generator, lo: float, hi: float) -> float:
    return round(float(rng.uniform(lo, hi)) * 2.0) / 2.0


# ---------------------------------------------------------------------------------------------
# the families


HOSPITAL_ROOMS = ("WardA", "WardB", "WardC", "WardD", "WardE", "WardK", "Lab", "Pharmacy",
                  "Storage", "Office", "Theatre", "Radiology", "Kitchen", "Chapel")
OFFICE_ROOMS = tuple(f"Area{c}" for c in "ABCDEJKLMNPQ")
WAREHOUSE_ROOMS = ("Dock", "Office", "Storage", "Workshop", "Canteen", "Lockers", "Archive")


def hospital_layout(rng: np.random.Generator) -> Layout:
    """A corridor along x with wards on both sides; doors open onto the corridor.

    Width 20–34 m, corridor 2.0–3.0 m wide, rooms 5–7 m deep and 4.5–9 m wide; about one room
    in five opens only onto a neighbour (a suite); other walls between rooms get a door with
    probability 0.25.
    """
    w = float(rng.choice(np.arange(20.0, 34.1, 2.0)))
    cw = float(rng.choice([2.0, 2.2, 2.4, 2.6, 2.8, 3.0]))
    ds, dn = _half(rng, 5.0, 7.0), _half(rng, 5.0, 7.0)
    h = ds + cw + dn
    names = list(HOSPITAL_ROOMS)
    north = _row(ds + cw, h, partition(rng, w, 4.5, 8.0), names)
    south = _row(0.0, ds, partition(rng, w, 4.5, 9.0), names)
    corridor = Cell("Corridor", "corridor", 0.0, ds, w, ds + cw)
    cells = [corridor, *north, *south]
    doors = connect(rng, cells, "Corridor", extra_p=0.25, prefer=["Corridor"])
    return Layout((w, h), tuple(cells), tuple(doors))


def office_layout(rng: np.random.Generator) -> Layout:
    """Areas on a grid (2–3 rows, 2–4 columns of 4–6 m) joined by doorways, no corridor.

    The doorways form a random spanning tree of the grid; every other shared wall gets one with
    probability 0.35 (so some areas are reached two ways).
    """
    rows = int(rng.integers(2, 4))
    cols = int(rng.integers(2, 5))
    widths = [_half(rng, 4.0, 6.0) for _ in range(cols)]
    heights = [_half(rng, 4.0, 6.0) for _ in range(rows)]
    names = list(OFFICE_ROOMS)
    cells: list[Cell] = []
    y = 0.0
    for hgt in heights:
        cells += _row(y, y + hgt, widths, names)
        y += hgt
    root = cells[int(rng.integers(len(cells)))].name
    doors = connect(rng, cells, root, extra_p=0.35)
    return Layout((sum(widths), sum(heights)), tuple(cells), tuple(doors))


def warehouse_layout(rng: np.random.Generator) -> Layout:
    """A hall (split into a west and an east region) with a row of side rooms along its south.

    Width 20–30 m, hall 8–12 m deep, side rooms 4–5 m deep and 5–8 m wide opening onto the
    hall; walls between side rooms get a door with probability 0.3.
    """
    w = float(rng.choice(np.arange(20.0, 30.1, 2.0)))
    dr = _half(rng, 4.0, 5.0)
    dh = _half(rng, 8.0, 12.0)
    names = list(WAREHOUSE_ROOMS)
    rooms = _row(0.0, dr, partition(rng, w, 5.0, 8.0), names)
    split = round(w / 2.0 * 2.0) / 2.0
    west = Cell("HallWest", "hall", 0.0, dr, split, dr + dh)
    east = Cell("HallEast", "hall", split, dr, w, dr + dh)
    cells = [west, east, *rooms]
    doors = connect(rng, cells, "HallWest", extra_p=0.3, prefer=["HallWest", "HallEast"])
    # the two halves are one open hall: a virtual line, not a wall
    doors = [d for d in doors if {d.a, d.b} != {"HallWest", "HallEast"}]
    return Layout((w, dr + dh), tuple(cells), tuple(doors), (("HallWest", "HallEast"),))


__all__ = [
    "DOOR_WIDTH_M",
    "Cell",
    "Door",
    "DoorState",
    "Layout",
    "connect",
    "draw_door",
    "hospital_layout",
    "office_layout",
    "partition",
    "shared_edge",
    "warehouse_layout",
]
