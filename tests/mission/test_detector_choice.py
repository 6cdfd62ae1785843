"""``--detector sim|yolo:MODEL.onnx|hog``: the choice, the class map, and a learned model built in
the test (onnx's helper API) running a whole mission from the command line."""

from __future__ import annotations

import json
import sys

import numpy as np
import pytest

from vrpc.cli import main
from vrpc.errors import DetectorError, VrpcError
from vrpc.perceive import HogPersonDetector, OnnxYoloDetector, SimDetector
from vrpc.perceive.choice import DetectorChoice, make_detector, parse_class_map, read_labels

onnx = pytest.importorskip("onnx")
pytest.importorskip("onnxruntime")

from tests.tiny_onnx import build_colour_yolo  # noqa: E402


def test_choice_parsing_and_class_maps(tmp_path):
    assert DetectorChoice.parse("sim") == DetectorChoice()
    c = DetectorChoice.parse("yolo:m.onnx", {"person": "human"})
    assert (c.kind, c.model, c.channels) == ("yolo", "m.onnx", ("rgb",))
    assert c.task_class("person", {"human"}) == "human"  # mapped
    assert c.task_class("water", {"water"}) == "water"  # a task class maps to itself
    assert c.task_class("car", {"human", "water"}) is None  # dropped
    for bad in ("yolo:", "ssd", ""):
        with pytest.raises(VrpcError, match=r"sim, hog or yolo:MODEL\.onnx"):
            DetectorChoice.parse(bad)
    assert parse_class_map(" person = human , bottle=water") == {"person": "human",
                                                                 "bottle": "water"}
    with pytest.raises(VrpcError, match="'bottle'"):
        parse_class_map("person=human,bottle")
    f = tmp_path / "coco.names"
    f.write_text("# labels\nperson\n\nbottle\n")
    assert read_labels(f) == ("person", "bottle")
    with pytest.raises(VrpcError, match=r"nope\.names"):
        read_labels(tmp_path / "nope.names")


def test_make_detector_maps_the_models_labels(tmp_path):
    path = build_colour_yolo(tmp_path / "m.onnx", {"blue": "person_blue", "white": "coat",
                                                   "green": "bin"})
    assert isinstance(make_detector(DetectorChoice(), ["can"]), SimDetector)
    det = make_detector(DetectorChoice.parse("yolo:" + str(path), {"person_blue": "nurse",
                                                                   "bin": "can"}),
                        ["nurse", "can", "doctor"])
    assert isinstance(det, OnnxYoloDetector)
    assert det.class_names == {0: "nurse", 2: "can"} and det.num_classes == 3  # coat dropped
    with pytest.raises(DetectorError, match="none of its labels"):
        make_detector(DetectorChoice.parse("yolo:" + str(path)), ["nurse"])
    det = make_detector(DetectorChoice.parse("yolo:" + str(path), labels=["a", "b", "nurse"]),
                        ["nurse"])
    assert det.class_names == {2: "nurse"}  # a labels file wins over the metadata
    hog = make_detector(DetectorChoice.parse("hog", {"person": "doctor"}), ["doctor"])
    assert isinstance(hog, HogPersonDetector) and hog.cls == "doctor"


def test_the_colour_model_finds_the_hospitals_objects(tmp_path):
    from vrpc.sim import KinematicBase, KinematicConfig
    from vrpc.world import load_scenario

    det = make_detector(DetectorChoice.parse("yolo:" + str(build_colour_yolo(tmp_path / "t.onnx"))),
                        ["nurse", "doctor", "can"])
    scn = load_scenario("hospital")
    with KinematicBase(scn, 0, config=KinematicConfig(channels=("rgb", "segmentation"))) as rb:
        rb.set_pose(4.0, 5.5, -np.pi / 2)  # the nurse, 2 m ahead
        f = rb.sense()
    dets = det.detect(f)
    assert [d.cls for d in dets] == ["nurse"]
    idx = next(i for i, c in f.segmentation_classes.items() if c == "nurse")
    rows, cols = np.nonzero(f.segmentation == idx)
    assert dets[0].box_xyxy == (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1)


def test_vrpc_run_hospital_with_a_learned_detector(tmp_path, capsys):
    model = build_colour_yolo(tmp_path / "tiny.onnx")
    out = tmp_path / "run"
    rc = main(["run", "hospital", "--detector", f"yolo:{model}", "--out", str(out)])
    s = json.loads((out / "summary.json").read_text())
    assert rc == 0 and s["success"], s["reason"]
    kinds = [e["kind"] for e in s["events"]]
    assert "gate" in kinds and "greedy" in kinds  # the doctor is found by the model in room C
    assert [t["prop"] for t in s["subtasks"]][1] == "doctor@(RoomB|RoomC)"
    assert s["subtasks"][1]["object_id"].startswith("seen:doctor")


def test_missing_onnxruntime_is_one_line_naming_the_extra(tmp_path, monkeypatch, capsys):
    model = build_colour_yolo(tmp_path / "tiny.onnx")
    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # import now fails
    assert main(["run", "hospital", "--detector", f"yolo:{model}", "--out",
                 str(tmp_path / "x")]) == 2
    err = capsys.readouterr().err.strip().splitlines()
    assert len(err) == 1 and "pip install 'vrpc[onnx]'" in err[0]
