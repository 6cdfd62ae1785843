"""LTL → Büchi translation of vrpc.ltl, checked against the LTL semantics on lasso words."""

from __future__ import annotations

import random
import time

import pytest

from vrpc.ltl import (
    Guard,
    holds,
    parse,
    random_formula,
    random_lasso,
    read_hoa,
    to_spot,
    translate,
)
from vrpc.ltl.formats import write_dot, write_hoa, write_never
from vrpc.ltl.syntax import And, Binary, Not, Or, children

APS = ["a", "b", "c", "d"]

# formula, states of ltl2ba 1.3, states of Spot 2.9 ltl2tgba -B (from the issue).
SIZE_TABLE = [
    ("GF a & GF b", 3, 3),
    ("GF a & GF b & GF c & GF d", 5, 5),
    ("F(a & X F(b & X F c))", 4, 4),
    ("F(a & F(b & F c)) | F(b & F(a & F c))", 5, 5),
    ("G(a -> F b)", 2, 2),
    ("a U (b U c)", 3, 3),
    ("G !c & F a & F b", 4, 4),
    ("GF a -> GF b", 5, 4),
    ("FG a", 2, 2),
    ("G(a -> X(!a U b))", 3, 3),
    ("F e1 & GF(e2 & F e3) & (!e3 U e4) & G !e5", 11, 6),
]


def _operators(f: object) -> set[str]:
    out = {type(f).__name__}
    for c in children(f):  # type: ignore[arg-type]
        out |= _operators(c)
    return out


def _formulas(seed: int, count: int) -> list:
    rng = random.Random(seed)
    return [random_formula(rng, APS, rng.randint(3, 14)) for _ in range(count)]


def test_random_formulas_accept_exactly_their_models() -> None:
    rng = random.Random(2024)
    formulas = _formulas(11, 320)
    used = set().union(*(_operators(f) for f in formulas))
    assert used >= {
        "Not",
        "Next",
        "Finally",
        "Globally",
        "And",
        "Or",
        "Xor",
        "Implies",
        "Equiv",
        "Until",
        "Release",
        "WeakUntil",
        "StrongRelease",
        "Prop",
        "Const",
    }
    checked = 0
    for f in formulas:
        aut = translate(f)
        assert aut.initial == frozenset({0})
        for _ in range(50):
            prefix, cycle = random_lasso(rng, APS)
            assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle), (
                to_spot(f),
                prefix,
                cycle,
            )
            checked += 1
    assert checked >= 300 * 50


def test_larger_random_formulas() -> None:
    rng = random.Random(5)
    for _ in range(40):
        f = random_formula(rng, APS, rng.randint(15, 25))
        aut = translate(f)
        for _ in range(25):
            prefix, cycle = random_lasso(rng, APS, 5, 5)
            assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle), to_spot(f)


def test_hoa_round_trip_keeps_the_language() -> None:
    rng = random.Random(99)
    for f in _formulas(12, 120):
        aut = translate(f)
        text = write_hoa(aut, to_spot(f))
        back = read_hoa(text)[0]
        assert back.aps == aut.aps and back.initial == aut.initial
        assert back.accepting == aut.accepting and len(back.states) == len(aut.states)
        assert write_hoa(back, to_spot(f)) == text
        for _ in range(20):
            prefix, cycle = random_lasso(rng, APS)
            assert back.accepts(prefix, cycle) == aut.accepts(prefix, cycle)


def test_hoa_reader_features() -> None:
    text = """HOA: v1
/* a hand-written automaton: GF a with an alias, two start states */
States: 3
Start: 0
Start: 2
AP: 2 "a" "b"
Alias: @a 0
acc-name: Buchi
Acceptance: 1 Inf(0)
--BODY--
State: 0 "wait"
[!@a] 0
[@a | (0 & 1)] 1
State: 1 {0}
[t] 0
State: 2
[f] 1
--END--
HOA: v1
States: 1
Start: 0
AP: 1 "p"
Acceptance: 0 t
--BODY--
State: 0
[0] 0
--END--
"""
    first, second = read_hoa(text)
    assert first.initial == frozenset({0, 2}) and first.accepting == frozenset({1})
    assert first.accepts([], [{"a"}, set()]) and not first.accepts([{"a"}], [set()])
    assert first.edges[2] == ()
    assert second.accepting == frozenset({0}) and second.accepts([], [{"p"}])
    from vrpc.errors import SpecError

    with pytest.raises(SpecError):
        read_hoa(
            "HOA: v1\nStates: 1\nStart: 0\nAP: 0\nAcceptance: 2 Inf(0)&Inf(1)\n--BODY--\n--END--\n"
        )
    with pytest.raises(SpecError):
        read_hoa(
            "HOA: v1\nStates: 1\nStart: 0\nAP: 0\nAcceptance: 1 Inf(0)\n"
            "--BODY--\nState: 0\n[t] 0 {0}\n--END--\n"
        )


@pytest.mark.parametrize(("text", "ltl2ba", "spot"), SIZE_TABLE)
def test_size_table(text: str, ltl2ba: int, spot: int) -> None:
    t0 = time.perf_counter()
    aut = translate(text)
    elapsed = time.perf_counter() - t0
    assert len(aut.states) <= ltl2ba
    assert len(aut.states) <= spot  # what this translator reaches; a regression guard
    assert elapsed < 0.5  # the benchmark checks the 50 ms target on a quiet machine
    f = parse(text)
    rng = random.Random(len(text))
    aps = sorted(aut.aps)
    for _ in range(200):
        prefix, cycle = random_lasso(rng, aps)
        assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle)


@pytest.mark.parametrize(
    "text", ["a & !a", "G a & F !a", "false", "G(a) & G(!a)", "F(a & X false)", "(a U b) & G !b"]
)
def test_unsatisfiable_formulas_give_the_empty_language(text: str) -> None:
    aut = translate(text)
    assert aut.is_empty()
    st = aut.stats()
    assert st["empty"] is True and st["states"] == 1 and st["edges"] == 0
    assert st["acceptance"] == "Buchi"


def test_satisfiable_formulas_are_not_empty() -> None:
    for f in _formulas(13, 60):
        aut = translate(f)
        # A satisfiable formula has a model among small lassos, almost always: check both ways.
        if not aut.is_empty():
            continue
        rng = random.Random(1)
        for _ in range(50):
            prefix, cycle = random_lasso(rng, APS)
            assert not holds(f, prefix, cycle)


def test_guards_are_sets_of_cubes() -> None:
    aut = translate("G((a & b) | (!a & c) -> X d)")
    for es in aut.edges.values():
        for g, _ in es:
            assert isinstance(g, Guard) and not g.is_false
            for cube in g.cubes:
                assert cube.pos.isdisjoint(cube.neg)
    multi = [g for es in aut.edges.values() for g, _ in es if len(g.cubes) > 1]
    assert multi, "a disjunctive guard keeps all its cubes"


def test_successors_and_letter_semantics() -> None:
    aut = translate("a & X b")
    (q0,) = aut.initial
    assert aut.successors(q0, {"b"}) == frozenset()
    (q1,) = aut.successors(q0, {"a"})
    assert aut.successors(q1, {"b", "zzz"})  # propositions outside aps are ignored


def test_with_exclusions() -> None:
    f = parse("GF(r1 & a) & GF r2 & G(r1 | r2 | r3 -> F b)")
    aut = translate(f)
    groups = [{"r1", "r2", "r3"}]
    ex = aut.with_exclusions(groups)
    assert len(ex.states) <= len(aut.states)
    for es in ex.edges.values():
        for g, _ in es:
            for cube in g.cubes:
                assert len(cube.pos & groups[0]) <= 1
    rng = random.Random(3)
    aps = list(aut.aps)

    def letter() -> frozenset[str]:
        room = rng.choice(["r1", "r2", "r3", None])
        rest = {p for p in ("a", "b") if rng.random() < 0.5}
        return frozenset(rest | ({room} if room else set()))

    agree = 0
    for _ in range(400):
        prefix = [letter() for _ in range(rng.randint(0, 3))]
        cycle = [letter() for _ in range(rng.randint(1, 4))]
        got = ex.accepts(prefix, cycle)
        assert got == aut.accepts(prefix, cycle) == holds(f, prefix, cycle)
        agree += got
    assert agree > 0
    assert aps == list(ex.aps)
    # Exclusions that make the task impossible empty the language.
    assert translate("GF (a & b)").with_exclusions([{"a", "b"}]).is_empty()


def test_never_claim_and_dot() -> None:
    aut = translate("G(a -> X(!a U b))")
    never = write_never(aut, "G(a -> X(!a U b))")
    lines = never.splitlines()
    assert lines[0].startswith("never {") and lines[-1] == "}"
    assert lines[1] in ("accept_init:", "T0_init:")
    assert never.count("accept_") >= len(aut.accepting)
    assert "&&" in never and "goto" in never
    empty = write_never(translate("a & !a"))
    assert "false;" in empty
    dot = write_dot(aut, "x")
    assert dot.count("doublecircle") == len(aut.accepting)
    assert dot.startswith('digraph "x"')


def test_formula_variety_is_real() -> None:
    formulas = _formulas(11, 320)
    assert sum(isinstance(f, And | Or | Binary | Not) for f in formulas) > 150


def test_many_propositions_fallback_is_exact() -> None:
    # 13 propositions: above the letter-level limit, the unreduced automaton is kept.
    text = (
        "F e1 & GF(e2 & F e3) & (!e3 U e4) & G !e5 & G(e6 -> F e7) & (!e8 U e9) & F(e10 & e11) "
        "& G !e12 & GF e13"
    )
    f = parse(text)
    aut = translate(f)
    aps = sorted(aut.aps)
    assert len(aps) == 13
    rng = random.Random(8)
    accepted = 0
    for _ in range(150):
        prefix, cycle = random_lasso(rng, aps)
        prefix = [x - {"e5", "e12"} for x in prefix]
        cycle = [x - {"e5", "e12"} for x in cycle]
        got = aut.accepts(prefix, cycle)
        assert got == holds(f, prefix, cycle)
        accepted += got
    assert accepted > 0
    ex = aut.with_exclusions([{"e1", "e2", "e3"}])
    for es in ex.edges.values():
        for g, _ in es:
            assert all(len(c.pos & {"e1", "e2", "e3"}) <= 1 for c in g.cubes)


@pytest.mark.parametrize(
    "text",
    [
        "GF a | GF b",
        "FG a & FG b",
        "(a U b) | (a U c)",
        "(a R b) | (c R b)",
        "(a W b) | (a W c)",
        "FG !a | GF b",
        "GF(a & F b)",
        "FG(a | G b)",
        "a U F b",
        "a R G b",
        "X GF a",
        "F(a U b)",
        "G(a R b)",
        "F(a M b)",
        "G(a W b)",
        "a W G b",
        "!(b M F c)",
        "c W G !(!b W a U c)",
        "G(a -> F b) & GF a & F(b & G c)",
        "(a U b) & (c U b)",
        "F a & G(a -> X(b U c)) & G !(b & c)",
    ],
)
def test_rewriting_rules_keep_the_language(text: str) -> None:
    f = parse(text)
    aut = translate(f)
    rng = random.Random(sum(map(ord, text)))
    for _ in range(300):
        prefix, cycle = random_lasso(rng, ["a", "b", "c"])
        assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle)


def test_letter_sets_and_cube_cover() -> None:
    from vrpc.ltl.reduce import Letters

    rng = random.Random(17)
    for k in range(0, 6):
        L = Letters(k)
        for i in range(k):
            assert L.masks[i] == sum(1 << s for s in range(1 << k) if (s >> i) & 1)
        for _ in range(40):
            bits = rng.getrandbits(1 << k)
            dc = rng.getrandbits(1 << k) & ~bits if rng.random() < 0.5 else 0
            cubes = L.cover(bits, dc)
            union = 0
            for pos, neg in cubes:
                assert pos & neg == 0
                cb = L.cube(pos, neg)
                assert cb & ~(bits | dc) == 0  # never outside the set and its don't-cares
                union |= cb
            assert bits & ~union == 0  # covers every letter of the set
