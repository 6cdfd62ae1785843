"""Offline pre-planner: the product move rule, TL-RRT*, the exact baseline, decomposition, CLI."""

from __future__ import annotations

import copy
import itertools
import json
import math
from pathlib import Path

import numpy as np
import pytest
import shapely
import yaml
from shapely.geometry import LineString

from vrpc.cli import main
from vrpc.errors import PlanningError
from vrpc.ltl import ConstrainedTask, holds
from vrpc.plan import PlanResult, plan_from, plan_scenario, prior_beliefs
from vrpc.world import ObjectBelief, load_scenario, scenario_from_dict, scenario_path
from vrpc.world.labeling import Labeling


def _walk_word(labeling: Labeling, beliefs: list[ObjectBelief], pts: list[list[float]],
               step: float, first: bool) -> list[frozenset[str]]:
    """Labels sampled along a polyline every ``step`` [m], each vertex once."""
    out = []
    if first:
        out.append(labeling.label(pts[0][0], pts[0][1], beliefs))
    for a, b in itertools.pairwise(pts):
        n = max(1, math.ceil(math.dist(a, b) / step))
        for k in range(1, n):
            t = k / n
            out.append(labeling.label(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]),
                                      beliefs))
        out.append(labeling.label(b[0], b[1], beliefs))
    return out


def _check_plan_json(name: str, res: PlanResult, step: float) -> None:
    """Walk the JSON's prefix and suffix: clear of obstacles, and the traced word satisfies φ."""
    scn = load_scenario(name)
    doc = json.loads(json.dumps(res.to_json()))
    prefix, suffix = doc["prefix"], doc["suffix"]
    assert prefix[0] == pytest.approx(list(scn.robot.start[:2]))
    assert prefix[-1] == suffix[0] and suffix[0] == suffix[-1]
    assert doc["cost"] == pytest.approx(doc["prefix_cost"] + doc["suffix_cost"], abs=1e-5)
    # geometry, straight from the map's obstacle polygons
    obstacles = shapely.union_all(list(scn.map.obstacles))
    r = scn.robot.radius_m
    w, h = scn.map.size
    for a, b in itertools.pairwise(prefix + suffix[1:]):
        if a == b:
            continue
        seg = LineString([a, b])
        assert seg.distance(obstacles) >= r - 1e-9 and not seg.intersects(obstacles)
        for p in (a, b):
            assert r - 1e-9 <= p[0] <= w - r + 1e-9 and r - 1e-9 <= p[1] <= h - r + 1e-9
    length = sum(math.dist(a, b) for a, b in itertools.pairwise(prefix))
    assert doc["prefix_cost"] == pytest.approx(scn.task.w_prefix * length, abs=1e-4)
    # the word the path traces, labelled by the world's own labelling function
    ct = ConstrainedTask.parse(scn.task.formula)
    lab = Labeling(ct, scn.map, scn.classes, scn.task.reach_m)
    beliefs = list(res.beliefs)
    pw = _walk_word(lab, beliefs, prefix, step, True)
    cw = _walk_word(lab, beliefs, suffix, step, False)
    assert holds(ct.formula, pw, cw)


@pytest.fixture(scope="module")
def hospital() -> PlanResult:
    return plan_scenario(load_scenario("hospital"), seed=0, budget_s=1.0, exact=True)


@pytest.fixture(scope="module")
def case1() -> PlanResult:
    return plan_scenario(load_scenario("tlrrt_case1"), seed=0, budget_s=1.0, exact=True)


def test_move_rule_is_sound_for_dense_walkers() -> None:
    """Every move the product space allows is accepted by the automaton on dense samples."""
    res = plan_scenario(load_scenario("tlrrt_case1"), seed=1)
    space, buchi = res.space, res.buchi
    names = space.nba.names
    rng = np.random.default_rng(7)
    checked = 0
    for _ in range(160):
        a = tuple(rng.uniform(0, 1, 2).tolist())
        b = tuple(rng.uniform(0, 1, 2).tolist())
        if math.dist(a, b) > 0.5:
            continue
        for q in range(space.nba.n):
            moves = space.move(a, q, b)
            for q2 in range(space.nba.n):
                if not (moves >> q2) & 1:
                    continue
                for step in (space.min_piece_m * 0.9,):
                    n = max(1, math.ceil(math.dist(a, b) / step))
                    states = frozenset({names[q]})
                    for k in range(1, n + 1):
                        t = k / n
                        x = (a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
                        letter = res.labeling.label(x[0], x[1], res.beliefs)
                        states = frozenset().union(*(buchi.successors(s, letter)
                                                     for s in states))
                    assert names[q2] in states
                    checked += 1
    assert checked > 20


def test_hospital_suffix_is_fig4_cycle(hospital: PlanResult) -> None:
    suffix = [(s.prop, s.locate) for s in hospital.subtasks if s.part == "suffix"]
    assert sorted(p for p, _ in suffix) == ["can", "doctor@(RoomB|RoomC)", "nurse@RoomA"]
    where = dict(suffix)
    assert where["nurse@RoomA"] == (4.0, 3.5)
    assert where["doctor@(RoomB|RoomC)"] == (12.0, 12.5)   # the prior map's doctor, in room B
    assert where["can"] == (21.0, 2.0)                     # trash can b, the known one
    doctor = next(s for s in hospital.subtasks if s.plain == "doctor")
    assert doctor.bind == ("RoomB", "RoomC") and doctor.object_id == "doctor_1"


def test_hospital_within_5_percent_of_exact(hospital: PlanResult) -> None:
    assert hospital.optimal is not None
    assert hospital.plan.cost <= 1.05 * hospital.optimal.cost
    assert hospital.plan.cost >= 0.97 * hospital.optimal.cost  # the baseline is near-optimal


def test_case1_cost(case1: PlanResult) -> None:
    assert case1.optimal is not None
    assert case1.optimal.cost == pytest.approx(0.5625, abs=0.005)
    assert case1.optimal.suffix_length == pytest.approx(0.4, abs=0.005)
    assert case1.plan.cost <= 0.591
    assert case1.plan.cost <= 1.05 * case1.optimal.cost
    p = case1.plan
    assert p.cost == pytest.approx(0.2 * p.prefix_length + 0.8 * p.suffix_length)


def test_hospital_plan_json_walk(hospital: PlanResult) -> None:
    _check_plan_json("hospital", hospital, step=0.02)


def test_case1_plan_json_walk(case1: PlanResult) -> None:
    _check_plan_json("tlrrt_case1", case1, step=0.0008)


def test_exact_plans_walk_too(hospital: PlanResult, case1: PlanResult) -> None:
    for name, res in (("hospital", hospital), ("tlrrt_case1", case1)):
        assert res.optimal is not None
        alt = PlanResult(name, 0, res.optimal, (), 0.0, 0.0, None, res.beliefs, res.space,
                         res.buchi, res.labeling)
        _check_plan_json(name, alt, step=0.02 if name == "hospital" else 0.0008)


def test_office_goes_through_c_and_d() -> None:
    scn = load_scenario("office")
    res = plan_scenario(scn, seed=0)
    pts = res.plan.prefix_points
    visited: set[str] = set()
    for a, b in itertools.pairwise(pts):
        for t in np.linspace(0, 1, 60):
            visited |= scn.map.regions_at(a[0] + t * (b[0] - a[0]), a[1] + t * (b[1] - a[1]))
    assert {"AreaC", "AreaD"} <= visited
    props = [s.prop for s in res.subtasks]
    assert set(props[:2]) == {"water", "bag"} and props[2] == "human@(AreaA|AreaB)"
    human = res.subtasks[2]
    assert human.object_id is None and human.locate is not None   # optimistic placement
    assert scn.map.in_regions(*human.locate, ("AreaA", "AreaB"))
    _check_plan_json("office", res, step=0.01)


def test_hospital_large_crosses_stairs_and_patient_ward() -> None:
    scn = load_scenario("hospital_large")
    res = plan_scenario(scn, seed=0)
    (stairs,) = scn.map.terrain
    loop = LineString(res.plan.suffix_points)
    assert loop.intersects(stairs.shape)
    assert loop.intersects(scn.map.regions["WardA"])


def test_unknown_unconstrained_target_has_no_locate() -> None:
    d = yaml.safe_load(scenario_path("hospital").read_text())
    for o in d["objects"]:
        if o["class"] == "can":
            o.pop("prior", None)
    res = plan_scenario(scenario_from_dict(d), seed=0)
    can = [s for s in res.subtasks if s.plain == "can"]
    assert can and all(s.locate is None and s.bind == () for s in can)


def test_plan_from_mid_task_state() -> None:
    scn = load_scenario("hospital")
    base = plan_scenario(scn, seed=0)
    nurse = next(s for s in base.subtasks if s.plain == "nurse")
    after_nurse = nurse.nba_edge[1]
    res = plan_from(base.labeling, base.buchi, (12.0, 6.0), prior_beliefs(scn, 0),
                    start_states=[after_nurse], radius_m=0.3, seed=3)
    assert res.subtasks[0].plain == "doctor"
    # with the doctor seen in room C the plan goes there instead
    seen = [b for b in prior_beliefs(scn, 0) if b.cls != "doctor"]
    seen.append(ObjectBelief("doctor_1", "doctor", (20.0, 12.5), "seen", True))
    res2 = plan_from(base.labeling, base.buchi, (12.0, 6.0), seen, start_states=[after_nurse],
                     radius_m=0.3, seed=3)
    assert res2.subtasks[0].locate == (20.0, 12.5)


def test_anytime_refines() -> None:
    scn = load_scenario("tlrrt_case1")
    first = plan_scenario(scn, seed=4)
    anytime = plan_scenario(scn, seed=4, budget_s=1.5)
    assert anytime.plan.cost <= 0.591 and anytime.plan.cost <= first.plan.cost * 1.03
    assert anytime.planning_time_s >= 1.2


def test_when_sampling_gives_up_the_exact_roadmap_plans() -> None:
    # TL-RRT* gives up after a count of iterations (before: after 60 s of wall time, so a
    # generated office with doors in series round a forbidden room planned alone in 44 s and
    # failed `infeasible_task` on a loaded machine); the exact roadmap then decides
    from vrpc.plan.tlrrt import TLRRTParams

    scn = load_scenario("tlrrt_case1")
    base = plan_scenario(scn, seed=2)
    start = (scn.robot.start[0], scn.robot.start[1])
    starved = plan_from(base.labeling, base.buchi, start, list(base.beliefs),
                        radius_m=scn.robot.radius_m, w_prefix=scn.task.w_prefix,
                        w_suffix=scn.task.w_suffix, seed=2, params=TLRRTParams(first_iters=1))
    assert starved.optimal is not None and starved.plan == starved.optimal
    # the roadmap's optimum: near the sampled and polished lasso
    assert base.plan.cost * 0.8 <= starved.plan.cost <= base.plan.cost * 1.25
    assert starved.subtasks  # a plan like any other: cut into subtasks


def test_same_seed_same_plan() -> None:
    scn = load_scenario("tlrrt_case1")
    a, b = plan_scenario(scn, seed=2), plan_scenario(scn, seed=2)
    assert a.plan.prefix_points == b.plan.prefix_points
    assert a.plan.suffix_points == b.plan.suffix_points


# ----------------------------------------------------------------------------- bad input
def _hospital_doc() -> dict:
    return copy.deepcopy(yaml.safe_load(scenario_path("hospital").read_text()))


def test_unreachable_target_names_it() -> None:
    d = _hospital_doc()
    d["map"]["walls"].append([[4.9, 6.0], [6.7, 6.0]])    # close room A's door
    with pytest.raises(PlanningError, match=r"nurse@RoomA"):
        plan_scenario(scenario_from_dict(d), seed=0)


def test_unreachable_region_names_it() -> None:
    scn = load_scenario("tlrrt_case1")
    d = yaml.safe_load(scenario_path("tlrrt_case1").read_text())
    d["map"]["furniture"].append({"box": [0.175, 0.8, 0.35, 0.4]})   # bury l1
    d["task"]["formula"] = "F l1 & G !l5"
    with pytest.raises(PlanningError, match=r"\bl1\b"):
        plan_scenario(scenario_from_dict(d), seed=0)
    assert scn.name == "tlrrt_case1"


def test_start_inside_obstacle() -> None:
    base = plan_scenario(load_scenario("hospital"), seed=0)
    with pytest.raises(PlanningError, match="inside an obstacle"):
        plan_from(base.labeling, base.buchi, (2.0, 1.5), list(base.beliefs), radius_m=0.3)


def test_unsatisfiable_task() -> None:
    d = yaml.safe_load(scenario_path("tlrrt_case1").read_text())
    d["task"]["formula"] = "F l1 & G !l1"
    with pytest.raises(PlanningError, match="unsatisfiable"):
        plan_scenario(scenario_from_dict(d), seed=0)


def test_cli_plan_json_and_errors(tmp_path: Path, capsys: pytest.CaptureFixture[str]) -> None:
    out = tmp_path / "plan.json"
    png = tmp_path / "plan.png"
    assert main(["plan", "tlrrt_case1", "--json", str(out), "--png", str(png)]) == 0
    doc = json.loads(out.read_text())
    assert set(doc) == {"scenario", "seed", "cost", "prefix_cost", "suffix_cost",
                        "planning_time_s", "optimal_cost", "subtasks", "prefix", "suffix"}
    assert doc["optimal_cost"] is None and doc["scenario"] == "tlrrt_case1"
    assert set(doc["subtasks"][0]) == {"prop", "locate", "bind", "part"}
    assert png.read_bytes()[:4] == b"\x89PNG"
    assert main(["map", "office", "--png", str(tmp_path / "m.png")]) == 0
    # a typo in a key
    d = _hospital_doc()
    d["task"]["formla"] = d["task"].pop("formula")
    bad = tmp_path / "bad.yaml"
    bad.write_text(yaml.safe_dump(d))
    capsys.readouterr()
    assert main(["plan", str(bad)]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vrpc: error:") and "task.formla" in err
    # walls that leave no way
    d = _hospital_doc()
    d["map"]["walls"].append([[4.9, 6.0], [6.7, 6.0]])
    bad.write_text(yaml.safe_dump(d))
    assert main(["plan", str(bad)]) == 2
    assert "nurse@RoomA" in capsys.readouterr().err
