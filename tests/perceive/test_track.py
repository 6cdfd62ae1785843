"""Tracking: jitter vs motion, confirmation, forgetting, priors, identity through crossings."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.detect import SimDetector
from vrpc.perceive.pipeline import Perception
from vrpc.perceive.synthetic import Box, Cylinder, SyntheticScene, person_shapes, render_frame
from vrpc.perceive.track import Tracker
from vrpc.perceive.track_types import Observation, TrackerConfig
from vrpc.world.knowledge import Knowledge, ObjectBelief
from vrpc.world.worldmap import WorldMap

K = intrinsics_from_fov(320, 240, 70)
HZ = 10.0


def _knowledge(prior=()):
    return Knowledge(WorldMap(size=(20.0, 20.0)), prior)


def _rot(axis: int, a: float) -> np.ndarray:
    c, s = math.cos(a), math.sin(a)
    m = np.eye(4)
    i, j = [(1, 2), (0, 2), (0, 1)][axis]
    m[i, i], m[i, j], m[j, i], m[j, j] = c, -s, s, c
    return m


def test_static_object_from_a_bumping_camera_stays_static():
    can = (6.0, 5.5)
    scene = SyntheticScene().add(Cylinder((*can, 0.0), 0.25, 0.8, cls="can"), "can")
    scene.add_wall((8.0, 2.0), (8.0, 9.0))
    rng = np.random.default_rng(11)
    perception = Perception(SimDetector(), classes={"can"})
    kn = _knowledge()
    moving_seen = []
    for i in range(40):
        t = i / HZ
        x = 1.0 + 0.4 * t  # walking toward the can at 0.4 m/s
        nominal = look_at_pose((x, 5.0, 0.45), (x + 3.0, 5.0, 0.3))
        bump = np.eye(4)
        bump[:3, 3] = rng.uniform(-0.05, 0.05, 3)  # ±5 cm of unmodelled body motion
        true_pose = nominal @ bump @ _rot(0, rng.uniform(-0.005, 0.005))
        fr = render_frame(
            scene, K, true_pose, t=t, depth_noise_m=0.005, seed=i, reported_camera_pose=nominal
        )
        res = perception.process(fr, kn)
        moving_seen += [tr.moving for tr in res.tracks]
        assert len(res.observations) == 1
    assert not any(moving_seen)
    (b,) = kn.beliefs("can")
    assert b.confirmed and b.source == "seen" and not b.moving and b.id == "seen:can:1"
    assert math.dist(b.position, can) < 0.05
    assert b.velocity == (0.0, 0.0)


def test_walking_person_is_moving_within_one_second():
    speed = 0.6
    perception = Perception(SimDetector(), classes={"doctor"})
    kn = _knowledge()
    pose = look_at_pose((1.0, 5.0, 0.45), (5.0, 5.0, 0.6))
    flagged_at = None
    first_seen = None
    for i in range(25):
        t = i / HZ
        y = 4.0 + speed * t
        scene = SyntheticScene().add(person_shapes(5.0, y, cls="doctor"), "doc")
        res = perception.process(render_frame(scene, K, pose, t=t, depth_noise_m=0.005, seed=i), kn)
        if res.observations and first_seen is None:
            first_seen = t
        if flagged_at is None and res.scene.moving_people == 1:
            flagged_at = t
    assert first_seen == 0.0
    assert flagged_at is not None and flagged_at - first_seen <= 1.0
    (b,) = kn.beliefs("doctor")
    assert b.moving
    assert b.velocity[1] == pytest.approx(speed, abs=0.12)
    assert abs(b.velocity[0]) < 0.12
    assert math.dist(b.position, (5.0, 4.0 + speed * 2.4)) < 0.1


def _can_frames(present, occluder=False, turn_away=False, t0=0.0, n=8):
    scene = SyntheticScene()
    if present:
        scene.add(Cylinder((5.0, 5.0, 0.0), 0.25, 0.8, cls="can"), "can")
    if occluder:
        scene.add(Box((3.0, 5.0, 0.6), (0.2, 1.5, 1.2)))
    scene.add_wall((7.0, 1.0), (7.0, 9.0))
    target = (1.0, 9.0, 0.3) if turn_away else (5.0, 5.0, 0.3)
    pose = look_at_pose((1.0, 5.0, 0.45), target)
    return [
        render_frame(scene, K, pose, t=t0 + i / HZ, depth_noise_m=0.005, seed=i) for i in range(n)
    ]


@pytest.mark.parametrize(
    ("occluder", "turn_away", "forgotten"),
    [(False, False, True), (True, False, False), (False, True, False)],
)
def test_object_seen_gone_is_forgotten_but_not_when_occluded_or_out_of_view(
    occluder, turn_away, forgotten
):
    perception = Perception(SimDetector(), classes={"can"})
    kn = _knowledge()
    for fr in _can_frames(True, n=5):
        perception.process(fr, kn)
    (b,) = kn.beliefs("can")
    assert b.confirmed
    for fr in _can_frames(False, occluder, turn_away, t0=0.5, n=8):
        perception.process(fr, kn)
    assert (kn.get(b.id) is None) == forgotten
    if forgotten:
        assert kn.changes[-1].kind == "forget" and kn.changes[-1].id == b.id
        assert len(perception.tracker.tracks) == 0
        # forgetting needs forget_frames frames in a row
        assert kn.changes[-1].t == pytest.approx(0.5 + 4 / HZ)


def test_prior_belief_is_adopted_when_seen_and_forgotten_when_its_place_is_empty():
    prior = [
        ObjectBelief("can_1", "can", (5.3, 5.2), "prior", False),  # the can is at (5, 5)
        ObjectBelief("doctor_1", "doctor", (4.0, 6.0), "prior", False),  # nobody is there
        ObjectBelief("can_far", "can", (15.0, 5.0), "prior", False),  # beyond the forget range
    ]
    kn = _knowledge(prior)
    perception = Perception(SimDetector(), classes={"can", "doctor"})
    for fr in _can_frames(True, n=8):
        perception.process(fr, kn)
    can = kn.get("can_1")
    assert can is not None and can.source == "seen" and can.confirmed
    assert math.dist(can.position, (5.0, 5.0)) < 0.05
    assert kn.get("doctor_1") is None
    assert kn.forgotten["doctor_1"].source == "prior"
    assert kn.get("can_far") is not None
    assert [b.id for b in kn.beliefs()] == ["can_1", "can_far"]


def test_confirmation_after_k_hits_and_false_positives_are_never_published():
    tracker = Tracker(TrackerConfig(confirm_hits=3))
    kn = _knowledge()
    obs = lambda t, xy, cls="can": Observation(cls, xy, t)  # noqa: E731
    tracker.update([obs(0.0, (2.0, 2.0)), obs(0.0, (8.0, 8.0), "doctor")], 0.0, kn)
    tracker.update([obs(0.1, (2.01, 2.0))], 0.1, kn)
    assert kn.beliefs() == []
    tracker.update([obs(0.2, (2.0, 2.01))], 0.2, kn)
    (b,) = kn.beliefs()
    assert b.id == "seen:can:1" and b.confirmed
    for i in range(3, 20):
        tracker.update([obs(i / 10, (2.0, 2.0))], i / 10, kn)
    assert [b.id for b in kn.beliefs()] == ["seen:can:1"]
    assert [tr.cls for tr in tracker.tracks] == ["can"]  # the lone doctor timed out


def _crossing_observations(noise, rng, drop):
    """Two people walking head-on along parallel lines 0.3 m apart at 0.6 m/s, 10 Hz."""
    out = []
    for i in range(60):
        t = i / HZ
        a = (2.0 + 0.6 * t, 5.0)
        b = (5.6 - 0.6 * t, 5.3)
        frame = []
        for who, p in (("A", a), ("B", b)):
            if drop(i, who):
                continue
            q = (p[0] + rng.uniform(-noise, noise), p[1] + rng.uniform(-noise, noise))
            frame.append((who, Observation("nurse", q, t)))
        out.append((t, frame))
    return out


@pytest.mark.parametrize("occlusion", [False, True])
def test_no_identity_swap_when_two_people_cross(occlusion):
    rng = np.random.default_rng(3)
    # they meet at t = 3 s; with occlusion, B is not seen for 4 frames around the meeting

    def drop(i: int, who: str) -> bool:
        return occlusion and who == "B" and 28 <= i < 32

    tracker = Tracker()
    kn = _knowledge()
    ids: dict[str, set[int]] = {"A": set(), "B": set()}
    for t, frame in _crossing_observations(0.03, rng, drop):
        tracker.update([o for _, o in frame], t, kn)
        for oi, (who, _) in enumerate(frame):
            ids[who].add(tracker.last_assignment[oi])
    assert len(ids["A"]) == 1 and len(ids["B"]) == 1 and ids["A"] != ids["B"]
    beliefs = {b.id: b for b in kn.beliefs("nurse")}
    assert len(beliefs) == 2
    a = min(beliefs.values(), key=lambda b: b.velocity[0] < 0)
    assert a.moving and a.velocity[0] == pytest.approx(0.6, abs=0.1)


def test_no_identity_swap_in_rendered_frames_with_occlusion():
    # two people cross in front of the camera at 3 m and 4 m, walking opposite ways
    perception = Perception(SimDetector(), classes={"nurse"})
    kn = _knowledge()
    pose = look_at_pose((1.0, 5.0, 0.45), (4.5, 5.0, 0.6))
    ids_near: set[str] = set()
    ids_far: set[str] = set()
    for i in range(40):
        t = i / HZ
        near = (4.0, 4.0 + 0.6 * t)
        far = (5.0, 6.4 - 0.6 * t)
        scene = SyntheticScene().add(person_shapes(*near, cls="nurse"), "n1")
        scene.add(person_shapes(*far, cls="nurse"), "n2")
        perception.process(render_frame(scene, K, pose, t=t, depth_noise_m=0.005, seed=i), kn)
        for b in kn.beliefs("nurse"):
            if t >= 0.5 and math.dist(b.position, near) < 0.3:
                ids_near.add(b.id)
            if t >= 0.5 and math.dist(b.position, far) < 0.3:
                ids_far.add(b.id)
    assert len(ids_near) == 1 and len(ids_far) == 1 and ids_near != ids_far
    assert len(kn.beliefs("nurse")) == 2


class _Blind:
    """A detector that sees nothing (a missed detection every frame)."""

    def detect(self, frame):
        return []


@pytest.mark.parametrize("posture", ["lying", "standing"])
def test_missed_detections_do_not_forget_a_person_who_is_still_there(posture):
    def frames(present: bool, t0: float, n: int):
        scene = SyntheticScene()
        if present:
            scene.add(person_shapes(4.0, 5.0, cls="patient", posture=posture, yaw=1.5), "p")
        scene.add_wall((7.0, 1.0), (7.0, 9.0))
        pose = look_at_pose((1.0, 5.0, 0.6), (4.0, 5.0, 0.3))
        return [render_frame(scene, K, pose, t=t0 + i / HZ, seed=i) for i in range(n)]

    perception = Perception(SimDetector())
    kn = _knowledge()
    for fr in frames(True, 0.0, 4):
        perception.process(fr, kn)
    (b,) = kn.beliefs("patient")
    assert b.posture == posture
    perception.detector = _Blind()
    for fr in frames(True, 0.4, 8):
        perception.process(fr, kn)
    assert kn.get(b.id) is not None  # something is at the place: no evidence of absence
    for fr in frames(False, 1.2, 6):
        perception.process(fr, kn)
    assert kn.get(b.id) is None


def test_noisy_detector_gives_one_belief_per_object():
    from vrpc.perceive.detect import SimNoise

    noise = SimNoise(
        miss_rate=0.2,
        false_positives_per_frame=0.3,
        box_jitter_px=2.0,
        class_confusion=0.25,
        score_std=0.05,
    )
    perception = Perception(SimDetector(noise, masks=False, seed=4), classes={"can", "doctor"})
    kn = _knowledge()
    scene = SyntheticScene().add(Cylinder((5.0, 4.5, 0.0), 0.25, 0.8, cls="can"), "can")
    scene.add(person_shapes(5.5, 5.8, cls="doctor"), "doc")
    scene.add_wall((7.0, 1.0), (7.0, 9.0))
    pose = look_at_pose((1.0, 5.0, 0.45), (5.0, 5.0, 0.3))
    for i in range(50):
        fr = render_frame(scene, K, pose, t=i / HZ, depth_noise_m=0.005, seed=i)
        perception.process(fr, kn)
    got = sorted((b.cls, b.id) for b in kn.beliefs())
    assert got == [("can", "seen:can:1"), ("doctor", "seen:doctor:1")]
    assert math.dist(kn.beliefs("can")[0].position, (5.0, 4.5)) < 0.1
    assert math.dist(kn.beliefs("doctor")[0].position, (5.5, 5.8)) < 0.1
    assert not any(b.moving for b in kn.beliefs())


def test_a_lying_person_whose_seen_part_slides_is_never_a_walker():
    # the robot walks along a bed: the visible part of the patient's body, and so its measured
    # place, slides along the body at 0.4 m/s (above the moving threshold). A standing person
    # measured the same way walks; a lying one does not (its belief is never moving)
    for posture, walks in (("lying", False), ("standing", True)):
        tracker, kn = Tracker(), _knowledge()
        for i in range(30):
            t = i / HZ
            obs = Observation("patient", (4.0 + 0.4 * t, 5.0), t, posture=posture)
            tracker.update([obs], t, kn)
        (b,) = kn.beliefs("patient")
        assert b.moving is walks
        assert (b.velocity == (0.0, 0.0)) is not walks
