"""Where the feet land next (vrpc.control.footholds) on a flight of stairs."""

import numpy as np

from vrpc.control.footholds import plan_footholds
from vrpc.control.gait import WALK
from vrpc.control.legs import A1_PARAMS
from vrpc.control.planner import RobotState
from vrpc.control.scheduler import GaitScheduler
from vrpc.control.swing import SwingConfig
from vrpc.sim.a1.terrain import StairsGround


def _standing(x: float, vx: float) -> RobotState:
    return RobotState(0.0, np.array([x, 0.0, 0.35]), np.eye(3), np.array([vx, 0.0, 0.0]),
                      np.zeros(3), np.tile(np.asarray(A1_PARAMS.q_stand), 4), np.zeros(12),
                      np.ones(4, dtype=bool))


def test_a_started_swing_keeps_its_tread_when_the_wanted_foothold_moves_on():
    # walking on from a standstill on a flight (treads 0.22 m): the command's ramp moves the
    # wanted footholds forward by more than the tread-keeping search (0.1 m); a swinging foot
    # stays on the tread its path was lifted for, a standing leg's next foothold moves on
    g = StairsGround(start_x=1.0, steps=6, rise_m=0.1, run_m=0.22, landing_m=0.22)
    sched = GaitScheduler(WALK)
    sched.reset(phase=0.85)  # the left front leg in mid-swing
    swinging = [i for i in range(4) if not sched.contacts()[i]]
    assert swinging == [0]
    legs, sw = A1_PARAMS.legs, SwingConfig()
    still = plan_footholds(_standing(1.6, 0.0), sched, legs, np.zeros(3), 0.28, g.height, sw)
    moving = plan_footholds(_standing(1.6, 0.6), sched, legs, np.array([0.3, 0.0, 0.0]), 0.28,
                            g.height, sw, previous=still)
    h = [g.height(float(p[0]), float(p[1])) for p in moving]
    h0 = [g.height(float(p[0]), float(p[1])) for p in still]
    assert np.allclose(moving[0], still[0]) and h[0] == h0[0]
    assert any(h[i] != h0[i] for i in (1, 2, 3))  # the stance legs' next footholds moved on
    fresh = plan_footholds(_standing(1.6, 0.6), sched, legs, np.array([0.3, 0.0, 0.0]), 0.28,
                           g.height, sw)
    assert g.height(float(fresh[0, 0]), float(fresh[0, 1])) != h0[0]  # else the test is void
