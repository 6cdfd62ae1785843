"""Exact LTL semantics on ultimately periodic (lasso) words ``prefix · cycle^ω``."""

from __future__ import annotations

from collections.abc import Sequence
from collections.abc import Set as AbstractSet

from vrpc.errors import SpecError
from vrpc.ltl.syntax import (
    And,
    AtProp,
    Const,
    Equiv,
    Finally,
    Formula,
    Globally,
    Implies,
    Next,
    Not,
    Or,
    Prop,
    Release,
    StrongRelease,
    Until,
    WeakUntil,
    Xor,
)


def _fixpoint(
    n: int, succ: list[int], step_now: list[bool], step_keep: list[bool], least: bool, strong: bool
) -> list[bool]:
    """Solve ``v[i] = now[i] or (keep[i] and v[succ i])`` (strong) or its dual (release form).

    ``strong`` selects ``v = now | (keep & X v)``; otherwise ``v = now & (keep | X v)``. ``least``
    selects the least fixpoint (start from false) or the greatest (start from true).
    """
    v = [not least] * n
    changed = True
    while changed:
        changed = False
        for i in range(n - 1, -1, -1):
            nxt = v[succ[i]]
            new = (
                (step_now[i] or (step_keep[i] and nxt))
                if strong
                else (step_now[i] and (step_keep[i] or nxt))
            )
            if new != v[i]:
                v[i] = new
                changed = True
    return v


def holds(
    f: Formula, prefix: Sequence[AbstractSet[str]], cycle: Sequence[AbstractSet[str]]
) -> bool:
    """Whether the lasso word ``prefix · cycle^ω`` satisfies ``f`` (at position 0).

    A letter is the set of propositions true at that position; a constrained proposition is true
    where its display form (``doctor@RoomB``) is in the letter.

    Raises:
        SpecError: If ``cycle`` is empty.
    """
    if not cycle:
        raise SpecError("a lasso word needs a non-empty cycle")
    word = [frozenset(x) for x in prefix] + [frozenset(x) for x in cycle]
    n = len(word)
    succ = [*range(1, n), len(prefix)]
    memo: dict[Formula, list[bool]] = {}

    def ev(g: Formula) -> list[bool]:
        got = memo.get(g)
        if got is not None:
            return got
        out: list[bool]
        if isinstance(g, Const):
            out = [g.value] * n
        elif isinstance(g, Prop | AtProp):
            name = g.name
            out = [name in w for w in word]
        elif isinstance(g, Not):
            out = [not x for x in ev(g.arg)]
        elif isinstance(g, And):
            vals = [ev(a) for a in g.args]
            out = [all(v[i] for v in vals) for i in range(n)]
        elif isinstance(g, Or):
            vals = [ev(a) for a in g.args]
            out = [any(v[i] for v in vals) for i in range(n)]
        elif isinstance(g, Xor | Equiv | Implies):
            a, b = ev(g.left), ev(g.right)
            if isinstance(g, Xor):
                out = [x != y for x, y in zip(a, b, strict=True)]
            elif isinstance(g, Equiv):
                out = [x == y for x, y in zip(a, b, strict=True)]
            else:
                out = [(not x) or y for x, y in zip(a, b, strict=True)]
        elif isinstance(g, Next):
            a = ev(g.arg)
            out = [a[succ[i]] for i in range(n)]
        elif isinstance(g, Finally):
            out = _fixpoint(n, succ, ev(g.arg), [True] * n, least=True, strong=True)
        elif isinstance(g, Globally):
            out = _fixpoint(n, succ, ev(g.arg), [False] * n, least=False, strong=False)
        elif isinstance(g, Until):  # b | (a & X v), least
            out = _fixpoint(n, succ, ev(g.right), ev(g.left), least=True, strong=True)
        elif isinstance(g, WeakUntil):  # b | (a & X v), greatest
            out = _fixpoint(n, succ, ev(g.right), ev(g.left), least=False, strong=True)
        elif isinstance(g, Release):  # b & (a | X v), greatest
            out = _fixpoint(n, succ, ev(g.right), ev(g.left), least=False, strong=False)
        elif isinstance(g, StrongRelease):  # b & (a | X v), least
            out = _fixpoint(n, succ, ev(g.right), ev(g.left), least=True, strong=False)
        else:  # pragma: no cover - every node type is handled above
            raise SpecError(f"unknown formula node {type(g).__name__}")
        memo[g] = out
        return out

    return ev(f)[0]
