"""The reactive executive's decisions on hand-made knowledge (no simulator)."""

import numpy as np

from vrpc.execute import PaperExecutive, VrpcExecutive
from vrpc.navigate import Navigator
from vrpc.plan import scenario_labeling, task_automaton
from vrpc.plan.lasso import Subtask
from vrpc.robot import Pose2D
from vrpc.world import Knowledge, ObjectBelief, load_scenario


def office_parts():
    scn = load_scenario("office")
    lab = scenario_labeling(scn)
    nba = task_automaton(scn.task.formula, lab)
    return scn, lab, nba, Navigator(scn.map, scn.robot.radius_m)


def seen(id_, cls, xy, t=0.0):
    return ObjectBelief(id_, cls, xy, "seen", True, last_seen_s=t)


def test_vrpc_takes_the_order_the_world_offers():
    scn, lab, nba, nav = office_parts()
    # both orders are allowed; the bag is much closer to the robot than the water
    kn = Knowledge(scn.map, [seen("w", "water", (1.2, 1.2)), seen("b", "bag", (9.0, 2.0)),
                             seen("h", "human", (9.5, 3.0))])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    d = ex.update(0.0, Pose2D(10.5, 2.5, 3.14), kn)
    assert d.prop == "bag"
    # mirrored: the water is closer
    kn2 = Knowledge(scn.map, [seen("w", "water", (9.0, 2.0)), seen("b", "bag", (1.2, 1.2)),
                              seen("h", "human", (9.5, 3.0))])
    ex2 = VrpcExecutive(nba, lab, nav, [], cycles=0)
    assert ex2.update(0.0, Pose2D(10.5, 2.5, 3.14), kn2).prop == "water"


def test_only_confirmed_targets_move_the_automaton():
    scn, lab, nba, nav = office_parts()
    here = (9.0, 2.5)
    prior = ObjectBelief("b", "bag", (9.0, 2.0), "prior", False)
    kn = Knowledge(scn.map, [prior])
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    ex.update(0.0, Pose2D(*here, 0.0), kn)
    assert ex.state == min(nba.initial)  # the prior map alone never confirms (the gate)
    kn.upsert(seen("b", "bag", (9.0, 2.0), 0.1), 0.1)
    d = ex.update(0.1, Pose2D(*here, 0.0), kn)
    assert ex.state != min(nba.initial)
    assert d.events[0].kind == "subtask_done"  # then it explores for the unknown water
    assert ex.records[0].prop == "bag" and ex.records[0].object_id == "b"


def test_paper_greedy_takes_a_closer_confirmed_instance_in_bind():
    scn = load_scenario("hospital")
    lab = scenario_labeling(scn)
    nba = task_automaton(scn.task.formula, lab)
    nav = Navigator(scn.map, scn.robot.radius_m)
    first = nba.edges[min(nba.initial)]
    to_nurse = next(d for g, d in first if any("nurse" in c.pos for c in g.cubes) and d != 0)
    subs = [Subtask("nurse@RoomA", (4.0, 3.5), ("RoomA",), (0, to_nurse), "suffix", "nurse",
                    "nurse_1")]
    kn = Knowledge(scn.map, [ObjectBelief("nurse_1", "nurse", (4.0, 3.5), "prior", False)])
    ex = PaperExecutive(nba, lab, nav, subs, cycles=1)
    pose = Pose2D(6.0, 5.0, 0.0)
    assert ex.update(0.0, pose, kn).goal is not None
    # a second nurse is confirmed in room A, closer than the planned one: greedy (1)
    kn.upsert(seen("seen:nurse:1", "nurse", (6.5, 4.0)), 0.1)
    d = ex.update(0.1, pose, kn)
    kinds = [e.kind for e in d.events]
    assert "greedy" in kinds
    assert ex.goal_site is not None and ex.goal_site.belief_id == "seen:nurse:1"
    # a confirmed nurse outside room A does not satisfy bind[i]: no switch to it
    ex2 = PaperExecutive(nba, lab, nav, subs, cycles=1)
    kn2 = Knowledge(scn.map, [ObjectBelief("nurse_1", "nurse", (4.0, 3.5), "prior", False),
                              seen("seen:nurse:2", "nurse", (6.5, 7.0))])
    ex2.update(0.0, pose, kn2)
    assert ex2.goal_site is not None and ex2.goal_site.belief_id == "nurse_1"


def test_a_stale_map_makes_its_other_priors_places_to_search():
    scn, lab, nba, nav = office_parts()
    water = ObjectBelief("water_1", "water", (2.0, 5.6), "prior", False)
    here = (8.9, 4.5)
    ex = VrpcExecutive(nba, lab, nav, [], cycles=0)
    kn = Knowledge(scn.map, [water])
    # the map not yet found wrong: the water is where the map says, nothing else is proposed
    assert [s.kind for s in ex.sites("water", kn, here)] == ["instance"]
    # the camera found the bag's prior place empty: the map is stale
    ex.disproved.add("bag_1")
    sites = ex.sites("water", kn, here)
    assert sites[0].kind == "instance"
    regions = {s.region for s in sites if s.kind == "search"}
    assert {"AreaA", "AreaB", "AreaC", "AreaD"} <= regions
    # areas B and D were looked at on the way (the camera's coverage)
    xs, ys = np.meshgrid(np.arange(6.1, 12.0, 0.2), np.arange(0.1, 8.0, 0.2))
    kn.mark_seen(np.column_stack([xs.ravel(), ys.ravel()]), 0.0)
    # the bag and the water may be anywhere, the human only in A or B (B is seen): one look
    # into area A serves all three, so the robot goes there first and not to C
    d = ex.update(0.0, Pose2D(*here, 0.0), kn)
    assert d.goal is not None and scn.map.in_regions(*d.goal, ("AreaA",))
    assert ex.goal_site is not None and ex.goal_site.kind == "search"
    # without the doubt, the map's water in C is the way
    ex2 = VrpcExecutive(nba, lab, nav, [], cycles=0)
    d2 = ex2.update(0.0, Pose2D(*here, 0.0), kn)
    assert d2.goal is not None and not scn.map.in_regions(*d2.goal, ("AreaA",))
