"""Automaton size against Spot's on the standard families, tautologies, the translation budget."""

from __future__ import annotations

import random

import pytest

from vrpc.errors import SpecError
from vrpc.ltl import BudgetExceeded, holds, parse, random_formula, random_lasso, translate
from vrpc.ltl.patterns import DAC, EH, SB
from vrpc.ltl.translation import formula_aps

FAMILIES = {"DAC": DAC, "SB": SB, "EH": EH}


def _check_language(text: str, lassos: int, seed: int) -> int:
    f = parse(text)
    aut = translate(f)
    aps = list(formula_aps(f))
    rng = random.Random(seed)
    for _ in range(lassos):
        prefix, cycle = random_lasso(rng, aps, 4, 4)
        assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle), (text, prefix, cycle)
    return len(aut.states)


@pytest.mark.parametrize("family", sorted(FAMILIES))
def test_family_no_larger_than_spot(family: str) -> None:
    """Each family in total no larger than Spot 2.9.4's ``ltl2tgba -B``, no formula more than one
    state above it, and every automaton agrees with the semantics on random lassos."""
    total = spot_total = 0
    for i, (text, spot) in enumerate(FAMILIES[family]):
        n = _check_language(text, 80, i)
        assert n <= spot + 1, (text, n, spot)
        total += n
        spot_total += spot
    assert total <= spot_total


@pytest.mark.parametrize(
    "text",
    [
        "(Xp0 U Xp1) | !X(p0 U p1)",  # the tautology of the issue: Spot and ltl2ba give 1 state
        "(Xp0 U p1) | !X(p0 U (p0 & p1))",
        "G(p0 | (Xp1 & X!p1))",
        "GFa | FG!a",
        "(a U b) | (!a R !b)",
        "X(a W b) | XF(!a & !b)",
    ],
)
def test_tautologies_and_their_kin_are_one_state(text: str) -> None:
    aut = translate(text)
    assert len(aut.states) == 1
    f = parse(text)
    rng = random.Random(1)
    for _ in range(100):
        prefix, cycle = random_lasso(rng, list(formula_aps(f)))
        assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle)


def test_obligations_become_small_deterministic_automata() -> None:
    # Absence after q until r (Dwyer): an obligation, minimised as a weak deterministic automaton.
    aut = translate("G((q & !r) -> (!p W r))")
    for q in aut.states:
        for letter in ({"q"}, {"r"}, {"p", "q"}, set()):
            assert len(aut.successors(q, letter)) <= 1
    assert len(aut.states) == 2


def test_random_formulas_over_six_propositions() -> None:
    rng = random.Random(31)
    aps = [f"p{i}" for i in range(6)]
    for _ in range(60):
        f = random_formula(rng, aps, rng.randint(6, 16))
        aut = translate(f)
        for _ in range(40):
            prefix, cycle = random_lasso(rng, aps, 4, 4)
            assert aut.accepts(prefix, cycle) == holds(f, prefix, cycle)


def test_budget_stops_exponential_formulas_with_one_clear_error() -> None:
    text = " & ".join(f"F p{i}" for i in range(1, 11))  # 1024 states
    with pytest.raises(BudgetExceeded) as info:
        translate(text, max_states=100)
    msg = str(info.value)
    assert msg.startswith("the automaton of this formula exceeds 100 states (after ")
    assert msg.endswith(" s); simplify or raise --max-states")
    assert isinstance(info.value, SpecError)
    gf = " & ".join(f"GF p{i}" for i in range(1, 18))
    with pytest.raises(BudgetExceeded):
        translate(gf)
    with pytest.raises(BudgetExceeded):
        translate(text, max_seconds=1e-6)
    assert len(translate(" & ".join(f"F p{i}" for i in range(1, 6))).states) == 32


def test_deep_next_chains_translate() -> None:
    aut = translate("X" * 700 + " a")
    assert len(aut.states) == 702
    assert aut.accepts([set()] * 700 + [{"a"}], [set()])
    assert not aut.accepts([set()] * 700, [set()])


def test_bad_budgets_are_errors() -> None:
    with pytest.raises(SpecError, match="at least 1"):
        translate("a", max_states=0)
    with pytest.raises(SpecError, match="positive"):
        translate("a", max_seconds=0.0)


def test_too_deep_formulas_are_spec_errors() -> None:
    with pytest.raises(SpecError, match="nested too deeply"):
        translate("X" * 3000 + " a")
    from vrpc.ltl import ConstrainedTask

    with pytest.raises(SpecError, match="nested too deeply"):
        ConstrainedTask.parse("G" * 3000 + " can@RoomA")
