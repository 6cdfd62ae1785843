"""Scene understanding: the human cylinder, posture, stairs from depth, scene facts."""

from __future__ import annotations

import math

import numpy as np
import pytest

from vrpc.perceive.camera import intrinsics_from_fov, look_at_pose
from vrpc.perceive.cluster import clip_box, cluster_detection
from vrpc.perceive.detect import SimDetector
from vrpc.perceive.person import cylinder_fraction, fit_person
from vrpc.perceive.scene import PersonObservation, scene_facts
from vrpc.perceive.stairs import stairs_from_depth
from vrpc.perceive.synthetic import Box, SyntheticScene, person_shapes, render_frame, stairs_shapes


def test_cylinder_fraction_counts_points_inside():
    xy = np.array([[0.0, 0.0], [0.1, 0.0], [0.3, 0.0], [0.0, 0.19]])
    z = np.array([0.5, 1.0, 1.0, 2.5])  # the last one is above the 2 m cylinder
    frac = cylinder_fraction(xy, z, np.array([[0.0, 0.0], [0.3, 0.0]]), 0.2, 2.0)
    np.testing.assert_allclose(frac, [2 / 4, 2 / 4])
    assert cylinder_fraction(np.zeros((0, 2)), np.zeros(0), np.zeros((1, 2)), 0.2, 2.0)[0] == 0


def _person_points(
    x,
    y,
    radius,
    cam=(0.0, 0.0, 0.5),
    masks=True,
    noise=0.005,
    res=(320, 240),
    posture="standing",
    yaw=0.0,
    background=True,
    seed=0,
):
    sc = SyntheticScene().add(
        person_shapes(x, y, cls="doctor", radius=radius, posture=posture, yaw=yaw), "p"
    )
    if background:
        sc.add_wall((x + 1.5, y - 4), (x + 1.5, y + 4))
    k = intrinsics_from_fov(*res, 70)
    pose = look_at_pose(cam, (x, y, 0.6))
    fr = render_frame(sc, k, pose, depth_noise_m=noise, seed=seed)
    det = next(d for d in SimDetector(masks=masks).detect(fr))
    box = clip_box(det.box_xyxy, k.width, k.height)
    assert box is not None
    return cluster_detection(fr.depth, k, pose, box, det.mask)


@pytest.mark.parametrize(
    ("x", "y", "radius", "masks"),
    [
        (2.0, 0.3, 0.18, True),
        (3.0, -0.8, 0.2, False),
        (4.5, 1.0, 0.22, True),
        (6.0, 0.0, 0.15, False),
        (3.5, 1.5, 0.25, False),
    ],
)
def test_standing_person_cylinder_within_10cm(x, y, radius, masks):
    cl = _person_points(x, y, radius, masks=masks, seed=int(10 * x))
    fit = fit_person(cl.points, (0.0, 0.0), rect=cl.rect)
    assert fit.posture == "standing"
    err = math.dist(fit.position, (x, y))
    assert err < 0.10, err
    assert fit.frac > 0.8
    assert fit.height_m == pytest.approx(1.75, abs=0.15)


def test_cylinder_placement_maximises_frac():
    cl = _person_points(3.0, 0.0, 0.18)
    fit = fit_person(cl.points, (0.0, 0.0))
    pts = cl.points
    g = np.linspace(-0.3, 0.3, 31)
    cands = np.array([(3.0 + a, b) for a in g for b in g])
    best = cylinder_fraction(pts[:, :2], pts[:, 2], cands, 0.2, 2.0).max()
    assert fit.frac >= best - 0.02  # no placement on a 2 cm grid holds more points


@pytest.mark.parametrize("yaw", [0.3, 1.2])
def test_lying_person_is_lying_and_placed(yaw):
    cl = _person_points(3.0, 0.5, 0.18, cam=(0.0, 0.0, 0.9), posture="lying", yaw=yaw)
    fit = fit_person(cl.points, (0.0, 0.0), rect=cl.rect)
    assert fit.posture == "lying"
    assert fit.height_m < 0.5
    assert math.dist(fit.position, (3.0, 0.5)) < 0.25


def _stairs_frame(shapes, res=(320, 240), cam=(0.0, 0.0, 0.45), noise=0.005):
    sc = SyntheticScene()
    for s in shapes:
        sc.add(s)
    k = intrinsics_from_fov(*res, 70)
    pose = look_at_pose(cam, (cam[0] + 2.0, cam[1], 0.0))
    return render_frame(sc, k, pose, depth_noise_m=noise, seed=5), k, pose


@pytest.mark.parametrize("res", [(320, 240), (640, 480)])
def test_stairs_ahead_from_depth(res):
    fr, k, pose = _stairs_frame(stairs_shapes((1.5, 0.0), 0.0, steps=5, rise=0.1), res=res)
    d = stairs_from_depth(fr.depth, k, pose)
    assert d is not None and d == pytest.approx(1.5, abs=0.1)


def test_descending_stairs_are_stairs():
    # the robot stands on a landing (a 0.5 m box) and looks down a flight going down
    # landing top 0.5 m up to x = 1.3, then steps of 0.4, 0.3, 0.2, 0.1 m down to the floor at 2.5
    landing = Box((0.15, 0.0, 0.25), (2.3, 2.0, 0.5))
    steps = stairs_shapes((2.5, 0.0), math.pi, steps=4, rise=0.1, run=0.3)  # rises toward −x
    fr, k, pose = _stairs_frame([landing, *steps], cam=(0.3, 0.0, 0.95))
    d = stairs_from_depth(fr.depth, k, pose)
    assert d is not None and d == pytest.approx(1.0, abs=0.1)  # the landing's edge


def test_no_stairs_on_flat_floor_or_before_a_box_or_wall():
    for shapes in (
        [],
        [Box((1.8, 0.0, 0.3), (0.5, 0.5, 0.6))],
        [Box((2.0, 0.0, 1.25), (0.2, 4, 2.5))],
        [Box((1.5, 0.0, 0.06), (0.6, 0.8, 0.12))],
    ):
        fr, k, pose = _stairs_frame(shapes)
        assert stairs_from_depth(fr.depth, k, pose) is None


def test_scene_facts_summary():
    people = [
        PersonObservation("patient", (1.0, 2.0), "lying", False, (0.0, 0.0), 2.0, 1.0),
        PersonObservation("doctor", (3.0, 2.0), "standing", True, (0.6, 0.0), 3.0, 0.9),
        PersonObservation("nurse", (4.0, 2.0), "standing", True, (0.0, 0.7), 4.0, 0.9),
        PersonObservation("patient", (5.0, 2.0), "lying", True, (0.3, 0.0), 5.0, 1.0),
    ]
    f = scene_facts(people, stairs_detections=[4.0, 2.5], stairs_depth_distance_m=2.8)
    assert f.stairs_ahead and f.stairs_distance_m == 2.5 and f.stairs_source == "detection"
    assert f.lying_person_in_view and f.lying_static_person_positions == ((1.0, 2.0),)
    assert f.moving_people == 3 and len(f.people) == 4
    g = scene_facts([], stairs_depth_distance_m=3.5)
    assert not g.stairs_ahead and g.stairs_distance_m is None and g.moving_people == 0
