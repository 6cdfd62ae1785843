"""Tracking a walker through the robot looking away: the velocity survives the unseen gap."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrpc.perceive.track import Tracker
from vrpc.perceive.track_types import Observation
from vrpc.world.knowledge import Knowledge
from vrpc.world.worldmap import WorldMap

HZ = 10.0


def _walk(tracker: Tracker, kn: Knowledge, t0: float, t1: float, start: tuple[float, float],
          vel: tuple[float, float], rng: np.random.Generator, noise: float = 0.02) -> None:
    """Observations of one visitor at constant velocity from ``t0`` to ``t1`` (10 Hz)."""
    for i in range(round(t0 * HZ), round(t1 * HZ)):
        t = i / HZ
        xy = (start[0] + vel[0] * t + rng.normal(0, noise), start[1] + vel[1] * t
              + rng.normal(0, noise))
        tracker.update([Observation("visitor", xy, t)], t, kn)


def _belief(kn: Knowledge):
    (b,) = kn.beliefs("visitor")
    return b


@pytest.mark.parametrize("gap_s", [1.5, 3.0])
def test_walker_seen_again_after_a_gap_is_moving_at_once(gap_s):
    rng = np.random.default_rng(5)
    tracker = Tracker()
    kn = Knowledge(WorldMap(size=(30.0, 20.0)))
    vel = (-0.7, 0.05)
    _walk(tracker, kn, 0.0, 2.0, (20.0, 10.0), vel, rng)
    before = _belief(kn)
    assert before.moving and before.velocity[0] == pytest.approx(-0.7, abs=0.1)
    # the robot looks away for gap_s; the first sighting after it is already a walker
    t = 2.0 + gap_s
    tracker.update([Observation("visitor", (20.0 + vel[0] * t, 10.0 + vel[1] * t), t)], t, kn)
    after = _belief(kn)
    assert after.id == before.id  # the same person, not a new one
    assert after.moving and after.velocity == pytest.approx(before.velocity)
    assert math.dist(after.position, (20.0 + vel[0] * t, 10.0 + vel[1] * t)) < 0.05
    # and the velocity is re-estimated from the new sightings once they span the fit window
    _walk(tracker, kn, t + 0.1, t + 1.5, (20.0, 10.0), vel, rng)
    b = _belief(kn)
    assert b.moving and b.velocity[0] == pytest.approx(-0.7, abs=0.1)
    assert b.velocity != after.velocity


def test_walker_seen_again_where_its_walk_does_not_lead_restarts_static():
    rng = np.random.default_rng(6)
    tracker = Tracker()
    kn = Knowledge(WorldMap(size=(30.0, 20.0)))
    _walk(tracker, kn, 0.0, 2.0, (20.0, 10.0), (-0.7, 0.0), rng)
    assert _belief(kn).moving
    # it stopped right after the robot looked away: 3 s later it stands 2.1 m short of where
    # walking on would have led (within the re-association gate, outside the walk's)
    t = 5.0
    tracker.update([Observation("visitor", (18.7, 10.0), t)], t, kn)
    b = _belief(kn)
    assert not b.moving and b.velocity == (0.0, 0.0)
    assert math.dist(b.position, (18.7, 10.0)) < 1e-9


def test_short_dropout_inside_the_coast_time_keeps_the_velocity():
    rng = np.random.default_rng(7)
    tracker = Tracker()
    kn = Knowledge(WorldMap(size=(30.0, 20.0)))
    vel = (0.0, 0.8)
    _walk(tracker, kn, 0.0, 2.0, (5.0, 2.0), vel, rng)
    t = 2.9  # 0.9 s unseen (under coast_s): too few fresh points for a new fit
    tracker.update([Observation("visitor", (5.0, 2.0 + 0.8 * t), t)], t, kn)
    b = _belief(kn)
    assert b.moving and b.velocity[1] == pytest.approx(0.8, abs=0.1)
