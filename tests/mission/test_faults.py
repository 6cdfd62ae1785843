"""Faults in the closed loop: a blocked doorway, an unreachable target, bad input on the CLI."""

import pytest

from vrpc.cli import main
from vrpc.errors import VrpcError
from vrpc.mission import run_scenario
from vrpc.world import scenario_from_dict

CAMERA = (160, 120, 5.0)


def two_rooms(extra_objects=(), wall_gap=(4.4, 5.6), doctor_at=(8.5, 3.0)):
    """A 12 x 6 m map: West and East rooms joined by a doorway in the wall at x = 6."""
    return scenario_from_dict({
        "name": "two_rooms",
        "map": {
            "size": [12.0, 6.0],
            "walls": [[[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]],
                      [[6, 0], [6, wall_gap[0]]], [[6, wall_gap[1]], [6, 6]]],
            "regions": {"West": [[0, 0], [6, 0], [6, 6], [0, 6]],
                        "East": [[6, 0], [12, 0], [12, 6], [6, 6]]},
        },
        "objects": [
            {"id": "doctor_1", "class": "doctor", "shape": "person", "position": list(doctor_at),
             "prior": {"position": list(doctor_at)}},
            *extra_objects,
        ],
        "robot": {"start": [2.0, 3.0, 0.0], "camera": {"width": 160, "height": 120, "hz": 5}},
        "task": {"formula": "F doctor@East", "reach_m": 1.0, "cycles": 0},
        "limits": {"max_time_s": 120},
    })


def test_person_blocking_the_doorway_for_20s_is_waited_out():
    # a visitor stands in the doorway from t = 0 to 20 s, then walks away north-east
    blocker = {"id": "visitor_1", "class": "visitor", "shape": "person",
               "motion": {"type": "script",
                          "keyframes": [[0.0, 6.0, 5.0], [20.0, 6.0, 5.0], [24.0, 9.0, 5.3]]}}
    scn = two_rooms([blocker])
    r = run_scenario(scn, seed=0, camera=CAMERA)
    s = r.summary
    assert s["success"], s["reason"]
    assert s["collisions"] == 0
    assert s["min_person_distance_m"] >= 0.5
    done = s["subtasks"][0]["done_at_s"]
    assert done > 20.0  # it could not get through before the doorway was free


def test_target_seen_but_unreachable_ends_with_a_reason():
    # the doorway is a 0.4 m slit: the camera sees through it, the 0.6 m robot cannot pass
    scn = two_rooms(wall_gap=(2.8, 3.2))
    with pytest.raises(VrpcError) as info:
        run_scenario(scn, seed=0, camera=CAMERA, max_time_s=60)
    # the planner refuses up front, naming what cannot be reached
    assert "doctor" in str(info.value)


def test_target_unreachable_only_in_truth_is_reported_and_the_run_ends():
    # the prior map believes the doctor is in the reachable East room, but the doctor stands in a
    # closed cubicle in the East room; the robot sees the place empty, searches, sees the doctor
    # and cannot reach it: the run ends by the time limit with a reason, never hangs
    scn = two_rooms(doctor_at=(8.5, 3.0))
    d = scn.objects[0]
    import dataclasses

    from vrpc.world import Furniture

    walls = scn.map.furniture + tuple(
        Furniture(c, s, 1.2) for c, s in (((10.7, 4.2), (0.1, 1.6)), ((11.35, 3.4), (1.3, 0.1)),
                                          ((11.35, 5.0), (1.3, 0.1))))
    world = dataclasses.replace(scn.map, furniture=walls)
    obj = dataclasses.replace(d, position=dataclasses.replace(d.position, fixed=(11.4, 4.2)))
    scn = dataclasses.replace(scn, map=world, objects=(obj,))
    r = run_scenario(scn, seed=0, camera=CAMERA, max_time_s=90)
    s = r.summary
    assert not s["success"]
    assert s["reason"]
    assert s["sim_time_s"] <= 90.5
    assert any(e["kind"] in ("unreachable", "gate", "search", "explore") for e in s["events"])


def test_cli_run_bad_input_exits_2(capsys, tmp_path):
    assert main(["run", str(tmp_path / "missing.yaml")]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vrpc: error:") and "missing.yaml" in err
    bad = tmp_path / "bad.yaml"
    bad.write_text("name: x\nmap: {size: [4, 4]}\ntask: {formla: 'F a'}\n")
    assert main(["run", str(bad)]) == 2
    err = capsys.readouterr().err
    assert "task.formla" in err and "Traceback" not in err


def test_cli_bench_runs_episodes(tmp_path, capsys):
    out = tmp_path / "bench.json"
    assert main(["bench", "office", "--episodes", "2", "--json", str(out)]) == 0
    import json

    rows = json.loads(out.read_text())["rows"]
    assert rows[0]["executive"] == "vrpc" and rows[0]["episodes"] == 2
    assert 0.0 <= rows[0]["success_rate"] <= 1.0


def test_cli_bench_on_ray_without_the_extra_says_how_to_install(capsys):
    try:
        import ray  # noqa: F401
    except ImportError:
        assert main(["bench", "office", "--episodes", "1", "--ray", "auto"]) == 2
        assert "vrpc[ray]" in capsys.readouterr().err
    else:
        pytest.skip("ray is installed")


def test_cli_faults_are_validated_in_one_line(capsys):
    assert main(["run", "office", "--faults", "mis=0.3"]) == 2
    err = capsys.readouterr().err
    assert err.startswith("vrpc: error: --faults: unknown key 'mis' (did you mean 'miss'?)")
    assert err.count("\n") == 1 and "Traceback" not in err
    assert main(["bench", "office", "--episodes", "1", "--faults", "drop=1"]) == 2
    assert "--faults: drop must be >= 0 and < 1" in capsys.readouterr().err


def test_cli_faults_reach_the_run_and_are_recorded(tmp_path, capsys):
    import json

    scn = tmp_path / "office.yaml"
    import yaml

    from vrpc.world import scenario_path

    doc = yaml.safe_load(scenario_path("office").read_text())
    doc["faults"] = {"miss": 0.3, "drop": 0.2}
    scn.write_text(yaml.safe_dump(doc))
    out = tmp_path / "run"
    code = main(["run", str(scn), "--faults", "drop=0.5,depth=0.02", "--max-time", "4",
                 "--out", str(out)])
    assert code in (0, 1)
    faults = json.loads((out / "summary.json").read_text())["faults"]
    assert faults["miss"] == 0.3 and faults["drop"] == 0.5 and faults["depth"] == 0.02
    assert "faults: miss=0.3, depth=0.02, drop=0.5" in capsys.readouterr().out


@pytest.mark.parametrize("seed", [1, 2])
def test_a_person_pacing_through_the_doorway_is_passed_in_a_gap(seed):
    # a visitor walks to and fro through the doorway (x 4.4 to 7.6 at 0.5 m/s, 1 s pauses):
    # the doorway is open only while the visitor is near an end; the robot waits near the door
    # and goes through then, instead of giving the doctor up (before waiting for gaps: 112 s
    # and 5 contacts with the visitor for seed 0, no success in 200 s for seed 1)
    pacer = {"id": "visitor_1", "class": "visitor", "shape": "person",
             "motion": {"type": "patrol", "waypoints": [[4.4, 5.0], [7.6, 5.0]], "speed": 0.5,
                        "pause": 1.0}}
    scn = two_rooms([pacer], doctor_at=(9.5, 1.5))
    r = run_scenario(scn, seed=seed, camera=CAMERA, max_time_s=120)
    s = r.summary
    assert s["success"], s["reason"]
    assert s["collisions"] == 0
    assert s["subtasks"][0]["done_at_s"] < 80.0
