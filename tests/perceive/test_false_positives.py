"""False detections: the map's own surfaces are dropped, and a track needs M of N frames in view."""

from __future__ import annotations

from vrpc.perceive import Detection, Perception
from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.emptiness import View
from vrpc.perceive.synthetic import Cylinder, SyntheticScene, render_frame
from vrpc.perceive.track import Tracker
from vrpc.perceive.track_types import Observation, TrackerConfig
from vrpc.world.geometry import Wall
from vrpc.world.knowledge import Knowledge
from vrpc.world.worldmap import WorldMap

K = intrinsics_from_fov(320, 240, 70)
WORLD = WorldMap((10.0, 10.0), (Wall(((6.0, 0.0), (6.0, 10.0))),))
"""A wall across the view at x = 6."""


class Boxes:
    """A detector that reports fixed boxes."""

    def __init__(self, dets: list[Detection]) -> None:
        self.dets = dets

    def detect(self, frame: object) -> list[Detection]:
        return list(self.dets)


def _frame(t: float = 0.0):
    scene = SyntheticScene().add_wall((6.0, 0.0), (6.0, 10.0))
    scene.add(Cylinder((4.0, 4.2, 0.0), 0.25, 0.8, cls="can"), "can")
    return render_frame(scene, K, look_at_pose((1.0, 5.0, 0.6), (6.0, 5.0, 0.6)), t=t)


def test_a_box_on_a_known_wall_is_dropped_and_a_real_object_is_kept():
    fr = _frame()
    wall_box = Detection("doctor", 0.6, (150.0, 40.0, 190.0, 110.0))  # the wall, above the can
    can_box = None
    seg = fr.segmentation
    assert seg is not None
    rows, cols = (seg >= 0).nonzero()
    can_box = Detection("can", 0.9, (float(cols.min()), float(rows.min()),
                                      float(cols.max() + 1), float(rows.max() + 1)))
    with_map = Perception(Boxes([wall_box, can_box]), world_map=WORLD)
    res = with_map.process(fr, Knowledge(WORLD))
    assert res.dropped == {"on_map": 1}
    assert [o.cls for o in res.observations] == ["can"]
    blind = Perception(Boxes([wall_box, can_box]))  # without the map: the wall patch is "seen"
    assert sorted(o.cls for o in blind.process(fr, Knowledge(WORLD)).observations) == [
        "can", "doctor"]


def test_a_detection_repeating_seldom_at_one_place_is_never_confirmed():
    fr = _frame()
    view = View(fr.depth, K, fr.camera_pose)
    tracker = Tracker(TrackerConfig(confirm_hits=3, confirm_window=8, tentative_timeout_s=5.0))
    kn = Knowledge(WORLD)
    place = (4.0, 4.2)  # in view: the can's place
    for k in range(24):  # hit in one frame of four: never 3 of the last 8 frames in view
        obs = [Observation("can", place, 0.1 * k)] if k % 4 == 0 else []
        tracker.update(obs, 0.1 * k, kn, view)
    assert kn.beliefs() == [] and all(not tr.confirmed for tr in tracker.tracks)


def test_a_real_object_missed_often_is_still_confirmed():
    fr = _frame()
    view = View(fr.depth, K, fr.camera_pose)
    tracker = Tracker(TrackerConfig(confirm_hits=3, confirm_window=8))
    kn = Knowledge(WORLD)
    for k, hit in enumerate([1, 0, 1, 0, 0, 1]):  # 60 % missed in places, 3 of 6 frames
        tracker.update([Observation("can", (4.0, 4.2), 0.1 * k)] if hit else [], 0.1 * k, kn,
                       view)
    (b,) = kn.beliefs()
    assert b.cls == "can" and b.confirmed


def test_a_tentative_track_whose_place_is_seen_empty_is_dropped():
    fr = _frame()
    view = View(fr.depth, K, fr.camera_pose)
    tracker = Tracker(TrackerConfig(tentative_timeout_s=5.0))
    kn = Knowledge(WORLD)
    tracker.update([Observation("can", (3.0, 6.0), 0.0)], 0.0, kn, view)  # floor: nothing there
    assert len(tracker.tracks) == 1
    tracker.update([], 0.1, kn, view)
    tracker.update([], 0.2, kn, view)
    assert tracker.tracks == ()
