"""Graph questions about an automaton: live states, distance to acceptance, self-loops, edges.

The executive (which transition to take, which states are hopeless) and the planner's product
space (which accepting states lie on a feasible cycle, how far each state is from acceptance)
ask the same questions of a transition graph. They are answered here, once, on a plain successor
map ``succ[q] = successors of q`` (:func:`successor_map` builds it from a :class:`Buchi`; the
planner passes its own graph of geometrically feasible transitions).
"""

from __future__ import annotations

import math
from collections import deque
from collections.abc import Iterable, Mapping
from collections.abc import Set as AbstractSet

from vrpc.ltl.automaton import Buchi
from vrpc.ltl.guard import Guard

Successors = Mapping[int, Iterable[int]]
"""``succ[q]``: the states one transition away from ``q`` (self-loops included)."""


def successor_map(buchi: Buchi) -> dict[int, frozenset[int]]:
    """The successors of every state over edges whose guard is not ``false``."""
    return {q: frozenset(d for g, d in buchi.edges.get(q, ()) if not g.is_false)
            for q in buchi.states}


def reachable(succ: Successors, q: int) -> set[int]:
    """The states reachable from ``q`` by one transition or more (``q`` only through a cycle)."""
    seen: set[int] = set()
    todo = deque(succ.get(q, ()))
    while todo:
        u = todo.popleft()
        if u in seen:
            continue
        seen.add(u)
        todo.extend(succ.get(u, ()))
    return seen


def on_cycle(succ: Successors, q: int) -> bool:
    """Whether ``q`` lies on a cycle (a self-loop counts)."""
    return q in reachable(succ, q)


def dead_states(succ: Successors, accepting: AbstractSet[int]) -> frozenset[int]:
    """The states from which no accepting state on a cycle can be reached (nor is one).

    A run in a dead state can never be accepted, whatever it reads next.
    """
    reach = {q: reachable(succ, q) for q in succ}
    live_accepting = {f for f in accepting if f in reach.get(f, set())}
    return frozenset(q for q in succ if not (reach[q] | {q}) & live_accepting)


def rank_to(succ: Successors, targets: Iterable[int]) -> dict[int, float]:
    """Fewest transitions from every state to one of ``targets`` (0 at a target, inf: never)."""
    pred: dict[int, set[int]] = {q: set() for q in succ}
    for q, out in succ.items():
        for d in out:
            pred.setdefault(d, set()).add(q)
    rank = {q: math.inf for q in pred}
    frontier = list(dict.fromkeys(targets))
    for f in frontier:
        rank[f] = 0.0
    while frontier:
        nxt = []
        for u in frontier:
            for p in pred.get(u, ()):
                if rank[p] == math.inf:
                    rank[p] = rank[u] + 1
                    nxt.append(p)
        frontier = nxt
    return rank


def steps_to(succ: Successors, targets: Iterable[int]) -> dict[int, float]:
    """Fewest transitions from every state until one *enters* a target (inf: never).

    Unlike :func:`rank_to`, a target counts only when reached by a transition, so a target's
    own value is the length of its shortest cycle back into the target set (1 for a self-loop).
    """
    tset = set(targets)
    rank = rank_to(succ, tset)
    out: dict[int, float] = {}
    for q, nexts in succ.items():
        if q not in tset:
            out[q] = rank[q]
            continue
        best = math.inf
        for d in nexts:
            best = min(best, 1.0 if d == q else 1.0 + rank[d])
        out[q] = best
    return out


def self_loop_guard(buchi: Buchi, q: int) -> Guard:
    """The letters on which ``q`` may stay where it is (the union of its self-loop guards)."""
    cubes = [c for g, d in buchi.edges.get(q, ()) if d == q for c in g.cubes]
    return Guard(frozenset(cubes))


def is_accepting_sink(buchi: Buchi, q: int) -> bool:
    """Whether ``q`` is accepting with a ``true`` self-loop (a co-safe task is done there)."""
    return q in buchi.accepting and self_loop_guard(buchi, q).is_true


def edge_propositions(buchi: Buchi, q: int, d: int, letter: AbstractSet[str]) -> list[str]:
    """The propositions of ``letter`` that the edge ``q → d`` needs positively (sorted).

    Those are the subtasks a transition taken on ``letter`` completes.
    """
    needed: set[str] = set()
    for g, dst in buchi.edges.get(q, ()):
        if dst != d:
            continue
        for c in g.cubes:
            if c.holds(letter):
                needed |= set(c.pos)
    return sorted(needed & letter)


__all__ = [
    "Successors",
    "dead_states",
    "edge_propositions",
    "is_accepting_sink",
    "on_cycle",
    "rank_to",
    "reachable",
    "self_loop_guard",
    "steps_to",
    "successor_map",
]
