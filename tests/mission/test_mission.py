"""The closed loop on the simulator: the paper's stories, baselines, faults, determinism."""

import dataclasses
import json
import math

import pytest

from vrpc.mission import run_scenario
from vrpc.world import load_scenario
from vrpc.world.faults import Faults

FAST_CAMERA = (160, 120, 5.0)  # the bench camera: quick to render, still enough to see targets


def kinds(summary, kind):
    return [e for e in summary["events"] if e["kind"] == kind]


@pytest.fixture(scope="module")
def office_vrpc(tmp_path_factory):
    out = tmp_path_factory.mktemp("office")
    return run_scenario("office", seed=0, executive="vrpc", out_dir=out), out


def test_office_story_and_outputs(office_vrpc):
    result, out = office_vrpc
    s = result.summary
    assert s["success"], s["reason"]
    # the prior map was wrong twice (water in C, bag in D); the vrpc executive may re-select its
    # route (through A toward C) and meet both on the way, so no gate is required of it here
    done = [st["prop"] for st in s["subtasks"]]
    assert set(done[:2]) == {"water", "bag"} and done[2].startswith("human@")
    scn = load_scenario("office")
    for st in s["subtasks"][:2]:
        # water and bag are really in area A: the robot visited them there
        assert scn.map.in_regions(*st["position"], ("AreaA",))
    # the outputs of shared/DESIGN.md
    written = json.loads((out / "summary.json").read_text())
    for key in ("scenario", "seed", "robot", "executive", "success", "reason", "sim_time_s",
                "wall_time_s", "path_length_m", "collisions", "falls", "min_person_distance_m",
                "subtasks", "nba_trace", "events", "gait_time_s", "decision_ms"):
        assert key in written, key
    assert written["nba_trace"][0]["t"] == 0.0
    for name in ("trajectory.png", "nba_timeline.png", "events.jsonl", "log.mcap"):
        assert (out / name).stat().st_size > 0, name
    assert (out / "trajectory.png").read_bytes()[:8] == b"\x89PNG\r\n\x1a\n"
    lines = (out / "events.jsonl").read_text().splitlines()
    assert len(lines) == len(result.record.events.events)


def test_hospital_gate_then_greedy_story():
    r = run_scenario("hospital", seed=0, executive="vrpc", camera=FAST_CAMERA)
    s = r.summary
    assert s["success"], s["reason"]
    scn = load_scenario("hospital")
    gates = kinds(s, "gate")
    assert gates and gates[0]["detail"]["object_id"] == "doctor_1"
    doctor = next(st for st in s["subtasks"] if st["prop"].startswith("doctor"))
    assert scn.map.in_regions(*doctor["position"], ("RoomC",))  # the doctor was found in C
    greedy_can = [e for e in kinds(s, "greedy") if e["detail"]["prop"] == "can"]
    assert greedy_can, "the unknown trash can a should be taken by the greedy mechanism"
    # can a (16.5, 7.0), not can b (21.0, 2.0): the can the first loop's subtask was done with
    # is believed at can a (within the visible-surface centroid's bias and the odometry drift)
    done = next(e for e in kinds(s, "subtask_done") if e["detail"]["prop"] == "can")
    seen_at = done["detail"]["object_position"]
    assert math.dist(seen_at, (16.5, 7.0)) <= 0.5 < math.dist(seen_at, (21.0, 2.0))
    can = next(st for st in s["subtasks"] if st["prop"] == "can")
    assert math.dist(can["position"], seen_at) <= scn.task.reach_m + 0.05  # within reach of it
    assert s["collisions"] == 0
    assert s["min_person_distance_m"] >= 0.5


def test_static_baseline_fails_where_the_prior_is_wrong():
    r = run_scenario("office", seed=0, executive="static", camera=FAST_CAMERA, max_time_s=90)
    assert not r.summary["success"]
    assert "without the task accepted" in r.summary["reason"]
    assert r.summary["sim_time_s"] < 90


def test_paper_executive_succeeds_on_office():
    r = run_scenario("office", seed=0, executive="paper", camera=FAST_CAMERA)
    s = r.summary
    assert s["success"], s["reason"]
    # the plan's first target (the bag, believed in D) is not there: the gate, then greedy (2)
    gates = kinds(s, "gate")
    assert gates and gates[0]["detail"]["object_id"] == "bag_1"
    assert kinds(s, "explore") or kinds(s, "search")
    scn = load_scenario("office")
    for st in s["subtasks"][:2]:
        assert scn.map.in_regions(*st["position"], ("AreaA",))


def test_same_seed_same_run():
    a = run_scenario("office", seed=3, executive="vrpc", camera=FAST_CAMERA).summary
    b = run_scenario("office", seed=3, executive="vrpc", camera=FAST_CAMERA).summary
    for s in (a, b):
        s.pop("wall_time_s")
        s.pop("decision_ms")
    assert a == b


def test_faulty_detector_noisy_depth_and_dropped_frames_still_succeed():
    faults = Faults(miss=0.3, fp=0.05, jitter=2.0, drop=0.2, depth=0.01)
    r = run_scenario("office", seed=1, executive="vrpc", camera=FAST_CAMERA, faults=faults)
    s = r.summary
    assert s["success"], s["reason"]
    assert r.record.events.count("camera_dropped") > 0
    assert s["faults"] == faults.to_json()


def test_target_that_never_exists_ends_with_a_reason():
    scn = load_scenario("office")
    objs = tuple(o for o in scn.objects if o.cls != "human")
    r = run_scenario(dataclasses.replace(scn, objects=objs), seed=0, camera=FAST_CAMERA,
                     max_time_s=400)
    s = r.summary
    assert not s["success"]
    assert s["reason"]
    assert s["sim_time_s"] <= 400.5


def test_replan_baseline_replans_when_knowledge_changes():
    r = run_scenario("office", seed=0, executive="replan", camera=FAST_CAMERA)
    s = r.summary
    assert s["success"], s["reason"]
    assert kinds(s, "replan")


def test_video_is_written(tmp_path):
    pytest.importorskip("imageio_ffmpeg")
    import imageio.v2 as iio

    r = run_scenario("office", seed=0, camera=FAST_CAMERA, video=True, max_time_s=3.0,
                     out_dir=tmp_path)
    assert r.files["video"].stat().st_size > 0
    reader = iio.get_reader(str(r.files["video"]))
    frame = reader.get_data(0)
    assert frame.ndim == 3 and frame.shape[1] > frame.shape[0]  # camera | chase | top, side by side
    assert reader.count_frames() >= 10


def test_hospital_large_gait_follows_the_scene():
    # the robot starts in ward A looking at the sleeping patient (whether a route happens to
    # turn the camera toward the patient is not what this test is about), then crosses the
    # stairs on its way to the lab: 100 s are enough for both
    scn = load_scenario("hospital_large")
    robot = dataclasses.replace(scn.robot, start=(6.0, 19.0, math.pi))
    r = run_scenario(dataclasses.replace(scn, robot=robot), seed=0, camera=FAST_CAMERA,
                     max_time_s=100)
    switches = [(e["t"], e["detail"]["gait"], e["detail"]["reason"])
                for e in kinds(r.summary, "gait_switch")]
    walks = [(t, why) for t, g, why in switches if g == "walk"]
    assert any("sleeping patient" in why for _, why in walks), switches
    assert any("stairs" in why for _, why in walks), switches
    # every walk period ends in trot again, with its reason
    for t, _ in walks:
        assert any(g == "trot" and t2 > t for t2, g, _ in switches), switches
    assert r.summary["collisions"] == 0


def test_office_map_found_stale_then_the_robot_searches_where_it_must_anyway():
    # seed 4: the human is in area A. The bag is not where the map said (D); from then on the
    # map's word on the water (C) is doubted, and area A, which must be searched for the human
    # anyway, is searched for the bag and the water too: the robot never goes into C.
    scn = load_scenario("office")
    human = next(o for o in scn.episode(4).objects if o.id == "human_1")
    assert scn.map.in_regions(*human.start, ("AreaA",))
    r = run_scenario("office", seed=4, executive="vrpc", omniscient=True)
    s = r.summary
    assert s["success"], s["reason"]
    gates = kinds(s, "gate")
    assert gates and gates[0]["detail"]["object_id"] == "bag_1"
    assert not any(scn.map.in_regions(*smp.true_pose.xy, ("AreaC",))
                   for smp in r.record.samples if smp.true_pose is not None)
    assert s["path_length_m"] <= 1.3 * s["omniscient_path_m"]
