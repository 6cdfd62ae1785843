"""Cutting a plan into subtasks: each one a transition its own target fires alone."""

from __future__ import annotations

import itertools

import yaml

from vrpc.plan import plan_scenario
from vrpc.world import scenario_from_dict, scenario_path


def _hospital(formula: str, unknown: str) -> dict:
    d = yaml.safe_load(scenario_path("hospital").read_text())
    for o in d["objects"]:
        if o["class"] == unknown:
            o.pop("prior", None)  # a class the prior cannot place: a wildcard for the planner
    d["task"]["formula"] = formula
    return d


def test_a_transition_needing_a_wildcard_and_a_located_target_at_once_is_cut_in_two() -> None:
    # GF can & GF nurse & GF doctor: the planner, free to take the unplaced can true anywhere,
    # takes the automaton's "can & nurse" transition at the nurse; a robot that meets the
    # targets one at a time never fires it, so it is cut along the automaton's own
    # transitions that need one target each (the can first: greedy (2) looks for it)
    res = plan_scenario(scenario_from_dict(_hospital("GF can & GF nurse & GF doctor", "can")),
                        seed=0)
    subs = list(res.subtasks)
    assert [s.plain for s in subs] == ["can", "nurse", "doctor"]
    assert subs[0].locate is None and subs[1].locate is not None
    for s in subs:
        q, q2 = s.nba_edge
        assert q != q2
        guards = [g for g, d in res.buchi.edges[q] if d == q2]
        assert any(g.holds(frozenset({s.plain})) for g in guards), s  # its target alone
    for a, b in itertools.pairwise(subs):
        assert a.nba_edge[1] == b.nba_edge[0]  # one chain through the automaton


def test_a_transition_no_chain_can_replace_keeps_its_subtasks_together() -> None:
    # F(can & nurse): the automaton has no state between, so the two stay on one transition
    res = plan_scenario(scenario_from_dict(_hospital("F(can & nurse)", "can")), seed=0)
    subs = [s for s in res.subtasks if s.plain in ("can", "nurse")]
    assert len(subs) == 2 and subs[0].nba_edge == subs[1].nba_edge
