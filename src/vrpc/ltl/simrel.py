"""Greatest-fixpoint refinement of simulation relations, pair by pair with a worklist.

The four simulations of the translator (forward and backward, on the generalised and on the
state-based automaton) share one shape: ``q`` simulates ``p`` when every move ``p --σ/P--> p'``
is matched by moves ``q --σ/Q--> q'`` with ``Q ⊆ P`` and ``q'`` simulating ``p'``, the letters of
the matching moves covering those of ``p``'s. A pair that fails is removed and only the pairs of
predecessors are checked again, so a long chain of states costs about its number of edges.
"""

from __future__ import annotations

from collections.abc import Sequence

Move = tuple[int, int, int]
"""``(successor, tag mask, letter bits)``; the tag is the set of postponed promises (or 0)."""


def refine(moves: Sequence[Sequence[Move]], sim: list[set[int]]) -> list[set[int]]:
    """Shrink ``sim`` to the greatest simulation it contains.

    ``sim[p]`` holds the candidates ``q`` that may simulate ``p``.

    Args:
        moves: The moves of each state (reversed edges for a backward simulation).
        sim: The initial candidates (acceptance and initial-state conditions already applied);
            changed in place and returned.
    """
    n = len(moves)
    pred: list[set[int]] = [set() for _ in range(n)]
    for v in range(n):
        for w, _tag, _bits in moves[v]:
            pred[w].add(v)

    def holds(p: int, q: int) -> bool:
        for p2, tp, lp in moves[p]:
            ups = sim[p2]
            cover = 0
            for q2, tq, lq in moves[q]:
                if (tq & ~tp) == 0 and q2 in ups:
                    cover |= lq
            if lp & ~cover:
                return False
        return True

    work = [(p, q) for p in range(n) for q in sim[p] if q != p]
    pending = set(work)
    while work:
        pair = work.pop()
        pending.discard(pair)
        p, q = pair
        if q not in sim[p] or holds(p, q):
            continue
        sim[p].discard(q)
        for p1 in pred[p]:
            for q1 in pred[q]:
                if q1 != p1 and q1 in sim[p1] and (p1, q1) not in pending:
                    pending.add((p1, q1))
                    work.append((p1, q1))
    return sim
