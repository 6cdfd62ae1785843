"""The search structures of TL-RRT*: a uniform grid hash of points and RRT* trees in the product.

:class:`GridIndex` answers nearest and radius queries over 2-D points. :class:`ProductTree` is an
RRT* tree whose nodes are product states ``(xy, compiled automaton state)``, with its costs,
children and one grid hash for all its points and one per automaton state. :class:`Suffix` is a
suffix tree rooted at an accepting node of the prefix tree, with the nodes that close the loop back
to its root. The planner that grows them is :class:`vrpc.plan.tlrrt.TLRRTStar`.
"""

from __future__ import annotations

import math
from dataclasses import dataclass, field

import numpy as np

from vrpc.navigate.grid import GeodesicField
from vrpc.world.geometry import XY


# --------------------------------------------------------------------------- grid hash
class GridIndex:
    """A uniform grid hash of 2-D points for nearest and radius queries.

    Args:
        cell: Cell size [m].
    """

    def __init__(self, cell: float) -> None:
        self.cell = float(cell)
        self.cells: dict[tuple[int, int], list[int]] = {}
        self.xy: dict[int, XY] = {}
        self._lo = [0, 0]
        self._hi = [-1, -1]

    def _key(self, x: float, y: float) -> tuple[int, int]:
        return (math.floor(x / self.cell), math.floor(y / self.cell))

    def add(self, i: int, xy: XY) -> None:
        """Insert item ``i`` at ``xy``."""
        k = self._key(*xy)
        self.cells.setdefault(k, []).append(i)
        self.xy[i] = xy
        if not self.xy or len(self.xy) == 1:
            self._lo = [k[0], k[1]]
            self._hi = [k[0], k[1]]
        else:
            self._lo = [min(self._lo[0], k[0]), min(self._lo[1], k[1])]
            self._hi = [max(self._hi[0], k[0]), max(self._hi[1], k[1])]

    def __len__(self) -> int:
        return len(self.xy)

    def near(self, x: float, y: float, radius: float) -> list[int]:
        """Items within ``radius`` of ``(x, y)``."""
        kx, ky = self._key(x, y)
        r = math.ceil(radius / self.cell)
        r2 = radius * radius
        out = []
        for i in range(kx - r, kx + r + 1):
            for j in range(ky - r, ky + r + 1):
                for n in self.cells.get((i, j), ()):
                    px, py = self.xy[n]
                    if (px - x) ** 2 + (py - y) ** 2 <= r2:
                        out.append(n)
        return out

    def nearest(self, x: float, y: float) -> int:
        """The item nearest to ``(x, y)`` (the index must not be empty)."""
        kx, ky = self._key(x, y)
        best, bd = -1, math.inf
        ring = 0
        span = max(self._hi[0] - self._lo[0], self._hi[1] - self._lo[1]) + 2
        reach = max(abs(kx - self._lo[0]), abs(kx - self._hi[0]), abs(ky - self._lo[1]),
                    abs(ky - self._hi[1])) + 1
        while ring <= max(span, reach):
            for i in range(kx - ring, kx + ring + 1):
                for j in (ky - ring, ky + ring) if ring else (ky,):
                    for n in self.cells.get((i, j), ()):
                        px, py = self.xy[n]
                        d = (px - x) ** 2 + (py - y) ** 2
                        if d < bd:
                            best, bd = n, d
            if ring:
                for j in range(ky - ring + 1, ky + ring):
                    for i in (kx - ring, kx + ring):
                        for n in self.cells.get((i, j), ()):
                            px, py = self.xy[n]
                            d = (px - x) ** 2 + (py - y) ** 2
                            if d < bd:
                                best, bd = n, d
            if best >= 0 and (ring * self.cell) ** 2 >= bd:
                break
            ring += 1
        if best < 0:
            raise ValueError("empty index")
        return best


# --------------------------------------------------------------------------- trees
@dataclass
class ProductTree:
    """An RRT* tree in the product space."""

    cell: float
    xy: list[XY] = field(default_factory=list)
    q: list[int] = field(default_factory=list)
    parent: list[int] = field(default_factory=list)
    cost: list[float] = field(default_factory=list)
    children: list[list[int]] = field(default_factory=list)
    at: dict[XY, list[int]] = field(default_factory=dict)

    def __post_init__(self) -> None:
        self.points = GridIndex(self.cell)
        self.by_state: dict[int, GridIndex] = {}
        self.state_nodes: dict[int, list[int]] = {}
        self.frontier: dict[object, tuple[int, list[tuple[float, int]]]] = {}
        self.point_ids: dict[XY, int] = {}
        self.point_xy: list[XY] = []

    def add(self, xy: XY, q: int, parent: int, cost: float) -> int:
        """Add node ``(xy, q)`` under ``parent`` (-1: a root) at ``cost``; returns its index."""
        n = len(self.xy)
        self.xy.append(xy)
        self.q.append(q)
        self.parent.append(parent)
        self.cost.append(cost)
        self.children.append([])
        if parent >= 0:
            self.children[parent].append(n)
        if xy not in self.point_ids:
            pid = len(self.point_xy)
            self.point_ids[xy] = pid
            self.point_xy.append(xy)
            self.points.add(pid, xy)
        self.at.setdefault(xy, []).append(n)
        self.by_state.setdefault(q, GridIndex(self.cell)).add(n, xy)
        self.state_nodes.setdefault(q, []).append(n)
        return n

    def closest(self, q: int, key: object, fld: GeodesicField, k: int = 6) -> list[int]:
        """The ``k`` nodes of state ``q`` with the smallest field value (incremental)."""
        done, top = self.frontier.get((q, key), (0, []))
        nodes = self.state_nodes.get(q, [])
        if done < len(nodes):
            new = nodes[done:]
            vals = fld.at(np.asarray([self.xy[n] for n in new]))
            top = sorted([*top, *zip(vals.tolist(), new, strict=True)])[:k]
            self.frontier[(q, key)] = (len(nodes), top)
        return [n for v, n in top if math.isfinite(v)]

    def reparent(self, n: int, parent: int, cost: float) -> None:
        """Move node ``n`` under ``parent`` at ``cost``, shifting its subtree's costs."""
        old = self.parent[n]
        if old >= 0:
            self.children[old].remove(n)
        self.parent[n] = parent
        self.children[parent].append(n)
        delta = cost - self.cost[n]
        stack = [n]
        while stack:
            m = stack.pop()
            self.cost[m] += delta
            stack.extend(self.children[m])

    def path(self, n: int) -> list[int]:
        """The nodes from the root to ``n``."""
        out = []
        while n >= 0:
            out.append(n)
            n = self.parent[n]
        return out[::-1]


@dataclass
class Suffix:
    """A suffix tree rooted at an accepting goal node of the prefix tree."""

    goal: int
    tree: ProductTree
    root_xy: XY
    root_q: int
    dist: list[float]
    closers: dict[int, float] = field(default_factory=dict)
    iters: int = 0

    def best(self) -> tuple[float, int] | None:
        """The cheapest closed loop ``(cost, closing node)``, or ``None`` before one."""
        if not self.closers:
            return None
        n = min(self.closers, key=lambda m: self.tree.cost[m] + self.closers[m])
        return self.tree.cost[n] + self.closers[n], n
