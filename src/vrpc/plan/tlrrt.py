"""TL-RRT*: sampling-based optimal lasso planning over the product of the workspace and an NBA.

After Luo, Kantaros and Zavlanos, "An abstraction-free method for multirobot temporal logic
optimal control synthesis", IEEE T-RO 2021 (single robot). A *prefix* tree grows in the product
space from the start until it holds nodes with accepting automaton states; from every such
accepting node (a *goal*; nearby goals of one state are pooled) a *suffix* tree grows back to the
same product node. Both trees are RRT* trees: sampling biased toward the sets that enable the
automaton transitions that bring the tree closer to its target (fewest transitions over the pruned
automaton), steering by at most ``step_m``, choosing the cheapest parent within the shrinking
near-radius and rewiring neighbours through the new node. Neighbours are found with uniform grid
hashes (one for all points, one per automaton state); the trees and hashes are
:mod:`vrpc.plan.tree`.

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
cost ``w_prefix · prefix_length + w_suffix · suffix_length`` (:mod:`vrpc.plan.polish`).
"""

from __future__ import annotations

import itertools
import math
import time
from collections.abc import Iterable, Sequence
from dataclasses import dataclass
from typing import Any

import numpy as np
import shapely
from shapely.geometry.base import BaseGeometry

from vrpc.errors import PlanningError
from vrpc.navigate.grid import FreeGrid, GeodesicField
from vrpc.plan.compiled import bits
from vrpc.plan.lasso import LassoPlan
from vrpc.plan.polish import Path, make_lasso, path_length, polish
from vrpc.plan.space import ProductSpace, diagnose_infeasible
from vrpc.plan.tree import ProductTree, Suffix
from vrpc.world.geometry import XY


@dataclass(frozen=True)
class TLRRTParams:
    """Tuning of TL-RRT*.

    Attributes:
        step_m: Steering step η [m] (``None``: a quarter of the map's smaller side).
        bias: Probability of a biased sample (toward the next automaton transition's set).
        max_goals: Most suffix trees (accepting product nodes pooled within ``step_m / 2``).
        max_iters: Hard limit of sampling iterations over all trees.
        first_iters: In first-solution mode, iterations after which the search gives up (a
            count, so that a plan does not depend on the machine's load; the caller
            :func:`~vrpc.plan.preplan.plan_from` then asks the exact roadmap).
        max_time_s: Hard limit of wall time, a safety net only [s].
        gamma: Scale of the RRT* near-radius ``γ·sqrt(log n / n)`` relative to the theoretical
            ``2·sqrt(1.5·area/π)``.
        polish: Whether to shortcut and slide the final lasso.
        pool_size: Points per enabling set to draw biased samples from.
    """

    step_m: float | None = None
    bias: float = 0.8
    max_goals: int = 8
    max_iters: int = 200_000
    first_iters: int = 12_000
    max_time_s: float = 600.0
    gamma: float = 1.2
    polish: bool = True
    pool_size: int = 256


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
        self.prefix = ProductTree(self.step)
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
        self.suffixes: list[Suffix] = []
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

    def _biased(self, tree: ProductTree, dist: Sequence[float], target_q: int | None,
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
    def _extend(self, tree: ProductTree, dist: Sequence[float], target_q: int | None = None,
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
        tree = ProductTree(self.step)
        tree.add(xy, q, -1, 0.0)
        s = Suffix(goal, tree, xy, q, self.nba.distances_to([q]))
        # standing still forever at the goal is a (zero-length) loop when q self-loops there
        if (self.nba.loops(self.space.field.letter(*xy)) >> q) & 1:
            s.closers[0] = 0.0
        self.suffixes.append(s)

    def _grow_suffix(self, s: Suffix) -> None:
        for m in self._extend(s.tree, s.dist, s.root_q, s.root_xy):
            pcs_states = self.space.move(s.tree.xy[m], s.tree.q[m], s.root_xy)
            if (pcs_states >> s.root_q) & 1:
                s.closers[m] = math.dist(s.tree.xy[m], s.root_xy)
        s.iters += 1
        self.iterations += 1

    def _best(self) -> tuple[float, Suffix, int] | None:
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
        limit = self.params.max_iters if budget_s is not None else min(
            self.params.max_iters, self.params.first_iters)
        while self.iterations < limit:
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
        return self.w_prefix * path_length(pre) + self.w_suffix * path_length(suf)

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
                if self.w_prefix * c + self.w_suffix * path_length(suf) >= best[0]:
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
