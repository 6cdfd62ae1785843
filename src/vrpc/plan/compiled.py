"""The Büchi automaton compiled for planning: guards as bit-mask cubes, pruned to the workspace.

:class:`CompiledBuchi` re-indexes the automaton's states ``0..n-1``, turns every guard into cubes
of (positive, negative) proposition masks over the :class:`~vrpc.plan.labels.LabelField`'s bits,
drops the cubes that no reachable free point satisfies, and reads sequences of
:class:`~vrpc.plan.labels.Piece` (the legal-read rule of a product move, see
:mod:`vrpc.plan.space`). :func:`bits` lists the states of a state bit set.
"""

from __future__ import annotations

from collections.abc import Iterable, Sequence
from dataclasses import dataclass

from shapely.geometry.base import BaseGeometry

from vrpc.errors import PlanningError
from vrpc.ltl import Buchi
from vrpc.ltl.graph import on_cycle, steps_to
from vrpc.plan.labels import LabelField, Piece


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
