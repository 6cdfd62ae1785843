"""The world generator: seeded, versioned, ordinary scenario YAML, feasible by construction."""

from __future__ import annotations

import pytest
import shapely

from vrpc.errors import VrpcError
from vrpc.world import load_scenario
from vrpc.world.procedural import (
    FAMILIES,
    GENERATOR_VERSION,
    MAX_TIME_S,
    STREAMS_VERSION,
    family_for,
    generate,
    generate_world,
    parse_seeds,
    to_yaml,
)
from vrpc.world.procedural_layout import DOOR_WIDTH_M


@pytest.mark.parametrize("family", FAMILIES)
def test_same_seed_same_world_and_yaml_round_trip(family, tmp_path):
    a = generate_world(3, family)
    b = generate_world(3, family)
    assert a.document == b.document and to_yaml(a) == to_yaml(b)
    assert generate_world(4, family).document != a.document
    assert f"v{GENERATOR_VERSION}" in a.scenario.name and family in a.scenario.name
    path = tmp_path / "w.yaml"
    path.write_text(to_yaml(a))
    scn = load_scenario(path)  # ordinary scenario YAML
    assert scn.task.formula == a.scenario.task.formula
    assert scn.map.size == a.scenario.map.size and len(scn.objects) == len(a.scenario.objects)
    assert scn.infeasible == a.infeasible


def test_family_by_seed_and_bad_arguments():
    assert [family_for(s) for s in range(4)] == ["hospital", "office", "warehouse", "hospital"]
    assert generate(5).name == generate_world(5, "warehouse").scenario.name
    with pytest.raises(VrpcError, match="seed"):
        generate_world(-1)
    with pytest.raises(VrpcError, match="family"):
        generate_world(0, "castle")  # type: ignore[arg-type]
    assert parse_seeds("0-3,7") == [0, 1, 2, 3, 7]
    for bad in ("3-1", "a", "-2"):
        with pytest.raises(VrpcError):
            parse_seeds(bad)


@pytest.mark.parametrize("family", FAMILIES)
def test_worlds_vary_within_the_documented_ranges(family):
    patterns, infeasible = set(), 0
    for seed in range(12):
        w = generate_world(seed, family)
        scn = w.scenario
        patterns.add(w.pattern)
        infeasible += w.infeasible is not None
        # the start is free for the robot, and lies inside the building
        x, y, _ = scn.robot.start
        assert scn.map.checker(scn.robot.radius_m).point_free(x, y)
        # doors: widths in the range, open gaps (a leaf in a closed one) in the walls
        walls = shapely.union_all([wl.polygon() for wl in scn.map.walls])
        for d in w.layout.doors:
            assert DOOR_WIDTH_M[0] - 1e-6 <= d.width <= DOOR_WIDTH_M[1] + 1e-6
            across = d.gap(0.01).buffer(-0.004)
            assert walls.intersects(across) == (d.state == "closed"), d
        # regions tile the building
        area = sum(p.area for p in scn.map.regions.values())
        assert area == pytest.approx(scn.map.size[0] * scn.map.size[1])
        # every class of the task exists in the scenario (maybe absent)
        assert {o.cls for o in scn.objects} >= {t for t in _classes(scn.task.formula)}
        if w.infeasible:
            sub = w.infeasible_subtask
            assert sub and sub.split("@")[0] in scn.task.formula
    assert len(patterns) >= 3


def test_infeasible_worlds_say_why():
    found = []
    for seed in range(60):
        w = generate_world(seed)
        if w.infeasible:
            found.append(w)
            cls = w.infeasible_subtask.split("@")[0]
            present = [o for o in w.scenario.episode(seed).objects if o.cls == cls]
            if "no instance" in w.infeasible:
                assert not present
            else:  # every instance is behind blocked doorways: crates stand in them
                assert present and "blocked" in w.infeasible
                assert any(o.cls == "crate" for o in w.scenario.objects)
            # its verdict needs the bounded search, twice: the generator's largest limit
            assert w.scenario.limits.max_time_s == MAX_TIME_S
        else:
            width, height = w.document["map"]["size"]
            assert 300 < w.scenario.limits.max_time_s <= MAX_TIME_S
            assert w.scenario.limits.max_time_s >= min(MAX_TIME_S, 300 + 6 * (width + height))
    assert 3 <= len(found) <= 20


def test_version_2_keeps_version_1s_draws():
    # version 2 changed only the infeasible worlds' limit: world 156 is still version 1's
    # hospital, whose sequence task's third subtask (a nurse) has no instance
    w = generate_world(156)
    assert STREAMS_VERSION == 1 and GENERATOR_VERSION == 2
    assert w.scenario.name == "procedural_v2_hospital_0156" and w.pattern == "sequence"
    assert w.infeasible == "nurse: no instance exists"
    assert w.scenario.limits.max_time_s == MAX_TIME_S  # was 768 s: 300 + 6 · 45 m · √3
    assert sum(w.document["map"]["size"]) == pytest.approx(45.0, abs=1.0)


def _classes(formula):
    from vrpc.ltl import ConstrainedTask
    from vrpc.ltl.syntax import atoms

    task = ConstrainedTask.parse(formula)
    out = {b.cls for b in task.bindings.values()}
    return out | {a for a in atoms(task.formula) if a not in task.bindings and a[0].islower()}


@pytest.mark.parametrize("seed", [128, 196])
def test_a_visitor_crossing_between_doors_far_apart_walks_through_them_square(seed):
    # in these hospital worlds the two doors a visitor crosses between lie far apart along the
    # corridor: the straight line between them clipped the door jambs, and the world failed to
    # load ("would walk through a wall"); the walk now goes square through each door
    from shapely.geometry import LineString

    w = generate_world(seed, "hospital")
    walls = shapely.union_all(list(w.scenario.map.obstacles))
    crossers = [o for o in w.scenario.objects if o.motion is not None
                and hasattr(o.motion, "waypoints") and len(o.motion.waypoints) > 6]
    assert crossers
    for o in crossers:
        pts = list(o.motion.waypoints)
        for a, b in zip(pts, pts[1:] + pts[:1], strict=True):
            assert a == b or not walls.intersects(LineString([a, b]))
