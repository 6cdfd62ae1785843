"""Load-time validation: strict files, ranges, shapes, motions, the task's words.

(LTL words refused as names: ``tests/world/test_scenarios.py``.)
"""

from __future__ import annotations

import copy
from pathlib import Path
from typing import Any

import pytest
import yaml

from vrpc.errors import ScenarioError
from vrpc.world import load_scenario, scenario_from_dict, scenario_path
from vrpc.world.yamlread import MAX_NODES, read_yaml

HOSPITAL = yaml.safe_load(scenario_path("hospital").read_text())


def _set(doc: dict[str, Any], path: list[Any], value: Any) -> dict[str, Any]:
    out = copy.deepcopy(doc)
    node = out
    for k in path[:-1]:
        node = node[k]
    node[path[-1]] = value
    return out


def _error(doc: Any) -> ScenarioError:
    with pytest.raises(ScenarioError) as err:
        scenario_from_dict(doc)
    return err.value


# ------------------------------------------------------------------------------- the file


def test_a_repeated_key_names_its_key_path_and_both_lines(tmp_path: Path):
    p = tmp_path / "dup.yaml"
    p.write_text("name: a\nmap:\n  size: [4, 4]\n  size: [5, 5]\ntask: {formula: 'true'}\n")
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    assert err.value.path == "map.size"
    assert str(err.value) == f"{p}: map.size: duplicate key (line 4; first at line 3)"


def test_a_repeated_key_inside_a_list_item(tmp_path: Path):
    p = tmp_path / "dup.yaml"
    p.write_text("objects:\n  - {id: a, class: can, id: b}\n")
    with pytest.raises(ScenarioError) as err:
        read_yaml(p)
    assert err.value.path == "objects[0].id"


def test_a_file_that_is_not_utf8_is_refused_with_the_line(tmp_path: Path):
    p = tmp_path / "latin1.yaml"
    p.write_bytes("name: a\n# caf\u00e9\n".encode("latin-1"))
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    assert str(err.value) == (f"{p}: <document>: not UTF-8 text (byte 0xe9 at line 2); save the "
                              "file as UTF-8")


def test_yaml_syntax_errors_and_several_documents_name_the_file(tmp_path: Path):
    p = tmp_path / "bad.yaml"
    p.write_text("name: [a\n")
    with pytest.raises(ScenarioError, match=r"bad\.yaml: line 2, column 1: not valid YAML"):
        load_scenario(p)
    p.write_text("name: a\n---\nname: b\n")
    with pytest.raises(ScenarioError, match="not valid YAML: expected a single document"):
        load_scenario(p)


def test_an_alias_bomb_is_refused_before_it_is_walked(tmp_path: Path):
    lines = ["a0: &a0 [1, 1, 1, 1, 1, 1, 1, 1, 1]"]
    for i in range(1, 9):
        lines.append(f"a{i}: &a{i} [" + ", ".join([f"*a{i - 1}"] * 9) + "]")
    p = tmp_path / "bomb.yaml"
    p.write_text("\n".join(lines) + "\n")
    with pytest.raises(ScenarioError, match=f"more than {MAX_NODES} values"):
        read_yaml(p)


def test_aliases_and_merge_keys_still_work(tmp_path: Path):
    p = tmp_path / "alias.yaml"
    p.write_text("base: &b {x: 1, y: 2}\nother:\n  <<: *b\n  y: 3\n")
    assert read_yaml(p) == {"base": {"x": 1, "y": 2}, "other": {"x": 1, "y": 3}}


# ------------------------------------------------------------------------------- names


def test_every_word_of_the_task_names_a_region_or_a_class():
    err = _error(_set(HOSPITAL, ["task", "formula"], "GF nurse & F janitor"))
    assert err.path == "task.formula" and "'janitor' is neither a region" in err.reason
    # a constrained class nobody has is allowed: the target may not exist (a verdict, not an error)
    scenario_from_dict(_set(HOSPITAL, ["task", "formula"], "F janitor@RoomA"))


# ------------------------------------------------------------------------------- values


@pytest.mark.parametrize(("path", "value", "key", "words"), [
    (["objects", 0, "shape"], {"person": [-1.7, -0.3]}, "objects[0].shape.person", "height in"),
    (["objects", 0, "shape"], {"person": [1.7, 1.0]}, "objects[0].shape.person", "radius"),
    (["objects", 2, "shape"], {"cylinder": [0.25, 1e6]}, "objects[2].shape.cylinder", "<= 10"),
    (["map", "size"], [1e6, 16], "map.size", "<= 500"),
    (["robot", "camera", "width"], 100000, "robot.camera.width", "<= 4096"),
    (["robot", "camera", "hz"], 0.01, "robot.camera.hz", ">= 0.1"),
    (["limits", "max_time_s"], 1e9, "limits.max_time_s", "<= 86400"),
    (["task", "cycles"], 10**9, "task.cycles", "<= 1000"),
    (["task", "weights"], {"prefix": 0, "suffix": 0}, "task.weights", "at least one"),
    (["map", "walls", 1], [[0, 6], [30, 6]], "map.walls[1][1]", "outside the map"),
    (["map", "walls", 1], [[1, 6], [1, 6]], "map.walls[1]", "no length"),
    (["map", "regions", "RoomA"], [[0, 0], [30, 0], [30, 6]], "map.regions.RoomA",
     "outside the map"),
    (["objects", 0, "prior", "position"], [40, 3], "objects[0].prior.position", "outside"),
    (["objects", 0, "position"], {"in_region": 3}, "objects[0].position.in_region",
     "expected a region name"),
    (["map", "furniture", 0, "box"], [2, 1.5, 100, 0.8], "map.furniture[0].box", "fit the map"),
])
def test_out_of_range_values_name_the_key(path, value, key, words):
    err = _error(_set(HOSPITAL, path, value))
    assert err.path == key, str(err)
    assert words in err.reason


def test_patrol_through_a_wall_is_caught_at_load_time():
    nurse = {"id": "walker", "class": "nurse",
             "motion": {"type": "patrol", "waypoints": [[2, 3], [2, 8]], "speed": 0.5}}
    doc = copy.deepcopy(HOSPITAL)
    doc["objects"].append(nurse)
    err = _error(doc)
    assert err.path == "objects[4].motion.waypoints[0]" and "walk through a wall" in err.reason


def test_script_faster_than_a_person_runs_is_refused():
    doc = copy.deepcopy(HOSPITAL)
    doc["objects"].append({"id": "w", "class": "nurse", "motion": {
        "type": "script", "keyframes": [[0, 2, 3], [1, 6, 3]]}})
    err = _error(doc)
    assert err.path == "objects[4].motion.keyframes[1]" and "m/s" in err.reason


def test_a_region_without_room_for_its_object():
    doc = copy.deepcopy(HOSPITAL)
    doc["map"]["regions"]["Shelf"] = [[1.45, 12.85], [2.55, 12.85], [2.55, 15.15], [1.45, 15.15]]
    doc["objects"].append({"id": "x", "class": "can", "shape": {"cylinder": [0.25, 0.8]},
                           "position": {"in_region": "Shelf"}})
    err = _error(doc)
    assert err.path == "objects[4].position.in_region" and "no free place" in err.reason
