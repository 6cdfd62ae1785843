"""Walkers who give way: their own clocks stop while the robot stands in their way."""

from __future__ import annotations

import pytest

from tests.sim_scenes import room
from vrpc.errors import ScenarioError
from vrpc.sim import KinematicBase
from vrpc.sim.people import GiveWay, WalkerClocks
from vrpc.world.objects import (
    ObjectInstance,
    PatrolMotion,
    PersonShape,
    ScriptMotion,
    StaticMotion,
)


def _walker(yields: bool = True) -> ObjectInstance:
    # 10 m along +x in 10 s
    return ObjectInstance("w", "nurse", PersonShape(), "standing", (0.0, 0.0),
                          ScriptMotion(((0.0, 0.0, 0.0), (10.0, 10.0, 0.0)), yields))


def test_a_walker_stops_short_of_the_robot_ahead_and_walks_on_when_it_leaves() -> None:
    clocks = WalkerClocks([_walker()], GiveWay(ahead_m=0.5, side_m=0.1))
    robot, r = (5.0, 0.2), 0.3
    t, dt = 0.0, 0.02
    while t < 8.0 - 1e-9:
        clocks.advance(t + dt, robot, r)
        t += dt
    x = clocks.local(0, t)  # position = own clock (1 m/s from 0)
    gap = robot[0] - x - 0.22 - r
    assert 0.5 - 0.03 <= gap <= 0.5 + 1e-9 and clocks.stopped(0)
    # it stood for the rest of the 8 s: the clock reads where it stopped
    assert clocks.local(0, 8.0) == pytest.approx(x)
    t_stop = x + 0.02  # it stopped at the step after reaching the gap
    assert clocks.local(0, 2.0) == pytest.approx(2.0)  # the past is kept
    assert clocks.local(0, t_stop + 1.0) == pytest.approx(x, abs=0.021)
    # the robot steps aside beyond the walker's line: it walks on at once
    clocks.advance(9.0, (5.0, 0.22 + r + 0.15), r)
    assert not clocks.stopped(0)
    clocks.advance(10.0, (5.0, 0.7), r)
    assert clocks.local(0, 10.0) == pytest.approx(x + 2.0)


def test_only_what_is_ahead_and_close_stops_a_walker() -> None:
    r = 0.3
    w = ObjectInstance("w", "nurse", PersonShape(), "standing", (6.0, 0.0),
                       ScriptMotion(((0.0, 6.0, 0.0), (4.0, 10.0, 0.0))))
    c = WalkerClocks([w])
    c.advance(1.0, (5.0, 0.0), r)  # the robot behind it (it started past the robot)
    assert not c.stopped(0)
    c = WalkerClocks([_walker()])
    c.advance(1.0, (0.22 + r + 0.5 + 0.05, 0.0), r)  # just beyond ahead_m
    c.advance(1.02, (0.22 + r + 0.5 + 0.05, 0.0), r)
    assert c.stopped(0)  # by now it walked 1 m: within reach
    c = WalkerClocks([_walker()])
    c.advance(1.0, (0.9, 0.22 + r + 0.1 + 0.01), r)  # beside its line, not in it
    assert not c.stopped(0)


def test_a_walker_that_does_not_yield_and_a_static_object_keep_the_simulation_clock() -> None:
    still = ObjectInstance("s", "cart", PersonShape(), "standing", (1.0, 0.0), StaticMotion())
    c = WalkerClocks([_walker(yields=False), still])
    for k in range(1, 101):
        c.advance(0.05 * k, (2.0, 0.0), 0.3)
    assert c.local(0, 5.0) == pytest.approx(5.0) and c.local(1, 5.0) == pytest.approx(5.0)
    assert not c.stopped(0)


def test_the_kinematic_robot_standing_in_a_walkers_way_is_not_walked_into() -> None:
    scn = room([{"id": "walker", "class": "nurse", "shape": "person",
                 "motion": {"type": "patrol", "waypoints": [[8, 3], [1, 3]], "speed": 1.0}}],
               start=(4.0, 3.0, 0.0))
    with KinematicBase(scn, render=False) as rb:
        rb.step(3.5)  # it stops at about 3 s, and waits (patience 4 s)
        assert rb.collisions == 0
        wx, wy = rb.truth_positions()["walker"]
        gap = abs(wx - 4.0) - 0.22 - 0.3  # along its line (it is stepping aside)
        assert 0.4 < gap <= 0.5 + 1e-9 and rb.world.walkers.stopped(0)
        assert 0.0 < abs(wy - 3.0) < 0.8
        # it steps aside and walks past the robot standing still
        rb.step(4.0)
        assert rb.collisions == 0 and rb.truth_positions()["walker"][0] < wx - 2.0
        assert rb.min_person_distance_m >= 0.75


@pytest.mark.parametrize(("given", "expected"), [({}, True), ({"yields": False}, False)])
def test_yields_is_read_from_the_scenario(given: dict[str, bool], expected: bool) -> None:
    motion = {"type": "patrol", "waypoints": [[8, 3], [1, 3]], "speed": 1.0, **given}
    scn = room([{"id": "w", "class": "nurse", "shape": "person", "motion": motion}])
    m = scn.objects[0].motion
    assert isinstance(m, PatrolMotion) and m.yields is expected


def test_a_yields_that_is_not_a_boolean_names_its_key() -> None:
    motion = {"type": "script", "keyframes": [[0, 8, 3], [5, 2, 3]], "yields": 1}
    with pytest.raises(ScenarioError, match=r"objects\[0\]\.motion\.yields.*true or false"):
        room([{"id": "w", "class": "nurse", "shape": "person", "motion": motion}])


def test_a_walker_kept_standing_turns_round_then_tries_its_way_again() -> None:
    rule = GiveWay(ahead_m=0.5, side_m=0.1, patience_s=4.0, retreat_s=6.0)
    clocks = WalkerClocks([_walker()], rule)
    robot, r, dt = (5.0, 0.0), 0.3, 0.02
    t, xs = 0.0, []
    while t < 30.0 - 1e-9:
        clocks.advance(t + dt, robot, r)
        t += dt
        xs.append(clocks.local(0, t))
    x_stop = max(xs)
    assert robot[0] - x_stop - 0.22 - r <= 0.5 + 1e-9  # never closer than its stopping gap
    t_stop = next(k for k, x in enumerate(xs) if x >= x_stop - 1e-9) * dt
    # stands patience_s, walks back retreat_s (6 m at 1 m/s), then comes again
    back = xs[round((t_stop + 4.0 + 6.0) / dt) - 2]
    assert back == pytest.approx(x_stop - 6.0, abs=0.1)
    assert clocks.reversed(0, t_stop + 6.0) and not clocks.reversed(0, t_stop + 11.0)
    assert xs[round((t_stop + 15.0) / dt)] == pytest.approx(back + 5.0, abs=0.2)


def _corridor(half_width_m: float):  # type: ignore[no-untyped-def]
    # a corridor along x, walls at y = ±half_width_m
    return lambda x, y, r: abs(y) + r <= half_width_m


def _run(clocks: WalkerClocks, robot: tuple[float, float], t0: float, t1: float,
         dt: float = 0.02) -> float:
    t = t0
    while t < t1 - 1e-9:
        clocks.advance(t + dt, robot, 0.3)
        t += dt
    return t


def test_a_walker_stopped_in_a_corridor_steps_aside_walks_past_and_back_onto_its_line() -> None:
    rule = GiveWay(aside_m=0.8, aside_speed_mps=0.5)
    clocks = WalkerClocks([_walker()], rule, _corridor(1.0))
    robot = (5.0, 0.1)  # a little left of the walker's line (+y): it steps right (-y)
    t = _run(clocks, robot, 0.0, 5.0)
    assert clocks.stopped(0)
    stopped_at = clocks.local(0, t)  # 1 m/s from 0: it stopped at about this time [s]
    assert clocks.offset(0, stopped_at + 0.6)[1] == pytest.approx(-0.3, abs=0.03)  # 0.5 m/s
    while clocks.local(0, t) < 5.0 and t < 10.0:  # until it is beside the robot
        t = _run(clocks, robot, t, t + 0.02)
    # body radius 0.22 + margin 0.05 from the wall at -1: 0.73 m of room, in 0.1 m steps;
    # there, the robot is out of its way: it walks on, keeping off its line while passing
    assert not clocks.stopped(0) and t < 10.0
    assert clocks.offset(0, t) == pytest.approx((0.0, -0.7))
    t = _run(clocks, robot, t, 12.0)  # past the robot: back onto its line
    assert clocks.offset(0, t) == pytest.approx((0.0, 0.0), abs=1e-9)


def test_a_walker_standing_aside_waits_for_a_robot_still_in_its_way() -> None:
    clocks = WalkerClocks([_walker()], GiveWay(aside_m=0.8), _corridor(1.0))
    t = _run(clocks, (5.0, 0.1), 0.0, 5.2)  # it stops at about 4.5 s and steps aside
    t = _run(clocks, (5.0, -0.6), t, 14.0)  # the robot moved into its new line
    assert clocks.stopped(0)  # patience 12 s when standing aside (4 s otherwise)
    t = _run(clocks, (5.0, -0.6), t, 20.0)
    assert not clocks.stopped(0) and clocks.local(0, t) < 4.6  # it gave up and walks back


def test_a_walker_with_no_room_aside_stays_on_its_line_and_turns_round_sooner() -> None:
    clocks = WalkerClocks([_walker()], GiveWay(patience_s=4.0), _corridor(0.45))
    robot = (5.0, 0.0)
    t = _run(clocks, robot, 0.0, 6.0)
    stopped_at = clocks.local(0, t)
    assert clocks.stopped(0) and clocks.offset(0, t) == (0.0, 0.0)
    t = _run(clocks, robot, t, t + 5.0)
    assert clocks.local(0, t) < stopped_at  # it gave up and walks back
    assert clocks.offset(0, t) == (0.0, 0.0)


def test_a_walker_does_not_step_into_a_standing_object() -> None:
    box = ObjectInstance("b", "box", PersonShape(), "standing", (4.1, -0.6), StaticMotion())
    clocks = WalkerClocks([_walker(), box], GiveWay(), _corridor(1.0))
    t = _run(clocks, (5.0, 0.1), 0.0, 5.5)  # stopped at about 4.5 s, stepping aside
    assert clocks.stopped(0)
    assert clocks.offset(0, t)[1] > 0.2  # away from the robot is the box: the other side
