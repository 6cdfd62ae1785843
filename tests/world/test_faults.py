"""Faults as configuration: the keys, the command-line text, the scenario's faults: block."""

from __future__ import annotations

import copy
import math
from pathlib import Path

import pytest
import yaml

from vrpc.errors import ScenarioError, VrpcError
from vrpc.world import load_scenario, scenario_path
from vrpc.world.faults import FAULT_KEYS, Faults, parse_faults

OFFICE = yaml.safe_load(scenario_path("office").read_text())


def test_the_issue_example_parses_to_the_keys_given():
    f, given = parse_faults("miss=0.3,fp=1,depth=0.05,drop=0.2,pose=0.01,confuse=0.05")
    assert f == Faults(miss=0.3, fp=1.0, depth=0.05, drop=0.2, pose=0.01, confuse=0.05)
    assert given == {"miss", "fp", "depth", "drop", "pose", "confuse"}
    assert f.text() == "miss=0.3,fp=1,confuse=0.05,depth=0.05,drop=0.2,pose=0.01"
    assert parse_faults(f.text())[0] == f  # the text round-trips
    assert f.to_json()["jitter"] == 0.0 and set(f.to_json()) == set(FAULT_KEYS)


@pytest.mark.parametrize(("text", "words"), [
    ("mis=0.3", ["unknown key 'mis'", "did you mean 'miss'"]),
    ("miss", ["expected key=value"]),
    ("miss=lots", ["miss: expected a number"]),
    ("miss=1.5", ["miss must be >= 0 and <= 1, got 1.5"]),
    ("drop=1", ["drop must be >= 0 and < 1"]),
    ("depth=nan", ["depth must be finite"]),
    ("fp=-1", ["fp must be >= 0"]),
    ("miss=0.1,miss=0.2", ["miss is given twice"]),
    ("=0.3", ["expected key=value"]),
])
def test_bad_fault_text_is_one_line_naming_the_key(text, words):
    with pytest.raises(VrpcError) as err:
        parse_faults(text)
    msg = str(err.value)
    assert msg.startswith("--faults: ") and "\n" not in msg
    for w in words:
        assert w in msg


def test_none_clears_and_command_line_keys_replace_the_files_one_by_one():
    assert parse_faults("none") == (Faults(), frozenset())
    assert parse_faults(" ") == (Faults(), frozenset())
    file_faults = Faults(miss=0.3, drop=0.2)
    cli, given = parse_faults("drop=0,depth=0.02")
    assert file_faults.updated(cli, given) == Faults(miss=0.3, drop=0.0, depth=0.02)
    assert not Faults().any and Faults(yaw=0.01).any


def test_faults_out_of_range_are_refused_in_code_too():
    with pytest.raises(VrpcError, match="faults: miss"):
        Faults(miss=2.0)
    with pytest.raises(VrpcError, match="finite"):
        Faults(pose=math.inf)


def _write(tmp_path: Path, doc) -> Path:
    p = tmp_path / "s.yaml"
    p.write_text(yaml.safe_dump(doc, sort_keys=False))
    return p


def test_the_faults_block_of_a_scenario(tmp_path):
    doc = copy.deepcopy(OFFICE)
    doc["faults"] = {"miss": 0.3, "fp": 0.2, "depth": 0.02, "drop": 0.2}
    scn = load_scenario(_write(tmp_path, doc))
    assert scn.faults == Faults(miss=0.3, fp=0.2, depth=0.02, drop=0.2)
    assert load_scenario("office").faults == Faults()


@pytest.mark.parametrize(("block", "path", "words"), [
    ({"mis": 0.3}, "faults.mis", "did you mean 'miss'"),
    ({"miss": 1.3}, "faults.miss", "must be <= 1"),
    ({"drop": 1.0}, "faults.drop", "must be < 1"),
    ({"depth": "high"}, "faults.depth", "expected a number"),
    ([0.3], "faults", "expected a mapping"),
])
def test_bad_faults_blocks_name_the_key_path_and_the_file(tmp_path, block, path, words):
    doc = copy.deepcopy(OFFICE)
    doc["faults"] = block
    p = _write(tmp_path, doc)
    with pytest.raises(ScenarioError) as err:
        load_scenario(p)
    assert err.value.path == path
    assert str(err.value).startswith(f"{p}: {path}: ") and words in str(err.value)
