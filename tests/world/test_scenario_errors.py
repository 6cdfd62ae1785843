"""Bad scenarios are ScenarioErrors that name the key path (loader and world compiler)."""

from __future__ import annotations

import copy
from typing import Any

import pytest

from vrpc.errors import ScenarioError
from vrpc.sim import compile_world
from vrpc.world import bundled_scenarios, load_scenario, scenario_from_dict

BASE: dict[str, Any] = {
    "name": "t",
    "map": {"size": [10.0, 6.0],
            "walls": [[[0, 0], [10, 0], [10, 6], [0, 6], [0, 0]], [[5, 0], [5, 4]]],
            "regions": {"Room": [[0, 0], [10, 0], [10, 6], [0, 6]]},
            "terrain": [{"type": "stairs", "polygon": [[6, 1], [9, 1], [9, 3], [6, 3]],
                         "steps": 2, "rise": 0.1, "direction": [1, 0]}]},
    "objects": [{"id": "a", "class": "can", "shape": {"cylinder": [0.2, 0.8]},
                 "position": [2.0, 2.0]}],
    "robot": {"start": [1.0, 5.0, 0.0]},
    "task": {"formula": "F can"},
}


def _with(path: list[Any], value: Any) -> dict[str, Any]:
    doc = copy.deepcopy(BASE)
    node = doc
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return doc


@pytest.mark.parametrize(("path", "value", "key"), [
    (["objects", 0, "shape"], {"pyramid": [1, 2]}, "objects[0].shape"),
    (["objects", 0, "shape"], "robot", "objects[0].shape"),
    (["map", "walls", 1], [[5, 0]], "map.walls[1]"),
    (["map", "walls", 1], {"points": [[5, 0]]}, "map.walls[1].points"),
    (["map", "terrain", 0, "direction"], [1, 1], "map.terrain[0].direction"),
    (["objects", 0, "position"], [5.0, 2.0], "objects[0].position"),
])
def test_loader_errors_name_the_key_path(path: list[Any], value: Any, key: str) -> None:
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(_with(path, value))
    assert err.value.path == key


@pytest.mark.parametrize(("motion", "key"), [
    ({"type": "patrol", "waypoints": [[5.0, 1.0], [2.0, 1.0]], "speed": 0.5},
     "objects[0].motion.waypoints[0]"),
    ({"type": "patrol", "waypoints": [[2.0, 1.0], [8.0, 1.0]], "speed": 0.5},
     "objects[0].motion.waypoints[0]"),
    ({"type": "script", "keyframes": [[0, 2.0, 2.0], [4, 3.0, 2.0], [9, 8.0, 3.0]]},
     "objects[0].motion.keyframes[1]"),
])
def test_moving_objects_inside_or_through_walls(motion: dict[str, Any], key: str) -> None:
    doc = _with(["objects", 0], {"id": "w", "class": "nurse", "motion": motion})
    doc["task"]["formula"] = "F nurse"
    with pytest.raises(ScenarioError) as err:  # caught at load time, before any run
        scenario_from_dict(doc)
    assert err.value.path == key


def test_the_valid_base_compiles() -> None:
    scn = scenario_from_dict(BASE)
    cw = compile_world(scn, scn.episode(0))
    assert cw.classes == {0: "can"}
    assert (cw.geom_object == 0).sum() == 1


@pytest.mark.parametrize("name", bundled_scenarios())
def test_bundled_scenarios_compile_for_many_seeds(name: str) -> None:
    scn = load_scenario(name)
    for seed in range(5):
        cw = compile_world(scn, scn.episode(seed))
        assert set(cw.classes.values()) <= scn.classes
        assert len(cw.object_body) == len(scn.episode(seed).objects)
