"""Parser, printers and constrained tasks of vrpc.ltl."""

from __future__ import annotations

import random

import pytest

from vrpc.errors import SpecError
from vrpc.ltl import (
    And,
    AtProp,
    ConstrainedTask,
    Equiv,
    Finally,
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
    atoms,
    holds,
    parse,
    random_formula,
    to_latex,
    to_spin,
    to_spot,
)
from vrpc.ltl.syntax import FALSE, TRUE, Formula

a, b, c = Prop("a"), Prop("b"), Prop("c")

HOSPITAL = "GF nurse@RoomA & GF doctor@(RoomB | RoomC) & GF can"
OFFICE = (
    "F(water & X F(bag & X F human@(AreaA | AreaB))) | "
    "F(bag & X F(water & X F human@(AreaA | AreaB)))"
)


@pytest.mark.parametrize(
    ("text", "tree"),
    [
        ("a & b | c", Or((And((a, b)), c))),
        ("a | b & c", Or((a, And((b, c))))),
        ("a & b & c", And((a, b, c))),
        ("a & (b & c)", And((a, And((b, c))))),
        ("a -> b -> c", Implies(a, Implies(b, c))),
        ("a <-> b -> c", Equiv(a, Implies(b, c))),
        ("a xor b xor c", Xor(Xor(a, b), c)),
        ("a | b xor c", Or((a, Xor(b, c)))),
        ("a xor b & c", Xor(a, And((b, c)))),
        ("a U b U c", Until(a, Until(b, c))),
        ("a U b & c", And((Until(a, b), c))),
        ("!a U b", Until(Not(a), b)),
        ("G a U b", Until(Globally(a), b)),
        ("F a -> G b", Implies(Finally(a), Globally(b))),
        ("X X a", Next(Next(a))),
        ("GF a", Globally(Finally(a))),
        ("[]<>a", Globally(Finally(a))),
        ("a R b W c M a", Release(a, WeakUntil(b, StrongRelease(c, a)))),
        ("a V b", Release(a, b)),
        ("a && b || !c", Or((And((a, b)), Not(c)))),
        ("a /\\ b \\/ c", Or((And((a, b)), c))),
        ("a => b <=> c", Implies(a, Equiv(b, c))),
        ("a ^ b", Xor(a, b)),
        ("true & 1 | false | 0", Or((And((TRUE, TRUE)), FALSE, FALSE))),
        ('"two words" & b', And((Prop("two words"), b))),
        ("RoomA & e1", And((Prop("RoomA"), Prop("e1")))),
        ("doctor@RoomB", AtProp("doctor", ("RoomB",))),
        ("doctor@(RoomB | RoomC)", AtProp("doctor", ("RoomB", "RoomC"))),
        ("doctor @ ( RoomB || RoomC )", AtProp("doctor", ("RoomB", "RoomC"))),
        ("F doctor@RoomB & a", And((Finally(AtProp("doctor", ("RoomB",))), a))),
    ],
)
def test_parse_precedence_and_spellings(text: str, tree: Formula) -> None:
    assert parse(text) == tree


@pytest.mark.parametrize(
    ("text", "column", "words"),
    [
        ("(a & b", 0, "never closed"),
        ("a & b)", 5, "without '('"),
        ("G(a U (b)", 1, "never closed"),
        ("a $ b", 2, "unknown token"),
        ("a & ", 4, "expected a formula"),
        ("   ", 0, "empty formula"),
        ("doctor@()", 8, "empty region list"),
        ("doctor@(A | )", 12, "region name"),
        ("doctor@", 6, "region"),
        ("a b", 2, "unexpected"),
        ("()", 1, "empty parentheses"),
        ('"open', 0, "unterminated"),
    ],
)
def test_bad_input_has_column_and_caret(text: str, column: int, words: str) -> None:
    with pytest.raises(SpecError) as info:
        parse(text)
    err = info.value
    assert err.column == column
    assert words in err.reason
    lines = err.caret().splitlines()
    assert lines[0] == text
    assert lines[1] == " " * column + "^"


def test_empty_formula() -> None:
    with pytest.raises(SpecError, match="empty formula"):
        parse("")


def _random_tree(rng: random.Random, depth: int) -> Formula:
    """Random trees with n-ary and/or, nested same-operator children, odd names."""
    names = ["a", "b", "RoomA", "two words", "F", "x_1", "FireExit", "Fp0", "F0", "U", "xor"]
    names += ["True", "Hall", "GF"]
    if depth == 0 or rng.random() < 0.2:
        r = rng.random()
        if r < 0.1:
            return TRUE if rng.random() < 0.5 else FALSE
        if r < 0.25:
            regs = tuple(rng.sample(["RoomA", "RoomB", "Area C"], rng.randint(1, 3)))
            return AtProp(rng.choice(["doctor", "can"]), regs)
        return Prop(rng.choice(names))
    kind = rng.randrange(13)
    if kind < 4:
        return [Not, Next, Finally, Globally][kind](_random_tree(rng, depth - 1))
    if kind < 6:
        args = tuple(_random_tree(rng, depth - 1) for _ in range(rng.randint(2, 3)))
        return And(args) if kind == 4 else Or(args)
    cls = [Xor, Implies, Equiv, Until, Release, WeakUntil, StrongRelease][kind - 6]
    return cls(_random_tree(rng, depth - 1), _random_tree(rng, depth - 1))


def test_print_then_parse_is_identity() -> None:
    rng = random.Random(7)
    for _ in range(600):
        f = _random_tree(rng, 5)
        assert parse(to_spot(f)) == f, to_spot(f)
    for _ in range(300):
        f = random_formula(rng, ["a", "b", "c", "d"], rng.randint(1, 20))
        assert parse(to_spot(f)) == f


def test_spot_printer_writes_as_spot_does() -> None:
    assert to_spot(parse("(a & b) | c")) == "(a & b) | c"
    assert to_spot(parse("G(F(a))")) == "GFa"
    assert to_spot(parse("G(a -> X(!a U b))")) == "G(a -> X(!a U b))"
    assert to_spot(parse("(a -> b) -> c")) == "(a -> b) -> c"
    assert to_spot(parse("a xor (b xor c)")) == "a xor (b xor c)"
    assert to_spot(parse("F p0 -> (!p1 U p0)")) == "Fp0 -> (!p1 U p0)"
    assert to_spot(parse("X true & F false")) == "X(1) & F(0)"  # X1 would be a proposition
    assert to_spot(Finally(Prop("FireExit"))) == 'F"FireExit"'
    assert to_spot(Globally(Prop("F0"))) == "GF0"
    assert to_spot(AtProp("nurse", ("FirstAid", "Room B"))) == 'nurse@(FirstAid | "Room B")'


def test_spin_and_latex() -> None:
    f = parse("G(a -> X(!a U b)) & (c W a) & (a M b) & (a xor b) & (a R b)")
    s = to_spin(f)
    assert "[]" in s and "V" in s and "W" not in s and "M" not in s and "xor" not in s
    assert to_spin(parse("F doctor@(RoomB|RoomC)")) == "<> doctor_at_RoomB_RoomC"
    with pytest.raises(SpecError):
        to_spin(parse('"not spin"'))
    tex = to_latex(parse("G F a_1 & (b U c)"))
    assert r"\mathsf{G}" in tex and r"\mathit{a\_1}" in tex and r"\mathsf{U}" in tex


def test_atoms() -> None:
    assert atoms(parse(HOSPITAL)) == {"nurse@RoomA", "doctor@(RoomB|RoomC)", "can"}
    assert atoms(parse("true U a")) == {"a"}


def test_hospital_task_bindings() -> None:
    t = ConstrainedTask.parse(HOSPITAL)
    assert to_spot(t.formula) == "GFnurse & GFdoctor & GFcan"
    assert set(t.bindings) == {"nurse", "doctor"}
    d = t.bindings["doctor"]
    assert (d.prop, d.cls, d.regions, d.text) == (
        "doctor",
        "doctor",
        ("RoomB", "RoomC"),
        "doctor@(RoomB|RoomC)",
    )
    assert t.bindings["nurse"].regions == ("RoomA",)
    assert atoms(t.formula) == {"nurse", "doctor", "can"}


def test_office_task_bindings() -> None:
    t = ConstrainedTask.parse(OFFICE)
    assert set(t.bindings) == {"human"}
    assert t.bindings["human"].regions == ("AreaA", "AreaB")
    assert atoms(t.formula) == {"water", "bag", "human"}


def test_class_with_two_constraint_sets_gets_distinct_names() -> None:
    t = ConstrainedTask.parse(
        "F doctor@(RoomB | RoomC) & F doctor@RoomA & G(doctor@(RoomC|RoomB) -> F a)"
    )
    assert set(t.bindings) == {"doctor_at_RoomB_RoomC", "doctor_at_RoomA"}
    assert t.bindings["doctor_at_RoomA"].regions == ("RoomA",)
    # The same set in another order is the same proposition.
    assert atoms(t.formula) == {"doctor_at_RoomB_RoomC", "doctor_at_RoomA", "a"}
    # A class used bare and constrained keeps the bare one plain.
    t2 = ConstrainedTask.parse("F doctor & F doctor@RoomA")
    assert set(t2.bindings) == {"doctor_at_RoomA"}
    assert atoms(t2.formula) == {"doctor", "doctor_at_RoomA"}


def test_holds_on_hand_made_words() -> None:
    A, B, E = frozenset({"a"}), frozenset({"b"}), frozenset()
    assert holds(parse("GF a"), [], [A, E])
    assert not holds(parse("FG a"), [], [A, E])
    assert holds(parse("FG a"), [E, E], [A])
    assert holds(parse("a U b"), [A, A], [B])
    assert not holds(parse("a U b"), [A, E], [B])
    assert holds(parse("a W b"), [], [A])
    assert not holds(parse("a U b"), [], [A])
    assert holds(parse("b R a"), [], [A])
    assert not holds(parse("a M b"), [], [B])
    assert holds(parse("X b"), [A, B], [E])
    assert holds(parse("G(a -> X b)"), [A, B, A, B], [E])
    with pytest.raises(SpecError):
        holds(parse("a"), [A], [])


def test_too_deep_nesting_is_a_spec_error() -> None:
    with pytest.raises(SpecError, match="nested too deeply"):
        parse("(" * 5000 + "a" + ")" * 5000)
