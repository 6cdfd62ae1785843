"""Direct simulation on the generalised automaton (the tableau), before degeneralisation.

``p ≤ q`` when every edge ``p --σ/P--> p'`` (``P`` the promises it postpones) is matched by an edge
``q --σ/Q--> q'`` with ``Q ⊆ P`` and ``p' ≤ q'``. Mutually simulating states are merged; an edge
loses the letters of an edge from the same state that postpones no more promises and leads to a
state simulating its target.
"""

from __future__ import annotations

from collections.abc import Sequence

from vrpc.ltl.reduce import Letters, mutual_representatives
from vrpc.ltl.rewrite import Node
from vrpc.ltl.simrel import refine
from vrpc.ltl.tableau import Tableau, finish

_MAX_BITSET_CLASSES = 256
"""With more letter classes the relation is refined pair by pair instead of on bit sets."""


def _tgba_simulation_pairs(trans: Sequence[dict[tuple[int, int], int]]) -> list[set[int]]:
    """The same relation as :func:`_tgba_simulation`, pair by pair (better with many letters)."""
    n = len(trans)
    moves = [[(w, pp, bits) for (w, pp), bits in t.items()] for t in trans]
    return refine(moves, [set(range(n)) for _ in range(n)])


def _tgba_simulation(trans: Sequence[dict[tuple[int, int], int]]) -> list[set[int]]:
    """Direct simulation of a generalised automaton on letter bit sets (see reduce_tableau)."""
    n = len(trans)
    distinct = {bits for t in trans for bits in t.values()}
    full = 0
    for d in distinct:
        full |= d
    classes = [full] if full else []
    for d in distinct:
        classes = [x for c in classes for x in (c & d, c & ~d) if x]
    reps = [(c & -c).bit_length() - 1 for c in classes]
    if len(reps) > _MAX_BITSET_CLASSES:
        return _tgba_simulation_pairs(trans)
    # pred[ci][q2] maps a postponed mask Q to the states with a σ-edge (q2, Q).
    pred: list[list[dict[int, int]]] = [[{} for _ in range(n)] for _ in reps]
    moves: list[list[tuple[int, int, int]]] = [[] for _ in range(n)]
    for v in range(n):
        for (w, pp), bits in trans[v].items():
            for ci, sigma in enumerate(reps):
                if (bits >> sigma) & 1:
                    slot = pred[ci][w]
                    slot[pp] = slot.get(pp, 0) | (1 << v)
                    moves[v].append((ci, w, pp))
    simm = [(1 << n) - 1] * n
    changed = True
    while changed:
        changed = False
        ups = [[i for i in range(n) if (m >> i) & 1] for m in simm]
        cache: dict[tuple[int, int, int], int] = {}
        for p in range(n):
            new = simm[p]
            for ci, p2, pp in moves[p]:
                key = (ci, p2, pp)
                qm = cache.get(key)
                if qm is None:
                    qm = 0
                    pc = pred[ci]
                    for q2 in ups[p2]:
                        for qq, mask in pc[q2].items():
                            if (qq & ~pp) == 0:
                                qm |= mask
                    cache[key] = qm
                new &= qm
                if new == 0:
                    break
            if new != simm[p]:
                simm[p] = new
                changed = True
    return [{q for q in range(n) if (simm[p] >> q) & 1} for p in range(n)]


def reduce_tableau(tab: Tableau, L: Letters) -> Tableau:
    """Direct simulation on the generalised automaton: merge equivalent states, prune edges.

    ``p ≤ q`` when every edge ``p --σ/P--> p'`` (``P`` the promises it postpones) is matched by an
    edge ``q --σ/Q--> q'`` with ``Q ⊆ P`` and ``p' ≤ q'``. Mutually simulating states are merged;
    an edge loses the letters of an edge from the same state that postpones no more promises and
    leads to a state simulating its target (strictly, or the same state).
    """
    n = len(tab.edges)
    if n <= 1:
        return tab
    trans, promises = _edge_masks(tab, L)
    sim = _tgba_simulation(trans)
    rep = mutual_representatives(sim)
    merged_all: dict[int, dict[tuple[int, int], int]] = {}
    for r in sorted(set(rep)):
        merged: dict[tuple[int, int], int] = {}
        for (dst, pp), bits in trans[r].items():
            key = (rep[dst], pp)
            merged[key] = merged.get(key, 0) | bits
        pruned: dict[tuple[int, int], int] = {}
        for (t1, p1), b1 in merged.items():
            above = 0
            for (t2, p2), b2 in merged.items():
                if (t2, p2) == (t1, p1) or (p2 & ~p1):
                    continue
                if t2 == t1 or (t2 in sim[t1] and t1 not in sim[t2]):
                    above |= b2
            b = b1 & ~above
            if b:
                pruned[(t1, p1)] = b
        merged_all[r] = pruned
    # Renumber the reachable states breadth-first from the initial one.
    order = [0]
    num = {0: 0}
    k = 0
    while k < len(order):
        for dst, _pp in sorted(merged_all[order[k]]):
            if dst not in num:
                num[dst] = len(order)
                order.append(dst)
        k += 1
    if len(order) == n and all(len(merged_all[r]) == len(trans[r]) for r in order):
        return tab
    tedges = []
    for r in order:
        out = []
        for (dst, pp), bits in merged_all[r].items():
            post = frozenset(promises[i] for i in range(len(promises)) if (pp >> i) & 1)
            for cp, cn in L.cover(bits, 0):
                out.append((cp, cn, num[dst], post))
        tedges.append(tuple(out))
    return finish(tedges)


def _edge_masks(tab: Tableau, L: Letters) -> tuple[list[dict[tuple[int, int], int]], list[Node]]:
    pindex: dict[Node, int] = {}
    for lst in tab.relevant.values():
        for pr in lst:
            pindex.setdefault(pr, len(pindex))
    trans: list[dict[tuple[int, int], int]] = []
    for es in tab.edges:
        t: dict[tuple[int, int], int] = {}
        for cp, cn, dst, post in es:
            key = (dst, sum(1 << pindex[pr] for pr in post if pr in pindex))
            t[key] = t.get(key, 0) | L.cube(cp, cn)
        trans.append(t)
    return trans, sorted(pindex, key=pindex.__getitem__)


def cosimulate_tableau(tab: Tableau, L: Letters) -> Tableau:
    """Merge states that co-simulate each other (backward direct simulation with promises).

    ``p ≤ q`` when ``q`` is initial if ``p`` is, and every edge ``p' --σ/P--> p`` is matched by
    an edge ``q' --σ/Q--> q`` with ``Q ⊆ P`` and ``p' ≤ q'``. Merged states keep all their edges.
    """
    n = len(tab.edges)
    if n <= 1:
        return tab
    trans, promises = _edge_masks(tab, L)
    rev: list[list[tuple[int, int, int]]] = [[] for _ in range(n)]
    for v in range(n):
        for (w, pp), bits in trans[v].items():
            rev[w].append((v, pp, bits))
    sim = refine(rev, [{q for q in range(n) if p != 0 or q == 0} for p in range(n)])
    rep = mutual_representatives(sim)
    reps = sorted(set(rep))
    if len(reps) == n:
        return tab
    num = {r: i for i, r in enumerate(reps)}
    merged: list[dict[tuple[int, int], int]] = [{} for _ in reps]
    for v in range(n):
        m = merged[num[rep[v]]]
        for (w, pp), bits in trans[v].items():
            key = (num[rep[w]], pp)
            m[key] = m.get(key, 0) | bits
    tedges = []
    for m in merged:
        out = []
        for (dst, pp), bits in m.items():
            post = frozenset(promises[i] for i in range(len(promises)) if (pp >> i) & 1)
            for cp, cn in L.cover(bits, 0):
                out.append((cp, cn, dst, post))
        tedges.append(tuple(out))
    return finish(tedges)
