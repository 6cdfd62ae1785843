"""TL-RRT*: sampling-based optimal lasso planning over the product of the workspace and an NBA.

After Luo, Kantaros and Zavlanos, "An abstraction-free method for multirobot temporal logic
optimal control synthesis", IEEE T-RO 2021 (single robot). A *prefix* tree grows in the product
space from the start until it holds nodes with accepting automaton states; from every such
accepting node (a *goal*; nearby goals of one state are pooled) a *suffix* tree grows back to the
same product node. Both trees are RRT* trees: sampling biased toward the sets that enable the
automaton transitions that bring the tree closer to its target (fewest transitions over the pruned
automaton), steering by at most ``step_m``, choosing the cheapest parent within the shrinking
near-radius and rewiring neighbours through the new node. Neighbours are found with uniform grid
hashes (one for all points, one per automaton state).

Every tree edge, the closing edge of a suffix included, is a product move that
:meth:`~vrpc.plan.space.ProductSpace.move` allows: collision-free for the robot's radius and with
the exact labels along the segment read by the automaton with at most one transition (see
:mod:`vrpc.plan.space`).

The best loop is then *entered where it is cheapest*: the prefix may end at any waypoint of the
loop (the loop subdivided where the split moves stay allowed) that a prefix-tree node reaches with
an allowed move, and the loop is rotated to start there (it still holds its accepting waypoint).
The lasso found is finally *polished*: shortcut (skip waypoints when the direct move is allowed
with the same states) and vertex sliding (move each waypoint toward the straight line between its
neighbours while the moves stay allowed), which keeps it a valid product path and only lowers the
cost ``w_prefix · prefix_length + w_suffix · suffix_length``.
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass, field
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from vrpc.errors import PlanningError
from vrpc.navigate.grid import FreeGrid, GeodesicField
from vrpc.plan.lasso import LassoPlan, Part, Transition, Waypoint
from vrpc.plan.space import ProductSpace, bits, diagnose_infeasible
from vrpc.world.geometry import XY

Path = list[tuple[XY, int]]
"""A product path: ``[(xy, compiled state), ...]``."""


def _length(path: Path) -> float:
    return sum(math.dist(a[0], b[0]) for a, b in itertools.pairwise(path))


@dataclass(frozen=True)
class TLRRTParams:
    """Tuning of TL-RRT*.

    Attributes:
        step_m: Steering step η [m] (``None``: a quarter of the map's smaller side).
        bias: Probability of a biased sample (toward the next automaton transition's set).
        max_goals: Most suffix trees (accepting product nodes pooled within ``step_m / 2``).
        max_iters: Hard limit of sampling iterations over all trees.
        max_time_s: Hard limit of wall time in first-solution mode [s].
        gamma: Scale of the RRT* near-radius ``γ·sqrt(log n / n)`` relative to the theoretical
            ``2·sqrt(1.5·area/π)``.
        polish: Whether to shortcut and slide the final lasso.
        pool_size: Points per enabling set to draw biased samples from.
    """

    step_m: float | None = None
    bias: float = 0.8
    max_goals: int = 8
    max_iters: int = 200_000
    max_time_s: float = 60.0
    gamma: float = 1.2
    polish: bool = True
    pool_size: int = 256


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
class _Tree:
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
        out = []
        while n >= 0:
            out.append(n)
            n = self.parent[n]
        return out[::-1]


@dataclass
class _Suffix:
    """A suffix tree rooted at an accepting goal node of the prefix tree."""

    goal: int
    tree: _Tree
    root_xy: XY
    root_q: int
    dist: list[float]
    closers: dict[int, float] = field(default_factory=dict)
    iters: int = 0

    def best(self) -> tuple[float, int] | None:
        if not self.closers:
            return None
        n = min(self.closers, key=lambda m: self.tree.cost[m] + self.closers[m])
        return self.tree.cost[n] + self.closers[n], n


# --------------------------------------------------------------------------- planner
class TLRRTStar:
    """TL-RRT* from a product state.

    Args:
        space: The product space (collision checker, labels, pruned automaton).
        start_xy: The robot's position [m].
        start_states: Automaton states (compiled indices) after reading ``L(start_xy)``.
        rng: Random generator (every random choice is drawn from it).
        w_prefix: Weight of the prefix length in the cost.
        w_suffix: Weight of the suffix length in the cost.
        params: Tuning.
    """

    def __init__(
        self,
        space: ProductSpace,
        start_xy: XY,
        start_states: Iterable[int],
        rng: np.random.Generator,
        w_prefix: float = 1.0,
        w_suffix: float = 1.0,
        params: TLRRTParams | None = None,
    ) -> None:
        self.space = space
        self.nba = space.nba
        self.rng = rng
        self.w_prefix = float(w_prefix)
        self.w_suffix = float(w_suffix)
        self.params = params or TLRRTParams()
        wm = space.field.labeling.map
        self.step = float(self.params.step_m or 0.25 * min(wm.size))
        self.start = (float(start_xy[0]), float(start_xy[1]))
        area = max(float(space.free.area), 1e-9)
        self.gamma = self.params.gamma * 2.0 * math.sqrt(1.5 * area / math.pi)
        self.prefix = _Tree(self.step)
        for q in sorted(set(start_states)):
            self.prefix.add(self.start, q, -1, 0.0)
        if not self.prefix.xy:
            raise PlanningError("the automaton has no state to start in at the start position "
                                "(the task is already violated there)")
        d = self.nba.distances_to(self.nba.accepting)
        self.dist_pre = [0.0 if q in self.nba.accepting else d[q] for q in range(self.nba.n)]
        if all(math.isinf(self.dist_pre[q]) for q in self.prefix.q):
            raise PlanningError(diagnose_infeasible(space, 0))
        self.goals: list[int] = []
        self.suffixes: list[_Suffix] = []
        self._pools: dict[tuple[int, int], list[np.ndarray]] = {}
        self._free_pool = self._sample_in(space.free, 4096)
        self._free_i = 0
        self.iterations = 0
        self._grid: FreeGrid | None = None
        self._grid_graph: Any = None
        self._fields: dict[object, GeodesicField] = {}
        self._t0 = time.perf_counter()
        self.first_solution_s: float | None = None

    # -- sampling
    def _sample_in(self, area: BaseGeometry, n: int) -> np.ndarray:
        """``n`` points drawn in ``area``: 3/4 uniform inside, 1/4 just inside the boundary."""
        if area.is_empty:
            return np.zeros((0, 2))
        xmin, ymin, xmax, ymax = area.bounds
        shapely.prepare(area)
        pts: list[np.ndarray] = []
        want = max(1, (3 * n) // 4)
        got = 0
        for _ in range(50):
            cand = self.rng.uniform((xmin, ymin), (xmax, ymax), size=(4 * want, 2))
            ok = shapely.contains_xy(area, cand[:, 0], cand[:, 1])
            pts.append(cand[ok])
            got += int(ok.sum())
            if got >= want:
                break
        inner = area.buffer(-1e-4 * max(self.space.field.labeling.map.size))
        if inner.is_empty:
            inner = area
        rings = [g.exterior for g in getattr(inner, "geoms", [inner]) if hasattr(g, "exterior")]
        if rings:
            lengths = np.array([r.length for r in rings])
            k = n - min(got, want)
            which = self.rng.choice(len(rings), size=k, p=lengths / lengths.sum())
            bpts = [rings[w].interpolate(self.rng.uniform(0, rings[w].length)) for w in which]
            pts.append(np.array([[p.x, p.y] for p in bpts]).reshape(-1, 2))
            for r in rings:
                pts.append(np.asarray(r.coords)[:-1])
        allp = np.concatenate(pts) if pts else np.zeros((0, 2))
        free = self.space.checker.points_free(allp) if len(allp) else np.zeros(0, bool)
        return np.asarray(allp[free])

    def _pool(self, q: int, q2: int) -> list[np.ndarray]:
        key = (q, q2)
        if key not in self._pools:
            pools = []
            for _c, area in self.nba.cube_sets.get(key, []):
                pts = self._sample_in(area, self.params.pool_size)
                if len(pts):
                    pools.append(pts)
            self._pools[key] = pools
        return self._pools[key]

    def _uniform(self) -> XY:
        if self._free_i >= len(self._free_pool):
            self._free_pool = self._sample_in(self.space.free, 4096)
            self._free_i = 0
        p = self._free_pool[self._free_i]
        self._free_i += 1
        return (float(p[0]), float(p[1]))

    def _field(self, key: object, targets: np.ndarray) -> GeodesicField:
        f = self._fields.get(key)
        if f is None:
            if self._grid is None:
                wm = self.space.field.labeling.map
                self._grid = FreeGrid.within(self.space.checker, self.space.free,
                                             max(wm.size) / 160.0)
                self._grid_graph = self._grid.graph()
            f = self._grid.geodesic(targets, self._grid_graph)
            self._fields[key] = f
        return f

    def _biased(self, tree: _Tree, dist: Sequence[float], target_q: int | None,
                root_xy: XY | None) -> tuple[XY, int] | None:
        """A biased sample and the node to extend from, or ``None``.

        Picks a tree state ``q`` close (in automaton transitions) to the tree's target, a
        successor ``q2`` one transition closer, and the set enabling ``q → q2``; the sample lies
        one step down the geodesic distance field toward that set from one of the nodes of
        state ``q`` that are geodesically closest to it (or is a point of the set, when the
        node is already there).
        """
        states = [q for q in tree.by_state if not math.isinf(dist[q])]
        if target_q is None:
            states = [q for q in states if dist[q] > 0]
        if not states:
            return None
        dmin = min(dist[q] for q in states)
        if self.rng.random() < 0.75:
            cands = [q for q in states if dist[q] == dmin]
        else:
            cands = states
        qmin = cands[int(self.rng.integers(len(cands)))]
        nexts = [q2 for q2 in self.nba.graph[qmin]
                 if q2 != qmin and (dist[q2] < dist[qmin] or (target_q is not None
                                                               and q2 == target_q))]
        key: object
        if target_q is not None and target_q in nexts and root_xy is not None \
                and self.rng.random() < 0.5:
            key = ("root", root_xy)
            targets = np.array([root_xy])
        else:
            if not nexts:
                return None
            q2 = nexts[int(self.rng.integers(len(nexts)))]
            pools = self._pool(qmin, q2)
            if not pools:
                return None
            key = (qmin, q2)
            targets = np.concatenate(pools)
        fld = self._field(key, targets)
        best = tree.closest(qmin, key, fld)
        if best and self.rng.random() < 0.7:
            n = best[int(self.rng.integers(len(best)))]
            fx = tree.xy[n]
            here = float(fld.at(np.array([fx]))[0])
            if here > 2 * self._grid.res if self._grid else 0.0:
                path = fld.walk(fx, self.step)
                # a point near the farthest point of the descent that the node sees
                cell = self._grid.res if self._grid else 0.0
                for frac in (1.0, 0.75, 0.5, 0.3, 0.15, 0.0):
                    if not path:
                        break
                    k = int(frac * (len(path) - 1))
                    j = self.rng.uniform(-0.5 * cell, 0.5 * cell, 2)
                    x = (path[k][0] + float(j[0]), path[k][1] + float(j[1]))
                    if self.space.checker.segment_free(fx, x):
                        return x, n
        p = targets[int(self.rng.integers(len(targets)))]
        x = (float(p[0]), float(p[1]))
        return x, tree.by_state[qmin].nearest(*x)

    # -- one RRT* extension
    def _extend(self, tree: _Tree, dist: Sequence[float], target_q: int | None = None,
                root_xy: XY | None = None) -> list[int]:
        """Sample, steer, connect to the best parents, rewire; returns the new nodes."""
        sample = self._biased(tree, dist, target_q, root_xy) \
            if self.rng.random() < self.params.bias else None
        if sample is None:
            x = self._uniform()
            pid = tree.points.nearest(*x)
            fx = tree.point_xy[pid]
        else:
            x, n_from = sample
            fx = tree.xy[n_from]
        d = math.dist(fx, x)
        if d < 1e-9:
            return []
        if d > self.step:
            u = self.step / d
            x = (fx[0] + u * (x[0] - fx[0]), fx[1] + u * (x[1] - fx[1]))
        if x in tree.point_ids or not self.space.checker.point_free(*x):
            return []
        npts = len(tree.points) + 1
        radius = min(self.gamma * math.sqrt(math.log(npts + 1) / npts), self.step)
        near = tree.points.near(x[0], x[1], radius)
        kmax = max(8, int(4.1 * math.log(npts + 1)))
        if len(near) > kmax:
            near.sort(key=lambda i: (tree.point_xy[i][0] - x[0]) ** 2
                      + (tree.point_xy[i][1] - x[1]) ** 2)
            near = near[:kmax]
        fpid = tree.point_ids[fx]
        if fpid not in near:
            near.append(fpid)
        best: dict[int, tuple[float, int]] = {}
        for pid in near:
            p = tree.point_xy[pid]
            length = math.dist(p, x)
            for n in tree.at[p]:
                states = self.space.move(p, tree.q[n], x)
                if not states:
                    continue
                c = tree.cost[n] + length
                for q2 in bits(states):
                    if q2 not in best or c < best[q2][0]:
                        best[q2] = (c, n)
        new = [tree.add(x, q2, n, c) for q2, (c, n) in sorted(best.items())]
        # rewire
        for m in new:
            qm = tree.q[m]
            for pid in near:
                p = tree.point_xy[pid]
                length = math.dist(p, x)
                for n in tree.at[p]:
                    if tree.parent[n] < 0 or tree.cost[m] + length >= tree.cost[n] - 1e-12:
                        continue
                    if (self.space.move(x, qm, p) >> tree.q[n]) & 1:
                        tree.reparent(n, m, tree.cost[m] + length)
        return new

    # -- prefix and suffix growth
    def _grow_prefix(self) -> None:
        for m in self._extend(self.prefix, self.dist_pre):
            if self.prefix.q[m] in self.nba.accepting:
                self.goals.append(m)
                self._maybe_suffix(m)
        self.iterations += 1

    def _maybe_suffix(self, goal: int) -> None:
        xy, q = self.prefix.xy[goal], self.prefix.q[goal]
        for s in self.suffixes:
            if s.root_q == q and math.dist(s.root_xy, xy) < 0.5 * self.step:
                return
        if len(self.suffixes) >= self.params.max_goals:
            return
        tree = _Tree(self.step)
        tree.add(xy, q, -1, 0.0)
        s = _Suffix(goal, tree, xy, q, self.nba.distances_to([q]))
        # standing still forever at the goal is a (zero-length) loop when q self-loops there
        if (self.nba.loops(self.space.field.letter(*xy)) >> q) & 1:
            s.closers[0] = 0.0
        self.suffixes.append(s)

    def _grow_suffix(self, s: _Suffix) -> None:
        for m in self._extend(s.tree, s.dist, s.root_q, s.root_xy):
            pcs_states = self.space.move(s.tree.xy[m], s.tree.q[m], s.root_xy)
            if (pcs_states >> s.root_q) & 1:
                s.closers[m] = math.dist(s.tree.xy[m], s.root_xy)
        s.iters += 1
        self.iterations += 1

    def _best(self) -> tuple[float, _Suffix, int] | None:
        out = None
        for s in self.suffixes:
            b = s.best()
            if b is None:
                continue
            total = self.w_prefix * self.prefix.cost[s.goal] + self.w_suffix * b[0]
            if out is None or total < out[0]:
                out = (total, s, b[1])
        return out

    # -- the public entry
    def solve(self, budget_s: float | None = None) -> LassoPlan:
        """Plan a lasso.

        Args:
            budget_s: ``None``: stop at the first lasso found (first-solution mode); otherwise keep
                refining every tree for 80 % of this wall time, then rotate and polish the best
                lassos (anytime mode; the whole call may overrun the budget slightly) [s].

        Raises:
            PlanningError: no lasso was found within the iteration limit (or the budget).
        """
        self._t0 = time.perf_counter()
        # trees grow for 80 % of the budget; rotation and polishing use the rest
        deadline = None if budget_s is None else self._t0 + 0.8 * float(budget_s)
        give_up = self._t0 + self.params.max_time_s
        rr = 0
        while self.iterations < self.params.max_iters:
            now = time.perf_counter()
            found = self._best() is not None
            # the anytime budget ends the refinement, never the search for a first solution
            if deadline is not None and now > deadline and found:
                break
            if now > give_up:
                break
            if found and self.first_solution_s is None:
                self.first_solution_s = time.perf_counter() - self._t0
            if found and deadline is None:
                break
            active = list(self.suffixes)
            if active and (not self.goals or rr % (len(active) + 1) != 0):
                s = active[rr % len(active)]
                self._grow_suffix(s)
            else:
                self._grow_prefix()
            rr += 1
        best = self._best()
        if best is None:
            raise PlanningError(
                "TL-RRT* found no lasso "
                f"({self.iterations} iterations, {len(self.prefix.xy)} prefix nodes, "
                f"{len(self.goals)} accepting nodes): "
                + diagnose_infeasible(self.space, 0))
        if self.first_solution_s is None:
            self.first_solution_s = time.perf_counter() - self._t0
        cands = []
        for sfx in self.suffixes:
            b = sfx.best()
            if b is None:
                continue
            pre = [(self.prefix.xy[n], self.prefix.q[n]) for n in self.prefix.path(sfx.goal)]
            suf = [(sfx.tree.xy[n], sfx.tree.q[n]) for n in sfx.tree.path(b[1])]
            suf.append((sfx.root_xy, sfx.root_q))
            if len(suf) == 2 and suf[0][0] == suf[1][0]:
                suf = [suf[0], suf[0]]
            pre, suf = self._rotate(pre, suf)
            cands.append((self._cost(pre, suf), pre, suf))
        cands.sort(key=lambda c: c[0])
        out = None
        for _, pre, suf in cands[:3]:
            if self.params.polish:
                pre, suf = polish(self.space, pre, suf, self.w_prefix, self.w_suffix, self.rng)
            c = self._cost(pre, suf)
            if out is None or c < out[0]:
                out = (c, pre, suf)
        assert out is not None
        return make_lasso(self.space, out[1], out[2], self.w_prefix, self.w_suffix)

    def _cost(self, pre: Path, suf: Path) -> float:
        return self.w_prefix * _length(pre) + self.w_suffix * _length(suf)

    def _subdivide(self, suf: Path, parts: int = 8) -> Path:
        """The loop with extra waypoints along its segments where the split moves are allowed."""
        out = [suf[0]]
        for (a, qa), (b, qb) in itertools.pairwise(suf):
            for j in range(1, parts):
                t = j / parts
                m = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
                for qm in bits(self.space.move(a, qa, m)):
                    if (self.space.move(m, qm, b) >> qb) & 1:
                        out.append((m, qm))
                        a, qa = m, qm
                        break
            out.append((b, qb))
        return out

    def _rotate(self, pre: Path, suf: Path) -> tuple[Path, Path]:
        """Enter the loop where it is cheapest: the prefix may end at any loop waypoint.

        For each waypoint of the loop, the cheapest prefix-tree node with an allowed move to it
        (within one step) gives a prefix; the loop is rotated to start there.
        """
        if len(suf) < 3:
            return pre, suf
        best = (self._cost(pre, suf), pre, suf)
        loop = self._subdivide(suf)[:-1]
        tree = self.prefix
        for k in range(1, len(loop)):
            x, q = loop[k]
            opts = []
            near = tree.points.near(x[0], x[1], self.step)
            if len(near) > 48:
                near.sort(key=lambda i: math.dist(tree.point_xy[i], x))
                near = near[:48]
            for pid in near:
                p = tree.point_xy[pid]
                for n in tree.at[p]:
                    opts.append((tree.cost[n] + math.dist(p, x), n))
            opts.sort()
            for c, n in opts:
                if self.w_prefix * c + self.w_suffix * _length(suf) >= best[0]:
                    break
                p = tree.xy[n]
                if p == x and tree.q[n] == q:
                    ok = True
                else:
                    ok = p != x and bool((self.space.move(p, tree.q[n], x) >> q) & 1)
                if ok:
                    new_pre = [(tree.xy[m], tree.q[m]) for m in tree.path(n)]
                    if new_pre[-1] != (x, q):
                        new_pre.append((x, q))
                    new_suf = [*loop[k:], *loop[:k], loop[k]]
                    best = (self._cost(new_pre, new_suf), new_pre, new_suf)
                    break
        return best[1], best[2]


# --------------------------------------------------------------------------- polishing
def _valid(space: ProductSpace, a: tuple[XY, int], b: tuple[XY, int]) -> bool:
    if a[0] == b[0]:
        return False
    return bool((space.move(a[0], a[1], b[0]) >> b[1]) & 1)


def _shortcut(space: ProductSpace, path: Path, keep_accepting: bool = False) -> Path:
    """Skip waypoints where the direct move is allowed (a loop keeps its accepting ones)."""
    out = [path[0]]
    i = 0
    while i < len(path) - 1:
        j = len(path) - 1
        if keep_accepting:
            for k in range(i + 1, len(path)):
                if path[k][1] in space.nba.accepting:
                    j = k
                    break
        while j > i + 1 and not _valid(space, path[i], path[j]):
            j -= 1
        out.append(path[j])
        i = j
    return out


def polish(space: ProductSpace, prefix: Path, suffix: Path, w_prefix: float, w_suffix: float,
           rng: np.random.Generator, rounds: int = 40) -> tuple[Path, Path]:
    """Shortcut and slide the waypoints of a lasso, keeping every move allowed.

    Args:
        space: The product space.
        prefix: ``[(xy, state), ...]`` from the start to the accepting node.
        suffix: The loop from the accepting node back to it (first = last).
        w_prefix: Prefix weight.
        w_suffix: Suffix weight.
        rng: Random generator for the sliding perturbations.
        rounds: Sliding rounds.

    Returns:
        The polished prefix and suffix (never costlier than the input).
    """
    prefix = _shortcut(space, prefix)
    zero = len(suffix) == 2 and suffix[0][0] == suffix[1][0]
    if not zero:
        suffix = _shortcut(space, suffix, keep_accepting=True)
    scale = 0.05 * max(space.field.labeling.map.size)
    sigma = scale
    for _ in range(rounds):
        improved = False
        # interior prefix waypoints
        for i in range(1, len(prefix) - 1):
            improved |= _slide(space, prefix, i, None, w_prefix, 0.0, rng, sigma)
        if not zero:
            for i in range(1, len(suffix) - 1):
                improved |= _slide(space, suffix, i, None, w_suffix, 0.0, rng, sigma)
            # the shared accepting waypoint
            if len(prefix) >= 2:
                improved |= _slide_anchor(space, prefix, suffix, w_prefix, w_suffix, rng, sigma)
        if not improved:
            sigma *= 0.5
            if sigma < 1e-4 * scale:
                break
    prefix = _shortcut(space, prefix)
    if not zero:
        suffix = _shortcut(space, suffix, keep_accepting=True)
    return prefix, suffix


def _slide(space: ProductSpace, path: Path, i: int, _unused: None, w: float, _w2: float,
           rng: np.random.Generator, sigma: float) -> bool:
    a, b, c = path[i - 1], path[i], path[i + 1]
    old = math.dist(a[0], b[0]) + math.dist(b[0], c[0])
    mid = (0.5 * (a[0][0] + c[0][0]), 0.5 * (a[0][1] + c[0][1]))
    cands = [(b[0][0] + lam * (mid[0] - b[0][0]), b[0][1] + lam * (mid[1] - b[0][1]))
             for lam in (1.0, 0.5, 0.2)]
    for _ in range(4):
        dx, dy = rng.normal(0.0, sigma, 2)
        cands.append((b[0][0] + dx, b[0][1] + dy))
    for x in cands:
        new = math.dist(a[0], x) + math.dist(x, c[0])
        if new >= old - 1e-12:
            continue
        nb = (x, b[1])
        if space.checker.point_free(*x) and _valid(space, a, nb) and _valid(space, nb, c):
            path[i] = nb
            return True
    return False


def _slide_anchor(space: ProductSpace, prefix: Path, suffix: Path, w_prefix: float,
                  w_suffix: float, rng: np.random.Generator, sigma: float) -> bool:
    a = prefix[-2]
    anchor = prefix[-1]
    s1, sn = suffix[1], suffix[-2]

    def cost(x: XY) -> float:
        return w_prefix * math.dist(a[0], x) + w_suffix * (math.dist(x, s1[0])
                                                           + math.dist(sn[0], x))

    old = cost(anchor[0])
    cands = []
    for _ in range(6):
        dx, dy = rng.normal(0.0, sigma, 2)
        cands.append((anchor[0][0] + dx, anchor[0][1] + dy))
    for x in cands:
        if cost(x) >= old - 1e-12 or not space.checker.point_free(*x):
            continue
        nb = (x, anchor[1])
        if _valid(space, a, nb) and _valid(space, nb, s1) and _valid(space, sn, nb):
            prefix[-1] = nb
            suffix[0] = nb
            suffix[-1] = nb
            return True
    return False


# --------------------------------------------------------------------------- output
def make_lasso(space: ProductSpace, prefix: Path, suffix: Path, w_prefix: float,
               w_suffix: float) -> LassoPlan:
    """Build the :class:`LassoPlan` value (original state numbers, transition points)."""
    names = space.nba.names
    trans: list[Transition] = []

    def scan(path: Path, part: Part) -> None:
        for i in range(len(path) - 1):
            (a, q), (b, q2) = path[i], path[i + 1]
            if a == b:
                continue
            pcs = space.pieces(a, b)
            if pcs is None:
                raise PlanningError("internal: plan segment collides")
            for k, s0, s1 in space.nba.run(pcs, q, q2):
                pc = pcs[k]
                t = pc.t1 if pc.t0 == pc.t1 else 0.5 * (pc.t0 + pc.t1)
                pt = (float(a[0] + t * (b[0] - a[0])), float(a[1] + t * (b[1] - a[1])))
                trans.append(Transition(part, i, pt, names[s0], names[s1],
                                        space.field.names(pc.letter)))

    scan(prefix, "prefix")
    scan(suffix, "suffix")
    return LassoPlan(
        tuple(Waypoint(x, names[q]) for x, q in prefix),
        tuple(Waypoint(x, names[q]) for x, q in suffix),
        tuple(trans), w_prefix, w_suffix)
