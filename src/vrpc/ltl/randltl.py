"""Seeded random formulas and lasso words, for property tests and benchmarks."""

from __future__ import annotations

import random
from collections.abc import Sequence

from vrpc.ltl.syntax import (
    FALSE,
    TRUE,
    And,
    Binary,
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

_UNARY = (Not, Next, Finally, Globally)
_BINARY: tuple[type[Binary], ...] = (Xor, Implies, Equiv, Until, Release, WeakUntil, StrongRelease)


def random_formula(rng: random.Random, aps: Sequence[str], size: int) -> Formula:
    """A random formula with about ``size`` nodes over ``aps``, using every operator.

    Args:
        rng: The random source (seed it).
        aps: Proposition names.
        size: Target number of nodes (>= 1).
    """
    if size <= 1:
        r = rng.random()
        if r < 0.05:
            return TRUE if rng.random() < 0.5 else FALSE
        return Prop(rng.choice(list(aps)))
    if size == 2 or rng.random() < 0.35:
        return rng.choice(_UNARY)(random_formula(rng, aps, size - 1))
    k = rng.randrange(len(_BINARY) + 2)
    left = rng.randint(1, size - 2)
    a = random_formula(rng, aps, left)
    b = random_formula(rng, aps, size - 1 - left)
    if k == len(_BINARY):
        return And((a, b))
    if k == len(_BINARY) + 1:
        return Or((a, b))
    return _BINARY[k](a, b)


def random_lasso(
    rng: random.Random, aps: Sequence[str], max_prefix: int = 4, max_cycle: int = 4
) -> tuple[list[frozenset[str]], list[frozenset[str]]]:
    """A random lasso word ``(prefix, cycle)``, non-empty cycle; letters are subsets of ``aps``."""

    def letter() -> frozenset[str]:
        return frozenset(a for a in aps if rng.random() < 0.5)

    prefix = [letter() for _ in range(rng.randint(0, max_prefix))]
    cycle = [letter() for _ in range(rng.randint(1, max_cycle))]
    return prefix, cycle
