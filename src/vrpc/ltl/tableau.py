"""The expansion tableau (a generalised Büchi automaton) and its degeneralisation.

**Tableau by symbolic expansion** (Couvreur's construction, as in Spot's ``ltl2tgba_fm``): a state
is a formula; its expansion is a set of edges ``(cube, next formula, promises)``, where a promise is
an until-like sub-formula ``a U b`` (``F b``, ``a M b``) postponed on that edge. The result is a
transition-based generalised Büchi automaton with one acceptance set per promise: the edges that do
not postpone it. Edges dominated by another edge to the same state (a weaker cube and no more
promises) are dropped.

**Degeneralisation per strongly connected component**: a state ``(q, level)`` counts the acceptance
sets met since the last accepting visit, over the promises that occur in ``q``'s component only.
"""

from __future__ import annotations

from collections.abc import Mapping, Sequence
from dataclasses import dataclass

from vrpc.ltl.budget import Budget
from vrpc.ltl.reduce import sccs
from vrpc.ltl.rewrite import Builder, Node
from vrpc.ltl.syntax import Formula

_DOMINATION_LIMIT = 64
"""Edge domination is checked pairwise among at most this many edges to one state."""

# An expansion edge: (positive literal mask, negative literal mask, next state, promises).
Edge = tuple[int, int, Node, frozenset[Node]]


class Expander:
    """The edges leaving each formula state (memoised)."""

    def __init__(self, b: Builder, budget: Budget) -> None:
        self.b = b
        self.budget = budget
        self._exp: dict[Node, list[Edge]] = {}

    def _product(self, e1: Sequence[Edge], e2: Sequence[Edge]) -> list[Edge]:
        out: list[Edge] = []
        for p1, n1, x1, q1 in e1:
            for p2, n2, x2, q2 in e2:
                p, n = p1 | p2, n1 | n2
                if p & n:
                    continue
                out.append((p, n, self.b.conj([x1, x2]), q1 | q2))
            self.budget.edges(len(out))
        return out

    def _clean(self, edges: list[Edge]) -> list[Edge]:
        """Drop false-next edges, duplicates, and edges dominated by another to the same state."""
        groups: dict[Node, list[Edge]] = {}
        for e in dict.fromkeys(edges):
            if e[2] is not self.b.false:
                groups.setdefault(e[2], []).append(e)
        kept: list[Edge] = []
        for es in groups.values():
            if len(es) == 1 or len(es) > _DOMINATION_LIMIT:
                kept.extend(es)
                continue
            for i, (p, n, x, q) in enumerate(es):
                if not any(
                    j != i and (p2 & ~p) == 0 and (n2 & ~n) == 0 and q2 <= q
                    for j, (p2, n2, _x, q2) in enumerate(es)
                ):
                    kept.append((p, n, x, q))
        return kept

    def expand(self, a: Node) -> list[Edge]:
        """The edges leaving the state ``a``: ``(pos mask, neg mask, next, promises)``."""
        got = self._exp.get(a)
        if got is not None:
            return got
        op, k = a.op, a.kids
        none: frozenset[Node] = frozenset()
        out: list[Edge]
        if op == "t":
            out = [(0, 0, self.b.true, none)]
        elif op == "f":
            out = []
        elif op == "p":
            out = [(1 << a.ap, 0, self.b.true, none)]
        elif op == "n":
            out = [(0, 1 << a.ap, self.b.true, none)]
        elif op == "X":
            out = [(0, 0, k[0], none)]
        elif op == "&":
            out = self.expand(k[0])
            for c in k[1:]:
                out = self._clean(self._product(out, self.expand(c)))
        elif op == "|":
            out = [e for c in k for e in self.expand(c)]
        elif op == "F":
            out = [*self.expand(k[0]), (0, 0, a, frozenset({a}))]
        elif op == "G":
            out = [(p, n, self.b.conj([x, a]), q) for p, n, x, q in self.expand(k[0])]
        elif op in "UW":
            prom = frozenset({a}) if op == "U" else none
            out = [*self.expand(k[1])] + [
                (p, n, self.b.conj([x, a]), q | prom) for p, n, x, q in self.expand(k[0])
            ]
        else:  # R, M: b & (a | X self)
            prom = frozenset({a}) if op == "M" else none
            eb = self.expand(k[1])
            out = self._product(eb, self.expand(k[0])) + [
                (p, n, self.b.conj([x, a]), q | prom) for p, n, x, q in eb
            ]
        out = self._clean(out)
        self._exp[a] = out
        return out


@dataclass(frozen=True)
class RawBuchi:
    """A state-based Büchi automaton with cube edges, before the letter-level reductions.

    Attributes:
        n: Number of states ``0..n-1``; state 0 is the only initial state.
        accepting: Accepting states.
        edges: ``edges[q]`` lists ``(pos mask, neg mask, successor)``.
    """

    n: int
    accepting: frozenset[int]
    edges: tuple[tuple[tuple[int, int, int], ...], ...]


@dataclass(frozen=True)
class Tableau:
    """The generalised automaton: states are formulas, edges carry postponed promises.

    Attributes:
        edges: ``edges[s]`` lists ``(pos mask, neg mask, successor, promises)``; state 0 is initial.
        comp: Strongly connected component of each state.
        relevant: Per component, the promises postponed on its internal edges.
        cyclic: Components with at least one internal edge.
    """

    edges: tuple[tuple[tuple[int, int, int, frozenset[Node]], ...], ...]
    comp: tuple[int, ...]
    relevant: Mapping[int, tuple[Node, ...]]
    cyclic: frozenset[int]


def tableau(f: Formula, aps: Sequence[str], budget: Budget) -> Tableau:
    """Explore the expansion tableau of ``f`` (letter bit ``i`` is ``aps[i]``).

    Raises:
        BudgetExceeded: When the tableau outgrows ``budget``.
    """
    b = Builder()
    index = {a: i for i, a in enumerate(aps)}
    return explore(b, b.nnf(f, index), budget)


def explore(b: Builder, init: Node, budget: Budget) -> Tableau:
    """The tableau reachable from the formula state ``init``.

    Raises:
        BudgetExceeded: When the tableau outgrows ``budget``.
    """
    ex = Expander(b, budget)
    outer, b.states = b.states, True
    try:
        states: list[Node] = [init]
        ids: dict[Node, int] = {init: 0}
        tedges: list[tuple[tuple[int, int, int, frozenset[Node]], ...]] = []
        i = 0
        while i < len(states):
            out = []
            for p, n, x, q in ex.expand(states[i]):
                j = ids.get(x)
                if j is None:
                    j = ids[x] = len(states)
                    states.append(x)
                    budget.states(len(states))
                out.append((p, n, j, q))
            tedges.append(tuple(out))
            i += 1
    finally:
        b.states = outer
    return finish(tedges)


def finish(tedges: Sequence[tuple[tuple[int, int, int, frozenset[Node]], ...]]) -> Tableau:
    """Components and their relevant promises of a tableau's edges."""
    comp = sccs(len(tedges), [[e[2] for e in es] for es in tedges])
    relevant: dict[int, list[Node]] = {}
    cyclic: set[int] = set()
    for s, es in enumerate(tedges):
        for _p, _n, t, q in es:
            if comp[t] == comp[s]:
                cyclic.add(comp[s])
                lst = relevant.setdefault(comp[s], [])
                for pr in q:
                    if pr not in lst:
                        lst.append(pr)
    return Tableau(
        tuple(tedges),
        tuple(comp),
        {c: tuple(sorted(lst, key=lambda nd: nd.uid)) for c, lst in relevant.items()},
        frozenset(cyclic),
    )


def degeneralize(
    tab: Tableau, budget: Budget, reverse: bool = False, entry_top: bool = False
) -> RawBuchi:
    """Degeneralise per component: a state is (tableau state, level).

    The level counts the component's promises met, in order, since the last accepting visit; the
    states at the top level of a cyclic component are accepting. A component is entered at level 0.

    Args:
        tab: The tableau.
        budget: The translation budget.
        reverse: Count the promises in the reverse order (the translation tries both).
        entry_top: Enter a component at its top (accepting) level rather than level 0. Any entry
            level is correct (a run enters each component once); an edge that enters a state
            already made at some level reuses it (Spot's level cache).
    """
    comp = tab.comp
    relevant = {c: lst[::-1] if reverse else lst for c, lst in tab.relevant.items()}

    def advance(c: int, level: int, q: frozenset[Node]) -> int:
        lst = relevant.get(c, ())
        while level < len(lst) and lst[level] not in q:
            level += 1
        return level

    def entry(t: int) -> int:
        return len(relevant.get(comp[t], ())) if entry_top else 0

    start = (0, entry(0))
    bstates: dict[tuple[int, int], int] = {start: 0}
    order: list[tuple[int, int]] = [start]
    entered: dict[int, int] = {0: 0}
    bedges: list[tuple[tuple[int, int, int], ...]] = []
    k = 0
    while k < len(order):
        s, lvl = order[k]
        c = comp[s]
        top = len(relevant.get(c, ()))
        out: list[tuple[int, int, int]] = []
        for p, n, t, q in tab.edges[s]:
            if comp[t] == c:
                key = (t, advance(c, 0 if lvl >= top else lvl, q))
            elif t in entered:
                out.append((p, n, entered[t]))
                continue
            else:
                key = (t, entry(t))
            j = bstates.get(key)
            if j is None:
                j = bstates[key] = len(order)
                order.append(key)
                budget.states(len(order))
            if comp[t] != c:
                entered[t] = j
            out.append((p, n, j))
        bedges.append(tuple(out))
        k += 1
    accepting = frozenset(
        j
        for (s, lvl), j in bstates.items()
        if comp[s] in tab.cyclic and lvl >= len(relevant.get(comp[s], ()))
    )
    return RawBuchi(len(order), accepting, tuple(bedges))


def clean_acceptance(tab: Tableau) -> Tableau:
    """Drop acceptance information that cannot matter (Spot's SCC-filter and acceptance cleanup).

    An edge between two components postpones nothing that counts: its promises are removed. Inside
    a component, a promise ``j`` is redundant when some other promise ``i`` is postponed wherever
    ``j`` is: every edge that fulfils ``i`` fulfils ``j``, so visiting ``i``'s set infinitely often
    implies ``j``'s. The language is unchanged and fewer promises make smaller degeneralisations.
    """
    drop: dict[int, set[Node]] = {}
    for c, lst in tab.relevant.items():
        masks: list[frozenset[Node]] = []
        for s, es in enumerate(tab.edges):
            if tab.comp[s] == c:
                masks.extend(q for _p, _n, t, q in es if tab.comp[t] == c)
        gone: set[Node] = set()
        for j in lst:
            for i in lst:
                if i is j or i in gone:
                    continue
                if all(i in q for q in masks if j in q):
                    gone.add(j)
                    break
        drop[c] = gone
    changed = False
    tedges = []
    for s, es in enumerate(tab.edges):
        c = tab.comp[s]
        out = []
        for p, n, t, q in es:
            nq = q - drop[c] if tab.comp[t] == c and c in drop else frozenset()
            changed |= nq != q
            out.append((p, n, t, nq))
        tedges.append(tuple(out))
    return finish(tedges) if changed else tab


def is_empty(tab: Tableau) -> bool:
    """Whether the generalised automaton accepts nothing.

    It does when no reachable cycle fulfils every promise of its component.
    """
    for c in tab.cyclic:
        pending = set(tab.relevant.get(c, ()))
        for s, es in enumerate(tab.edges):
            if tab.comp[s] != c:
                continue
            for _p, _n, t, q in es:
                if tab.comp[t] == c:
                    pending -= {pr for pr in pending if pr not in q}
        if not pending:
            return False
    return True
