"""Edge guards: disjunctions of cubes (conjunctions of literals) over proposition names."""

from __future__ import annotations

from collections.abc import Iterable
from collections.abc import Set as AbstractSet
from dataclasses import dataclass


@dataclass(frozen=True)
class Cube:
    """A conjunction of literals: every ``pos`` proposition true, every ``neg`` one false.

    Attributes:
        pos: Propositions that must be true.
        neg: Propositions that must be false.
    """

    pos: frozenset[str] = frozenset()
    neg: frozenset[str] = frozenset()

    def holds(self, letter: AbstractSet[str]) -> bool:
        """Whether the letter (the set of true propositions) satisfies the cube."""
        return self.pos <= letter and self.neg.isdisjoint(letter)

    @property
    def is_true(self) -> bool:
        """Whether the cube has no literal (it holds on every letter)."""
        return not self.pos and not self.neg

    def __str__(self) -> str:
        if self.is_true:
            return "true"
        lits = [(p, p) for p in self.pos] + [(n, "!" + n) for n in self.neg]
        return " & ".join(t for _, t in sorted(lits))


def _cube_key(c: Cube) -> tuple[int, list[str], list[str]]:
    return (len(c.pos) + len(c.neg), sorted(c.pos), sorted(c.neg))


@dataclass(frozen=True)
class Guard:
    """A disjunction of cubes (DNF); no cube means ``false``.

    Attributes:
        cubes: The cubes; the guard holds where any of them does.
    """

    cubes: frozenset[Cube]

    @staticmethod
    def true() -> Guard:
        """The guard that holds on every letter."""
        return Guard(frozenset({Cube()}))

    @staticmethod
    def false() -> Guard:
        """The guard that holds on no letter."""
        return Guard(frozenset())

    @staticmethod
    def of(cubes: Iterable[Cube]) -> Guard:
        """A guard from cubes, dropping contradictory ones and those that another cube covers."""
        cs = {c for c in cubes if c.pos.isdisjoint(c.neg)}
        if len(cs) > 64:  # pairwise subsumption would be slow; duplicates are gone already
            return Guard(frozenset(cs))
        kept = {c for c in cs if not any(d != c and d.pos <= c.pos and d.neg <= c.neg for d in cs)}
        return Guard(frozenset(kept))

    def holds(self, letter: AbstractSet[str]) -> bool:
        """Whether the letter (the set of true propositions) satisfies the guard."""
        return any(c.holds(letter) for c in self.cubes)

    @property
    def is_false(self) -> bool:
        """Whether the guard has no cube."""
        return not self.cubes

    @property
    def is_true(self) -> bool:
        """Whether the guard has a literal-free cube."""
        return any(c.is_true for c in self.cubes)

    def sorted_cubes(self) -> list[Cube]:
        """The cubes in a stable, readable order."""
        return sorted(self.cubes, key=_cube_key)

    def __str__(self) -> str:
        if self.is_false:
            return "false"
        if self.is_true:
            return "true"
        parts = [str(c) for c in self.sorted_cubes()]
        if len(parts) == 1:
            return parts[0]
        return " | ".join(f"({p})" if " & " in p else p for p in parts)
