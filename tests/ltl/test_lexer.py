"""Spot's lexer: words cut as Spot cuts them, quoting, bare names."""

from __future__ import annotations

import pytest

from vrpc.errors import SpecError
from vrpc.ltl import (
    And,
    AtProp,
    Finally,
    Globally,
    Implies,
    Next,
    Not,
    Prop,
    Until,
    is_bare_name,
    is_reserved_word,
    parse,
    quote_name,
    to_spot,
    unsplit,
)
from vrpc.ltl.patterns import DAC, EH, SB
from vrpc.ltl.syntax import TRUE, Formula

p0, p1 = Prop("p0"), Prop("p1")


@pytest.mark.parametrize(
    ("text", "tree"),
    [
        ("Fp0", Finally(p0)),
        ("G!p0", Globally(Not(p0))),
        ("XFp1", Next(Finally(p1))),
        ("GFa", Globally(Finally(Prop("a")))),
        ("F0", Prop("F0")),  # F followed by a digit: a proposition
        ("X1a", Prop("X1a")),
        ("GF0", Globally(Prop("F0"))),
        ("FireExit", Finally(Prop("ireExit"))),
        ('"FireExit"', Prop("FireExit")),
        ('"Fp0"', Prop("Fp0")),
        ("F_x", Finally(Prop("_x"))),
        ("aUb", Prop("aUb")),  # an operand: one word
        ("a Ub", Until(Prop("a"), Prop("b"))),  # after an operand, U starts the operator
        ("(a)U(b)", Until(Prop("a"), Prop("b"))),
        ("Ua", Prop("Ua")),
        ("xorb", Prop("xorb")),
        ("TRUE & True", And((TRUE, TRUE))),
        ("Hall & Office & Yard", And((Prop("Hall"), Prop("Office"), Prop("Yard")))),
        ("nurse@FirstAid", AtProp("nurse", ("FirstAid",))),
        ("F nurse@(FirstAid | GF)", Finally(AtProp("nurse", ("FirstAid", "GF")))),
        ("Fp0 -> (!p1 U p0)", Implies(Finally(p0), Until(Not(p1), p0))),
    ],
)
def test_words_are_cut_as_spot_cuts_them(text: str, tree: Formula) -> None:
    assert parse(text) == tree


@pytest.mark.parametrize(("text", "column"), [("a b", 2), ("U a", 0), ("a & xor", 4), ("FU", 1)])
def test_operator_words_are_never_propositions(text: str, column: int) -> None:
    with pytest.raises(SpecError) as info:
        parse(text)
    assert info.value.column == column


def test_spot_patterns_read_as_their_spaced_forms() -> None:
    """Each pattern as Spot prints it is the same formula as written with spaces and brackets,
    and vrpc prints it back exactly as Spot does."""
    for text, _states in DAC + SB + EH:
        f = parse(text)
        assert to_spot(f) == text
        assert parse(_spaced(f)) == f, _spaced(f)


def _spaced(f: Formula) -> str:
    """A fully bracketed, spaced rendering (``F ( p0 )``), independent of the Spot-style printer."""
    from vrpc.ltl.syntax import Binary, Const, Or

    if isinstance(f, Const):
        return "true" if f.value else "false"
    if isinstance(f, Prop):
        return quote_name(f.name)
    if isinstance(f, Not | Next | Finally | Globally):
        op = {Not: "!", Next: "X", Finally: "F", Globally: "G"}[type(f)]
        return f"{op} ( {_spaced(f.arg)} )"
    if isinstance(f, And | Or):
        op = " && " if isinstance(f, And) else " || "
        return "( " + op.join(_spaced(a) for a in f.args) + " )"
    assert isinstance(f, Binary)
    op = to_spot(type(f)(Prop("a"), Prop("b"))).split()[1]
    return f"( {_spaced(f.left)} {op} {_spaced(f.right)} )"


@pytest.mark.parametrize(
    ("name", "bare", "reserved"),
    [
        ("can", True, False),
        ("RoomA", True, False),
        ("Hall", True, False),
        ("F0", True, False),
        ("x_1", True, False),
        ("FireExit", False, False),
        ("Fp0", False, False),
        ("GoalRoom", False, False),
        ("F", False, True),
        ("GF", False, True),
        ("XXG", False, True),
        ("U", False, True),
        ("V", False, True),
        ("xor", False, True),
        ("true", False, True),
        ("FALSE", False, True),
        ("two words", False, False),
        ("", False, False),
    ],
)
def test_bare_names(name: str, bare: bool, reserved: bool) -> None:
    assert is_bare_name(name) is bare
    assert is_reserved_word(name) is reserved
    if name:
        assert parse(quote_name(name)) == Prop(name)
    if bare:
        assert parse(name) == Prop(name)


def test_unsplit_finds_the_word_that_was_cut() -> None:
    assert unsplit("GF FireExit & F can", "ireExit") == "FireExit"
    assert unsplit("GXFoo", "oo") == "GXFoo"
    assert unsplit("F can", "can") is None
    assert unsplit("GF can", "an") is None
