"""World model: bundled scenarios, the loader's errors, episodes, labelling, geometry, drawing."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import numpy as np
import pytest
import yaml
from shapely.geometry import Point

from vrpc.errors import ScenarioError
from vrpc.ltl import ConstrainedTask
from vrpc.world import (
    Knowledge,
    ObjectBelief,
    bundled_scenarios,
    load_scenario,
    scenario_from_dict,
    scenario_path,
)
from vrpc.world.labeling import Labeling

BUNDLED = ["hospital", "hospital_large", "office", "tlrrt_case1"]


def _doc(name: str) -> dict:
    return yaml.safe_load(scenario_path(name).read_text())


def test_bundled_list() -> None:
    assert set(BUNDLED) <= set(bundled_scenarios())


@pytest.mark.parametrize("name", BUNDLED)
def test_bundled_load_and_episode(name: str) -> None:
    scn = load_scenario(name)
    ep0, ep0b = scn.episode(0), scn.episode(0)
    assert [o.start for o in ep0.objects] == [o.start for o in ep0b.objects]
    checker = scn.map.checker(scn.robot.radius_m)
    assert checker.point_free(scn.robot.start[0], scn.robot.start[1])
    for o in ep0.objects:  # static objects stand clear of walls and furniture
        if o.is_static:
            assert scn.map.checker(0.0).point_free(*o.start)


def test_hospital_story() -> None:
    scn = load_scenario("hospital")
    prior = {p.id: p for p in scn.episode(0).prior}
    assert scn.map.regions_at(*prior["doctor_1"].position) == {"RoomB"}
    doctor = {o.id: o for o in scn.episode(0).objects}["doctor_1"]
    assert "RoomC" in scn.map.regions_at(*doctor.start)
    assert "can_a" not in prior  # unknown to the prior map
    # can a is closer than can b to the way out of room C
    door_c = (19.8, 10.0)
    objs = {o.id: o for o in scn.episode(0).objects}
    assert math.dist(objs["can_a"].start, door_c) < math.dist(objs["can_b"].start, door_c)


def test_office_story() -> None:
    scn = load_scenario("office")
    ep = scn.episode(0)
    prior = {p.id: p for p in ep.prior}
    truth = {o.id: o for o in ep.objects}
    assert scn.map.regions_at(*prior["water_1"].position) == {"AreaC"}
    assert scn.map.regions_at(*prior["bag_1"].position) == {"AreaD"}
    assert scn.map.regions_at(*truth["water_1"].start) == {"AreaA"}
    assert scn.map.regions_at(*truth["bag_1"].start) == {"AreaA"}
    seen = {next(iter(scn.map.regions_at(*scn.episode(s).objects[2].start))) for s in range(12)}
    assert seen == {"AreaA", "AreaB"}


def test_hospital_large_story() -> None:
    scn = load_scenario("hospital_large")
    (stairs,) = scn.map.terrain
    assert stairs.steps == 6 and stairs.rise == pytest.approx(0.08)
    assert max(stairs.tread_heights()) == pytest.approx(0.48)
    objs = {o.id: o for o in scn.episode(0).objects}
    assert objs["patient_1"].posture == "lying" and objs["patient_1"].is_static
    assert sum(1 for o in objs.values() if not o.is_static) >= 3
    # the stairs span the whole corridor: no way from west to east avoids them
    free = scn.map.checker(scn.robot.radius_m).free
    blocked = free.difference(stairs.shape.buffer(0.01))
    west, east = Point(2.0, 12.0), Point(38.0, 12.0)
    parts = [g for g in getattr(blocked, "geoms", [blocked]) if g.covers(west)]
    assert parts and not parts[0].covers(east)


def test_tlrrt_case1_geometry() -> None:
    scn = load_scenario("tlrrt_case1")
    corners = {"l1": (0.1, 0.7), "l2": (0.7, 0.7), "l3": (0.7, 0.3), "l4": (0.3, 0.3),
               "l5": (0.0, 0.1), "l6": (0.0, 0.4)}
    for name, (x, y) in corners.items():
        poly = scn.map.regions[name]
        assert poly.area == pytest.approx(0.02)
        verts = {(round(a, 9), round(b, 9)) for a, b in poly.exterior.coords}
        assert verts == {(x, y), (round(x + 0.2, 9), y), (x, round(y + 0.2, 9))}
    c = scn.map.checker(0.0)
    assert not c.point_free(0.5, 0.1) and not c.point_free(0.5, 0.9)
    assert c.point_free(0.5, 0.5)
    assert scn.task.w_prefix == 0.2 and scn.task.w_suffix == 0.8


@pytest.mark.parametrize(
    ("mutate", "path"),
    [
        (lambda d: d["objects"][0].__setitem__("postion", [1, 1]), "objects[0].postion"),
        (lambda d: d["robot"].__setitem__("start", [0.1, 0.1, 0.0]), "robot.start"),
        (lambda d: d["task"].__setitem__("formula", "GF nurse@RoomZ"), "task.formula"),
        (lambda d: d["map"]["terrain"][0].__setitem__("steps", 0), "map.terrain[0].steps"),
        (lambda d: d["objects"][5]["motion"].__setitem__("speed", -1.0),
         "objects[5].motion.speed"),
    ],
)
def test_loader_errors_name_the_key(mutate, path: str) -> None:  # type: ignore[no-untyped-def]
    d = copy.deepcopy(_doc("hospital_large"))
    mutate(d)
    with pytest.raises(ScenarioError) as e:
        scenario_from_dict(d)
    assert e.value.path == path


def test_constraint_naming_missing_region_message() -> None:
    d = copy.deepcopy(_doc("hospital"))
    d["task"]["formula"] = "GF doctor@(RoomB | RoomQ)"
    with pytest.raises(ScenarioError, match="RoomQ"):
        scenario_from_dict(d)


def test_labeling_regions_and_targets() -> None:
    scn = load_scenario("hospital")
    ct = ConstrainedTask.parse("GF nurse@RoomA & GF doctor@(RoomB | RoomC) & GF can & F RoomC")
    lab = Labeling(ct, scn.map, scn.classes, 1.0)
    prior = [ObjectBelief(p.id, p.cls, p.position, "prior", False) for p in scn.episode(0).prior]
    assert lab.label(4.5, 3.5, prior) == {"nurse"}
    assert lab.label(12.0, 12.0, prior) == {"doctor"}
    assert lab.label(20.0, 12.0, prior) == {"RoomC"}
    # a doctor believed outside the allowed regions does not count
    moved = [ObjectBelief("doctor_1", "doctor", (12.0, 8.0), "prior", False)]
    assert lab.label(12.0, 8.0, moved) == frozenset()
    assert lab.label(21.0, 2.0, prior, confirmed_only=True) == frozenset()
    k = Knowledge(scn.map, prior)
    assert [b.id for b in lab.instances("can", k.beliefs())] == ["can_b"]


def test_checker_segment_and_points_agree() -> None:
    scn = load_scenario("hospital")
    c = scn.map.checker(0.3)
    rng = np.random.default_rng(3)
    pts = rng.uniform((0, 0), (24, 16), size=(400, 2))
    vec = c.points_free(pts)
    assert all(bool(v) == c.point_free(*p) for p, v in zip(pts, vec, strict=True))
    assert not c.segment_free((4.0, 3.0), (4.0, 8.0))   # through room A's north wall
    assert c.segment_free((5.8, 4.0), (5.8, 8.0))       # through its door
    assert c.clearance(4.0, 3.0) > 0.5


@pytest.mark.parametrize("name", BUNDLED)
def test_draw_map_png(tmp_path: Path, name: str) -> None:
    from vrpc.world.draw import save_map_png

    out = save_map_png(tmp_path / f"{name}.png", load_scenario(name), 0,
                       prefix=[(1.0, 1.0), (2.0, 2.0)], suffix=[(2.0, 2.0), (3.0, 2.0), (2.0, 2.0)])
    data = out.read_bytes()
    assert data[:8] == b"\x89PNG\r\n\x1a\n" and len(data) > 5000


def test_split_word_error_suggests_the_quoted_form() -> None:
    d = copy.deepcopy(_doc("hospital"))
    d["map"]["regions"]["FireExit"] = d["map"]["regions"].pop("Storage")
    scn = scenario_from_dict(d)
    with pytest.raises(ScenarioError) as e:
        Labeling(ConstrainedTask.parse("GF can & F FireExit"), scn.map, scn.classes, 1.0)
    msg = str(e.value)
    assert "'ireExit' is neither a region" in msg and 'did you mean "FireExit" (quoted)?' in msg
    lab = Labeling(ConstrainedTask.parse('GF can & F "FireExit"'), scn.map, scn.classes, 1.0)
    assert "FireExit" in lab.region_props


@pytest.mark.parametrize("name", ["F", "U", "GF", "true", "xor"])
def test_operator_names_are_rejected_for_regions_and_classes(name: str) -> None:
    d = copy.deepcopy(_doc("hospital"))
    d["map"]["regions"][name] = d["map"]["regions"].pop("Storage")
    with pytest.raises(ScenarioError, match="LTL operator or constant") as e:
        scenario_from_dict(d)
    assert e.value.path == f"map.regions.{name}"
    if name[0].islower():
        d = copy.deepcopy(_doc("hospital"))
        d["objects"][0]["class"] = name
        with pytest.raises(ScenarioError, match="LTL operator or constant") as e:
            scenario_from_dict(d)
        assert e.value.path == "objects[0].class"
