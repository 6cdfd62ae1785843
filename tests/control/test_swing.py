import math

import numpy as np

from vrpc.control.swing import SwingTrajectory, raibert_foothold, safe_foothold
from vrpc.sim.a1.terrain import StairsGround


def test_swing_path_ends_apex_and_velocity():
    tr = SwingTrajectory(np.array([0.0, 0.1, 0.02]), np.array([0.15, 0.12, 0.10]), 0.08, 0.3)
    p0, v0 = tr.at(0.0)
    p1, v1 = tr.at(0.3)
    assert np.allclose(p0, tr.start) and np.allclose(p1, tr.end)
    assert np.allclose(v1, 0.0, atol=1e-9) and np.allclose(v0[:2], 0.0)
    zs = [tr.at(t)[0][2] for t in np.linspace(0, 0.3, 301)]
    assert max(zs) == np.float64(max(zs)) and abs(max(zs) - (0.10 + 0.08)) < 1e-3
    # velocity is the time derivative of position
    h = 1e-6
    for t in np.linspace(0.01, 0.29, 15):
        fd = (tr.at(t + h)[0] - tr.at(t - h)[0]) / (2 * h)
        assert np.allclose(tr.at(t)[1], fd, atol=1e-4)
    # the foot lifts before it moves forward, and never goes below its end points
    assert tr.at(0.03)[0][0] < 0.01 and min(zs) >= 0.02 - 1e-12


def test_raibert_neutral_point_and_capture_point():
    hip = np.array([0.2, 0.1, 0.3])
    base = np.array([0.0, 0.0, 0.3])
    v = np.array([0.4, 0.0, 0.0])
    p = raibert_foothold(hip, base, v, v, 0.0, 0.1, 0.3, 0.28)
    assert np.allclose(p, hip[:2] + v[:2] * 0.1 + v[:2] * 0.15)
    faster = raibert_foothold(hip, base, v + np.array([0.2, 0.0, 0.0]), v, 0.0, 0.1, 0.3, 0.28)
    assert math.isclose(faster[0] - p[0], math.sqrt(0.28 / 9.81) * 0.2, rel_tol=1e-9)
    fast = v + np.array([3.0, 0.0, 0.0])
    capped = raibert_foothold(hip, base, fast, v, 0.0, 0.1, 0.3, 0.28, 0.14)
    assert np.linalg.norm(capped - (hip[:2] + v[:2] * 0.1)) <= 0.14 + 1e-12
    turning = raibert_foothold(hip, base, np.zeros(3), np.zeros(3), 1.0, 0.2, 0.3, 0.28)
    assert np.isclose(np.linalg.norm(turning), np.linalg.norm(hip[:2]))  # hip rotated about base


def test_safe_foothold_keeps_off_step_edges():
    g = StairsGround()
    edge = g.start_x + 2 * g.run_m
    p = safe_foothold(np.array([edge + 0.01, 0.0]), g.height, margin_m=0.045)
    assert abs(p[0] - edge) >= 0.045 - 1e-9
    mid = np.array([edge + 0.15, 0.0])
    assert np.allclose(safe_foothold(mid, g.height), mid)


def test_safe_foothold_stays_on_its_last_tread_near_an_edge():
    def step(x: float, y: float) -> float:  # an edge at x = 0, 0.09 m up beyond it
        return 0.09 if x >= 0.0 else 0.0

    near = np.array([0.009, 0.0])  # the upper tread's safe points are 2 cm nearer
    up = safe_foothold(near, step, margin_m=0.045)
    assert step(*up) == 0.09
    kept = safe_foothold(near, step, margin_m=0.045, prefer_z=0.0, hysteresis_m=0.03)
    assert step(*kept) == 0.0 and abs(kept[0] + 0.05) < 0.011
    # without the hysteresis the preferred tread wins only where it is as near
    assert step(*safe_foothold(near, step, 0.045, prefer_z=0.0, hysteresis_m=0.0)) == 0.09
    # far enough onto the other side, the foothold moves to the other tread
    far = np.array([0.025, 0.0])
    assert step(*safe_foothold(far, step, 0.045, prefer_z=0.0, hysteresis_m=0.03)) == 0.09
    # on the flat part of a tread the point itself is kept
    mid = np.array([0.2, 0.0])
    assert np.allclose(safe_foothold(mid, step, 0.045, prefer_z=0.0, hysteresis_m=0.03), mid)
