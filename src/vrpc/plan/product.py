"""The exact baseline: Dijkstra over the product of a fine roadmap with the automaton.

The roadmap's nodes are the places where optimal lassos bend or change label: the start, the
corners of the obstacles inflated by the robot's radius (plus a hair), the corners of every
labelled set (regions, discs of radius ``reach_m`` around the targets) and points along their
boundaries at ``resolution_m`` (all pushed a hair inside), and a sparser grid inside the labelled
sets. Every pair of these *critical* nodes that sees each other is an edge (a visibility graph);
the interior samples connect to their neighbours within a few grid steps. A product edge
``(u, q) → (v, q')`` exists where :meth:`~vrpc.plan.space.ProductSpace.move` allows it, weighted by
the segment's length.

The optimum over the roadmap: one Dijkstra from the start's product nodes gives every prefix cost;
one Dijkstra forward and one backward from each reachable accepting product node ``f`` give, for
every product node ``v``, the cheapest cycle ``v → f → v``; the lasso (prefix to ``v``, then that
cycle forever) minimising ``w_prefix · prefix + w_suffix · cycle`` wins. The loop need not start
at its accepting node. It is optimal over the
roadmap and (near-)optimal in the plane as ``resolution_m`` shrinks.
"""

from __future__ import annotations

import math
from collections.abc import Iterable
from dataclasses import dataclass

import numpy as np
import shapely
from scipy.sparse import csr_matrix
from scipy.sparse.csgraph import dijkstra
from shapely.geometry import Polygon
from shapely.geometry.base import BaseGeometry

from vrpc.errors import PlanningError
from vrpc.plan.compiled import bits
from vrpc.plan.lasso import LassoPlan
from vrpc.plan.polish import make_lasso
from vrpc.plan.space import ProductSpace, diagnose_infeasible
from vrpc.world.geometry import XY


@dataclass(frozen=True)
class Roadmap:
    """Roadmap nodes and undirected edges.

    Attributes:
        nodes: N×2 positions [m]; node 0 is the start.
        edges: E×2 node index pairs (i < j).
    """

    nodes: np.ndarray
    edges: np.ndarray


def _rings(g: BaseGeometry) -> list[np.ndarray]:
    out = []
    for p in getattr(g, "geoms", [g]):
        if isinstance(p, Polygon) and not p.is_empty:
            out.append(np.asarray(p.exterior.coords)[:-1])
            out.extend(np.asarray(r.coords)[:-1] for r in p.interiors)
    return out


def _along(ring: np.ndarray, step: float) -> np.ndarray:
    pts = []
    n = len(ring)
    for i in range(n):
        a, b = ring[i], ring[(i + 1) % n]
        k = max(1, math.ceil(float(np.linalg.norm(b - a)) / step))
        for j in range(k):
            pts.append(a + (b - a) * (j / k))
    return np.asarray(pts).reshape(-1, 2)


def build_roadmap(space: ProductSpace, start: XY, resolution_m: float) -> Roadmap:
    """The roadmap of the module docstring."""
    wm = space.field.labeling.map
    hair = 1e-4 * max(wm.size)
    critical: list[np.ndarray] = [np.array([start])]
    obst = space.checker.inflated
    if not obst.is_empty:
        r = space.checker.radius
        if r > 0:
            # a polygon circumscribing the round inflation: corners just outside it
            k = 4
            grown = shapely.union_all(wm.obstacles).buffer((r + 2 * hair) / math.cos(
                math.pi / (4 * k)), quad_segs=k)
        else:
            grown = shapely.union_all([g.buffer(2 * hair, join_style="mitre")
                                       for g in wm.obstacles])
        critical.extend(_rings(grown))
    interior: list[np.ndarray] = []
    labeling = space.field.labeling
    sets = [(space.field.prop_set(p), p in labeling.region_props) for p in space.field.props
            if not space.field.wild & space.field.bit[p]]
    for s, is_region in sets:
        if s.is_empty:  # a target with no instance: nothing to reach
            continue
        inner = s.buffer(-hair, join_style="mitre")
        for ring in _rings(inner):
            critical.append(_along(ring, resolution_m))
        # just outside the corners: where a loop may enter and leave a set
        if is_region:
            critical.extend(_rings(s.buffer(hair, join_style="mitre")))
        xmin, ymin, xmax, ymax = s.bounds
        step = 3 * resolution_m
        xs = np.arange(xmin + step / 2, xmax, step)
        ys = np.arange(ymin + step / 2, ymax, step)
        if len(xs) and len(ys):
            gx, gy = np.meshgrid(xs, ys)
            g = np.column_stack([gx.ravel(), gy.ravel()])
            g = g[shapely.contains_xy(s, g[:, 0], g[:, 1])]
            interior.append(g)
    crit = np.concatenate(critical)
    crit = crit[space.checker.points_free(crit) | (np.arange(len(crit)) == 0)]
    crit = crit[shapely.contains_xy(space.free, crit[:, 0], crit[:, 1])
                | (np.arange(len(crit)) == 0)]
    crit = _dedupe(crit, hair)
    inner_pts = np.concatenate(interior) if interior else np.zeros((0, 2))
    if len(inner_pts):
        inner_pts = inner_pts[space.checker.points_free(inner_pts)]
        inner_pts = inner_pts[shapely.contains_xy(space.free, inner_pts[:, 0], inner_pts[:, 1])]
    nodes = np.concatenate([crit, inner_pts])
    nc = len(crit)
    pairs = [(i, j) for i in range(nc) for j in range(i + 1, nc)]
    if len(inner_pts):
        from scipy.spatial import cKDTree

        tree = cKDTree(nodes)
        for i in range(nc, len(nodes)):
            for j in tree.query_ball_point(nodes[i], 4.5 * resolution_m):
                if j != i and (j < nc or j > i):
                    pairs.append((min(i, j), max(i, j)))
    pairs_arr = np.unique(np.asarray(pairs, dtype=int).reshape(-1, 2), axis=0)
    if len(pairs_arr) and not obst.is_empty:
        lines = shapely.linestrings(np.stack([nodes[pairs_arr[:, 0]], nodes[pairs_arr[:, 1]]],
                                             axis=1))
        shapely.prepare(obst)
        hit = shapely.intersects(obst, lines)
        pairs_arr = pairs_arr[~hit]
    return Roadmap(nodes, pairs_arr)


def _dedupe(pts: np.ndarray, tol: float) -> np.ndarray:
    keys = np.round(pts / max(tol, 1e-12)).astype(np.int64)
    _, idx = np.unique(keys, axis=0, return_index=True)
    idx = np.sort(idx)
    if 0 not in idx:
        idx = np.concatenate([[0], idx])
    return pts[idx]


@dataclass(frozen=True)
class ExactResult:
    """The exact baseline's answer.

    Attributes:
        plan: The optimal lasso over the roadmap.
        nodes: Roadmap nodes.
        edges: Roadmap edges.
        product_nodes: Size of the product graph.
    """

    plan: LassoPlan
    nodes: int
    edges: int
    product_nodes: int


def exact_lasso(
    space: ProductSpace,
    start_xy: XY,
    start_states: Iterable[int],
    w_prefix: float = 1.0,
    w_suffix: float = 1.0,
    resolution_m: float | None = None,
) -> ExactResult:
    """The optimal lasso over a fine roadmap × the automaton.

    Args:
        space: The product space.
        start_xy: Start position [m].
        start_states: Automaton states (compiled indices) after reading ``L(start_xy)``.
        w_prefix: Prefix weight.
        w_suffix: Suffix weight.
        resolution_m: Boundary sampling step [m] (default: 1/50 of the map's larger side).

    Raises:
        PlanningError: the product has no accepting lasso.
    """
    wm = space.field.labeling.map
    res = float(resolution_m or 0.015 * max(wm.size))
    start = (float(start_xy[0]), float(start_xy[1]))
    rm = build_roadmap(space, start, res)
    nq = space.nba.n
    xy = [(float(p[0]), float(p[1])) for p in rm.nodes]
    rows: list[int] = []
    cols: list[int] = []
    wts: list[float] = []
    for i, j in rm.edges:
        a, b = xy[i], xy[j]
        length = math.dist(a, b)
        if length <= 0:
            continue
        for u, v in ((i, j), (j, i)):
            pcs = space.pieces(xy[u], xy[v])
            if pcs is None:
                continue
            for q in range(nq):
                for q2 in bits(space.nba.move(pcs, q)):
                    rows.append(u * nq + q)
                    cols.append(v * nq + q2)
                    wts.append(length)
    npn = len(xy) * nq
    graph = csr_matrix((wts, (rows, cols)), shape=(npn, npn))
    graph.sum_duplicates()
    roots = [q for q in sorted(set(start_states))]
    if not roots:
        raise PlanningError("the automaton has no state to start in at the start position")
    d_pre, pred_pre = dijkstra(graph, indices=roots, return_predecessors=True)
    d_pre = np.atleast_2d(d_pre)
    pred_pre = np.atleast_2d(pred_pre)
    best_root = np.argmin(d_pre, axis=0)
    dmin = d_pre[best_root, np.arange(npn)]
    acc = np.array([(k % nq) in space.nba.accepting for k in range(npn)])
    cands = np.flatnonzero(acc & np.isfinite(dmin))
    if not len(cands):
        raise PlanningError(diagnose_infeasible(space, 0))
    # a lasso: prefix to any product node v, then a cycle v -> f -> v through an accepting f
    gt = graph.T.tocsr()
    d_from, pred_from = dijkstra(graph, indices=cands, return_predecessors=True)
    d_to, pred_to = dijkstra(gt, indices=cands, return_predecessors=True)
    d_from, d_to = np.atleast_2d(d_from), np.atleast_2d(d_to)
    pred_from, pred_to = np.atleast_2d(pred_from), np.atleast_2d(pred_to)
    cyc = d_from + d_to
    self_cycle = np.full(len(cands), np.inf)
    for k, c in enumerate(cands):
        lo, hi = gt.indptr[c], gt.indptr[c + 1]
        preds = gt.indices[lo:hi]
        if len(preds):
            self_cycle[k] = float(np.min(d_from[k, preds] + gt.data[lo:hi]))
        v, q = divmod(int(c), nq)
        if (space.nba.loops(space.field.letter(*xy[v])) >> q) & 1:
            self_cycle[k] = 0.0
        cyc[k, c] = self_cycle[k]
    total = w_prefix * dmin[None, :] + w_suffix * cyc
    if not np.isfinite(total).any():
        raise PlanningError(diagnose_infeasible(space, 0))
    flat = int(np.argmin(total))
    kbest, vbest = divmod(flat, total.shape[1])
    cbest = int(cands[kbest])
    # prefix path root -> vbest
    r = int(best_root[vbest])
    chain = [vbest]
    while chain[-1] != roots[r]:
        p = int(pred_pre[r, chain[-1]])
        if p < 0:
            break
        chain.append(p)
    chain.reverse()
    prefix = [(xy[k // nq], k % nq) for k in chain]
    if vbest == cbest:
        if self_cycle[kbest] == 0.0:
            suffix = [prefix[-1], prefix[-1]]
        else:
            lo, hi = gt.indptr[cbest], gt.indptr[cbest + 1]
            preds = gt.indices[lo:hi]
            pbest = int(preds[int(np.argmin(d_from[kbest, preds] + gt.data[lo:hi]))])
            back = [pbest]
            while back[-1] != cbest:
                back.append(int(pred_from[kbest, back[-1]]))
            back.reverse()
            suffix = [(xy[k // nq], k % nq) for k in [*back, cbest]]
    else:
        to_f = [vbest]  # vbest -> f, following the reverse tree
        while to_f[-1] != cbest:
            to_f.append(int(pred_to[kbest, to_f[-1]]))
        from_f = [vbest]  # f -> vbest, following the forward tree backwards
        while from_f[-1] != cbest:
            from_f.append(int(pred_from[kbest, from_f[-1]]))
        from_f.reverse()
        suffix = [(xy[k // nq], k % nq) for k in [*to_f, *from_f[1:]]]
    plan = make_lasso(space, prefix, suffix, w_prefix, w_suffix)
    return ExactResult(plan, len(xy), len(rm.edges), npn)
