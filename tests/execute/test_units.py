"""The executive's parts on a small two-room world: search map, site choice, gate, greedy (1)
and (2), search rounds, blocked sites."""

import numpy as np
import pytest

from vrpc.execute import ExecConfig, PaperExecutive, Site, SiteModel, VrpcExecutive
from vrpc.plan.lasso import Subtask
from vrpc.robot import Pose2D
from vrpc.world import Knowledge, ObjectBelief


def seen(id_, cls, xy, t=0.0):
    return ObjectBelief(id_, cls, xy, "seen", True, last_seen_s=t)


def prior(id_, cls, xy):
    return ObjectBelief(id_, cls, xy, "prior", False)


def see_region(kn: Knowledge, poly_bounds, t=0.0):
    x0, y0, x1, y1 = poly_bounds
    gx, gy = np.meshgrid(np.arange(x0 + 0.05, x1, 0.1), np.arange(y0 + 0.05, y1, 0.1))
    kn.mark_seen(np.column_stack([gx.ravel(), gy.ravel()]), t)


def edge_for(nba, q, prop):
    """The transition out of ``q`` that needs ``prop`` (and leaves q)."""
    for g, d in nba.edges[q]:
        if d != q and any(prop in c.pos for c in g.cubes):
            return d
    raise AssertionError(f"no edge for {prop} from {q}")


def run(ex, kn, pose, t0, t1, dt=0.1):
    events = []
    t = t0
    d = None
    while t <= t1 + 1e-9:
        d = ex.update(t, pose, kn)
        events += d.events
        t += dt
    return d, events


# ------------------------------------------------------------------ the search map
def test_search_map_partitions_the_free_cells_and_measures_coverage(rooms):
    scn, lab, _nba, nav = rooms("F doctor@(RoomA | RoomB)")
    model = SiteModel(lab, nav, ExecConfig())
    sm = model.search
    masks = [sm.region_mask(r) for r in scn.map.regions]
    union = np.logical_or.reduce(masks)
    assert not (union & sm.rest_mask()).any()
    assert np.array_equal(union | sm.rest_mask(), nav.grid.free)
    assert sum(int(m.sum()) for m in masks) == int(union.sum())  # no cell in two regions
    kn = Knowledge(scn.map)
    assert sm.seen_fraction(kn, "RoomA") == 0.0
    see_region(kn, (0, 0, 2.5, 6))
    assert 0.35 < sm.seen_fraction(kn, "RoomA") < 0.65
    assert sm.seen_fraction(kn, "RoomB") == 0.0
    assert sm.region_size("RoomA") == 6.0 and sm.region_size(None) == 12.0


def test_n_of_x_prefers_the_room_not_yet_seen_and_gated_rooms_come_last(rooms):
    scn, lab, _nba, nav = rooms("F doctor@(RoomA | RoomB)")
    here = (6.0, 3.0)  # in the corridor, both rooms equally far
    model = SiteModel(lab, nav, ExecConfig())
    kn = Knowledge(scn.map)
    see_region(kn, scn.map.regions["RoomA"].bounds)
    pt = model.search_point(kn, ("RoomA", "RoomB"), here)
    assert pt is not None and "RoomB" in scn.map.regions_at(*pt)
    # nothing seen, but room B's locate failed (the gate): room A is searched first
    model2 = SiteModel(lab, nav, ExecConfig())
    model2.gated_regions.add("RoomB")
    pt2 = model2.search_point(Knowledge(scn.map), ("RoomA", "RoomB"), here)
    assert pt2 is not None and "RoomA" in scn.map.regions_at(*pt2)
    # the vrpc search sites: one per bind region, the seen one dearer
    sites = model.search_sites("doctor", kn, here)
    assert sorted(s.region for s in sites) == ["RoomB"]  # room A has no unseen place left
    sites = model2.search_sites("doctor", Knowledge(scn.map), here)
    by = {s.region: s for s in sites}
    assert by["RoomB"].extra_m == pytest.approx(6.0) and by["RoomA"].extra_m == 0.0


# ------------------------------------------------------------------ the gate
def test_gate_rules_out_an_empty_locate_after_looking_and_searches_the_other_room(rooms):
    scn, lab, nba, nav = rooms("F doctor@(RoomA | RoomB)")
    kn = Knowledge(scn.map, [prior("d", "doctor", (2.0, 3.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    at = Pose2D(2.5, 3.0, 0.0)  # within reach of the believed doctor
    d, events = run(ex, kn, at, 0.0, 1.0)
    assert d.mode == "look" and not [e for e in events if e.kind == "gate"]
    see_region(kn, scn.map.regions["RoomA"].bounds, 1.0)  # what the look-around showed
    d, events = run(ex, kn, at, 1.1, ex.config.look_s + 0.5)
    gates = [e for e in events if e.kind == "gate"]
    assert len(gates) == 1 and gates[0].detail["object_id"] == "d"
    assert ex.state == min(nba.initial)  # the subtask stays open
    assert "d" in ex.disproved and "RoomA" in ex.sites_model.gated_regions
    site = ex.goal_site
    assert site is not None and site.kind == "search" and site.region == "RoomB"


def test_only_a_confirmed_target_in_reach_completes_the_subtask(rooms):
    scn, lab, nba, nav = rooms("F doctor@(RoomA | RoomB)")
    kn = Knowledge(scn.map, [seen("d", "doctor", (10.0, 3.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    d = ex.update(0.0, Pose2D(6.0, 3.0, 0.0), kn)  # 4 m away: not yet
    assert not d.finished and d.prop == "doctor@(RoomA|RoomB)"
    d = ex.update(0.1, Pose2D(9.3, 3.0, 0.0), kn)
    assert d.finished and d.success
    assert [e.kind for e in d.events] == ["subtask_done"]
    assert ex.records[0].object_id == "d"


# ------------------------------------------------------------------ greedy (1) and (2)
def test_vrpc_greedy_takes_a_closer_confirmed_instance_instead_of_the_plan(rooms):
    scn, lab, nba, nav = rooms("F can")
    q0 = min(nba.initial)
    plan = [Subtask("can", (10.0, 1.0), (), (q0, edge_for(nba, q0, "can")), "prefix")]
    kn = Knowledge(scn.map, [prior("c", "can", (10.0, 1.0))])
    ex = VrpcExecutive(nba, lab, nav, plan, cycles=0)
    here = Pose2D(6.0, 3.0, 0.0)
    assert ex.update(0.0, here, kn).goal is not None and ex.goal_site.belief_id == "c"
    kn.upsert(seen("c2", "can", (3.0, 3.0), 0.1), 0.1)  # a can the map did not know, closer
    d = ex.update(0.1, here, kn)
    assert ex.goal_site.belief_id == "c2"
    greedy = [e for e in d.events if e.kind == "greedy"]
    assert greedy and greedy[0].detail["instead_of"] == "c"


def test_paper_greedy_two_heads_for_the_next_subtask_while_looking(rooms):
    scn, lab, nba, nav = rooms("F(can & X F doctor@RoomB)")
    q0 = min(nba.initial)
    q1 = edge_for(nba, q0, "can")
    q2 = edge_for(nba, q1, "doctor")
    plan = [Subtask("can", None, (), (q0, q1), "prefix"),
            Subtask("doctor@RoomB", (10.0, 3.0), ("RoomB",), (q1, q2), "prefix")]
    kn = Knowledge(scn.map, [prior("d", "doctor", (10.0, 3.0))])  # no word of any can
    ex = PaperExecutive(nba, lab, nav, plan, cycles=0)
    d = ex.update(0.0, Pose2D(2.0, 3.0, 0.0), kn)
    assert d.mode == "search" and d.goal is not None
    assert np.hypot(d.goal[0] - 10.0, d.goal[1] - 3.0) <= 1.5 + 0.15  # the doctor's vicinity
    assert [e.kind for e in d.events] == ["explore"]


# ------------------------------------------------------------------ search rounds
def test_search_rounds_start_again_then_give_up_with_a_reason(rooms):
    scn, lab, nba, nav = rooms("F can")
    kn = Knowledge(scn.map)
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0, config=ExecConfig(search_rounds=2))
    here = Pose2D(6.0, 3.0, 0.0)
    assert ex.update(0.0, here, kn).mode == "search"
    rounds = []
    t = 1.0
    while not ex.finished and t < 100.0:
        see_region(kn, (0, 0, 12, 6), t)  # the camera has now seen every place, again
        d = ex.update(t, here, kn)
        rounds += [e for e in d.events if e.kind == "explore" and "round" in e.detail]
        t += 2.0
    # two rounds in all, the verdict at the end of the second (before: a third round, and
    # the verdict said "2 times"; generated world 195 timed out in it)
    assert [e.detail["round"] for e in rounds] == [2]
    assert ex.finished and not ex.success and t - rounds[0].t >= 10.0  # rounds 10 s apart
    assert "after searching every reachable place 2 times" in ex.reason
    assert ex.failure is not None and ex.failure.kind == "not_found"
    assert ex.failure.subtask == "can"


# ------------------------------------------------------------------ blocked sites
def test_an_unreachable_site_is_held_and_the_robot_waits_then_tries_again(rooms):
    scn, lab, nba, nav = rooms("F can")
    kn = Knowledge(scn.map, [seen("c", "can", (10.0, 1.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    here = Pose2D(6.0, 3.0, 0.0)
    assert ex.update(0.0, here, kn).prop == "can"
    held = ex.mark_unreachable(0.05, hold_s=5.0)
    assert held[0].kind == "unreachable" and held[0].detail["retry_after_s"] == 5.0
    d = ex.update(0.1, here, kn)
    assert d.goal is None and d.mode == "wait"
    waits = [e for e in d.events if e.kind == "wait"]
    assert waits and waits[0].detail["for"] == ["can"]  # the events say what it waits for
    assert not ex.finished  # blocked is not "nothing to find"
    d = ex.update(5.2, here, kn)
    assert d.prop == "can" and ex.goal_site.belief_id == "c"


def test_a_region_being_searched_is_finished_not_left_because_looking_made_it_dearer(rooms):
    scn, lab, nba, nav = rooms("F doctor@(RoomA | RoomB)")
    here = Pose2D(3.0, 3.0, 0.0)  # in room A
    kn = Knowledge(scn.map)
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    ex.update(0.0, here, kn)
    assert ex.goal_site is not None and ex.goal_site.region == "RoomA"
    # the camera has seen room A but for the strip along its far wall: its seen fraction
    # (about 0.8 × 6 m of extra cost) would make room B the cheaper search now ...
    see_region(kn, (1.0, 0.0, 5.0, 6.0), 1.0)
    fresh = VrpcExecutive(nba, lab, nav, [], cycles=0)
    fresh.update(2.0, here, kn)
    assert fresh.goal_site is not None and fresh.goal_site.region == "RoomB"
    # ... but the search under way keeps the cost it began with, and finishes room A
    ex.update(2.0, here, kn)
    site = ex.goal_site
    assert site is not None and site.region == "RoomA" and site.point[0] < 1.0


def test_the_goal_pursued_yields_only_to_a_clearly_cheaper_plan_or_a_confirmed_target():
    from vrpc.execute.types import Site
    from vrpc.execute.vrpc import same_goal

    a = Site("doctor", (1.0, 1.0), "search", region="RoomA", extra_m=1.0)
    assert same_goal(a, Site("doctor", (2.0, 0.5), "search", region="RoomA", extra_m=3.0))
    assert not same_goal(a, Site("doctor", (1.0, 1.0), "search", region="RoomB"))
    assert not same_goal(a, Site("nurse", (1.0, 1.0), "search", region="RoomA"))
    near = Site("doctor", (4.0, 4.0), "search", near="seen:can:1")
    assert same_goal(near, Site("doctor", (5.0, 4.0), "search", near="seen:can:1"))
    assert not same_goal(near, Site("doctor", (4.0, 4.0), "search", near="seen:can:2"))
    loose = Site("doctor", (4.0, 4.0), "search")  # names neither: no goal to keep
    assert not same_goal(loose, loose)
    inst = Site("doctor", (2.0, 3.0), "instance", belief_id="d")
    assert same_goal(inst, Site("doctor", (2.1, 3.0), "instance", belief_id="d"))
    assert not same_goal(inst, Site("doctor", (2.0, 3.0), "instance", belief_id="d2"))


def test_paper_waits_for_people_in_the_way_only_until_a_strike_then_searches(rooms):
    # the only can believed, people in the way of it (held, as the runner holds it): the
    # paper executive waits; waiting is bounded, so the stuck strike after 30 s without
    # progress sends it to search bind[i] for another (before: it waited out all three
    # strikes and ended `stuck`, generated world 45)
    scn, lab, nba, nav = rooms("F can@RoomB")
    q0 = min(nba.initial)
    plan = [Subtask("can@RoomB", (10.0, 1.0), ("RoomB",), (q0, edge_for(nba, q0, "can")),
                    "prefix")]
    kn = Knowledge(scn.map, [seen("c", "can", (10.0, 1.0))])
    ex = PaperExecutive(nba, lab, nav, plan, cycles=0)
    here = Pose2D(6.0, 3.0, 0.0)
    assert ex.update(0.0, here, kn).prop == "can@RoomB"
    ex.mark_unreachable(0.05, hold_s=1e3, reason="people in the way")
    t, modes, events = 0.1, [], []
    while t < 45.0 and not ex.finished:
        d = ex.update(t, here, kn)
        modes.append((round(t, 1), d.mode))
        events += d.events
        t += 0.5
    assert not ex.finished
    assert all(m == "wait" for s, m in modes if s < 29.9)
    stuck = next(e for e in events if e.kind == "stuck")
    search = next(e for e in events if e.kind == "search")
    assert 29.9 <= stuck.t <= 31.0 and search.t >= stuck.t
    assert search.detail["reason"] == "waited for people in the way"
    assert modes[-1][1] == "search" and ex.goal_site is not None
    assert ex.goal_site.kind == "search" and scn.map.in_regions(*ex.goal_site.point, ("RoomB",))


def test_a_place_beside_another_target_keeps_its_name_where_a_region_site_falls_on_it(rooms):
    # greedy (2): the can may be anywhere, the doctor is believed at (10, 3); the unseen place
    # beside the doctor nearest the robot is a search site beside her
    scn, lab, _nba, nav = rooms("F can & F doctor")
    model = SiteModel(lab, nav, ExecConfig())
    kn = Knowledge(scn.map, [prior("d", "doctor", (10.0, 3.0))])
    here = (6.0, 3.0)
    (near,) = model.near_other_targets("can", kn, here, [])
    assert near.kind == "search" and near.near == "d" and near.extra_m == 0.0
    assert np.hypot(near.point[0] - 10.0, near.point[1] - 3.0) <= 3.0 + 0.15
    # a region's priced search site on the same place does not replace it ...
    priced = Site("can", near.point, "search", extra_m=4.0, region="RoomB")
    assert [s.near for s in model.near_other_targets("can", kn, here, [priced])] == ["d"]
    # ... one that costs only its way, or an instance there, does
    free = Site("can", near.point, "search", region="")
    inst = Site("can", near.point, "instance", "c", anchor=near.point)
    assert model.near_other_targets("can", kn, here, [free]) == []
    assert model.near_other_targets("can", kn, here, [inst]) == []
