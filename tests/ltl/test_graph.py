"""The automaton graph helpers on a hand-made automaton whose answers are known."""

import math

from vrpc.ltl.automaton import Buchi
from vrpc.ltl.graph import (
    dead_states,
    edge_propositions,
    is_accepting_sink,
    on_cycle,
    rank_to,
    self_loop_guard,
    steps_to,
    successor_map,
)
from vrpc.ltl.guard import Cube, Guard


def C(pos=(), neg=()):
    return Cube(frozenset(pos), frozenset(neg))


def G(*cubes):
    return Guard(frozenset(cubes))


def toy() -> Buchi:
    """0 -a-> 1 -b-> 2 (accepting, true self-loop); 0 -c-> 3 (a trap, no way out);
    0 stays on !a & !c; 4 is accepting but only reachable from itself through a false edge."""
    edges = {
        0: ((G(C(neg=("a", "c"))), 0), (G(C(pos=("a",))), 1), (G(C(pos=("c",))), 3)),
        1: ((G(C(neg=("b",))), 1), (G(C(pos=("b",)), C(pos=("a", "b"))), 2)),
        2: ((G(C()), 2),),
        3: (),
        4: ((Guard.false(), 4),),
    }
    return Buchi(("a", "b", "c"), (0, 1, 2, 3, 4), frozenset({0}), frozenset({2, 4}), edges)


def test_successors_skip_false_edges_and_cycles_are_found():
    b = toy()
    succ = successor_map(b)
    assert succ[0] == {0, 1, 3} and succ[3] == frozenset() and succ[4] == frozenset()
    assert on_cycle(succ, 0) and on_cycle(succ, 2) and not on_cycle(succ, 3)
    assert not on_cycle(succ, 4)  # its only loop is false


def test_dead_states_cannot_reach_an_accepting_cycle():
    succ = successor_map(toy())
    assert dead_states(succ, frozenset({2, 4})) == {3, 4}


def test_rank_and_steps_to_acceptance():
    succ = successor_map(toy())
    rank = rank_to(succ, [2])
    assert (rank[0], rank[1], rank[2]) == (2, 1, 0) and math.isinf(rank[3])
    steps = steps_to(succ, [2])
    assert steps[2] == 1  # its own self-loop
    assert (steps[0], steps[1]) == (2, 1)
    assert steps_to(succ, [1])[1] == 1  # 1 loops on !b


def test_self_loops_sinks_and_edge_propositions():
    b = toy()
    assert self_loop_guard(b, 1).holds(frozenset({"a"})) and not self_loop_guard(b, 1).holds(
        frozenset({"b"}))
    assert is_accepting_sink(b, 2) and not is_accepting_sink(b, 1) and not is_accepting_sink(b, 0)
    # the letter {a, b} takes 1 -> 2 by the cube needing b (and the one needing a & b)
    assert edge_propositions(b, 1, 2, frozenset({"a", "b"})) == ["a", "b"]
    assert edge_propositions(b, 1, 2, frozenset({"b", "c"})) == ["b"]
    assert edge_propositions(b, 0, 1, frozenset({"a"})) == ["a"]
