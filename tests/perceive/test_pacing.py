"""A pacer's lane: the tracker keeps where a person walking to and fro turns round."""

from __future__ import annotations

import math

import numpy as np

from vrpc.perceive.pacing import LegLog
from vrpc.perceive.track import Tracker
from vrpc.perceive.track_types import Observation
from vrpc.world.knowledge import Knowledge
from vrpc.world.worldmap import WorldMap

HZ = 10.0


def _pace(tracker: Tracker, kn: Knowledge, legs: list[tuple[tuple[float, float], float]],
          rng: np.random.Generator, t0: float = 0.0) -> float:
    """A visitor walking the given legs ``((vx, vy), duration)`` from (2, 2), seen at 10 Hz."""
    x, y, t = 2.0, 2.0, t0
    for (vx, vy), dur in legs:
        for _ in range(round(dur * HZ)):
            t += 1.0 / HZ
            x, y = x + vx / HZ, y + vy / HZ
            xy = (x + rng.normal(0, 0.02), y + rng.normal(0, 0.02))
            tracker.update([Observation("visitor", xy, t)], t, kn)
    return t


def test_a_person_walking_to_and_fro_has_a_lane_between_its_turnarounds():
    rng = np.random.default_rng(3)
    kn = Knowledge(WorldMap(size=(12.0, 6.0)))
    tracker = Tracker(person_classes={"visitor"})
    # east 3 m, a 1 s pause, west 3 m, a pause, east again
    t = _pace(tracker, kn, [((0.5, 0.0), 6.0), ((0.0, 0.0), 1.0), ((-0.5, 0.0), 6.0),
                            ((0.0, 0.0), 1.0), ((0.5, 0.0), 2.0)], rng)
    (b,) = kn.beliefs("visitor")
    assert b.moving and b.lane is not None
    ends = sorted(e[0] for e in b.lane)
    # the last leg between turnarounds: from the east end (5 m) back to the west end (2 m)
    assert abs(ends[0] - 2.0) < 0.35 and abs(ends[1] - 5.0) < 0.35
    assert all(abs(e[1] - 2.0) < 0.2 for e in b.lane)
    assert b.walked_s is not None and t - b.walked_s < 0.2


def test_a_walker_that_stops_keeps_its_walk_and_a_one_way_walk_has_no_lane():
    rng = np.random.default_rng(4)
    kn = Knowledge(WorldMap(size=(12.0, 6.0)))
    tracker = Tracker(person_classes={"visitor"})
    t = _pace(tracker, kn, [((0.0, 0.6), 3.0), ((0.0, 0.0), 3.0)], rng)
    (b,) = kn.beliefs("visitor")
    assert not b.moving and b.velocity == (0.0, 0.0)
    assert b.lane is None  # never turned round
    assert math.hypot(*b.walk_velocity) > 0.4 and abs(b.walk_velocity[0]) < 0.15
    assert b.walked_s is not None and 1.5 < t - b.walked_s < 3.0


def test_a_step_back_and_forth_is_no_lane():
    log = LegLog()
    for x in (0.0, 0.1, 0.2):
        log.observe((x, 0.0), (0.5, 0.0))
    log.observe((0.1, 0.0), (-0.5, 0.0))  # a reversal after 0.2 m
    assert log.lane is None
    for x in (0.0, -0.5, -1.0):
        log.observe((x, 0.0), (-0.5, 0.0))
    log.observe((-1.1, 0.0), None)  # stands at the turnaround: still the leg's end
    log.observe((-0.9, 0.0), (0.5, 0.0))
    assert log.lane is not None
    assert log.lane[0] == (0.2, 0.0) and log.lane[1] == (-1.1, 0.0)


def test_a_standing_persons_jumped_place_is_no_walk_to_walk_on_from():
    # a standing person whose measured place jumps 0.3 m once (the camera's pose corrected
    # against the map) may read as moving for a moment, but it is no walk: nothing to resume
    rng = np.random.default_rng(5)
    kn = Knowledge(WorldMap(size=(12.0, 6.0)))
    tracker = Tracker(person_classes={"visitor"})
    t = _pace(tracker, kn, [((0.0, 0.0), 2.0), ((3.0, 0.0), 0.1), ((0.0, 0.0), 3.0)], rng)
    (b,) = kn.beliefs("visitor")
    assert not b.moving and b.walked_s is None
    # a real walk of 1 m is kept after the person stops
    t = _pace(tracker, kn, [((0.5, 0.0), 2.0), ((0.0, 0.0), 2.0)], rng, t0=t)
    (b,) = kn.beliefs("visitor")
    assert not b.moving and b.walked_s is not None and t - b.walked_s < 3.0
