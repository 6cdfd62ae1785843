import math

import numpy as np
import pytest

from vrpc.control.gait import (
    GAITS,
    LEGS,
    TROT,
    WALK,
    Gait,
    VelocityLimits,
    get_gait,
    phase_distance,
)
from vrpc.control.scheduler import GaitScheduler, measure_gait, plan_mismatch
from vrpc.errors import ControlError


def test_paper_gaits():
    assert LEGS == ("LF", "LH", "RH", "RF")
    assert (TROT.duty_factor, TROT.period_s, TROT.phase_offsets) == (0.5, 0.6, (0.0, 0.5, 0.0, 0.5))
    assert (WALK.duty_factor, WALK.period_s, WALK.phase_offsets) == (
        0.75,
        1.2,
        (0.0, 0.75, 0.25, 0.5),
    )
    assert GAITS == {"trot": TROT, "walk": WALK}
    with pytest.raises(ControlError, match="known: trot, walk"):
        get_gait("gallop")


def test_gait_validation():
    lim = VelocityLimits(-0.1, 0.1, 0.1, 0.1)
    with pytest.raises(ControlError):
        Gait("bad", 1.2, 1.0, (0.0, 0.0, 0.0, 0.0), lim)
    with pytest.raises(ControlError):
        Gait("bad", 0.5, 1.0, (0.0, 0.0, 1.0, 0.0), lim)


def test_walk_has_three_feet_down_and_trot_diagonal_pairs():
    for ph in np.linspace(0.0, 1.0, 97, endpoint=False):
        assert sum(WALK.contacts(float(ph))) >= 3
        c = TROT.contacts(float(ph))
        assert c[0] == c[2] and c[1] == c[3] and c[0] != c[1]


def test_scheduler_duty_and_offsets_from_its_own_plan():
    for gait in (TROT, WALK):
        s = GaitScheduler(gait)
        dt = 0.002
        t, c = [], []
        for k in range(int(4 * gait.period_s / dt)):
            s.advance(dt)
            t.append(k * dt)
            c.append(s.contacts())
        m = measure_gait(t, c, gait.period_s)
        assert np.allclose(m.duty_factor, gait.duty_factor, atol=0.01)
        for got, want in zip(m.phase_offsets, gait.phase_offsets, strict=True):
            assert phase_distance(got, want) < 0.01


def test_schedule_over_horizon_matches_future_contacts():
    s = GaitScheduler(WALK, phase=0.3)
    sched = s.schedule(10, 0.03)
    probe = GaitScheduler(WALK, phase=0.3)
    for k in range(10):
        probe2 = GaitScheduler(WALK, phase=probe.phase)
        probe2.advance((k + 0.5) * 0.03)
        assert np.array_equal(sched[k], probe2.contacts())


def test_switch_waits_for_continuous_plan():
    for old, new in ((TROT, WALK), (WALK, TROT)):
        s = GaitScheduler(old, phase=0.37)
        s.request(new)
        sw = None
        for _ in range(2000):
            sw = s.advance(0.002)
            if sw:
                break
        assert sw is not None and s.gait == new and s.pending is None
        assert sw.mismatch <= s.switch_tolerance
        assert math.isclose(plan_mismatch(old, sw.old_phase, new, sw.new_phase), sw.mismatch)
        # every leg that changes contact state is near one of its segment boundaries
        for leg in range(4):
            if old.in_stance(sw.old_phase, leg) != new.in_stance(sw.new_phase, leg):
                k = old.progress(sw.old_phase, leg)
                assert min(k, 1.0 - k) < 0.36
        assert sw.t < old.period_s * 1.5


def test_measure_gait_debounces_and_handles_shifts():
    rng = np.random.default_rng(3)
    dt, period = 0.002, 0.8
    t = np.arange(0.0, 8.0, dt)
    offs = [0.0, 0.3, 0.6, 0.1]
    duty = 0.6
    c = np.array([((t / period - o) % 1.0) < duty for o in offs]).T
    noisy = c.copy()
    for _ in range(40):  # short bounces
        i, leg = rng.integers(5, len(t) - 5), rng.integers(0, 4)
        noisy[i : i + 3, leg] = ~noisy[i : i + 3, leg]
    m = measure_gait(t, noisy, period)
    assert np.allclose(m.duty_factor, duty, atol=0.02)
    for got, want in zip(m.phase_offsets, offs, strict=True):
        assert phase_distance(got, want) < 0.01
