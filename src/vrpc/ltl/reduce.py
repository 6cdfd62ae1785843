"""Reductions of state-based Büchi automata on explicit letters.

An automaton over ``k`` propositions is held with, for each state, a map successor → the set of
letters (as a bit set over the ``2**k`` letters, letter ``σ`` being bit ``σ``) that lead there.
On that form the reductions are exact and simple:

* **prune**: keep the states reachable from the initial state that reach an accepting cycle;
* **direct simulation** ``p ≤ q`` (greatest fixpoint): ``q`` accepting whenever ``p`` is, and every
  ``p --σ--> p'`` is matched by some ``q --σ--> q'`` with ``p' ≤ q'``;
* **quotient** by mutual simulation (merging equivalent states) and **little-brother pruning**: a
  letter is dropped from an edge to ``p'`` when the same source reads it into a ``q'`` that strictly
  simulates ``p'``;
* **reverse (backward) simulation** and its quotient (Somenzi and Bloem).

Guards are turned back into cubes by a greedy prime-implicant cover; letters excluded by the
mutual-exclusion groups are don't-cares there.
"""

from __future__ import annotations

from collections.abc import Sequence
from dataclasses import dataclass

from vrpc.ltl.simrel import refine

MAX_LETTER_APS = 12
"""Above this many propositions the letter-level reductions are skipped (``2**k`` letters)."""


@dataclass
class LetterAut:
    """A state-based Büchi automaton on explicit letters; state 0 is initial.

    Attributes:
        k: Number of propositions.
        acc: Accepting flag per state.
        trans: Per state, successor → bit set of letters.
    """

    k: int
    acc: list[bool]
    trans: list[dict[int, int]]

    @property
    def n(self) -> int:
        """Number of states."""
        return len(self.acc)

    def size(self) -> tuple[int, int]:
        """(states, edges)."""
        return self.n, sum(len(t) for t in self.trans)


class Letters:
    """Letter bit sets over ``k`` propositions."""

    def __init__(self, k: int) -> None:
        self.k = k
        nl = 1 << k
        self.full = (1 << nl) - 1
        self.masks: list[int] = []  # masks[i]: the letters where proposition i is true
        for i in range(k):
            m = ((1 << (1 << i)) - 1) << (1 << i)  # one period: 2^i letters without, 2^i with i
            width = 1 << (i + 1)
            while width < nl:  # repeat the period by doubling
                m |= m << width
                width *= 2
            self.masks.append(m)

    def cube(self, pos: int, neg: int) -> int:
        """The letters of the cube with positive literals ``pos`` and negative ones ``neg``."""
        r = self.full
        i = 0
        both = pos | neg
        while both >> i:
            if (pos >> i) & 1:
                r &= self.masks[i]
            elif (neg >> i) & 1:
                r &= ~self.masks[i]
            i += 1
        return r & self.full

    def cover(self, bits: int, dc: int) -> list[tuple[int, int]]:
        """Cubes ``(pos, neg)`` whose union contains ``bits`` and lies within ``bits | dc``."""
        if bits == 0:
            return []
        ok = bits | dc
        if ok & self.full == self.full:
            return [(0, 0)]
        allmask = (1 << self.k) - 1
        cubes: list[tuple[int, int, int]] = []
        rem = bits
        while rem:
            sigma = (rem & -rem).bit_length() - 1
            pos, neg = sigma, ~sigma & allmask
            for i in range(self.k):
                b = 1 << i
                cp, cn = pos & ~b, neg & ~b
                if (self.cube(cp, cn) & ~ok) == 0:
                    pos, neg = cp, cn
            cb = self.cube(pos, neg)
            cubes.append((pos, neg, cb))
            rem &= ~cb
        kept = list(cubes)
        for c in sorted(cubes, key=lambda c: bin(c[2]).count("1")):
            others = 0
            for d in kept:
                if d is not c:
                    others |= d[2]
            if (c[2] & bits & ~others) == 0 and len(kept) > 1:
                kept.remove(c)
        return [(p, n) for p, n, _ in kept]


def sccs(n: int, succ: Sequence[Sequence[int]]) -> list[int]:
    """Tarjan's algorithm (iterative): the component number of each state."""
    index = [-1] * n
    low = [0] * n
    comp = [-1] * n
    on = [False] * n
    stack: list[int] = []
    counter = 0
    ncomp = 0
    for root in range(n):
        if index[root] >= 0:
            continue
        work: list[tuple[int, int]] = [(root, 0)]
        while work:
            v, i = work.pop()
            if i == 0:
                index[v] = low[v] = counter
                counter += 1
                stack.append(v)
                on[v] = True
            recurse = False
            while i < len(succ[v]):
                w = succ[v][i]
                i += 1
                if index[w] < 0:
                    work.append((v, i))
                    work.append((w, 0))
                    recurse = True
                    break
                if on[w]:
                    low[v] = min(low[v], index[w])
            if recurse:
                continue
            if low[v] == index[v]:
                while True:
                    w = stack.pop()
                    on[w] = False
                    comp[w] = ncomp
                    if w == v:
                        break
                ncomp += 1
            if work:
                u = work[-1][0]
                low[u] = min(low[u], low[v])
    return comp


def prune(aut: LetterAut) -> LetterAut:
    """Keep the states reachable from state 0 that can reach an accepting cycle; renumber."""
    n = aut.n
    reach = {0}
    stack = [0]
    while stack:
        v = stack.pop()
        for w, bits in aut.trans[v].items():
            if bits and w not in reach:
                reach.add(w)
                stack.append(w)
    succ = [[w for w, bits in aut.trans[v].items() if bits] if v in reach else [] for v in range(n)]
    comp = sccs(n, succ)
    good_comp = set()
    for v in reach:
        if aut.acc[v] and any(comp[w] == comp[v] for w in succ[v]):
            good_comp.add(comp[v])
    pred: list[list[int]] = [[] for _ in range(n)]
    for v in reach:
        for w in succ[v]:
            pred[w].append(v)
    alive = {v for v in reach if comp[v] in good_comp}
    stack = list(alive)
    while stack:
        v = stack.pop()
        for u in pred[v]:
            if u not in alive:
                alive.add(u)
                stack.append(u)
    if 0 not in alive:
        return LetterAut(aut.k, [False], [{}])
    order = [0, *sorted(v for v in alive if v != 0)]
    new = {v: i for i, v in enumerate(order)}
    trans = [
        {new[w]: bits for w, bits in aut.trans[v].items() if bits and w in alive} for v in order
    ]
    return LetterAut(aut.k, [aut.acc[v] for v in order], trans)


def set_bits(m: int) -> list[int]:
    """The indices of the set bits of ``m``, lowest first."""
    out = []
    while m:
        low = m & -m
        out.append(low.bit_length() - 1)
        m ^= low
    return out


def letter_class_sets(aut: LetterAut) -> list[int]:
    """The classes (as letter bit sets) of letters that no edge of ``aut`` tells apart."""
    full = 0
    distinct: set[int] = set()
    for t in aut.trans:
        for bits in t.values():
            full |= bits
            distinct.add(bits)
    classes = [full] if full else []
    for d in distinct:
        classes = [x for c in classes for x in (c & d, c & ~d) if x]
    return classes


def letter_classes(aut: LetterAut) -> list[int]:
    """One representative letter per class of letters that no edge tells apart."""
    return [(c & -c).bit_length() - 1 for c in letter_class_sets(aut)]


_MAX_BITSET_CLASSES = 256
"""With more letter classes the relation is refined pair by pair instead of on bit sets."""


def _simulation_pairs(aut: LetterAut) -> list[set[int]]:
    """The same relation as :func:`simulation`, pair by pair (better with many letters)."""
    n = aut.n
    moves = [[(w, 0, bits) for w, bits in t.items() if bits] for t in aut.trans]
    enabled = [0] * n
    for v in range(n):
        for _w, _t, bits in moves[v]:
            enabled[v] |= bits
    sim = [
        {q for q in range(n) if (aut.acc[q] or not aut.acc[p]) and (enabled[p] & ~enabled[q]) == 0}
        for p in range(n)
    ]
    return refine(moves, sim)


def simulation(aut: LetterAut) -> list[set[int]]:
    """Direct simulation: ``result[p]`` is the set of states ``q`` with ``p ≤ q``.

    For a letter class ``σ`` and a successor ``p'`` of ``p``, the states that can match the move
    ``p --σ--> p'`` are the ``σ``-predecessors of the states simulating ``p'``; ``p ≤ q`` survives
    while ``q`` is among them for every such move. Iterated (on bit sets) to the greatest fixpoint.
    """
    n = aut.n
    reps = letter_classes(aut)
    if len(reps) > _MAX_BITSET_CLASSES:
        return _simulation_pairs(aut)
    succ: list[list[int]] = []  # per class: successor mask of each state
    pred: list[list[int]] = []  # per class: mask of the predecessors of each state
    for sigma in reps:
        sm = [0] * n
        pm = [0] * n
        for v in range(n):
            for w, bits in aut.trans[v].items():
                if (bits >> sigma) & 1:
                    sm[v] |= 1 << w
                    pm[w] |= 1 << v
        succ.append(sm)
        pred.append(pm)
    accm = sum(1 << q for q in range(n) if aut.acc[q])
    allm = (1 << n) - 1
    simm = [accm if aut.acc[p] else allm for p in range(n)]
    moves = [[(ci, set_bits(succ[ci][p])) for ci in range(len(reps)) if succ[ci][p]]
             for p in range(n)]
    changed = True
    while changed:
        changed = False
        ups = [set_bits(m) for m in simm]
        cache: dict[tuple[int, int], int] = {}
        for p in range(n):
            new = simm[p]
            for ci, p2s in moves[p]:
                pm = pred[ci]
                for p2 in p2s:
                    key = (ci, p2)
                    qm = cache.get(key)
                    if qm is None:
                        qm = 0
                        for q2 in ups[p2]:
                            qm |= pm[q2]
                        cache[key] = qm
                    new &= qm
                if new == 0:
                    break
            # States with no move under a class p uses cannot simulate p: handled by pred masks.
            if new != simm[p]:
                simm[p] = new
                changed = True
    return [set(set_bits(m)) for m in simm]


def mutual_representatives(sim: Sequence[set[int]]) -> list[int]:
    """For each state, the smallest state it simulates and is simulated by (itself at least)."""
    rep = list(range(len(sim)))
    for p in range(len(sim)):
        for q in sim[p]:
            if q < rep[p] and p in sim[q]:
                rep[p] = q
    return rep


def quotient(aut: LetterAut, sim: Sequence[set[int]]) -> LetterAut:
    """Merge mutually simulating states and prune edges to strictly simulated successors."""
    rep = mutual_representatives(sim)
    reps = sorted(set(rep))
    new = {r: i for i, r in enumerate(reps)}
    trans: list[dict[int, int]] = []
    for r in reps:
        merged: dict[int, int] = {}
        for w, bits in aut.trans[r].items():
            t = rep[w]
            merged[t] = merged.get(t, 0) | bits
        pruned: dict[int, int] = {}
        for t1, b1 in merged.items():
            above = 0
            for t2, b2 in merged.items():
                if t2 != t1 and t2 in sim[t1] and t1 not in sim[t2]:
                    above |= b2
            b = b1 & ~above
            if b:
                pruned[new[t1]] = b
        trans.append(pruned)
    return LetterAut(aut.k, [aut.acc[r] for r in reps], trans)


def saturate(aut: LetterAut) -> LetterAut:
    """Make accepting every state whose acceptance cannot matter or is implied.

    A state on no cycle never repeats, and in a strongly connected component whose every cycle
    already meets an accepting state, any state may be accepting; either change keeps the language
    and lets simulation merge more states.
    """
    n = aut.n
    succ = [[w for w, bits in aut.trans[v].items() if bits] for v in range(n)]
    comp = sccs(n, succ)
    members: dict[int, list[int]] = {}
    for v in range(n):
        members.setdefault(comp[v], []).append(v)
    acc = list(aut.acc)
    for vs in members.values():
        if all(acc[v] for v in vs):
            continue
        inside = set(vs)
        rest = [v for v in vs if not acc[v]]
        rest_set = set(rest)
        # Is the sub-graph of the non-accepting states of this component acyclic?
        sub = {v: [w for w in succ[v] if w in rest_set] for v in rest}
        if not any(w in inside for v in vs for w in succ[v]) or _acyclic(sub):
            for v in vs:
                acc[v] = True
    return LetterAut(aut.k, acc, aut.trans)


def _acyclic(graph: dict[int, list[int]]) -> bool:
    indeg = dict.fromkeys(graph, 0)
    for ws in graph.values():
        for w in ws:
            indeg[w] += 1
    queue = [v for v, d in indeg.items() if d == 0]
    seen = 0
    while queue:
        v = queue.pop()
        seen += 1
        for w in graph[v]:
            indeg[w] -= 1
            if indeg[w] == 0:
                queue.append(w)
    return seen == len(graph)


def cosimulation(aut: LetterAut) -> list[set[int]]:
    """Backward (reverse) direct simulation: ``result[p]`` is the set of ``q`` with ``p ≤ q``.

    ``p ≤ q`` when ``q`` is accepting whenever ``p`` is, ``q`` is initial whenever ``p`` is, and
    every edge ``p' --σ--> p`` is matched by an edge ``q' --σ--> q`` with ``p' ≤ q'`` (Somenzi and
    Bloem's reverse simulation). Quotienting by it keeps the language.
    """
    n = aut.n
    rev: list[list[tuple[int, int, int]]] = [[] for _ in range(n)]
    for v in range(n):
        for w, bits in aut.trans[v].items():
            if bits:
                rev[w].append((v, 0, bits))
    sim = [
        {q for q in range(n) if (aut.acc[q] or not aut.acc[p]) and (p != 0 or q == 0)}
        for p in range(n)
    ]
    return refine(rev, sim)


def co_quotient(aut: LetterAut, sim: Sequence[set[int]]) -> LetterAut:
    """Merge mutually co-simulating states (their edges are united)."""
    n = aut.n
    rep = mutual_representatives(sim)
    reps = sorted(set(rep))
    if len(reps) == n:
        return aut
    new = {r: i for i, r in enumerate(reps)}
    trans: list[dict[int, int]] = [{} for _ in reps]
    acc = [False] * len(reps)
    for v in range(n):
        t = trans[new[rep[v]]]
        acc[new[rep[v]]] |= aut.acc[v]
        for w, bits in aut.trans[v].items():
            k = new[rep[w]]
            t[k] = t.get(k, 0) | bits
    return LetterAut(aut.k, acc, trans)


MAX_SIMULATION_STATES = 400
"""Larger automata are only pruned: the simulation relations have quadratically many pairs."""


def reduce(aut: LetterAut) -> LetterAut:
    """Prune, simulate (forward and backward) and quotient until the size stops shrinking."""
    aut = prune(aut)
    if aut.n > MAX_SIMULATION_STATES:
        return aut
    while True:
        before = aut.size()
        sat = saturate(aut)
        aut = prune(quotient(sat, simulation(sat)))
        aut = prune(co_quotient(aut, cosimulation(aut)))
        if aut.size() >= before:
            return aut
