"""The Perception facade: end to end on synthetic frames, and bad input that must not crash."""

from __future__ import annotations

import math
from dataclasses import replace

import numpy as np
import pytest
from hypothesis import given, settings
from hypothesis import strategies as st

from vrpc.errors import DetectorError
from vrpc.perceive import Detection, Perception, PerceptionConfig, SimDetector
from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.synthetic import (
    Box,
    Cylinder,
    SyntheticScene,
    person_shapes,
    render_frame,
    stairs_shapes,
)
from vrpc.robot import SensorFrame
from vrpc.world.knowledge import Knowledge
from vrpc.world.worldmap import WorldMap

K = intrinsics_from_fov(320, 240, 70)


def _knowledge():
    return Knowledge(WorldMap(size=(20.0, 20.0)))


def _scene():
    sc = SyntheticScene()
    sc.add(Cylinder((5.0, 4.2, 0.0), 0.25, 0.8, cls="can"), "can")
    sc.add(person_shapes(5.5, 5.8, cls="doctor", radius=0.22), "doc")
    sc.add(person_shapes(4.0, 6.5, cls="patient", posture="lying", yaw=2.0), "pat")  # broadside
    sc.add(Box((6.0, 5.0, 0.3), (0.5, 0.4, 0.6), 0.7, cls="box"), "box")
    sc.add_wall((8.0, 1.0), (8.0, 9.0))
    return sc


def _frame(t=0.0, seed=0, scene=None):
    pose = look_at_pose((1.0, 5.0, 0.6), (5.0, 5.0, 0.3))
    return render_frame(scene or _scene(), K, pose, t=t, depth_noise_m=0.005, seed=seed)


_FRAME = _frame()


class ListDetector:
    """A detector that returns a fixed list (for malformed detections)."""

    def __init__(self, dets):
        self.dets = dets

    def detect(self, frame):
        return list(self.dets)


class FailingDetector:
    def detect(self, frame):
        raise DetectorError("model.onnx: output shape (1, 2) is not the expected 1×6×N")


def test_end_to_end_places_objects_and_fills_knowledge():
    p = Perception(SimDetector(masks=False), classes={"can", "doctor", "box"})
    kn = _knowledge()
    for i in range(4):
        res = p.process(_frame(i / 10, i), kn)
    truth = {"can": (5.0, 4.2), "doctor": (5.5, 5.8), "box": (6.0, 5.0), "patient": (4.0, 6.5)}
    got = {b.cls: b for b in kn.beliefs()}
    assert set(got) == set(truth)
    for cls, xy in truth.items():
        tol = 0.25 if cls == "patient" else 0.1
        assert math.dist(got[cls].position, xy) < tol, (cls, got[cls].position)
    assert got["patient"].posture == "lying" and got["doctor"].posture == "standing"
    assert got["can"].size is not None and got["can"].size[2] == pytest.approx(0.8, rel=0.1)
    assert res.scene.lying_person_in_view and len(res.scene.lying_static_person_positions) == 1
    assert res.scene.moving_people == 0 and not res.scene.stairs_ahead
    assert set(res.timings_ms) == {"detect", "cluster", "track", "scene", "coverage", "total"}
    assert res.timings_ms["total"] >= res.timings_ms["cluster"] > 0
    assert res.dropped == {}
    assert res.knowledge_version == kn.version > 0
    assert kn.seen_at(3.0, 5.0) and not kn.seen_at(15.0, 15.0)


def test_stairs_ahead_from_depth_and_from_a_stairs_detection():
    sc = SyntheticScene()
    for s in stairs_shapes((3.0, 5.0), 0.0, steps=5, rise=0.12):
        sc.add(s)
    pose = look_at_pose((1.0, 5.0, 0.45), (3.0, 5.0, 0.0))
    fr = render_frame(sc, K, pose, depth_noise_m=0.004)
    res = Perception(SimDetector()).process(fr, _knowledge())
    assert res.scene.stairs_ahead and res.scene.stairs_source == "depth"
    assert res.scene.stairs_distance_m == pytest.approx(2.0, abs=0.1)
    # the same flight labelled as an object of class "stairs" (a detector that knows stairs)
    sc2 = SyntheticScene()
    for s in stairs_shapes((3.0, 5.0), 0.0, steps=5, rise=0.12):
        sc2.add(replace(s, cls="stairs"), "flight")
    fr2 = render_frame(sc2, K, pose, depth_noise_m=0.004)
    cfg = PerceptionConfig(stairs_from_depth=False)
    res2 = Perception(SimDetector(), config=cfg).process(fr2, kn := _knowledge())
    assert res2.scene.stairs_ahead and res2.scene.stairs_source == "detection"
    assert res2.scene.stairs_distance_m == pytest.approx(2.0, abs=0.15)
    assert kn.beliefs() == []  # stairs are terrain, not tracked objects


def test_unknown_classes_are_dropped_and_counted():
    p = Perception(SimDetector(), classes={"can"})
    res = p.process(_frame(), _knowledge())
    assert res.dropped == {"unknown_class": 1}  # the box; people are always kept for the scene
    assert sorted(o.cls for o in res.observations) == ["can", "doctor", "patient"]


@pytest.mark.parametrize(
    ("depth", "reason"),
    [
        (None, "no_depth"),
        (np.zeros((0, 0), np.float32), "bad_depth"),
        (np.zeros((120, 160), np.float32), "bad_depth"),  # wrong shape
        (np.zeros((240, 320, 1), np.float32), "bad_depth"),
        (np.zeros((240, 320), np.int32), "bad_depth"),  # wrong dtype
        (np.full((240, 320), np.nan, np.float32), "no_valid_points"),
        (np.full((240, 320), np.inf, np.float32), "no_valid_points"),
        (np.full((240, 320), -np.inf, np.float32), "no_valid_points"),
    ],
)
def test_bad_depth_drops_detections_with_a_reason(depth, reason):
    fr = replace(_frame(), depth=depth)
    p = Perception(SimDetector())
    res = p.process(fr, kn := _knowledge())
    assert res.dropped == {reason: 4}
    assert res.observations == () and kn.beliefs() == []
    assert p.dropped_total[reason] == 4


def test_float64_depth_is_accepted():
    fr = _frame()
    res = Perception(SimDetector()).process(
        replace(fr, depth=fr.depth.astype(np.float64)), _knowledge()
    )
    assert len(res.observations) == 4 and res.dropped == {}


@pytest.mark.parametrize(
    "pose",
    [None, np.eye(3), np.full((4, 4), np.nan), 2 * np.eye(4), "pose"],
)
def test_bad_camera_pose(pose):
    fr = replace(_frame(), camera_pose=pose)
    res = Perception(SimDetector()).process(fr, _knowledge())
    assert res.dropped == {"bad_camera_pose": 4}


def test_bad_detections_are_dropped_with_reasons():
    fr = _frame()
    h, w = fr.depth.shape
    good = next(d for d in SimDetector().detect(fr) if d.cls == "can")
    dets = [
        good,  # kept
        Detection("can", 0.9, (-100.0, -100.0, -10.0, -10.0)),  # wholly outside
        Detection("can", 0.9, (w + 5.0, 10.0, w + 50.0, 40.0)),  # wholly outside
        Detection("can", 0.9, (good.box_xyxy[0], good.box_xyxy[1], good.box_xyxy[2], h + 500.0)),
        Detection("can", 0.9, (math.nan, 0.0, 10.0, 10.0)),  # not finite
        Detection("can", 0.9, (math.inf, 0.0, 10.0, 10.0)),
        Detection("can", 0.9, (50.0, 50.0, 40.0, 60.0)),  # x1 < x0
        Detection("can", 0.05, good.box_xyxy),  # low score
        Detection("can", math.nan, good.box_xyxy),
        Detection("can", 0.9, good.box_xyxy, np.ones((3, 3), bool)),  # mask of the wrong shape
        Detection("can", 0.9, (0.0, 0.0, 2.0, 2.0)),  # sky: no valid point
        Detection("unicorn", 0.9, good.box_xyxy),
        "not a detection",
        Detection(7, 0.9, good.box_xyxy),  # class not a string
        Detection("can", 0.9, (1.0, 2.0)),  # box of the wrong length
    ]
    sky = replace(
        fr, depth=np.where(np.arange(h)[:, None] < 5, np.nan, fr.depth).astype(np.float32)
    )
    res = Perception(ListDetector(dets), classes={"can"}).process(sky, _knowledge())
    assert res.dropped == {
        "box_outside": 2,
        "bad_box": 4,
        "low_score": 2,
        "bad_mask": 1,
        "no_valid_points": 1,
        "unknown_class": 1,
        "bad_detection": 2,
    }
    assert [o.detection_index for o in res.observations] == [0, 3]
    for o in res.observations:
        assert math.dist(o.position, (5.0, 4.2)) < 0.1


def test_detector_error_is_counted_not_raised():
    res = Perception(FailingDetector()).process(_frame(), _knowledge())
    assert res.dropped == {"detector_error": 1} and res.detections == ()


def test_dropped_frame_and_empty_frame():
    fr = _frame()
    dropped = SensorFrame(t=1.0, pose=fr.pose, intrinsics=K, dropped=True)
    res = Perception(SimDetector()).process(dropped, kn := _knowledge())
    assert res.detections == () and res.dropped == {} and kn.version == 0
    assert not res.fresh
    empty = render_frame(SyntheticScene(), K, fr.camera_pose)
    res = Perception(SimDetector()).process(empty, kn)
    assert res.observations == () and res.dropped == {}


finite_or_not = st.one_of(
    st.floats(-400, 700, allow_nan=False),
    st.sampled_from([math.nan, math.inf, -math.inf, 1e300, -1e300]),
)


@settings(max_examples=40, deadline=None)
@given(
    boxes=st.lists(
        st.tuples(finite_or_not, finite_or_not, finite_or_not, finite_or_not), max_size=6
    ),
    scores=st.lists(st.one_of(st.floats(-1, 2), st.just(math.nan)), min_size=6, max_size=6),
    nan_fraction=st.floats(0, 1),
    seed=st.integers(0, 2**16),
)
def test_garbage_never_crashes_and_every_detection_is_accounted_for(
    boxes, scores, nan_fraction, seed
):
    fr = _FRAME
    rng = np.random.default_rng(seed)
    depth = fr.depth.copy()
    depth[rng.random(depth.shape) < nan_fraction] = np.nan
    depth[rng.random(depth.shape) < 0.01] = np.inf
    dets = [Detection("can", s, b, None) for b, s in zip(boxes, scores, strict=False)]
    p = Perception(ListDetector(dets), classes={"can"})
    res = p.process(replace(fr, depth=depth), _knowledge())
    assert len(res.observations) + sum(res.dropped.values()) == len(dets)
    for o in res.observations:
        assert all(math.isfinite(v) for v in o.position)
        assert o.size is not None and all(math.isfinite(v) and v >= 0 for v in o.size)


def test_a_person_counts_in_the_scene_only_once_confirmed():
    p = Perception(SimDetector())
    kn = _knowledge()
    first = p.process(_frame(0.0, 0), kn)
    assert any(o.posture == "lying" for o in first.observations)
    assert not first.scene.lying_person_in_view  # one frame: not yet a confirmed person
    for i in (1, 2):
        res = p.process(_frame(i / 10, i), kn)
    assert res.scene.lying_person_in_view


def test_frames_without_images_repeat_the_last_scene_facts():
    p = Perception(SimDetector())
    kn = _knowledge()
    for i in range(3):
        res = p.process(_frame(i / 10, i), kn)
    assert res.fresh and res.scene.lying_person_in_view
    between = SensorFrame(t=0.25, pose=_FRAME.pose, intrinsics=K)  # no images this tick
    res2 = p.process(between, kn)
    assert not res2.fresh and res2.scene is res.scene and res2.observations == ()


def test_coverage_reaches_only_as_far_as_the_smallest_target_is_detected():
    from vrpc.perceive.pipeline import coverage_range

    # a 0.08 m × 0.25 m bottle covers 20 px at sqrt(fx fy w h / 20) [m]
    k = intrinsics_from_fov(160, 120, 70)
    r = coverage_range(k, (0.08, 0.25), 20)
    assert r == pytest.approx(math.sqrt(k.fx * k.fy * 0.02 / 20))
    assert coverage_range(intrinsics_from_fov(320, 240, 70), (0.08, 0.25), 20) == \
        pytest.approx(2 * r)
    # on a long bare floor, cells beyond that range stay unseen; without a target size they do not
    sc = SyntheticScene()
    sc.add_wall((12.0, 1.0), (12.0, 9.0))
    pose = look_at_pose((1.0, 5.0, 0.6), (6.0, 5.0, 0.0))
    fr = render_frame(sc, k, pose)
    near, far = _knowledge(), _knowledge()
    Perception(SimDetector(), config=PerceptionConfig(coverage_target_m=(0.08, 0.25),
                                                      coverage_stride=2)).process(fr, near)
    Perception(SimDetector(), config=PerceptionConfig(coverage_stride=2)).process(fr, far)
    def farthest(kn):
        _, cols = np.nonzero(kn.coverage)
        return (cols.max() + 1) * kn.resolution - 1.0  # from the camera, to the cell's far edge

    assert near.seen_at(1.0 + 0.8 * r, 5.0)
    assert farthest(near) <= r + near.resolution
    assert farthest(far) > r + 3.0


def _lying_patient_seen_from(cam, look_rad, seed=0, t=0.0):
    """A frame of a patient lying along x at (5, 5), the camera turned ``look_rad`` off it."""
    sc = SyntheticScene()
    sc.add(person_shapes(5.0, 5.0, cls="patient", posture="lying", yaw=0.0), "pat")
    ang = math.atan2(5.0 - cam[1], 5.0 - cam[0]) + look_rad
    pose = look_at_pose((cam[0], cam[1], 0.45),
                        (cam[0] + 2 * math.cos(ang), cam[1] + 2 * math.sin(ang), 0.2))
    return render_frame(sc, K, pose, t=t, depth_noise_m=0.003, seed=seed)


@pytest.mark.parametrize("look", [0.5, -0.5])
def test_a_lying_person_cut_by_the_image_edge_is_not_taken_as_seen_end_on(look):
    # near and turned away, the body runs out of the image at its side: the visible part is
    # short because it is cut, and it must not be turned along the line of sight (which put it
    # 0.6 m off, across the body, before)
    fr = _lying_patient_seen_from((5.0, 6.4), look)
    res = Perception(SimDetector()).process(fr, _knowledge())
    (o,) = res.observations
    box = res.detections[0].box_xyxy
    assert box[0] <= 1 or box[2] >= K.width - 1  # the view is cut
    assert o.posture == "lying" and o.partial
    assert abs(o.position[1] - 5.0) < 0.1  # across the body: right
    assert math.dist(o.position, (5.0, 5.0)) < 0.35  # along it: somewhere on the visible part


def test_a_cut_off_view_confirms_a_lying_person_without_moving_it():
    p = Perception(SimDetector())
    kn = _knowledge()
    for i in range(3):  # seen whole from afar
        p.process(_lying_patient_seen_from((5.0, 7.5), 0.0, seed=i, t=0.2 * i), kn)
    (before,) = kn.beliefs()
    for i in range(3, 30):  # then close, the body cut by the image's edge, for several seconds
        res = p.process(_lying_patient_seen_from((5.0, 6.4), 0.5, seed=i, t=0.2 * i), kn)
        assert all(o.partial for o in res.observations)
    (after,) = kn.beliefs()
    assert math.dist(after.position, (5.0, 5.0)) < 0.1
    assert math.dist(after.position, before.position) < 0.05
    assert after.last_seen_s == pytest.approx(0.2 * 29)  # still confirmed by the cut views


def test_a_cut_off_view_of_a_box_neither_moves_nor_shrinks_it():
    # a cart seen whole, then beside the robot with most of it out of the image: the cut view's
    # footprint is a corner (a generated hospital, world 6, came to believe its cart 0.45 m
    # off, 0.2 m wide, and walking, and drove into it)
    def frame(cam, look, i):
        sc = SyntheticScene()
        sc.add(Box((5.0, 5.0, 0.5), (0.8, 0.5, 1.0), 0.0, cls="cart"), "cart")
        ang = math.atan2(5.0 - cam[1], 5.0 - cam[0]) + look
        pose = look_at_pose((cam[0], cam[1], 0.45),
                            (cam[0] + 2 * math.cos(ang), cam[1] + 2 * math.sin(ang), 0.3))
        return render_frame(sc, K, pose, t=0.2 * i, depth_noise_m=0.003, seed=i)

    p = Perception(SimDetector(), classes={"cart"})
    kn = _knowledge()
    for i in range(3):
        p.process(frame((5.0, 8.0), 0.0, i), kn)
    (before,) = kn.beliefs()
    assert math.dist(before.position, (5.0, 5.0)) < 0.2
    cut = 0
    for i in range(3, 25):
        res = p.process(frame((5.6, 6.1), 0.55, i), kn)
        cut += sum(o.partial for o in res.observations)
    (after,) = kn.beliefs()
    assert math.dist(after.position, before.position) < 0.05 and not after.moving
    assert after.size is not None and max(after.size[:2]) > 0.6
    assert cut >= 10  # it was seen, cut, in most frames


def test_a_flights_treads_seen_by_the_camera_are_covered_floor():
    # five steps up along +x from x = 3 (0.12 m each); the map knows the flight. Before, only
    # points within 5 cm of z = 0 were floor, so treads were never seen, and searches walked
    # onto flights to look at them (generated world 153)
    from vrpc.world.terrain import Stairs

    flight = Stairs(((3.0, 4.4), (4.5, 4.4), (4.5, 5.6), (3.0, 5.6)), 5, 0.12, (1.0, 0.0),
                    profile="up")
    sc = SyntheticScene()
    for s in stairs_shapes((3.0, 5.0), 0.0, steps=5, rise=0.12):
        sc.add(s)
    fr = render_frame(sc, K, look_at_pose((1.0, 5.0, 0.6), (4.0, 5.0, 0.0)))
    world = WorldMap(size=(20.0, 20.0), terrain=(flight,))
    kn = Knowledge(world)
    Perception(SimDetector(), world_map=world,
               config=PerceptionConfig(coverage_stride=2)).process(fr, kn)
    assert world.heights_at(np.array([[3.1, 5.0], [4.4, 5.0], [2.0, 5.0]])) == \
        pytest.approx([0.12, 0.6, 0.0])
    treads = [kn.seen_at(x, 5.0) for x in (3.25, 3.75, 4.25)]
    assert all(treads)
