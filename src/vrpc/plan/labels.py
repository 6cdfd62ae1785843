"""The labelling function as bit masks, and the exact cut of a segment into pieces of one label.

A letter is a bit mask over the task's propositions (bit ``i`` is ``props[i]``). :class:`LabelField`
evaluates letters at many points at once and finds, exactly (segment/polygon and segment/circle
intersections), where a straight segment crosses a label boundary. :func:`segment_pieces` and
:func:`both_ways` turn those crossings into the :class:`Piece` sequence a walker along the segment
reads: open intervals of constant label and the crossing points between them, then the end point.
Intervals shorter than ``min_piece_m`` and the crossing points are *optional* (a walker sampling
the path may skip them). How the automaton reads pieces is :mod:`vrpc.plan.compiled`; the move
rule built on both is :mod:`vrpc.plan.space`.

Targets whose class has no instance the robot knows of are handled optimistically: a *wildcard*
proposition may be taken true or false wherever a guard needs it (see :class:`LabelField`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry

from vrpc.errors import PlanningError
from vrpc.world.geometry import XY
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.labeling import Labeling

_DISC_SEGMENTS = 24


class LabelField:
    """The labelling function as bit masks, vectorised over points and exact along segments.

    Args:
        labeling: The task's labelling (regions and targets).
        beliefs: The object beliefs to plan with (prior map objects, virtual placements).
        wildcards: Target propositions treated optimistically (true or false at will).

    Attributes:
        props: Proposition names; bit ``i`` of a letter is ``props[i]``.
        bit: Proposition name → bit mask.
        wild: Mask of the wildcard propositions.
    """

    def __init__(
        self,
        labeling: Labeling,
        beliefs: Iterable[ObjectBelief],
        wildcards: Iterable[str] = (),
    ) -> None:
        self.labeling = labeling
        self.props: tuple[str, ...] = labeling.props
        if len(self.props) > 62:
            raise PlanningError(f"too many propositions ({len(self.props)}; at most 62)")
        self.bit: dict[str, int] = {p: 1 << i for i, p in enumerate(self.props)}
        self.reach = float(labeling.reach_m)
        wm = labeling.map
        blist = list(beliefs)
        self.wild = 0
        for w in wildcards:
            self.wild |= self.bit[w]
        # region propositions: polygons and their edges
        self._reg_bits = np.array([self.bit[p] for p in labeling.region_props], dtype=np.int64)
        self._reg_polys = np.array([wm.regions[p] for p in labeling.region_props], dtype=object)
        if len(self._reg_polys):
            shapely.prepare(self._reg_polys)
        ea, eb = [], []
        for p in labeling.region_props:
            poly = wm.regions[p]
            rings = [poly.exterior, *poly.interiors]
            for ring in rings:
                c = np.asarray(ring.coords)
                ea.append(c[:-1])
                eb.append(c[1:])
        self._ea = np.concatenate(ea) if ea else np.zeros((0, 2))
        self._eb = np.concatenate(eb) if eb else np.zeros((0, 2))
        # target propositions: discs of radius reach around admissible instances
        centers, cbits = [], []
        self.instances: dict[str, list[ObjectBelief]] = {}
        for prop in sorted(labeling.targets):
            inst = labeling.instances(prop, blist)
            self.instances[prop] = inst
            for b in inst:
                centers.append(b.position)
                cbits.append(self.bit[prop])
        self._centers = np.asarray(centers, dtype=float).reshape(-1, 2)
        self._cbits = np.asarray(cbits, dtype=np.int64)

    # -- sets
    def prop_set(self, prop: str) -> BaseGeometry:
        """The closed set of points where ``prop`` holds (discs as inscribed polygons)."""
        if prop in self.labeling.targets:
            discs = [Point(b.position).buffer(self.reach, quad_segs=_DISC_SEGMENTS)
                     for b in self.instances.get(prop, [])]
            return shapely.union_all(discs) if discs else Polygon()
        return self.labeling.map.regions[prop]

    # -- letters
    def letters(self, xy: NDArray[np.float64]) -> NDArray[np.int64]:
        """The letter (bit mask of true propositions) at each of N points (N×2) [m]."""
        pts = np.asarray(xy, dtype=float).reshape(-1, 2)
        out = np.zeros(len(pts), dtype=np.int64)
        if len(self._reg_polys):
            inside = shapely.intersects_xy(self._reg_polys[:, None], pts[None, :, 0],
                                           pts[None, :, 1])
            out |= np.bitwise_or.reduce(np.where(inside, self._reg_bits[:, None], 0), axis=0)
        if len(self._centers):
            d2 = ((pts[None, :, :] - self._centers[:, None, :]) ** 2).sum(axis=2)
            near = np.sqrt(d2) <= self.reach
            out |= np.bitwise_or.reduce(np.where(near, self._cbits[:, None], 0), axis=0)
        return out

    def letter(self, x: float, y: float) -> int:
        """The letter at one point."""
        return int(self.letters(np.array([[x, y]]))[0])

    def names(self, letter: int) -> frozenset[str]:
        """The proposition names of a letter."""
        return frozenset(p for p, b in self.bit.items() if letter & b)

    def crossings(self, a: XY, b: XY) -> NDArray[np.float64]:
        """Sorted parameters ``t`` in (0, 1) where the segment a→b crosses a label boundary."""
        p = np.asarray(a, dtype=float)
        d = np.asarray(b, dtype=float) - p
        ts: list[NDArray[np.float64]] = []
        if len(self._ea):
            e = self._eb - self._ea
            den = d[0] * e[:, 1] - d[1] * e[:, 0]
            ok = np.abs(den) > 1e-15
            w = self._ea - p
            with np.errstate(divide="ignore", invalid="ignore"):
                t = (w[:, 0] * e[:, 1] - w[:, 1] * e[:, 0]) / den
                s = (w[:, 0] * d[1] - w[:, 1] * d[0]) / den
            hit = ok & (t > 0) & (t < 1) & (s >= -1e-12) & (s <= 1 + 1e-12)
            ts.append(t[hit])
        if len(self._centers):
            f = p - self._centers
            qa = float(d @ d)
            if qa > 0:
                qb = 2.0 * (f @ d)
                qc = (f * f).sum(axis=1) - self.reach**2
                disc = qb * qb - 4 * qa * qc
                okc = disc > 0
                sq = np.sqrt(np.where(okc, disc, 0.0))
                for t in ((-qb - sq) / (2 * qa), (-qb + sq) / (2 * qa)):
                    ts.append(t[okc & (t > 0) & (t < 1)])
        if not ts:
            return np.zeros(0)
        allt = np.concatenate(ts)
        if len(allt) > 1:
            allt = np.sort(allt)
            allt = allt[np.concatenate([[True], np.diff(allt) > 1e-12])]
        return allt


@dataclass(frozen=True)
class Piece:
    """A piece of constant label along a segment.

    Attributes:
        letter: Bit mask of the true propositions.
        t0: Start parameter in [0, 1].
        t1: End parameter (``t0`` for a point).
        optional: Whether a walker sampling the path may skip it (crossing points, short pieces).
    """

    letter: int
    t0: float
    t1: float
    optional: bool


def segment_pieces(field: LabelField, a: XY, b: XY, min_piece_m: float) -> tuple[Piece, ...]:
    """The pieces read when moving from ``a`` to ``b``, the end point last (``a`` not included).

    Consecutive pieces with the same letter are merged (a skippable piece merged into a kept one
    is kept).
    """
    return both_ways(field, a, b, min_piece_m)[0]


def both_ways(field: LabelField, a: XY, b: XY,
              min_piece_m: float) -> tuple[tuple[Piece, ...], tuple[Piece, ...]]:
    """The pieces of the moves a→b and b→a (one exact cut of the segment serves both)."""
    length = math.dist(a, b)
    ts = field.crossings(a, b)
    bounds = np.concatenate([[0.0], ts, [1.0]])
    mids = 0.5 * (bounds[:-1] + bounds[1:])
    # sample order: start, mid0, cross1, mid1, cross2, ..., mid_r, end
    params = np.empty(2 * len(mids) + 1)
    params[0] = 0.0
    params[1::2] = mids
    params[2:-1:2] = ts
    params[-1] = 1.0
    ax, ay = a
    pts = np.column_stack([ax + params * (b[0] - ax), ay + params * (b[1] - ay)])
    lets = field.letters(pts).tolist()
    inner: list[Piece] = []
    for i in range(1, len(params) - 1):
        if i % 2 == 1:
            j = i // 2
            t0, t1 = float(bounds[j]), float(bounds[j + 1])
            inner.append(Piece(lets[i], t0, t1, (t1 - t0) * length < min_piece_m))
        else:
            t = float(params[i])
            inner.append(Piece(lets[i], t, t, True))
    fwd = (*_merge(inner, length, min_piece_m), Piece(lets[-1], 1.0, 1.0, False))
    rev_inner = [Piece(p.letter, 1.0 - p.t1, 1.0 - p.t0, p.optional) for p in reversed(inner)]
    rev = (*_merge(rev_inner, length, min_piece_m), Piece(lets[0], 1.0, 1.0, False))
    return fwd, rev


def _merge(raw: Sequence[Piece], length: float, min_piece_m: float) -> tuple[Piece, ...]:
    merged: list[Piece] = []
    for pc in raw:
        if merged and merged[-1].letter == pc.letter:
            last = merged[-1]
            t1 = max(last.t1, pc.t1)
            merged[-1] = Piece(pc.letter, last.t0, t1, last.optional and pc.optional
                               and (t1 - last.t0) * length < min_piece_m)
        else:
            merged.append(pc)
    return tuple(merged)
