"""Perception on frames the simulator renders (the bundled hospital and a small ward)."""

from __future__ import annotations

import math
import textwrap

import numpy as np
import pytest

from vrpc.errors import RenderError
from vrpc.perceive import Perception, PerceptionConfig, SimDetector
from vrpc.world.knowledge import Knowledge
from vrpc.world.scenario_yaml import load_scenario

sim = pytest.importorskip("vrpc.sim")


def _robot(scn, seed=0):
    try:
        return sim.KinematicBase(scn, seed=seed)
    except RenderError as exc:  # pragma: no cover - machines without headless GL
        pytest.skip(f"no headless rendering: {exc}")


def _views(rb, xy, distances, n_angles):
    checker = rb.scenario.map.checker(rb.scenario.robot.radius_m)
    for d in distances:
        for a in np.linspace(0.0, 2 * math.pi, n_angles, endpoint=False):
            x, y = xy[0] + d * math.cos(a), xy[1] + d * math.sin(a)
            if checker.point_free(x, y):
                rb.set_pose(x, y, math.atan2(xy[1] - y, xy[0] - x))
                rb.step(0.1)
                yield d, a, rb.sense()


@pytest.mark.parametrize("masks", [True, False])
def test_hospital_objects_in_view_within_6m_are_detected_and_placed_within_10cm(masks):
    scn = load_scenario("hospital")
    relevant = {"nurse", "doctor", "can"}
    checked = 0
    with _robot(scn) as rb:
        truth = rb.truth_positions()
        for obj in rb.compiled.objects:
            if obj.cls not in relevant:
                continue
            for d, a, fr in _views(rb, truth[obj.id], (2.0, 4.0, 6.0), 4):
                assert fr.segmentation is not None and fr.segmentation_classes is not None
                index = [k for k, c in fr.segmentation_classes.items() if c == obj.cls]
                visible = np.count_nonzero(np.isin(fr.segmentation, index))
                if visible < 100:  # hidden behind a wall or furniture from here
                    continue
                res = Perception(SimDetector(masks=masks), classes=relevant).process(
                    fr, Knowledge(scn.map)
                )
                mine = [o for o in res.observations if o.cls == obj.cls]
                assert mine, (obj.id, d, a, res.dropped)
                err = min(math.dist(o.position, truth[obj.id]) for o in mine)
                assert err < 0.10, (obj.id, d, a, err)
                checked += 1
    assert checked >= 20


WARD = """
name: ward
map:
  size: [10.0, 10.0]
  walls:
    - [[0, 0], [10, 0], [10, 10], [0, 10], [0, 0]]
objects:
  - {id: patient_1, class: patient, shape: person, posture: lying, position: [5.0, 5.0]}
  - id: walker
    class: doctor
    shape: person
    position: [2.0, 2.0]
    motion: {type: patrol, waypoints: [[2, 2], [8, 2]], speed: 0.6, pause: 0.0}
robot:
  model: kinematic
  start: [5.0, 8.5, -1.5708]
  radius_m: 0.3
  camera: {width: 320, height: 240, fov_deg: 70, hz: 10, range_m: 8.0}
task:
  formula: "GF patient"
limits: {max_time_s: 60}
"""


def test_ward_lying_patient_is_static_and_the_walking_doctor_is_moving(tmp_path):
    path = tmp_path / "ward.yaml"
    path.write_text(textwrap.dedent(WARD))
    scn = load_scenario(path)
    with _robot(scn) as rb:
        truth = rb.truth_positions()
        for d, a, fr in _views(rb, truth["patient_1"], (1.5, 3.0), 4):
            one_frame = PerceptionConfig(scene_confirmed_only=False)  # no track to confirm
            res = Perception(SimDetector(), config=one_frame).process(fr, Knowledge(scn.map))
            (obs,) = [o for o in res.observations if o.cls == "patient"]
            assert obs.posture == "lying"
            assert math.dist(obs.position, truth["patient_1"]) < 0.15, (d, a)
            assert res.scene.lying_person_in_view
        # stand still looking south at the doctor's corridor; the doctor walks east at 0.6 m/s
        rb.set_pose(5.0, 6.0, -math.pi / 2)
        perception = Perception(SimDetector())
        kn = Knowledge(scn.map)
        flagged = None
        first = None
        t = 0.0
        while t < 3.0:
            rb.step(0.1)
            t = rb.time_s
            fr = rb.sense()
            res = perception.process(fr, kn)
            if first is None and any(o.cls == "doctor" for o in res.observations):
                first = t
            if flagged is None and res.scene.moving_people >= 1:
                flagged = t
        assert first is not None and flagged is not None and flagged - first <= 1.0
        assert res.scene.lying_static_person_positions  # the patient stays static
        (doc,) = kn.beliefs("doctor")
        assert doc.moving and doc.velocity[0] == pytest.approx(0.6, abs=0.15)
        assert math.dist(doc.position, rb.truth_positions()["walker"]) < 0.15


STAIRS = """
name: flight
map:
  size: [12.0, 6.0]
  walls:
    - [[0, 0], [12, 0], [12, 6], [0, 6], [0, 0]]
  terrain:
    - {type: stairs, polygon: [[5, 2], [7, 2], [7, 4], [5, 4]], steps: 6, rise: 0.08,
       direction: [1, 0]}
objects:
  - {id: can_1, class: can, shape: {cylinder: [0.25, 0.8]}, position: [10.0, 1.0]}
robot:
  model: kinematic
  start: [2.0, 3.0, 0.0]
  radius_m: 0.3
  camera: {width: 320, height: 240, fov_deg: 70, hz: 10, range_m: 8.0}
task:
  formula: "GF can"
limits: {max_time_s: 60}
"""


def test_simulated_stairs_ahead_up_and_down(tmp_path):
    path = tmp_path / "flight.yaml"
    path.write_text(textwrap.dedent(STAIRS))
    scn = load_scenario(path)
    perception = Perception(SimDetector())
    with _robot(scn) as rb:
        cases = [
            (3.0, 0.0, 5.0),  # facing the first riser at x = 5
            (3.8, 0.0, 5.0),
            (3.5, 0.5, 5.0),  # approaching at 29°
            (9.0, math.pi, 7.0),  # facing down from beyond the far edge (x = 7)
            (2.0, 0.0, None),  # the stairs are farther than 3 m
            (6.0, 1.0, None),  # beside the flight, looking along it
            (3.0, math.pi, None),  # looking away from it
        ]
        for x, yaw, edge in cases:
            y = 1.0 if edge is None and x == 6.0 else 3.0
            rb.set_pose(x, y, yaw)
            rb.step(0.1)
            fr = rb.sense()
            facts = perception.process(fr, Knowledge(scn.map)).scene
            if edge is None:
                assert not facts.stairs_ahead, (x, yaw)
            else:
                cam_x = fr.camera_pose[0, 3]
                assert facts.stairs_ahead and facts.stairs_source == "depth", (x, yaw)
                expected = abs(edge - cam_x) / abs(math.cos(yaw))  # along the heading
                assert facts.stairs_distance_m == pytest.approx(expected, abs=0.1)


def test_no_stairs_seen_anywhere_in_the_flat_hospital():
    scn = load_scenario("hospital")
    rng = np.random.default_rng(1)
    checker = scn.map.checker(scn.robot.radius_m)
    perception = Perception(SimDetector())
    n = 0
    with _robot(scn) as rb:
        while n < 60:
            x, y, yaw = rng.uniform(0, 24), rng.uniform(0, 16), rng.uniform(-math.pi, math.pi)
            if not checker.point_free(x, y):
                continue
            rb.set_pose(x, y, yaw)
            rb.step(0.1)
            facts = perception.process(rb.sense(), Knowledge(scn.map)).scene
            assert not facts.stairs_ahead, (x, y, yaw, facts.stairs_distance_m)
            n += 1


def test_prior_doctor_not_in_room_b_is_forgotten_and_known_can_is_confirmed():
    scn = load_scenario("hospital")
    with _robot(scn, seed=0) as rb:
        episode = rb.compiled.episode
        truth = rb.truth_positions()
        assert math.dist(truth["doctor_1"], (12.0, 12.5)) > 1.0  # in this episode: room C
        kn = Knowledge.from_prior(scn.map, [(p.id, p.cls, p.position) for p in episode.prior])
        perception = Perception(SimDetector(), classes=scn.classes)
        # stand in room B's door, looking in at where the prior map puts the doctor
        rb.set_pose(11.8, 9.4, math.pi / 2)
        for _ in range(8):
            rb.step(0.1)
            perception.process(rb.sense(), kn)
        assert kn.get("doctor_1") is None
        assert kn.forgotten["doctor_1"].source == "prior"
        assert kn.get("can_b") is not None and kn.get("can_b").source == "prior"  # not seen yet
        # look at the known can on the platform: the prior belief is confirmed in place
        rb.set_pose(18.5, 2.0, 0.0)
        for _ in range(5):
            rb.step(0.1)
            perception.process(rb.sense(), kn)
        can = kn.get("can_b")
        assert can is not None and can.source == "seen" and can.confirmed
        assert math.dist(can.position, truth["can_b"]) < 0.1
        # and the doctor, once seen in room C, is a new belief there
        rb.set_pose(20.0, 9.0, math.pi / 2)
        for _ in range(5):
            rb.step(0.1)
            perception.process(rb.sense(), kn)
        (doc,) = kn.beliefs("doctor")
        assert (
            doc.id.startswith("seen:doctor:") and math.dist(doc.position, truth["doctor_1"]) < 0.1
        )
