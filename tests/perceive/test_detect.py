"""Detectors: the simulated detector's noise model, NMS, letterbox, ONNX YOLO decoding, HOG."""

from __future__ import annotations

import math
import sys
from pathlib import Path

import numpy as np
import pytest

from vrpc.errors import DetectorError
from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.detect import Detection, SimDetector, SimNoise, box_iou, nms
from vrpc.perceive.learned import HogPersonDetector, OnnxYoloDetector, letterbox
from vrpc.perceive.synthetic import Box, Cylinder, SyntheticScene, person_shapes, render_frame
from vrpc.robot import NO_OBJECT, CameraIntrinsics, Pose2D, SensorFrame

onnx = pytest.importorskip("onnx")
from onnx import TensorProto, helper, numpy_helper  # noqa: E402


def _scene_frame(width: int = 320, height: int = 240):
    sc = SyntheticScene()
    sc.add(Box((3.0, 0.6, 0.3), (0.5, 0.5, 0.6), 0.3, cls="box"), "box_1")
    sc.add(Cylinder((3.5, -0.7, 0.0), 0.25, 0.8, cls="can"), "can_1")
    sc.add(person_shapes(5.0, 0.0, cls="doctor"), "doc_1")
    intr = intrinsics_from_fov(width, height, 70)
    return render_frame(sc, intr, look_at_pose((0, 0, 0.5), (3, 0, 0.4)))


def test_sim_detector_perfect_boxes_match_segmentation():
    fr = _scene_frame()
    dets = SimDetector().detect(fr)
    assert fr.segmentation is not None and fr.segmentation_classes is not None
    assert sorted(d.cls for d in dets) == ["box", "can", "doctor"]
    for d in dets:
        idx = next(k for k, v in fr.segmentation_classes.items() if v == d.cls)
        rows, cols = np.nonzero(fr.segmentation == idx)
        assert d.box_xyxy == (cols.min(), rows.min(), cols.max() + 1, rows.max() + 1)
        assert d.mask is not None and np.array_equal(d.mask, fr.segmentation == idx)
        assert d.score == pytest.approx(0.9)


def test_sim_detector_boxes_only_and_class_filter():
    fr = _scene_frame()
    dets = SimDetector(classes={"can", "doctor"}, masks=False).detect(fr)
    assert sorted(d.cls for d in dets) == ["can", "doctor"]
    assert all(d.mask is None for d in dets)


def test_sim_detector_range_limit_and_min_area():
    fr = _scene_frame()
    near = SimDetector(SimNoise(range_m=4.0)).detect(fr)
    assert sorted(d.cls for d in near) == ["box", "can"]  # the doctor at 5 m is beyond
    areas = {d.cls: int(d.mask.sum()) for d in SimDetector().detect(fr) if d.mask is not None}
    cut = sorted(areas.values())[1]
    few = SimDetector(SimNoise(min_pixel_area=cut + 1)).detect(fr)
    assert len(few) == 1


def test_sim_detector_noise_is_seeded_and_has_the_asked_rates():
    fr = _scene_frame()
    noise = SimNoise(
        miss_rate=0.3,
        false_positives_per_frame=0.5,
        box_jitter_px=2.0,
        class_confusion=0.2,
        score_std=0.05,
    )

    def run(seed: int) -> list[tuple[str, tuple[float, ...]]]:
        det = SimDetector(noise, masks=False, seed=seed)
        out = []
        for _ in range(200):
            out += [(d.cls, d.box_xyxy) for d in det.detect(fr)]
        return out

    a, b = run(7), run(7)
    assert a == b  # same seed, same detections
    assert a != run(8)
    det = SimDetector(noise, masks=False, seed=1)
    true_hits = fps = confused = 0
    truth = {d.cls: d.box_xyxy for d in SimDetector().detect(fr)}
    n = 400
    for _ in range(n):
        for d in det.detect(fr):
            # a true detection lies within a few jitter sigmas of a true box
            match = [
                c
                for c, bx in truth.items()
                if max(abs(p - q) for p, q in zip(bx, d.box_xyxy, strict=True)) < 10
            ]
            if match:
                true_hits += 1
                confused += match[0] != d.cls
            else:
                fps += 1
    assert true_hits / (3 * n) == pytest.approx(0.7, abs=0.05)
    assert fps / n == pytest.approx(0.5, abs=0.12)
    assert confused / true_hits == pytest.approx(0.2, abs=0.05)


def test_sim_detector_bad_segmentation_gives_nothing():
    intr = CameraIntrinsics.from_fov(32, 24, 60)
    base = dict(t=0.0, pose=Pose2D(0, 0, 0), intrinsics=intr)
    assert SimDetector().detect(SensorFrame(**base)) == []
    bad = SensorFrame(
        **base, segmentation=np.zeros((4, 4, 2), np.int32), segmentation_classes={0: "a"}
    )
    assert SimDetector().detect(bad) == []
    flt = SensorFrame(
        **base, segmentation=np.zeros((24, 32), np.float32), segmentation_classes={0: "a"}
    )
    assert SimDetector().detect(flt) == []
    empty = SensorFrame(
        **base, segmentation=np.full((24, 32), NO_OBJECT, np.int32), segmentation_classes={}
    )
    assert SimDetector().detect(empty) == []


def test_nms_suppresses_overlaps_per_class_in_score_order():
    boxes = np.array([[0, 0, 10, 10], [1, 1, 11, 11], [20, 20, 30, 30], [0, 0, 10, 10.0]])
    scores = np.array([0.9, 0.95, 0.5, 0.8])
    # boxes 0 and 1 overlap with IoU 81/119 = 0.68
    assert box_iou(boxes[0], boxes[1:2])[0] == pytest.approx(81 / 119)
    assert list(nms(boxes, scores, 0.5)) == [1, 2]
    assert list(nms(boxes, scores, 0.7)) == [1, 0, 2]  # 0.68 < 0.7 keeps 0; 3 is a copy of 0
    assert list(nms(boxes, scores, 0.5, class_ids=np.array([0, 0, 0, 1]))) == [1, 3, 2]


def test_letterbox_maps_boxes_back():
    rgb = np.zeros((240, 320, 3), np.uint8)
    rgb[100:140, 50:90] = 255
    img, lb = letterbox(rgb, (640, 640))
    assert img.shape == (640, 640, 3)
    assert lb.scale == 2.0 and lb.pad_x == 0 and lb.pad_y == 80
    ys, xs = np.nonzero(img[:, :, 0] == 255)
    box_in = np.array([[xs.min(), ys.min(), xs.max() + 1, ys.max() + 1]], dtype=float)
    np.testing.assert_allclose(lb.to_image(box_in)[0], [50, 100, 90, 140])
    assert np.all(img[:80] == 114) and np.all(img[560:] == 114)


# ------------------------------------------------------------------------------ tiny ONNX models


def _const_model(path: Path, outputs: list[np.ndarray], in_hw: tuple[int, int] = (64, 64)) -> Path:
    """A model whose outputs are the given constants (plus 0 × mean of the input)."""
    h, w = in_hw
    inp = helper.make_tensor_value_info("images", TensorProto.FLOAT, [1, 3, h, w])
    nodes = [
        helper.make_node("ReduceMean", ["images"], ["m"], keepdims=0),
        helper.make_node("Mul", ["m", "zero"], ["z"]),
    ]
    inits = [numpy_helper.from_array(np.array(0.0, np.float32), "zero")]
    outs = []
    for i, arr in enumerate(outputs):
        inits.append(numpy_helper.from_array(arr.astype(np.float32), f"c{i}"))
        nodes.append(helper.make_node("Add", [f"c{i}", "z"], [f"out{i}"]))
        outs.append(helper.make_tensor_value_info(f"out{i}", TensorProto.FLOAT, list(arr.shape)))
    graph = helper.make_graph(nodes, "tiny", [inp], outs, initializer=inits)
    model = helper.make_model(graph, opset_imports=[helper.make_opsetid("", 17)])
    model.ir_version = 8
    onnx.checker.check_model(model)
    onnx.save(model, str(path))
    return path


def _rgb_frame(w: int = 128, h: int = 64) -> SensorFrame:
    intr = CameraIntrinsics.from_fov(w, h, 60)
    return SensorFrame(
        t=0.0, pose=Pose2D(0, 0, 0), intrinsics=intr, rgb=np.zeros((h, w, 3), np.uint8)
    )


def test_onnx_yolov8_decoding_and_nms(tmp_path):
    # 2 classes, 4 candidates, network input 64×64; image 128×64 → scale 0.5, pad_y 16
    cand = np.array(
        [
            # cx, cy, w, h, s0, s1
            [32, 32, 16, 8, 0.9, 0.1],  # kept: class 0
            [33, 32, 16, 8, 0.8, 0.0],  # suppressed by the first (same class, IoU 0.88)
            [33, 32, 16, 8, 0.0, 0.7],  # kept: class 1 (per-class NMS)
            [10, 10, 4, 4, 0.1, 0.2],  # below the score threshold
        ],
        dtype=np.float32,
    )
    path = _const_model(tmp_path / "v8.onnx", [cand.T[None]])
    det = OnnxYoloDetector(path, ["doctor", "can"], score_threshold=0.25, iou_threshold=0.5)
    assert det.output_format == "yolov8" and det.input_size == (64, 64)
    out = det.detect(_rgb_frame())
    assert [(d.cls, round(d.score, 6)) for d in out] == [("doctor", 0.9), ("can", 0.7)]
    # box 0 in input pixels: (24, 28, 40, 36) → image: ((x − 0)/0.5, (y − 16)/0.5)
    np.testing.assert_allclose(out[0].box_xyxy, (48, 24, 80, 40), atol=1e-4)
    np.testing.assert_allclose(out[1].box_xyxy, (50, 24, 82, 40), atol=1e-4)


def test_onnx_darknet_layout_multiplies_objectness(tmp_path):
    cand = np.array(
        [
            [32, 32, 16, 16, 0.5, 0.9, 0.1],  # score 0.45 class 0
            [16, 40, 8, 8, 0.9, 0.2, 0.6],  # score 0.54 class 1
            [40, 40, 8, 8, 0.2, 0.9, 0.9],  # 0.18: below threshold
        ],
        dtype=np.float32,
    )
    path = _const_model(tmp_path / "dn.onnx", [cand[None]])
    det = OnnxYoloDetector(path, {0: "person", 1: "stairs"}, score_threshold=0.3)
    assert det.output_format == "darknet"
    out = det.detect(_rgb_frame())
    assert [(d.cls, round(d.score, 5)) for d in out] == [("stairs", 0.54), ("person", 0.45)]
    np.testing.assert_allclose(out[0].box_xyxy, (24, 40, 40, 56), atol=1e-4)


def test_onnx_yolov4_two_outputs(tmp_path):
    boxes = np.array([[[[0.25, 0.25, 0.5, 0.75]], [[0.0, 0.0, 0.1, 0.1]]]], np.float32)  # 1×2×1×4
    confs = np.array([[[0.1, 0.8, 0.05], [0.3, 0.1, 0.2]]], np.float32)  # 1×2×3
    path = _const_model(tmp_path / "v4.onnx", [boxes, confs])
    det = OnnxYoloDetector(path, ["a", "b", "c"], score_threshold=0.5)
    assert det.output_format == "yolov4"
    out = det.detect(_rgb_frame())
    assert len(out) == 1 and out[0].cls == "b" and out[0].score == pytest.approx(0.8)
    # input box (16, 16, 32, 48) → image ((x)/0.5, (y − 16)/0.5)
    np.testing.assert_allclose(out[0].box_xyxy, (32, 0, 64, 64), atol=1e-4)


def test_onnx_missing_file_names_it(tmp_path):
    missing = tmp_path / "nope.onnx"
    with pytest.raises(DetectorError, match=r"nope\.onnx"):
        OnnxYoloDetector(missing, ["a"])


def test_onnx_bad_output_shape_names_file_and_expected_shape(tmp_path):
    path = _const_model(tmp_path / "bad.onnx", [np.zeros((1, 9, 5), np.float32)])
    with pytest.raises(DetectorError) as err:
        OnnxYoloDetector(path, ["a", "b"])
    msg = str(err.value)
    assert "bad.onnx" in msg and "1×6×N" in msg and "[1, 9, 5]" in msg
    # forcing a layout: the mismatch is found when decoding, same information
    det = OnnxYoloDetector(path, ["a", "b"], output_format="yolov8")
    with pytest.raises(DetectorError, match=r"bad\.onnx.*1×6×N"):
        det.detect(_rgb_frame())


def test_onnx_thread_count_and_no_rgb(tmp_path):
    cand = np.zeros((1, 5, 3), np.float32)
    path = _const_model(tmp_path / "v8b.onnx", [cand])
    det = OnnxYoloDetector(path, ["a"], num_threads=2)
    assert (
        det.detect(
            SensorFrame(t=0, pose=Pose2D(0, 0, 0), intrinsics=CameraIntrinsics.from_fov(8, 8, 60))
        )
        == []
    )
    assert det.detect(_rgb_frame()) == []


def test_hog_person_detector_runs_offline():
    pytest.importorskip("cv2")
    det = HogPersonDetector(cls="person")
    rng = np.random.default_rng(0)
    fr = SensorFrame(
        t=0,
        pose=Pose2D(0, 0, 0),
        intrinsics=CameraIntrinsics.from_fov(160, 120, 60),
        rgb=rng.integers(0, 255, (120, 160, 3), dtype=np.uint8),
    )
    out = det.detect(fr)
    assert isinstance(out, list)
    for d in out:
        assert isinstance(d, Detection) and d.cls == "person"
        x0, y0, x1, y1 = d.box_xyxy
        assert 0 <= x0 < x1 <= 160 and 0 <= y0 < y1 <= 120 and 0 < d.score < 1
        assert math.isfinite(d.score)


def test_missing_extras_raise_dependency_not_installed(monkeypatch, tmp_path):
    from vrpc.errors import DependencyNotInstalled

    monkeypatch.setitem(sys.modules, "onnxruntime", None)  # import now fails
    with pytest.raises(DependencyNotInstalled, match=r"vrpc\[onnx\]"):
        OnnxYoloDetector(tmp_path / "m.onnx", ["a"])
    monkeypatch.setitem(sys.modules, "cv2", None)
    with pytest.raises(DependencyNotInstalled, match=r"vrpc\[opencv\]"):
        HogPersonDetector()
