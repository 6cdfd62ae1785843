"""The product space of the workspace with a Büchi automaton: letters, guards and the edge rule.

This module is shared by the sampling planner (:mod:`vrpc.plan.tlrrt`), the exact roadmap baseline
(:mod:`vrpc.plan.product`) and the online layer. It turns the labelling function into bit masks
(one bit per proposition), compiles the automaton's guards into mask pairs, prunes transitions that
no free point of the workspace can enable, and decides which product moves a straight segment
allows.

**Product semantics.** A product node ``(x, q)`` means: the robot is at ``x`` and the automaton is
in ``q`` *after* reading the letter ``L(x)``. The start reads ``L(x0)`` from an initial state. A
straight
segment from ``x`` to ``x'`` is cut exactly (segment/polygon and segment/circle intersections) into
pieces of constant label: open intervals and the crossing points between them, then the end point
``x'``. A walker that samples the path every ``h <= min_piece_m`` (each vertex once) reads every
interval at least ``min_piece_m`` long one or more times, the shorter intervals and the crossing
points zero or more times, and the end point once. The move ``(x, q) → (x', q')`` is allowed when
``q'`` is reachable *whatever* such a walker reads: after an interval the state must self-loop on
it (it may be read again), and the alternatives opened by skippable pieces are all followed. So a
lasso made of allowed moves is accepted on the word of labels sampled along it at any step below
``min_piece_m``.

Targets whose class has no instance the robot knows of are handled optimistically: a *wildcard*
proposition may be taken true or false wherever a guard needs it (see :class:`LabelField`).
"""

from __future__ import annotations

import math
from collections.abc import Iterable, Mapping, Sequence
from dataclasses import dataclass

import numpy as np
import shapely
from numpy.typing import NDArray
from shapely.geometry import Point, Polygon
from shapely.geometry.base import BaseGeometry
from shapely.ops import polylabel

from vrpc.errors import PlanningError
from vrpc.ltl import Buchi
from vrpc.ltl.graph import on_cycle, steps_to
from vrpc.world.geometry import XY, CollisionChecker
from vrpc.world.knowledge import ObjectBelief
from vrpc.world.labeling import Labeling

_DISC_SEGMENTS = 24


# --------------------------------------------------------------------------- labels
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


# --------------------------------------------------------------------------- automaton
@dataclass(frozen=True)
class _Cube:
    pos: int
    neg: int


class CompiledBuchi:
    """A Büchi automaton with guards as bit masks, pruned to what the workspace can enable.

    States are re-indexed ``0..n-1`` (``names[i]`` is the original state). A cube is kept only when
    some free point reachable from the start satisfies it (its positive propositions' sets
    intersect, minus its negative ones, within the start's free component); wildcard propositions
    are satisfiable anywhere.

    Args:
        buchi: The automaton (already pruned with the labelling's exclusion groups).
        field: The label field (proposition bits and sets).
        free: The free space the robot can reach (the start's component).
    """

    def __init__(self, buchi: Buchi, field: LabelField, free: BaseGeometry) -> None:
        self.field = field
        self.names: tuple[int, ...] = tuple(buchi.states)
        index = {s: i for i, s in enumerate(self.names)}
        self.n = len(self.names)
        self.initial = frozenset(index[s] for s in buchi.initial)
        self.accepting_all = frozenset(index[s] for s in buchi.accepting)
        self.free = free
        self._set_cache: dict[tuple[int, int], BaseGeometry] = {}
        # edges[q] = list of (q', cubes)
        self.edges: list[list[tuple[int, tuple[_Cube, ...]]]] = [[] for _ in range(self.n)]
        self.cube_sets: dict[tuple[int, int], list[tuple[_Cube, BaseGeometry]]] = {}
        for s in buchi.states:
            q = index[s]
            merged: dict[int, list[_Cube]] = {}
            for guard, s2 in buchi.edges.get(s, ()):
                for cube in guard.cubes:
                    if not (cube.pos | cube.neg) <= set(field.bit):
                        missing = sorted((cube.pos | cube.neg) - set(field.bit))
                        raise PlanningError(f"automaton proposition(s) {missing} are not labelled")
                    pos = sum(field.bit[p] for p in cube.pos)
                    neg = sum(field.bit[p] for p in cube.neg)
                    if pos & neg:
                        continue
                    merged.setdefault(index[s2], []).append(_Cube(pos, neg))
            for q2, cubes in merged.items():
                kept = []
                for c in cubes:
                    area = self.cube_set(c)
                    if not area.is_empty:
                        kept.append(c)
                        self.cube_sets.setdefault((q, q2), []).append((c, area))
                if kept:
                    self.edges[q].append((q2, tuple(kept)))
        self._succ: dict[tuple[int, int], int] = {}
        self._step_cache: dict[tuple[int, int, bool], int] = {}
        self._loop: dict[int, int] = {}
        self.all_states = (1 << self.n) - 1
        # feasible accepting states: on a cycle of the feasible transition graph
        self.graph = [sorted({q2 for q2, _ in self.edges[q]}) for q in range(self.n)]
        succ = dict(enumerate(self.graph))
        self.accepting = frozenset(f for f in self.accepting_all if on_cycle(succ, f))

    def cube_set(self, c: _Cube) -> BaseGeometry:
        """Free points satisfying a cube (wildcards count as satisfiable)."""
        key = (c.pos, c.neg)
        if key in self._set_cache:
            return self._set_cache[key]
        area: BaseGeometry = self.free
        for p, b in self.field.bit.items():
            if c.pos & b and not (self.field.wild & b):
                area = area.intersection(self.field.prop_set(p))
                if area.is_empty:
                    break
        if not area.is_empty:
            for p, b in self.field.bit.items():
                if c.neg & b and not (self.field.wild & b):
                    area = area.difference(self.field.prop_set(p))
        self._set_cache[key] = area
        return area

    # -- letters
    def succ(self, q: int, letter: int) -> int:
        """Bit set of the successors of ``q`` on ``letter`` (wildcards optimistic)."""
        key = (q, letter)
        r = self._succ.get(key)
        if r is None:
            r = 0
            avail = letter | self.field.wild
            for q2, cubes in self.edges[q]:
                for c in cubes:
                    if (c.pos & ~avail) == 0 and (c.neg & letter) == 0:
                        r |= 1 << q2
                        break
            self._succ[key] = r
        return r

    def loops(self, letter: int) -> int:
        """Bit set of the states that may stay where they are on ``letter``."""
        r = self._loop.get(letter)
        if r is None:
            r = 0
            for q in range(self.n):
                if (self.succ(q, letter) >> q) & 1:
                    r |= 1 << q
            self._loop[letter] = r
        return r

    def initial_states(self, letter: int) -> int:
        """States after reading the first letter."""
        r = 0
        for q in self.initial:
            r |= self.succ(q, letter)
        return r

    def _step(self, states: int, letter: int, interval: bool) -> int:
        key = (states, letter, interval)
        r = self._step_cache.get(key)
        if r is None:
            r = 0
            for q in bits(states):
                r |= self.succ(q, letter)
            if interval:
                r &= self.loops(letter)
            self._step_cache[key] = r
        return r

    def move(self, pieces: Sequence[Piece], q: int) -> int:
        """Bit set of the states ``q'`` such that ``(x, q) → (x', q')`` reads ``pieces`` legally.

        A kept interval is read one or more times (so the state it leads to must self-loop on
        it), a skippable piece zero or more times, the end point exactly once; ``q'`` must be
        reachable whatever a walker reads. The alternatives that skippable pieces open are
        tracked as a small family of state sets (more than 16 distinct ones: refused).
        """
        fam = {1 << q}
        for pc in pieces[:-1]:
            interval = pc.t1 > pc.t0
            if pc.optional:
                nxt = set(fam)
                for st in fam:
                    nxt.add(self._step(st, pc.letter, interval))
            else:
                nxt = {self._step(st, pc.letter, interval) for st in fam}
            if 0 in nxt or len(nxt) > 16:
                return 0
            fam = nxt
        out = self.all_states
        last = pieces[-1].letter
        for st in fam:
            out &= self._step(st, last, False)
        return out

    def run(self, pieces: Sequence[Piece], q: int, q2: int) -> list[tuple[int, int, int]]:
        """A run of ``q → q2`` reading every piece once.

        Returns:
            ``[(piece index, state, next state)]`` for the pieces where the state changes.
        """
        sets = [1 << q]
        for i, pc in enumerate(pieces):
            interval = pc.t1 > pc.t0 and i < len(pieces) - 1
            sets.append(self._step(sets[-1], pc.letter, interval))
        if not (sets[-1] >> q2) & 1:
            raise PlanningError("internal: move not allowed by the pieces")
        states = [q2]
        for i in range(len(pieces) - 1, -1, -1):
            cur = states[-1]
            pc = pieces[i]
            for s0 in bits(sets[i]):
                if (self.succ(s0, pc.letter) >> cur) & 1:
                    states.append(s0)
                    break
        states.reverse()
        return [(i, states[i], states[i + 1]) for i in range(len(pieces))
                if states[i] != states[i + 1]]

    def distances_to(self, targets: Iterable[int]) -> list[float]:
        """Fewest feasible transitions from each state to any of ``targets`` (inf: never).

        A target counts as reached only by a transition (so a target's own distance is the
        length of its shortest cycle).
        """
        steps = steps_to(dict(enumerate(self.graph)), targets)
        return [steps[q] for q in range(self.n)]


def bits(mask: int) -> list[int]:
    """The indices of the set bits of ``mask``."""
    out = []
    i = 0
    while mask:
        if mask & 1:
            out.append(i)
        mask >>= 1
        i += 1
    return out


# --------------------------------------------------------------------------- the space
@dataclass
class ProductSpace:
    """Everything a planner needs: collision checker, labels, the compiled automaton.

    Build it with :func:`build_space`.

    Attributes:
        checker: Collision checker for the robot's radius.
        field: Label field.
        nba: Compiled, pruned automaton.
        free: The start's free component.
        min_piece_m: Shortest label piece that may carry a transition [m].
    """

    checker: CollisionChecker
    field: LabelField
    nba: CompiledBuchi
    free: BaseGeometry
    min_piece_m: float

    def __post_init__(self) -> None:
        self._seg: dict[tuple[XY, XY], tuple[Piece, ...] | None] = {}

    def pieces(self, a: XY, b: XY) -> tuple[Piece, ...] | None:
        """The pieces of the move a→b, or ``None`` when it collides (cached)."""
        key = (a, b)
        if key in self._seg:
            return self._seg[key]
        if not self.checker.segment_free(a, b):
            self._seg[key] = None
            self._seg[(b, a)] = None
            return None
        fwd, rev = both_ways(self.field, a, b, self.min_piece_m)
        self._seg[key] = fwd
        self._seg[(b, a)] = rev
        return fwd

    def move(self, a: XY, q: int, b: XY) -> int:
        """Bit set of states reachable by the move ``(a, q) → (b, ·)`` (0 when it collides)."""
        pcs = self.pieces(a, b)
        if pcs is None:
            return 0
        return self.nba.move(pcs, q)


def free_component(checker: CollisionChecker, start: XY) -> BaseGeometry:
    """The connected component of the free space that holds ``start``.

    Raises:
        PlanningError: the start is inside an obstacle (or closer than the radius to one).
    """
    if not checker.point_free(*start):
        raise PlanningError(
            f"start ({start[0]:g}, {start[1]:g}) is inside an obstacle (or closer than the "
            f"robot radius {checker.radius:g} m to one)")
    free = checker.free
    p = Point(start)
    geoms = list(getattr(free, "geoms", [free]))
    for g in geoms:
        if g.covers(p):
            return g
    return min(geoms, key=lambda g: g.distance(p))


def representative_point(area: BaseGeometry) -> XY:
    """A point deep inside ``area`` (the pole of inaccessibility of its largest part)."""
    geoms = [g for g in getattr(area, "geoms", [area]) if isinstance(g, Polygon)]
    if not geoms:
        c = area.representative_point()
        return (float(c.x), float(c.y))
    big = max(geoms, key=lambda g: g.area)
    scale = math.sqrt(max(big.area, 1e-12))
    c = polylabel(big, tolerance=scale * 0.01)
    return (float(c.x), float(c.y))


def planning_beliefs(
    labeling: Labeling, beliefs: Iterable[ObjectBelief], free: BaseGeometry
) -> tuple[list[ObjectBelief], list[str]]:
    """Beliefs to plan with and the wildcard propositions.

    A constrained target with no admissible instance gets one *virtual* instance per allowed
    region, at a point deep inside the region's reachable free part (id
    ``virtual:<class>@<region>``). An unconstrained target whose class has no instance at all is a
    wildcard (the online layer will search for it).

    Raises:
        PlanningError: an allowed region of a constrained target has no reachable free point.
    """
    out = list(beliefs)
    wild: list[str] = []
    for prop in sorted(labeling.targets):
        t = labeling.targets[prop]
        if labeling.instances(prop, out):
            continue
        if not t.regions:
            wild.append(prop)
            continue
        added = False
        for r in t.regions:
            area = labeling.map.regions[r].intersection(free)
            if area.is_empty or area.area <= 0:
                continue
            x, y = representative_point(area)
            out.append(ObjectBelief(f"virtual:{t.cls}@{r}", t.cls, (x, y), "prior", False))
            added = True
        if not added:
            raise PlanningError(f"{t.text}: none of its regions ({', '.join(t.regions)}) can be "
                                "reached from the start")
    return out, wild


def is_virtual(belief_id: str) -> bool:
    """Whether a belief id names a virtual (optimistic) placement."""
    return belief_id.startswith("virtual:")


def build_space(
    labeling: Labeling,
    buchi: Buchi,
    checker: CollisionChecker,
    start_xy: XY,
    beliefs: Iterable[ObjectBelief],
    min_piece_m: float | None = None,
) -> tuple[ProductSpace, list[ObjectBelief]]:
    """Build the product space for planning from ``start_xy`` with these beliefs.

    Args:
        labeling: The labelling function of the task.
        buchi: The task's automaton (any pruning already applied).
        checker: Collision checker for the robot's radius.
        start_xy: Where the robot is [m].
        beliefs: Object beliefs (prior and seen).
        min_piece_m: Shortest label piece that may carry a transition [m] (default: 1/1000 of
            the map's larger side).

    Returns:
        The space and the beliefs it plans with (including virtual placements).

    Raises:
        PlanningError: the start is not free, or a region target cannot be reached.
    """
    free = free_component(checker, start_xy)
    plan_beliefs, wild = planning_beliefs(labeling, beliefs, free)
    field = LabelField(labeling, plan_beliefs, wild)
    nba = CompiledBuchi(buchi, field, free)
    if min_piece_m is None:
        min_piece_m = 1e-3 * max(labeling.map.size)
    return ProductSpace(checker, field, nba, free, float(min_piece_m)), plan_beliefs


def diagnose_infeasible(space: ProductSpace, start_letter: int) -> str:
    """A sentence saying why no accepting lasso exists (which propositions cannot be reached)."""
    field = space.field
    missing = []
    for p in field.props:
        if field.wild & field.bit[p]:
            continue
        s = field.prop_set(p)
        if s.is_empty or s.intersection(space.free).is_empty:
            text = field.labeling.targets[p].text if p in field.labeling.targets else p
            missing.append(text)
    if missing:
        return ("cannot be reached from the start (walls or obstacles leave no way, or no "
                "known instance): " + ", ".join(missing))
    return "the task cannot be satisfied in this map (no accepting lasso in the product)"


def labels_mapping(field: LabelField, letter: int) -> Mapping[str, bool]:
    """A letter as a name → truth mapping (for display)."""
    return {p: bool(letter & b) for p, b in field.bit.items()}
