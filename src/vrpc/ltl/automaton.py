"""State-based Büchi automata with cube guards.

A run reads letter ``i`` on its ``i``-th edge: from an initial state ``q0``, ``q0 --L(x0)--> q1
--L(x1)--> ...``; it is accepting when it visits an accepting state infinitely often (the product
rule of the paper's Definition 4).
"""

from __future__ import annotations

from collections.abc import Iterable, Mapping, Sequence
from collections.abc import Set as AbstractSet
from dataclasses import dataclass
from types import MappingProxyType

from vrpc.errors import SpecError
from vrpc.ltl.guard import Cube, Guard
from vrpc.ltl.reduce import MAX_LETTER_APS, LetterAut, Letters, reduce, sccs


@dataclass(frozen=True, eq=False)
class Buchi:
    """A nondeterministic Büchi automaton with state-based acceptance.

    Attributes:
        aps: The atomic propositions, in HOA order.
        states: The state numbers.
        initial: Initial states.
        accepting: Accepting states.
        edges: ``edges[q]`` is ``((guard, successor), ...)``.
    """

    aps: tuple[str, ...]
    states: tuple[int, ...]
    initial: frozenset[int]
    accepting: frozenset[int]
    edges: Mapping[int, tuple[tuple[Guard, int], ...]]

    # ------------------------------------------------------------------ queries
    def successors(self, q: int, letter: AbstractSet[str]) -> frozenset[int]:
        """The states reached from ``q`` by reading ``letter`` (the set of true propositions)."""
        return frozenset(t for g, t in self.edges.get(q, ()) if g.holds(letter))

    def accepts(
        self, prefix: Sequence[AbstractSet[str]], cycle: Sequence[AbstractSet[str]]
    ) -> bool:
        """Whether the automaton accepts the lasso word ``prefix · cycle^ω``.

        Raises:
            SpecError: If ``cycle`` is empty.
        """
        if not cycle:
            raise SpecError("a lasso word needs a non-empty cycle")
        word = [frozenset(x) for x in prefix] + [frozenset(x) for x in cycle]
        n, loop = len(word), len(prefix)
        ids: dict[tuple[int, int], int] = {}
        nodes: list[tuple[int, int]] = []
        succ: list[list[int]] = []
        for q in sorted(self.initial):
            ids[(q, 0)] = len(nodes)
            nodes.append((q, 0))
        k = 0
        while k < len(nodes):
            q, i = nodes[k]
            j = i + 1 if i + 1 < n else loop
            out = []
            for t in self.successors(q, word[i]):
                key = (t, j)
                m = ids.get(key)
                if m is None:
                    m = ids[key] = len(nodes)
                    nodes.append(key)
                out.append(m)
            succ.append(out)
            k += 1
        comp = sccs(len(nodes), succ)
        return any(
            nodes[v][0] in self.accepting and any(comp[w] == comp[v] for w in succ[v])
            for v in range(len(nodes))
        )

    def is_empty(self) -> bool:
        """Whether the language is empty (no reachable accepting cycle)."""
        index = {q: i for i, q in enumerate(self.states)}
        succ = [[index[t] for g, t in self.edges.get(q, ()) if not g.is_false] for q in self.states]
        reach = {index[q] for q in self.initial}
        stack = list(reach)
        while stack:
            v = stack.pop()
            for w in succ[v]:
                if w not in reach:
                    reach.add(w)
                    stack.append(w)
        comp = sccs(len(self.states), succ)
        return not any(
            self.states[v] in self.accepting and any(comp[w] == comp[v] for w in succ[v])
            for v in reach
        )

    def stats(self) -> dict[str, object]:
        """``{"states", "edges", "acceptance", "empty"}``."""
        return {
            "states": len(self.states),
            "edges": sum(len(es) for es in self.edges.values()),
            "acceptance": "Buchi",
            "empty": self.is_empty(),
        }

    # ------------------------------------------------------------------ transformations
    def with_exclusions(self, groups: Iterable[AbstractSet[str]]) -> Buchi:
        """The automaton restricted to letters where at most one proposition of each group holds.

        Impossible cubes and edges are dropped and the automaton is reduced again. Guards are exact
        on the letters that respect the groups (the others serve as don't-cares).
        """
        index = {a: i for i, a in enumerate(self.aps)}
        gmasks = []
        for grp in groups:
            m = 0
            for a in grp:
                if a in index:
                    m |= 1 << index[a]
            if m & (m - 1):
                gmasks.append(m)
        if not gmasks:
            return self
        if len(self.aps) > MAX_LETTER_APS:
            return self._exclusions_on_cubes(gmasks)
        L = Letters(len(self.aps))
        allowed = 0
        for sigma in range(1 << len(self.aps)):
            if all((sigma & m) & ((sigma & m) - 1) == 0 for m in gmasks):
                allowed |= 1 << sigma
        aut = letter_aut(self, L, allowed)
        return from_letter_aut(reduce(aut), self.aps, L, L.full & ~allowed)

    def _exclusions_on_cubes(self, gmasks: list[int]) -> Buchi:
        index = {a: i for i, a in enumerate(self.aps)}

        def possible(c: Cube) -> bool:
            pos = 0
            for a in c.pos:
                pos |= 1 << index[a]
            return all((pos & m) & ((pos & m) - 1) == 0 for m in gmasks)

        edges: dict[int, tuple[tuple[Guard, int], ...]] = {}
        for q in self.states:
            out = []
            for g, t in self.edges.get(q, ()):
                ng = Guard(frozenset(c for c in g.cubes if possible(c)))
                if not ng.is_false:
                    out.append((ng, t))
            edges[q] = tuple(out)
        return Buchi(self.aps, self.states, self.initial, self.accepting, MappingProxyType(edges))


def empty_buchi(aps: tuple[str, ...]) -> Buchi:
    """The automaton of the empty language: one non-accepting state without edges."""
    return Buchi(aps, (0,), frozenset({0}), frozenset(), MappingProxyType({0: ()}))


def _masks(c: Cube, index: Mapping[str, int]) -> tuple[int, int]:
    pos = neg = 0
    for a in c.pos:
        pos |= 1 << index[a]
    for a in c.neg:
        neg |= 1 << index[a]
    return pos, neg


def letter_aut(b: Buchi, L: Letters, allowed: int) -> LetterAut:
    """``b`` on explicit letters (a fresh initial state 0 when ``b`` has several)."""
    index = {a: i for i, a in enumerate(b.aps)}
    order = sorted(b.initial) + sorted(q for q in b.states if q not in b.initial)
    extra = 1 if len(b.initial) > 1 else 0
    num = {q: i + extra for i, q in enumerate(order)}
    trans: list[dict[int, int]] = []
    acc: list[bool] = []
    if extra:
        acc.append(False)
        trans.append({})
    for q in order:
        out: dict[int, int] = {}
        for g, t in b.edges.get(q, ()):
            bits = 0
            for c in g.cubes:
                bits |= L.cube(*_masks(c, index))
            bits &= allowed
            if bits:
                out[num[t]] = out.get(num[t], 0) | bits
        trans.append(out)
        acc.append(q in b.accepting)
    if extra:
        for q in b.initial:
            for t, bits in trans[num[q]].items():
                trans[0][t] = trans[0].get(t, 0) | bits
    return LetterAut(len(b.aps), acc, trans)


def from_letter_aut(aut: LetterAut, aps: tuple[str, ...], L: Letters, dc: int = 0) -> Buchi:
    """A :class:`Buchi` from explicit letters, states renumbered breadth-first from 0."""
    order = [0]
    seen = {0}
    k = 0
    while k < len(order):
        for t in sorted(aut.trans[order[k]]):
            if t not in seen:
                seen.add(t)
                order.append(t)
        k += 1
    num = {q: i for i, q in enumerate(order)}
    edges: dict[int, tuple[tuple[Guard, int], ...]] = {}
    for q in order:
        out = []
        for t, bits in sorted(aut.trans[q].items(), key=lambda kv: num[kv[0]]):
            cubes = []
            for pos, neg in L.cover(bits, dc):
                cubes.append(
                    Cube(
                        frozenset(aps[i] for i in range(len(aps)) if (pos >> i) & 1),
                        frozenset(aps[i] for i in range(len(aps)) if (neg >> i) & 1),
                    )
                )
            out.append((Guard(frozenset(cubes)), num[t]))
        edges[num[q]] = tuple(out)
    accepting = frozenset(num[q] for q in order if aut.acc[q])
    if not accepting or not any(edges.values()):
        return empty_buchi(aps)
    return Buchi(aps, tuple(range(len(order))), frozenset({0}), accepting, MappingProxyType(edges))
