"""Keep-outs and evasion on a small corridor built in the test (no simulator)."""

import math

import numpy as np
import pytest

from vrpc.control.gait import TROT, WALK
from vrpc.navigate import Avoidance, AvoidConfig
from vrpc.robot import Pose2D
from vrpc.world import ObjectBelief, scenario_from_dict


def _corridor_map():
    doc = {
        "name": "corridor",
        "map": {"size": [11.0, 4.0],
                "walls": [[[0, 0], [11, 0], [11, 4], [0, 4], [0, 0]]],
                "regions": {"Hall": [[0, 0], [11, 0], [11, 4], [0, 4]]}},
        "objects": [{"id": "can_1", "class": "can", "shape": {"cylinder": [0.2, 0.6]},
                     "position": [9.0, 2.0]}],
        "robot": {"model": "kinematic", "start": [1.0, 2.0, 0.0], "radius_m": 0.3},
        "task": {"formula": "F can", "reach_m": 1.0},
    }
    return scenario_from_dict(doc).map


def _walker(x: float, y: float, vx: float, t: float) -> ObjectBelief:
    return ObjectBelief("seen:visitor:1", "visitor", (x, y), "seen", True, True, (vx, 0.0), t)


def test_evasion_keeps_its_side_and_backs_away_from_a_walker_head_on():
    avoid = Avoidance(_corridor_map(), 0.3, 0.12, target_classes=["can"])
    pose = Pose2D(2.0, 1.3, 0.0)  # 1.3 m from the south wall, 2.7 m from the north one
    # its line passes 5 cm north of the robot: the roomier north side is taken
    tw = avoid.evasion(10.0, pose, [_walker(5.0, 1.35, -0.7, 10.0)], 0.4, WALK.limits)
    assert tw is not None and tw.wz == 0.0
    assert tw.vy == pytest.approx(0.15, abs=1e-6)  # the walk gait's whole side-step
    assert -0.2 - 1e-9 <= tw.vx < -0.1  # and backing away along the walk
    # the line estimate jitters 0.25 m to the far side of the robot: the side stays
    now = [_walker(5.0, 1.55, -0.7, 10.1)]
    tw = avoid.evasion(10.1, pose, now, 0.4, WALK.limits)
    assert tw is not None and tw.vy > 0.1
    # a fresh encounter with the same estimate would go south (the side the robot is on)
    fresh = Avoidance(_corridor_map(), 0.3, 0.12, target_classes=["can"])
    tw = fresh.evasion(10.1, pose, now, 0.4, WALK.limits)
    assert tw is not None and tw.vy < -0.1
    # committed to the south, the line moving 0.5 m to the south of the robot turns it round,
    # once it stays there for a second: one estimate is not enough (a walker's velocity
    # estimate 4 m off tilted its line by 0.7 m, and the robot crossed its real line into it:
    # hospital_large)
    now = [_walker(5.0, 0.8, -0.7, 10.15)]
    tw = fresh.evasion(10.15, pose, now, 0.4, WALK.limits)
    assert tw is not None and tw.vy < -0.1
    now = [_walker(4.3, 0.8, -0.7, 11.15)]
    tw = fresh.evasion(11.15, pose, now, 0.4, WALK.limits)
    assert tw is not None and tw.vy > 0.1
    # trot: the side-step is twice as fast
    tw = fresh.evasion(11.15, pose, now, 0.8, TROT.limits)
    assert tw is not None and tw.vy == pytest.approx(0.3, abs=1e-6)
    # someone walking by 1.6 m off, or already past, is no threat
    assert fresh.evasion(10.2, pose, [_walker(5.0, 2.9, -0.7, 10.2)], 0.4, WALK.limits) is None
    assert fresh.evasion(10.3, pose, [_walker(1.0, 1.3, -0.7, 10.3)], 0.4, WALK.limits) is None
    # out of view for 2.5 s (the robot looked away): predicted on, still evaded
    gone = [_walker(6.0, 1.35, -0.7, 10.4)]
    tw = fresh.evasion(12.9, pose, gone, 0.4, WALK.limits)
    assert tw is not None and abs(tw.vy) > 0.1
    assert fresh.evasion(13.5, pose, gone, 0.4, WALK.limits) is None  # forgotten after 3 s


def test_keepouts_target_person_closer_than_bystander_and_walker_predicted():
    cfg = AvoidConfig()
    avoid = Avoidance(_corridor_map(), 0.3, 0.12, target_classes=["nurse"], config=cfg)
    nurse = ObjectBelief("n", "nurse", (5.0, 2.0), "seen", True, last_seen_s=1.0)
    visitor = ObjectBelief("v", "visitor", (8.0, 2.0), "seen", True, last_seen_s=1.0)
    prior = ObjectBelief("p", "visitor", (3.0, 2.0), "prior", False)
    discs = avoid.people([nurse, visitor, prior], 1.0)
    assert [d.position for d in discs] == [(5.0, 2.0), (8.0, 2.0)]  # the map's word is no one
    assert discs[0].radius == pytest.approx(cfg.person_keepout_m - 0.3 - 0.12)
    # a bystander's disc is the passing distance; the rest of the keep-out is a cost (keep_m)
    assert discs[1].radius == pytest.approx(cfg.pass_m - 0.3 - 0.12)
    assert discs[1].keep_m == pytest.approx(cfg.bystander_keepout_m - 0.3 - 0.12)
    walker = _walker(5.0, 2.0, -1.0, 1.0)
    way = avoid.people([walker], 2.0)  # one second after the sighting
    assert len(way) == len(cfg.predict_s)
    assert way[0].position == pytest.approx((4.0, 2.0))  # where the walk has led by now
    assert way[-1].position == pytest.approx((4.0 - cfg.predict_s[-1], 2.0))
    assert way[-1].radius > way[0].radius  # uncertainty grows with the horizon
    assert avoid.people([walker], 1.0 + cfg.obstacle_memory_s + 0.1) == []  # forgotten


def test_objects_are_discs_of_their_size_within_bounds():
    avoid = Avoidance(_corridor_map(), 0.3, 0.12)
    small = ObjectBelief("c", "can", (9.0, 2.0), "seen", True, size=(0.1, 0.1, 0.5))
    big = ObjectBelief("s", "sofa", (4.0, 2.0), "seen", True, size=(3.0, 1.0, 0.8))
    unknown = ObjectBelief("u", "bin", (6.0, 2.0), "prior", False)
    discs = avoid.objects([small, big, unknown], 0.0)
    lo, hi = AvoidConfig().object_radius_range_m
    assert discs[0].radius == lo and discs[-1].radius == AvoidConfig().object_radius_m
    sofa = discs[1:-1]  # elongated: three discs along its longer side, its corners covered
    assert len(sofa) == 3 and all(d.radius <= hi for d in sofa)
    for cx in (2.5, 5.5):
        for cy in (1.5, 2.5):
            assert any(math.dist((cx, cy), d.position) <= d.radius + 1e-9 for d in sofa)
    # a cart 0.8 m x 0.5 m (long, but not three times its width): its corners covered too
    # (before, the end discs missed them by 9 cm, and the robot clipped carts' corners)
    cart = avoid.objects([ObjectBelief("k", "cart", (6.0, 2.0), "seen", True,
                                       size=(0.8, 0.5, 1.0))], 0.0)
    assert len(cart) == 3
    for cx in (5.6, 6.4):
        for cy in (1.75, 2.25):
            assert any(math.dist((cx, cy), d.position) <= d.radius + 1e-9 for d in cart)
    assert max(d.radius for d in cart) < 0.5 * math.hypot(0.8, 0.5)  # closer beside it


def test_a_walker_who_just_stopped_may_walk_on_either_way():
    cfg = AvoidConfig()
    avoid = Avoidance(_corridor_map(), 0.3, 0.12, config=cfg)
    paused = ObjectBelief("v", "visitor", (5.0, 2.0), "seen", True, last_seen_s=10.0,
                          walk_velocity=(0.5, 0.0), walked_s=9.0)
    discs = avoid.people([paused], 10.0)
    xs = sorted(d.position[0] for d in discs)
    reach = 0.5 * cfg.predict_s[-1]
    assert xs[0] == pytest.approx(5.0 - reach) and xs[-1] == pytest.approx(5.0 + reach)
    assert all(d.moving for d in discs)  # a walker's discs: the way opens again soon
    # a person who stands longer than resume_s, or never walked, is one standing disc
    for b in (paused, ObjectBelief("w", "visitor", (5.0, 2.0), "seen", True, last_seen_s=10.0)):
        (d,) = avoid.people([b], 9.0 + cfg.resume_s + 0.1 if b is paused else 10.0)
        assert d.position == (5.0, 2.0) and not d.moving


def test_a_pacers_prediction_turns_round_at_the_end_of_its_lane():
    cfg = AvoidConfig()
    avoid = Avoidance(_corridor_map(), 0.3, 0.12, config=cfg)
    lane = ((2.0, 2.0), (6.0, 2.0))
    pacer = ObjectBelief("v", "visitor", (5.5, 2.0), "seen", True, True, (1.0, 0.0), 1.0,
                         lane=lane)
    way = avoid.people([pacer], 1.0)
    assert max(d.position[0] for d in way) == pytest.approx(6.0)  # never past the turnaround
    assert way[-1].position[0] == pytest.approx(4.5)  # 2 s: 0.5 m on, then 1.5 m back
    assert way[-1].velocity == pytest.approx((-1.0, 0.0))
    # without a lane the walk runs straight on
    straight = avoid.people([ObjectBelief("v", "visitor", (5.5, 2.0), "seen", True, True,
                                          (1.0, 0.0), 1.0)], 1.0)
    assert straight[-1].position[0] == pytest.approx(7.5)


def test_a_pacer_seen_beyond_its_lane_is_predicted_from_where_it_is():
    # a visitor paced x 15..16, then walked on west past the lane's end: projected back onto
    # the lane, its discs stood 0.7 m east of it, and the robot walked into it (world 36)
    cfg = AvoidConfig()
    avoid = Avoidance(_corridor_map(), 0.3, 0.12, config=cfg)
    lane = ((6.0, 2.0), (7.0, 2.0))
    for paused in (False, True):
        kw = (dict(walk_velocity=(-0.5, 0.0), walked_s=0.9) if paused
              else dict(moving=True, velocity=(-0.5, 0.0)))
        left = ObjectBelief("v", "visitor", (5.3, 2.0), "seen", True, last_seen_s=1.0,
                            lane=lane, **kw)
        discs = avoid.people([left], 1.0)
        assert discs[0].position == pytest.approx((5.3, 2.0))
        assert min(d.position[0] for d in discs) < 5.3 - 0.4  # it may walk on west
        if not paused:  # or turn round where it is (the lane's end was seen short)
            assert max(d.position[0] for d in discs) > 5.3 + 0.4
    # on its lane, the lane still turns the prediction round
    on = ObjectBelief("v", "visitor", (6.2, 2.0), "seen", True, True, (-0.5, 0.0), 1.0,
                      lane=lane)
    assert min(d.position[0] for d in avoid.people([on], 1.0)) >= 6.0 - 1e-9


@pytest.mark.parametrize("solid", [
    ObjectBelief("seen:bin:1", "bin", (2.0, 1.9), "seen", True, size=(0.4, 0.4, 0.6),
                 last_seen_s=5.0),
    ObjectBelief("seen:nurse:1", "nurse", (2.0, 1.85), "seen", True, last_seen_s=5.0),
])
def test_a_side_step_never_goes_into_what_stands_beside_the_robot(solid):
    # the walker's line passes just north of the robot, and the north is the roomier side of
    # the corridor: but a bin (or a standing person) stands 0.6 m north of the robot; a generated
    # hospital (world 81) side-stepped into its bin. Alone, the step goes north; beside the bin,
    # it goes south, or backs away along the walk without stepping north
    pose = Pose2D(2.0, 1.3, 0.0)
    walker = _walker(5.0, 1.35, -0.7, 10.0)
    alone = Avoidance(_corridor_map(), 0.3, 0.12, target_classes=["can"])
    tw = alone.evasion(10.0, pose, [walker], 0.4, WALK.limits)
    assert tw is not None and tw.vy > 0.1
    beside = Avoidance(_corridor_map(), 0.3, 0.12, target_classes=["can"])
    tw = beside.evasion(10.0, pose, [walker, solid], 0.4, WALK.limits)
    assert tw is not None and tw.vy < 0.0
    # the room toward the solid ends where the robot's footprint would touch it
    solids = beside.solids([walker, solid])
    assert len(solids) == 1  # the walker is not a solid
    room = beside.room(np.array(pose.xy), np.array([0.0, 1.0]), 2.0, solids)
    assert room <= 0.6 - 0.3 - solids[0, 2] + beside.config.room_step_m + 1e-9


def test_evasion_does_not_back_into_someone_seen_behind():
    """The camera looks ahead: backing away from a walker head-on is blind. Generated world 156:
    evading a visitor coming down a corridor, the robot backed into a second one it had seen
    there a few seconds before. A person seen lately near the way back (where it was, or where
    its walk leads) now stops the back-off; the side-step goes on."""
    pose = Pose2D(5.0, 1.3, 0.0)
    head_on = _walker(8.0, 1.35, -0.7, 20.0)

    def evade(*others: ObjectBelief) -> tuple[float, float]:
        avoid = Avoidance(_corridor_map(), 0.3, 0.12, target_classes=["can"])
        tw = avoid.evasion(20.0, pose, [head_on, *others], 0.4, WALK.limits)
        assert tw is not None
        return tw.vx, tw.vy

    vx, vy = evade()
    assert vx < -0.1 and vy > 0.1  # alone: back away and step aside
    still = ObjectBelief("seen:visitor:2", "visitor", (3.9, 1.5), "seen", True, last_seen_s=17.0)
    vx, vy = evade(still)
    assert vx == pytest.approx(0.0, abs=1e-9) and vy == pytest.approx(0.15, abs=1e-6)
    # seen walking away from the way back, but where it was is near it: still no back-off
    away = ObjectBelief("seen:visitor:2", "visitor", (3.9, 1.5), "seen", True, True,
                        (0.0, 0.6), 18.0)
    assert evade(away)[0] == pytest.approx(0.0, abs=1e-9)
    # seen walking toward the way back from 2 m off it
    coming = ObjectBelief("seen:visitor:2", "visitor", (3.5, 3.6), "seen", True, True,
                          (0.0, -0.9), 18.0)
    assert evade(coming)[0] == pytest.approx(0.0, abs=1e-9)
    # seen long ago, or ahead of the robot, or far off the way back: the back-off stays
    old = ObjectBelief("seen:visitor:2", "visitor", (3.9, 1.5), "seen", True, last_seen_s=5.0)
    ahead = ObjectBelief("seen:visitor:2", "visitor", (6.5, 1.0), "seen", True, last_seen_s=19.0)
    off = ObjectBelief("seen:visitor:2", "visitor", (4.0, 3.5), "seen", True, last_seen_s=19.0)
    for other in (old, ahead, off):
        assert evade(other)[0] < -0.1
