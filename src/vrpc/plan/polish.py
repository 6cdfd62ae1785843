"""Product paths of a lasso: their length, polishing, and the :class:`LassoPlan` built from them.

A product path is ``[(xy, compiled state), ...]`` where each consecutive pair is a move that
:meth:`~vrpc.plan.space.ProductSpace.move` allows. :func:`polish` shortcuts (skips waypoints when
the direct move is allowed with the same states) and slides waypoints (toward the straight line
between their neighbours, and the shared accepting waypoint of prefix and loop) while every move
stays allowed, so the lasso stays a valid product path and its cost only drops.
:func:`make_lasso` turns a prefix and a loop into the :class:`~vrpc.plan.lasso.LassoPlan` value
(original state numbers, the points where the automaton changes state).
"""

from __future__ import annotations

import itertools
import math

import numpy as np

from vrpc.errors import PlanningError
from vrpc.plan.lasso import LassoPlan, Part, Transition, Waypoint
from vrpc.plan.space import ProductSpace
from vrpc.world.geometry import XY

Path = list[tuple[XY, int]]
"""A product path: ``[(xy, compiled state), ...]``."""


def path_length(path: Path) -> float:
    """The Euclidean length of a product path's polyline [m]."""
    return sum(math.dist(a[0], b[0]) for a, b in itertools.pairwise(path))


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
