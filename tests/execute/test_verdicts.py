"""The issue's symptoms on small worlds built here, and the verdicts runs end with.

Each symptom test failed before its fix: a blocked subtask froze the others; a target class
that does not exist left the robot waiting for unseen places it could never reach; a target
that no free point could reach got its own centre as the goal.
"""

import math

import numpy as np

from vrpc.execute import ExecConfig, VrpcExecutive
from vrpc.execute.stuck import ProgressMonitor, StuckConfig
from vrpc.navigate import Navigator
from vrpc.plan import scenario_labeling, task_automaton
from vrpc.robot import Pose2D
from vrpc.world import Knowledge, ObjectBelief, scenario_from_dict

from .test_units import prior, see_region, seen


def world(formula, objects, walls=(), size=(12.0, 6.0), regions=None, furniture=()):
    w, h = size
    doc = {
        "name": "verdicts",
        "map": {"size": [w, h],
                "walls": [[[0, 0], [w, 0], [w, h], [0, h], [0, 0]], *walls],
                "regions": regions or {"Hall": [[0, 0], [w, 0], [w, h], [0, h]]},
                "furniture": list(furniture)},
        "objects": objects,
        "robot": {"model": "kinematic", "start": [1.0, 1.0, 0.0], "radius_m": 0.3},
        "task": {"formula": formula, "reach_m": 1.0},
    }
    scn = scenario_from_dict(doc)
    lab = scenario_labeling(scn)
    return scn, lab, task_automaton(scn.task.formula, lab), Navigator(scn.map, 0.3)


def obj(id_, cls, xy, **kw):
    return {"id": id_, "class": cls, "shape": kw.pop("shape", {"cylinder": [0.2, 0.5]}),
            "position": list(xy), **kw}


def test_a_blocked_subtask_never_freezes_the_others(rooms):
    # F doctor & F can: either first. The doctor's place is blocked (held unreachable); the
    # executive takes the can meanwhile, and comes back to the doctor afterwards
    scn, lab, nba, nav = rooms("F doctor & F can")
    kn = Knowledge(scn.map, [seen("d", "doctor", (2.0, 3.0)), seen("c", "can", (10.0, 1.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    here = Pose2D(4.0, 3.0, 0.0)  # the doctor is the nearer one
    assert ex.update(0.0, here, kn).prop == "doctor"
    ex.mark_unreachable(0.05, hold_s=30.0)
    d = ex.update(0.1, here, kn)
    assert d.prop == "can" and d.mode == "target"  # not "wait": the can is allowed first
    assert not [e for e in d.events if e.kind == "wait"]
    # the can is done; then the doctor again (its hold has ended)
    d = ex.update(31.0, Pose2D(10.0, 1.9, 0.0), kn)
    assert [e.detail["prop"] for e in d.events if e.kind == "subtask_done"] == ["can"]
    assert ex.update(31.1, Pose2D(10.0, 1.9, 0.0), kn).prop == "doctor"


def test_an_absent_target_ends_not_found_after_every_reachable_cell_was_seen_twice():
    # room Sealed (x 8-12) has no door: its cells can never be seen. The prior map believes in
    # a can in the hall that is not there. Before: the unseen sealed cells kept the robot
    # "waiting" until the time limit; now the search ends when the reachable cells are seen
    objects = [obj("c", "can", (5.0, 3.0), present=0.0, prior={"position": [5.0, 3.0]})]
    regions = {"Hall": [[0, 0], [8, 0], [8, 6], [0, 6]],
               "Sealed": [[8, 0], [12, 0], [12, 6], [8, 6]]}
    scn, lab, nba, nav = world("F can", objects, walls=[[[8, 0], [8, 6]]], regions=regions)
    kn = Knowledge(scn.map, [prior("c", "can", (5.0, 3.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0, config=ExecConfig(look_s=0.5))
    kn.forget("c", 0.0, "seen empty")  # the camera saw the believed place empty
    t, here = 0.0, Pose2D(3.0, 3.0, 0.0)
    while not ex.finished and t < 120.0:
        see_region(kn, (0, 0, 8, 6), t)  # every reachable place seen, again and again
        ex.update(t, here, kn)
        t += 1.0
    assert ex.finished and not ex.success and t < 60.0
    assert ex.failure is not None and ex.failure.kind == "not_found"
    assert ex.failure.subtask == "can"
    assert ex.searched_rounds  # it searched again before giving up


def test_a_target_no_free_point_can_reach_is_unreachable_at_once_never_its_centre():
    # a can in a closed cabinet 4 m wide: no place of the robot's centre within 1 m of it.
    # Before: the goal became the can's own centre, inside the obstacle, and the robot tried
    # forever
    walls = [[[4.0, 1.0], [8.0, 1.0], [8.0, 5.0], [4.0, 5.0], [4.0, 1.0]]]
    scn, lab, nba, nav = world("F can", [obj("c", "can", (6.0, 3.0))], walls=walls)
    kn = Knowledge(scn.map, [seen("c", "can", (6.0, 3.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    here = Pose2D(2.0, 3.0, 0.0)
    goals, events = [], []
    t = 0.0
    while not ex.finished and t < 20.0:
        d = ex.update(t, here, kn)
        events += d.events
        if d.goal is not None:
            goals.append(d.goal)
        t += 0.5
    assert all(nav.is_free(*g) for g in goals)  # never a goal inside an obstacle
    assert all(math.dist(g, (6.0, 3.0)) > 0.3 for g in goals)
    assert ex.finished and ex.failure is not None and ex.failure.kind == "unreachable"
    assert "no free point within reach" in ex.failure.detail
    assert ex.failure.subtask == "can" and t <= 1.0  # at once


def test_the_task_true_succeeds_at_once(rooms):
    scn, lab, nba, nav = rooms("true")
    ex = VrpcExecutive(nba, lab, nav, [], cycles=1)
    d = ex.update(0.0, Pose2D(6.0, 3.0, 0.0), Knowledge(scn.map, []))
    assert d.finished and d.success and ex.failure is None


def test_a_violated_safety_task_is_a_violation(rooms):
    scn, lab, nba, nav = rooms("G !RoomB & F doctor")
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    kn = Knowledge(scn.map, [seen("d", "doctor", (2.0, 3.0))])
    ex.update(0.0, Pose2D(6.0, 3.0, 0.0), kn)
    ex.update(0.1, Pose2D(9.0, 3.0, 0.0), kn)  # walked into room B
    assert ex.finished and ex.failure is not None and ex.failure.kind == "violation"
    assert ex.failure.subtask == "RoomB"


def test_forbidden_cells_follow_the_automaton(rooms):
    scn, lab, nba, nav = rooms("G !RoomB & F doctor")
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    mask = ex.forbidden(Knowledge(scn.map, []))
    gx, gy = np.meshgrid(nav.grid.xs, nav.grid.ys)
    inside_b = (gx > 7.0) & (gx < 12.0)
    assert mask[inside_b].all() and not mask[gx < 6.9].any()
    # !can U doctor: the can's reach is forbidden until the doctor is visited, then allowed
    scn, lab, nba, nav = rooms("(!can U doctor) & F can")
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    kn = Knowledge(scn.map, [seen("d", "doctor", (2.0, 3.0)), seen("c", "can", (10.0, 1.0))])
    near_can = np.hypot(gx - 10.0, gy - 1.0) <= 1.0
    assert ex.forbidden(kn)[near_can].all() and ex.forbidden(kn).sum() < near_can.sum() * 3
    ex.update(0.0, Pose2D(2.5, 3.0, 0.0), kn)  # at the doctor
    assert not ex.forbidden(kn).any()


def test_progress_monitor_strikes_after_the_window_and_measures_the_longest_gap():
    m = ProgressMonitor(StuckConfig(window_s=30.0, strikes=3))
    strikes = []
    for k in range(0, 1000):
        t = 0.1 * k
        # approaching the goal for 20 s, then standing still
        dist = max(2.0, 18.0 - 0.8 * t)
        if m.update(t, 0, (20.0, 0.0), dist, 100):
            strikes.append(round(t, 1))
    assert strikes == [50.0, 80.0]  # progress ended at 20 s: strikes at 50 and 80 s
    assert 79.0 < m.longest_s < 80.5 and m.strikes == 2 and not m.exhausted
    # new coverage is progress
    assert not m.update(100.0, 0, (20.0, 0.0), 2.0, 150)
    assert m.strikes == 0 and m.idle_s(100.0) == 0.0


def test_a_longer_way_to_a_goal_that_barely_moved_starts_a_new_record():
    # the approach point beside a lying patient moved 0.45 m as the track settled, and the
    # body now closed the short way: the remaining way went from 2.1 m to 5.1 m. Against the
    # old record the robot's steady walk round the bed (0.075 m/s, quiet) was no progress,
    # and it was struck and held at 30 s while 2 m from its goal (generated world 12)
    m = ProgressMonitor(StuckConfig(window_s=30.0))
    for k in range(50):  # closing on the first approach point
        m.update(0.1 * k, 0, (16.0, 2.0), 3.0 - 0.02 * k, 100)
    strikes = []
    for k in range(50, 600):  # the new point, the long way round, walked slowly
        t = 0.1 * k
        if m.update(t, 0, (16.45, 2.0), 5.1 - 0.075 * (t - 5.0), 100):
            strikes.append(round(t, 1))
    assert strikes == []
    # a robot see-sawing toward a goal whose way lengthens each time is struck: the record
    # restarts once, not every time (generated world 6: 645 s of back and forth, no strike)
    m = ProgressMonitor(StuckConfig(window_s=30.0))
    saw = []
    for k in range(1200):
        t = 0.1 * k
        phase = (t % 20.0) / 20.0  # 20 s a swing: the way 2 m -> 4 m (replanned), then back
        way = 2.0 + 2.0 * phase if phase < 0.5 else 4.0 - 2.0 * (phase - 0.5)
        if m.update(t, 0, (16.0, 2.0), way if phase > 0.05 else 4.0, 100):
            saw.append(round(t))
    assert saw and m.exhausted
    # a goal that jumps about while the robot stands is still no progress
    m = ProgressMonitor(StuckConfig(window_s=30.0))
    hits = [m.update(0.1 * k, 0, (16.0 + 0.4 * (k % 2), 2.0), 3.0 + 2.0 * (k % 2), 100)
            for k in range(400)]
    assert any(hits)


def test_new_coverage_after_a_search_round_reset_is_progress():
    # a new search round resets the coverage; before, new floor counted as progress only once
    # the coverage passed its old total, so the next round's first strike came at once
    # (hospital/double seed 19 on the faults branch: a strike 0.2 s into round 2)
    m = ProgressMonitor(StuckConfig(window_s=30.0))
    for k in range(200):  # a first round: 5 new cells a second
        m.update(0.1 * k, 0, None, math.inf, 10 * k // 2)
    assert m.strikes == 0
    strikes = []
    for k in range(200, 800):  # the reset at 20 s, then the new round sees the floor again
        if m.update(0.1 * k, 0, None, math.inf, k - 200):  # 10 new cells a second
            strikes.append(round(0.1 * k, 1))
    assert strikes == [] and m.idle_s(79.9) < 2.5


def test_a_place_walked_to_in_the_last_search_round_is_a_new_goal_in_the_next():
    # the second round walks back to a place it came within 1 m of in the first; measured
    # against that record, 30 s of slow walk toward it (0.075 m/s beside a sleeping patient,
    # seeing little new floor) was no progress and was struck, three times (generated world
    # 153: 59 s without progress, and the round not done at the time limit)
    def second_round(reset: bool) -> list[float]:
        m = ProgressMonitor(StuckConfig(window_s=30.0))
        for k in range(100):  # round 1: to 1 m from the place (once the long way round:
            way = 5.0 - 0.04 * k if k < 50 else 4.5 - 0.07 * (k - 50)  # its record restarted)
            m.update(0.1 * k, 0, (16.4, 14.0), way, 1000 + 10 * k)
        strikes = []
        for k in range(100, 500):  # round 2 (the coverage reset, or not), 4 m away again
            t = 0.1 * k
            cells = (k - 100) // 50 if reset else 2000  # a few new cells now and then
            if m.update(t, 0, (16.4, 14.0), 4.0 - 0.075 * (t - 10.0), cells):
                strikes.append(round(t, 1))
        return strikes

    assert second_round(reset=True) == []
    assert second_round(reset=False) == [40.0]  # no new round: the old record stands


def _follow(m, robot_speed, target_speed, ticks=1200, dt=0.1):
    """A target walks along +x at ``target_speed``; the robot heads for it; strikes."""
    strikes = []
    for k in range(ticks):
        t = dt * k
        at = (5.0 + target_speed * t, 0.0)
        here = (robot_speed * t, 0.0)
        goal = (at[0] - 0.8, 0.0)  # the approach point moves with the target
        if m.update(t, 0, goal, math.dist(here, goal), 100, here, ("doc", at)):
            strikes.append(round(t, 1))
    return strikes


def test_following_a_walking_target_is_progress_standing_while_it_walks_is_not():
    # the goal (an approach point) moves with a walking target, so the distance record to
    # the goal is reset every tick; before, following the doctor ended stuck after 90 s
    assert _follow(ProgressMonitor(StuckConfig(window_s=30.0)), 0.5, 0.5) == []
    assert _follow(ProgressMonitor(StuckConfig(window_s=30.0)), 0.6, 0.5) == []  # closing in
    # the robot stands while the target walks about: strikes as before
    m = ProgressMonitor(StuckConfig(window_s=30.0))
    assert _follow(m, 0.0, 0.5) == [30.0, 60.0, 90.0] and m.exhausted
    # the robot moves but loses ground (a detour that never ends): strikes too
    assert _follow(ProgressMonitor(StuckConfig(window_s=30.0)), 0.2, 0.5)[:1] == [30.0]


def test_a_stuck_robot_re_selects_then_ends_stuck(rooms):
    scn, lab, nba, nav = rooms("F can")
    kn = Knowledge(scn.map, [seen("c", "can", (10.0, 1.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    here = Pose2D(2.0, 3.0, 0.0)  # never moves
    stuck, modes = [], set()
    t = 0.0
    while not ex.finished and t < 200.0:
        d = ex.update(t, here, kn)
        stuck += [e for e in d.events if e.kind == "stuck"]
        modes.add(d.mode)
        t += 0.5
    assert [round(e.t) for e in stuck] == [30, 60, 90]
    # the automaton allows nothing but the can: the strike's hold is not waited out (before,
    # the robot stood 60 s in "wait" after each strike, as in generated world 12), the can
    # is tried again at once
    assert "wait" not in modes and ex.update(t, here, kn).mode != "wait"
    assert ex.failure is not None and ex.failure.kind == "stuck" and ex.failure.subtask == "can"
    assert ex.monitor.longest_s >= 90.0


def test_a_target_person_keep_out_gives_way_to_reach():
    # a lying patient who is a target: the lying keep-out (1.4 m) is wider than reach (1 m);
    # before, no free point was within reach and the goal was unreachable
    from vrpc.navigate import Avoidance, AvoidConfig

    scn, _, _, nav = world("F patient", [{"id": "p", "class": "patient", "shape": "person",
                                              "posture": "lying", "position": [6.0, 3.0]}])
    b = ObjectBelief("p", "patient", (6.0, 3.0), "seen", True, last_seen_s=0.0,
                     size=(1.7, 0.42, 0.4), posture="lying")
    # before: the full lying keep-out was a wall around the target
    before = Avoidance(scn.map, 0.3, nav.config.margin_m, target_classes=(),
                       config=AvoidConfig(pass_m=10.0))
    target = Avoidance(scn.map, 0.3, nav.config.margin_m, target_classes={"patient"},
                       reach_m=1.0)
    nav.set_obstacles(before.people([b], 0.0), 0.0)
    assert nav.approach_point((6.0, 3.0), 1.0, (1.0, 1.0)) is None
    discs = target.people([b], 0.0)
    nav.set_obstacles(discs, 0.0)
    pt = nav.approach_point((6.0, 3.0), 1.0, (1.0, 1.0))
    assert pt is not None and math.dist(pt, (6.0, 3.0)) <= 1.0
    # clear of the body (a capsule along x, 0.22 m thick): footprint 0.3 m
    along = max(-0.655, min(0.655, pt[0] - 6.0))
    assert math.dist(pt, (6.0 + along, 3.0)) >= 0.22 + 0.3
    # it still slows the robot as a lying person does
    assert all(d.keep_m is not None and d.keep_m > d.radius for d in discs)


def test_a_person_seen_where_no_one_can_reach_makes_the_robot_search_on_first():
    # a "doctor" seen inside a closed cubicle (a false sighting on a bed, or one who will walk
    # out): no free point within reach of it. Before: unreachable at once, though most of the
    # hall was unseen and the doctor may stand there; now the robot searches the hall first,
    # and ends unreachable once every reachable place has been seen, in as many search rounds
    # as a target not seen at all (before: at the first round's end; the real doctor, missed
    # by a faulty detector, walked by later: hospital/double seed 19)
    walls = [[[4.0, 1.0], [8.0, 1.0], [8.0, 5.0], [4.0, 5.0], [4.0, 1.0]]]
    scn, lab, nba, nav = world("F doctor", [obj("d", "doctor", (6.0, 3.0), shape="person")],
                               walls=walls)
    kn = Knowledge(scn.map, [seen("d", "doctor", (6.0, 3.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0, config=ExecConfig(look_s=0.5))
    here = Pose2D(2.0, 3.0, 0.0)
    d = ex.update(0.0, here, kn)
    t = 0.5
    while d.goal is None and not ex.finished and t < 3.0:
        d = ex.update(t, here, kn)
        t += 0.5
    assert not ex.finished and d.goal is not None  # a place to search, not a verdict
    assert nav.is_free(*d.goal) and math.dist(d.goal, (6.0, 3.0)) > 1.0
    rounds = []
    while not ex.finished and t < 120.0:
        see_region(kn, (0, 0, 12, 6), t)  # every reachable place seen
        rounds += [e.t for e in ex.update(t, here, kn).events if "round" in e.detail]
        t += 1.0
    assert ex.finished and ex.failure is not None and ex.failure.kind == "unreachable"
    assert ex.failure.subtask == "doctor" and t < 60.0
    assert len(rounds) == ExecConfig().search_rounds - 1  # searched again before the verdict


def test_a_target_person_never_waits_for_its_own_body_to_step_aside():
    # a "doctor" seen lying between a bed and the wall (a false sighting on the bed, as under
    # doubled faults): its own discs and the bed leave no place within reach. Before: the robot
    # waited for "people in the way" (the target's own discs) until the stuck detector ended
    # the run; now its body is no one who steps aside: it searches the hall (search rounds, as
    # for any target: a person may walk in), then ends unreachable
    from vrpc.navigate import Avoidance

    bed = {"box": [6.0, 4.6, 2.0, 1.0], "height": 0.6}
    scn, lab, nba, nav = world("F doctor", [obj("d", "doctor", (2.0, 1.0), shape="person")],
                               furniture=[bed])
    avoid = Avoidance(scn.map, 0.3, nav.config.margin_m, target_classes={"doctor"},
                      reach_m=1.0, hard_margin_m=nav.config.hard_margin_m)
    lying = ObjectBelief("seen:doctor:1", "doctor", (6.1, 5.75), "seen", True, last_seen_s=0.0,
                         size=(1.7, 0.42, 0.4), posture="lying")
    kn = Knowledge(scn.map, [lying])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0, config=ExecConfig(look_s=0.5))
    here = Pose2D(2.0, 3.0, 0.0)
    t, events = 0.0, []
    while not ex.finished and t < 300.0:
        nav.set_obstacles(avoid.people(kn.beliefs(), t), t)
        if t > 5.0:  # the camera sweeps the hall, half a metre a second
            see_region(kn, (0, 0, min(12.0, 0.5 * (t - 5.0)), 6), t)
        d = ex.update(t, here, kn)
        events += d.events
        if d.goal is not None and d.mode == "target" and nav.command(
                here, d.goal, t, 0.5).unreachable:
            events += ex.mark_unreachable(t)
        t += 0.5
    assert not [e for e in events if e.kind == "wait"]  # never waited for its own body
    assert ex.failure is not None and ex.failure.kind == "unreachable"
    assert ex.failure.subtask == "doctor" and t < 60.0  # the hall is all seen at 29 s
    assert "after searching every reachable place" in ex.failure.detail
    assert [e.detail["round"] for e in events if e.kind == "explore" and "round" in e.detail] \
        == [2]
    assert [e.kind for e in events][-1] == "give_up"


def test_no_unreachable_verdict_while_another_way_forward_only_waits_for_people():
    # F can | F doctor: the can is in a closed cabinet (no free point within reach), the
    # doctor's way is held for people in the way. Before: the verdict looked at one way
    # forward only, the can's, and ended the run `unreachable` although the doctor's way
    # only waited; now the robot waits, and takes the doctor once the hold ends
    walls = [[[4.0, 1.0], [8.0, 1.0], [8.0, 5.0], [4.0, 5.0], [4.0, 1.0]]]
    for formula in ("F can | F doctor", "F doctor | F can"):
        scn, lab, nba, nav = world(formula, [obj("c", "can", (6.0, 3.0)),
                                             obj("d", "doctor", (10.0, 3.0))], walls=walls)
        kn = Knowledge(scn.map, [seen("c", "can", (6.0, 3.0)), seen("d", "doctor", (10.0, 3.0))])
        ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
        here = Pose2D(2.0, 3.0, 0.0)
        assert ex.update(0.0, here, kn).prop == "doctor"
        ex.mark_unreachable(0.05, hold_s=20.0)
        t, modes = 0.1, []
        while t < 20.0:
            modes.append(ex.update(t, here, kn).mode)
            assert not ex.finished, (formula, ex.failure)
            t += 1.0
        assert "wait" in modes
        assert ex.update(21.0, here, kn).prop == "doctor"
