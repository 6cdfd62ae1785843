"""LTL → state-based Büchi automaton.

The pipeline:

1. **Negation normal form and rewriting** (:mod:`vrpc.ltl.rewrite`, :mod:`vrpc.ltl.nary`):
   Spot's basic, eventual/universal and implication-based rules, with language-containment checks
   on small sub-formulas of the input (tautologies become ``true``).
2. **Tableau by symbolic expansion**, a transition-based generalised Büchi automaton
   (:mod:`vrpc.ltl.tableau`); its acceptance is cleaned per component and it is reduced by
   forward and backward simulations (:mod:`vrpc.ltl.tgba`), iterated.
3. **Degeneralisation per strongly connected component** with a level cache (both promise orders
   and both entry levels are tried, the smallest result kept).
4. **Reductions on the state-based automaton** (:mod:`vrpc.ltl.reduce`): removal of states that
   reach no accepting cycle, acceptance saturation, quotients by direct simulation (with pruning of
   edges to "little brothers") and by reverse simulation, repeated to a fixpoint.
5. **State merges checked against the negation** (:mod:`vrpc.ltl.merge`) on small automata.
6. **Weak deterministic minimisation** (:mod:`vrpc.ltl.wdba`) for obligation properties: the
   minimal weak deterministic automaton replaces the result when it is no larger (checked against
   the automaton of the negation when the formula is not a syntactic obligation).

Every step counts against a :class:`~vrpc.ltl.budget.Budget` (states and time).
"""

from __future__ import annotations

from collections.abc import Callable, Sequence
from types import MappingProxyType

from vrpc.errors import SpecError
from vrpc.ltl.automaton import Buchi, empty_buchi, from_letter_aut
from vrpc.ltl.budget import DEFAULT_MAX_SECONDS, DEFAULT_MAX_STATES, Budget, BudgetExceeded
from vrpc.ltl.guard import Cube, Guard
from vrpc.ltl.merge import MAX_MERGE_STATES, merge_states
from vrpc.ltl.parser import parse
from vrpc.ltl.reduce import MAX_LETTER_APS, MAX_SIMULATION_STATES, LetterAut, Letters, reduce, sccs
from vrpc.ltl.rewrite import Builder, Node
from vrpc.ltl.syntax import Formula, atoms
from vrpc.ltl.tableau import (
    RawBuchi,
    clean_acceptance,
    degeneralize,
    explore,
    is_empty,
    tableau,
)
from vrpc.ltl.tgba import cosimulate_tableau, reduce_tableau
from vrpc.ltl.wdba import equivalent, minimize_wdba, syntactic_obligation


def build_raw(f: Formula, aps: Sequence[str], budget: Budget | None = None) -> RawBuchi:
    """Tableau and degeneralisation: the unreduced state-based Büchi automaton of ``f``."""
    budget = budget or Budget()
    return degeneralize(tableau(f, aps, budget), budget)


def formula_aps(f: Formula) -> tuple[str, ...]:
    """The automaton's atomic propositions for ``f``: its atoms, sorted."""
    return tuple(sorted(atoms(f)))


def as_formula(f: Formula | str) -> Formula:
    """``f`` itself, or the formula parsed from ``f``."""
    if isinstance(f, str):
        return parse(f)
    if not isinstance(f, Formula):
        raise SpecError(f"not a formula: {f!r}")
    return f


def _raw_letter_aut(raw: RawBuchi, L: Letters) -> LetterAut:
    trans: list[dict[int, int]] = []
    for es in raw.edges:
        out: dict[int, int] = {}
        for p, n, t in es:
            out[t] = out.get(t, 0) | L.cube(p, n)
        trans.append(out)
    return LetterAut(L.k, [q in raw.accepting for q in range(raw.n)], trans)


def _raw_to_buchi(raw: RawBuchi, aps: tuple[str, ...]) -> Buchi:
    """Without letter-level reductions (many propositions): prune and merge equal cubes."""
    succ = [[t for _p, _n, t in es] for es in raw.edges]
    comp = sccs(raw.n, succ)
    good = {comp[v] for v in raw.accepting if any(comp[w] == comp[v] for w in succ[v])}
    alive = {v for v in range(raw.n) if comp[v] in good}
    changed = True
    while changed:
        changed = False
        for v in range(raw.n):
            if v not in alive and any(w in alive for w in succ[v]):
                alive.add(v)
                changed = True
    if 0 not in alive:
        return empty_buchi(aps)
    num = {v: i for i, v in enumerate(sorted(alive))}
    edges: dict[int, tuple[tuple[Guard, int], ...]] = {}
    for v in sorted(alive):
        by_t: dict[int, list[Cube]] = {}
        for p, n, t in raw.edges[v]:
            if t in alive:
                by_t.setdefault(t, []).append(
                    Cube(
                        frozenset(aps[i] for i in range(len(aps)) if (p >> i) & 1),
                        frozenset(aps[i] for i in range(len(aps)) if (n >> i) & 1),
                    )
                )
        edges[num[v]] = tuple((Guard.of(cs), num[t]) for t, cs in sorted(by_t.items()))
    return Buchi(
        aps,
        tuple(range(len(num))),
        frozenset({0}),
        frozenset(num[v] for v in alive if v in raw.accepting),
        MappingProxyType(edges),
    )


_CHECK_STATES = 64
"""State budget of one containment check (a larger tableau counts as "unknown")."""


def _emptiness(b: Builder) -> Callable[[Node], bool | None]:
    def empty(node: Node) -> bool | None:
        try:
            return is_empty(explore(b, node, Budget(_CHECK_STATES)))
        except BudgetExceeded:
            return None

    return empty


def _nba(b: Builder, node: Node, L: Letters, budget: Budget) -> LetterAut:
    """Tableau, simulation, degeneralisation and reductions: the automaton of ``node``."""
    tab = clean_acceptance(explore(b, node, budget))
    rounds = 4 if len(tab.edges) <= MAX_SIMULATION_STATES else 0
    for _ in range(rounds):  # iterated simulations (forward, backward) to a fixpoint
        size = len(tab.edges), sum(len(es) for es in tab.edges)
        tab = clean_acceptance(cosimulate_tableau(reduce_tableau(tab, L), L))
        if (len(tab.edges), sum(len(es) for es in tab.edges)) >= size:
            break
    best: LetterAut | None = None
    orders = (False, True) if any(len(lst) > 1 for lst in tab.relevant.values()) else (False,)
    for reverse in orders:  # the order in which a component counts its promises matters
        for entry_top in (False, True):  # and so does the level a component is entered at
            aut = reduce(_raw_letter_aut(degeneralize(tab, budget, reverse, entry_top), L))
            if best is None or aut.size() < best.size():
                best = aut
    assert best is not None
    return best


def _smallest(b: Builder, node: Node, L: Letters, budget: Budget) -> LetterAut:
    best = _nba(b, node, L, budget)
    if best.n <= 1:
        return best
    neg: LetterAut | None = None
    if 2 < best.n <= MAX_MERGE_STATES:
        neg = _nba(b, b.neg(node), L, budget)
        best = merge_states(best, neg, budget)
    obligation = syntactic_obligation(node)
    w = minimize_wdba(best, min(budget.max_states, 8 * best.n + 64))
    if w is None or w.n > best.n or (w.n == best.n and not obligation):
        return best
    if not obligation:
        neg = neg or _nba(b, b.neg(node), L, budget)
        if not equivalent(w, best, neg, L.full):
            return best
    return w


def translate(
    f: Formula | str,
    *,
    max_states: int = DEFAULT_MAX_STATES,
    max_seconds: float = DEFAULT_MAX_SECONDS,
) -> Buchi:
    """Translate an LTL formula to a small state-based Büchi automaton.

    Args:
        f: A formula, or its text in Spot's syntax. Constrained propositions are propositions named
            by their display form (``doctor@RoomB``); use :class:`ConstrainedTask` for plain names.
        max_states: The state budget: most states of any automaton built on the way.
        max_seconds: The time budget [s].

    Returns:
        The automaton, over the formula's propositions in sorted order, with the single initial
        state 0. An unsatisfiable formula gives the empty-language automaton (one state, no edge).

    Raises:
        SpecError: If ``f`` is text that does not parse.
        BudgetExceeded: If the automaton outgrows the budget (a :class:`SpecError` whose message is
            ``the automaton of this formula exceeds N states (after T s); ...``), or if the
            formula is nested too deeply to translate.
    """
    formula = as_formula(f)
    budget = Budget(max_states, max_seconds)
    try:
        return _translate(formula, budget)
    except RecursionError:
        raise SpecError("formula nested too deeply to translate") from None


def _translate(formula: Formula, budget: Budget) -> Buchi:
    aps = formula_aps(formula)
    b = Builder()
    b.empty = _emptiness(b)
    node = b.nnf(formula, {a: i for i, a in enumerate(aps)})
    if len(aps) > MAX_LETTER_APS:
        return _raw_to_buchi(degeneralize(explore(b, node, budget), budget), aps)
    L = Letters(len(aps))
    return from_letter_aut(_smallest(b, node, L, budget), aps, L)
