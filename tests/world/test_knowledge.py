"""The belief's coverage grid: search rounds, and cells seen twice."""

from __future__ import annotations

import numpy as np

from vrpc.world.knowledge import RESIGHT_S, Knowledge
from vrpc.world.worldmap import WorldMap


def _knowledge() -> Knowledge:
    return Knowledge(WorldMap(size=(6.0, 4.0)), coverage_resolution=0.5)


def test_a_new_round_forgets_cells_seen_once_or_twice_in_one_look() -> None:
    k = _knowledge()
    k.mark_seen(np.array([[1.2, 1.2], [3.3, 2.1]]), t=5.0)
    k.mark_seen(np.array([[1.2, 1.2]]), t=5.0 + RESIGHT_S - 1.0)  # the same look, nearly
    assert k.seen_at(1.2, 1.2) and k.seen_at(3.3, 2.1)
    k.reset_coverage()
    assert not k.coverage.any()


def test_a_cell_seen_again_after_the_resight_time_stays_seen_in_the_next_round() -> None:
    k = _knowledge()
    k.mark_seen(np.array([[1.2, 1.2], [3.3, 2.1]]), t=5.0)
    k.mark_seen(np.array([[1.2, 1.2]]), t=5.0 + RESIGHT_S)
    k.reset_coverage()
    assert k.seen_at(1.2, 1.2)
    assert not k.seen_at(3.3, 2.1)
    assert int(k.coverage.sum()) == 1
    # a sighting in the new round of the cell seen once makes it twice seen too
    k.mark_seen(np.array([[3.3, 2.1]]), t=100.0)
    k.reset_coverage()
    assert k.seen_at(3.3, 2.1) and k.seen_at(1.2, 1.2)


def test_a_copy_keeps_the_sightings() -> None:
    k = _knowledge()
    k.mark_seen(np.array([[1.2, 1.2]]), t=0.0)
    c = k.copy()
    c.mark_seen(np.array([[1.2, 1.2]]), t=RESIGHT_S + 1.0)
    c.reset_coverage()
    assert c.seen_at(1.2, 1.2)
    k.reset_coverage()
    assert not k.seen_at(1.2, 1.2)
