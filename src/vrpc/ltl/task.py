"""Constrained tasks: ``class@Region`` atoms split off into plain LTL and a binding table.

This is the paper's labelling ``L_X^B`` with its ``bind`` map: every constrained proposition
``doctor@(RoomB | RoomC)`` becomes a plain proposition of the automaton, and the binding table says
which object class it stands for and in which regions that object must be.
"""

from __future__ import annotations

from collections.abc import Mapping
from dataclasses import dataclass
from types import MappingProxyType

from vrpc.errors import SpecError
from vrpc.ltl.parser import parse
from vrpc.ltl.printer import mangle
from vrpc.ltl.syntax import (
    And,
    AtProp,
    Binary,
    Finally,
    Formula,
    Globally,
    Next,
    Not,
    Or,
    Prop,
    atoms,
    children,
)


@dataclass(frozen=True)
class Binding:
    """What a plain proposition of a constrained task stands for.

    Attributes:
        prop: The plain proposition in the task's formula.
        cls: The object class, e.g. ``"doctor"``.
        regions: Allowed regions of the object, ``()`` for an unconstrained target.
        text: The display form, e.g. ``"doctor@(RoomB|RoomC)"``.
    """

    prop: str
    cls: str
    regions: tuple[str, ...]
    text: str


def _substitute(f: Formula, table: Mapping[AtProp, str]) -> Formula:
    if isinstance(f, AtProp):
        return Prop(table[f])
    if not children(f):
        return f
    if isinstance(f, Not | Next | Finally | Globally):
        return type(f)(_substitute(f.arg, table))
    if isinstance(f, And | Or):
        return type(f)(tuple(_substitute(a, table) for a in f.args))
    assert isinstance(f, Binary)
    return type(f)(_substitute(f.left, table), _substitute(f.right, table))


def _constrained_atoms(f: Formula) -> list[AtProp]:
    out: list[AtProp] = []
    stack = [f]
    while stack:
        g = stack.pop()
        if isinstance(g, AtProp):
            if g not in out:
                out.append(g)
        else:
            stack.extend(reversed(children(g)))
    return out


@dataclass(frozen=True)
class ConstrainedTask:
    """A task formula split into plain LTL and bindings.

    Attributes:
        text: The task as written.
        formula: The formula over plain propositions.
        bindings: Plain proposition → :class:`Binding`, for the ``class@...`` atoms only.
    """

    text: str
    formula: Formula
    bindings: Mapping[str, Binding]

    def __hash__(self) -> int:
        return hash((self.text, self.formula))

    @staticmethod
    def parse(text: str) -> ConstrainedTask:
        """Parse a task such as ``GF nurse@RoomA & GF doctor@(RoomB | RoomC) & GF can``.

        A ``class@...`` atom becomes the plain proposition ``class`` when that class occurs with one
        constraint set only and not also bare; otherwise each constraint set gets its own
        identifier, e.g. ``doctor_at_RoomB_RoomC``. Bare identifiers stay plain propositions.

        Raises:
            SpecError: If ``text`` is not a formula.
        """
        f = parse(text)
        ats = _constrained_atoms(f)
        plain = {a for a in atoms(f) if "@" not in a} - {a.name for a in ats}
        by_class: dict[str, set[frozenset[str]]] = {}
        for a in ats:
            by_class.setdefault(a.cls, set()).add(frozenset(a.regions))
        taken = set(plain)
        table: dict[AtProp, str] = {}
        set_name: dict[tuple[str, frozenset[str]], str] = {}
        for a in ats:
            key = (a.cls, frozenset(a.regions))
            if key in set_name:
                table[a] = set_name[key]
                continue
            if len(by_class[a.cls]) == 1 and a.cls not in taken:
                name = a.cls
            else:
                base = mangle(AtProp(a.cls, tuple(sorted(a.regions))))
                name, k = base, 2
                while name in taken:
                    name, k = f"{base}_{k}", k + 1
            taken.add(name)
            set_name[key] = name
            table[a] = name
        bindings: dict[str, Binding] = {}
        for a in ats:  # the first spelling of each constraint set is its display form
            bindings.setdefault(table[a], Binding(table[a], a.cls, a.regions, a.name))
        try:
            plain_formula = _substitute(f, table)
        except RecursionError:
            raise SpecError("formula nested too deeply", text[:60]) from None
        return ConstrainedTask(text, plain_formula, MappingProxyType(bindings))
