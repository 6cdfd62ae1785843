"""State merging checked against the automaton of the negation.

Merging two states of a Büchi automaton (the union of their edges, accepting when either is; a
member that lies on no cycle does not count) can only add words: every run of the original is a
run of the merged automaton, and it meets accepting states as often. When the merged
automaton still accepts no word of the negated formula (its product with an automaton of the
negation is empty), it accepts exactly the formula's words. Each candidate is such an exact
check, so the reduction is sound whatever the relation between the two states; it finds merges
that simulation relations miss (Spot gets some of them from its translation order instead).
"""

from __future__ import annotations

from vrpc.ltl.budget import Budget
from vrpc.ltl.reduce import LetterAut, prune, reduce, sccs
from vrpc.ltl.wdba import intersection_empty

MAX_MERGE_STATES = 24
"""Automata with more states are left as they are (the candidates grow quadratically)."""


def _transient(aut: LetterAut) -> list[bool]:
    """Whether each state lies on no cycle (its acceptance never matters)."""
    succ = [[w for w, bits in t.items() if bits] for t in aut.trans]
    comp = sccs(aut.n, succ)
    return [not any(comp[w] == comp[v] for w in succ[v]) for v in range(aut.n)]


def _merged(aut: LetterAut, p: int, q: int, transient: list[bool]) -> LetterAut:
    """``aut`` with state ``q`` folded into state ``p`` (``p < q``).

    The merged state is accepting when a member on a cycle is (a transient member, visited at
    most once by any run, does not count), or when both are transient and either is accepting.
    """
    num = [i if i < q else i - 1 for i in range(aut.n)]
    num[q] = p
    trans: list[dict[int, int]] = [{} for _ in range(aut.n - 1)]
    acc = [False] * (aut.n - 1)
    both_transient = transient[p] and transient[q]
    for v in range(aut.n):
        t = trans[num[v]]
        if both_transient or not transient[v] or v not in (p, q):
            acc[num[v]] |= aut.acc[v]
        for w, bits in aut.trans[v].items():
            k = num[w]
            t[k] = t.get(k, 0) | bits
    return LetterAut(aut.k, acc, trans)


def merge_states(aut: LetterAut, neg: LetterAut, budget: Budget) -> LetterAut:
    """Greedily merge pairs of states while the result accepts nothing of ``neg``.

    Args:
        aut: An automaton of a formula (state 0 initial).
        neg: An automaton of the formula's negation, on the same letters.
        budget: The translation budget (its clock).

    Returns:
        An automaton of the same language with at most as many states.
    """
    if aut.n > MAX_MERGE_STATES:
        return aut
    changed = True
    while changed and aut.n > 1:
        changed = False
        transient = _transient(aut)
        for p in range(aut.n):
            for q in range(p + 1, aut.n):
                budget.work(aut.n * neg.n)
                cand = _merged(aut, p, q, transient)
                if intersection_empty(cand, neg):
                    aut = reduce(prune(cand))
                    changed = True
                    break
            if changed:
                break
    return aut
