"""The LTL syntax tree: frozen, hashable nodes.

A formula is a tree of :class:`Formula` nodes. ``&`` and ``|`` are n-ary (``a & b & c`` is one
:class:`And` with three arguments; a parenthesised ``a & (b & c)`` stays nested), every other binary
operator is binary with Spot's associativity (``->``, ``<->``, ``U``, ``R``, ``W``, ``M`` to the
right, ``xor`` to the left).
"""

from __future__ import annotations

from dataclasses import dataclass


@dataclass(frozen=True)
class Formula:
    """Base class of every LTL syntax-tree node."""


@dataclass(frozen=True)
class Const(Formula):
    """``true`` or ``false``."""

    value: bool


@dataclass(frozen=True)
class Prop(Formula):
    """A plain atomic proposition, e.g. ``can`` or ``"two words"``."""

    name: str


@dataclass(frozen=True)
class AtProp(Formula):
    """A constrained proposition ``cls@Region`` or ``cls@(RegionA | RegionB)``.

    It holds where the robot reaches an instance of ``cls`` located in one of ``regions``.
    """

    cls: str
    regions: tuple[str, ...]

    @property
    def name(self) -> str:
        """The display form, also its proposition name: ``doctor@(RoomB|RoomC)``."""
        if len(self.regions) == 1:
            return f"{self.cls}@{self.regions[0]}"
        return f"{self.cls}@({'|'.join(self.regions)})"


@dataclass(frozen=True)
class Not(Formula):
    """``!arg``."""

    arg: Formula


@dataclass(frozen=True)
class Next(Formula):
    """``X arg``."""

    arg: Formula


@dataclass(frozen=True)
class Finally(Formula):
    """``F arg`` (eventually)."""

    arg: Formula


@dataclass(frozen=True)
class Globally(Formula):
    """``G arg`` (always)."""

    arg: Formula


@dataclass(frozen=True)
class And(Formula):
    """``args[0] & args[1] & ...`` (at least two arguments)."""

    args: tuple[Formula, ...]


@dataclass(frozen=True)
class Or(Formula):
    """``args[0] | args[1] | ...`` (at least two arguments)."""

    args: tuple[Formula, ...]


@dataclass(frozen=True)
class Binary(Formula):
    """Base of the binary operators."""

    left: Formula
    right: Formula


@dataclass(frozen=True)
class Xor(Binary):
    """``left xor right``."""


@dataclass(frozen=True)
class Implies(Binary):
    """``left -> right``."""


@dataclass(frozen=True)
class Equiv(Binary):
    """``left <-> right``."""


@dataclass(frozen=True)
class Until(Binary):
    """``left U right`` (strong until)."""


@dataclass(frozen=True)
class Release(Binary):
    """``left R right`` (weak release)."""


@dataclass(frozen=True)
class WeakUntil(Binary):
    """``left W right``."""


@dataclass(frozen=True)
class StrongRelease(Binary):
    """``left M right``."""


TRUE = Const(True)
FALSE = Const(False)


def children(f: Formula) -> tuple[Formula, ...]:
    """The direct sub-formulas of ``f``."""
    if isinstance(f, Not | Next | Finally | Globally):
        return (f.arg,)
    if isinstance(f, And | Or):
        return f.args
    if isinstance(f, Binary):
        return (f.left, f.right)
    return ()


def atoms(f: Formula) -> frozenset[str]:
    """The proposition names in ``f``; a constrained one by its display form (``doctor@RoomB``)."""
    out: set[str] = set()
    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, Prop | AtProp):
            out.add(g.name)
        else:
            stack.extend(children(g))
    return frozenset(out)


def size(f: Formula) -> int:
    """The number of nodes of ``f``."""
    return 1 + sum(size(c) for c in children(f))
