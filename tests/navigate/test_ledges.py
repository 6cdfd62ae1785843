"""A flight's open sides are ledges: paths get on and off it at its ends only."""

import itertools
import math

import pytest
from shapely.geometry import Point

from vrpc.navigate import Navigator
from vrpc.world import Wall, WorldMap
from vrpc.world.geometry import box_polygon
from vrpc.world.terrain import Stairs


def hall_with_flight(profile="up_down"):
    # a 12 x 8 hall; a flight 4 m long (ascent along +x) and 1.6 m wide in its middle, open on
    # both sides: 3 steps of 0.1 m up, a landing, 3 down (up_down), or 3 up only
    flight = Stairs(((4.0, 3.2), (8.0, 3.2), (8.0, 4.8), (4.0, 4.8)), 3, 0.1, (1.0, 0.0),
                    profile=profile)
    walls = (Wall(((0, 0), (12, 0), (12, 8), (0, 8), (0, 0))),)
    return WorldMap((12.0, 8.0), walls, {"Hall": box_polygon((6, 4), (12, 8))},
                    terrain=(flight,)), flight


def along(path):
    """Points every twentieth of each of the path's segments."""
    return [(a[0] + u * (b[0] - a[0]), a[1] + u * (b[1] - a[1]))
            for a, b in itertools.pairwise(path) for u in (k / 20 for k in range(21))]


def planned_over_flight(start, goal):
    """A path in the hall, and its points that lie on the flight."""
    m, flight = hall_with_flight()
    path = Navigator(m, 0.3).plan(start, goal)
    assert path is not None
    inner = flight.shape.buffer(-0.01)
    return path, [p for p in along(path) if inner.contains(Point(p))]


def test_the_ledges_are_the_sides_above_the_first_step():
    _, flight = hall_with_flight()
    ledges = flight.ledges()
    assert len(ledges) == 2
    run = 4.0 / 7  # 7 treads: 3 up, the landing, 3 down
    for a, b in ledges:
        assert {a[1], b[1]} in ({3.2}, {4.8})  # along each side
        assert min(a[0], b[0]) == pytest.approx(4.0 + run)  # from the second tread
        assert max(a[0], b[0]) == pytest.approx(8.0 - run)  # to the last but one
    low = Stairs(((0, 0), (1, 0), (1, 1), (0, 1)), 1, 0.1, (1.0, 0.0), profile="up")
    assert low.ledges() == []  # one step: no drop worth the name


def test_a_path_across_the_flight_goes_round_it_and_one_onto_it_comes_in_at_an_end():
    # from beside the flight's landing to the other side: not over the ledge
    path, on = planned_over_flight((6.0, 2.2), (6.0, 5.8))
    # wherever the path is on the flight, it is not on a tread above the first step beside its
    # sides: it went round an end or walked the flight lengthwise from an end
    for p in on:
        assert p[0] < 4.0 + 4.0 / 7 + 0.35 or p[0] > 8.0 - 4.0 / 7 - 0.35 or \
            3.2 + 0.3 < p[1] < 4.8 - 0.3, p
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(path))
    assert length > 3.6 + 1.0  # a detour, not straight over
    # onto the landing from beside it: in at an end, along the flight
    path = Navigator(hall_with_flight()[0], 0.3).plan((6.0, 2.2), (6.0, 4.0))
    assert path is not None
    assert any(p[0] <= 4.0 + 4.0 / 7 + 0.35 or p[0] >= 8.0 - 4.0 / 7 - 0.35 for p in path)


def test_a_flight_costs_its_slow_walk_so_paths_go_round_it_when_that_is_quicker():
    # from one end of the flight to the other: 8 m straight over it (4 m of stairs, walked at
    # the steps' 0.22 m/s), or about 9.5 m round it on the floor at trotting speed. Before, the
    # grid counted metres, and searches crossed flights back and forth (generated world 153:
    # a search round of a hospital took 430 s)
    _, on = planned_over_flight((2.0, 4.0), (10.0, 4.0))
    assert not on
    # where the flight is the only way (a hall as narrow as the flight), the path takes it
    narrow = WorldMap((12.0, 1.6), (Wall(((0, 0), (12, 0), (12, 1.6), (0, 1.6), (0, 0))),),
                      {}, terrain=(Stairs(((4.0, 0.0), (8.0, 0.0), (8.0, 1.6), (4.0, 1.6)), 3,
                                          0.1, (1.0, 0.0)),))
    assert Navigator(narrow, 0.3).plan((2.0, 0.8), (10.0, 0.8)) is not None
